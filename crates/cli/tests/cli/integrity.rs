//! Damaged maps: a bit flipped in each column's data pages of a sweep map, of a shard of a
//! sharded map and of certify's cells, and files truncated at several lengths. Every reader
//! (`summary`, `plot`, `verify`) refuses them with exit status 1, naming the file, the column
//! and the row group; an undamaged map reads as before and `verify` passes it.

use std::path::{Path, PathBuf};

use parquet::file::reader::{FileReader, SerializedFileReader};

use crate::common::bin;

/// 31 × 31 poses, a few unreachable at the corners (z = 0.58, low in the stroke).
const GRID: &str = "x=-0.15:0.15:31,y=-0.15:0.15:31,z=0.58";

/// Sweep `GRID` with `args` into `dir/name`; the path and the sweep's stderr.
fn sweep(dir: &Path, name: &str, args: &[&str]) -> (PathBuf, String) {
    let out = dir.join(name);
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    let a = bin().args(["--grid", GRID]).args(args).arg("--out").arg(&out).assert().success();
    (out, String::from_utf8(a.get_output().stderr.clone()).unwrap())
}

/// Run the binary: exit status, stdout, stderr.
fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (i32, String, String) {
    let out = bin().args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

/// Every column chunk of `path`: (column, row group, first byte, length), from its footer.
fn chunks(path: &Path) -> Vec<(String, usize, u64, u64)> {
    let r = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = Vec::new();
    for (g, group) in r.metadata().row_groups().iter().enumerate() {
        for c in group.columns() {
            let start = c.dictionary_page_offset().unwrap_or(c.data_page_offset());
            out.push((c.column_path().string(), g, start as u64, c.compressed_size() as u64));
        }
    }
    out
}

/// A copy of `path` as `to`, with bit `bit` of byte `at` flipped.
fn flipped(path: &Path, to: &Path, at: u64, bit: u8) -> PathBuf {
    let mut b = std::fs::read(path).unwrap();
    b[usize::try_from(at).unwrap()] ^= 1 << bit;
    std::fs::write(to, b).unwrap();
    to.to_owned()
}

/// Exit status 1, one `Error:` line on stderr holding every one of `want`, no panic.
fn refused(what: &str, (code, _, err): &(i32, String, String), want: &[&str]) {
    assert_eq!(*code, 1, "{what}: {err}");
    assert!(err.starts_with("Error: ") && !err.contains("panicked"), "{what}: {err}");
    for w in want {
        assert!(err.contains(w), "{what}: {w:?} not in {err}");
    }
}

/// `verify`'s verdict on damage: status 1, a `FAILED` line holding every one of `want`.
fn verify_refuses<S: AsRef<std::ffi::OsStr>>(args: &[S], want: &[&str]) {
    let (code, out, err) =
        run(&[&[std::ffi::OsStr::new("verify")], &args.iter().map(AsRef::as_ref).collect::<Vec<_>>()[..]].concat());
    assert_eq!(code, 1, "{out}{err}");
    let line = out.lines().find(|l| l.starts_with("FAILED")).unwrap_or_else(|| panic!("no FAILED line: {out}"));
    for w in want {
        assert!(line.contains(w), "{w:?} not in {line}");
    }
    assert!(err.starts_with("Error: ") && !err.contains("panicked"), "{err}");
}

/// The summary lines a sweep printed (without its timing line and `wrote PATH`).
fn summary_of_sweep(stderr: &str) -> String {
    let lines: Vec<&str> = stderr.lines().collect();
    let mut t = lines[..lines.len() - 2].join("\n");
    t.push('\n');
    t
}

#[test]
fn a_bit_flipped_in_any_column_is_named_by_every_reader() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (map, stderr) = sweep(d, "map.parquet", &[]);
    let name = map.to_str().unwrap();
    // undamaged: verify passes it, the summary is the sweep's, the plot is drawn
    let (code, out, err) = run(&["verify", name]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(out.lines().count(), 2, "{out}");
    assert!(out.lines().all(|l| l.starts_with("ok ")), "{out}");
    assert!(out.contains("961 poses exactly once"), "{out}");
    let (code, out, err) = run(&["summary", name]);
    assert_eq!((code, out.as_str()), (0, summary_of_sweep(&stderr).as_str()), "{err}");
    let chunks = chunks(&map);
    assert_eq!(chunks.len(), 17, "one row group of the default columns: {chunks:?}");
    for (column, group, start, len) in &chunks {
        // a bit in the column's last page, well inside its data
        let bad = flipped(&map, &d.join(format!("bad-{column}.parquet")), start + len - 2, 3);
        let bad_name = bad.to_str().unwrap();
        let want = [bad_name, &format!("column {column}, row group {group}"), "checksum mismatch"];
        refused(column, &run(&["summary", bad_name]), &want);
        let png = d.join(format!("{column}.png"));
        refused(column, &run(&["plot", bad_name, "--x", "x", "--y", "y", "-o", png.to_str().unwrap(), "-q"]), &want);
        assert!(!png.exists(), "{column}: a plot of a damaged map");
        verify_refuses(&[bad_name], &want);
    }
}

#[test]
fn a_damaged_shard_is_named_and_the_others_pass() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let shards: Vec<PathBuf> = (1..=3)
        .map(|k| sweep(d, &format!("maps/shard-{k}.parquet"), &["-q", "--shard", &format!("{k}/3")]).0)
        .collect();
    let (code, out, _) = run(&["verify", d.join("maps").to_str().unwrap()]);
    assert_eq!(code, 0, "{out}");
    assert_eq!(out.lines().filter(|l| l.starts_with("ok ")).count(), 4, "{out}");
    for (column, group, start, len) in chunks(&shards[1]) {
        flipped(&shards[1], &d.join("maps/shard-2.parquet.tmp"), start + len - 1, 6);
        let original = std::fs::read(&shards[1]).unwrap();
        std::fs::rename(d.join("maps/shard-2.parquet.tmp"), &shards[1]).unwrap();
        let want = ["shard-2.parquet", &format!("column {column}, row group {group}")];
        refused(&column, &run(&["summary", d.join("maps").to_str().unwrap()]), &want);
        verify_refuses(&[d.join("maps")], &want);
        let (_, out, _) = run(&["verify", d.join("maps").to_str().unwrap()]);
        assert!(out.lines().any(|l| l.starts_with("ok ") && l.contains("shard-1.parquet")), "{out}");
        assert!(out.lines().any(|l| l.starts_with("ok ") && l.contains("shard-3.parquet")), "{out}");
        std::fs::write(&shards[1], original).unwrap();
    }
}

