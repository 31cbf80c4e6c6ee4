//! Map files read back: the Parquet maps the sweep writes (a whole grid, or shards of one,
//! e.g. written by `--shard K/N` in a Slurm job array), found from files, folders and glob
//! patterns, checked to belong together, and read as record batches of a few columns.
//!
//! - [`expand`] turns arguments into files: a file as given; a folder, every `*.parquet`
//!   below it (Hive-style `shard=K/part.parquet` folders included; names starting with `.`
//!   or `_` skipped, as pyarrow and Spark do); a glob pattern the shell left unexpanded
//!   (`"maps/*.parquet"`, `"maps/**/*.parquet"`), what it matches. Sorted, without repeats.
//! - [`MapFile::open`] reads one file's footer: the `stewart_vib.*` keys (see the core's
//!   `sweep/metadata.rs`), parsed, and checked against the file's schema and row count.
//! - [`Maps::open`] opens every file and checks that all share the platform, the grid, the
//!   frame and the columns ([`SHARED_KEYS`]), naming the first file that does not and the
//!   key that differs; the files are then kept in pose-id order.
//! - [`Maps::coverage`] compares the files' pose ids with the grid: the missing and the
//!   overlapping ranges, as shards `K/N` when the files are shards of one `N`;
//!   [`Maps::check_complete`] makes an error of any gap or overlap.
//! - [`Maps::batches`] streams the rows of a few columns, file after file in pose-id order,
//!   a batch of at most [`BATCH_ROWS`] rows at a time (memory does not grow with the number
//!   of rows); every batch's pose ids are checked to run on from the last. [`MapBatch`]
//!   gives its columns typed.
//!
//! Errors name the path, the key and the value. An argument that names nothing, or a file
//! that is not a map of a grid, is an [`input_error`] (exit status 2); files that do not
//! belong together, a gap or an overlap, missing columns and a file whose rows contradict
//! its footer are plain errors (exit status 1).

use std::collections::HashSet;
use std::ffi::OsStr;
use std::fmt::Write as _;
use std::fs::File;
use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::{Array, BooleanArray, Float64Array, RecordBatch, UInt64Array};
use arrow_schema::{DataType, SchemaRef};
use parquet::arrow::arrow_reader::{ArrowReaderMetadata, ArrowReaderOptions, ParquetRecordBatchReaderBuilder};
use parquet::arrow::{ARROW_SCHEMA_META_KEY, ProjectionMask};
use rayon::prelude::*;
use stewart_vib::{Column, ColumnType, FrameChoice, Grid, METADATA_PREFIX, Platform, Shard};

use crate::{input_error, pages};

/// Rows per record batch at most.
pub(crate) const BATCH_ROWS: usize = 1 << 16;

/// The keys (without the `stewart_vib.` prefix) that every file of one map must share.
pub(crate) const SHARED_KEYS: [&str; 4] = ["platform", "grid", "frame", "columns"];

/// A path as the messages quote it.
pub(crate) fn quoted(path: &Path) -> String {
    format!("{:?}", path.display().to_string())
}

/// Whether `s` holds a glob metacharacter.
fn is_pattern(s: &str) -> bool {
    s.contains(['*', '?', '['])
}

/// Whether `name` is one a folder walk skips: hidden (`.map.parquet.tmp-…`) or `_`-marked
/// (`_SUCCESS`, `_metadata`).
fn skipped(name: &OsStr) -> bool {
    name.to_str().is_some_and(|n| n.starts_with('.') || n.starts_with('_'))
}

/// The map files that `args` name: a file as given, a folder's `*.parquet` files at any
/// depth, or what a glob pattern matches (folders it matches walked in turn); sorted within
/// each argument, in argument order, each file once (by its canonical path). An argument
/// that names no file, a folder without `*.parquet` files and a pattern that matches nothing
/// are input errors naming the argument.
pub(crate) fn expand<S: AsRef<OsStr>>(args: &[S]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut seen = HashSet::new();
    for arg in args {
        let arg = Path::new(arg.as_ref());
        let mut found = Vec::new();
        if arg.is_dir() {
            walk(arg, &mut found)?;
            if found.is_empty() {
                return Err(input_error(format!("{}: the folder holds no .parquet file", quoted(arg))));
            }
        } else if arg.exists() {
            found.push(arg.to_owned());
        } else if let Some(pattern) = arg.to_str().filter(|s| is_pattern(s)) {
            let options = glob::MatchOptions { require_literal_leading_dot: true, ..glob::MatchOptions::new() };
            let paths = glob::glob_with(pattern, options)
                .map_err(|e| input_error(format!("{pattern:?}: not a valid glob pattern: {e}")))?;
            for p in paths {
                let p = p.map_err(|e| input_error(format!("{pattern:?}: {e}")))?;
                if p.is_dir() { walk(&p, &mut found)? } else { found.push(p) }
            }
            if found.is_empty() {
                return Err(input_error(format!("{pattern:?}: no file matches the pattern")));
            }
        } else {
            return Err(input_error(format!("{}: no such file or folder", quoted(arg))));
        }
        for p in found {
            let key = std::fs::canonicalize(&p).unwrap_or_else(|_| p.clone());
            if seen.insert(key) {
                out.push(p);
            }
        }
    }
    Ok(out)
}

/// Every `*.parquet` file below `dir`, sorted; folders that are symbolic links are not
/// followed (no cycles), files that are are taken.
fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let read = |d: &Path| -> Result<Vec<std::fs::DirEntry>> {
        let mut entries = std::fs::read_dir(d)
            .and_then(Iterator::collect::<std::io::Result<Vec<_>>>)
            .map_err(|e| input_error(format!("{}: could not list the folder: {e}", quoted(d))))?;
        entries.sort_by_key(std::fs::DirEntry::file_name);
        Ok(entries)
    };
    for entry in read(dir)? {
        let name = entry.file_name();
        if skipped(&name) {
            continue;
        }
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir {
            walk(&path, out)?;
        } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet")) && path.is_file() {
            out.push(path);
        }
    }
    Ok(())
}

/// One map file: its path, its footer's `stewart_vib.*` keys parsed, and the Parquet
/// metadata to read it with (read once, on [`MapFile::open`]).
#[derive(Debug)]
pub(crate) struct MapFile {
    path: PathBuf,
    keys: Vec<(String, String)>,
    platform: Platform,
    grid: Grid,
    frame: FrameChoice,
    shard: Shard,
    pose_ids: Range<u64>,
    columns: Vec<Column>,
    reader: ArrowReaderMetadata,
    /// What the page check read.
    checked: pages::Checked,
}

