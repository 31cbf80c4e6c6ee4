//! `inspect --json` against the core library for the same pose; the text report.

use serde_json::Value as Json;
use stewart_vib::{FrameChoice, Mat6, Platform, Pose};

use crate::common::{bin, close};

fn json(args: &[&str]) -> Json {
    let a = bin().arg("inspect").arg("--json").args(args).assert().success();
    serde_json::from_slice(&a.get_output().stdout).unwrap()
}

fn floats(j: &Json) -> Vec<f64> {
    j.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
}

fn assert_close_vec(name: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{name}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(close(*g, *w), "{name}[{i}]: {g} vs {w}");
    }
}

fn assert_matrix(name: &str, j: &Json, m: &Mat6) {
    let rows = j.as_array().unwrap();
    assert_eq!(rows.len(), 6, "{name}");
    for (r, row) in rows.iter().enumerate() {
        let want: Vec<f64> = (0..6).map(|c| m[(r, c)]).collect();
        assert_close_vec(&format!("{name} row {r}"), &floats(row), &want);
    }
}

fn opt(j: &Json) -> Option<f64> {
    if j.is_null() { None } else { Some(j.as_f64().unwrap()) }
}

/// Compare every required key with `Platform::analyze` at the same pose.
fn check(platform: &Platform, platform_arg: &[&str], pose: &str, c: [f64; 6], frame: &str) {
    let mut args = vec!["--pose", pose, "--frame", frame];
    args.extend_from_slice(platform_arg);
    let j = json(&args);
    let f: FrameChoice = frame.parse().unwrap();
    let a = platform.analyze(&Pose::from_array_deg(&c), f).unwrap();
    let freqs = floats(&j["frequencies_hz"]);
    assert_close_vec("frequencies_hz", &freqs, &a.modes.frequencies_hz());
    assert!(freqs.windows(2).all(|w| w[0] <= w[1]), "ascending");
    let ev = j["eigenvalues"].as_array().unwrap();
    assert_eq!(ev.len(), 12);
    for (i, (pair, l)) in ev.iter().zip(&a.damped.eigenvalues).enumerate() {
        let p = floats(pair);
        assert_eq!(p.len(), 2);
        assert!(close(p[0], l.re) && close(p[1], l.im), "eigenvalue {i}: {p:?} vs {l}");
    }
    assert_close_vec("damping_ratios", &floats(&j["damping_ratios"]), &a.damped.damping_ratios);
    assert_matrix("stiffness", &j["stiffness"], &a.stiffness);
    assert_matrix("damping", &j["damping"], &a.damping);
    assert_matrix("inertia", &j["inertia"], &a.inertia);
    assert_close_vec("leg_lengths_m", &floats(&j["leg_lengths_m"]), &a.legs.lengths);
    assert_eq!(j["reachable"].as_bool(), Some(a.reachable));
    assert_eq!(j["singular"].as_bool(), Some(a.singular));
    assert_eq!(j["overdamped"].as_bool(), Some(a.overdamping.overdamped));
    for (key, want) in [("min_eig", a.overdamping.min_eig), ("margin", a.overdamping.margin)] {
        match (opt(&j[key]), want) {
            (Some(g), Some(w)) => assert!(close(g, w), "{key}: {g} vs {w}"),
            (None, None) => {}
            (g, w) => panic!("{key}: {g:?} vs {w:?}"),
        }
    }
    assert_eq!(j["frame"].as_str(), Some(frame));
}

#[test]
fn json_equals_the_core_library() {
    let p = Platform::default();
    let pose = "x=0.05,y=0,z=0.62,roll=5,pitch=-3,yaw=10";
    for frame in ["com", "base", "platform"] {
        check(&p, &[], pose, [0.05, 0.0, 0.62, 5.0, -3.0, 10.0], frame);
    }
    // unnamed axes at home; an unreachable pose is still analysed and says so
    check(&p, &[], "yaw=4", [0.0, 0.0, 0.6, 0.0, 0.0, 4.0], "com");
    check(&p, &[], "z=0.95", [0.0, 0.0, 0.95, 0.0, 0.0, 0.0], "com");
    assert_eq!(json(&["--pose", "z=0.95"])["reachable"].as_bool(), Some(false));
    // home: the default platform's f_min 83.12 Hz and margin 0.364, to the digits given (the same values the
    // core and Python tests pin)
    let home = json(&[]);
    assert!((floats(&home["frequencies_hz"])[0] - 83.12).abs() < 0.005);
    assert!((home["margin"].as_f64().unwrap() - 0.364).abs() < 0.0005);
    assert_eq!(home["overdamped"].as_bool(), Some(true));
}

#[test]
fn non_proportional_damping_has_null_margin() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("np.toml");
    let text = String::from_utf8(bin().arg("init").assert().success().get_output().stdout.clone()).unwrap();
    let text = text.replace("damping = 8e4", "damping = [8e4, 8e4, 9e4, 8e4, 7e4, 8e4]");
    std::fs::write(&path, &text).unwrap();
    let p = Platform::from_toml_str(&text).unwrap();
    assert!(p.legs().proportional_xi().is_none());
    let arg = path.to_str().unwrap();
    check(&p, &["--platform", arg], "x=0.02", [0.02, 0.0, 0.6, 0.0, 0.0, 0.0], "com");
    let j = json(&["--platform", arg]);
    assert!(j["margin"].is_null() && j["min_eig"].is_null());
}

#[test]
fn text_report_has_every_part() {
    let a = bin().args(["inspect", "--pose", "x=0.05,y=0,z=0.62,roll=5,pitch=-3,yaw=10"]).assert().success();
    let text = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    for want in [
        "leg 6",
        "in stroke",
        "stiffness K",
        "N/m",
        "damping D",
        "inertia N",
        "kg m^2",
        "harmonic screws",
        "pitch",
        "damped eigenvalues",
        "min_eig",
        "margin",
        "oscillates",
        "eigenstiffnesses of stiffness K",
        "eigenstiffnesses of xi^2 K - 4N",
    ] {
        assert!(text.contains(want), "{want:?} not in\n{text}");
    }
    // the 12 damped eigenvalues are numbered 1..12
    assert!(text.contains("  12  "));
}
