//! One writer per output format, in three parts: a [`Layout`] that lays out each piece
//! of rows for its format inside the evaluation's tasks, while the rows are still in cache
//! (Arrow arrays for Parquet, text for CSV); an [`Encoder`] that turns a window of such
//! pieces into file bytes on the sweep's worker threads (Parquet column by column, in
//! parallel); and a [`Sink`] on its own thread that only appends those bytes to the output.
//! Parquet: arrow-rs, zstd, no dictionaries, statistics per column chunk, footer metadata;
//! CSV: header row, shortest round-trip floats, empty cells for nulls. The output depends
//! only on the rows, never on how they were cut into pieces or windows, so it is the same
//! for any thread count.

use std::io::Write;
use std::sync::Arc;

use anyhow::{Context, Result};
use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, UInt64Array};
use arrow_buffer::NullBuffer;
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::{ArrowColumnChunk, ArrowColumnWriter, ArrowRowGroupWriterFactory, compute_leaves};
use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::file::statistics::Statistics;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::ColumnPath;
use rayon::prelude::*;
use stewart_vib::{Column, ColumnType, Row, RowValues, Value};

use crate::footer::FooterPatch;

/// Rows per Parquet row group at most (row groups are also capped in bytes).
const ROW_GROUP_ROWS: usize = 1 << 19;
/// Encoded bytes per Parquet row group at most (checked after each window): bounds the
/// memory the column writers hold before a row group goes to the file.
const ROW_GROUP_BYTES: usize = 32 << 20;
/// zstd level 1: measured 1.3x the speed of level 3 on sweep output for a few percent of size.
const ZSTD_LEVEL: i32 = 1;
/// A writer: how to lay out pieces of rows, the encoder and the sink.
pub(crate) struct Writer {
    /// Runs in the evaluation's tasks.
    pub(crate) layout: Layout,
    /// Runs in the pool, one window at a time.
    pub(crate) encoder: Box<dyn Encoder>,
    /// Runs on the writer thread.
    pub(crate) sink: Box<dyn Sink>,
}

/// How pieces of rows are laid out for a format.
#[derive(Clone, Debug)]
pub(crate) enum Layout {
    /// One Arrow array per column (Parquet).
    Arrays(Vec<Column>),
    /// CSV lines of these columns.
    Csv(Vec<Column>),
}

/// A piece of rows, laid out.
pub(crate) enum Prepared {
    /// One array per column, `rows` long.
    Arrays { rows: usize, arrays: Vec<ArrayRef> },
    /// CSV lines.
    Bytes(Vec<u8>),
}

impl Layout {
    /// Lay out `rows` (consecutive pose ids).
    pub(crate) fn prepare(&self, rows: &[Row]) -> Prepared {
        match self {
            Layout::Arrays(columns) => {
                Prepared::Arrays { rows: rows.len(), arrays: columns.iter().map(|&c| column_array(c, rows)).collect() }
            }
            Layout::Csv(columns) => Prepared::Bytes(csv_lines(columns, rows)),
        }
    }
}

/// What an [`Encoder`] hands to its [`Sink`].
pub(crate) enum Encoded {
    /// Bytes to append as they are (CSV).
    Bytes(Vec<Vec<u8>>),
    /// A finished Parquet row group: one chunk per column, in schema order.
    RowGroup(Vec<ArrowColumnChunk>),
}

/// Encodes windows of laid-out pieces, in pose-id order; runs in the sweep's thread pool.
pub(crate) trait Encoder: Send {
    /// Encode a window; returns what is ready for the file (possibly nothing yet).
    fn encode(&mut self, window: Vec<Prepared>) -> Result<Vec<Encoded>>;
    /// Encode what is still buffered after the last window.
    fn flush(&mut self) -> Result<Vec<Encoded>>;
}

/// Appends encoded output to the file; runs on the writer thread.
pub(crate) trait Sink: Send {
    /// Append.
    fn write(&mut self, e: Encoded) -> Result<()>;
    /// Close the format (footer) and flush; the data is complete after this.
    fn finish(self: Box<Self>) -> Result<()>;
}

/// arrow-rs computes no statistics: [`ChunkStats`] does, per column chunk, at a fraction
/// of the cost (arrow-rs's per-value statistics took 8 % of the sweep's instructions).
const STATISTICS: EnabledStatistics = EnabledStatistics::None;

