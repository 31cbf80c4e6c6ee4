//! `stewart-sweep summary` over the shards of a sweep, against the summary that a single
//! sweep of the whole grid prints, and against the whole map read back; missing shards,
//! overlaps, files of another sweep and files that are not maps.

use std::path::{Path, PathBuf};

use serde_json::Value as Json;

use crate::common::{Cell, bin, read_parquet};

/// 7 × 5 × 4 = 140 poses, half of them unreachable (z = 0.9 m is beyond the stroke).
const GRID: &str = "x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.55:0.9:4";

/// Sweep `args` (with `--grid GRID`) into `out`; its stderr.
fn sweep(out: &Path, args: &[&str]) -> String {
    if let Some(parent) = out.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    let a = bin().args(["--grid", GRID]).args(args).arg("--out").arg(out).assert().success();
    String::from_utf8(a.get_output().stderr.clone()).unwrap()
}

/// The summary a sweep of the whole grid prints on stderr, without its last two lines
/// (time and rate; `wrote PATH`), and the whole map's path.
fn single_run(dir: &Path, args: &[&str]) -> (String, PathBuf) {
    let out = dir.join("whole.parquet");
    let err = sweep(&out, args);
    let lines: Vec<&str> = err.lines().collect();
    let n = lines.len();
    assert!(n > 3 && lines[n - 2].ends_with(" poses/s") && lines[n - 1].starts_with("wrote "), "{err}");
    let mut text = lines[..n - 2].join("\n");
    text.push('\n');
    (text, out)
}

/// Shards `1/n … n/n` (those in `which`) as `dir/maps/shard-K.parquet`, quietly.
fn shards(dir: &Path, n: u64, which: impl IntoIterator<Item = u64>, args: &[&str]) -> Vec<PathBuf> {
    which
        .into_iter()
        .map(|k| {
            let out = dir.join(format!("maps/shard-{k}.parquet"));
            let shard = format!("{k}/{n}");
            sweep(&out, &[args, &["-q", "--shard", &shard]].concat());
            out
        })
        .collect()
}

/// `summary ARGS…`: exit status, stdout, stderr.
fn summary<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (i32, String, String) {
    let out = bin().arg("summary").args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

/// A failure: exit status `code`, nothing on stdout, one line on stderr holding `want`.
fn fails<S: AsRef<std::ffi::OsStr>>(args: &[S], code: i32, want: &[&str]) -> String {
    let (status, out, err) = summary(args);
    assert_eq!(status, code, "{err}");
    assert!(out.is_empty(), "stdout: {out}");
    assert!(err.starts_with("Error: ") && err.trim_end().lines().count() == 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for w in want {
        assert!(err.contains(w), "{w:?} not in {err}");
    }
    err
}

#[test]
fn shards_summarise_to_the_single_runs_summary() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (want, _) = single_run(d, &[]);
    assert!(want.contains("140 poses: 70 reachable") && want.contains("over-damping every reachable pose"), "{want}");
    let files = shards(d, 4, [3, 1, 4, 2], &[]);
    // files in any order, the folder, a glob pattern, a folder with Hive-style sub-folders
    let (code, text, err) = summary(&files);
    assert_eq!((code, err.as_str()), (0, ""));
    assert_eq!(text, want);
    assert_eq!(summary(&[d.join("maps")]).1, want);
    assert_eq!(summary(&[d.join("maps/shard-*.parquet")]).1, want);
    for k in 1..=4 {
        let hive = d.join(format!("hive/shard={k}"));
        std::fs::create_dir_all(&hive).unwrap();
        std::fs::rename(d.join(format!("maps/shard-{k}.parquet")), hive.join("part.parquet")).unwrap();
    }
    assert_eq!(summary(&[d.join("hive")]).1, want);
    // the whole map alone, too
    assert_eq!(summary(&[d.join("whole.parquet")]).1, want);
}

#[test]
fn summary_of_another_platform_and_frame_and_three_shards() {
    // a platform with more damping (every pose over-damped is not the point: the numbers
    // differ from the default's) and another frame: what the summary reads from the files
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let init = bin().arg("init").assert().success();
    let text = String::from_utf8(init.get_output().stdout.clone()).unwrap().replace("damping = 8e4 ", "damping = 9e4 ");
    let platform = d.join("damped.toml");
    std::fs::write(&platform, text).unwrap();
    let p = platform.to_str().unwrap();
    let args = ["--platform", p, "--frame", "base", "--columns", "legs"];
    let (want, _) = single_run(d, &args);
    assert!(want.contains("the platform has xi = 4.500000e-3 s"), "{want}");
    shards(d, 3, 1..=3, &args);
    assert_eq!(summary(&[d.join("maps")]).1, want);
}

/// The number after `key` in `text`, up to the next space, comma or bracket.
fn after<'a>(text: &'a str, key: &str) -> &'a str {
    let rest = &text[text.find(key).unwrap_or_else(|| panic!("{key:?} not in {text}")) + key.len()..];
    rest.split([' ', ',', ']', ')']).next().unwrap()
}

