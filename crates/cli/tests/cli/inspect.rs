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
    // home (no --pose): the home pose, the library's values there (which tests/it/modes.rs
    // checks against an independent computation)
    check(&p, &[], "", [0.0, 0.0, 0.6, 0.0, 0.0, 0.0], "com");
    assert_eq!(json(&[])["overdamped"].as_bool(), Some(true));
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

/// `init`'s file with `replace` applied and `extra` appended, written into `dir`.
fn platform_file(dir: &std::path::Path, replace: &[(&str, &str)], extra: &str) -> (std::path::PathBuf, Platform) {
    let mut text = String::from_utf8(bin().arg("init").assert().success().get_output().stdout.clone()).unwrap();
    for (from, to) in replace {
        assert!(text.contains(from), "{from:?}");
        text = text.replace(from, to);
    }
    text.push_str(extra);
    let path = dir.join("loaded.toml");
    std::fs::write(&path, &text).unwrap();
    (path, Platform::from_toml_str(&text).unwrap())
}

fn matrix(j: &Json) -> Mat6 {
    let rows: Vec<Vec<f64>> = j.as_array().unwrap().iter().map(floats).collect();
    Mat6::from_fn(|r, c| rows[r][c])
}

const LOAD: &str =
    "\n[load]\ngravity = [0.0, 0.0, -9.81]\nforce = [300.0, -200.0, -1500.0]\npoint = [0.05, 0.02, 0.3]\n";

/// The leg forces balance the load's wrench, computed here from the payload's weight at its
/// centre of mass and the force at its point; `K_g` is the loaded `K` less the unloaded one;
/// the text report prints the same forces and their use of `force_max`.
#[test]
fn loaded_json_balances_the_load_and_shows_k_g_apart() {
    let dir = tempfile::tempdir().unwrap();
    let (path, p) = platform_file(dir.path(), &[("# force_max = 5.0e4", "force_max = 5.0e4")], LOAD);
    let arg = path.to_str().unwrap();
    let (pose_arg, c) = ("x=0.02,y=-0.01,roll=3,yaw=5", [0.02, -0.01, 0.6, 3.0, 0.0, 5.0]);
    check(&p, &["--platform", arg], pose_arg, c, "com");
    let j = json(&["--platform", arg, "--pose", pose_arg, "--frame", "base"]);
    let t = floats(&j["leg_forces_n"]);
    assert_eq!(t.len(), 6);
    let pose = Pose::from_array_deg(&c);
    let w = p.legs_at(&pose).wrenches;
    let (m, com) = (p.payload().mass(), p.payload().com());
    let g = stewart_vib::Vec3::new(0.0, 0.0, -9.81);
    let f = stewart_vib::Vec3::new(300.0, -200.0, -1500.0);
    let xc = pose.transform_point(&com);
    let xf = pose.transform_point(&stewart_vib::Vec3::new(0.05, 0.02, 0.3));
    let load_moment = xc.cross(&(g * m)) + xf.cross(&f);
    let load_force = g * m + f;
    let legs = w * nalgebra_vec(&t);
    let scale = load_force.norm();
    for r in 0..3 {
        assert!((legs[r] + load_moment[r]).abs() <= 1e-10 * scale, "moment {r}: {} vs {}", legs[r], -load_moment[r]);
        assert!(
            (legs[r + 3] + load_force[r]).abs() <= 1e-10 * scale,
            "force {r}: {} vs {}",
            legs[r + 3],
            -load_force[r]
        );
    }
    // compression positive: the payload hangs on legs that push it up
    assert!(t.iter().sum::<f64>() > 0.0, "{t:?}");
    // K_g: the loaded K less the unloaded platform's, in the frame asked for
    let unloaded = p.clone().with_load(None).analyze(&pose, FrameChoice::Base).unwrap();
    let kg = matrix(&j["geometric_stiffness"]);
    let k = matrix(&j["stiffness"]);
    let diff = k - unloaded.stiffness;
    let tol = 1e-9 * unloaded.stiffness.norm();
    assert!((kg - diff).norm() <= tol, "K_g\n{kg}\nvs K - K_unloaded\n{diff}");
    assert!(kg.norm() > 1e3 * tol, "K_g is not negligible here: {}", kg.norm());
    assert!((kg - kg.transpose()).norm() <= 1e-12 * kg.norm(), "K_g symmetric");
    assert_eq!(j["stable"].as_bool(), Some(true));
    assert_eq!(j["overloaded"].as_bool(), Some(false));
    assert_eq!(floats(&j["leg_force_max_n"]), [5.0e4; 6]);
    assert!(j["divergence_rates_per_s"].is_null());
    // the text report: the same forces, their use of the limit, K_g, stable
    let a = bin().args(["inspect", "--platform", arg, "--pose", pose_arg]).assert().success();
    let text = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    for (i, ti) in t.iter().enumerate() {
        let want =
            format!("  leg {}  {ti:>+12.5e} N  {:>6.1} % of force_max 5.0000e4 N", i + 1, 100.0 * ti.abs() / 5.0e4);
        assert!(text.contains(&want), "{want:?} not in\n{text}");
    }
    for want in ["geometric stiffness K_g", "stable   yes", "load     gravity (0, 0, -9.81) m/s^2"] {
        assert!(text.contains(want), "{want:?} not in\n{text}");
    }
    assert!(!text.contains("NaN") && !text.contains("OVERLOADED"), "{text}");

    // a limit below the largest force: overloaded, so not reachable
    let tmax = t.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let limit = format!("force_max = {:e}", 0.99 * tmax);
    let (path, _) = platform_file(dir.path(), &[("# force_max = 5.0e4", &limit)], LOAD);
    let j = json(&["--platform", path.to_str().unwrap(), "--pose", pose_arg]);
    assert_eq!(j["overloaded"].as_bool(), Some(true));
    assert_eq!(j["reachable"].as_bool(), Some(false));
    let a = bin().args(["inspect", "--platform", path.to_str().unwrap(), "--pose", pose_arg]).assert().success();
    let text = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    assert!(text.contains("OVERLOADED") && text.contains("overloaded YES"), "{text}");
}

