//! The commit the command is built from, for `--version` and a map's `stewart_vib.version`:
//! `STEWART_SWEEP_COMMIT` is the short hash of git's HEAD when this crate is built from a
//! git checkout that tracks it, and empty otherwise (a packaged crate, an sdist, no git).
//!
//! The script reruns only when HEAD moves: when git's HEAD file, the branch's ref or the
//! packed refs change, not on every build.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rustc-env=STEWART_SWEEP_COMMIT={}", commit().unwrap_or_default());
}

/// `git` in this crate's folder: its stdout, trimmed, if it succeeded.
fn git(args: &[&str]) -> Option<String> {
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")?;
    let out = Command::new("git").args(args).current_dir(dir).output().ok()?;
    if !out.status.success() {
        return None;
    }
    Some(String::from_utf8(out.stdout).ok()?.trim().to_owned())
}

/// The short hash of HEAD, with the files to watch for a change of it, or `None` outside a
/// git checkout of this crate (a crate unpacked inside some other repository included).
fn commit() -> Option<String> {
    // this crate's manifest is tracked by the repository around it
    git(&["ls-files", "--error-unmatch", "Cargo.toml"])?;
    let hash = git(&["rev-parse", "--short", "HEAD"])?;
    let git_dir = PathBuf::from(git(&["rev-parse", "--absolute-git-dir"])?);
    let common = git(&["rev-parse", "--git-common-dir"]).map(PathBuf::from)?;
    let common =
        if common.is_absolute() { common } else { Path::new(&std::env::var_os("CARGO_MANIFEST_DIR")?).join(common) };
    // HEAD (another branch checked out, a detached HEAD moved), the branch's ref (a commit),
    // the packed refs (a ref packed by `git gc`). A path that does not exist would rerun the
    // script on every build: only existing ones, and for a branch without a loose ref the
    // folder it would appear in.
    let mut watch = vec![git_dir.join("HEAD"), common.join("packed-refs")];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        let mut r = common.join(&branch);
        while !r.exists() {
            match r.parent() {
                Some(p) if p.starts_with(&common) => r = p.to_path_buf(),
                _ => break,
            }
        }
        watch.push(r);
    }
    for path in watch.iter().filter(|p| p.exists()) {
        println!("cargo::rerun-if-changed={}", path.display());
    }
    Some(hash)
}
