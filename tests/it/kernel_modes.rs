//! The `modes` column group on the fast kernel (all six `μᵢ²` by Jacobi rotations in lanes,
//! the damping ratios, the harmonic-screw pitches) against the full analysis: random
//! platforms, the default platform's grids in every frame, the examples' platforms made
//! proportional, massive legs and `k(L)`; pitches at symmetric poses (repeated `μ`); the
//! same bits on every instruction set.

use rand::RngExt;
use stewart_vib::{Column, Evaluator, FrameChoice, Grid, Group, Joints, Platform, Pose, Row, parse_columns};

use crate::common::{random_platform, rng};
use crate::kernel::same_values;
use crate::kernel_struts::{GRIDS, Struts, platform};

fn all() -> Vec<Column> {
    parse_columns("all").unwrap()
}

/// `ω·v / ω·ω` of a screw `(ω; v)`, written out here (not `screw_axis`).
fn pitch_of(s: &[f64; 6]) -> f64 {
    let ww = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
    (s[0] * s[3] + s[1] * s[4] + s[2] * s[5]) / ww
}

/// The default columns as `same_values`, and the mode columns: frequencies and damping
/// ratios to 1e-10 relative, pitches to 1e-10 relative (absolute `1e-10·length` near 0,
/// `length` the platform's size), `inf` exactly where the reference has it. Returns the
/// number of infinite pitches.
///
/// Where two `μ²` are close (relative gap `g` below 1e-6) but not equal, each screw of the pair
/// is ill-conditioned (rotated within the pair by `~ε/g`): there the pitch is compared to
/// `1e-10 + 1e-15/g` relative of the larger of the pair's pitches. (At exactly repeated
/// `μ`, where the platform's symmetry makes the pitch constant over the pair's plane,
/// `a_symmetric_pair_has_one_pitch` checks it; no such near-crossing was met on the grids
/// below, so the widened tolerance is a statement of what is checked rather than used.)
fn same_modes(a: &Row, b: &Row, frame: FrameChoice, length: f64, how: &str) -> usize {
    same_values(a, b, frame, how);
    let id = b.pose_id;
    let (Some(va), Some(vb)) = (&a.values, &b.values) else {
        assert_eq!(a.values.is_some(), b.values.is_some(), "pose {id}");
        return 0;
    };
    let (ma, mb) = (va.modes.as_ref().expect("fast modes"), vb.modes.as_ref().expect("reference modes"));
    let mut infinite = 0;
    for i in 0..6 {
        let (x, y) = (ma.frequencies_hz[i], mb.frequencies_hz[i]);
        assert!((x - y).abs() <= 1e-10 * y.abs(), "f{} at pose {id} ({how}): {x} vs {y}", i + 1);
        let (x, y) = (ma.damping_ratios[i], mb.damping_ratios[i]);
        assert!((x - y).abs() <= 1e-10 * y.abs(), "zeta{} at pose {id} ({how}): {x} vs {y}", i + 1);
        let (x, y) = (ma.pitches_m[i], mb.pitches_m[i]);
        if y.is_infinite() || x.is_infinite() {
            assert_eq!(x, y, "h{} at pose {id} ({how})", i + 1);
            infinite += 1;
            continue;
        }
        let f = &mb.frequencies_hz;
        let gap = [i.checked_sub(1), (i < 5).then_some(i + 1)]
            .into_iter()
            .flatten()
            .map(|k| (f[k] * f[k] - f[i] * f[i]).abs() / (f[i] * f[i]).max(f64::MIN_POSITIVE))
            .fold(f64::INFINITY, f64::min);
        let tol = if gap > 1e-6 { 1e-10 } else { 1e-10 + 1e-15 / gap };
        let scale = if gap > 1e-6 { y.abs() } else { mb.pitches_m.iter().fold(y.abs(), |m, h| m.max(h.abs())) };
        assert!(
            (x - y).abs() <= tol * scale.max(length),
            "h{} at pose {id} ({how}, {}): {x} vs {y}, relative gap to the next μ² {gap:e}",
            i + 1,
            frame.name()
        );
    }
    infinite
}

