//! The fast kernel on real struts with free joints and proportional damping — massive legs,
//! a cylinder's `k(L)` with `xi`, and both — against the full analysis, pose by pose and
//! warm-started, over grids with unreachable poses; the same bits on every instruction set;
//! the reference's error where a leg's body lies beyond its leg; and where it is not used.

use rand::RngExt;
use rand::rngs::StdRng;
use stewart_vib::{
    Actuator, Column, DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Group, Joint, Joints, LegBody, LegMass, Platform,
    Row, Value, parse_columns,
};

use stewart_vib::internals::WARM_BLOCK;

use crate::common::{random_payload, random_platform, rng};
use crate::kernel::same_values;
use crate::struts::{random_joints, random_leg_mass};

/// Grids about the default home that leave the stroke (0.55–0.85 m) on both sides, so that
/// unreachable poses (a cylinder's `k(L)` negative or not finite there) share the SIMD lanes
/// and the warm-start blocks with reachable ones; the second has long grid lines.
pub(crate) const GRIDS: [&str; 2] = [
    "x=-0.3:0.3:7,y=-0.1:0.1:3,z=0.55:0.7:3,roll=-5:5:3,yaw=-25:25:5",
    "x=-0.25:0.25:5,y=-0.1:0.1:2,z=0.55:0.65:2,pitch=-5:5:2,yaw=-15:15:61",
];

