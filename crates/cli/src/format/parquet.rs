//! Parquet: zstd (or `--compression`), no dictionaries, statistics per column chunk (see
//! [`super::stats`]), the column orders every reader trusts (see [`super::footer`]) and
//! the sweep's key-value metadata in the footer. Pieces of rows are laid out as one typed
//! buffer per column (the values, and definition levels only where a nullable column has
//! nulls); the encoder writes a window's buffers column by column, in parallel, with
//! parquet-rs's typed column writers into in-memory column chunks of the open row group,
//! and hands finished row groups to the sink, which splices the chunks into the file.

use std::io::Write as _;
use std::sync::{Arc, Mutex};

use anyhow::{Context, Result};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use bytes::Bytes;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::column::page::{CompressedPage, PageWriteSpec, PageWriter};
use parquet::column::writer::{ColumnCloseResult, ColumnWriter, get_column_writer};
use parquet::data_type::ByteArray;
use parquet::errors::ParquetError;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterPropertiesPtr};
use parquet::file::writer::{SerializedFileWriter, SerializedPageWriter, TrackedWrite};
use parquet::schema::types::{ColumnDescPtr, ColumnPath};
use rayon::prelude::*;
use stewart_vib::{Column, ColumnType, Read, Row};

use super::footer::FooterPatch;
use super::stats::ChunkStats;
use super::{Format, Out, Writer};
use crate::pipeline::{Encode, Sink};
use crate::{cli, pages};

/// Rows per Parquet row group at most (row groups are also capped in bytes).
const ROW_GROUP_ROWS: usize = 1 << 19;
/// Encoded bytes per Parquet row group at most (checked after each window): bounds the
/// memory the column writers hold before a row group goes to the file.
const ROW_GROUP_BYTES: usize = 32 << 20;
/// zstd level 1: measured 1.3x the speed of level 3 on sweep output for a few percent of size.
const ZSTD_LEVEL: i32 = 1;

/// The Parquet codec of `--compression`: LZ4 is Parquet's `LZ4_RAW` (the plain LZ4 block
/// format every current reader knows, unlike the deprecated Hadoop-framed `LZ4`).
pub(crate) fn codec(c: cli::Compression) -> Result<Compression> {
    Ok(match c {
        cli::Compression::Zstd => Compression::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL)?),
        cli::Compression::Lz4 => Compression::LZ4_RAW,
        cli::Compression::Snappy => Compression::SNAPPY,
        cli::Compression::None => Compression::UNCOMPRESSED,
    })
}

/// Typed column buffers of a column selection, for a Parquet file.
pub(crate) struct Parquet {
    columns: Vec<Column>,
}

/// A piece of rows as one typed buffer per column, `rows` long.
pub(crate) struct Piece {
    rows: usize,
    columns: Vec<Values>,
}

/// The values of one column of a piece, as parquet-rs's column writers take them: for a
/// nullable column only the non-null values, in order, and the definition levels (1 for
/// a value, 0 for a null) only if there is a null, `None` otherwise (the usual case:
/// every pose reachable).
pub(crate) enum Values {
    /// Pose ids: Parquet stores UINT_64 as INT64, the same bits.
    Int(Vec<i64>),
    Float(Vec<f64>, Option<Vec<i16>>),
    Bool(Vec<bool>, Option<Vec<i16>>),
    /// UTF-8 strings (certify's cell status), never null.
    Text(Vec<ByteArray>),
}

impl Values {
    /// Unsigned integers (Parquet's INT64 holds their bits).
    pub(crate) fn uint64(v: impl IntoIterator<Item = u64>) -> Values {
        #[allow(clippy::cast_possible_wrap, reason = "UINT_64 is stored as INT64, the same bits")]
        Values::Int(v.into_iter().map(|x| x as i64).collect())
    }

    /// Floats, some of them null.
    pub(crate) fn optional_f64(v: &[Option<f64>]) -> Values {
        let values = v.iter().flatten().copied().collect();
        let levels = v.iter().any(Option::is_none).then(|| v.iter().map(|x| i16::from(x.is_some())).collect());
        Values::Float(values, levels)
    }

