//! The public API as a dependent crate meets it: the reproducers of ways around validation
//! (each once gave a panic, a stale cache or a wrong number) now get an error or cannot be
//! written; the compile-time half is in the `compile_fail` doctests of `Legs`, `Platform`,
//! `Payload`, `Grid` and `Shard`.

use stewart_vib::{Column, DEFAULT_COLUMNS, Error, Evaluator, FrameChoice, Grid, Mat3, Payload, Platform, Pose, Shard};

fn field_of(e: &Error) -> &str {
    match e {
        Error::Invalid { field, .. } => field,
        other => panic!("not an Invalid error: {other:?}"),
    }
}

/// A new payload inertia reaches every path: the full analysis and the fast evaluator give
/// the same f_min (a stale principal-axes cache once made them 80.452 vs 80.585 Hz), and it
/// differs from the old platform's.
#[test]
fn a_new_payload_reaches_the_analysis_and_the_evaluator() {
    let p = Platform::default();
    let old = p.payload().clone();
    let inertia = old.inertia() + Mat3::new(0.4, 0.1, 0.0, 0.1, 0.2, 0.05, 0.0, 0.05, 0.3);
    let payload = Payload::new(old.mass(), old.com(), inertia).unwrap();
    let q = p.clone().with_payload(payload).unwrap();
    let pose = Pose::from_xyz_rpy_deg(0.03, -0.02, 0.61, 2.0, -1.0, 4.0);
    let full = q.analyze(&pose, FrameChoice::Com).unwrap().modes.frequencies_hz()[0];
    let ev = Evaluator::new(q.clone(), FrameChoice::Com, &DEFAULT_COLUMNS);
    assert!(ev.is_fast());
    let row = ev.evaluate(0, &pose).unwrap();
    let fast = row.values.as_ref().unwrap().f_min_hz.unwrap();
    assert!((full - fast).abs() <= 1e-10 * full, "analysis {full} Hz, evaluator {fast} Hz");
    let before = p.analyze(&pose, FrameChoice::Com).unwrap().modes.frequencies_hz()[0];
    assert!((before - full).abs() > 1e-3, "the inertia change must move f_min ({before} vs {full})");
    assert_eq!(q.payload().inertia(), inertia);
}

/// Negative stiffness, negative damping or an inverted stroke through the builders are
/// errors naming the field (a negative stiffness once gave `Ok` and f_min 0).
#[test]
fn legs_builders_validate() {
    let legs = Platform::default().legs().clone();
    let mut k = *legs.stiffness().unwrap();
    k[0] = -1.0;
    assert_eq!(field_of(&legs.with_stiffness(k).unwrap_err()), "legs.stiffness[0]");
    let mut d = *legs.damping().unwrap();
    d[3] = f64::NAN;
    assert_eq!(field_of(&legs.with_damping(d).unwrap_err()), "legs.damping[3]");
    assert_eq!(field_of(&legs.with_stroke(Some(0.9), Some(0.5)).unwrap_err()), "legs.length_min");
    // valid changes apply
    let softer = legs.with_stiffness([1e7; 6]).unwrap();
    assert_eq!(softer.stiffness(), Some(&[1e7; 6]));
    assert_eq!(softer.damping(), legs.damping());
}

/// A platform changed through `with_legs` is checked as a whole: a stroke that leaves the
/// home pose outside it is an error, not a platform that cannot stand at home.
#[test]
fn platform_builders_check_the_home_pose() {
    let p = Platform::default();
    let short = p.legs().with_stroke(Some(0.1), Some(0.2)).unwrap();
    let e = p.clone().with_legs(short).unwrap_err();
    assert_eq!(field_of(&e), "home");
    assert!(e.to_string().contains("outside its stroke"), "{e}");
    let renamed = p.clone().with_name("renamed");
    assert_eq!(renamed.name(), "renamed");
    assert_eq!(renamed.legs(), p.legs());
}

/// Shards, grids and columns out of range are errors or `None`, never a panic
/// (`Shard { index: 0, count: 4 }.range()` once underflowed; a zero count divided by zero;
/// the seventh coordinate column indexed out of bounds).
#[test]
fn shards_grids_and_columns_out_of_range() {
    for (k, n) in [(0, 4), (5, 4), (1, 0)] {
        assert_eq!(field_of(&Shard::new(k, n).unwrap_err()), "shard", "{k}/{n}");
    }
    let home = *Platform::default().home();
    assert!(Grid::parse("x=0:1:0", &home).unwrap_err().to_string().contains("count must be >= 1"));
    assert_eq!(Column::coordinate(6), None);
    assert_eq!(Column::coordinate(5).map(Column::name), Some("yaw_deg"));
}

/// The named unit forms agree: degrees in, degrees out, radians in between.
#[test]
fn degree_and_radian_forms_agree() {
    let deg = [0.01, -0.02, 0.6, 3.0, -4.0, 25.0];
    let p = Pose::from_array_deg(&deg);
    let rad = p.to_array_rad();
    for i in 0..3 {
        assert_eq!(rad[i], deg[i]);
    }
    for i in 3..6 {
        assert!((rad[i] - deg[i].to_radians()).abs() < 1e-15, "{i}");
    }
    let back = p.to_array_deg();
    for i in 0..6 {
        assert!((back[i] - deg[i]).abs() < 1e-12, "{i}: {} vs {}", back[i], deg[i]);
    }
    assert_eq!(
        Pose::try_from_array_rad(rad).unwrap(),
        Pose::from_xyz_rpy(rad[0], rad[1], rad[2], rad[3], rad[4], rad[5])
    );
    assert_eq!(p, Pose::from_xyz_rpy_deg(deg[0], deg[1], deg[2], deg[3], deg[4], deg[5]));
    // a grid's coordinates are degrees, its poses radians
    let g = Grid::parse("yaw=-10:10:3", &Pose::from_xyz_rpy(0.0, 0.0, 0.6, 0.0, 0.0, 0.0)).unwrap();
    assert_eq!(g.coordinates_deg(2)[5], 10.0);
    assert!((g.pose(2).to_array_rad()[5] - 10f64.to_radians()).abs() < 1e-15);
    let poses: Vec<_> = g.poses().collect();
    assert_eq!(poses.len() as u64, g.pose_count());
    assert!(poses.iter().all(|&(id, pose)| pose == g.pose(id)));
}