/// The Parquet writer's properties: zstd, no dictionaries, no statistics from arrow-rs
/// (see [`ChunkStats`]), `metadata`.
fn parquet_properties(columns: &[Column], metadata: Vec<(String, String)>) -> Result<WriterProperties> {
    let mut props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL)?))
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_max_row_group_bytes(Some(ROW_GROUP_BYTES))
        .set_key_value_metadata(Some(metadata.into_iter().map(|(k, v)| KeyValue::new(k, v)).collect()));
    // pose ids: consecutive, so delta-packed they take next to no bytes and leave zstd
    // nothing to do (measured: 5 % of the sweep's instructions, 2.4 % of the file).
    // No dictionary anywhere: floats and pose ids are (nearly) all distinct, booleans are
    // bit-packed anyway; statistics per column chunk (row group), enough for readers to
    // skip row groups, at a fraction of the cost of per-page statistics (measured)
    props = props.set_dictionary_enabled(false).set_statistics_enabled(STATISTICS);
    for c in columns {
        let path = ColumnPath::from(c.name());
        props = props.set_column_dictionary_enabled(path.clone(), false);
        // computed floats have full-precision mantissas, noise to zstd's matcher (plain:
        // 1.07-1.21x); split into byte streams, their signs, exponents and leading
        // mantissa bytes compress: measured 21 % smaller files and less time in zstd.
        // Grid coordinates repeat whole values and compress best as they are.
        if c.column_type() == ColumnType::Float64 && !matches!(c, Column::Coord(_)) {
            props = props.set_column_encoding(path, Encoding::BYTE_STREAM_SPLIT);
        } else if c == &Column::PoseId {
            props = props.set_column_encoding(path, Encoding::DELTA_BINARY_PACKED);
        }
    }
    Ok(props.build())
}

/// A Parquet writer of `columns` to `out` with the footer key-value `metadata`.
pub(crate) fn parquet<W: Write + Send + 'static>(
    out: W,
    columns: &[Column],
    metadata: Vec<(String, String)>,
) -> Result<Writer> {
    parquet_grouped(out, columns, metadata, ROW_GROUP_ROWS)
}

/// [`parquet`] with row groups of at most `group_rows` rows.
fn parquet_grouped<W: Write + Send + 'static>(
    out: W,
    columns: &[Column],
    metadata: Vec<(String, String)>,
    group_rows: usize,
) -> Result<Writer> {
    let schema = Arc::new(arrow_schema(columns));
    // the metadata also on the Arrow schema that ArrowWriter embeds in the footer: what
    // pyarrow, pandas and Dask show as `schema.metadata`
    let with_metadata = Arc::new(
        Schema::clone(&schema).with_metadata(metadata.iter().cloned().collect::<std::collections::HashMap<_, _>>()),
    );
    let props = parquet_properties(columns, metadata)?;
    let out = FooterPatch::new(out, &schema);
    // ArrowWriter adds the Arrow schema to the footer; its halves encode in parallel
    let (file, factory) = ArrowWriter::try_new(out, with_metadata, Some(props))
        .and_then(ArrowWriter::into_serialized_writer)
        .context("could not start the Parquet file")?;
    let encoder = ParquetEncoder { schema, factory, group: None, groups: 0, group_rows };
    Ok(Writer {
        layout: Layout::Arrays(columns.to_vec()),
        encoder: Box::new(encoder),
        sink: Box::new(ParquetSink { file }),
    })
}

/// The open row group of a [`ParquetEncoder`].
struct OpenGroup {
    writers: Vec<ArrowColumnWriter>,
    /// Each column chunk's statistics so far.
    stats: Vec<ChunkStats>,
    rows: usize,
}

/// Min, max and null count of a column chunk, gathered as its arrays are written: what
/// arrow-rs writes as chunk statistics (the same values: a test), computed in one tight
/// loop per array instead of per value inside the column writer. Floats are ordered by
/// `total_cmp` (so −0 < +0) with NaN skipped, as arrow-rs does; unsigned integers as
/// unsigned.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ChunkStats {
    /// The column's type.
    kind: DataType,
    range: Range,
    nulls: u64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
enum Range {
    #[default]
    Empty,
    F64(f64, f64),
    U64(u64, u64),
    Bool(bool, bool),
}

impl ChunkStats {
    /// No rows yet, of a column of type `kind` (Float64, UInt64 or Boolean).
    fn new(kind: &DataType) -> Self {
        ChunkStats { kind: kind.clone(), range: Range::Empty, nulls: 0 }
    }

    /// Add the values of `a` (of the column's type).
    fn add(&mut self, a: &ArrayRef) {
        self.nulls += a.null_count() as u64;
        let next = match a.data_type() {
            DataType::Float64 => {
                let a = a.as_any().downcast_ref::<Float64Array>().map(|a| (a.values(), a.nulls()));
                a.and_then(|(v, n)| f64_range(v, n)).map(|(lo, hi)| Range::F64(lo, hi))
            }
            DataType::UInt64 => {
                let a = a.as_any().downcast_ref::<UInt64Array>();
                a.and_then(|a| u64_range(a.values(), a.nulls())).map(|(lo, hi)| Range::U64(lo, hi))
            }
            DataType::Boolean => {
                let a = a.as_any().downcast_ref::<BooleanArray>();
                a.and_then(|a| {
                    let (t, f) = (a.true_count() > 0, a.false_count() > 0);
                    (t || f).then_some(Range::Bool(!f, t))
                })
            }
            _ => None,
        };
        let Some(next) = next else { return };
        self.range = match (self.range, next) {
            (Range::F64(a, b), Range::F64(c, d)) => {
                Range::F64(if c.total_cmp(&a).is_lt() { c } else { a }, if d.total_cmp(&b).is_gt() { d } else { b })
            }
            (Range::U64(a, b), Range::U64(c, d)) => Range::U64(a.min(c), b.max(d)),
            (Range::Bool(a, b), Range::Bool(c, d)) => Range::Bool(a && c, b || d),
            // the first values (a column has one type)
            (_, r) => r,
        };
    }

