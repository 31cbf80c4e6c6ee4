//! Every bad input gives a typed error naming the field and the value, never a panic.

use stewart_vib::{Error, Grid, Platform, Pose, Shard, parse_columns};

const GOOD: &str = r#"
name = "explicit"
[geometry]
base_joints = [[0.49, -0.087, 0.0], [0.49, 0.087, 0.0], [-0.17, 0.47, 0.0], [-0.32, 0.38, 0.0], [-0.32, -0.38, 0.0], [-0.17, -0.47, 0.0]]
platform_joints = [[0.19, -0.23, 0.0], [0.19, 0.23, 0.0], [0.1, 0.28, 0.0], [-0.29, 0.05, 0.0], [-0.29, -0.05, 0.0], [0.1, -0.28, 0.0]]
[payload]
mass = 50.0
com = [0.0, 0.0, 0.05]
inertia = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.5]]
[legs]
stiffness = 2.0e7
damping = 8.0e4
length_min = 0.55
length_max = 0.85
[home]
position = [0.0, 0.0, 0.6]
rpy_deg = [0.0, 0.0, 0.0]
"#;

/// A cylinder on the legs, appended after the file (its table is `[legs.actuator]`).
const ACTUATOR: &str =
    "\n[legs.actuator]\nbulk_modulus = 1.5e9\nareas = [2.0e-3, 1.2e-3]\ndead_volumes = [2.0e-5, 2.0e-5]\n";

/// Leg bodies, appended after the file.
const MASS: &str = "\n[legs.mass]\nlower = { mass = 0.1, com = 0.025, inertia = 2e-5 }\nupper = { mass = 0.1, com = 0.025, inertia = 2e-5 }\n";

fn with(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "test bug: {from:?} not in the file");
    GOOD.replacen(from, to, 1)
}

#[test]
fn the_good_file_parses_and_round_trips() {
    let p = Platform::from_toml_str(GOOD).unwrap();
    let back = Platform::from_json_str(&p.to_json()).unwrap();
    assert_eq!(p, back);
    let toml_back = Platform::from_toml_str(&toml::to_string(&p.to_file()).unwrap()).unwrap();
    assert_eq!(p, toml_back);
}

