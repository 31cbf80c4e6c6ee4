//! `stewart-sweep merge`: the shards of a sweep merged are the unsharded sweep's file byte
//! for byte (footer keys, row groups, page checksums), read by `verify` and `summary` as it
//! is; inputs that are damaged, incomplete, duplicated or of another map are refused by
//! name, and nothing is written then; the output is never one of the inputs.

use std::path::{Path, PathBuf};

use crate::common::{bin, read_parquet};

/// Over 640 000 poses: the unsharded map has more than one row group (closed on the byte
/// cap, at a window's end), and the shards' boundaries are nowhere near the windows'.
const BIG: &str = "x=-0.1:0.1:801,y=-0.1:0.1:801";
/// A small grid, 266 of its 961 poses unreachable (nulls in the analysis columns).
const SMALL: &str = "x=-0.3:0.3:31,y=-0.3:0.3:31,z=0.58";

/// Run the binary: exit status, stdout, stderr.
fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (i32, String, String) {
    let out = bin().args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

/// Sweep `grid` with `args` into `path`.
fn sweep(grid: &str, path: &Path, args: &[&str]) -> PathBuf {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    bin().args(["--grid", grid, "-q"]).args(args).arg("--out").arg(path).assert().success();
    path.to_owned()
}

/// The shards `k/n` of `grid` for each `k` of `ks`, as `dir/shard-K.parquet`.
fn shards(grid: &str, dir: &Path, ks: &[u64], n: u64, args: &[&str]) -> Vec<PathBuf> {
    ks.iter()
        .map(|k| {
            let shard = format!("{k}/{n}");
            let a: Vec<&str> = [&["--shard", shard.as_str()], args].concat();
            sweep(grid, &dir.join(format!("shard-{k}.parquet")), &a)
        })
        .collect()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Exit status `code`, one `Error:` line holding every one of `want`, no panic, and no
/// file at `out`.
fn refused(what: &str, (c, _, err): &(i32, String, String), code: i32, want: &[&str], out: &Path) {
    assert_eq!(*c, code, "{what}: {err}");
    assert!(err.starts_with("Error: ") && err.lines().count() == 1 && !err.contains("panicked"), "{what}: {err}");
    for w in want {
        assert!(err.contains(w), "{what}: {w:?} not in {err}");
    }
    assert!(!out.exists(), "{what}: wrote {}", out.display());
}

#[test]
fn merged_shards_are_the_unsharded_map_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let whole = sweep(BIG, &d.join("whole.parquet"), &[]);
    let parts = shards(BIG, &d.join("maps"), &[1, 2, 3], 3, &[]);
    let merged = d.join("merged.parquet");
    let (code, out, err) = run(&["merge", s(&d.join("maps")), "-o", s(&merged)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "");
    assert_eq!(err, format!("merged 3 files (641601 poses, 17 columns) into {:?}\n", s(&merged)));
    let (w, m) = (read_parquet(&whole), read_parquet(&merged));
    assert!(w.meta.num_row_groups() > 1, "the test needs a map of several row groups");
    assert_eq!(m.kv, w.kv, "footer keys");
    assert_eq!(m.kv["stewart_vib.shard"], "1/1");
    assert_eq!(m.kv["stewart_vib.pose_ids"], "0..641601");
    assert_eq!(m.schema.metadata(), w.schema.metadata(), "the Arrow schema's keys");
    assert!(std::fs::read(&merged).unwrap() == std::fs::read(&whole).unwrap(), "not the unsharded map's bytes");
    // read as the unsharded map is: verify passes it, the summary is the shards' and the whole's
    let (code, out, _) = run(&["verify", s(&merged)]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("shard 1/1, pose ids 0..641601") && out.contains("641601 poses exactly once"), "{out}");
    let summary = |args: &[&str]| {
        let (code, out, err) = run(&[&["summary"], args].concat());
        assert_eq!(code, 0, "{err}");
        out
    };
    let of_shards = summary(&parts.iter().map(|p| s(p)).collect::<Vec<_>>());
    assert_eq!(summary(&[s(&merged)]), of_shards);
    assert_eq!(summary(&[s(&whole)]), of_shards);
}

#[test]
fn merge_keeps_the_columns_codec_and_shards_of_any_count() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // shards of two counts that tile the grid (1/2 and 3/4, 4/4), the legs and modes columns
    // with their nulls (unreachable poses), lz4 asked of the merged file
    let cols = ["--columns", "legs,modes", "--compression", "lz4"];
    let whole = sweep(SMALL, &d.join("whole.parquet"), &cols);
    let mut parts = shards(SMALL, &d.join("maps"), &[1], 2, &cols[..2]);
    parts.extend(shards(SMALL, &d.join("maps"), &[3, 4], 4, &cols[..2]));
    let merged = d.join("merged.parquet");
    let mut args = vec!["merge", "-q", "--compression", "lz4", "-o", s(&merged)];
    args.extend(parts.iter().rev().map(|p| s(p)));
    let (code, out, err) = run(&args);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
    assert!(std::fs::read(&merged).unwrap() == std::fs::read(&whole).unwrap(), "not the unsharded map's bytes");
    let m = read_parquet(&merged);
    assert!(m.table.rows.iter().any(|r| r.iter().any(|c| c.same(crate::common::Cell::F(None)))), "nulls kept");
}

#[test]
fn bad_inputs_are_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let maps = d.join("maps");
    let parts = shards(SMALL, &maps, &[1, 2, 3], 3, &[]);
    let out = d.join("merged.parquet");
    let o = s(&out);
    // a missing shard: named, with the flag to rerun it
    refused(
        "missing",
        &run(&["merge", s(&parts[0]), s(&parts[2]), "-o", o]),
        1,
        &["missing shard 2/3", "--shard 2/3"],
        &out,
    );
    // a shard twice (a copy under another name): both files named
    let copy = d.join("copy-of-2.parquet");
    std::fs::copy(&parts[1], &copy).unwrap();
    refused(
        "duplicate",
        &run(&["merge", s(&maps), s(&copy), "-o", o]),
        1,
        &["in two files", "copy-of-2.parquet", "shard-2.parquet"],
        &out,
    );
    // a shard of another grid, sorting first: the odd one out is named, not shard-1
    let stray = sweep("x=-0.3:0.3:7,y=-0.3:0.3:31,z=0.58", &maps.join("a-stray.parquet"), &["--shard", "1/3"]);
    refused("stray", &run(&["merge", s(&maps), "-o", o]), 1, &["a-stray.parquet", "3 of the 4 files agree"], &out);
    std::fs::remove_file(stray).unwrap();
    // a damaged shard: the file, the column and the row group
    let mut bytes = std::fs::read(&parts[1]).unwrap();
    let good = bytes.clone();
    let at = bytes.len() / 3;
    bytes[at] ^= 0x10;
    std::fs::write(&parts[1], &bytes).unwrap();
    refused("damaged", &run(&["merge", s(&maps), "-o", o]), 1, &["shard-2.parquet", "damaged", "row group 0"], &out);
    std::fs::write(&parts[1], &good).unwrap();
    // the output among the inputs (by its name, or another path to it): refused, untouched
    let before = std::fs::read(&parts[0]).unwrap();
    for target in [parts[0].clone(), maps.join("../maps/shard-1.parquet")] {
        let (code, _, err) = run(&["merge", s(&maps), "-o", s(&target)]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("is one of the maps to merge") && err.contains("shard-1.parquet"), "{err}");
        assert!(std::fs::read(&parts[0]).unwrap() == before, "an input was changed");
    }
    // not Parquet, or not a map
    refused("csv", &run(&["merge", s(&maps), "-o", s(&d.join("m.csv"))]), 2, &["m.csv", ".parquet"], &d.join("m.csv"));
    std::fs::write(d.join("notes.parquet"), "not parquet").unwrap();
    refused("not parquet", &run(&["merge", s(&d.join("notes.parquet")), "-o", o]), 2, &["notes.parquet"], &out);
    // and with good inputs the merge goes through, leaving nothing but its file
    let (code, _, err) = run(&["merge", s(&maps), "-o", o, "-q"]);
    assert_eq!(code, 0, "{err}");
    let mut names: Vec<String> =
        std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["copy-of-2.parquet", "maps", "merged.parquet", "notes.parquet"]);
}