    /// The Parquet statistics.
    fn statistics(&self) -> Statistics {
        let nulls = Some(self.nulls);
        match self.range {
            // all null (or no rows): no bounds
            Range::Empty => match self.kind {
                DataType::UInt64 => Statistics::int64(None, None, None, nulls, false),
                DataType::Boolean => Statistics::boolean(None, None, None, nulls, false),
                _ => Statistics::double(None, None, None, nulls, false),
            },
            // the footer declares TYPE_DEFINED_ORDER (see `footer`), whose rule for zeros
            // is: a zero minimum written as −0.0, a zero maximum as +0.0
            Range::F64(lo, hi) => {
                let (lo, hi) = (if lo == 0.0 { -0.0 } else { lo }, if hi == 0.0 { 0.0 } else { hi });
                Statistics::double(Some(lo), Some(hi), None, nulls, false)
            }
            // UINT_64 is stored as INT64, its bits; the bounds are in unsigned order
            #[allow(clippy::cast_possible_wrap)]
            Range::U64(lo, hi) => Statistics::int64(Some(lo as i64), Some(hi as i64), None, nulls, false),
            Range::Bool(lo, hi) => Statistics::boolean(Some(lo), Some(hi), None, nulls, false),
        }
    }
}

/// `total_cmp`'s order as a signed integer: the magnitude bits of negatives flipped.
fn order_key(x: f64) -> i64 {
    #[allow(clippy::cast_possible_wrap)]
    let b = x.to_bits() as i64;
    #[allow(clippy::cast_possible_wrap, clippy::cast_sign_loss)]
    let flip = (((b >> 63) as u64) >> 1) as i64;
    b ^ flip
}

/// The inverse of [`order_key`].
fn from_order_key(k: i64) -> f64 {
    #[allow(clippy::cast_possible_wrap, clippy::cast_sign_loss)]
    let flip = (((k >> 63) as u64) >> 1) as i64;
    #[allow(clippy::cast_sign_loss)]
    f64::from_bits((k ^ flip) as u64)
}

/// The least and greatest of `keys` (`None` if empty), in one branch-free pass.
fn key_range(keys: impl Iterator<Item = i64>) -> Option<(i64, i64)> {
    keys.fold(None, |r, k| Some(r.map_or((k, k), |(lo, hi): (i64, i64)| (lo.min(k), hi.max(k)))))
}

/// Min and max of the non-null, non-NaN values by `total_cmp`; `None` if there are none.
fn f64_range(values: &[f64], nulls: Option<&NullBuffer>) -> Option<(f64, f64)> {
    let range = match nulls {
        None => key_range(values.iter().map(|&x| order_key(x))),
        Some(n) => key_range(n.valid_indices().map(|i| order_key(values[i]))),
    };
    let (lo, hi) = range.map(|(lo, hi)| (from_order_key(lo), from_order_key(hi)))?;
    if !lo.is_nan() && !hi.is_nan() {
        return Some((lo, hi));
    }
    // a NaN sorts beyond ±inf: again without the NaNs (never in sweep output, but exact)
    let valid = |i: &usize| nulls.is_none_or(|n| n.is_valid(*i)) && !values[*i].is_nan();
    let range = key_range((0..values.len()).filter(valid).map(|i| order_key(values[i])))?;
    Some((from_order_key(range.0), from_order_key(range.1)))
}

/// Min and max of the non-null values; `None` if there are none.
fn u64_range(values: &[u64], nulls: Option<&NullBuffer>) -> Option<(u64, u64)> {
    let fold = |r: Option<(u64, u64)>, v: u64| Some(r.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))));
    match nulls {
        None => values.iter().copied().fold(None, fold),
        Some(n) => n.valid_indices().map(|i| values[i]).fold(None, fold),
    }
}

/// Encodes Parquet column chunks, every column of a window in parallel.
struct ParquetEncoder {
    schema: SchemaRef,
    factory: ArrowRowGroupWriterFactory,
    group: Option<OpenGroup>,
    groups: usize,
    /// Rows per row group at most ([`ROW_GROUP_ROWS`]; smaller in tests).
    group_rows: usize,
}

/// Rows `offset .. offset + len` of a piece's arrays.
type Run<'a> = (&'a [ArrayRef], usize, usize);

impl ParquetEncoder {
    /// The open row group, opened if there is none.
    fn open(&mut self) -> Result<&mut OpenGroup> {
        if self.group.is_none() {
            let writers = self.factory.create_column_writers(self.groups).context("could not start a row group")?;
            self.groups += 1;
            let stats = self.schema.fields().iter().map(|f| ChunkStats::new(f.data_type())).collect();
            self.group = Some(OpenGroup { writers, stats, rows: 0 });
        }
        self.group.as_mut().context("no open row group")
    }

