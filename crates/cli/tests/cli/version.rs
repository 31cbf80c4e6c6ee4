//! `--version` names the crate's version and the commit the binary was built from, and so
//! does every map's `stewart_vib.version`.

use std::process::Command;

use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::common::{bin, read_parquet};

/// `git rev-parse --short HEAD` of the checkout this test is built from, `None` outside git.
fn head() -> Option<String> {
    let out = Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())?;
    Some(String::from_utf8(out.stdout).unwrap().trim().to_owned())
}

/// The version the binary must report: `0.1.0 (abc1234)` in a git checkout, else `0.1.0`.
pub(crate) fn expected() -> String {
    let version = env!("CARGO_PKG_VERSION");
    match head() {
        Some(commit) => format!("{version} ({commit})"),
        None => version.to_owned(),
    }
}

#[test]
fn version_is_the_crates_and_the_commits() {
    let out = bin().arg("--version").assert().success().get_output().stdout.clone();
    let want = expected();
    assert_eq!(String::from_utf8(out).unwrap(), format!("stewart-sweep {want}\n"));
}

#[test]
fn maps_and_certify_cells_carry_the_version_with_the_commit() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("m.parquet");
    bin().args(["--grid", "x=-0.1:0.1:3", "-q", "--out"]).arg(&map).assert().success();
    let kv = read_parquet(&map).kv;
    assert_eq!(kv["stewart_vib.version"], expected());
    assert_eq!(kv["stewart_vib.tool"], format!("stewart-sweep {}", expected()));
    let cells = dir.path().join("cells.parquet");
    bin().args(["certify", "--box", "x=-0.01:0.01", "--out"]).arg(&cells).assert().success();
    let reader = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&cells).unwrap()).unwrap();
    let kv = reader.metadata().file_metadata().key_value_metadata().unwrap();
    let version = kv.iter().find(|k| k.key == "stewart_vib.version").and_then(|k| k.value.clone());
    assert_eq!(version, Some(expected()));
}