/// All columns from the fast kernel, pose by pose (cold) and warm-started, against the
/// reference over a grid; returns (reachable poses, infinite pitches).
fn compare(p: &Platform, frame: FrameChoice, spec: &str) -> (usize, usize) {
    let g = Grid::parse(spec, p.home()).unwrap();
    let fast = Evaluator::new(p.clone(), frame, &all());
    let full = Evaluator::reference(p.clone(), frame);
    assert!(fast.is_fast() && !full.is_fast());
    let length = p.home().position.z.abs().max(1e-3);
    let mut warm = Vec::new();
    fast.evaluate_ids(&g, 0..g.pose_count(), &mut warm).unwrap();
    let (mut reachable, mut infinite) = (0, 0);
    for id in 0..g.pose_count() {
        let b = full.evaluate_id(&g, id).unwrap();
        reachable += usize::from(b.reachable);
        infinite += same_modes(&fast.evaluate_id(&g, id).unwrap(), &b, frame, length, "cold");
        same_modes(&warm[id as usize], &b, frame, length, "warm");
    }
    (reachable, infinite)
}

#[test]
fn mode_columns_from_the_fast_kernel_equal_the_full_analysis() {
    let p = Platform::default();
    for frame in [FrameChoice::Com, FrameChoice::Base, FrameChoice::Platform] {
        let (n, _) = compare(&p, frame, "x=-0.25:0.25:5,y=-0.25:0.25:5,z=0.5:0.75:3,roll=-10:10:3,yaw=-30:30:3");
        assert!(n > 50, "{n} reachable poses compared");
    }
    let mut r = rng(160);
    for _ in 0..4 {
        let p = random_platform(&mut r, true);
        compare(&p, FrameChoice::Com, "x=-0.05:0.05:4,y=-0.05:0.05:4,pitch=-5:5:3,yaw=-20:20:4");
    }
    for kind in [Struts::Massive, Struts::Fluid, Struts::Both] {
        for (case, frame) in [FrameChoice::Com, FrameChoice::Base].into_iter().enumerate() {
            let p = platform(&mut r, kind);
            let (n, _) = compare(&p, frame, GRIDS[case]);
            assert!(n > 100, "{kind:?}: {n} reachable");
        }
    }
}

/// The examples' platforms with free joints and `legs.xi` (proportional damping: the fast
/// kernel's case; the hydraulic struts keep their massive legs and `k(L)`), over grids of
/// ±10 % of their home height about the home pose.
#[test]
fn mode_columns_equal_the_full_analysis_on_the_examples() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 4, "{names:?}");
    for path in names {
        // unloaded: the SIMD kernel does not serve a loaded platform
        let p = Platform::from_path(&path).unwrap().with_joints(Joints::default()).unwrap().with_load(None);
        let p = p.clone().with_legs(p.legs().with_xi(0.004).unwrap()).unwrap();
        let h = p.home().position;
        let a = 0.1 * h.z.abs();
        let spec = format!(
            "x={}:{}:5,y={}:{}:3,z={}:{}:3,roll=-3:3:3,yaw=-10:10:3",
            h.x - a,
            h.x + a,
            h.y - a,
            h.y + a,
            h.z - a / 2.0,
            h.z + a / 2.0
        );
        for frame in [FrameChoice::Com, FrameChoice::Base] {
            let (n, _) = compare(&p, frame, &spec);
            assert!(n > 20, "{}: {n} reachable poses", path.display());
        }
    }
}