    /// Write `runs` (in order) into the open row group, every column in parallel.
    fn write(&mut self, runs: &[Run]) -> Result<()> {
        let schema = self.schema.clone();
        let group = self.open()?;
        group
            .writers
            .par_iter_mut()
            .zip(group.stats.par_iter_mut())
            .zip(schema.fields().par_iter())
            .enumerate()
            .try_for_each(|(j, ((w, stats), f))| -> parquet::errors::Result<()> {
                for &(arrays, offset, len) in runs {
                    let a = &arrays[j];
                    let part = if offset == 0 && len == a.len() { a.clone() } else { a.slice(offset, len) };
                    stats.add(&part);
                    for leaf in compute_leaves(f, &part)? {
                        w.write(&leaf)?;
                    }
                }
                Ok(())
            })
            .context("could not encode Parquet rows")?;
        group.rows += runs.iter().map(|r| r.2).sum::<usize>();
        Ok(())
    }

    /// Close the open row group (its column chunks, in parallel).
    fn close_group(&mut self) -> Result<Option<Encoded>> {
        let Some(group) = self.group.take() else { return Ok(None) };
        let chunks = group
            .writers
            .into_par_iter()
            .zip(group.stats)
            .map(|(w, stats)| {
                let mut chunk = w.close()?;
                let meta = chunk.close().metadata.clone();
                chunk.close_mut().metadata = meta.into_builder().set_statistics(stats.statistics()).build()?;
                Ok(chunk)
            })
            .collect::<parquet::errors::Result<Vec<_>>>()
            .context("could not close a Parquet row group")?;
        Ok(Some(Encoded::RowGroup(chunks)))
    }
}

impl Encoder for ParquetEncoder {
    fn encode(&mut self, window: Vec<Prepared>) -> Result<Vec<Encoded>> {
        let mut out = Vec::new();
        let mut runs: Vec<Run> = Vec::new();
        let mut in_runs = 0;
        for p in &window {
            let Prepared::Arrays { rows, arrays } = p else { anyhow::bail!("a Parquet file takes Arrow arrays") };
            let mut offset = 0;
            while offset < *rows {
                let room = self.group_rows - self.open()?.rows - in_runs;
                let len = room.min(rows - offset);
                runs.push((arrays, offset, len));
                (in_runs, offset) = (in_runs + len, offset + len);
                if len == room {
                    // the row group is full
                    self.write(&runs)?;
                    (runs, in_runs) = (Vec::new(), 0);
                    out.extend(self.close_group()?);
                }
            }
        }
        if !runs.is_empty() {
            self.write(&runs)?;
            let bytes: usize = self.open()?.writers.iter().map(ArrowColumnWriter::get_estimated_total_bytes).sum();
            if bytes >= ROW_GROUP_BYTES {
                out.extend(self.close_group()?);
            }
        }
        Ok(out)
    }

    fn flush(&mut self) -> Result<Vec<Encoded>> {
        Ok(self.close_group()?.into_iter().collect())
    }
}

/// Appends finished row groups to the Parquet file.
struct ParquetSink<W: Write + Send> {
    file: SerializedFileWriter<FooterPatch<W>>,
}

impl<W: Write + Send> Sink for ParquetSink<W> {
    fn write(&mut self, e: Encoded) -> Result<()> {
        let Encoded::RowGroup(chunks) = e else { anyhow::bail!("a Parquet file takes row groups") };
        let mut group = self.file.next_row_group().context("could not start a Parquet row group")?;
        for chunk in chunks {
            chunk.append_to_row_group(&mut group).context("could not write Parquet rows")?;
        }
        group.close().context("could not close a Parquet row group")?;
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<()> {
        let patch = self.file.into_inner().context("could not finish the Parquet file")?;
        patch.finish().context("could not finish the Parquet file")?;
        Ok(())
    }
}

/// The Arrow schema of a column selection.
pub(crate) fn arrow_schema(columns: &[Column]) -> Schema {
    Schema::new(
        columns
            .iter()
            .map(|c| {
                let t = match c.column_type() {
                    ColumnType::UInt64 => DataType::UInt64,
                    ColumnType::Float64 => DataType::Float64,
                    ColumnType::Boolean => DataType::Boolean,
                };
                Field::new(c.name(), t, c.nullable())
            })
            .collect::<Vec<_>>(),
    )
}

/// The Arrow array of column `c` of `rows`: one typed loop per column (no per-cell
/// dispatch on the column), and no validity buffer when nothing is null (the common case:
/// every pose reachable).
pub(crate) fn column_array(c: Column, rows: &[Row]) -> ArrayRef {
    match c {
        Column::PoseId => Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.pose_id))),
        Column::Coord(i) => {
            Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.coordinates[usize::from(i)])))
        }
        Column::Leg(i) => Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.leg_lengths[usize::from(i)]))),
        Column::Reachable => Arc::new(BooleanArray::new(rows.iter().map(|r| r.reachable).collect(), None)),
        Column::Singular => booleans(rows, |r| analysis(r).map(|v| v.singular)),
        Column::Overdamped => booleans(rows, |r| analysis(r).map(|v| v.overdamped)),
        Column::FMin => floats(rows, |r| analysis(r).map(|v| v.f_min_hz)),
        Column::FMax => floats(rows, |r| analysis(r).map(|v| v.f_max_hz)),
        Column::ZetaMin => floats(rows, |r| analysis(r).map(|v| v.zeta_min)),
        Column::DecayMin => floats(rows, |r| analysis(r).map(|v| v.decay_min_per_s)),
        Column::MinEig => floats(rows, |r| analysis(r).and_then(|v| v.min_eig)),
        Column::Margin => floats(rows, |r| analysis(r).and_then(|v| v.margin)),
        Column::XiReq => floats(rows, |r| analysis(r).and_then(|v| v.xi_req_s)),
        Column::Freq(i) => {
            floats(rows, |r| analysis(r).and_then(|v| Some(v.modes.as_ref()?.frequencies_hz[usize::from(i)])))
        }
        Column::Zeta(i) => {
            floats(rows, |r| analysis(r).and_then(|v| Some(v.modes.as_ref()?.damping_ratios[usize::from(i)])))
        }
        Column::HarmonicPitch(i) => {
            floats(rows, |r| analysis(r).and_then(|v| Some(v.modes.as_ref()?.pitches_m[usize::from(i)])))
        }
    }
}

