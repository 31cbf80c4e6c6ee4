//! One writer per output format behind [`RowWriter`]: Parquet (arrow-rs, zstd, no
//! dictionary on float columns, footer metadata) and CSV (header row, shortest round-trip
//! floats, empty cells for nulls). Both take the sweep's rows one window at a time.

use std::io::Write;
use std::sync::Arc;

use anyhow::{Context, Result};
use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::schema::types::ColumnPath;
use stewart_vib::{Column, ColumnType, Row, Value};

/// Rows per Parquet row group at most (row groups are also capped in bytes).
const ROW_GROUP_ROWS: usize = 1 << 19;
/// Estimated encoded bytes per Parquet row group at most: bounds the writer's buffer.
const ROW_GROUP_BYTES: usize = 32 << 20;
/// zstd level 1: measured 1.3x the speed of level 3 on sweep output for a few percent of size.
const ZSTD_LEVEL: i32 = 1;

/// A sink for the sweep's rows, in pose-id order.
pub(crate) trait RowWriter: Send {
    /// Append a window of rows.
    fn write_window(&mut self, rows: &[Row]) -> Result<()>;
    /// Flush everything and close the format (footer); the data is complete after this.
    fn finish(self: Box<Self>) -> Result<()>;
}

/// Parquet writer.
pub(crate) struct ParquetRows<W: Write + Send> {
    columns: Vec<Column>,
    schema: SchemaRef,
    writer: ArrowWriter<W>,
}

impl<W: Write + Send> ParquetRows<W> {
    /// A writer of `columns` with the footer key-value `metadata`.
    pub(crate) fn new(out: W, columns: &[Column], metadata: Vec<(String, String)>) -> Result<Self> {
        let schema = Arc::new(arrow_schema(columns));
        let mut props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL)?))
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            .set_max_row_group_bytes(Some(ROW_GROUP_BYTES))
            .set_key_value_metadata(Some(metadata.into_iter().map(|(k, v)| KeyValue::new(k, v)).collect()));
        // no dictionary anywhere: floats and pose ids are (nearly) all distinct, booleans are
        // bit-packed anyway; statistics per column chunk (row group), enough for readers
        // to skip row groups, at a fraction of the cost of per-page statistics (measured)
        props = props.set_dictionary_enabled(false).set_statistics_enabled(EnabledStatistics::Chunk);
        for c in columns {
            props = props.set_column_dictionary_enabled(ColumnPath::from(c.name()), false);
        }
        let writer = ArrowWriter::try_new(out, schema.clone(), Some(props.build()))
            .context("could not start the Parquet file")?;
        Ok(ParquetRows { columns: columns.to_vec(), schema, writer })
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

/// One Arrow array per column of `rows`.
pub(crate) fn record_batch(schema: &SchemaRef, columns: &[Column], rows: &[Row]) -> Result<RecordBatch> {
    let arrays: Vec<ArrayRef> = columns
        .iter()
        .map(|&c| -> ArrayRef {
            match c.column_type() {
                ColumnType::UInt64 => Arc::new(rows.iter().map(|r| as_u64(r.value(c))).collect::<UInt64Array>()),
                ColumnType::Float64 => Arc::new(rows.iter().map(|r| as_f64(r.value(c))).collect::<Float64Array>()),
                ColumnType::Boolean => Arc::new(rows.iter().map(|r| as_bool(r.value(c))).collect::<BooleanArray>()),
            }
        })
        .collect();
    RecordBatch::try_new(schema.clone(), arrays).context("could not build an Arrow record batch")
}

fn as_u64(v: Value) -> Option<u64> {
    match v {
        Value::UInt64(x) => Some(x),
        _ => None,
    }
}

fn as_f64(v: Value) -> Option<f64> {
    match v {
        Value::Float64(x) => x,
        _ => None,
    }
}

fn as_bool(v: Value) -> Option<bool> {
    match v {
        Value::Boolean(x) => x,
        _ => None,
    }
}

impl<W: Write + Send> RowWriter for ParquetRows<W> {
    fn write_window(&mut self, rows: &[Row]) -> Result<()> {
        if rows.is_empty() {
            return Ok(());
        }
        let batch = record_batch(&self.schema, &self.columns, rows)?;
        self.writer.write(&batch).context("could not write Parquet rows")
    }