/// At a symmetric pose of a 3-fold symmetric platform `μ` comes in exactly repeated pairs,
/// whose screws are any basis of a plane: the pitch is the same for every screw of that
/// plane (checked on the reference's screws, combined at many angles), so the fast kernel's
/// pitch (of whatever basis its rotations reach) must be that one value. Pure
/// translations (`inf`) where the reference has them.
#[test]
fn a_symmetric_pair_has_one_pitch() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/symmetric-6-6.toml");
    let sym = Platform::from_path(dir).unwrap().with_joints(Joints::default()).unwrap();
    let sym = sym.clone().with_legs(sym.legs().with_xi(0.004).unwrap()).unwrap();
    let (mut pairs, mut infinite) = (0, 0);
    for p in [Platform::default(), sym] {
        let home = *p.home();
        let length = home.position.z.abs();
        for dz in [-0.05, 0.0, 0.03] {
            for yaw in [0.0, 7.0] {
                let c = home.to_array_deg();
                let pose = Pose::from_array_deg(&[c[0], c[1], c[2] + dz * length, c[3], c[4], c[5] + yaw]);
                let a = p.analyze(&pose, FrameChoice::Com).unwrap();
                let mu2 = a.modes.mu_squared;
                for i in 0..5 {
                    if (mu2[i + 1] - mu2[i]).abs() > 1e-9 * mu2[i + 1] {
                        continue;
                    }
                    pairs += 1;
                    let s = &a.modes.screws;
                    let h0 = pitch_of(&std::array::from_fn(|r| s[(r, i)]));
                    for k in 0..24 {
                        let t = f64::from(k) * std::f64::consts::PI / 24.0;
                        let comb: [f64; 6] = std::array::from_fn(|r| t.cos() * s[(r, i)] + t.sin() * s[(r, i + 1)]);
                        let h = pitch_of(&comb);
                        assert!((h - h0).abs() <= 1e-10 * h0.abs().max(length), "pair {i}, angle {t}: {h} vs {h0}");
                    }
                }
                for frame in [FrameChoice::Com, FrameChoice::Base] {
                    let fast = Evaluator::new(p.clone(), frame, &all());
                    let full = Evaluator::reference(p.clone(), frame);
                    let (x, y) = (fast.evaluate(0, &pose).unwrap(), full.evaluate(0, &pose).unwrap());
                    infinite += same_modes(&x, &y, frame, length, "symmetric");
                }
            }
        }
    }
    // the symmetric poses have pure translations (heave), where both report `inf`
    assert!(pairs >= 8 && infinite > 0, "{pairs} repeated pairs, {infinite} infinite pitches");
}

/// Rows with the mode columns are the same bits on the scalar lanes as on this CPU's
/// instruction set, warm-started over any split and as a table, with unreachable lanes.
#[test]
fn mode_rows_are_the_same_bits_on_every_instruction_set() {
    let mut r = rng(161);
    let platforms = [Platform::default(), platform(&mut r, Struts::Both), platform(&mut r, Struts::Massive)];
    for p in platforms {
        let g = Grid::parse(GRIDS[0], p.home()).unwrap();
        let n = g.pose_count();
        let simd = Evaluator::new(p.clone(), FrameChoice::Base, &all());
        let scalar = simd.clone().with_scalar_lanes();
        let rows = |ev: &Evaluator, ids: std::ops::Range<u64>| {
            let mut out = Vec::new();
            ev.evaluate_ids(&g, ids, &mut out).unwrap();
            out
        };
        let whole = rows(&simd, 0..n);
        assert!(whole == rows(&scalar, 0..n));
        assert!(whole.iter().any(|r| !r.reachable));
        assert!(whole.iter().any(|r| r.values.as_ref().is_some_and(|v| v.modes.is_some())));
        for _ in 0..5 {
            let lo = r.random_range(0..n);
            let hi = r.random_range(lo..=n);
            assert!(rows(&simd, lo..hi) == whole[lo as usize..hi as usize], "{lo}..{hi}");
        }
        let coords: Vec<[f64; 6]> = (0..n).map(|id| g.coordinates_deg(id)).collect();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        simd.evaluate_table_deg(0, &coords, &mut a).unwrap();
        scalar.evaluate_table_deg(0, &coords, &mut b).unwrap();
        assert!(a == b);
        // the mode values do not depend on the warm start: cold rows carry the same
        for (w, c) in whole.iter().zip(&a) {
            let m = |r: &Row| r.values.as_ref().and_then(|v| v.modes.clone());
            assert!(m(w) == m(c), "pose {}", w.pose_id);
        }
    }
    // the default columns alone: no mode values computed
    let ev = Evaluator::new(Platform::default(), FrameChoice::Com, &parse_columns("default,legs").unwrap());
    let row = ev.evaluate(0, Platform::default().home()).unwrap();
    assert!(row.values.unwrap().modes.is_none());
    assert!(Column::group(Group::Modes).count() == 18);
}
