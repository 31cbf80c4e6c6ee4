//! Singular poses: flagged, `μ_min = 0`, never NaN.

use stewart_vib::nalgebra::Vector3;
use stewart_vib::{Column, DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Legs, Payload, Platform, Pose, Value};

/// The default geometry without a stroke. At the flat pose (platform in the base plane,
/// z = 0) its six legs lie in one plane and `W` has rank 3 exactly (no stiffness against
/// z translation, roll or pitch).
fn flat_at_zero() -> Platform {
    let d = Platform::default();
    let payload = Payload::new(50.0, Vector3::new(0.0, 0.0, 0.05), d.payload().inertia()).unwrap();
    let legs = Legs::new([2e7; 6], [8e4; 6], None, None).unwrap();
    Platform::new("flat", *d.base_joints(), *d.platform_joints(), payload, legs, *d.home()).unwrap()
}

#[test]
fn a_singular_pose_is_flagged_without_nan() {
    let p = flat_at_zero();
    let flat = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let a = p.analyze(&flat, FrameChoice::Com).unwrap();
    assert!(a.singular, "condition number {}", a.condition_number);
    assert_eq!(a.modes.mu_squared[0], 0.0);
    assert!(a.modes.frequencies_rad_s.iter().all(|f| f.is_finite()));
    assert_eq!(a.overdamping.xi_req_s, None);
    assert_eq!(a.overdamping.margin, Some(-4.0));
    assert!(!a.overdamping.overdamped);
    assert!(a.damped.eigenvalues.iter().all(|l| l.re.is_finite() && l.im.is_finite()));
    let row = Evaluator::reference(p.clone(), FrameChoice::Com).evaluate(0, &Pose::default()).unwrap();
    for c in Column::all() {
        if let Value::Float64(Some(v)) = row.value(c) {
            assert!(!v.is_nan(), "{} is NaN", c.name());
        }
    }
    assert_eq!(row.value(Column::XI_REQ), Value::Float64(None));
    assert_eq!(row.value(Column::SINGULAR), Value::Boolean(Some(true)));
    // and the ordinary default platform is not singular at home
    let d = Platform::default();
    assert!(!d.analyze(d.home(), FrameChoice::Com).unwrap().singular);
}

#[test]
fn no_nan_anywhere_on_a_grid_and_nulls_exactly_on_unreachable_poses() {
    let p = Platform::default();
    let g = Grid::parse("x=-0.3:0.3:9,y=-0.3:0.3:9,z=0.45:0.8:5,yaw=-40:40:3", p.home()).unwrap();
    let ev = Evaluator::reference(p, FrameChoice::Com);
    let (mut reach, mut unreach) = (0, 0);
    for id in 0..g.pose_count() {
        let row = ev.evaluate_id(&g, id).unwrap();
        for c in DEFAULT_COLUMNS {
            match row.value(c) {
                Value::Float64(Some(v)) => assert!(!v.is_nan(), "pose {id}: {} is NaN", c.name()),
                Value::Float64(None) | Value::Boolean(None) => {
                    assert!(!row.reachable && c.nullable(), "pose {id}: {} null", c.name());
                }
                _ => {}
            }
        }
        if row.reachable { reach += 1 } else { unreach += 1 }
    }
    assert!(reach > 10 && unreach > 10, "{reach} reachable, {unreach} not");
}