/// The analysis of a row.
fn analysis(r: &Row) -> Option<&RowValues> {
    r.values.as_ref()
}

/// A nullable float column.
fn floats(rows: &[Row], get: impl Fn(&Row) -> Option<f64>) -> ArrayRef {
    let values: Vec<f64> = rows.iter().map(|r| get(r).unwrap_or(0.0)).collect();
    Arc::new(Float64Array::new(values.into(), validity(rows, |r| get(r).is_some())))
}

/// A nullable boolean column.
fn booleans(rows: &[Row], get: impl Fn(&Row) -> Option<bool>) -> ArrayRef {
    let values = rows.iter().map(|r| get(r).unwrap_or(false)).collect();
    Arc::new(BooleanArray::new(values, validity(rows, |r| get(r).is_some())))
}

/// The validity buffer of a column, `None` when every value is there.
fn validity(rows: &[Row], valid: impl Fn(&Row) -> bool) -> Option<NullBuffer> {
    (!rows.iter().all(&valid)).then(|| rows.iter().map(valid).collect())
}

/// A CSV writer of `columns` to `out`; writes the header row at once.
pub(crate) fn csv<W: Write + Send + 'static>(mut out: W, columns: &[Column]) -> Result<Writer> {
    let header: Vec<String> = columns.iter().map(Column::name).collect();
    writeln!(out, "{}", header.join(",")).context("could not write the CSV header")?;
    Ok(Writer { layout: Layout::Csv(columns.to_vec()), encoder: Box::new(CsvEncoder), sink: Box::new(CsvSink { out }) })
}

/// The CSV lines of `rows`.
fn csv_lines(columns: &[Column], rows: &[Row]) -> Vec<u8> {
    let mut s = String::with_capacity(rows.len() * 24 * columns.len());
    let mut buf = zmij::Buffer::new();
    let mut int = itoa::Buffer::new();
    for r in rows {
        for (i, &c) in columns.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            match r.value(c) {
                Value::UInt64(x) => s.push_str(int.format(x)),
                Value::Float64(Some(x)) => fmt_f64(x, &mut s, &mut buf),
                Value::Boolean(Some(b)) => s.push_str(if b { "true" } else { "false" }),
                Value::Float64(None) | Value::Boolean(None) => {}
            }
        }
        s.push('\n');
    }
    s.into_bytes()
}

/// CSV needs no encoding beyond its lines.
struct CsvEncoder;

impl Encoder for CsvEncoder {
    fn encode(&mut self, window: Vec<Prepared>) -> Result<Vec<Encoded>> {
        let lines = window
            .into_iter()
            .map(|p| match p {
                Prepared::Bytes(b) => Ok(b),
                Prepared::Arrays { .. } => Err(anyhow::anyhow!("a CSV file takes lines")),
            })
            .collect::<Result<_>>()?;
        Ok(vec![Encoded::Bytes(lines)])
    }

    fn flush(&mut self) -> Result<Vec<Encoded>> {
        Ok(Vec::new())
    }
}

/// Appends CSV lines.
struct CsvSink<W: Write + Send> {
    out: W,
}