#[test]
fn every_bad_platform_file_names_its_field_and_value() {
    let cases: Vec<(&str, String, &[&str])> = vec![
        (
            "five base joints",
            with("[[0.49, -0.087, 0.0], [0.49, 0.087, 0.0], ", "[[0.49, 0.087, 0.0], "),
            &["geometry.base_joints", "5 joints"],
        ),
        ("a joint with two coordinates", with("[0.19, -0.23, 0.0]", "[0.19, -0.23]"), &["TOML", "line"]),
        ("NaN coordinate", with("[0.19, -0.23, 0.0]", "[nan, -0.23, 0.0]"), &["geometry.platform_joints[0][0]", "NaN"]),
        ("infinite mass", with("mass = 50.0", "mass = inf"), &["payload.mass", "inf"]),
        ("zero mass", with("mass = 50.0", "mass = 0.0"), &["payload.mass", "got 0"]),
        ("negative mass", with("mass = 50.0", "mass = -3.0"), &["payload.mass", "-3"]),
        (
            "asymmetric inertia",
            with("[[2.0, 0.0, 0.0], [0.0, 2.0", "[[2.0, 0.5, 0.0], [0.0, 2.0"),
            &["payload.inertia", "symmetric", "0.5"],
        ),
        (
            "indefinite inertia",
            with("[0.0, 0.0, 3.5]", "[0.0, 0.0, -3.5]"),
            &["payload.inertia", "positive definite", "-3.5"],
        ),
        ("unrealisable inertia", with("[0.0, 0.0, 3.5]", "[0.0, 0.0, 4.5]"), &["payload.inertia", "triangle", "4.5"]),
        ("zero stiffness", with("stiffness = 2.0e7", "stiffness = 0.0"), &["legs.stiffness[0]", "> 0"]),
        (
            "one negative stiffness of six",
            with("stiffness = 2.0e7", "stiffness = [2e7, 2e7, -1e7, 2e7, 2e7, 2e7]"),
            &["legs.stiffness[2]", "-10000000"],
        ),
        (
            "five stiffnesses",
            with("stiffness = 2.0e7", "stiffness = [2e7, 2e7, 2e7, 2e7, 2e7]"),
            &["legs.stiffness", "5 values"],
        ),
        ("negative damping", with("damping = 8.0e4", "damping = -1.0"), &["legs.damping[0]", "-1"]),
        ("stroke min above max", with("length_min = 0.55", "length_min = 0.9"), &["legs.length_min", "0.9", "0.85"]),
        ("stroke min equal to max", with("length_min = 0.55", "length_min = 0.85"), &["legs.length_min", "0.85"]),
        ("zero-length leg", with("[0.19, -0.23, 0.0]", "[0.49, -0.087, -0.6]"), &["leg 1", "zero length"]),
        ("unknown key", with("mass = 50.0", "mass = 50.0\ncolour = \"red\""), &["unknown field", "colour", "line"]),
        ("unknown section", format!("{GOOD}\n[extra]\nx = 1\n"), &["unknown field", "extra"]),
        ("TOML syntax error", with("mass = 50.0", "mass = = 50.0"), &["TOML", "line 7, column 8", "expected nothing"]),
        (
            "both geometry forms",
            with(
                "[payload]",
                "[geometry.symmetric]\nbase_radius = 0.5\nplatform_radius = 0.3\nbase_gap_deg = 20\nplatform_gap_deg = 20\n[payload]",
            ),
            &["geometry", "not both"],
        ),
        ("NaN home", with("position = [0.0, 0.0, 0.6]", "position = [0.0, nan, 0.6]"), &["home.position[1]", "NaN"]),
        (
            "six base joints at one point",
            with(
                "base_joints = [[0.49, -0.087, 0.0], [0.49, 0.087, 0.0], [-0.17, 0.47, 0.0], [-0.32, 0.38, 0.0], [-0.32, -0.38, 0.0], [-0.17, -0.47, 0.0]]",
                "base_joints = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]",
            ),
            &["geometry:", "cannot hold the platform at the home pose", "geometry.base_joints", "got mu_max/mu_min = "],
        ),
        (
            "six parallel legs at home",
            with(
                "platform_joints = [[0.19, -0.23, 0.0], [0.19, 0.23, 0.0], [0.1, 0.28, 0.0], [-0.29, 0.05, 0.0], [-0.29, -0.05, 0.0], [0.1, -0.28, 0.0]]",
                "platform_joints = [[0.49, -0.087, 0.0], [0.49, 0.087, 0.0], [-0.17, 0.47, 0.0], [-0.32, 0.38, 0.0], [-0.32, -0.38, 0.0], [-0.17, -0.47, 0.0]]",
            ),
            &["geometry:", "cannot hold the platform", "position [0, 0, 0.6] m"],
        ),
        (
            "home above the stroke",
            with("position = [0.0, 0.0, 0.6]", "position = [0.0, 0.0, 2.0]"),
            &["home:", "leg 1 is 2.0", "outside its stroke", "legs.length_max 0.85 m", "got position [0, 0, 2] m"],
        ),
        (
            "home below the stroke",
            with("length_min = 0.55", "length_min = 0.7"),
            &["home:", "leg 1 is 0.6", "legs.length_min 0.7 m"],
        ),
        // real struts and joints
        ("both stiffness and a cylinder", format!("{GOOD}{ACTUATOR}"), &["legs.stiffness", "not both"]),
        (
            "neither stiffness nor a cylinder",
            with("stiffness = 2.0e7\n", ""),
            &["legs.stiffness", "missing", "[legs.actuator]"],
        ),
        (
            "a cylinder without a stroke",
            with("stiffness = 2.0e7\n", "").replace("length_min = 0.55\n", "") + ACTUATOR,
            &["legs.actuator", "length_min"],
        ),
        (
            "a zero dead volume",
            with("stiffness = 2.0e7\n", "") + &ACTUATOR.replace("[2.0e-5, 2.0e-5]", "[2.0e-5, 0.0]"),
            &["legs.actuator.dead_volumes[1]", "> 0"],
        ),
        ("both damping and xi", with("damping = 8.0e4", "damping = 8.0e4\nxi = 4e-3"), &["legs.xi", "not both"]),
        ("a negative xi", with("damping = 8.0e4", "xi = -4e-3"), &["legs.xi", "-0.004"]),
        (
            "a negative body mass",
            format!("{GOOD}{}", MASS.replace("mass = 0.1,", "mass = -0.1,")),
            &["legs.mass.lower.mass[0]", "-0.1"],
        ),
        (
            "a body's centre beyond the shortest leg",
            format!("{GOOD}{}", MASS.replace("com = 0.025", "com = [0.025, 0.025, 0.6, 0.025, 0.025, 0.025]")),
            &["legs.mass.lower.com[2]", "0.6 m", "legs.length_min 0.55"],
        ),
        (
            "five body inertias",
            format!("{GOOD}{}", MASS.replace("inertia = 2e-5 }", "inertia = [2e-5, 2e-5, 2e-5, 2e-5, 2e-5] }")),
            &["legs.mass.lower.inertia", "5 values"],
        ),
        (
            "a negative joint friction",
            format!("{GOOD}\n[joints]\nplatform = {{ damping = [1.0, 1.0, 1.0, -2.0, 1.0, 1.0] }}\n"),
            &["joints.platform.damping[3]", "-2"],
        ),
        (
            "an unknown joint key",
            format!("{GOOD}\n[joints]\nbase = {{ friction = 1.0 }}\n"),
            &["unknown field", "friction"],
        ),
    ];
    for (what, text, needles) in cases {
        let err = Platform::from_toml_str(&text).expect_err(what);
        let msg = err.to_string();
        for n in needles {
            assert!(msg.contains(n), "{what}: message {msg:?} should contain {n:?}");
        }
        match err {
            Error::Invalid { .. } | Error::Syntax { .. } => {}
            other => panic!("{what}: unexpected error kind {other:?}"),
        }
    }
}

