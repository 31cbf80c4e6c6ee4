//! `init` writes platform files that parse back; the example files parse and stay in sync.

use std::path::Path;

use stewart_vib::Platform;

use crate::common::{bin, files, read_parquet};

fn init(args: &[&str]) -> String {
    String::from_utf8(bin().arg("init").args(args).assert().success().get_output().stdout.clone()).unwrap()
}

#[test]
fn init_parses_back_to_the_default_platform() {
    let d = Platform::default();
    for args in [&[][..], &["--symmetric"][..]] {
        let text = init(args);
        assert_eq!(Platform::from_toml_str(&text).unwrap(), d, "init {args:?}");
        // every field is explained with its unit
        for unit in ["# kg, > 0", "kg m²", "N/m", "N s/m", "platform frame, m", "degrees", "optional"] {
            assert!(text.contains(unit), "{unit:?} not in\n{text}");
        }
    }
    assert!(init(&["--symmetric"]).contains("[geometry.symmetric]\nbase_radius = 0.5"));
}

#[test]
fn init_writes_a_file_with_o() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.toml");
    bin().args(["init", "--symmetric", "--name", "mine", "-o"]).arg(&path).assert().success().stdout("");
    assert_eq!(files(dir.path()), ["p.toml"]);
    let p = Platform::from_path(&path).unwrap();
    assert_eq!(p.name(), "mine");
    // and the sweep reads it, recording it in the metadata
    let out = dir.path().join("m.parquet");
    bin().args(["--grid", "x=0:0.01:3", "-q", "--platform"]).arg(&path).arg("--out").arg(&out).assert().success();
    let pq = read_parquet(&out);
    assert_eq!(Platform::from_json_str(&pq.kv["stewart_vib.platform"]).unwrap(), p);
}

fn examples() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

#[test]
fn every_example_platform_parses() {
    let mut n = 0;
    for e in std::fs::read_dir(examples()).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            Platform::from_path(&path).unwrap_or_else(|err| panic!("{}: {err}", path.display()));
            n += 1;
        }
    }
    assert!(n >= 2, "examples/ should hold the platform files");
}

#[test]
fn example_files_are_what_init_writes() {
    // regenerate with: stewart-sweep init --name hydraulic-6-6 --force -o examples/hydraulic-6-6.toml
    let explicit = std::fs::read_to_string(examples().join("hydraulic-6-6.toml")).unwrap();
    assert_eq!(explicit, init(&["--name", "hydraulic-6-6"]));
    let symmetric = std::fs::read_to_string(examples().join("symmetric-6-6.toml")).unwrap();
    assert_eq!(symmetric, init(&["--symmetric", "--name", "symmetric-6-6"]));
}