impl<W: Write + Send> Sink for CsvSink<W> {
    fn write(&mut self, e: Encoded) -> Result<()> {
        let Encoded::Bytes(blocks) = e else { anyhow::bail!("a CSV file takes bytes") };
        for b in blocks {
            self.out.write_all(&b).context("could not write CSV rows")?;
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        self.out.flush().context("could not flush the CSV output")
    }
}

/// A float as the shortest decimal string that parses back to the same `f64` (zmij, the
/// Schubfach-based printer serde_json uses; ~10x the speed of `{:e}` from std): plain
/// notation for magnitudes in `[1e-5, 1e16)`, always with a decimal point (`2.0`, so that a
/// column of whole numbers still reads as floats), scientific outside (`1.5e-7`,
/// `6.02e+23`), `inf`/`-inf`. (No NaN reaches a cell: nulls are empty cells.)
pub(crate) fn fmt_f64(x: f64, s: &mut String, buf: &mut zmij::Buffer) {
    if x.is_finite() {
        s.push_str(buf.format_finite(x));
    } else {
        s.push_str(if x > 0.0 {
            "inf"
        } else if x < 0.0 {
            "-inf"
        } else {
            "NaN"
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<Row> {
        let e = stewart_vib::Evaluator::new(stewart_vib::Platform::default(), stewart_vib::FrameChoice::Com);
        // home (reachable) and far away (unreachable)
        vec![
            e.evaluate(0, [0.0, 0.0, 0.6, 0.0, 0.0, 0.0]).unwrap(),
            e.evaluate(1, [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]).unwrap(),
        ]
    }

    /// A shared in-memory output.
    #[derive(Clone, Default)]
    struct Shared(Arc<std::sync::Mutex<Vec<u8>>>);

    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    /// Everything a writer makes of `rows`, given as windows of 1, 2, 3, … rows, each cut
    /// into two pieces (the first possibly empty).
    fn encode_all(make: impl FnOnce(Shared) -> Result<Writer>, rows: &[Row]) -> Vec<u8> {
        let buf = Shared::default();
        let Writer { layout, encoder: mut enc, mut sink } = make(buf.clone()).unwrap();
        let mut rest = rows;
        let mut n = 1;
        while !rest.is_empty() {
            let (w, tail) = rest.split_at(n.min(rest.len()));
            let (a, b) = w.split_at(w.len() / 3);
            for e in enc.encode(vec![layout.prepare(a), layout.prepare(b)]).unwrap() {
                sink.write(e).unwrap();
            }
            rest = tail;
            n += 1;
        }
        for e in enc.flush().unwrap() {
            sink.write(e).unwrap();
        }
        sink.finish().unwrap();
        buf.0.lock().unwrap().clone()
    }

    /// Rows of every kind: reachable and not, modes included.
    fn many_rows() -> Vec<Row> {
        let p = stewart_vib::Platform::default();
        let grid = stewart_vib::Grid::parse("x=-0.3:0.3:7,y=-0.3:0.3:5,yaw=-40:40:3", &p.home).unwrap();
        let e = stewart_vib::Evaluator::new(p, stewart_vib::FrameChoice::Com);
        (0..grid.len()).map(|id| e.evaluate(id, grid.coordinates(id)).unwrap()).collect()
    }

    #[test]
    fn parquet_reads_back_cell_for_cell_over_row_groups() {
        use arrow_array::{Array, cast::AsArray, types};
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        let rows = many_rows();
        assert!(rows.iter().any(|r| r.reachable) && rows.iter().any(|r| !r.reachable));
        let cols = Column::all();
        let md = vec![("stewart_vib.test".to_owned(), "yes".to_owned())];
        let bytes = encode_all(|out| parquet_grouped(out, &cols, md, 16), &rows);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        std::fs::write(&path, &bytes).unwrap();
        let builder = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&path).unwrap()).unwrap();
        let meta = builder.metadata().clone();
        // 105 rows in groups of at most 16 rows, the windows (1, 2, 3, ... rows) notwithstanding
        let sizes: Vec<i64> =
            meta.row_groups().iter().map(parquet::file::metadata::RowGroupMetaData::num_rows).collect();
        assert_eq!(sizes, [16, 16, 16, 16, 16, 16, 9]);
        let kv = meta.file_metadata().key_value_metadata().unwrap();
        assert!(kv.iter().any(|k| k.key == "stewart_vib.test" && k.value.as_deref() == Some("yes")));
        // the metadata is on the embedded Arrow schema too: decode ARROW:schema alone
        let fm = meta.file_metadata();
        let embedded: Vec<KeyValue> = kv.iter().filter(|k| k.key == "ARROW:schema").cloned().collect();
        assert_eq!(embedded.len(), 1);
        let decoded = parquet::arrow::parquet_to_arrow_schema(fm.schema_descr(), Some(&embedded)).unwrap();
        assert_eq!(decoded.metadata().get("stewart_vib.test").map(String::as_str), Some("yes"));
        // every column declares TYPE_DEFINED_ORDER, floats included (see `footer`)
        let orders = fm.column_orders().unwrap();
        assert_eq!(orders.len(), cols.len());
        assert!(orders.iter().all(|o| matches!(o, parquet::basic::ColumnOrder::TYPE_DEFINED_ORDER(_))), "{orders:?}");
        // computed floats byte-stream split, pose ids delta-packed, coordinates plain
        let enc = |name: &str| {
            let i = cols.iter().position(|c| c.name() == name).unwrap();
            meta.row_group(0).column(i).encodings().collect::<Vec<_>>()
        };
        assert!(enc("f_min_hz").contains(&Encoding::BYTE_STREAM_SPLIT), "{:?}", enc("f_min_hz"));
        assert!(enc("pose_id").contains(&Encoding::DELTA_BINARY_PACKED), "{:?}", enc("pose_id"));
        assert!(enc("x_m") == [Encoding::PLAIN, Encoding::RLE] || enc("x_m") == [Encoding::PLAIN], "{:?}", enc("x_m"));
        let mut seen = 0;
        for batch in builder.build().unwrap() {
            let batch = batch.unwrap();
            for (j, &c) in cols.iter().enumerate() {
                let a = batch.column(j);
                for k in 0..batch.num_rows() {
                    let got = match c.column_type() {
                        ColumnType::UInt64 => Value::UInt64(a.as_primitive::<types::UInt64Type>().value(k)),
                        ColumnType::Float64 => {
                            Value::Float64(a.is_valid(k).then(|| a.as_primitive::<types::Float64Type>().value(k)))
                        }
                        ColumnType::Boolean => Value::Boolean(a.is_valid(k).then(|| a.as_boolean().value(k))),
                    };
                    let want = rows[seen + k].value(c);
                    let same = match (got, want) {
                        (Value::Float64(Some(x)), Value::Float64(Some(y))) => x.to_bits() == y.to_bits(),
                        _ => got == want,
                    };
                    assert!(same, "row {} column {}: {got:?} vs {want:?}", seen + k, c.name());
                }
            }
            seen += batch.num_rows();
        }
        assert_eq!(seen, rows.len());
    }

    /// Values and their range.
    type Case<'a> = (&'a [f64], Option<(f64, f64)>);

    #[test]
    fn ranges_follow_total_order_skip_nan_and_nulls() {
        let nan = f64::NAN;
        let cases: [Case; 7] = [
            (&[], None),
            (&[nan, -nan], None),
            (&[0.0, -0.0], Some((-0.0, 0.0))),
            (&[-0.0], Some((-0.0, -0.0))),
            (&[3.0, nan, -1.5, f64::INFINITY, -nan], Some((-1.5, f64::INFINITY))),
            (&[f64::NEG_INFINITY, 2.0, -f64::MIN_POSITIVE], Some((f64::NEG_INFINITY, 2.0))),
            (&[-2.0, -5.0, -3.0], Some((-5.0, -2.0))),
        ];
        let bits = |r: Option<(f64, f64)>| r.map(|(a, b)| (a.to_bits(), b.to_bits()));
        for (v, want) in cases {
            assert_eq!(bits(f64_range(v, None)), bits(want), "{v:?}");
        }
        // nulls: positions 1 and 3 masked
        let n = NullBuffer::from(vec![true, false, true, false, true]);
        assert_eq!(bits(f64_range(&[1.0, -9.0, 2.0, 99.0, nan], Some(&n))), bits(Some((1.0, 2.0))));
        assert_eq!(
            u64_range(&[5, 1, u64::MAX, 7], Some(&NullBuffer::from(vec![true, false, false, true]))),
            Some((5, 7))
        );
        assert_eq!(u64_range(&[], None), None);
        // the key is total_cmp's order on random bit patterns
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let (a, b) = (f64::from_bits(x), f64::from_bits(x.rotate_left(29)));
            assert_eq!(order_key(a).cmp(&order_key(b)), a.total_cmp(&b));
            assert_eq!(from_order_key(order_key(a)).to_bits(), a.to_bits());
        }
    }