#[test]
fn coincident_joints_are_legal() {
    // a 6-3 platform: platform joints meet in pairs (its legs reach 0.89 m at home: a
    // longer stroke, so that it stands there)
    let text = with("length_max = 0.85", "length_max = 0.95");
    let text = text.replacen(
        "platform_joints = [[0.19, -0.23, 0.0], [0.19, 0.23, 0.0], [0.1, 0.28, 0.0], [-0.29, 0.05, 0.0], [-0.29, -0.05, 0.0], [0.1, -0.28, 0.0]]",
        "platform_joints = [[0.3, 0.0, 0.0], [-0.15, 0.26, 0.0], [-0.15, 0.26, 0.0], [-0.15, -0.26, 0.0], [-0.15, -0.26, 0.0], [0.3, 0.0, 0.0]]",
        1,
    );
    let p = Platform::from_toml_str(&text).unwrap();
    let a = p.analyze(p.home(), stewart_vib::FrameChoice::Com).unwrap();
    assert!(a.modes.mu_min() > 0.0);
}

#[test]
fn every_example_platform_loads_and_stands_at_home() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml" || e == "json") {
            let p = Platform::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let a = p.analyze(p.home(), stewart_vib::FrameChoice::Com).unwrap();
            assert!(a.reachable && !a.singular, "{}", path.display());
            n += 1;
        }
    }
    assert!(n >= 2, "only {n} example platforms in {}", dir.display());
}

#[test]
fn a_missing_file_names_its_path() {
    let err = Platform::from_path("/nonexistent/platform.toml").unwrap_err();
    assert!(err.to_string().contains("/nonexistent/platform.toml"), "{err}");
}

