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

/// `--out`: the final cells tile the box, their counts are the certificate's, every sampled
/// pose lies in exactly one of them and respects what was proved there (the reference
/// model's `μ_min` above a certified cell's bound, no reachable pose in an unreachable cell),
/// and the least bound is the certificate's `μ_lo`.
#[test]
fn out_writes_cells_that_tile_the_box_and_bound_mu_min() {
    use arrow_array::{Array, Float64Array, StringArray};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use stewart_vib::{FrameChoice, Pose, harmonic_modes};

    // crosses the stroke limit (short legs below z ≈ 0.5 m): cells of every kind
    let spec = "x=-0.2:0.2,z=0.4:0.6,pitch=-15:15";
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cells.parquet");
    let j = json(&["--box", spec, "--out", out.to_str().unwrap()]);
    let reader = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&out).unwrap()).unwrap();
    let footer: Json = {
        let kv = reader.metadata().file_metadata().key_value_metadata().unwrap();
        let v = kv.iter().find(|k| k.key == "stewart_vib.certificate").unwrap().value.clone().unwrap();
        serde_json::from_str(&v).unwrap()
    };
    assert_eq!(footer, j);
    // the footer's keys on the embedded Arrow schema too (what pyarrow shows as
    // `schema.metadata`), as the sweep's maps have them: ARROW:schema decoded alone
    {
        let fm = reader.metadata().file_metadata();
        let kv = fm.key_value_metadata().unwrap();
        let ours: std::collections::HashMap<String, String> = kv
            .iter()
            .filter(|k| k.key.starts_with("stewart_vib."))
            .map(|k| (k.key.clone(), k.value.clone().unwrap()))
            .collect();
        assert_eq!(ours.len(), 3, "{ours:?}");
        let embedded: Vec<_> = kv.iter().filter(|k| k.key == "ARROW:schema").cloned().collect();
        assert_eq!(embedded.len(), 1);
        let decoded = parquet::arrow::parquet_to_arrow_schema(fm.schema_descr(), Some(&embedded)).unwrap();
        assert_eq!(decoded.metadata(), &ours);
    }
    let batches: Vec<_> = reader.build().unwrap().map(Result::unwrap).collect();
    assert_eq!(batches.len(), 1);
    let b = &batches[0];
    let f = |name: &str| b.column_by_name(name).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().clone();
    let status = b.column_by_name("status").unwrap().as_any().downcast_ref::<StringArray>().unwrap().clone();
    let bound = f("mu_lower_rad_s");
    let axes = ["x", "y", "z", "roll", "pitch", "yaw"];
    let unit = |j: usize| if j < 3 { "m" } else { "deg" };
    let lo: Vec<Float64Array> = (0..6).map(|k| f(&format!("{}_lo_{}", axes[k], unit(k)))).collect();
    let hi: Vec<Float64Array> = (0..6).map(|k| f(&format!("{}_hi_{}", axes[k], unit(k)))).collect();
    let n = b.num_rows();
    assert_eq!(n as u64, j["cells"].as_u64().unwrap());
    let count = |s: &str| (0..n).filter(|&i| status.value(i) == s).count() as u64;
    assert_eq!(count("certified"), j["cells_certified"].as_u64().unwrap());
    assert_eq!(count("unreachable"), j["cells_unreachable"].as_u64().unwrap());
    assert_eq!(count("open"), j["cells_open"].as_u64().unwrap());
    assert!(count("certified") > 0 && count("unreachable") > 0, "{j}");
    // the tiling: the volumes add up to the box's (the free axes x, z, pitch)
    let (blo, bhi) = ([-0.2, 0.0, 0.4, 0.0, -15.0, 0.0], [0.2, 0.0, 0.6, 0.0, 15.0, 0.0]);
    let free = [0, 2, 4];
    let volume: f64 = (0..n).map(|i| free.iter().map(|&k| hi[k].value(i) - lo[k].value(i)).product::<f64>()).sum();
    let box_volume: f64 = free.iter().map(|&k| bhi[k] - blo[k]).product();
    assert!((volume - box_volume).abs() <= 1e-9 * box_volume, "{volume} vs {box_volume}");
    // the least bound is mu_lo
    let least = (0..n).filter(|&i| bound.is_valid(i)).map(|i| bound.value(i)).fold(f64::INFINITY, f64::min);
    let (mu_lo, mu_hi) = (j["mu_lower_rad_s"].as_f64().unwrap(), j["mu_upper_rad_s"].as_f64().unwrap());
    assert_eq!(least.min(mu_hi), mu_lo);
    for i in 0..n {
        assert_eq!(bound.is_valid(i), status.value(i) != "unreachable", "cell {i}");
    }
    // sampled poses: in exactly one cell, and as proved there
    let p = Platform::default();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut in_certified, mut in_unreachable) = (0, 0);
    for _ in 0..400 {
        let c: [f64; 6] = std::array::from_fn(|k| blo[k] + (bhi[k] - blo[k]) * uniform());
        let inside: Vec<usize> =
            (0..n).filter(|&i| free.iter().all(|&k| lo[k].value(i) <= c[k] && c[k] <= hi[k].value(i))).collect();
        assert_eq!(inside.len(), 1, "pose {c:?} in cells {inside:?}");
        let i = inside[0];
        let m = p.matrices(&Pose::from_array_deg(&c), FrameChoice::Com).unwrap();
        let (mu, reachable) = (harmonic_modes(&m.stiffness, &m.inertia).unwrap().mu_min(), m.legs.reachable());
        match status.value(i) {
            "certified" => {
                in_certified += 1;
                assert!(!reachable || mu >= bound.value(i), "pose {c:?}: mu_min {mu} below its cell's bound");
            }
            "unreachable" => {
                in_unreachable += 1;
                assert!(!reachable, "pose {c:?} reachable in an unreachable cell");
            }
            _ => assert!(!reachable || mu >= bound.value(i), "pose {c:?}: mu_min {mu} below its open cell's bound"),
        }
    }
    assert!(in_certified > 0 && in_unreachable > 0);
}