impl MapFile {
    /// Open `path` and read its footer. Input errors naming the path: not a file that can be
    /// read, not Parquet, no `stewart_vib.*` keys (not a map), no grid keys (a map of a table
    /// of poses), a key whose value does not parse, pose ids that are not the shard's, a row
    /// count other than the pose ids', a column the keys name but the schema lacks or types
    /// differently.
    pub(crate) fn open(path: &Path) -> Result<MapFile> {
        let q = quoted(path);
        let file = File::open(path).map_err(|e| input_error(format!("{q}: could not open the file: {e}")))?;
        let reader = ArrowReaderMetadata::load(&file, ArrowReaderOptions::new()).map_err(|e| {
            // a file that starts as Parquet does is a damaged one (truncated, say: exit
            // status 1), anything else is not Parquet at all (the wrong argument: 2)
            if starts_as_parquet(&file) {
                anyhow!("{q}: damaged: its Parquet footer cannot be read ({e}); the file is truncated or overwritten")
            } else {
                input_error(format!("{q}: not a Parquet file ({e})"))
            }
        })?;
        let keys: Vec<(String, String)> = reader
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .into_iter()
            .flatten()
            .filter(|kv| kv.key.starts_with(METADATA_PREFIX))
            .map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default()))
            .collect();
        if keys.is_empty() {
            return Err(input_error(format!(
                "{q}: not a map of stewart-vib (its footer has no {METADATA_PREFIX}* keys)"
            )));
        }
        let checked = pages::verify(&file, reader.metadata()).map_err(|d| anyhow!("{q}: damaged: {d}"))?;
        copies_agree(&q, reader.metadata(), &keys)?;
        row_groups_agree(&q, reader.metadata())?;
        let get = |key: &str| -> Result<&str> {
            keys.iter().find(|(k, _)| k.strip_prefix(METADATA_PREFIX) == Some(key)).map(|(_, v)| v.as_str()).ok_or_else(
                || {
                    input_error(format!(
                        "{q}: not a map of a grid: its footer has no {METADATA_PREFIX}{key} key (a map of a table of poses has no grid)"
                    ))
                },
            )
        };
        let bad = |key: &str, value: &str, why: &dyn std::fmt::Display| {
            input_error(format!("{q}: {METADATA_PREFIX}{key} {value:?}: {why}"))
        };
        let platform_json = get("platform")?;
        let platform = Platform::from_json_str(platform_json)
            .map_err(|e| input_error(format!("{q}: {METADATA_PREFIX}platform is not a valid platform: {e}")))?;
        let grid_text = get("grid")?;
        let grid = Grid::parse(grid_text, platform.home()).map_err(|e| bad("grid", grid_text, &e))?;
        let poses = get("grid_poses")?;
        if poses.parse::<u64>().ok() != Some(grid.pose_count()) {
            return Err(bad(
                "grid_poses",
                poses,
                &format_args!("is not the {} poses of its {METADATA_PREFIX}grid", grid.pose_count()),
            ));
        }
        let frame_text = get("frame")?;
        let frame: FrameChoice = frame_text.parse().map_err(|e| bad("frame", frame_text, &e))?;
        let shard_text = get("shard")?;
        let shard: Shard = shard_text.parse().map_err(|e| bad("shard", shard_text, &e))?;
        let ids_text = get("pose_ids")?;
        let pose_ids = parse_range(ids_text).ok_or_else(|| bad("pose_ids", ids_text, &"must be LO..HI"))?;
        let want = shard.range(grid.pose_count());
        if pose_ids != want {
            return Err(bad(
                "pose_ids",
                ids_text,
                &format_args!(
                    "is not shard {shard} (its {METADATA_PREFIX}shard) of the grid, pose ids {}..{}",
                    want.start, want.end
                ),
            ));
        }
        let columns_text = get("columns")?;
        let columns = columns_text
            .split(',')
            .map(|name| {
                Column::named(name)
                    .ok_or_else(|| bad("columns", columns_text, &format_args!("unknown column {name:?}")))
            })
            .collect::<Result<Vec<Column>>>()?;
        let schema = reader.schema();
        for c in &columns {
            let want = match c.column_type() {
                ColumnType::UInt64 => DataType::UInt64,
                ColumnType::Float64 => DataType::Float64,
                ColumnType::Boolean => DataType::Boolean,
            };
            match schema.field_with_name(c.name()) {
                Err(_) => {
                    return Err(input_error(format!(
                        "{q}: column {} (named in {METADATA_PREFIX}columns) is not in the file",
                        c.name()
                    )));
                }
                Ok(f) if f.data_type() != &want => {
                    return Err(input_error(format!(
                        "{q}: column {} is of type {}, not {want}",
                        c.name(),
                        f.data_type()
                    )));
                }
                Ok(_) => {}
            }
        }
        let rows = u64::try_from(reader.metadata().file_metadata().num_rows()).unwrap_or(u64::MAX);
        if rows != pose_ids.end - pose_ids.start {
            return Err(input_error(format!(
                "{q}: holds {rows} rows, but its {METADATA_PREFIX}pose_ids {ids_text} are {} poses",
                pose_ids.end - pose_ids.start
            )));
        }
        Ok(MapFile { path: path.to_owned(), keys, platform, grid, frame, shard, pose_ids, columns, reader, checked })
    }

    /// The pages checked when it was opened, and its row groups.
    pub(crate) fn checked(&self) -> (pages::Checked, usize) {
        (self.checked, self.reader.metadata().num_row_groups())
    }

    /// The path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Its footer's `stewart_vib.*` keys and their values, in the footer's order.
    pub(crate) fn keys(&self) -> &[(String, String)] {
        &self.keys
    }

    /// The value of the footer key `stewart_vib.KEY` (`key` without the prefix).
    pub(crate) fn key(&self, key: &str) -> Option<&str> {
        self.keys.iter().find(|(k, _)| k.strip_prefix(METADATA_PREFIX) == Some(key)).map(|(_, v)| v.as_str())
    }

    /// The platform that made the map (`stewart_vib.platform`).
    pub(crate) fn platform(&self) -> &Platform {
        &self.platform
    }

    /// The whole grid (`stewart_vib.grid`: every axis, m and deg), of which the file holds
    /// [`MapFile::pose_ids`].
    pub(crate) fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The frame of `min_eig` (`stewart_vib.frame`).
    pub(crate) fn frame(&self) -> FrameChoice {
        self.frame
    }

    /// The shard the file holds (`stewart_vib.shard`; `1/1` for a whole sweep).
    pub(crate) fn shard(&self) -> Shard {
        self.shard
    }

    /// The pose ids of its rows, in order (`stewart_vib.pose_ids`).
    pub(crate) fn pose_ids(&self) -> Range<u64> {
        self.pose_ids.clone()
    }

    /// Its columns, in canonical order (`stewart_vib.columns`).
    pub(crate) fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Its rows, as record batches of `columns` (in the file's order; [`MapBatch`] finds them
    /// by name) and always `pose_id`, checked to run from the first pose id to the last
    /// without a gap. An error names a column the file does not have.
    pub(crate) fn batches(&self, columns: &[Column]) -> Result<FileBatches<'_>> {
        self.batches_of(columns, BATCH_ROWS)
    }

    /// [`MapFile::batches`] of at most `batch_rows` rows.
    fn batches_of(&self, columns: &[Column], batch_rows: usize) -> Result<FileBatches<'_>> {
        if let Some(c) = columns.iter().find(|c| !self.columns.contains(c)) {
            bail!("{}: has no column {}", quoted(&self.path), c.name());
        }
        let schema: &SchemaRef = self.reader.schema();
        let mut roots: Vec<usize> = std::iter::once(Column::POSE_ID)
            .chain(columns.iter().copied())
            .filter_map(|c| schema.index_of(c.name()).ok())
            .collect();
        roots.sort_unstable();
        roots.dedup();
        let mask = ProjectionMask::roots(self.reader.parquet_schema(), roots);
        let file =
            File::open(&self.path).with_context(|| format!("{}: could not open the file", quoted(&self.path)))?;
        let reader = ParquetRecordBatchReaderBuilder::new_with_metadata(file, self.reader.clone())
            .with_projection(mask)
            .with_batch_size(batch_rows)
            .build()
            .with_context(|| format!("{}: could not read the rows", quoted(&self.path)))?;
        Ok(FileBatches { file: self, reader, next_id: self.pose_ids.start })
    }
}

