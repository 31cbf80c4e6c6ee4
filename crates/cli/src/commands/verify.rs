//! `stewart-sweep verify`: check map files before trusting them. Every file is opened as
//! the readers open it ([`MapFile::open`]: the footer and its `stewart_vib.*` keys, the
//! row count, and every page's checksum, see [`crate::pages`]); certify's cell files are
//! checked page by page too. Then the maps of a grid must belong together and cover it
//! exactly once. One line per file on stdout, then one for the whole; exit status 0 only
//! when every line says `ok`.

use std::fmt::Write as _;
use std::fs::File;
use std::path::Path;

use anyhow::{Result, anyhow, bail};
use parquet::file::metadata::ParquetMetaDataReader;
use rayon::prelude::*;

use super::print;
use crate::cli::VerifyArgs;
use crate::maps::{self, MapFile, Maps, quoted};
use crate::pages;

/// One file's verdict.
enum Verdict {
    /// A map of a grid, good so far (the coverage is checked over all of them).
    Map(Box<MapFile>),
    /// Another file of ours that is whole (certify's cells): its line.
    Other(String),
    /// What is wrong with it (the message names the file).
    Bad(String),
}

/// `verify`: see the module doc.
pub(crate) fn run(args: &VerifyArgs) -> Result<()> {
    let paths = maps::expand(&args.maps)?;
    let verdicts: Vec<Verdict> = paths.par_iter().map(|p| check(p)).collect();
    let mut out = String::new();
    let mut bad = 0;
    let mut good = Vec::new();
    for v in verdicts {
        match v {
            Verdict::Map(f) => {
                let (checked, groups) = f.checked();
                let ids = f.pose_ids();
                let _ = writeln!(
                    out,
                    "ok {}: shard {}, pose ids {}..{}, {} columns, {groups} row group{}, {} pages with good checksums",
                    quoted(f.path()),
                    f.shard(),
                    ids.start,
                    ids.end,
                    f.columns().len(),
                    if groups == 1 { "" } else { "s" },
                    checked.pages
                );
                good.push(*f);
            }
            Verdict::Other(line) => {
                let _ = writeln!(out, "{line}");
            }
            Verdict::Bad(why) => {
                bad += 1;
                let _ = writeln!(out, "FAILED {why}");
            }
        }
    }
    let files = paths.len();
    let whole = if good.is_empty() {
        None
    } else {
        match Maps::from_files(good) {
            Err(e) => Some(Err(format!("{e:#}"))),
            Ok(m) => {
                let c = m.coverage();
                Some(if c.is_complete() {
                    let n = m.files().len();
                    let files =
                        if n == 1 { "the map file covers".to_owned() } else { format!("the {n} map files cover") };
                    Ok(format!("{files} the grid's {} poses exactly once", c.poses))
                } else {
                    Err(c.describe(&m))
                })
            }
        }
    };
    let covered = match &whole {
        Some(Ok(line)) => {
            let _ = writeln!(out, "ok {line}");
            true
        }
        Some(Err(why)) => {
            let _ = writeln!(out, "FAILED {why}");
            false
        }
        None => true,
    };
    print(&out)?;
    if bad > 0 {
        bail!("{bad} of {files} file{} failed the check", plural(files));
    }
    if !covered {
        bail!("the files do not cover their grid exactly once");
    }
    Ok(())
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// The verdict on one file.
fn check(path: &Path) -> Verdict {
    match MapFile::open(path) {
        Ok(f) => Verdict::Map(Box::new(f)),
        Err(e) => {
            let text = format!("{e:#}");
            // not a map of a grid: certify's cells are checked as Parquet files of ours
            match cells(path) {
                Some(Ok(line)) => Verdict::Other(line),
                Some(Err(e)) => Verdict::Bad(format!("{e:#}")),
                None => Verdict::Bad(text),
            }
        }
    }
}

/// `Some` verdict if `path` is a Parquet file with certify's `stewart_vib.certificate` key
/// (and no grid): every page checked.
fn cells(path: &Path) -> Option<Result<String>> {
    let file = File::open(path).ok()?;
    let meta = ParquetMetaDataReader::new().parse_and_finish(&file).ok()?;
    let kv = meta.file_metadata().key_value_metadata()?;
    let has = |k: &str| kv.iter().any(|e| e.key == k);
    if !has("stewart_vib.certificate") || has("stewart_vib.grid") {
        return None;
    }
    let q = quoted(path);
    Some(match pages::verify(&file, &meta) {
        Ok(c) => Ok(format!(
            "ok {q}: certify's cells, {} rows, {} pages with good checksums",
            meta.file_metadata().num_rows(),
            c.pages
        )),
        Err(d) => Err(anyhow!("{q}: damaged: {d}")),
    })
}
