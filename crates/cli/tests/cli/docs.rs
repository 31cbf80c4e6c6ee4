//! The README stays in step with the code: the main command, the test command, every
//! column, every flag, the picture.

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap()
}

#[test]
fn readme_leads_with_the_main_command_and_names_the_test_command() {
    let r = readme();
    let main = r#"cargo run --release -p stewart-sweep -- --grid "x=-0.1:0.1:101,y=-0.1:0.1:101" --out map.parquet"#;
    let first_block = r.split("```sh\n").nth(1).unwrap().lines().next().unwrap();
    assert_eq!(first_block, main);
    assert!(r.contains("Run all tests: `./scripts/test.sh`"));
    assert!(r.contains("## Rust library") && r.contains("## Python"));
}

#[test]
fn readme_lists_every_column_group_and_flag() {
    let r = readme();
    for c in stewart_vib::DEFAULT_COLUMNS {
        assert!(r.contains(&format!("`{}`", c.name())), "column {} not in the README", c.name());
    }
    // the optional groups are named by range
    for group in ["`l1_m … l6_m`", "`f1_hz … f6_hz`", "`zeta1 … zeta6`", "`h1_m … h6_m`"] {
        assert!(r.contains(group), "{group} not in the README");
    }
    for flag in [
        "--platform",
        "--grid",
        "--out",
        "--format",
        "--frame",
        "--columns",
        "--shard",
        "--threads",
        "--max-poses",
        "--quiet",
        "--pose",
        "--json",
        "--symmetric",
        "--x",
        "--y",
        "--value",
        "--where",
        "--reduce",
        "--size",
        "--box",
        "--tol",
        "--max-evals",
        "stewart-sweep certify",
        "stewart-sweep summary",
        "stewart-sweep verify",
        "stewart-sweep merge",
        "--compression",
        "examples/slurm/map.sbatch",
        "examples/slurm/summary.sbatch",
        "scripts/slurm-test.sh",
    ] {
        assert!(r.contains(flag), "{flag} not in the README");
    }
}

/// The README's picture is what `plot` makes of the quick start's map, as the README says.
#[test]
fn readme_picture_is_the_quick_start_map_plotted() {
    let r = readme();
    let command = "stewart-sweep plot map.parquet --x x --y y -o docs/map.png";
    assert!(r.contains(command) && r.contains("](docs/map.png)"));
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let committed = root.join("docs/map.png");
    let size = std::fs::metadata(&committed).unwrap().len();
    assert!(size < 200_000, "docs/map.png is {size} bytes");
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map.parquet");
    let grid = r.split("--grid \"").nth(1).unwrap().split('"').next().unwrap();
    assert_eq!(grid, "x=-0.1:0.1:101,y=-0.1:0.1:101");
    crate::common::bin().args(["--grid", grid, "--quiet", "--out"]).arg(&map).assert().success();
    let fresh = dir.path().join("map.png");
    crate::common::bin()
        .arg("plot")
        .arg(&map)
        .args(["--x", "x", "--y", "y", "--quiet", "-o"])
        .arg(&fresh)
        .assert()
        .success();
    let pixels = |p: &std::path::Path| {
        let mut reader =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(p).unwrap())).read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        ((info.width, info.height), buf)
    };
    assert!(
        pixels(&committed) == pixels(&fresh),
        "docs/map.png is not what plot draws now; rerun the README's quick start and `{command}`"
    );
}

#[test]
fn readme_lists_every_field_of_the_summarys_json() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("m.parquet");
    crate::common::bin().args(["--grid", "x=-0.1:0.1:3", "-q", "--out"]).arg(&map).assert().success();
    let a = crate::common::bin().arg("summary").arg(&map).arg("--json").assert().success();
    let j: serde_json::Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    let r = readme();
    let section = &r[r.find("## Summary of map files").unwrap()..];
    let section = &section[..section[3..].find("\n## ").unwrap()];
    let keys: Vec<&String> = j.as_object().unwrap().keys().collect();
    assert!(keys.len() >= 14, "{keys:?}");
    for k in keys {
        assert!(section.contains(&format!("`{k}`")), "--json field {k} not in the README's summary section");
    }
    for k in ["value", "verdict", "pose_id", "pose", "coordinates"] {
        assert!(j["min_margin"].get(k).is_some() && section.contains(&format!("`{k}`")), "{k}");
    }
    for k in ["path", "shard", "pose_ids"] {
        assert!(j["files"][0].get(k).is_some() && section.contains(&format!("`{k}`")), "{k}");
    }
}