/// The footer's `stewart_vib.*` keys and their copy on the embedded Arrow schema (every map
/// the sweep writes has both) are the same. The footer has no checksum of its own: a bit
/// flipped in a key's value (a digit of the platform's damping, say) would otherwise be read
/// as another map, so a key whose two copies differ is damage (exit status 1). A file
/// without an embedded Arrow schema has one copy, read as it is.
fn copies_agree(q: &str, metadata: &parquet::file::metadata::ParquetMetaData, keys: &[(String, String)]) -> Result<()> {
    use std::collections::BTreeMap;
    let footer = metadata.file_metadata();
    let Some(arrow) = footer.key_value_metadata().and_then(|kv| kv.iter().find(|kv| kv.key == ARROW_SCHEMA_META_KEY))
    else {
        return Ok(());
    };
    // the embedded schema alone (the reader's schema has the footer's keys where both have one)
    let embedded =
        parquet::arrow::parquet_to_arrow_schema(footer.schema_descr(), Some(&vec![arrow.clone()])).map_err(|e| {
            anyhow!("{q}: damaged: its embedded Arrow schema ({ARROW_SCHEMA_META_KEY}) cannot be read ({e})")
        })?;
    let copy: BTreeMap<&str, &str> = embedded
        .metadata()
        .iter()
        .filter(|(k, _)| k.starts_with(METADATA_PREFIX))
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    let own: BTreeMap<&str, &str> = keys.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    if copy == own {
        return Ok(());
    }
    let key = own.keys().chain(copy.keys()).find(|k| own.get(*k) != copy.get(*k)).copied().unwrap_or_default();
    let json = |s: &str| serde_json::from_str::<serde_json::Value>(s).ok();
    let what = match (own.get(key), copy.get(key)) {
        (Some(a), Some(b)) if a.len().max(b.len()) > 200 => match (json(a), json(b)) {
            (Some(x), Some(y)) => match first_difference(&y, &x, String::new()) {
                Some((path, on_schema, in_footer)) => {
                    format!("{in_footer} at {path}, but {on_schema} on its Arrow schema")
                }
                None => "another value than on its Arrow schema".to_owned(),
            },
            _ => "another value than on its Arrow schema".to_owned(),
        },
        (Some(a), Some(b)) => format!("{a:?}, but {b:?} on its Arrow schema"),
        (Some(_), None) => "in its footer, not on its Arrow schema".to_owned(),
        (None, _) => "on its Arrow schema, not in its footer".to_owned(),
    };
    bail!("{q}: damaged: its footer key {key} is {what}; one of the two copies was changed after the file was written")
}

/// The row groups' row counts add up to the file's, and every column chunk holds one
/// value per row of its group: a damaged count in the footer is an error here (exit status
/// 1), not a sum that overflows in the Parquet reader (a panic in a build with overflow
/// checks) or rows read from the wrong place.
fn row_groups_agree(q: &str, metadata: &parquet::file::metadata::ParquetMetaData) -> Result<()> {
    let rows = metadata.file_metadata().num_rows();
    let mut sum: u64 = 0;
    for (g, group) in metadata.row_groups().iter().enumerate() {
        let n = u64::try_from(group.num_rows())
            .map_err(|_| anyhow!("{q}: damaged: row group {g} has {} rows in its footer", group.num_rows()))?;
        for c in group.columns() {
            if c.num_values() != group.num_rows() {
                bail!(
                    "{q}: damaged: column {}, row group {g}: {} values in the footer, but the row group has {n} rows",
                    c.column_path().string(),
                    c.num_values()
                );
            }
        }
        sum = sum.checked_add(n).ok_or_else(|| anyhow!("{q}: damaged: the row groups' row counts overflow"))?;
    }
    if i64::try_from(sum).ok() != Some(rows) {
        bail!("{q}: damaged: its row groups hold {sum} rows, but its footer says {rows}");
    }
    Ok(())
}

/// Whether `file` starts with Parquet's magic `PAR1`.
fn starts_as_parquet(mut file: &File) -> bool {
    use std::io::{Read, Seek, SeekFrom};
    let mut magic = [0; 4];
    file.seek(SeekFrom::Start(0)).is_ok() && file.read_exact(&mut magic).is_ok() && magic == *b"PAR1"
}

/// `LO..HI` with `LO <= HI`.
fn parse_range(s: &str) -> Option<Range<u64>> {
    let (lo, hi) = s.split_once("..")?;
    let (lo, hi): (u64, u64) = (lo.parse().ok()?, hi.parse().ok()?);
    (lo <= hi).then_some(lo..hi)
}

/// The record batches of one [`MapFile`] ([`MapFile::batches`]).
pub(crate) struct FileBatches<'a> {
    file: &'a MapFile,
    reader: parquet::arrow::arrow_reader::ParquetRecordBatchReader,
    /// The pose id the next batch must start with.
    next_id: u64,
}

impl<'a> Iterator for FileBatches<'a> {
    type Item = Result<MapBatch<'a>>;

