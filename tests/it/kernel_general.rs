//! The fast kernel's general path — constant leg dampers that are not proportional to the
//! stiffness, free joints: the 12 damped eigenvalues in SIMD lanes by a QR iteration —
//! against the full analysis (faer), pose by pose and warm-started, on random platforms,
//! massive legs and a cylinder's `k(L)`; its over-damping verdict against an independent
//! scan of Duffin's condition and the design group's search; the same bits on every
//! instruction set.

use rand::RngExt;
use stewart_vib::nalgebra::Matrix6;
use stewart_vib::{DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Joint, Joints, Platform, Row};

use crate::common::{random_platform, rng};
use crate::kernel::same_values;
use crate::kernel_struts::random_actuator;
use crate::struts::{random_joints, random_leg_mass};

const GRID: &str = "x=-0.3:0.3:7,y=-0.1:0.1:3,z=0.55:0.7:3,roll=-5:5:3,yaw=-25:25:5";

/// `p` with every leg's `δ` times `scale`.
fn damped(p: &Platform, scale: f64) -> Platform {
    let legs = p.legs().with_damping(p.legs().damping().unwrap().map(|d| d * scale)).unwrap();
    p.clone().with_legs(legs).unwrap()
}

/// The general path, cold and warm, against the reference on `spec`; returns the rows of
/// the reference.
fn compare(p: &Platform, frame: FrameChoice, spec: &str) -> Vec<Row> {
    let g = Grid::parse(spec, p.home()).unwrap();
    let fast = Evaluator::new(p.clone(), frame, &DEFAULT_COLUMNS);
    let full = Evaluator::reference(p.clone(), frame);
    assert!(fast.is_fast());
    let mut warm = Vec::new();
    fast.evaluate_ids(&g, 0..g.pose_count(), &mut warm).unwrap();
    let mut out = Vec::new();
    for id in 0..g.pose_count() {
        let b = full.evaluate_id(&g, id).unwrap();
        same_values(&fast.evaluate_id(&g, id).unwrap(), &b, frame, "cold");
        same_values(&warm[id as usize], &b, frame, "warm");
        out.push(b);
    }
    out
}

#[test]
fn general_path_equals_the_full_analysis() {
    let mut r = rng(150);
    let mut overdamped = 0;
    let mut reachable = 0;
    for case in 0..6 {
        // light dampers, and heavy ones that over-damp part of the grid
        let p = damped(&random_platform(&mut r, false), if case % 2 == 0 { 1.0 } else { r.random_range(5.0..15.0) });
        let frame = [FrameChoice::Com, FrameChoice::Base, FrameChoice::Platform][case % 3];
        let rows = compare(&p, frame, GRID);
        reachable += rows.iter().filter(|r| r.reachable).count();
        overdamped += rows.iter().filter(|r| r.values.as_ref().is_some_and(|v| v.overdamped)).count();
    }
    assert!(reachable > 500 && overdamped > 50, "{reachable} reachable, {overdamped} over-damped");
}

#[test]
fn general_path_equals_the_full_analysis_with_massive_legs_and_fluid_stiffness() {
    let mut r = rng(151);
    // massive legs, unequal dampers
    let p = random_platform(&mut r, false);
    let p = p.clone().with_legs(p.legs().with_mass(Some(random_leg_mass(&mut r))).unwrap()).unwrap();
    compare(&p, FrameChoice::Com, GRID);
    // k(L) with a constant δ, massless and massive legs
    let d = Platform::default();
    let fluid = d.clone().with_legs(d.legs().with_actuator(random_actuator(&mut r)).unwrap()).unwrap();
    compare(&fluid, FrameChoice::Base, GRID);
    let both = fluid.clone().with_legs(fluid.legs().with_mass(Some(random_leg_mass(&mut r))).unwrap()).unwrap();
    compare(&both, FrameChoice::Com, GRID);
    // the README's hydraulic struts (k(L), massive cylinders and rods) without joint friction
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/hydraulic-struts.toml");
    let h = Platform::from_path(path).unwrap().with_joints(Joints::default()).unwrap();
    let rows = compare(&h, FrameChoice::Com, GRID);
    assert!(rows.iter().filter(|r| r.reachable).count() > 100);
}