#[test]
fn json_fields_are_the_texts_and_the_maps_values() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (text, whole) = single_run(d, &[]);
    let files = shards(d, 4, 1..=4, &[]);
    let (code, out, _) = summary(&[&["--json".into()], &files[..]].concat());
    assert_eq!(code, 0);
    let j: Json = serde_json::from_str(&out).unwrap();

    // the text's values, formatted as the text formats them
    let line =
        |prefix: &str| text.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("{prefix}: {text}"));
    let counts = line("140 poses");
    assert_eq!(j["poses"], 140);
    assert_eq!(j["reachable"].to_string(), after(counts, "poses: "));
    assert_eq!(j["overdamped"].to_string(), after(counts, "), "));
    assert_eq!(j["singular"], 0);
    assert!(j["first_singular"].is_null());
    let margin = line("smallest margin");
    assert_eq!(format!("{:.4}", j["min_margin"]["value"].as_f64().unwrap()), after(margin, "smallest margin "));
    assert_eq!(j["min_margin"]["verdict"], "oscillates");
    assert_eq!(
        format!("pose {}: {}", j["min_margin"]["pose_id"], j["min_margin"]["pose"].as_str().unwrap()),
        margin.split(" at ").nth(1).unwrap()
    );
    let xi = line("over-damping");
    let x = &j["max_xi_req_s"];
    assert_eq!(format!("{:.6e}", x["value"].as_f64().unwrap()), after(xi, ">= "));
    assert!(xi.contains(&format!("(worst at pose {}: {})", x["pose_id"], x["pose"].as_str().unwrap())), "{xi}");
    let deltas: Vec<String> =
        j["leg_damping_n_s_per_m"].as_array().unwrap().iter().map(|v| format!("{:.4e}", v.as_f64().unwrap())).collect();
    assert!(xi.ends_with(&format!("delta = [{}] N s/m", deltas.join(", "))), "{xi}");
    assert_eq!(format!("{:.6e}", j["platform_xi_s"].as_f64().unwrap()), after(line("  the platform"), "xi = "));
    assert_eq!(
        format!("({:.3} x the required)", j["xi_ratio"].as_f64().unwrap()),
        line("  the platform").split(" s ").nth(1).unwrap()
    );

    // the values against the whole map, read back with the parquet crate: the counts, the
    // smallest margin and the largest xi_req_s over reachable poses, and δ = ξ·k with the
    // default platform's k = 2e7 N/m
    let t = read_parquet(&whole).table;
    let reachable: Vec<usize> = (0..t.rows.len()).filter(|&i| t.get(i, "reachable") == Cell::B(Some(true))).collect();
    assert_eq!(j["reachable"].as_u64().unwrap(), reachable.len() as u64);
    let over = reachable.iter().filter(|&&i| t.get(i, "overdamped") == Cell::B(Some(true))).count();
    assert_eq!(j["overdamped"].as_u64().unwrap(), over as u64);
    let extreme = |name: &str, pick: fn(f64, f64) -> bool| {
        let mut best: Option<(f64, usize)> = None;
        for &i in &reachable {
            let v = t.get(i, name).f().unwrap();
            if best.is_none_or(|(b, _)| pick(v, b)) {
                best = Some((v, i));
            }
        }
        best.unwrap()
    };
    let (m, mi) = extreme("margin", |a, b| a < b);
    assert_eq!(
        (j["min_margin"]["value"].as_f64().unwrap(), j["min_margin"]["pose_id"].as_u64().unwrap()),
        (m, mi as u64)
    );
    let (x_req, xi_row) = extreme("xi_req_s", |a, b| a > b);
    assert_eq!((x["value"].as_f64().unwrap(), x["pose_id"].as_u64().unwrap()), (x_req, xi_row as u64));
    let coords: Vec<f64> = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"]
        .iter()
        .map(|c| t.get(xi_row, c).f().unwrap())
        .collect();
    assert_eq!(x["coordinates"], serde_json::json!(coords));
    for d in j["leg_damping_n_s_per_m"].as_array().unwrap() {
        assert_eq!(d.as_f64().unwrap(), x_req * 2.0e7);
    }
    assert_eq!(j["xi_ratio"].as_f64().unwrap(), 0.004 / x_req);

    // what the files are
    assert_eq!(j["files"].as_array().unwrap().len(), 4);
    assert_eq!(j["files"][1]["shard"], "2/4");
    assert_eq!(j["files"][1]["pose_ids"], serde_json::json!([35, 70]));
    assert_eq!(j["grid"], "x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.55:0.9:4,roll=0,pitch=0,yaw=0");
    assert_eq!((j["frame"].as_str(), j["platform"].as_str()), (Some("com"), Some("default-6-6")));
}