    fn next(&mut self) -> Option<Self::Item> {
        let q = || quoted(&self.file.path);
        let batch = match self.reader.next() {
            None if self.next_id == self.file.pose_ids.end => return None,
            None => {
                // unreachable for a file that passed `open` (its row count was checked), but
                // a file changed since is not trusted
                self.next_id = self.file.pose_ids.end;
                return Some(Err(anyhow!("{}: its rows end at pose id {}", q(), self.next_id)));
            }
            Some(Err(e)) => return Some(Err(anyhow!(e).context(format!("{}: could not read the rows", q())))),
            Some(Ok(b)) => b,
        };
        let batch = MapBatch { file: self.file, first_id: self.next_id, batch };
        let checked = batch.uint64(Column::POSE_ID).and_then(|ids| {
            let want = self.next_id..self.next_id + ids.len() as u64;
            if ids.null_count() > 0
                || !ids.values().iter().copied().eq(want.clone())
                || want.end > self.file.pose_ids.end
            {
                bail!("{}: its pose ids do not run {}..{} without a gap in the row order", q(), want.start, want.end);
            }
            Ok(want.end)
        });
        match checked {
            Ok(end) => {
                self.next_id = end;
                Some(Ok(batch))
            }
            Err(e) => {
                // one error, then nothing
                self.next_id = self.file.pose_ids.end;
                while self.reader.next().is_some() {}
                Some(Err(e))
            }
        }
    }
}

/// A record batch of a map file: consecutive rows, some of its columns.
#[derive(Debug)]
pub(crate) struct MapBatch<'a> {
    file: &'a MapFile,
    first_id: u64,
    batch: RecordBatch,
}

impl MapBatch<'_> {
    /// The file it comes from.
    pub(crate) fn file(&self) -> &MapFile {
        self.file
    }

    /// Its rows' pose ids (checked against the `pose_id` column).
    pub(crate) fn pose_ids(&self) -> Range<u64> {
        self.first_id..self.first_id + self.len() as u64
    }

    /// Its number of rows.
    pub(crate) fn len(&self) -> usize {
        self.batch.num_rows()
    }

    /// Whether it has no rows.
    #[allow(dead_code, reason = "for readers of the maps as one table (plot)")]
    pub(crate) fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The Arrow record batch itself.
    pub(crate) fn record_batch(&self) -> &RecordBatch {
        &self.batch
    }

    fn array(&self, c: Column, want: ColumnType) -> Result<&dyn Array> {
        let a = self
            .batch
            .column_by_name(c.name())
            .ok_or_else(|| anyhow!("{}: column {} was not read", quoted(&self.file.path), c.name()))?;
        if c.column_type() != want {
            bail!("column {} is of type {:?}, not {want:?}", c.name(), c.column_type());
        }
        Ok(a.as_ref())
    }

    /// A `UInt64` column (`pose_id`); an error naming it unless it was read and is of that
    /// type.
    pub(crate) fn uint64(&self, c: Column) -> Result<&UInt64Array> {
        let a = self.array(c, ColumnType::UInt64)?;
        a.as_primitive_opt::<UInt64Type>()
            .ok_or_else(|| anyhow!("{}: column {} is not UInt64", quoted(&self.file.path), c.name()))
    }

    /// A `Float64` column (nulls where the map has none: the analysis of unreachable poses).
    pub(crate) fn float64(&self, c: Column) -> Result<&Float64Array> {
        let a = self.array(c, ColumnType::Float64)?;
        a.as_primitive_opt::<Float64Type>()
            .ok_or_else(|| anyhow!("{}: column {} is not Float64", quoted(&self.file.path), c.name()))
    }

    /// A `Boolean` column (nulls as in [`MapBatch::float64`]).
    pub(crate) fn boolean(&self, c: Column) -> Result<&BooleanArray> {
        let a = self.array(c, ColumnType::Boolean)?;
        a.as_boolean_opt().ok_or_else(|| anyhow!("{}: column {} is not Boolean", quoted(&self.file.path), c.name()))
    }
}

/// Map files that belong together: one platform, grid, frame and column set, in pose-id
/// order (not yet known to cover the grid: see [`Maps::coverage`]).
#[derive(Debug)]
pub(crate) struct Maps {
    files: Vec<MapFile>,
}

impl Maps {
    /// [`expand`] `args`, [`MapFile::open`] every file, and check that they belong together
    /// ([`Maps::from_files`]).
    pub(crate) fn open<S: AsRef<OsStr>>(args: &[S]) -> Result<Maps> {
        let paths = expand(args)?;
        // in parallel (each file's pages are checked as it opens), the first error in
        // path order reported
        let opened: Vec<Result<MapFile>> = paths.par_iter().map(|p| MapFile::open(p)).collect();
        let files = opened.into_iter().collect::<Result<Vec<_>>>()?;
        Maps::from_files(files)
    }

    /// The files, checked to share the keys [`SHARED_KEYS`]: for each key, the value most
    /// files hold (the first file's on a tie) is the map's, and an error names the first file
    /// (in path order) that holds another, the key and both values (for the platform, the
    /// first field that differs) — the odd one out, not the file that happens to sort first;
    /// with two files it names both, since either may be the odd one. Sorted by pose ids
    /// (then path). An input error if there are none.
    pub(crate) fn from_files(mut files: Vec<MapFile>) -> Result<Maps> {
        if files.is_empty() {
            return Err(input_error("no map files given"));
        }
        for key in SHARED_KEYS {
            let values: Vec<&str> = files.iter().map(|f| f.key(key).unwrap_or_default()).collect();
            let count = |v: &str| values.iter().filter(|&&w| w == v).count();
            let mut common = values[0];
            for &v in &values {
                if count(v) > count(common) {
                    common = v;
                }
            }
            let Some(odd) = values.iter().position(|&v| v != common) else { continue };
            let (f, b) = (&files[odd], values[odd]);
            let r = &files[values.iter().position(|&v| v == common).unwrap_or(0)];
            let what = if key == "platform" {
                platform_difference(common, b)
            } else {
                format!("{b:?}, not {common:?} as in {}", quoted(&r.path))
            };
            let others = match files.len() {
                2 => format!("; with two files the other, {}, may be the odd one", quoted(&r.path)),
                n => format!("; {} of the {n} files agree with {}", count(common), quoted(&r.path)),
            };
            bail!("{}: not a shard of the same map: its {METADATA_PREFIX}{key} is {what}{others}", quoted(&f.path));
        }
        files.sort_by(|a, b| {
            (a.pose_ids.start, a.pose_ids.end, &a.path).cmp(&(b.pose_ids.start, b.pose_ids.end, &b.path))
        });
        Ok(Maps { files })
    }

    /// The files, in pose-id order.
    pub(crate) fn files(&self) -> &[MapFile] {
        &self.files
    }

    /// The platform (the same in every file).
    pub(crate) fn platform(&self) -> &Platform {
        self.files[0].platform()
    }

    /// The grid (the same in every file).
    pub(crate) fn grid(&self) -> &Grid {
        self.files[0].grid()
    }

    /// The frame (the same in every file).
    pub(crate) fn frame(&self) -> FrameChoice {
        self.files[0].frame()
    }

    /// The columns (the same in every file).
    pub(crate) fn columns(&self) -> &[Column] {
        self.files[0].columns()
    }

