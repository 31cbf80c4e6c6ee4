//! The column lists in the README and in docs/COLUMNS.md are the core's column table,
//! rendered: a changed column fails here until the documents are regenerated
//! (`UPDATE_DOCS=1 cargo nextest run -E 'test(column_lists)'` rewrites them).

use std::path::Path;

use stewart_vib::{Group, markdown_table};

/// The text between the markers `<!-- begin name -->` and `<!-- end name -->`.
fn replace_between(text: &str, name: &str, body: &str) -> String {
    let (begin, end) = (format!("<!-- begin {name} -->\n"), format!("<!-- end {name} -->"));
    let i = text.find(&begin).unwrap_or_else(|| panic!("no {begin:?} marker")) + begin.len();
    let j = i + text[i..].find(&end).unwrap_or_else(|| panic!("no {end:?} marker"));
    format!("{}{body}{}", &text[..i], &text[j..])
}

fn check(path: &Path, sections: &[(&str, &[Group])]) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut want = text.clone();
    for (name, groups) in sections {
        want = replace_between(&want, name, &markdown_table(groups));
    }
    if want != text {
        if std::env::var_os("UPDATE_DOCS").is_some() {
            std::fs::write(path, &want).unwrap();
        } else {
            panic!("{} is out of date with the column table; rerun with UPDATE_DOCS=1", path.display());
        }
    }
}

#[test]
fn column_lists_are_the_column_table() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    check(&root.join("README.md"), &[("default columns", &[Group::Pose, Group::Default])]);
    check(
        &root.join("docs/COLUMNS.md"),
        &[
            ("pose columns", &[Group::Pose]),
            ("default columns", &[Group::Default]),
            ("legs columns", &[Group::Legs]),
            ("modes columns", &[Group::Modes]),
            ("design columns", &[Group::Design]),
            ("load columns", &[Group::Load]),
        ],
    );
}

/// The text between `<!-- begin name -->` and `<!-- end name -->`.
fn between<'a>(text: &'a str, name: &str) -> &'a str {
    let (begin, end) = (format!("<!-- begin {name} -->\n"), format!("<!-- end {name} -->"));
    let i = text.find(&begin).unwrap_or_else(|| panic!("no {begin:?} marker")) + begin.len();
    let j = i + text[i..].find(&end).unwrap_or_else(|| panic!("no {end:?} marker"));
    &text[i..j]
}

/// The README's Rust examples are the crate README's, which the core crate compiles and
/// runs as doctests (the packaged crate holds only its own README).
#[test]
fn readme_rust_examples_are_the_crate_readme_doctests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let crate_readme = std::fs::read_to_string(root.join("crates/core/README.md")).unwrap();
    let examples = between(&crate_readme, "rust examples");
    assert!(examples.matches("fn main() -> Result<(), stewart_vib::Error>").count() >= 2, "{examples}");
    let path = root.join("README.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let want = replace_between(&text, "rust examples", examples);
    if want != text {
        if std::env::var_os("UPDATE_DOCS").is_some() {
            std::fs::write(&path, &want).unwrap();
        } else {
            panic!("README.md's Rust examples differ from crates/core/README.md's; rerun with UPDATE_DOCS=1");
        }
    }
}

#[test]
fn marker_replacement_keeps_the_rest() {
    let t = "a\n<!-- begin x -->\nold\n<!-- end x -->\nb\n";
    assert_eq!(replace_between(t, "x", "new\n"), "a\n<!-- begin x -->\nnew\n<!-- end x -->\nb\n");
}