    /// The chunk statistics we compute are the ones arrow-rs computes from the same
    /// arrays (with the zero rule of the column order our footer declares): bounds
    /// (bytes), null counts and exactness, per row group and column, over rows of every
    /// kind plus an all-null stretch, signed zeros and pose ids past 2⁶³.
    #[test]
    fn chunk_statistics_are_arrow_rs_own() {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let mut rows = many_rows();
        let far = rows.iter().find(|r| !r.reachable).unwrap().clone();
        for k in 0..40 {
            // a stretch of unreachable rows: whole row groups of nulls
            rows.push(Row { pose_id: 1000 + k, ..far.clone() });
        }
        for (k, r) in rows.iter_mut().enumerate() {
            // z: signed zeros only (min −0, max +0); roll stays +0 everywhere
            r.coordinates[2] = if k % 3 == 0 { -0.0 } else { 0.0 };
            match k % 7 {
                0 => r.coordinates[0] = -0.0,
                1 => r.coordinates[0] = 0.0,
                2 => r.coordinates[1] = -0.0,
                _ => {}
            }
            if (50..60).contains(&k) {
                r.pose_id = u64::MAX - k as u64 * 3; // above 2⁶³: unsigned order
            }
        }
        let cols = Column::all();
        let ours = encode_all(|out| parquet_grouped(out, &cols, Vec::new(), 16), &rows);
        let props = parquet_properties(&cols, Vec::new())
            .unwrap()
            .into_builder()
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_max_row_group_row_count(Some(16))
            .build();
        let schema = Arc::new(arrow_schema(&cols));
        let Prepared::Arrays { arrays, .. } = Layout::Arrays(cols.clone()).prepare(&rows) else { unreachable!() };
        let batch = arrow_array::RecordBatch::try_new(schema.clone(), arrays).unwrap();
        let mut theirs = Vec::new();
        let mut w = ArrowWriter::try_new(&mut theirs, schema, Some(props)).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let meta = |b: Vec<u8>| {
            let path = dir.path().join("s.parquet");
            std::fs::write(&path, b).unwrap();
            SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap().metadata().clone()
        };
        let (a, b) = (meta(ours), meta(theirs));
        assert_eq!(a.num_row_groups(), b.num_row_groups());
        assert!(a.num_row_groups() >= 9);
        let mut all_null = 0;
        for g in 0..a.num_row_groups() {
            for (j, c) in cols.iter().enumerate() {
                let (x, y) = (a.row_group(g).column(j).statistics(), b.row_group(g).column(j).statistics());
                let (x, y) = (x.expect("ours"), y.expect("arrow-rs's"));
                let what = format!("row group {g}, {}", c.name());
                // arrow-rs's bounds (total order), with TYPE_DEFINED_ORDER's rule for zeros
                let (y_min, y_max) = match y {
                    Statistics::Double(d) => {
                        let zero = |v: Option<&f64>, z: f64| v.map(|&v| if v == 0.0 { z } else { v });
                        let bytes = |v: Option<f64>| v.map(|v| v.to_le_bytes().to_vec());
                        (bytes(zero(d.min_opt(), -0.0)), bytes(zero(d.max_opt(), 0.0)))
                    }
                    _ => (y.min_bytes_opt().map(<[u8]>::to_vec), y.max_bytes_opt().map(<[u8]>::to_vec)),
                };
                assert_eq!(x.min_bytes_opt().map(<[u8]>::to_vec), y_min, "{what}: min");
                assert_eq!(x.max_bytes_opt().map(<[u8]>::to_vec), y_max, "{what}: max");
                assert_eq!(x.null_count_opt(), y.null_count_opt(), "{what}: nulls");
                assert_eq!((x.min_is_exact(), x.max_is_exact()), (y.min_is_exact(), y.max_is_exact()), "{what}");
                all_null += usize::from(y.min_bytes_opt().is_none());
            }
        }
        assert!(all_null > 0, "an all-null chunk is covered");
    }