    /// An error naming every column of `needed` the maps lack, and what needs them.
    pub(crate) fn require(&self, needed: &[Column], what: &str) -> Result<()> {
        let missing: Vec<&str> = needed.iter().filter(|c| !self.columns().contains(c)).map(|c| c.name()).collect();
        if missing.is_empty() {
            Ok(())
        } else {
            bail!(
                "{what} needs the column{} {}, which the maps lack (they have {})",
                if missing.len() == 1 { "" } else { "s" },
                missing.join(", "),
                self.columns().iter().map(|c| c.name()).collect::<Vec<_>>().join(",")
            )
        }
    }

    /// Which pose ids of the grid the files hold: the gaps and the overlaps.
    pub(crate) fn coverage(&self) -> Coverage {
        let poses = self.grid().pose_count();
        let mut missing = Vec::new();
        let mut overlaps = Vec::new();
        // the file reaching furthest so far, and how far
        let mut reach: (u64, Option<usize>) = (0, None);
        for (i, f) in self.files.iter().enumerate() {
            let ids = f.pose_ids();
            if ids.is_empty() {
                continue;
            }
            if ids.start > reach.0 {
                missing.push(reach.0..ids.start);
            } else if let Some(j) = reach.1.filter(|_| ids.start < reach.0) {
                overlaps.push(Overlap { pose_ids: ids.start..ids.end.min(reach.0), files: (j, i) });
            }
            if ids.end > reach.0 {
                reach = (ids.end, Some(i));
            }
        }
        if reach.0 < poses {
            missing.push(reach.0..poses);
        }
        let counts: HashSet<u64> = self.files.iter().map(|f| f.shard.count()).collect();
        let shard_count = if counts.len() == 1 { counts.into_iter().next() } else { None };
        Coverage { poses, missing, overlaps, shard_count }
    }

    /// An error unless the files hold every pose id of the grid exactly once: it names the
    /// missing shards (`--shard K/N`, to rerun) or pose-id ranges, and the files that overlap.
    pub(crate) fn check_complete(&self) -> Result<()> {
        let c = self.coverage();
        if c.is_complete() { Ok(()) } else { Err(anyhow!(c.describe(self))) }
    }

    /// The rows of every file, in pose-id order, as batches of `columns` (and `pose_id`), one
    /// file after another ([`MapFile::batches`]).
    pub(crate) fn batches<'a>(&'a self, columns: &'a [Column]) -> impl Iterator<Item = Result<MapBatch<'a>>> + 'a {
        self.files.iter().flat_map(move |f| -> Box<dyn Iterator<Item = Result<MapBatch<'a>>> + 'a> {
            match f.batches(columns) {
                Ok(b) => Box::new(b),
                Err(e) => Box::new(std::iter::once(Err(e))),
            }
        })
    }
}

/// Two files holding the same pose ids.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Overlap {
    /// The pose ids both hold (at least).
    pub(crate) pose_ids: Range<u64>,
    /// The two files, as indices into [`Maps::files`].
    pub(crate) files: (usize, usize),
}

/// Which pose ids of the grid a set of map files holds ([`Maps::coverage`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Coverage {
    /// The grid's poses.
    pub(crate) poses: u64,
    /// Pose-id ranges no file holds, ascending.
    pub(crate) missing: Vec<Range<u64>>,
    /// Ranges more than one file holds, ascending.
    pub(crate) overlaps: Vec<Overlap>,
    /// `N` when every file is a shard `K/N` of one `N` (`1` for whole sweeps).
    pub(crate) shard_count: Option<u64>,
}

impl Coverage {
    /// Every pose id held exactly once.
    pub(crate) fn is_complete(&self) -> bool {
        self.missing.is_empty() && self.overlaps.is_empty()
    }

    /// The shards missing, when the files are shards of one `N`: those whose pose ids are in
    /// a gap (the gaps are then whole shards; shards without poses never count).
    pub(crate) fn missing_shards(&self) -> Option<Vec<Shard>> {
        let n = self.shard_count?;
        let shards = (1..=n).filter_map(|k| Shard::new(k, n).ok());
        Some(
            shards
                .filter(|s| {
                    let r = s.range(self.poses);
                    !r.is_empty() && self.missing.iter().any(|m| m.start < r.end && r.start < m.end)
                })
                .collect(),
        )
    }

    /// The gaps and overlaps in a sentence, naming the files of `maps` (what
    /// [`Maps::check_complete`] says).
    pub(crate) fn describe(&self, maps: &Maps) -> String {
        let mut parts = Vec::new();
        let held: u64 = self.poses - self.missing.iter().map(|m| m.end - m.start).sum::<u64>();
        if !self.missing.is_empty() {
            let mut s = format!("the {} files hold {held} of the grid's {} poses: ", maps.files.len(), self.poses);
            match self.missing_shards() {
                Some(shards) if !shards.is_empty() => {
                    let list: Vec<String> = shards
                        .iter()
                        .map(|sh| {
                            let r = sh.range(self.poses);
                            format!("{sh} (pose ids {}..{})", r.start, r.end)
                        })
                        .collect();
                    let flags: Vec<String> = shards.iter().map(|sh| format!("--shard {sh}")).collect();
                    let (one, it) = if shards.len() == 1 { ("shard", "it") } else { ("shards", "them") };
                    let _ = write!(s, "missing {one} {}; rerun {it} with {}", list.join(", "), flags.join(", "));
                }
                _ => {
                    let list: Vec<String> = self.missing.iter().map(|m| format!("{}..{}", m.start, m.end)).collect();
                    let _ = write!(s, "no file holds the pose ids {}", list.join(", "));
                }
            }
            parts.push(s);
        }
        for o in &self.overlaps {
            let (a, b) = (&maps.files[o.files.0], &maps.files[o.files.1]);
            parts.push(format!(
                "pose ids {}..{} are in two files, {} (shard {}) and {} (shard {}); keep one",
                o.pose_ids.start,
                o.pose_ids.end,
                quoted(&a.path),
                a.shard,
                quoted(&b.path),
                b.shard
            ));
        }
        parts.join("; ")
    }
}

/// How the platform JSON `b` differs from `a`: the first field that does, with both values.
fn platform_difference(a: &str, b: &str) -> String {
    let parse = |s: &str| serde_json::from_str::<serde_json::Value>(s).ok();
    match (parse(a), parse(b)) {
        (Some(x), Some(y)) => match first_difference(&x, &y, String::new()) {
            Some((path, vx, vy)) => format!("another platform: {path} is {vy}, not {vx}"),
            None => "another platform".to_owned(),
        },
        _ => "another platform".to_owned(),
    }
}