#[test]
fn bad_grids_shards_columns_and_poses_are_errors() {
    let home = *Platform::default().home();
    for (spec, needle) in [
        ("x=1:0:0", "count must be >= 1"),
        ("x=a:b:3", "not a number"),
        ("q=1", "unknown axis"),
        ("x=0,x=1", "given twice"),
        ("x=0:1:2.5", "whole number"),
        ("x=0:1", "START:STOP:COUNT"),
        ("x", "NAME=VALUE"),
        ("x=nan", "finite"),
        ("x=0:1:1", "count 1"),
        ("x=0:1:100000,y=0:1:100000,z=0:1:100000,roll=0:1:100000", "2^64"),
    ] {
        let e = Grid::parse(spec, &home).expect_err(spec).to_string();
        assert!(e.contains(needle), "{spec}: {e}");
    }
    for s in ["0/4", "5/4", "1", "a/b", "1/0"] {
        let e = s.parse::<Shard>().expect_err(s).to_string();
        assert!(e.contains("shard") && e.contains(s), "{s}: {e}");
    }
    let e = parse_columns("default,bogus").unwrap_err().to_string();
    assert!(e.contains("bogus"), "{e}");
    let e = Pose::try_from_array_rad([0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]).unwrap_err().to_string();
    assert!(e.contains("pose y"), "{e}");
    let e = "sideways".parse::<stewart_vib::FrameChoice>().unwrap_err().to_string();
    assert!(e.contains("sideways"), "{e}");
}

#[test]
fn grid_values_are_by_index_and_in_c_order() {
    let home = *Platform::default().home();
    let g = Grid::parse("x=-0.1:0.1:3,yaw=0:10:2", &home).unwrap();
    assert_eq!(g.pose_count(), 6);
    // yaw fastest; z stays at home 0.6
    let c: Vec<[f64; 6]> = (0..6).map(|i| g.coordinates_deg(i)).collect();
    assert_eq!(c[0], [-0.1, 0.0, 0.6, 0.0, 0.0, 0.0]);
    assert_eq!(c[1], [-0.1, 0.0, 0.6, 0.0, 0.0, 10.0]);
    assert_eq!(c[2], [0.0, 0.0, 0.6, 0.0, 0.0, 0.0]);
    assert_eq!(c[5], [0.1, 0.0, 0.6, 0.0, 0.0, 10.0]);
    // by index: the 7th of 0:0.7:8 is 0.6, not an accumulated 0.1+… (see grid.rs)
    let g = Grid::parse("x=0:0.7:8", &home).unwrap();
    assert_eq!(g.coordinates_deg(6)[0], 0.6);
    // every axis, ids past 2³² (64-bit division there): the index of each axis from the id
    // by counting through the strides, and each value the axis's value there
    let g = Grid::parse("x=-1:1:7,y=0.25,z=0.5:0.7:1013,roll=-3:3:3,pitch=-2:2:65537,yaw=0:5:11", &home).unwrap();
    let counts: Vec<u64> = g.axes().iter().map(|a| a.count).collect();
    let strides: Vec<u64> = (0..6).map(|i| counts[i + 1..].iter().product()).collect();
    assert!(g.pose_count() > 1 << 32);
    for id in
        [0, 1, 10, 11, 12, 720_906, (1 << 32) - 1, 1 << 32, (1 << 32) + 12_345, g.pose_count() / 2, g.pose_count() - 1]
    {
        let want: Vec<f64> = (0..6)
            .map(|i| {
                let a = &g.axes()[i];
                let k = (id / strides[i]) % counts[i];
                a.value(k)
            })
            .collect();
        assert_eq!(g.coordinates_deg(id).to_vec(), want, "id {id}");
    }
    // shards partition the ids
    let total = 1001;
    let mut next = 0;
    for k in 1..=7 {
        let r = Shard::new(k, 7).unwrap().range(total);
        assert_eq!(r.start, next);
        next = r.end;
    }
    assert_eq!(next, total);
}