#[test]
fn a_damaged_cell_map_is_named_by_verify() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cells = d.join("cells.parquet");
    bin().args(["certify", "--box", "x=-0.05:0.05,y=-0.05:0.05,yaw=-5:5", "--out"]).arg(&cells).assert().success();
    let (code, out, err) = run(&["verify", cells.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.starts_with("ok ") && out.contains("certify's cells"), "{out}");
    let chunks = chunks(&cells);
    assert_eq!(chunks.len(), 15, "{chunks:?}");
    for (column, group, start, len) in chunks {
        let bad = flipped(&cells, &d.join(format!("bad-{column}.parquet")), start + len - 1, 0);
        verify_refuses(&[&bad], &[bad.to_str().unwrap(), &format!("column {column}, row group {group}")]);
    }
}

#[test]
fn truncated_maps_are_damaged_not_data() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (map, _) = sweep(d, "map.parquet", &["-q"]);
    let bytes = std::fs::read(&map).unwrap();
    let n = bytes.len();
    for keep in [n - 1, n - 8, n - 100, n / 2, 100, 8, 4] {
        let cut = d.join(format!("cut-{keep}.parquet"));
        std::fs::write(&cut, &bytes[..keep]).unwrap();
        let name = cut.to_str().unwrap();
        let want = [name, "damaged"];
        refused(&format!("{keep} bytes"), &run(&["summary", name]), &want);
        let png = d.join("cut.png");
        refused(
            &format!("{keep} bytes"),
            &run(&["plot", name, "--x", "x", "--y", "y", "-o", png.to_str().unwrap()]),
            &want,
        );
        verify_refuses(&[name], &want);
    }
    // shorter than Parquet's magic: not a Parquet file at all (the wrong argument)
    for keep in [0, 3] {
        let cut = d.join(format!("cut-{keep}.parquet"));
        std::fs::write(&cut, &bytes[..keep]).unwrap();
        let (code, _, err) = run(&["summary", cut.to_str().unwrap()]);
        assert!(code == 2 && err.contains("not a Parquet file") && !err.contains("panicked"), "{code} {err}");
    }
}

#[test]
fn two_sweeps_to_one_out_leave_one_whole_map() {
    // Slurm resubmits start a second sweep with the same --out: two real processes at once,
    // of two different grids, leave exactly one of the two maps, byte for byte, never a mixture
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // (about 10^5 poses each: the two runs overlap for a good part of their time)
    let grids = ["x=-0.15:0.15:301,y=-0.15:0.15:301,z=0.58", "x=-0.1:0.1:201,y=-0.1:0.1:201,yaw=-5:5:3"];
    let sweep_to = |grid: &str, out: &Path| {
        std::process::Command::new(assert_cmd::cargo::cargo_bin!("stewart-sweep"))
            .args(["--grid", grid, "-q", "--threads", "1", "--out"])
            .arg(out)
            .spawn()
            .unwrap()
    };
    let want: Vec<Vec<u8>> = grids
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let out = d.join(format!("ref-{i}.parquet"));
            assert!(sweep_to(g, &out).wait().unwrap().success());
            std::fs::read(out).unwrap()
        })
        .collect();
    let out = d.join("map.parquet");
    for round in 0..4 {
        let mut a = sweep_to(grids[round % 2], &out);
        let mut b = sweep_to(grids[1 - round % 2], &out);
        assert!(a.wait().unwrap().success() && b.wait().unwrap().success(), "round {round}");
        let got = std::fs::read(&out).unwrap();
        assert!(got == want[0] || got == want[1], "round {round}: a map that is neither sweep's");
        let (code, text, err) = run(&["verify", out.to_str().unwrap()]);
        assert_eq!(code, 0, "round {round}: {text}{err}");
        // nothing else is left in the folder: no hidden temporary file of either writer
        let mut names: Vec<String> =
            std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        assert_eq!(names, ["map.parquet", "ref-0.parquet", "ref-1.parquet"], "round {round}");
    }
}