/// The first leaf (by path, `legs.damping[2]`) where `a` and `b` differ, with both values.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value, path: String) -> Option<(String, String, String)> {
    use serde_json::Value as J;
    let join = |key: &str| if path.is_empty() { key.to_owned() } else { format!("{path}.{key}") };
    match (a, b) {
        (J::Object(x), J::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_difference(u, v, join(k)),
                (u, v) => Some((join(k), show(u), show(v))),
            })
        }
        (J::Array(x), J::Array(y)) if x.len() == y.len() => {
            x.iter().zip(y).enumerate().find_map(|(i, (u, v))| first_difference(u, v, format!("{path}[{i}]")))
        }
        _ if a == b => None,
        _ => Some((if path.is_empty() { "the platform".to_owned() } else { path }, a.to_string(), b.to_string())),
    }
}

fn show(v: Option<&serde_json::Value>) -> String {
    v.map_or_else(|| "absent".to_owned(), serde_json::Value::to_string)
}

#[cfg(test)]
#[allow(clippy::single_range_in_vec_init)] // lists of pose-id ranges, one long
pub(crate) mod tests {
    use stewart_vib::{DEFAULT_COLUMNS, Evaluator, Row, Source, metadata};

    use super::*;
    use crate::format;

    /// 7 × 5 × 3 = 105 poses, some unreachable (z = 0.9 m is beyond the stroke).
    pub(crate) const GRID: &str = "x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.6:0.9:3";

    /// The rows of shard `shard` of `grid`, evaluated by the core.
    pub(crate) fn rows(p: &Platform, grid: &Grid, shard: Shard, columns: &[Column]) -> Vec<Row> {
        let e = Evaluator::new(p.clone(), FrameChoice::Com, columns);
        let mut rows = Vec::new();
        e.evaluate_ids(grid, shard.range(grid.pose_count()), &mut rows).unwrap();
        rows
    }

    /// Write shard `shard` of `spec` as a map file `dir/name` (row groups of 16 rows) with the
    /// metadata the sweep writes, edited by `edit`; returns the path.
    pub(crate) fn write_map(
        dir: &Path,
        name: &str,
        p: &Platform,
        spec: &str,
        shard: Shard,
        columns: &[Column],
        edit: impl FnOnce(&mut Vec<(String, String)>),
    ) -> PathBuf {
        let grid = Grid::parse(spec, p.home()).unwrap();
        let ids = shard.range(grid.pose_count());
        let mut md = metadata(
            "test",
            crate::VERSION,
            p,
            FrameChoice::Com,
            columns,
            Source::Grid { grid: &grid, shard, ids: &ids },
        );
        edit(&mut md);
        let rows = rows(p, &grid, shard, columns);
        let bytes = format::tests::encode_all(|out| format::parquet::open_grouped(out, columns, md, 16), &rows);
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(&path, bytes).unwrap();
        path
    }

    fn shard(k: u64, n: u64) -> Shard {
        Shard::new(k, n).unwrap()
    }

    fn set(key: &str, value: &str) -> impl FnOnce(&mut Vec<(String, String)>) {
        let (key, value) = (format!("{METADATA_PREFIX}{key}"), value.to_owned());
        move |md| md.iter_mut().filter(|(k, _)| *k == key).for_each(|(_, v)| v.clone_from(&value))
    }

    fn err(r: Result<impl std::fmt::Debug>) -> (String, bool) {
        let e = r.unwrap_err();
        (format!("{e:#}"), e.downcast_ref::<crate::InputError>().is_some())
    }

    fn names(paths: &[PathBuf], dir: &Path) -> Vec<String> {
        paths.iter().map(|p| p.strip_prefix(dir).unwrap().to_string_lossy().into_owned()).collect()
    }