    /// Strings.
    pub(crate) fn text<'a>(v: impl IntoIterator<Item = &'a str>) -> Values {
        Values::Text(v.into_iter().map(|t| ByteArray::from(t.as_bytes().to_vec())).collect())
    }

    /// Its number of rows.
    fn rows(&self) -> usize {
        match self {
            Values::Int(v) => v.len(),
            Values::Text(v) => v.len(),
            Values::Float(v, l) => l.as_ref().map_or(v.len(), Vec::len),
            Values::Bool(v, l) => l.as_ref().map_or(v.len(), Vec::len),
        }
    }
}

/// A finished row group: one column chunk per column, in schema order, each its encoded
/// bytes and what the column writer reported when closed (offsets within the bytes).
pub(crate) type RowGroup = Vec<(Bytes, ColumnCloseResult)>;

impl Format for Parquet {
    type Piece = Piece;
    type Chunk = RowGroup;
    type Encoder = ParquetEncoder;
    type Sink = ParquetSink;

    fn prepare(&self, rows: &[Row]) -> Piece {
        Piece { rows: rows.len(), columns: self.columns.iter().map(|&c| column_values(c, rows)).collect() }
    }
}

/// The values of column `c` of `rows`, read as the column table says: one typed loop per
/// column (no per-cell dispatch on the column).
fn column_values(c: Column, rows: &[Row]) -> Values {
    match c.read() {
        #[allow(clippy::cast_possible_wrap)]
        Read::PoseId => Values::Int(rows.iter().map(|r| r.pose_id as i64).collect()),
        Read::Coordinate(i) => Values::Float(rows.iter().map(|r| r.coordinates_deg[i]).collect(), None),
        Read::Leg(i) => Values::Float(rows.iter().map(|r| r.leg_lengths[i]).collect(), None),
        Read::Reachable => Values::Bool(rows.iter().map(|r| r.reachable).collect(), None),
        Read::Overloaded => Values::Bool(rows.iter().map(|r| r.overloaded).collect(), None),
        Read::Float64(get) => {
            let (v, levels) = optional(rows, get);
            Values::Float(v, levels)
        }
        Read::Boolean(get) => {
            let (v, levels) = optional(rows, get);
            Values::Bool(v, levels)
        }
    }
}

/// A piece of the rows of map files read back (`merge`): the rows of `batches`, one after
/// the other, of the columns named by `columns`, in that order, laid out as
/// [`Parquet::prepare`] lays out rows, so that the encoder writes them as the sweep wrote
/// them. An error names a column that is missing, not of its type, or null where it may not.
pub(crate) fn piece_of_batches(columns: &[Column], batches: &[arrow_array::RecordBatch]) -> Result<Piece> {
    use arrow_array::Array as _;
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, UInt64Type};
    let rows: usize = batches.iter().map(arrow_array::RecordBatch::num_rows).sum();
    let values = columns
        .iter()
        .map(|c| {
            let arrays = batches
                .iter()
                .map(|b| b.column_by_name(c.name()).with_context(|| format!("column {} was not read", c.name())))
                .collect::<Result<Vec<_>>>()?;
            let wrong = |a: &dyn arrow_array::Array| {
                anyhow::anyhow!("column {} is of type {}, not {:?}", c.name(), a.data_type(), c.column_type())
            };
            // the definition levels (1 a value, 0 a null) if there is a null
            let levels = arrays.iter().any(|a| a.null_count() > 0).then(|| {
                arrays.iter().flat_map(|a| (0..a.len()).map(|k| i16::from(a.is_valid(k)))).collect::<Vec<_>>()
            });
            let mut out = match c.column_type() {
                ColumnType::UInt64 => Values::Int(Vec::with_capacity(rows)),
                ColumnType::Float64 => Values::Float(Vec::with_capacity(rows), None),
                ColumnType::Boolean => Values::Bool(Vec::with_capacity(rows), None),
            };
            for a in &arrays {
                match &mut out {
                    Values::Int(v) => {
                        let a = a.as_primitive_opt::<UInt64Type>().ok_or_else(|| wrong(a.as_ref()))?;
                        if a.null_count() > 0 {
                            anyhow::bail!("column {} has a null", c.name());
                        }
                        #[allow(clippy::cast_possible_wrap, reason = "UINT_64 is stored as INT64, the same bits")]
                        v.extend(a.values().iter().map(|&x| x as i64));
                    }
                    Values::Float(v, _) => {
                        let a = a.as_primitive_opt::<Float64Type>().ok_or_else(|| wrong(a.as_ref()))?;
                        v.extend(a.iter().flatten());
                    }
                    Values::Bool(v, _) => {
                        let a = a.as_boolean_opt().ok_or_else(|| wrong(a.as_ref()))?;
                        v.extend(a.iter().flatten());
                    }
                    Values::Text(_) => unreachable!("map columns are not text"),
                }
            }
            if let Values::Float(_, l) | Values::Bool(_, l) = &mut out {
                *l = levels;
            }
            Ok(out)
        })
        .collect::<Result<Vec<Values>>>()?;
    Ok(Piece { rows, columns: values })
}

