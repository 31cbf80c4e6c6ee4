//! Every bad input: exit status 2, one line on stderr naming the argument and the value,
//! no output file, no panic.

use std::path::Path;

use crate::common::{bin, files};

/// Run a sweep into an empty folder with `args`; check the failure contract and return stderr.
fn fails(dir: &Path, args: &[&str], expect: &[&str]) -> String {
    let out = dir.join("map.parquet");
    let a = bin().args(args).arg("--out").arg(&out).current_dir(dir).assert().code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(a.get_output().stdout.is_empty(), "{args:?}: stdout not empty");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: not one line: {stderr}");
    assert!(stderr.starts_with("Error: "), "{args:?}: {stderr}");
    for e in expect {
        assert!(stderr.contains(e), "{args:?}: expected {e:?} in {stderr}");
    }
    let left: Vec<String> = files(dir)
        .into_iter()
        .filter(|f| !Path::new(f).extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")))
        .collect();
    assert!(left.is_empty(), "{args:?} left files {left:?}");
    stderr
}

#[test]
fn bad_grids() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fails(d, &["--grid", "x=1:0:0"], &["--grid", "x=1:0:0", "count"]);
    fails(d, &["--grid", "x=a:b:3"], &["--grid", "x=a:b:3", "not a number"]);
    fails(d, &["--grid", "q=1"], &["--grid", "\"q\"", "unknown axis"]);
    fails(d, &["--grid", "x=0,y=1,x=2"], &["--grid", "\"x\"", "twice"]);
    fails(d, &["--grid", "x=0:1"], &["--grid", "x=0:1", "START:STOP:COUNT"]);
    fails(d, &["--grid", "x=0:1:2.5"], &["--grid", "2.5"]);
    fails(d, &["--grid", "roll=inf"], &["--grid", "roll=inf", "finite"]);
    fails(d, &["--grid", "x"], &["--grid", "NAME=VALUE"]);
    // an unset shell variable: refused, not the home pose alone
    fails(d, &["--grid", ""], &["--grid \"\"", "empty", "--grid z=0.6", "leave --grid out"]);
    fails(d, &["--grid", "  "], &["--grid \"  \"", "empty"]);
}

#[test]
fn platforms_that_cannot_stand_at_home() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let default =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/hydraulic-6-6.toml"))
            .unwrap();
    let write = |name: &str, text: String| {
        std::fs::write(d.join(name), text).unwrap();
        d.join(name).to_string_lossy().into_owned()
    };
    // six base joints at one point
    let start = default.find("base_joints = [").unwrap();
    let end = start + default[start..].find("\n]").unwrap() + 2;
    let one_point =
        format!("{}base_joints = [{}]{}", &default[..start], ["[0.0, 0.0, 0.0]"; 6].join(", "), &default[end..]);
    let f = write("one-point.toml", one_point);
    fails(d, &["--platform", &f], &["--platform", "one-point.toml", "geometry:", "cannot hold the platform"]);
    // a home pose with the legs beyond their stroke
    let high = default.replace("position = [0.0, 0.0, 0.6]", "position = [0.0, 0.0, 1.5]");
    assert_ne!(high, default, "test bug: the home position is not in the example");
    let f = write("high.toml", high);
    fails(d, &["--platform", &f], &["--platform", "high.toml", "home:", "outside its stroke", "legs.length_max"]);
}

#[test]
fn grid_over_the_size_cap() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // the default cap is 1e8 poses
    fails(d, &["--grid", "x=-0.1:0.1:100000,y=-0.1:0.1:10000"], &["--grid", "1000000000 poses", "--max-poses"]);
    fails(d, &["--grid", "x=-0.1:0.1:20,y=-0.1:0.1:20", "--max-poses", "399"], &["400 poses", "--max-poses 399"]);
    // raising the cap lets it run
    bin()
        .args(["--grid", "x=-0.1:0.1:20,y=-0.1:0.1:20", "--max-poses", "400", "-q", "--out"])
        .arg(d.join("ok.csv"))
        .assert()
        .success();
    assert_eq!(files(d), ["ok.csv"]);
}