/// `--shard auto`: the shard of each task of a Slurm job array, from the variables Slurm
/// sets, for the array forms people write; together the tasks cover the grid once.
#[test]
fn shards_from_slurm_array_environments() {
    /// The variables of task `id` of an array whose ids run from `min` to `max`.
    fn env(id: u64, min: u64, max: u64, step: Option<u64>, count: u64) -> impl Fn(&str) -> Option<String> {
        move |v: &str| match v {
            "SLURM_ARRAY_TASK_ID" => Some(id.to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some(min.to_string()),
            "SLURM_ARRAY_TASK_MAX" => Some(max.to_string()),
            "SLURM_ARRAY_TASK_STEP" => step.map(|s| s.to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some(count.to_string()),
            _ => None,
        }
    }
    // --array=0-15, 1-16, 1-31:2, 5-5, 0-15 with the step unset, and the variables Slurm
    // 22.05 set in a real array of --array=1-7:3 (ids 1, 4, 7) and --array=0-5%2
    let arrays: [(Vec<u64>, u64, Option<u64>); 7] = [
        ((0..16).collect(), 0, Some(1)),
        ((1..=16).collect(), 1, Some(1)),
        ((1..=31).step_by(2).collect(), 1, Some(2)),
        (vec![5], 5, Some(1)),
        ((0..16).collect(), 0, None),
        (vec![1, 4, 7], 1, Some(3)),
        ((0..6).collect(), 0, Some(1)),
    ];
    let total = 1_000_003u64;
    for (ids, min, step) in arrays {
        let count = ids.len() as u64;
        let max = *ids.last().unwrap();
        let mut covered = 0..0;
        for (k, &id) in ids.iter().enumerate() {
            let s = Shard::from_slurm_array(env(id, min, max, step, count)).unwrap();
            assert_eq!(s, Shard::new(k as u64 + 1, count).unwrap(), "task {id} of {ids:?}");
            let r = s.range(total);
            assert_eq!(r.start, covered.end, "task {id}: shards must follow each other");
            covered = 0..r.end;
        }
        assert_eq!(covered, 0..total);
    }
    // not an array, a broken variable, ids that are not evenly spaced (--array=1,3,7)
    let none = |_: &str| None::<String>;
    let msg = Shard::from_slurm_array(none).unwrap_err().to_string();
    assert!(msg.contains("SLURM_ARRAY_TASK_ID") && msg.contains("unset") && msg.contains("--shard K/N"), "{msg}");
    let bad = |v: &str| (v == "SLURM_ARRAY_TASK_ID").then(|| "x7".to_owned()).or_else(|| env(1, 1, 4, Some(1), 4)(v));
    let msg = Shard::from_slurm_array(bad).unwrap_err().to_string();
    assert!(msg.contains("SLURM_ARRAY_TASK_ID") && msg.contains("x7"), "{msg}");
    // --array=1,3,7 as Slurm 22.05 describes it to each task: MIN=1 MAX=7 STEP=1 COUNT=3;
    // every task refuses (task 3 is not shard 3/3, nor could task 7 be shard 7/3)
    for id in [1, 3, 7] {
        let msg = Shard::from_slurm_array(env(id, 1, 7, Some(1), 3)).unwrap_err().to_string();
        assert!(msg.contains("evenly spaced") && msg.contains(&format!("SLURM_ARRAY_TASK_ID={id}")), "{msg}");
        assert!(msg.contains("SLURM_ARRAY_TASK_MAX=7"), "{msg}");
    }
    assert!(Shard::from_slurm_array(env(4, 1, 31, Some(2), 16)).is_err(), "id 4 is not on the step of 2 from 1");
    assert!(Shard::from_slurm_array(env(0, 1, 16, Some(1), 16)).is_err(), "id below the minimum");
    assert!(Shard::from_slurm_array(env(17, 1, 16, Some(1), 16)).is_err(), "id above the maximum");
    assert!(Shard::from_slurm_array(env(1, 1, 0, Some(1), 0)).is_err(), "no tasks");
    let no_max = |v: &str| (v != "SLURM_ARRAY_TASK_MAX").then(|| env(2, 1, 4, Some(1), 4)(v)).flatten();
    let msg = Shard::from_slurm_array(no_max).unwrap_err().to_string();
    assert!(msg.contains("SLURM_ARRAY_TASK_MAX") && msg.contains("unset"), "{msg}");
}

/// Extreme but finite inputs give values or an error, never NaN nor a spurious infinity: a
/// frame so far away that `K` and `N` in it overflow is an error naming the frame; the
/// eigenstiffnesses of a matrix of huge or subnormal entries are the scaled ones; a pose
/// 10³⁰⁰ m away has legs 10³⁰⁰ m long (not `inf`), on the kernel and the reference alike.
#[test]
fn extreme_frames_matrices_and_poses_give_values_or_errors() {
    use stewart_vib::nalgebra::{Rotation3, Vector3};
    use stewart_vib::{Evaluator, Frame, FrameChoice, Mat6, eigenstiffnesses};
    let p = Platform::default();
    for z in [1e300, -1e300, 1e154] {
        let far = FrameChoice::Custom(Frame::new(Rotation3::identity(), Vector3::new(0.0, 0.0, z)));
        let e = p.analyze(p.home(), far).unwrap_err().to_string();
        assert!(e.contains("frame") && e.contains("too far from the platform"), "{e}");
    }
    // off the platform's symmetry, so that no two γ coincide and the screws are unique
    let off = Pose::from_xyz_rpy(0.03, -0.02, 0.62, 0.05, -0.03, 0.1);
    let k = p.analyze(&off, FrameChoice::Com).unwrap().stiffness;
    let m = k / k.abs().max();
    let want = eigenstiffnesses(&m).unwrap();
    for c in [1e300, 1e-300, 1e-250] {
        let got = eigenstiffnesses(&(m * c)).unwrap();
        for (g, w) in got.values.iter().zip(&want.values) {
            assert!((g / c - w).norm() <= 1e-9 * want.values[5].norm(), "{c}: {g} vs {c} × {w}");
        }
        assert_eq!(got.positive_definite, want.positive_definite);
        let (gs, ws) = (got.screws.unwrap(), want.screws.unwrap());
        assert!((gs - ws).abs().max() <= 1e-9, "{c}: the principal screws");
    }
    let tiny = eigenstiffnesses(&Mat6::from_element(5e-324)).unwrap();
    assert!(tiny.values.iter().all(|g| g.re.is_finite() && g.im.is_finite()), "{:?}", tiny.values);
    assert!(tiny.pitches.iter().flatten().all(|h| !h.is_nan()), "{:?}", tiny.pitches);
    let huge = eigenstiffnesses(&Mat6::from_element(1e300)).unwrap();
    assert!(huge.values.iter().all(|g| g.re.is_finite()), "{:?}", huge.values);
    // the largest γ of a matrix of ones is 6 (Q₀·ones: every row sums to 6), scaled
    assert!((huge.values[5].re / 6e300 - 1.0).abs() < 1e-12, "{:?}", huge.values);
    let pose = Pose::from_xyz_rpy(1e300, 0.0, 0.6, 0.0, 0.0, 0.0);
    let fast = Evaluator::new(p.clone(), FrameChoice::Com, &stewart_vib::DEFAULT_COLUMNS).evaluate(0, &pose).unwrap();
    let reference = Evaluator::reference(p, FrameChoice::Com).evaluate(0, &pose).unwrap();
    assert!(!fast.reachable && !reference.reachable);
    for (l, r) in fast.leg_lengths.iter().zip(&reference.leg_lengths) {
        assert!((l / 1e300 - 1.0).abs() < 1e-15, "leg {l}");
        assert_eq!(l.to_bits(), r.to_bits(), "kernel {l} vs reference {r}");
    }
}
