//! The help tells the whole truth: `--columns` names every group of the column table with
//! its columns, `inspect --help` shows no empty default, and `init -o` keeps an existing
//! file unless `--force`, saying what it wrote.

use std::collections::BTreeMap;

use stewart_vib::{COLUMNS, Group};

use crate::common::{bin, files};

fn help(args: &[&str]) -> String {
    let out = bin().args(args).arg("--help").output().unwrap();
    assert!(out.status.success(), "{args:?} --help: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The paragraph of a flag in a `--help` text: from its line to the next flag's.
fn flag_paragraph(help: &str, flag: &str) -> String {
    let mut lines = help.lines().skip_while(|l| !l.trim_start().starts_with(flag));
    let first = lines.next().unwrap_or_else(|| panic!("{flag} not in\n{help}"));
    let rest = lines.take_while(|l| !l.trim_start().starts_with('-') && !l.trim().is_empty());
    std::iter::once(first).chain(rest).map(str::trim).collect::<Vec<_>>().join(" ")
}

/// `l1_m…l6_m` → `l1_m, l2_m, …, l6_m`: the number counted from the first name's to the
/// last's, the rest of the name the same.
fn expand(item: &str) -> Vec<String> {
    let Some((first, last)) = item.split_once('…') else { return vec![item.to_owned()] };
    let number = |s: &str| -> (String, u32, String) {
        let i = s.find(|c: char| c.is_ascii_digit()).unwrap_or_else(|| panic!("no number in {s}"));
        let j = i + s[i..].find(|c: char| !c.is_ascii_digit()).unwrap_or(s.len() - i);
        (s[..i].to_owned(), s[i..j].parse().unwrap(), s[j..].to_owned())
    };
    let ((pre, a, post), (pre2, b, post2)) = (number(first), number(last));
    assert_eq!((&pre, &post), (&pre2, &post2), "{item}: not one name counted");
    (a..=b).map(|k| format!("{pre}{k}{post}")).collect()
}

#[test]
fn columns_help_lists_every_group_of_the_column_table_with_its_columns() {
    let text = flag_paragraph(&help(&[]), "--columns");
    // "… plus groups NAME (COLUMN, FIRST…LAST, …), NAME (…), all, …"
    let groups = text.split_once("plus groups ").unwrap_or_else(|| panic!("{text}")).1;
    let groups = groups.split_once("), all,").unwrap_or_else(|| panic!("{text}")).0;
    let mut listed: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for item in groups.split("), ") {
        let (name, columns) = item.split_once(" (").unwrap_or_else(|| panic!("{item:?} in {text}"));
        listed.insert(name.to_owned(), columns.split(", ").flat_map(expand).collect());
    }
    // every group but the pose and the default columns (always written), each with exactly
    // its columns, in the table's order
    let mut want: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for def in COLUMNS.iter().filter(|d| !matches!(d.group, Group::Pose | Group::Default)) {
        want.entry(def.group.name().to_owned()).or_default().push(def.name.to_owned());
    }
    assert!(want.len() >= 4 && want.contains_key("design") && want.contains_key("load"), "{want:?}");
    assert_eq!(listed, want, "--columns help: {text}");
    // each group the help names is a selection the sweep takes
    for (group, columns) in &want {
        let spec = stewart_vib::select_columns(group).unwrap();
        let names: Vec<&str> = spec.iter().map(|c| c.name()).collect();
        assert_eq!(names, *columns, "--columns {group}");
    }
}

#[test]
fn inspect_help_has_no_empty_default_and_no_pose_means_home() {
    let text = help(&["inspect"]);
    assert!(!text.contains("[default: \"\"]"), "{text}");
    let pose = flag_paragraph(&text, "--pose");
    assert!(pose.contains("(default: home)"), "{pose}");
    // no --pose, an empty one and the home pose spelled out are one report
    let run =
        |args: &[&str]| bin().arg("inspect").args(args).arg("--json").assert().success().get_output().stdout.clone();
    let home = stewart_vib::Platform::default().home().to_array_rad();
    let spelled = format!(
        "x={},y={},z={},roll={},pitch={},yaw={}",
        home[0],
        home[1],
        home[2],
        home[3].to_degrees(),
        home[4].to_degrees(),
        home[5].to_degrees()
    );
    let without = run(&[]);
    assert_eq!(without, run(&["--pose", ""]));
    assert_eq!(without, run(&["--pose", &spelled]));
    assert_ne!(without, run(&["--pose", "x=0.01"]), "a pose off home is another report");
}

#[test]
fn init_keeps_an_existing_file_unless_force_and_says_what_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.toml");
    let shown = path.display().to_string();
    bin().args(["init", "-o"]).arg(&path).assert().success().stdout("").stderr(format!("wrote {shown}\n"));
    let explicit = std::fs::read_to_string(&path).unwrap();
    assert!(explicit.contains("base_joints"), "{explicit}");
    // an edited file is kept: exit status 2, the file named, nothing else written
    std::fs::write(&path, "# my edits\n").unwrap();
    let out = bin().args(["init", "--symmetric", "-o"]).arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err, format!("Error: --out {shown:?}: the file exists; --force replaces it\n"));
    assert!(out.stdout.is_empty());
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "# my edits\n");
    assert_eq!(files(dir.path()), ["p.toml"]);
    // --force replaces it
    bin()
        .args(["init", "--symmetric", "--force", "-o"])
        .arg(&path)
        .assert()
        .success()
        .stderr(format!("wrote {shown}\n"));
    let symmetric = std::fs::read_to_string(&path).unwrap();
    assert!(symmetric.contains("[geometry.symmetric]"), "{symmetric}");
    assert_eq!(files(dir.path()), ["p.toml"]);
    // --force without -o is a usage error; on stdout nothing is refused
    assert_eq!(bin().args(["init", "--force"]).output().unwrap().status.code(), Some(2));
    bin().args(["init"]).assert().success().stderr("");
}