    #[test]
    fn output_does_not_depend_on_the_windows() {
        let rows = many_rows();
        let cols = Column::all();
        let once = |make: &dyn Fn(Shared) -> Result<Writer>| {
            let buf = Shared::default();
            let Writer { layout, encoder: mut enc, mut sink } = make(buf.clone()).unwrap();
            let window = vec![layout.prepare(&rows)];
            for e in enc.encode(window).unwrap().into_iter().chain(enc.flush().unwrap()) {
                sink.write(e).unwrap();
            }
            sink.finish().unwrap();
            buf.0.lock().unwrap().clone()
        };
        let pq = |out: Shared| parquet_grouped(out, &cols, Vec::new(), 16);
        assert_eq!(once(&pq), encode_all(pq, &rows));
        let cs = |out: Shared| csv(out, &cols);
        assert_eq!(once(&cs), encode_all(cs, &rows));
    }

    #[test]
    fn floats_round_trip_and_stay_short() {
        let mut buf = zmij::Buffer::new();
        let fmt = |x: f64, buf: &mut zmij::Buffer| {
            let mut s = String::new();
            fmt_f64(x, &mut s, buf);
            s
        };
        for (x, want) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (2.0, "2.0"),
            (0.1, "0.1"),
            (83.12345678901234, "83.12345678901234"),
            (1e-5, "0.00001"),
            (-2.5e-5, "-0.000025"),
            (1e-7, "1e-7"),
            (1.5e-300, "1.5e-300"),
            (9.999e15, "9999000000000000.0"),
            (1e16, "1e+16"),
            (6.02e23, "6.02e+23"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(fmt(x, &mut buf), want);
        }
        // every finite f64 comes back bit for bit, with no more digits than std's shortest
        // representation (a second printer), on random bit patterns of all magnitudes
        let mut r = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            let x = f64::from_bits(r);
            if !x.is_finite() {
                continue;
            }
            let s = fmt(x, &mut buf);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x:e} -> {s}");
            let digits = |t: &str| t.split(['e', 'E']).next().unwrap().bytes().filter(u8::is_ascii_digit).count();
            let std_digits = format!("{x:e}");
            let ours = s.split(['e', 'E']).next().unwrap().trim_start_matches(['-', '0', '.']).replace('.', "");
            let ours = ours.trim_end_matches('0');
            assert!(ours.len() <= digits(&std_digits), "{x:e} -> {s}");
            assert!(s.len() <= 24, "{s}");
        }
    }

    #[test]
    fn csv_nulls_are_empty_cells() {
        let rows = rows();
        assert!(rows[0].reachable && !rows[1].reachable);
        let cols = stewart_vib::DEFAULT_COLUMNS;
        let text = String::from_utf8(encode_all(|out| csv(out, &cols), &rows)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("pose_id,x_m,y_m,z_m,roll_deg"));
        // unreachable: coordinates, reachable=false, then nine empty analysis cells
        assert_eq!(lines[2], "1,0.0,0.0,2.0,0.0,0.0,0.0,false,,,,,,,,,");
        let home: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(home.len(), cols.len());
        assert_eq!(home[7], "true");
        let f_min: f64 = home[9].parse().unwrap();
        assert!((f_min - 83.12).abs() < 0.01);
    }

    #[test]
    fn schema_follows_the_columns() {
        let s = arrow_schema(&Column::all());
        assert_eq!(s.fields().len(), Column::all().len());
        assert_eq!(s.field(0).data_type(), &DataType::UInt64);
        assert!(!s.field(0).is_nullable());
        assert_eq!(s.field_with_name("reachable").unwrap().data_type(), &DataType::Boolean);
        assert!(s.field_with_name("margin").unwrap().is_nullable());
    }
}