#[test]
fn missing_and_overlapping_shards_are_exit_status_1() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let files = shards(d, 4, [1, 3, 4], &[]);
    fails(
        &files,
        1,
        &[
            "the 3 files hold 105 of the grid's 140 poses: missing shard 2/4 (pose ids 35..70); rerun it with --shard 2/4",
        ],
    );
    fails(
        &files[..1],
        1,
        &[
            "missing shards 2/4 (pose ids 35..70), 3/4 (pose ids 70..105), 4/4 (pose ids 105..140); rerun them with --shard 2/4, --shard 3/4, --shard 4/4",
        ],
    );
    std::fs::copy(&files[1], d.join("maps/copy-of-3.parquet")).unwrap();
    let all = shards(d, 4, [2], &[]);
    assert!(all[0].exists());
    let err = fails(
        &[d.join("maps")],
        1,
        &["pose ids 70..105 are in two files", "copy-of-3.parquet", "shard-3.parquet", "keep one"],
    );
    assert!(!err.contains("missing"), "{err}");
}

#[test]
fn a_file_of_another_sweep_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let files = shards(d, 2, [1], &[]);
    let other = d.join("other.parquet");
    bin()
        .args(["--grid", "x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.55:0.9:3", "-q", "--shard", "2/2", "--out"])
        .arg(&other)
        .assert()
        .success();
    let q = format!("{:?}", other.display().to_string());
    fails(
        &[&files[0], &other],
        1,
        &[&q, "not a shard of the same map: its stewart_vib.grid is \"x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.55:0.9:3,"],
    );
    let framed = d.join("framed.parquet");
    bin().args(["--grid", GRID, "-q", "--frame", "base", "--shard", "2/2", "--out"]).arg(&framed).assert().success();
    fails(&[&files[0], &framed], 1, &["framed.parquet", "stewart_vib.frame is \"base\", not \"com\""]);
    let init = bin().arg("init").assert().success();
    let text =
        String::from_utf8(init.get_output().stdout.clone()).unwrap().replace("stiffness = 2e7 ", "stiffness = 3e7 ");
    std::fs::write(d.join("stiff.toml"), text).unwrap();
    let stiff = d.join("stiff.parquet");
    bin()
        .args(["--grid", GRID, "-q", "--shard", "2/2", "--platform"])
        .arg(d.join("stiff.toml"))
        .arg("--out")
        .arg(&stiff)
        .assert()
        .success();
    fails(
        &[&files[0], &stiff],
        1,
        &["stiff.parquet", "stewart_vib.platform is another platform: legs.stiffness[0] is 30000000.0, not 20000000.0"],
    );
}

#[test]
fn arguments_that_are_not_maps_are_exit_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let csv = d.join("map.csv");
    sweep(&csv, &["-q"]);
    fails(&[&csv], 2, &["map.csv", "not a Parquet file"]);
    fails(&[d.join("nope.parquet")], 2, &["nope.parquet", "no such file or folder"]);
    fails(&[d.join("*.parquet")], 2, &["*.parquet", "no file matches the pattern"]);
    fails(&[d.to_path_buf()], 2, &["the folder holds no .parquet file"]);
    // no argument at all: clap's usage error
    let (code, out, err) = summary::<&str>(&[]);
    assert!(code == 2 && out.is_empty() && err.contains("FILE|DIR|GLOB"), "{code} {err}");
}