/// The non-null values of a nullable column, and its definition levels if a cell is null.
fn optional<T: Copy>(rows: &[Row], get: fn(&Row) -> Option<T>) -> (Vec<T>, Option<Vec<i16>>) {
    let mut values = Vec::with_capacity(rows.len());
    let mut levels: Option<Vec<i16>> = None;
    for (k, r) in rows.iter().enumerate() {
        let v = get(r);
        if let Some(v) = v {
            values.push(v);
        }
        match (&mut levels, v.is_some()) {
            (Some(l), valid) => l.push(i16::from(valid)),
            (None, true) => {}
            (None, false) => {
                // the first null: the rows before it all had values
                let mut l = Vec::with_capacity(rows.len());
                l.resize(k, 1);
                l.push(0);
                levels = Some(l);
            }
        }
    }
    (values, levels)
}

/// Chunk statistics are [`ChunkStats`]'s, computed from the typed buffers at a fraction of
/// the cost of parquet-rs's per-value statistics (which took 8 % of the sweep's
/// instructions): parquet-rs computes none.
const STATISTICS: EnabledStatistics = EnabledStatistics::None;

/// The Parquet writer's properties: `compression`, no dictionaries, no statistics from
/// arrow-rs (see [`ChunkStats`]), `metadata`.
pub(super) fn properties(
    columns: &[Column],
    metadata: Vec<(String, String)>,
    compression: cli::Compression,
) -> Result<WriterProperties> {
    let mut props = WriterProperties::builder()
        .set_compression(codec(compression)?)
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
        if c.column_type() == ColumnType::Float64 && !c.is_coordinate() {
            props = props.set_column_encoding(path, Encoding::BYTE_STREAM_SPLIT);
        } else if *c == Column::POSE_ID {
            props = props.set_column_encoding(path, Encoding::DELTA_BINARY_PACKED);
        }
    }
    Ok(props.build())
}

/// A Parquet writer of `columns` to `out` with the footer key-value `metadata`, its column
/// chunks compressed with `compression`.
pub(crate) fn open(
    out: Out,
    columns: &[Column],
    metadata: Vec<(String, String)>,
    compression: cli::Compression,
) -> Result<Writer<Parquet>> {
    open_with(out, columns, metadata, compression, ROW_GROUP_ROWS)
}

/// [`open`] with zstd and row groups of at most `group_rows` rows.
#[cfg(test)]
pub(crate) fn open_grouped(
    out: Out,
    columns: &[Column],
    metadata: Vec<(String, String)>,
    group_rows: usize,
) -> Result<Writer<Parquet>> {
    open_with(out, columns, metadata, cli::Compression::Zstd, group_rows)
}

/// [`open`] with row groups of at most `group_rows` rows.
fn open_with(
    out: Out,
    columns: &[Column],
    metadata: Vec<(String, String)>,
    compression: cli::Compression,
    group_rows: usize,
) -> Result<Writer<Parquet>> {
    let schema = Arc::new(arrow_schema(columns));
    // the metadata also on the Arrow schema that ArrowWriter embeds in the footer: what
    // pyarrow, pandas and Dask show as `schema.metadata`
    let with_metadata = Arc::new(
        Schema::clone(&schema).with_metadata(metadata.iter().cloned().collect::<std::collections::HashMap<_, _>>()),
    );
    let props = properties(columns, metadata, compression)?;
    let out = FooterPatch::new(out, &schema);
    // ArrowWriter writes the file's schema and adds the Arrow schema to the footer; the
    // column chunks are encoded by typed column writers of that schema, in parallel
    let (file, _) = ArrowWriter::try_new(out, with_metadata, Some(props))
        .and_then(ArrowWriter::into_serialized_writer)
        .context("could not start the Parquet file")?;
    let descr = file.schema_descr();
    let columns_descr: Vec<ColumnDescPtr> = (0..descr.num_columns()).map(|i| descr.column(i)).collect();
    let encoder = ParquetEncoder {
        schema,
        props: file.properties().clone(),
        hints: vec![0; columns_descr.len()],
        columns: columns_descr,
        group: None,
        group_rows,
        ones: Vec::new(),
    };
    Ok(Writer { format: Parquet { columns: columns.to_vec() }, encoder, sink: ParquetSink { file } })
}

