//! Real struts and joints through the binary: the example platforms' maps (the `k` columns
//! against the cylinder's formula, the design column against the library's analysis, the
//! summary's design line and JSON against the column), `inspect` of the nano-hexapod, and
//! the certificate's refusal.

use std::path::{Path, PathBuf};

use stewart_vib::{FrameChoice, Platform, Pose};

use crate::common::{bin, read_parquet};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)
}

#[test]
fn a_hydraulic_map_has_k_of_l_the_design_and_its_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("struts.parquet");
    let platform_path = example("hydraulic-struts.toml");
    let run = bin()
        .args(["--grid", "x=-0.3:0.1:5,z=0.6:0.7:3,yaw=-5:5:2", "--columns", "design,legs", "--platform"])
        .arg(&platform_path)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let stderr = String::from_utf8(run.get_output().stderr.clone()).unwrap();
    let p = Platform::from_path(&platform_path).unwrap();
    let actuator = *p.legs().actuator().unwrap();
    let (lo, hi) = (p.legs().length_min().unwrap(), p.legs().length_max().unwrap());
    let t = read_parquet(&out).table;
    let mut worst: Option<(f64, usize)> = None;
    let mut unreachable = 0;
    for r in 0..t.rows.len() {
        let reachable = t.get(r, "reachable").b() == Some(true);
        let coords: Vec<f64> = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"]
            .iter()
            .map(|c| t.get(r, c).f().unwrap())
            .collect();
        let pose = Pose::from_array_deg(&coords.try_into().unwrap());
        for i in 0..6 {
            let l = t.get(r, &format!("l{}_m", i + 1)).f().unwrap();
            let k = t.get(r, &format!("k{}_n_per_m", i + 1)).f();
            assert_eq!(k, reachable.then(|| actuator.stiffness(l, lo, hi)), "row {r} leg {}", i + 1);
        }
        let s = t.get(r, "damping_scale_req").f();
        if !reachable {
            unreachable += 1;
            assert_eq!(s, None);
            continue;
        }
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        assert_eq!(s, a.damping_scale_req().unwrap(), "row {r}");
        let s = s.unwrap();
        if worst.is_none_or(|(w, _)| s > w) {
            worst = Some((s, r));
        }
    }
    assert!(unreachable > 0 && unreachable < t.rows.len(), "{unreachable} of {} unreachable", t.rows.len());
    let (s, r) = worst.unwrap();
    let line =
        format!("damping design: {s:.6} x the legs' damping over-damps every reachable pose (worst at pose {r}:");
    assert!(stderr.contains(&line), "{line:?} not in\n{stderr}");
    assert!(stderr.contains(&format!("delta = [{:.4e},", s * 8.0e4)), "{stderr}");
    // and `summary --json` of the file says the same, unrounded
    let json = bin().arg("summary").arg(&out).arg("--json").assert().success().get_output().stdout.clone();
    let j: serde_json::Value = serde_json::from_slice(&json).unwrap();
    assert_eq!(j["max_damping_scale_req"]["value"].as_f64(), Some(s));
    assert_eq!(j["max_damping_scale_req"]["pose_id"].as_u64(), Some(r as u64));
    assert_eq!(j["designed_leg_damping_n_s_per_m"][0].as_f64(), Some(s * 8.0e4));
    assert!(j["leg_damping_n_s_per_m"].is_null(), "k(L) has no constant δ = ξ·k: {j}");
}

#[test]
fn inspect_shows_the_nano_hexapods_published_modes() {
    let out = bin()
        .args(["inspect", "--json", "--platform"])
        .arg(example("nano-hexapod.toml"))
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let j: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let f: Vec<f64> = j["frequencies_hz"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    for (f, want) in f.iter().zip([780.6, 780.6, 903.9, 1061.4, 1061.4, 1269.6]) {
        assert!((f - want).abs() <= 1e-3 * want, "{f} vs {want}");
    }
    let text = bin().arg("inspect").arg("--platform").arg(example("nano-hexapod.toml")).assert().success();
    let text = String::from_utf8(text.get_output().stdout.clone()).unwrap();
    assert!(text.contains("damping_scale_req"), "{text}");
}

#[test]
fn the_certificate_refuses_real_struts_naming_the_table() {
    let run = bin()
        .args(["certify", "--box", "x=-0.01:0.01", "--platform"])
        .arg(example("hydraulic-struts.toml"))
        .assert()
        .code(2);
    let stderr = String::from_utf8(run.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("legs.mass") && stderr.contains("paper's model only"), "{stderr}");
}