#[test]
fn shard_auto_outside_a_job_array() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map.parquet");
    let mut cmd = bin();
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_MAX",
        "SLURM_ARRAY_TASK_STEP",
        "SLURM_ARRAY_TASK_COUNT",
    ] {
        cmd.env_remove(v);
    }
    let a = cmd.args(["--shard", "auto", "--out"]).arg(&out).assert().code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    for e in ["Error: --shard auto: SLURM_ARRAY_TASK_ID", "Slurm job array", "--shard K/N"] {
        assert!(stderr.contains(e), "expected {e:?} in {stderr}");
    }
    // ids that are not evenly spaced: task 3 of --array=1,3,7, with the variables Slurm 22.05
    // sets (STEP 1, so that (3 - 1)/1 + 1 would be shard 3 of 3): no guess
    let a = bin()
        .envs([
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ])
        .args(["--shard", "auto", "--out"])
        .arg(&out)
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(stderr.contains("evenly spaced") && stderr.contains("SLURM_ARRAY_TASK_ID=3"), "{stderr}");
    assert!(files(dir.path()).is_empty());
}

#[test]
fn bad_shards() {
    let dir = tempfile::tempdir().unwrap();
    for s in ["0/4", "5/4", "1/0", "a/b", "3"] {
        fails(dir.path(), &["--shard", s], &["--shard", &format!("'{s}'"), "K/N"]);
    }
}

#[test]
fn bad_platform_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fails(d, &["--platform", "missing.toml"], &["--platform", "missing.toml", "could not read"]);
    let bad_mass = stewart_sweep_default().replace("mass = 50.0", "mass = -1.0");
    std::fs::write(d.join("neg.toml"), bad_mass).unwrap();
    fails(d, &["--platform", "neg.toml"], &["--platform", "neg.toml", "payload.mass", "-1"]);
    std::fs::write(d.join("syntax.toml"), "name = [\n").unwrap();
    fails(d, &["--platform", "syntax.toml"], &["--platform", "syntax.toml", "TOML"]);
    let unknown = stewart_sweep_default().replace("[payload]", "[payload]\nweight = 3.0");
    std::fs::write(d.join("unknown.toml"), unknown).unwrap();
    fails(d, &["--platform", "unknown.toml"], &["--platform", "unknown.toml", "weight"]);
}

/// The `init` file, as the base of broken variants.
fn stewart_sweep_default() -> String {
    String::from_utf8(bin().arg("init").assert().success().get_output().stdout.clone()).unwrap()
}

#[test]
fn bad_output_paths() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = d.join("no/such/folder/map.parquet");
    let a = bin().args(["--grid", "x=0"]).arg("--out").arg(&missing).assert().code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        stderr.contains("--out") && stderr.contains("no/such/folder") && stderr.contains("does not exist"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"));
    assert!(files(d).is_empty());
    let a = bin().args(["--grid", "x=0", "--out"]).arg(d.join("map.xlsx")).assert().code(2);
    let stderr = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(stderr.contains("--out") && stderr.contains("map.xlsx") && stderr.contains("--format"), "{stderr}");
    assert!(files(d).is_empty());
}

#[test]
fn bad_columns_frames_threads() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fails(d, &["--columns", "legs,f7_hz"], &["--columns", "f7_hz", "unknown column"]);
    fails(d, &["--frame", "world"], &["--frame", "world"]);
    fails(d, &["--threads", "0"], &["--threads", "'0'"]);
    fails(d, &["--format", "xlsx"], &["--format", "xlsx"]);
    fails(d, &["--compression", "gzip"], &["--compression", "gzip", "zstd, lz4, snappy, none"]);
    fails(d, &["--compression", "LZ4_RAW"], &["--compression", "LZ4_RAW"]);
}

#[test]
fn bad_inspect_poses() {
    for (pose, expect) in [("x=0:0.1:3", "axis x has 3 values"), ("w=1", "unknown axis"), ("x=abc", "not a number")] {
        let a = bin().args(["inspect", "--pose", pose]).assert().code(2);
        let stderr = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
        assert!(stderr.contains("--pose") && stderr.contains(pose) && stderr.contains(expect), "{stderr}");
        assert!(!stderr.contains("panicked"));
        assert!(a.get_output().stdout.is_empty());
    }
    let a = bin().args(["inspect", "--platform", "/nonexistent/p.toml"]).assert().code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("/nonexistent/p.toml"));
}

#[test]
fn usage_errors_exit_2() {
    // clap's own usage errors: no --out, an unknown flag
    for args in [&["--grid", "x=0"][..], &["--bogus"][..]] {
        let a = bin().args(args).assert().code(2);
        assert!(!String::from_utf8_lossy(&a.get_output().stderr).contains("panicked"));
    }
}