/// The encoded pages of a column chunk, and how many rows they hold.
struct Pages {
    out: TrackedWrite<Vec<u8>>,
    rows: u64,
    /// The page being serialised, before its checksum goes into its header.
    scratch: Vec<u8>,
}

/// A [`PageWriter`] into memory: each page serialised (its header and bytes) as
/// parquet-rs's file writer does, with the page's CRC-32 added to its header
/// ([`pages::insert_crc`]), into a buffer shared with the [`ChunkWriter`] (the column writer
/// owns its page writer, and the buffer is taken back when it is closed).
struct SharedPages(Arc<Mutex<Pages>>);

impl PageWriter for SharedPages {
    fn write_page(&mut self, page: CompressedPage) -> parquet::errors::Result<PageWriteSpec> {
        let mut pages = self.0.lock().map_err(|_| ParquetError::General("a column writer panicked".into()))?;
        let rows = u64::from(page.num_values());
        let crc = crc32fast::hash(page.data());
        let data_len = page.data().len();
        let mut scratch = TrackedWrite::new(std::mem::take(&mut pages.scratch));
        let mut spec = SerializedPageWriter::new(&mut scratch).write_page(page)?;
        let mut scratch = scratch.into_inner()?;
        let header_len = scratch.len() - data_len;
        let start = pages.out.bytes_written();
        let mut header = Vec::with_capacity(header_len + 6);
        pages::insert_crc(&scratch[..header_len], crc, &mut header)
            .map_err(|e| ParquetError::General(format!("could not add the page checksum: {e}")))?;
        pages.out.write_all(&header)?;
        pages.out.write_all(&scratch[header_len..])?;
        let added = header.len() - header_len;
        spec.offset = start as u64;
        spec.uncompressed_size += added;
        spec.compressed_size += added;
        spec.bytes_written += added as u64;
        scratch.clear();
        pages.scratch = scratch;
        pages.rows += rows;
        Ok(spec)
    }

    fn close(&mut self) -> parquet::errors::Result<()> {
        Ok(())
    }
}

/// One column chunk being written: the typed column writer, its pages so far, and the
/// statistics of its values.
struct ChunkWriter {
    writer: ColumnWriter<'static>,
    pages: Arc<Mutex<Pages>>,
    /// Ours (the sweep), or `None` where parquet-rs computes them ([`write_table`]).
    stats: Option<ChunkStats>,
    /// Whether the column is nullable (definition levels written).
    nullable: bool,
    /// Rows given to the writer.
    rows: u64,
    /// Bits per value before encoding (the estimate of the open page's size).
    bits: u64,
}

/// A buffer's values of rows `offset .. offset + len`, and those rows' definition levels:
/// `levels`' own, or `ones` (every row has a value) when it has none.
fn rows_of<'a, T>(
    values: &'a [T],
    levels: Option<&'a [i16]>,
    ones: &'a [i16],
    offset: usize,
    len: usize,
) -> (&'a [T], &'a [i16]) {
    match levels {
        None => (&values[offset..offset + len], &ones[..len]),
        Some(l) => {
            let count = |l: &[i16]| l.iter().filter(|&&d| d == 1).count();
            let (start, n) = (count(&l[..offset]), count(&l[offset..offset + len]));
            (&values[start..start + n], &l[offset..offset + len])
        }
    }
}

/// A buffer's definition levels, refused for a column that is not nullable.
fn levels(l: Option<&[i16]>, nullable: bool) -> parquet::errors::Result<Option<&[i16]>> {
    match (l, nullable) {
        (Some(_), false) => Err(ParquetError::General("a null in a column that is not nullable".into())),
        (l, _) => Ok(l),
    }
}