fn nalgebra_vec(t: &[f64]) -> stewart_vib::Screw {
    stewart_vib::Screw::from_fn(|i, _| t[i])
}

/// Soft legs under a heavy force high above the platform: the platform buckles. `stable`
/// false, `K` indefinite, no frequency or damping ratio, and the divergence rate a root of
/// `det(λ²N + λD + K)` computed here.
#[test]
fn an_unstable_pose_says_so_and_shows_its_divergence_rate() {
    let dir = tempfile::tempdir().unwrap();
    let (path, p) = platform_file(
        dir.path(),
        &[("stiffness = 2e7 ", "stiffness = 2e4 "), ("damping = 8e4 ", "damping = 80.0 ")],
        "\n[load]\ngravity = [0.0, 0.0, -9.81]\nforce = [0.0, 0.0, -1.0e4]\npoint = [0.0, 0.0, 1.0]\n",
    );
    let arg = path.to_str().unwrap();
    let j = json(&["--platform", arg, "--pose", "x=0.01"]);
    assert_eq!(j["stable"].as_bool(), Some(false));
    let a = p.analyze(&Pose::from_array_deg(&[0.01, 0.0, 0.6, 0.0, 0.0, 0.0]), FrameChoice::Com).unwrap();
    assert!(a.stiffness.symmetric_eigenvalues().min() < 0.0, "K is indefinite");
    for key in ["frequencies_hz", "damping_ratios"] {
        assert!(j[key].as_array().unwrap().iter().all(Json::is_null), "{key}: {}", j[key]);
    }
    for s in j["harmonic_screws"].as_array().unwrap() {
        assert!(s["frequency_hz"].is_null() && s["damping_ratio"].is_null());
    }
    for key in ["margin", "xi_req_s", "damping_scale_req", "min_eig"] {
        assert!(j[key].is_null(), "{key}: {}", j[key]);
    }
    assert_eq!(j["overdamped"].as_bool(), Some(false));
    let rates = floats(&j["divergence_rates_per_s"]);
    assert!(!rates.is_empty() && rates.iter().all(|r| *r > 0.0), "{rates:?}");
    assert!(close(j["decay_min_per_s"].as_f64().unwrap(), -rates[0]));
    let (k, d, n) = (matrix(&j["stiffness"]), matrix(&j["damping"]), matrix(&j["inertia"]));
    for &l in &rates {
        let q = n * (l * l) + d * l + k;
        let sv = q.singular_values();
        assert!(sv.min() <= 1e-9 * sv.max(), "lambda = {l}: singular values {sv}");
    }
    let a = bin().args(["inspect", "--platform", arg, "--pose", "x=0.01"]).assert().success();
    let text = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    for want in [
        "stable   NO".to_owned(),
        format!("UNSTABLE: positive real eigenvalue {:.6e}", rates[0]),
        "verdict UNSTABLE".to_owned(),
        "mu^2 ".to_owned(),
    ] {
        assert!(text.contains(&want), "{want:?} not in\n{text}");
    }
    assert!(!text.contains("NaN") && !text.contains(" Hz "), "{text}");
}

#[test]
fn without_a_load_the_load_keys_are_null() {
    let j = json(&[]);
    for key in ["stable", "leg_forces_n", "geometric_stiffness", "leg_force_max_n", "divergence_rates_per_s"] {
        assert!(j[key].is_null(), "{key}: {}", j[key]);
    }
    assert_eq!(j["overloaded"].as_bool(), Some(false));
}
