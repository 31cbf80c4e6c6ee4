//! Parquet: arrow-rs, zstd, no dictionaries, statistics per column chunk (see
//! [`super::stats`]), the column orders every reader trusts (see [`super::footer`]) and
//! the sweep's key-value metadata in the footer. Pieces of rows are laid out as one Arrow
//! array per column; the encoder writes a window's arrays column by column, in parallel,
//! into the open row group and hands finished row groups to the sink.

use std::sync::Arc;

use anyhow::{Context, Result};
use arrow_array::{ArrayRef, BooleanArray, Float64Array, UInt64Array};
use arrow_buffer::NullBuffer;
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::{ArrowColumnChunk, ArrowColumnWriter, ArrowRowGroupWriterFactory, compute_leaves};
use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::ColumnPath;
use rayon::prelude::*;
use stewart_vib::{Column, ColumnType, Read, Row};

use super::footer::FooterPatch;
use super::stats::ChunkStats;
use super::{Format, Out, Writer};
use crate::cli;
use crate::pipeline::{Encode, Sink};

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

/// Arrow arrays of a column selection, for a Parquet file.
pub(crate) struct Parquet {
    columns: Vec<Column>,
}

/// A piece of rows as one Arrow array per column, `rows` long.
pub(crate) struct Arrays {
    rows: usize,
    arrays: Vec<ArrayRef>,
}

/// A finished row group: one chunk per column, in schema order.
pub(crate) type RowGroup = Vec<ArrowColumnChunk>;

impl Format for Parquet {
    type Piece = Arrays;
    type Chunk = RowGroup;
    type Encoder = ParquetEncoder;
    type Sink = ParquetSink;

    fn prepare(&self, rows: &[Row]) -> Arrays {
        Arrays { rows: rows.len(), arrays: self.columns.iter().map(|&c| column_array(c, rows)).collect() }
    }
}

/// arrow-rs computes no statistics: [`ChunkStats`] does, per column chunk, at a fraction
/// of the cost (arrow-rs's per-value statistics took 8 % of the sweep's instructions).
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
    // ArrowWriter adds the Arrow schema to the footer; its halves encode in parallel
    let (file, factory) = ArrowWriter::try_new(out, with_metadata, Some(props))
        .and_then(ArrowWriter::into_serialized_writer)
        .context("could not start the Parquet file")?;
    let encoder = ParquetEncoder { schema, factory, group: None, groups: 0, group_rows };
    Ok(Writer { format: Parquet { columns: columns.to_vec() }, encoder, sink: ParquetSink { file } })
}

/// The open row group of a [`ParquetEncoder`].
struct OpenGroup {
    writers: Vec<ArrowColumnWriter>,
    /// Each column chunk's statistics so far.
    stats: Vec<ChunkStats>,
    rows: usize,
}

/// Encodes Parquet column chunks, every column of a window in parallel.
pub(crate) struct ParquetEncoder {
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
    fn close_group(&mut self) -> Result<Option<RowGroup>> {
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
        Ok(Some(chunks))
    }
}

impl Encode for ParquetEncoder {
    type Piece = Arrays;
    type Chunk = RowGroup;

    fn encode(&mut self, window: Vec<Arrays>) -> Result<Vec<RowGroup>> {
        let mut out = Vec::new();
        let mut runs: Vec<Run> = Vec::new();
        let mut in_runs = 0;
        for p in &window {
            let Arrays { rows, arrays } = p;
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
        for chunk in chunks {
            chunk.append_to_row_group(&mut group).context("could not write Parquet rows")?;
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

/// The Arrow array of column `c` of `rows`, read as the column table says: one typed loop
/// per column (no per-cell dispatch on the column), and no validity buffer when nothing is
/// null (the common case: every pose reachable).
pub(crate) fn column_array(c: Column, rows: &[Row]) -> ArrayRef {
    match c.read() {
        Read::PoseId => Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.pose_id))),
        Read::Coordinate(i) => Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.coordinates_deg[i]))),
        Read::Leg(i) => Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.leg_lengths[i]))),
        Read::Reachable => Arc::new(BooleanArray::new(rows.iter().map(|r| r.reachable).collect(), None)),
        Read::Float64(get) => floats(rows, get),
        Read::Boolean(get) => booleans(rows, get),
    }
}

/// A nullable float column: one call of the reader per cell, and a second pass for the
/// validity buffer only when a cell is null.
fn floats(rows: &[Row], get: fn(&Row) -> Option<f64>) -> ArrayRef {
    let mut nulls = 0usize;
    let values: Vec<f64> = rows
        .iter()
        .map(|r| {
            let v = get(r);
            nulls += usize::from(v.is_none());
            v.unwrap_or(0.0)
        })
        .collect();
    Arc::new(Float64Array::new(values.into(), validity(rows, nulls, |r| get(r).is_some())))
}

/// A nullable boolean column, as [`floats`].
fn booleans(rows: &[Row], get: fn(&Row) -> Option<bool>) -> ArrayRef {
    let mut nulls = 0usize;
    let values = rows
        .iter()
        .map(|r| {
            let v = get(r);
            nulls += usize::from(v.is_none());
            v.unwrap_or(false)
        })
        .collect();
    Arc::new(BooleanArray::new(values, validity(rows, nulls, |r| get(r).is_some())))
}

/// The validity buffer of a column with `nulls` null cells, `None` when there are none.
fn validity(rows: &[Row], nulls: usize, valid: impl Fn(&Row) -> bool) -> Option<NullBuffer> {
    (nulls > 0).then(|| rows.iter().map(valid).collect())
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
    fn schema_follows_the_columns() {
        let s = arrow_schema(&Column::all());
        assert_eq!(s.fields().len(), Column::all().len());
        assert_eq!(s.field(0).data_type(), &DataType::UInt64);
        assert!(!s.field(0).is_nullable());
        assert_eq!(s.field_with_name("reachable").unwrap().data_type(), &DataType::Boolean);
        assert!(s.field_with_name("margin").unwrap().is_nullable());
    }
}
