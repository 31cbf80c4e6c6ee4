//! `completions` and `man`: the bash completion script loaded in a real bash completes what
//! the command takes; the manual page renders with `man` without a warning and documents
//! every flag that each command's `--help` lists.

use std::collections::BTreeSet;
use std::process::Command;

use crate::common::bin;

/// `stdout` of a successful run of the binary.
fn stdout_of(args: &[&str]) -> String {
    let out = bin().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The words bash's completion function of `stewart-sweep` offers for the command line
/// `words`, the cursor at the end of the last word: the script is sourced in a real `bash`
/// and its function (the one `complete -p` names) called as bash calls it, with COMP_WORDS,
/// COMP_CWORD, COMP_LINE and COMP_POINT.
fn bash_complete(script: &std::path::Path, words: &[&str]) -> Vec<String> {
    let driver = r#"
set -u
source "$1"; shift
spec=$(complete -p stewart-sweep)
fn=$(printf '%s\n' "$spec" | sed -n 's/.* -F \([^ ]*\) .*/\1/p')
[ -n "$fn" ] || { echo "no completion function in: $spec" >&2; exit 3; }
COMP_WORDS=("$@")
COMP_CWORD=$(( $# - 1 ))
COMP_LINE="$*"
COMP_POINT=${#COMP_LINE}
COMPREPLY=()
prev=""
[ "$COMP_CWORD" -gt 0 ] && prev=${COMP_WORDS[COMP_CWORD-1]}
"$fn" stewart-sweep "${COMP_WORDS[COMP_CWORD]}" "$prev"
printf '%s\n' "${COMPREPLY[@]}"
"#;
    let out = Command::new("bash").arg("-c").arg(driver).arg("bash").arg(script).args(words).output().unwrap();
    assert!(out.status.success(), "{words:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().lines().filter(|l| !l.is_empty()).map(|l| l.trim_end().to_owned()).collect()
}

#[test]
fn bash_completes_flags_subcommands_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("stewart-sweep.bash");
    std::fs::write(&script, stdout_of(&["completions", "bash"])).unwrap();
    assert_eq!(bash_complete(&script, &["stewart-sweep", "--fr"]), ["--frame"]);
    assert_eq!(bash_complete(&script, &["stewart-sweep", "--max-p"]), ["--max-poses"]);
    assert_eq!(bash_complete(&script, &["stewart-sweep", "cert"]), ["certify"]);
    assert_eq!(bash_complete(&script, &["stewart-sweep", "compl"]), ["completions"]);
    assert_eq!(bash_complete(&script, &["stewart-sweep", "inspect", "--js"]), ["--json"]);
    assert_eq!(bash_complete(&script, &["stewart-sweep", "plot", "m.parquet", "--red"]), ["--reduce"]);
    // a value of a ValueEnum flag, and a shell of `completions`
    assert_eq!(bash_complete(&script, &["stewart-sweep", "--compression", "l"]), ["lz4"]);
    assert_eq!(bash_complete(&script, &["stewart-sweep", "completions", "fi"]), ["fish"]);
}

#[test]
fn zsh_and_fish_scripts_name_the_commands_and_flags() {
    let zsh = stdout_of(&["completions", "zsh"]);
    assert!(zsh.starts_with("#compdef stewart-sweep"), "{}", &zsh[..80.min(zsh.len())]);
    let fish = stdout_of(&["completions", "fish"]);
    for name in ["certify", "inspect", "plot", "summary", "init", "verify", "completions", "man"] {
        assert!(zsh.contains(&format!("'{name}:")), "zsh: {name}");
        assert!(fish.contains(&format!("-a \"{name}\"")), "fish: {name}");
    }
    assert!(zsh.contains("'--frame=["), "zsh: --frame");
    assert!(fish.contains("-l frame"), "fish: --frame");
    let bad = bin().args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("tcsh") && err.contains("bash, elvish, fish, powershell, zsh"), "{err}");
}

/// The long flags a `--help` text lists.
fn flags_in_help(help: &str) -> BTreeSet<String> {
    let mut flags = BTreeSet::new();
    for line in help.lines() {
        let t = line.trim_start();
        if !t.starts_with('-') {
            continue;
        }
        for word in t.split([' ', ',', '=', '<', '[']) {
            if let Some(name) = word.strip_prefix("--")
                && !name.is_empty()
                && name.chars().all(|c| c.is_ascii_lowercase() || c == '-')
            {
                flags.insert(format!("--{name}"));
            }
        }
    }
    flags
}

#[test]
fn the_man_page_renders_without_warnings_and_has_every_flag() {
    let roff = stdout_of(&["man"]);
    assert!(roff.contains("\n.TH stewart-sweep 1 "), "{}", &roff[..200.min(roff.len())]);
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("stewart-sweep.1");
    std::fs::write(&page, &roff).unwrap();
    // man-db renders it with groff, every warning on (Debian's man-db; scripts/test.sh
    // installs it where missing)
    let out = Command::new("man")
        .args(["--warnings=all", "-l"])
        .arg(&page)
        .env("LC_ALL", "C.UTF-8")
        .env("MANWIDTH", "100")
        .env("MANPAGER", "cat")
        .env("PAGER", "cat")
        .output()
        .expect("man (man-db) must be installed");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && stderr.is_empty(), "man -l: {stderr}");
    // the rendered text, its hyphens and minus signs as ASCII
    let text = String::from_utf8(out.stdout).unwrap().replace(['\u{2010}', '\u{2212}'], "-");
    let mut sections = vec![(String::new(), stdout_of(&["--help"]))];
    for sub in ["summary", "inspect", "init", "plot", "certify", "verify", "completions", "man"] {
        sections.push((sub.to_owned(), stdout_of(&[sub, "--help"])));
    }
    let mut checked = 0;
    for (sub, help) in &sections {
        // the subcommand's part of the page: from its heading to the next one
        let part = if sub.is_empty() {
            text.split("STEWART-SWEEP SUMMARY").next().unwrap().to_owned()
        } else {
            let heading = format!("STEWART-SWEEP {}", sub.to_uppercase());
            let after = text.split_once(&heading).unwrap_or_else(|| panic!("no section {heading}")).1;
            after.split("\nSTEWART-SWEEP ").next().unwrap().split("\nVERSION").next().unwrap().to_owned()
        };
        let flags = flags_in_help(help);
        assert!(flags.contains("--help"), "{sub}: {flags:?}");
        checked += flags.len();
        for flag in &flags {
            assert!(part.contains(flag.as_str()), "{sub:?}: {flag} not in its part of the man page");
        }
    }
    assert!(checked > 40, "only {checked} flags found in the help texts");
    assert!(text.contains(env!("CARGO_PKG_VERSION")), "the version");
}