impl ChunkWriter {
    fn new(descr: &ColumnDescPtr, props: &WriterPropertiesPtr, kind: Option<&DataType>, capacity: usize) -> Self {
        let pages = Arc::new(Mutex::new(Pages {
            out: TrackedWrite::new(Vec::with_capacity(capacity)),
            rows: 0,
            scratch: Vec::new(),
        }));
        let writer = get_column_writer(descr.clone(), props.clone(), Box::new(SharedPages(pages.clone())));
        let bits = if kind == Some(&DataType::Boolean) { 1 } else { 64 };
        let stats = kind.map(ChunkStats::new);
        ChunkWriter { writer, pages, stats, nullable: descr.max_def_level() > 0, rows: 0, bits }
    }

    /// Write rows `offset .. offset + len` of `values`; `ones` holds at least `len` ones.
    fn write(&mut self, values: &Values, offset: usize, len: usize, ones: &[i16]) -> parquet::errors::Result<()> {
        let mismatch = || ParquetError::General("a column's values are not of its type".into());
        let nullable = self.nullable;
        match (&mut self.writer, values) {
            (ColumnWriter::Int64ColumnWriter(w), Values::Int(v)) if !nullable => {
                let v = &v[offset..offset + len];
                if let Some(s) = &mut self.stats {
                    s.add_u64(v);
                }
                w.write_batch(v, None, None)?;
            }
            (ColumnWriter::DoubleColumnWriter(w), Values::Float(v, l)) => {
                let (v, def) = rows_of(v, levels(l.as_deref(), nullable)?, ones, offset, len);
                if let Some(s) = &mut self.stats {
                    s.add_f64(v, (len - v.len()) as u64);
                }
                w.write_batch(v, nullable.then_some(def), None)?;
            }
            (ColumnWriter::BoolColumnWriter(w), Values::Bool(v, l)) => {
                let (v, def) = rows_of(v, levels(l.as_deref(), nullable)?, ones, offset, len);
                if let Some(s) = &mut self.stats {
                    s.add_bool(v, (len - v.len()) as u64);
                }
                w.write_batch(v, nullable.then_some(def), None)?;
            }
            (ColumnWriter::ByteArrayColumnWriter(w), Values::Text(v)) if !nullable => {
                w.write_batch(&v[offset..offset + len], None, None)?;
            }
            _ => return Err(mismatch()),
        }
        self.rows += len as u64;
        Ok(())
    }

    /// The chunk's encoded bytes so far, and an estimate of its open page's.
    fn estimated_bytes(&self) -> usize {
        self.pages.lock().map_or(0, |p| {
            let open = (self.rows.saturating_sub(p.rows) * self.bits).div_ceil(8);
            p.out.bytes_written() + usize::try_from(open).unwrap_or(usize::MAX)
        })
    }

    /// The finished column chunk, with our statistics (if ours) in its metadata.
    fn close(self) -> parquet::errors::Result<(Bytes, ColumnCloseResult)> {
        let ChunkWriter { writer, pages, stats, .. } = self;
        let mut close = writer.close()?;
        if let Some(stats) = stats {
            let meta = close.metadata.clone();
            close.metadata = meta.into_builder().set_statistics(stats.statistics()).build()?;
        }
        // the column writer (and its page writer) is gone: the buffer is ours alone
        let pages = Arc::try_unwrap(pages)
            .map_err(|_| ParquetError::General("a column chunk is still being written".into()))?
            .into_inner()
            .map_err(|_| ParquetError::General("a column writer panicked".into()))?;
        Ok((Bytes::from(pages.out.into_inner()?), close))
    }
}

/// The open row group of a [`ParquetEncoder`].
struct OpenGroup {
    writers: Vec<ChunkWriter>,
    rows: usize,
}

/// Encodes Parquet column chunks, every column of a window in parallel.
pub(crate) struct ParquetEncoder {
    schema: SchemaRef,
    props: WriterPropertiesPtr,
    /// The Parquet schema's columns.
    columns: Vec<ColumnDescPtr>,
    /// Each column's bytes in the last row group: the next chunk's buffer is allocated
    /// that large at once (not regrown and copied as it fills).
    hints: Vec<usize>,
    group: Option<OpenGroup>,
    /// Rows per row group at most ([`ROW_GROUP_ROWS`]; smaller in tests).
    group_rows: usize,
    /// Definition levels of rows that all have a value, as long as the longest run
    /// written so far (kept from window to window).
    ones: Vec<i16>,
}

/// Rows `offset .. offset + len` of a piece.
type Run<'a> = (&'a Piece, usize, usize);

