//! `certify`: the JSON against the core library and against `inspect` at the worst pose,
//! the report a designer can quote, a singular box, and every bad input (exit status 2).

use std::path::Path;

use serde_json::Value as Json;
use stewart_vib::{CertifyOptions, Platform, PoseBox};

use crate::common::bin;

const BOX: &str = "x=-0.05:0.05,y=-0.05:0.05,roll=-5:5,yaw=-5:5";

fn json(args: &[&str]) -> Json {
    let a = bin().arg("certify").arg("--json").args(args).assert().success();
    serde_json::from_slice(&a.get_output().stdout).unwrap()
}

#[test]
fn json_is_the_core_certificate_and_the_worst_pose_is_attained() {
    let j = json(&["--box", BOX]);
    let p = Platform::default();
    let c = p.certify(&PoseBox::parse(BOX, p.home()).unwrap(), &CertifyOptions::default()).unwrap();
    assert_eq!(j, c.to_json(&p));
    for key in [
        "mu_lower_rad_s",
        "mu_upper_rad_s",
        "xi_req_lower_s",
        "xi_req_upper_s",
        "worst_pose",
        "verdict",
        "cells",
        "evaluations",
    ] {
        assert!(!j[key].is_null(), "{key} missing: {j}");
    }
    let lo = j["mu_lower_rad_s"].as_f64().unwrap();
    let hi = j["mu_upper_rad_s"].as_f64().unwrap();
    assert!(0.0 < lo && lo <= hi && (hi - lo) / hi <= 1e-3, "{lo} {hi}");
    assert_eq!(j["xi_req_lower_s"].as_f64().unwrap(), 2.0 / hi);
    assert_eq!(j["xi_req_upper_s"].as_f64().unwrap(), 2.0 / lo);
    // μ_hi is μ_min at the worst pose, as `inspect` computes it from the printed pose
    let spec = j["worst_pose_spec"].as_str().unwrap();
    let a = bin().args(["inspect", "--json", "--pose", spec]).assert().success();
    let inspect: Json = serde_json::from_slice(&a.get_output().stdout).unwrap();
    assert_eq!(inspect["reachable"], Json::Bool(true));
    let f_min = inspect["frequencies_hz"][0].as_f64().unwrap();
    let mu = f_min * std::f64::consts::TAU;
    assert!((mu - hi).abs() <= 1e-12 * hi, "inspect {mu} vs certify {hi}");
    // the pose fields are the spec's
    let w = &j["worst_pose"];
    let names = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"];
    let axes = ["x", "y", "z", "roll", "pitch", "yaw"];
    let want: Vec<String> = names.iter().zip(axes).map(|(n, a)| format!("{a}={}", w[n].as_f64().unwrap())).collect();
    assert_eq!(spec, want.join(","));
    // the verdict on ξ = 4 ms: 2/μ_lo < ξ over-damps
    let xi = j["xi_s"].as_f64().unwrap();
    assert_eq!(xi, 4e-3);
    let verdict = j["verdict"].as_str().unwrap();
    if xi * lo > 2.0 {
        assert_eq!(verdict, "overdamped");
    } else if xi * hi <= 2.0 {
        assert_eq!(verdict, "not_overdamped");
    } else {
        assert_eq!(verdict, "undecided");
    }
}

#[test]
fn report_states_the_certified_damping() {
    let a = bin().args(["certify", "--box", BOX]).assert().success();
    let text = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    let j = json(&["--box", BOX]);
    let lo = j["mu_lower_rad_s"].as_f64().unwrap();
    let delta = 2.0 / lo * 2e7;
    assert!(text.contains(&format!("delta >= {delta:.5e} N s/m on every leg")), "{text}");
    assert!(text.contains("over-damps every reachable pose of this box, certified"), "{text}");
    assert!(text.contains(&format!("attained at {}", j["worst_pose_spec"].as_str().unwrap())), "{text}");
    assert!(text.contains("verdict: "), "{text}");
    assert!(!text.contains("NaN") && !text.contains("nan"), "{text}");
}