    fn finish(self: Box<Self>) -> Result<()> {
        let mut out = self.writer.into_inner().context("could not finish the Parquet file")?;
        out.flush().context("could not flush the Parquet file")
    }
}

/// CSV writer.
pub(crate) struct CsvRows<W: Write + Send> {
    columns: Vec<Column>,
    out: W,
    line: String,
}

impl<W: Write + Send> CsvRows<W> {
    /// A writer of `columns`; writes the header row at once.
    pub(crate) fn new(mut out: W, columns: &[Column]) -> Result<Self> {
        let header: Vec<String> = columns.iter().map(Column::name).collect();
        writeln!(out, "{}", header.join(",")).context("could not write the CSV header")?;
        Ok(CsvRows { columns: columns.to_vec(), out, line: String::with_capacity(512) })
    }
}

/// A float as the shortest decimal string that parses back to the same `f64`: plain
/// notation for magnitudes in `[1e-5, 1e16)`, scientific (`1.5e-7`) outside, `inf`/`-inf`.
pub(crate) fn fmt_f64(x: f64, s: &mut String) {
    use std::fmt::Write as _;
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) {
        let _ = write!(s, "{x}");
    } else {
        let _ = write!(s, "{x:e}");
    }
}

impl<W: Write + Send> RowWriter for CsvRows<W> {
    fn write_window(&mut self, rows: &[Row]) -> Result<()> {
        use std::fmt::Write as _;
        for r in rows {
            self.line.clear();
            for (i, &c) in self.columns.iter().enumerate() {
                if i > 0 {
                    self.line.push(',');
                }
                match r.value(c) {
                    Value::UInt64(x) => {
                        let _ = write!(self.line, "{x}");
                    }
                    Value::Float64(Some(x)) => fmt_f64(x, &mut self.line),
                    Value::Boolean(Some(b)) => self.line.push_str(if b { "true" } else { "false" }),
                    Value::Float64(None) | Value::Boolean(None) => {}
                }
            }
            self.line.push('\n');
            self.out.write_all(self.line.as_bytes()).context("could not write CSV rows")?;
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        self.out.flush().context("could not flush the CSV output")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<Row> {
        let e = stewart_vib::Evaluator::new(stewart_vib::Platform::default_platform(), stewart_vib::FrameChoice::Com);
        // home (reachable) and far away (unreachable)
        vec![
            e.evaluate(0, [0.0, 0.0, 0.6, 0.0, 0.0, 0.0]).unwrap(),
            e.evaluate(1, [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]).unwrap(),
        ]
    }

    #[test]
    fn floats_round_trip_and_stay_short() {
        for x in [0.0, -0.0, 1.0, 0.1, 83.12345678901234, 1e-7, 1.5e-300, 6.02e23, 1e16, 9.999e15, -2.5e-5, 1e-5] {
            let mut s = String::new();
            fmt_f64(x, &mut s);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x} -> {s}");
            assert!(s.len() <= 24, "{s}");
        }
        let mut s = String::new();
        fmt_f64(f64::INFINITY, &mut s);
        s.push(',');
        fmt_f64(f64::NEG_INFINITY, &mut s);
        assert_eq!(s, "inf,-inf");
        let mut s = String::new();
        fmt_f64(1e-7, &mut s);
        assert_eq!(s, "1e-7");
    }

    #[test]
    fn csv_nulls_are_empty_cells() {
        let rows = rows();
        assert!(rows[0].reachable && !rows[1].reachable);
        let cols = stewart_vib::DEFAULT_COLUMNS;
        let mut buf = Vec::new();
        let mut w = Box::new(CsvRows::new(&mut buf, &cols).unwrap());
        w.write_window(&rows).unwrap();
        w.finish().unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("pose_id,x_m,y_m,z_m,roll_deg"));
        // unreachable: coordinates, reachable=false, then nine empty analysis cells
        assert_eq!(lines[2], "1,0,0,2,0,0,0,false,,,,,,,,,");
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