/// Joint stiffness and friction in the lanes: random joints on random platforms (light
/// and heavy leg dampers, massive legs), the README's hydraulic struts as they are (joint
/// friction, `k(L)`, massive cylinders and rods), and stiff joints with `c_θ = ξk_θ` on
/// proportional legs (the closed form with the joints' terms in `K`).
#[test]
fn general_path_equals_the_full_analysis_with_joint_stiffness_and_friction() {
    let mut r = rng(154);
    for case in 0..4 {
        let p = damped(&random_platform(&mut r, case % 2 == 0), if case < 2 { 1.0 } else { 10.0 });
        let p = if case == 3 {
            p.clone().with_legs(p.legs().with_mass(Some(random_leg_mass(&mut r))).unwrap()).unwrap()
        } else {
            p
        };
        let p = p.with_joints(random_joints(&mut r)).unwrap();
        assert!(p.proportional_xi().is_none());
        compare(&p, [FrameChoice::Com, FrameChoice::Base][case % 2], GRID);
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/hydraulic-struts.toml");
    let h = Platform::from_path(path).unwrap();
    assert!(!h.joints().is_free() && h.proportional_xi().is_none());
    let rows = compare(&h, FrameChoice::Com, GRID);
    assert!(rows.iter().filter(|r| r.reachable).count() > 100);
    // proportional legs and joints: the closed form with the joints in K
    let p = random_platform(&mut r, true);
    let xi = p.proportional_xi().unwrap();
    let k: [f64; 6] = std::array::from_fn(|_| r.random_range(1e5..3e6));
    let kp: [f64; 6] = std::array::from_fn(|_| r.random_range(1e5..3e6));
    let joints = Joints::new(
        Joint::new("joints.base", k, k.map(|k| k * xi)).unwrap(),
        Joint::new("joints.platform", kp, kp.map(|k| k * xi)).unwrap(),
    );
    let stiff = p.with_joints(joints).unwrap();
    assert!(stiff.proportional_xi().is_some());
    for frame in [FrameChoice::Com, FrameChoice::Platform] {
        compare(&stiff, frame, GRID);
    }
}

/// Whether `Q(σ) = σ²N + σD + K` is negative definite at some σ of a fine logarithmic scan
/// of `(−10⁶, −10⁻²)` 1/s: Duffin's condition for over-damping, found without eigenvalues.
fn scan_overdamped(k: &Matrix6<f64>, d: &Matrix6<f64>, n: &Matrix6<f64>) -> bool {
    (0..=8000).any(|i| {
        let sigma = -(10f64.powf(-2.0 + 8.0 * f64::from(i) / 8000.0));
        (-(n * (sigma * sigma) + d * sigma + k)).cholesky().is_some()
    })
}

/// The general path's `overdamped` equals an independent scan of Duffin's condition, and
/// the design group's search (`damping_scale_req` below 1 iff over-damped) except at poses
/// on the boundary (`|damping_scale_req − 1| ≤ 1e-3`, counted: few).
#[test]
fn general_overdamped_agrees_with_a_scan_of_duffins_condition() {
    let mut r = rng(152);
    let (mut over, mut under, mut boundary) = (0, 0, 0);
    for t in 0..3 {
        let p = damped(&random_platform(&mut r, false), r.random_range(1.0..2.5));
        // joint friction in one of them
        let p = if t == 2 { p.with_joints(random_joints(&mut r)).unwrap() } else { p };
        let g = Grid::parse("x=-0.3:0.3:9,y=-0.2:0.2:5,yaw=-25:25:5", p.home()).unwrap();
        let fast = Evaluator::new(p.clone(), FrameChoice::Com, &DEFAULT_COLUMNS);
        let full = Evaluator::reference(p.clone(), FrameChoice::Com);
        let mut rows = Vec::new();
        fast.evaluate_ids(&g, 0..g.pose_count(), &mut rows).unwrap();
        for row in rows.iter().filter(|r| r.reachable) {
            let verdict = row.values.as_ref().unwrap().overdamped;
            let pose = stewart_vib::Pose::from_array_deg(&row.coordinates_deg);
            let m = p.matrices(&pose, FrameChoice::Base).unwrap();
            let scale = full.evaluate_id(&g, row.pose_id).unwrap().values.unwrap().damping_scale_req.unwrap();
            if (scale - 1.0).abs() <= 1e-3 {
                boundary += 1;
                continue;
            }
            let id = row.pose_id;
            assert_eq!(verdict, scale < 1.0, "pose {id}: overdamped {verdict}, damping_scale_req {scale}");
            assert_eq!(verdict, scan_overdamped(&m.stiffness, &m.damping, &m.inertia), "pose {id}: the scan");
            if verdict {
                over += 1;
            } else {
                under += 1;
            }
        }
    }
    assert!(over > 30 && under > 30 && boundary <= (over + under) / 50, "{over} over, {under} under, {boundary} at 1");
}

/// The general path's rows are the same bits on the scalar lanes as on this CPU's
/// instruction set, for any split of the ids.
#[test]
fn general_rows_are_the_same_bits_on_every_instruction_set() {
    let mut r = rng(153);
    let p = damped(&random_platform(&mut r, false), 8.0);
    let g = Grid::parse(GRID, p.home()).unwrap();
    let n = g.pose_count();
    for frame in [FrameChoice::Com, FrameChoice::Base] {
        let simd = Evaluator::new(p.clone(), frame, &DEFAULT_COLUMNS);
        let scalar = simd.clone().with_scalar_lanes();
        let rows = |ev: &Evaluator, ids: std::ops::Range<u64>| {
            let mut out = Vec::new();
            ev.evaluate_ids(&g, ids, &mut out).unwrap();
            out
        };
        let whole = rows(&simd, 0..n);
        assert!(whole == rows(&scalar, 0..n), "{}", frame.name());
        for _ in 0..10 {
            let lo = r.random_range(0..n);
            let hi = r.random_range(lo..=n);
            assert!(rows(&scalar, lo..hi) == whole[lo as usize..hi as usize], "{lo}..{hi}");
        }
    }
}