/// The default geometry without a stroke: flat (singular) at z = 0.
const FLAT: &str = r#"
name = "no-stroke"
[geometry.symmetric]
base_radius = 0.5
platform_radius = 0.3
base_gap_deg = 20
platform_gap_deg = 20
[payload]
mass = 50.0
com = [0.0, 0.0, 0.05]
inertia = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.5]]
[legs]
stiffness = 2.0e7
damping = 8.0e4
[home]
position = [0.0, 0.0, 0.6]
rpy_deg = [0.0, 0.0, 0.0]
"#;

#[test]
fn a_box_through_a_singular_pose_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flat.toml");
    std::fs::write(&path, FLAT).unwrap();
    let path = path.to_str().unwrap();
    let j = json(&["--platform", path, "--box", "z=-0.03:0.05,x=-0.01:0.02"]);
    assert_eq!(j["verdict"], "singular");
    assert!(j["xi_req_upper_s"].is_null() && j["xi_req_lower_s"].is_null());
    assert_eq!(j["mu_lower_rad_s"].as_f64(), Some(0.0));
    // the named pose is singular by the reference model
    let spec = j["worst_pose_spec"].as_str().unwrap();
    let a = bin().args(["inspect", "--json", "--platform", path, "--pose", spec]).assert().success();
    let inspect: Json = serde_json::from_slice(&a.get_output().stdout).unwrap();
    assert_eq!(inspect["singular"], Json::Bool(true), "{spec}");
    let a = bin().args(["certify", "--platform", path, "--box", "z=-0.03:0.05"]).assert().success();
    let text = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    assert!(text.contains("singular pose in the box") && text.contains("xi_req = inf"), "{text}");
}

fn fails(args: &[&str], expect: &[&str]) {
    let a = bin().arg("certify").args(args).assert().code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(a.get_output().stdout.is_empty(), "{args:?}: stdout not empty");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: not one line: {stderr}");
    for e in expect {
        assert!(stderr.contains(e), "{args:?}: expected {e:?} in {stderr}");
    }
}

#[test]
fn bad_input_is_a_usage_error() {
    fails(&["--box", "x"], &["--box", "\"x\"", "NAME=LO:HI"]);
    fails(&["--box", "q=0:1"], &["--box", "\"q\"", "unknown axis"]);
    fails(&["--box", "x=0.1:-0.1"], &["--box", "0.1:-0.1", "LO must not exceed HI"]);
    fails(&["--box", "x=0:nan"], &["--box", "finite"]);
    fails(&["--box", ""], &["--box", "empty"]);
    fails(&["--box", "z=1.2:1.3"], &["--box", "z=1.2:1.3", "no reachable pose"]);
    fails(&["--box", BOX, "--tol", "0"], &["--tol", "0"]);
    fails(&["--box", BOX, "--tol", "NaN"], &["--tol", "NaN"]);
    fails(&["--box", BOX, "--tol", "-1e-3"], &["--tol", "-1e-3"]);
    fails(&["--box", BOX, "--tol", "x"], &["--tol", "not a number"]);
    fails(&["--box", BOX, "--max-evals", "0"], &["--max-evals", "0"]);
    // non-proportional damping: not implemented, said so
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.toml");
    let text = FLAT.replace("damping = 8.0e4", "damping = [8.0e4, 8.0e4, 9.0e4, 8.0e4, 8.0e4, 8.0e4]");
    std::fs::write(&path, text).unwrap();
    fails(&["--platform", path.to_str().unwrap(), "--box", BOX], &["proportional damping only", "legs.damping"]);
    assert!(Path::new(path.to_str().unwrap()).exists());
    // --box is required
    let a = bin().arg("certify").assert().code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("--box"));
}

#[test]
fn readme_lists_every_field_of_the_json() {
    let j = json(&["--box", "x=-0.01:0.01"]);
    let r = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    let section = &r[r.find("## Certify over-damping over a box of poses").unwrap()..];
    let section = &section[..section[3..].find("\n## ").unwrap()];
    for k in j.as_object().unwrap().keys() {
        assert!(section.contains(&format!("`{k}`")), "--json field {k} not in the README's certify section");
    }
    for k in j["worst_pose"].as_object().unwrap().keys() {
        assert!(section.contains(&format!("`{k}`")), "worst_pose field {k} not in the README");
    }
}
