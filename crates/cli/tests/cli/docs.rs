//! The README stays in step with the code: the main command, the test command, every
//! column, every flag.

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
    ] {
        assert!(r.contains(flag), "{flag} not in the README");
    }
}