    #[test]
    fn arguments_expand_to_files() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        for f in ["maps/b.parquet", "maps/a.parquet", "maps/shard=2/part.parquet", "maps/shard=1/part.PARQUET"] {
            std::fs::create_dir_all(d.join(f).parent().unwrap()).unwrap();
            std::fs::write(d.join(f), "x").unwrap();
        }
        for f in ["maps/.a.parquet.tmp-1", "maps/.hidden.parquet", "maps/_SUCCESS", "maps/log.txt", "other.csv"] {
            std::fs::write(d.join(f), "x").unwrap();
        }
        std::fs::create_dir_all(d.join("empty")).unwrap();
        let s = |p: &str| d.join(p).to_string_lossy().into_owned();
        // a folder: every .parquet below it, sorted, hidden and _-marked names skipped
        let all = ["maps/a.parquet", "maps/b.parquet", "maps/shard=1/part.PARQUET", "maps/shard=2/part.parquet"];
        assert_eq!(names(&expand(&[s("maps")]).unwrap(), d), all);
        // glob patterns, folders they match walked; a file given twice is read once
        assert_eq!(names(&expand(&[s("maps/*.parquet")]).unwrap(), d), ["maps/a.parquet", "maps/b.parquet"]);
        assert_eq!(names(&expand(&[s("maps/shard=*")]).unwrap(), d), &all[2..]);
        assert_eq!(names(&expand(&[s("maps/**/part.parquet")]).unwrap(), d), ["maps/shard=2/part.parquet"]);
        assert_eq!(
            names(&expand(&[s("maps/b.parquet"), s("maps"), s("other.csv")]).unwrap(), d),
            ["maps/b.parquet", "maps/a.parquet", "maps/shard=1/part.PARQUET", "maps/shard=2/part.parquet", "other.csv"]
        );
        // what names nothing: input errors naming the argument
        for (arg, want) in [
            (s("nope.parquet"), "no such file or folder"),
            (s("maps/*.csv"), "no file matches the pattern"),
            (s("empty"), "holds no .parquet file"),
            (s("maps/[.parquet"), "not a valid glob pattern"),
        ] {
            let (e, input) = err(expand(std::slice::from_ref(&arg)));
            assert!(input && e.contains(&arg) && e.contains(want), "{arg}: {e}");
        }
    }

    #[test]
    fn a_file_is_read_with_its_keys() {
        let dir = tempfile::tempdir().unwrap();
        let p = Platform::default();
        let cols = stewart_vib::parse_columns("legs").unwrap();
        let path = write_map(dir.path(), "s2.parquet", &p, GRID, shard(2, 3), &cols, |_| {});
        let f = MapFile::open(&path).unwrap();
        let grid = Grid::parse(GRID, p.home()).unwrap();
        assert_eq!(f.path(), path);
        assert_eq!(f.platform(), &p);
        // the grid read back has the same poses as the one written
        assert_eq!(f.grid().pose_count(), 105);
        assert_eq!(
            f.grid().axes().map(|a| (a.start, a.stop, a.count)),
            grid.axes().map(|a| (a.start, a.stop, a.count))
        );
        assert_eq!((f.frame(), f.shard(), f.pose_ids()), (FrameChoice::Com, shard(2, 3), 35..70));
        assert_eq!(f.columns(), cols);
        assert_eq!(f.key("grid_spec"), Some(GRID));
        assert_eq!(f.key("nope"), None);
    }

    #[test]
    fn batches_hold_the_columns_asked_for() {
        let dir = tempfile::tempdir().unwrap();
        let p = Platform::default();
        let cols = stewart_vib::parse_columns("legs").unwrap();
        let grid = Grid::parse(GRID, p.home()).unwrap();
        let paths: Vec<PathBuf> = [3, 1, 2]
            .map(|k| write_map(dir.path(), &format!("s{k}.parquet"), &p, GRID, shard(k, 3), &cols, |_| {}))
            .into();
        let maps = Maps::open(&paths).unwrap();
        assert_eq!(maps.files().iter().map(|f| f.shard().index()).collect::<Vec<_>>(), [1, 2, 3]);
        maps.check_complete().unwrap();
        let want = rows(&p, &grid, Shard::whole(), &cols);
        let asked = [Column::named("l3_m").unwrap(), Column::MARGIN, Column::REACHABLE];
        let mut seen = 0;
        for b in maps.batches(&asked) {
            let b = b.unwrap();
            // the projection: the columns asked for and pose_id, nothing else
            assert_eq!(b.record_batch().num_columns(), 4);
            let (l3, margin, reachable) = (
                b.float64(asked[0]).unwrap(),
                b.float64(Column::MARGIN).unwrap(),
                b.boolean(Column::REACHABLE).unwrap(),
            );
            for (k, id) in b.pose_ids().enumerate() {
                let r = &want[id as usize];
                assert_eq!(b.uint64(Column::POSE_ID).unwrap().value(k), r.pose_id);
                assert_eq!(l3.value(k).to_bits(), r.leg_lengths[2].to_bits());
                assert_eq!(reachable.value(k), r.reachable);
                let m = r.values.as_ref().and_then(|v| v.margin);
                assert_eq!(margin.is_valid(k).then(|| margin.value(k)), m, "pose {id}");
            }
            assert!(b.uint64(Column::F_MIN).is_err() && b.float64(Column::F_MIN).is_err(), "not read");
            assert!(b.boolean(Column::MARGIN).is_err(), "not a boolean");
            seen += b.len();
        }
        assert_eq!(seen, want.len());
        // batches of 10 rows run on from each other (rows 35..70: 35 to 45, …, 65 to 70)
        let middle = &maps.files()[1];
        let ids: Vec<Range<u64>> = middle.batches_of(&asked, 10).unwrap().map(|b| b.unwrap().pose_ids()).collect();
        assert_eq!(ids, [35..45, 45..55, 55..65, 65..70]);
        assert!(want.iter().any(|r| !r.reachable) && want.iter().any(|r| r.reachable));
        let modes = Column::named("f2_hz").unwrap();
        assert!(maps.files()[0].batches(&[modes]).is_err());
        let e = maps.require(&[Column::MARGIN, modes, Column::named("h1_m").unwrap()], "the test").unwrap_err();
        assert!(format!("{e}").contains("the test needs the columns f2_hz, h1_m"), "{e}");
        maps.require(&DEFAULT_COLUMNS, "the test").unwrap();
    }

    #[test]
    fn files_of_other_maps_are_named_with_the_key() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let p = Platform::default();
        let cols = DEFAULT_COLUMNS.to_vec();
        let a = write_map(d, "a.parquet", &p, GRID, shard(1, 2), &cols, |_| {});
        let mut damped = p.to_file();
        damped.legs.damping = Some(stewart_vib::PerLeg::One(9.0e4));
        let other = Platform::from_file(damped).unwrap();
        for (name, platform, spec, edit, want) in [
            (
                "grid.parquet",
                &p,
                "x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.6:0.9:4",
                None,
                "stewart_vib.grid is \"x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.6:0.9:4,",
            ),
            (
                "platform.parquet",
                &other,
                GRID,
                None,
                "stewart_vib.platform is another platform: legs.damping[0] is 90000.0, not 80000.0",
            ),
            ("frame.parquet", &p, GRID, Some(("frame", "base")), "stewart_vib.frame is \"base\", not \"com\""),
        ] {
            let b = write_map(d, name, platform, spec, shard(2, 2), &cols, |md| {
                if let Some((k, v)) = edit {
                    set(k, v)(md);
                }
            });
            let (e, input) = err(Maps::open(&[&a, &b]));
            assert!(!input, "exit status 1, not 2: {e}");
            assert!(
                e.starts_with(&format!("{}: not a shard of the same map: ", quoted(&b))) && e.contains(want),
                "{e}"
            );
        }
        let legs =
            write_map(d, "legs.parquet", &p, GRID, shard(2, 2), &stewart_vib::parse_columns("legs").unwrap(), |_| {});
        let (e, _) = err(Maps::open(&[&a, &legs]));
        assert!(e.contains("stewart_vib.columns is \"pose_id,") && e.contains("k6_n_per_m\", not"), "{e}");
    }

    #[test]
    fn the_odd_file_out_is_named_not_the_first() {
        // a stray file that sorts before the shards: it is named, not the good shard
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let p = Platform::default();
        let cols = DEFAULT_COLUMNS.to_vec();
        let mut damped = p.to_file();
        damped.legs.damping = Some(stewart_vib::PerLeg::One(9.0e4));
        let other = Platform::from_file(damped).unwrap();
        let stray = write_map(d, "damped.parquet", &other, GRID, shard(1, 2), &cols, |_| {});
        let a = write_map(d, "shard-1.parquet", &p, GRID, shard(1, 2), &cols, |_| {});
        let b = write_map(d, "shard-2.parquet", &p, GRID, shard(2, 2), &cols, |_| {});
        let (e, _) = err(Maps::open(&[&stray, &a, &b]));
        assert!(e.starts_with(&format!("{}: not a shard of the same map: ", quoted(&stray))), "{e}");
        assert!(e.contains("legs.damping[0] is 90000.0, not 80000.0") && e.contains("2 of the 3 files agree"), "{e}");
        // two files: both named
        let (e, _) = err(Maps::open(&[&stray, &b]));
        assert!(e.contains(&quoted(&stray)) && e.contains(&quoted(&b)) && e.contains("may be the odd one"), "{e}");
    }

    #[test]
    fn files_that_are_not_maps_of_a_grid() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let p = Platform::default();
        let cols = DEFAULT_COLUMNS.to_vec();
        std::fs::write(d.join("text.parquet"), "not parquet").unwrap();
        let plain = write_map(d, "plain.parquet", &p, GRID, shard(1, 1), &cols, Vec::clear);
        let table = write_map(d, "table.parquet", &p, GRID, shard(1, 1), &cols, |md| {
            md.retain(|(k, _)| {
                !["grid", "grid_spec", "grid_poses", "shard", "pose_ids"].iter().any(|x| k.ends_with(x))
            });
        });
        let cases: Vec<(PathBuf, String)> = vec![
            (d.join("text.parquet"), "not a Parquet file".into()),
            (plain, "no stewart_vib.* keys".into()),
            (table, "no stewart_vib.grid key".into()),
            (
                write_map(d, "ids.parquet", &p, GRID, shard(1, 3), &cols, set("pose_ids", "0..36")),
                "stewart_vib.pose_ids \"0..36\": is not shard 1/3 (its stewart_vib.shard) of the grid, pose ids 0..35"
                    .into(),
            ),
            (
                write_map(d, "poses.parquet", &p, GRID, shard(1, 3), &cols, set("grid_poses", "7")),
                "stewart_vib.grid_poses \"7\"".into(),
            ),
            (
                write_map(d, "frame.parquet", &p, GRID, shard(1, 3), &cols, set("frame", "world")),
                "stewart_vib.frame \"world\"".into(),
            ),
            (
                write_map(d, "shard.parquet", &p, GRID, shard(1, 3), &cols, set("shard", "4/3")),
                "stewart_vib.shard \"4/3\"".into(),
            ),
            (
                write_map(d, "col.parquet", &p, GRID, shard(1, 3), &cols, set("columns", "pose_id,nope")),
                "unknown column \"nope\"".into(),
            ),
            (
                write_map(d, "lack.parquet", &p, GRID, shard(1, 3), &cols, set("columns", "pose_id,l1_m")),
                "column l1_m (named in stewart_vib.columns) is not in the file".into(),
            ),
            (
                write_map(d, "rows.parquet", &p, GRID, shard(1, 2), &cols, |md| {
                    set("shard", "1/3")(md);
                    set("pose_ids", "0..35")(md);
                }),
                "holds 52 rows, but its stewart_vib.pose_ids 0..35 are 35 poses".into(),
            ),
            (
                write_map(d, "json.parquet", &p, GRID, shard(1, 3), &cols, set("platform", "{}")),
                "stewart_vib.platform is not a valid platform".into(),
            ),
        ];
        for (path, want) in cases {
            let (e, input) = err(MapFile::open(&path));
            assert!(input && e.starts_with(&quoted(&path)) && e.contains(&want), "{}: {e}", path.display());
        }
    }

    #[test]
    fn rows_that_contradict_the_footer_are_an_error() {
        // shard 1/2 and 2/2 of a 4-pose grid hold the same number of rows: shard 1's rows with
        // shard 2's keys pass `open` but not the pose-id check while reading
        let dir = tempfile::tempdir().unwrap();
        let p = Platform::default();
        let path = write_map(dir.path(), "f.parquet", &p, "x=-0.1:0.1:4", shard(1, 2), &DEFAULT_COLUMNS, |md| {
            set("shard", "2/2")(md);
            set("pose_ids", "2..4")(md);
        });
        let f = MapFile::open(&path).unwrap();
        let got: Vec<Result<MapBatch>> = f.batches(&[Column::MARGIN]).unwrap().collect();
        assert_eq!(got.len(), 1);
        let e = format!("{:#}", got.into_iter().next().unwrap().unwrap_err());
        assert!(e.contains("its pose ids do not run 2..4"), "{e}");
    }

    #[test]
    fn gaps_and_overlaps_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let p = Platform::default();
        let cols = DEFAULT_COLUMNS.to_vec();
        let w = |name: &str, k: u64, n: u64| write_map(d, name, &p, GRID, shard(k, n), &cols, |_| {});
        let (s1, s2, s3, s4) =
            (w("s1.parquet", 1, 4), w("s2.parquet", 2, 4), w("s3.parquet", 3, 4), w("s4.parquet", 4, 4));
        let full = Maps::open(&[&s4, &s2, &s1, &s3]).unwrap();
        let c = full.coverage();
        assert!(c.is_complete() && c.shard_count == Some(4), "{c:?}");
        full.check_complete().unwrap();
        // shard 2/4 and 3/4 missing: poses 26..52 and 52..78 of 105
        let gap = Maps::open(&[&s1, &s4]).unwrap();
        let c = gap.coverage();
        assert_eq!(c.missing, [26..78]);
        assert_eq!(c.missing_shards().unwrap(), [shard(2, 4), shard(3, 4)]);
        let e = format!("{}", gap.check_complete().unwrap_err());
        assert_eq!(
            e,
            "the 2 files hold 53 of the grid's 105 poses: missing shards 2/4 (pose ids 26..52), 3/4 (pose ids 52..78); rerun them with --shard 2/4, --shard 3/4"
        );
        let last = Maps::open(&[&s1, &s2, &s3]).unwrap();
        assert!(
            format!("{}", last.check_complete().unwrap_err())
                .contains("missing shard 4/4 (pose ids 78..105); rerun it with --shard 4/4")
        );
        // a copy of shard 2: an overlap
        std::fs::copy(&s2, d.join("copy.parquet")).unwrap();
        let twice = Maps::open(&[d.to_path_buf()]).unwrap();
        let c = twice.coverage();
        assert!(c.missing.is_empty());
        assert_eq!(c.overlaps.len(), 1);
        assert_eq!(c.overlaps[0].pose_ids, 26..52);
        let e = format!("{}", twice.check_complete().unwrap_err());
        assert!(
            e.contains("pose ids 26..52 are in two files")
                && e.contains("copy.parquet")
                && e.contains("s2.parquet")
                && e.contains("keep one"),
            "{e}"
        );
        // shards of different N that tile the grid are complete; with a gap, pose ids are named
        let h1 = w("h1.parquet", 1, 2);
        let tiled = Maps::open(&[&h1, &s3, &s4]).unwrap();
        assert!(tiled.coverage().is_complete() && tiled.coverage().shard_count.is_none());
        let e = format!("{}", Maps::open(&[&h1, &s4]).unwrap().check_complete().unwrap_err());
        assert_eq!(e, "the 2 files hold 79 of the grid's 105 poses: no file holds the pose ids 52..78");
        // a half overlapping two quarters
        let c = Maps::open(&[&h1, &s1, &s2, &s3, &s4]).unwrap().coverage();
        assert_eq!(c.overlaps.iter().map(|o| o.pose_ids.clone()).collect::<Vec<_>>(), [0..26, 26..52]);
    }

    #[test]
    fn empty_shards_are_never_missing() {
        // 2 poses in 4 shards: shards 1/4 and 3/4 hold no pose
        let c = Coverage { poses: 2, missing: vec![0..1], overlaps: vec![], shard_count: Some(4) };
        assert_eq!(shard(1, 4).range(2), 0..0);
        assert_eq!(c.missing_shards().unwrap(), [shard(2, 4)]);
    }

    #[test]
    fn platform_differences_name_the_field() {
        assert_eq!(
            platform_difference(r#"{"a":{"b":[1,2]}}"#, r#"{"a":{"b":[1,3]}}"#),
            "another platform: a.b[1] is 3, not 2"
        );
        assert_eq!(platform_difference(r#"{"a":1}"#, r#"{"a":1,"c":"x"}"#), "another platform: c is \"x\", not absent");
        assert_eq!(platform_difference("{", "{}"), "another platform");
    }
}
