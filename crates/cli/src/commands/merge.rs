//! `stewart-sweep merge MAP… -o map.parquet`: the shards of one sweep as one map file.
//!
//! The inputs are opened as every reader opens them ([`Maps::open`]: each file's footer and
//! every page's checksum, the files belonging to one map, the odd file out named), and must
//! cover the grid exactly once ([`Maps::check_complete`]: the missing shards or the
//! duplicated pose ids named). The rows are then written in pose-id order by the sweep's own
//! Parquet writer, cut into the sweep's windows and pieces (so the same pages, row groups,
//! encodings, statistics and page checksums), with the
//! footer of the inputs and `stewart_vib.shard` / `.pose_ids` those of the whole grid
//! (`1/1`, `0..P`): the file a single sweep of the whole grid writes, byte for byte when the
//! codec is the same. The output appears only when complete (as the sweep's), and is never
//! one of the inputs.

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use anyhow::{Context, Result};
use stewart_vib::{METADATA_PREFIX, WINDOW_POSES, pieces};

use super::sweep::Interrupted;
use crate::cli::{self, MergeArgs};
use crate::format::{self, Writer};
use crate::maps::{MapFile, Maps, quoted};
use crate::output::{self, TempOutput};
use crate::pipeline::{self, Encode, Sink};
use crate::{input_error, signals};

/// `merge`: see the module doc.
pub(crate) fn run(args: &MergeArgs) -> Result<()> {
    let out = &args.out;
    let shown = out.display().to_string();
    if output::resolve_format(out, None).ok() != Some(cli::Format::Parquet) {
        return Err(input_error(format!("--out {shown:?}: the merged map is Parquet; name it .parquet")));
    }
    let maps = Maps::open(&args.maps)?;
    refuse_inputs(out, maps.files())?;
    maps.check_complete()?;
    let keys = whole_keys(&maps);
    let columns = maps.columns().to_vec();

    let stop = signals::install();
    let (temp, w) = TempOutput::create(out)?;
    let compression = args.compression.unwrap_or_default();
    let Writer { encoder: mut enc, mut sink, .. } = format::parquet::open(Box::new(w), &columns, keys, compression)?;
    // the rows cut into the sweep's windows and pieces (the column writers' pages and the
    // row groups end where a sweep of the whole grid ends them), whatever the files' cuts
    let poses = maps.grid().pose_count();
    let mut plan = pipeline::windows(0..poses, WINDOW_POSES, pieces).flat_map(|w| {
        let n = w.len();
        w.into_iter().enumerate().map(move |(k, r)| (r, k + 1 == n))
    });
    let (mut current, mut last) = plan.next().expect("a grid has a pose");
    let mut parts = Vec::new();
    let mut window = Vec::new();
    for batch in maps.batches(&columns) {
        let batch = batch?;
        let (ids, b) = (batch.pose_ids(), batch.record_batch());
        let mut at = ids.start;
        while at < ids.end {
            let end = ids.end.min(current.end);
            parts.push(b.slice(usize::try_from(at - ids.start)?, usize::try_from(end - at)?));
            at = end;
            if end < current.end {
                continue;
            }
            let piece = format::parquet::piece_of_batches(&columns, &parts)
                .with_context(|| format!("{}: pose ids {}..{}", quoted(batch.file().path()), current.start, end))?;
            parts.clear();
            window.push(piece);
            if last {
                for g in enc.encode(std::mem::take(&mut window))? {
                    sink.write(g)?;
                }
                if stop.load(Ordering::SeqCst) {
                    return Err(Interrupted::default().into());
                }
            }
            match plan.next() {
                Some(next) => (current, last) = next,
                None => break,
            }
        }
    }
    for g in enc.encode(window)?.into_iter().chain(enc.flush()?) {
        sink.write(g)?;
    }
    sink.finish().with_context(|| format!("could not write {shown:?}"))?;
    if signals::received().is_some() {
        return Err(Interrupted::default().into());
    }
    temp.commit()?;
    if !args.quiet {
        let n = maps.files().len();
        eprintln!(
            "merged {n} file{} ({} poses, {} columns) into {}",
            if n == 1 { "" } else { "s" },
            maps.grid().pose_count(),
            columns.len(),
            quoted(out)
        );
    }
    Ok(())
}

/// An input error if `out` is one of the input files (or the same file by another name).
fn refuse_inputs(out: &Path, inputs: &[MapFile]) -> Result<()> {
    let Some(target) = canonical(out) else { return Ok(()) };
    for f in inputs {
        if canonical(f.path()).as_ref() == Some(&target) {
            return Err(input_error(format!(
                "--out {}: is one of the maps to merge ({}); write the merged map to another file",
                quoted(out),
                quoted(f.path())
            )));
        }
    }
    Ok(())
}

/// The path of `p` with its folder resolved (links included), and its own target if it
/// exists; `None` if its folder does not exist.
fn canonical(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(c);
    }
    let folder = match p.parent() {
        Some(f) if !f.as_os_str().is_empty() => f,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(folder).ok()?.join(p.file_name()?))
}

/// The footer of the merged map: the keys of the first file (in pose-id order), in their
/// order, with `shard` and `pose_ids` those of the whole grid.
fn whole_keys(maps: &Maps) -> Vec<(String, String)> {
    let first = &maps.files()[0];
    let poses = maps.grid().pose_count();
    first
        .keys()
        .iter()
        .map(|(k, v)| {
            let value = match k.strip_prefix(METADATA_PREFIX) {
                Some("shard") => stewart_vib::Shard::whole().to_string(),
                Some("pose_ids") => format!("0..{poses}"),
                _ => v.clone(),
            };
            (k.clone(), value)
        })
        .collect()
}