impl ParquetEncoder {
    /// The open row group, opened if there is none.
    fn open(&mut self) -> &mut OpenGroup {
        let Self { schema, props, columns, hints, group, .. } = self;
        group.get_or_insert_with(|| {
            let writers = columns
                .iter()
                .zip(schema.fields())
                .zip(hints.iter())
                .map(|((d, f), &h)| ChunkWriter::new(d, props, Some(f.data_type()), h + h / 8))
                .collect();
            OpenGroup { writers, rows: 0 }
        })
    }

    /// Write `runs` (in order) into the open row group, every column in parallel.
    fn write(&mut self, runs: &[Run]) -> Result<()> {
        let longest = runs.iter().map(|r| r.2).max().unwrap_or(0);
        if self.ones.len() < longest {
            self.ones.resize(longest, 1);
        }
        let ones = std::mem::take(&mut self.ones);
        let group = self.open();
        let written = group.writers.par_iter_mut().enumerate().try_for_each(|(j, w)| {
            for &(piece, offset, len) in runs {
                let values = piece.columns.get(j).ok_or_else(|| ParquetError::General("a column is missing".into()))?;
                w.write(values, offset, len, &ones)?;
            }
            Ok::<_, ParquetError>(())
        });
        group.rows += runs.iter().map(|r| r.2).sum::<usize>();
        self.ones = ones;
        written.context("could not encode Parquet rows")
    }

    /// Close the open row group (its column chunks, in parallel).
    fn close_group(&mut self) -> Result<Option<RowGroup>> {
        let Some(group) = self.group.take() else { return Ok(None) };
        let chunks = group
            .writers
            .into_par_iter()
            .map(ChunkWriter::close)
            .collect::<parquet::errors::Result<RowGroup>>()
            .context("could not close a Parquet row group")?;
        for (h, (bytes, _)) in self.hints.iter_mut().zip(&chunks) {
            *h = bytes.len();
        }
        Ok(Some(chunks))
    }
}

impl Encode for ParquetEncoder {
    type Piece = Piece;
    type Chunk = RowGroup;

    fn encode(&mut self, window: Vec<Piece>) -> Result<Vec<RowGroup>> {
        let mut out = Vec::new();
        let mut runs: Vec<Run> = Vec::new();
        let mut in_runs = 0;
        for p in &window {
            let mut offset = 0;
            while offset < p.rows {
                let room = self.group_rows - self.open().rows - in_runs;
                let len = room.min(p.rows - offset);
                runs.push((p, offset, len));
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
            let bytes: usize = self.open().writers.iter().map(ChunkWriter::estimated_bytes).sum();
            if bytes >= ROW_GROUP_BYTES {
                out.extend(self.close_group()?);
            }
        }
        Ok(out)
    }

    fn flush(&mut self) -> Result<Vec<RowGroup>> {
        Ok(self.close_group()?.into_iter().collect())
    }
}

/// Appends finished row groups to the Parquet file.
pub(crate) struct ParquetSink {
    file: SerializedFileWriter<FooterPatch<Out>>,
}

impl Sink for ParquetSink {
    type Chunk = RowGroup;

    fn write(&mut self, chunks: RowGroup) -> Result<()> {
        let mut group = self.file.next_row_group().context("could not start a Parquet row group")?;
        for (bytes, close) in chunks {
            group.append_column(&bytes, close).context("could not write Parquet rows")?;
        }
        group.close().context("could not close a Parquet row group")?;
        Ok(())
    }