/// A cylinder with random areas and volumes (`k` of a few 10⁷ N/m mid-stroke).
pub(crate) fn random_actuator(r: &mut StdRng) -> Actuator {
    let series = r.random_bool(0.5).then(|| r.random_range(2e8..2e9));
    Actuator::new(
        r.random_range(0.8e9..1.8e9),
        [r.random_range(1e-3..4e-3), r.random_range(0.5e-3..3e-3)],
        [r.random_range(5e-6..5e-5), r.random_range(5e-6..5e-5)],
        series,
    )
    .unwrap()
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Struts {
    /// Massive legs, constant `k`, proportional `δ`.
    Massive,
    /// Massless legs, `k(L)` of a cylinder, `xi`.
    Fluid,
    /// Massive legs, `k(L)`, `xi`.
    Both,
}

/// The default geometry and stroke, a random payload, free joints, and `kind`'s legs.
pub(crate) fn platform(r: &mut StdRng, kind: Struts) -> Platform {
    let p = match kind {
        Struts::Massive => random_platform(r, true),
        Struts::Fluid | Struts::Both => {
            let d = Platform::default();
            let legs =
                d.legs().with_actuator(random_actuator(r)).unwrap().with_xi(r.random_range(0.002..0.006)).unwrap();
            d.with_payload(random_payload(r)).unwrap().with_legs(legs).unwrap()
        }
    };
    let p = match kind {
        Struts::Fluid => p,
        Struts::Massive | Struts::Both => {
            let legs = p.legs().with_mass(Some(random_leg_mass(r))).unwrap();
            p.with_legs(legs).unwrap()
        }
    };
    assert!(p.proportional_xi().is_some() && p.joints().is_free() && !p.is_ideal(), "{kind:?}");
    p
}

/// The default columns, the legs' (lengths and `k`) and the damping design.
fn columns() -> Vec<Column> {
    DEFAULT_COLUMNS.iter().copied().chain(Column::group(Group::Legs)).chain(Column::group(Group::Design)).collect()
}

/// `same_values` (the default columns to 1e-10), and the legs' columns bit for bit (`k(L)`
/// at the same lengths), the damping design (the kernel's closed form `ξ_req/ξ` against the
/// full analysis's search) to 1e-8.
fn same_row(a: &Row, b: &Row, frame: FrameChoice, how: &str) {
    same_values(a, b, frame, how);
    for col in Column::group(Group::Legs) {
        assert_eq!(a.value(col), b.value(col), "{} at pose {} ({how})", col.name(), b.pose_id);
    }
    match (a.value(Column::DAMPING_SCALE_REQ), b.value(Column::DAMPING_SCALE_REQ)) {
        (Value::Float64(Some(x)), Value::Float64(Some(y))) => {
            assert!((x - y).abs() <= 1e-8 * y.abs(), "damping_scale_req at pose {}: {x} vs {y}", b.pose_id);
        }
        (x, y) => assert_eq!(x, y, "damping_scale_req at pose {} ({how})", b.pose_id),
    }
}

/// The fast kernel pose by pose (`evaluate_id`, cold) and warm-started (`evaluate_ids`)
/// against the reference; returns the numbers of reachable and unreachable poses.
fn compare(p: &Platform, frame: FrameChoice, spec: &str) -> (usize, usize) {
    let g = Grid::parse(spec, p.home()).unwrap();
    let fast = Evaluator::new(p.clone(), frame, &columns());
    let full = Evaluator::reference(p.clone(), frame);
    assert!(fast.is_fast() && !full.is_fast());
    let mut warm = Vec::new();
    fast.evaluate_ids(&g, 0..g.pose_count(), &mut warm).unwrap();
    let mut counts = (0, 0);
    for id in 0..g.pose_count() {
        let b = full.evaluate_id(&g, id).unwrap();
        if b.reachable {
            counts.0 += 1;
        } else {
            counts.1 += 1;
        }
        same_row(&fast.evaluate_id(&g, id).unwrap(), &b, frame, "cold");
        same_row(&warm[id as usize], &b, frame, "warm");
    }
    counts
}

#[test]
fn fast_kernel_equals_the_full_analysis_with_massive_legs_and_fluid_stiffness() {
    let mut r = rng(140);
    for kind in [Struts::Massive, Struts::Fluid, Struts::Both] {
        for (case, frame) in
            [FrameChoice::Com, FrameChoice::Base, FrameChoice::Com, FrameChoice::Platform].into_iter().enumerate()
        {
            let p = platform(&mut r, kind);
            let (reachable, unreachable) = compare(&p, frame, GRIDS[case % 2]);
            assert!(reachable > 100 && unreachable > 50, "{kind:?}: {reachable} reachable, {unreachable} not");
        }
    }
    // the README's hydraulic struts with free joints and xi: the fast kernel serves them too
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/hydraulic-struts.toml");
    let h = Platform::from_path(path).unwrap();
    let p = h.clone().with_joints(Joints::default()).unwrap();
    let p = p.clone().with_legs(p.legs().with_xi(0.004).unwrap()).unwrap();
    for frame in [FrameChoice::Com, FrameChoice::Base] {
        let (reachable, unreachable) = compare(&p, frame, GRIDS[0]);
        assert!(reachable > 100 && unreachable > 50, "{reachable} reachable, {unreachable} not");
    }
}

#[test]
fn the_fast_kernel_serves_struts_only_with_free_joints() {
    let mut r = rng(141);
    let fast = |p: &Platform| Evaluator::new(p.clone(), FrameChoice::Com, &DEFAULT_COLUMNS).is_fast();
    for kind in [Struts::Massive, Struts::Fluid, Struts::Both] {
        let p = platform(&mut r, kind);
        assert!(fast(&p), "{kind:?}");
        assert!(Evaluator::new(p.clone(), FrameChoice::Base, &parse_columns("legs,design").unwrap()).is_fast());
        assert!(Evaluator::new(p.clone(), FrameChoice::Com, &parse_columns("modes").unwrap()).is_fast());
        // joint friction: not proportional, the general path (not for the design's search)
        let rubbing = p.clone().with_joints(random_joints(&mut r)).unwrap();
        assert!(rubbing.proportional_xi().is_none() && fast(&rubbing), "{kind:?}");
        let design = parse_columns("design").unwrap();
        assert!(!Evaluator::new(rubbing.clone(), FrameChoice::Com, &design).is_fast());
        // nor for the per-mode columns (Ball's screws need proportional damping)
        assert!(!Evaluator::new(rubbing, FrameChoice::Com, &parse_columns("modes").unwrap()).is_fast());
        // stiff joints with c_θ = ξk_θ: proportional; the design's closed form scales the
        // legs' dampers alone, so not with it
        let xi = p.proportional_xi().unwrap();
        let k: [f64; 6] = std::array::from_fn(|_| r.random_range(1e5..3e6));
        let joint = Joint::new("joints.base", k, k.map(|k| k * xi)).unwrap();
        let stiff = p.clone().with_joints(Joints::new(joint, Joint::default())).unwrap();
        assert!(stiff.proportional_xi().is_some() && fast(&stiff), "{kind:?}");
        assert!(!Evaluator::new(stiff, FrameChoice::Com, &design).is_fast());
    }
    // massive legs with non-proportional damping: the general path
    let np = random_platform(&mut r, false);
    let np = np.clone().with_legs(np.legs().with_mass(Some(random_leg_mass(&mut r))).unwrap()).unwrap();
    assert!(fast(&np));
    // k(L) with a constant δ: not proportional, the general path
    let d = Platform::default();
    let viscous = d.clone().with_legs(d.legs().with_actuator(random_actuator(&mut r)).unwrap()).unwrap();
    assert!(viscous.proportional_xi().is_none() && fast(&viscous));
    // but not for the design group's search
    assert!(!Evaluator::new(viscous, FrameChoice::Com, &parse_columns("design").unwrap()).is_fast());
}

/// The rows of the struts' platforms are the same bits on the scalar lanes as on this CPU's
/// instruction set: unreachable lanes (`k(L)` out of the stroke) poison no live lane.
#[test]
fn struts_rows_are_the_same_bits_on_every_instruction_set() {
    let mut r = rng(142);
    for kind in [Struts::Massive, Struts::Fluid, Struts::Both] {
        let p = platform(&mut r, kind);
        let g = Grid::parse(GRIDS[0], p.home()).unwrap();
        let n = g.pose_count();
        for frame in [FrameChoice::Com, FrameChoice::Base] {
            let simd = Evaluator::new(p.clone(), frame, &columns());
            let scalar = simd.clone().with_scalar_lanes();
            let rows = |ev: &Evaluator, ids: std::ops::Range<u64>| {
                let mut out = Vec::new();
                ev.evaluate_ids(&g, ids, &mut out).unwrap();
                out
            };
            let whole = rows(&simd, 0..n);
            assert!(whole == rows(&scalar, 0..n), "{kind:?} {}", frame.name());
            assert!(whole.iter().any(|r| !r.reachable) && whole.iter().any(|r| r.values.is_some()));
            for _ in 0..10 {
                let lo = r.random_range(0..n);
                let hi = r.random_range(lo..=n);
                assert!(rows(&simd, lo..hi) == whole[lo as usize..hi as usize], "{kind:?} {lo}..{hi}");
            }
            let coords: Vec<[f64; 6]> = (0..n).map(|id| g.coordinates_deg(id)).collect();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            simd.evaluate_table_deg(0, &coords, &mut a).unwrap();
            scalar.evaluate_table_deg(0, &coords, &mut b).unwrap();
            assert!(a == b, "{kind:?} {}", frame.name());
        }
    }
}

/// Without `legs.length_min`, a reachable pose can make a leg shorter than its upper body's
/// centre: the full analysis is an error there, and so is the fast kernel — the same error,
/// pose by pose, for ranges of ids and for tables.
#[test]
fn a_body_beyond_its_leg_is_the_reference_error() {
    let d = Platform::default();
    let lower = LegBody::new("legs.mass.lower", [8.0; 6], [0.2; 6], [0.15; 6]).unwrap();
    let upper = LegBody::new("legs.mass.upper", [4.0; 6], [0.58; 6], [0.08; 6]).unwrap();
    let legs = d.legs().with_stroke(None, Some(0.85)).unwrap().with_mass(Some(LegMass::new(lower, upper))).unwrap();
    let p = d.with_legs(legs).unwrap();
    let g = Grid::parse("x=-0.1:0.1:3,z=0.45:0.7:11,yaw=-20:20:9", p.home()).unwrap();
    let n = g.pose_count();
    let mut r = rng(143);
    for frame in [FrameChoice::Com, FrameChoice::Base] {
        let fast = Evaluator::new(p.clone(), frame, &DEFAULT_COLUMNS);
        let full = Evaluator::reference(p.clone(), frame);
        assert!(fast.is_fast());
        let mut failing = 0;
        for id in 0..n {
            match (fast.evaluate_id(&g, id), full.evaluate_id(&g, id)) {
                (Ok(a), Ok(b)) => same_values(&a, &b, frame, "cold"),
                (Err(a), Err(b)) => {
                    assert_eq!(a.to_string(), b.to_string(), "pose {id}");
                    assert!(a.to_string().contains("legs.mass.upper.com"), "{a}");
                    failing += 1;
                }
                (a, b) => panic!("pose {id}: fast {a:?}, full {b:?}"),
            }
        }
        assert!(failing > 10 && failing < n - 10, "{failing} of {n} poses fail");
        let run = |ev: &Evaluator, ids: std::ops::Range<u64>| {
            let mut out = Vec::new();
            ev.evaluate_ids(&g, ids, &mut out).map(|()| out).map_err(|e| e.to_string())
        };
        // random ranges, and ranges that start just after a failing pose, inside its
        // warm-start block (the fast kernel evaluates the block's earlier poses for the chain
        // only: their errors are not the range's)
        let after: Vec<(u64, u64)> = (0..n)
            .filter(|&id| full.evaluate_id(&g, id).is_err())
            .flat_map(|id| [(id + 1, n.min(id + 4)), (id + 1, n.min(id + 70))])
            .filter(|(lo, hi)| lo < hi)
            .collect();
        let random: Vec<(u64, u64)> = (0..30)
            .map(|_| {
                let lo = r.random_range(0..n);
                (lo, n.min(lo + r.random_range(0..40)))
            })
            .collect();
        let (mut ok, mut ok_after) = (0, 0);
        let after_count = after.len();
        for (k, (lo, hi)) in after.into_iter().chain(random).chain([(0, n)]).enumerate() {
            match (run(&fast, lo..hi), run(&full, lo..hi)) {
                (Ok(a), Ok(b)) => {
                    assert_eq!(a.len(), b.len());
                    a.iter().zip(&b).for_each(|(a, b)| same_values(a, b, frame, "warm"));
                    ok += 1;
                    ok_after += usize::from(k < after_count && lo % WARM_BLOCK != 0);
                }
                (a, b) => assert_eq!(a.err(), b.err(), "{lo}..{hi}"),
            }
        }
        assert!(
            ok > 10 && ok_after >= 3,
            "{ok} ranges without an error, {ok_after} just after a failing pose, {failing} failing poses"
        );
        let coords: Vec<[f64; 6]> = (0..n).map(|id| g.coordinates_deg(id)).collect();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let (ea, eb) = (fast.evaluate_table_deg(0, &coords, &mut a), full.evaluate_table_deg(0, &coords, &mut b));
        assert_eq!(ea.unwrap_err().to_string(), eb.unwrap_err().to_string());
        assert!(a.is_empty() && b.is_empty());
    }
}