    fn finish(self) -> Result<()> {
        let patch = self.file.into_inner().context("could not finish the Parquet file")?;
        patch.finish().context("could not finish the Parquet file")?;
        Ok(())
    }
}

/// A whole table written at once, as one row group, with a checksum in every page (as the
/// sweep's maps): `columns` in `schema`'s order, all of the same length, and `metadata` in
/// the footer and on the embedded Arrow schema. Statistics are parquet-rs's. Certify's
/// cells.
pub(crate) fn write_table(
    out: impl std::io::Write + Send,
    schema: Schema,
    metadata: &[(String, String)],
    compression: Compression,
    columns: &[Values],
) -> Result<()> {
    let rows = columns.first().map_or(0, Values::rows);
    if columns.len() != schema.fields().len() || columns.iter().any(|c| c.rows() != rows) {
        anyhow::bail!("a table's columns are not its schema's, or not of one length");
    }
    let schema = Arc::new(schema.with_metadata(metadata.iter().cloned().collect::<std::collections::HashMap<_, _>>()));
    let props = WriterProperties::builder()
        .set_compression(compression)
        .set_key_value_metadata(Some(metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect()))
        .build();
    let (mut file, _) = ArrowWriter::try_new(out, schema, Some(props))
        .and_then(ArrowWriter::into_serialized_writer)
        .context("could not start the Parquet file")?;
    let descr = file.schema_descr();
    let descrs: Vec<ColumnDescPtr> = (0..descr.num_columns()).map(|i| descr.column(i)).collect();
    let props = file.properties().clone();
    let ones = vec![1; rows];
    let mut group = file.next_row_group().context("could not start a Parquet row group")?;
    for (d, values) in descrs.iter().zip(columns) {
        let mut w = ChunkWriter::new(d, &props, None, 0);
        w.write(values, 0, rows, &ones).context("could not encode Parquet rows")?;
        let (bytes, close) = w.close().context("could not encode Parquet rows")?;
        group.append_column(&bytes, close).context("could not write Parquet rows")?;
    }
    group.close().context("could not close a Parquet row group")?;
    file.into_inner()
        .context("could not finish the Parquet file")?
        .flush()
        .context("could not finish the Parquet file")?;
    Ok(())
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

/// The Arrow array of column `c` of `rows` (for the tests' reference files written by
/// arrow-rs's own writer).
#[cfg(test)]
pub(crate) fn column_array(c: Column, rows: &[Row]) -> arrow_array::ArrayRef {
    use arrow_array::{BooleanArray, Float64Array, UInt64Array};
    match c.read() {
        Read::PoseId => Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.pose_id))),
        Read::Coordinate(i) => Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.coordinates_deg[i]))),
        Read::Leg(i) => Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.leg_lengths[i]))),
        Read::Reachable => Arc::new(BooleanArray::from(rows.iter().map(|r| r.reachable).collect::<Vec<_>>())),
        Read::Overloaded => Arc::new(BooleanArray::from(rows.iter().map(|r| r.overloaded).collect::<Vec<_>>())),
        Read::Float64(get) => Arc::new(rows.iter().map(get).collect::<Float64Array>()),
        Read::Boolean(get) => Arc::new(rows.iter().map(get).collect::<BooleanArray>()),
    }
}

#[cfg(test)]
mod tests {
    use stewart_vib::Value;

    use super::*;
    use crate::format::tests::{encode_all, many_rows};

    #[test]
    fn parquet_reads_back_cell_for_cell_over_row_groups() {
        use arrow_array::{Array, cast::AsArray, types};
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        let rows = many_rows();
        assert!(rows.iter().any(|r| r.reachable) && rows.iter().any(|r| !r.reachable));
        let cols = Column::all();
        let md = vec![("stewart_vib.test".to_owned(), "yes".to_owned())];
        let bytes = encode_all(|out| open_grouped(out, &cols, md, 16), &rows);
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

    #[test]
    fn every_page_has_the_checksum_parquet_rs_verifies() {
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let rows = many_rows();
        let cols = Column::all();
        let bytes = encode_all(|out| open_grouped(out, &cols, Vec::new(), 16), &rows);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        std::fs::write(&path, &bytes).unwrap();
        let meta = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap().metadata().clone();
        let checked = pages::verify(&std::fs::File::open(&path).unwrap(), &meta).unwrap();
        let chunks: usize = meta.row_groups().iter().map(parquet::file::metadata::RowGroupMetaData::num_columns).sum();
        assert!(checked.pages >= chunks as u64 && checked.bytes > 0, "{checked:?}");
        // parquet-rs's reader (its crc feature) reads the field we add: a flipped bit in a
        // page's bytes fails its check too
        let c = meta.row_group(2).column(cols.iter().position(|c| *c == Column::MARGIN).unwrap());
        let at = usize::try_from(c.data_page_offset() + c.compressed_size() - 1).unwrap();
        let mut bad = bytes.clone();
        bad[at] ^= 0x10;
        let reader = ParquetRecordBatchReaderBuilder::try_new(Bytes::from(bad)).unwrap().build().unwrap();
        let e = reader.map(|b| b.map(|_| ())).collect::<Result<Vec<()>, _>>().unwrap_err();
        assert!(e.to_string().contains("CRC checksum mismatch"), "{e}");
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
