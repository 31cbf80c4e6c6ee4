//! Helpers: run the binary, read Parquet and CSV back.

use std::collections::HashMap;
use std::fs::File;
use std::path::Path;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::{DataType, SchemaRef};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::file::metadata::ParquetMetaData;

/// The binary under test.
pub(crate) fn bin() -> assert_cmd::Command {
    assert_cmd::Command::new(assert_cmd::cargo::cargo_bin!("stewart-sweep"))
}

/// One cell, typed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Cell {
    U(u64),
    F(Option<f64>),
    B(Option<bool>),
}

impl Cell {
    pub(crate) fn f(self) -> Option<f64> {
        match self {
            Cell::F(x) => x,
            other => panic!("not a float: {other:?}"),
        }
    }
    pub(crate) fn b(self) -> Option<bool> {
        match self {
            Cell::B(x) => x,
            other => panic!("not a bool: {other:?}"),
        }
    }
    /// Bitwise equality (so that NaN or -0.0 differences would show).
    pub(crate) fn same(self, other: Cell) -> bool {
        match (self, other) {
            (Cell::F(Some(a)), Cell::F(Some(b))) => a.to_bits() == b.to_bits(),
            (a, b) => a == b,
        }
    }
}

/// A table read back: column names and rows of cells.
#[derive(Debug)]
pub(crate) struct Table {
    pub(crate) names: Vec<String>,
    pub(crate) rows: Vec<Vec<Cell>>,
}

impl Table {
    pub(crate) fn col(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}"))
    }
    pub(crate) fn get(&self, row: usize, name: &str) -> Cell {
        self.rows[row][self.col(name)]
    }
}

/// A Parquet file: schema, its rows, and the footer metadata.
pub(crate) struct Parquet {
    pub(crate) schema: SchemaRef,
    pub(crate) table: Table,
    pub(crate) meta: ParquetMetaData,
    pub(crate) kv: HashMap<String, String>,
}

pub(crate) fn read_parquet(path: &Path) -> Parquet {
    let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    let meta = builder.metadata().as_ref().clone();
    let schema = builder.schema().clone();
    let kv = meta
        .file_metadata()
        .key_value_metadata()
        .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default();
    let batches: Vec<RecordBatch> = builder.build().unwrap().collect::<Result<_, _>>().unwrap();
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    let mut rows = Vec::new();
    for b in &batches {
        for r in 0..b.num_rows() {
            rows.push(
                (0..b.num_columns())
                    .map(|c| {
                        let a = b.column(c);
                        match a.data_type() {
                            DataType::UInt64 => Cell::U(a.as_primitive::<UInt64Type>().value(r)),
                            DataType::Float64 => {
                                Cell::F(a.is_valid(r).then(|| a.as_primitive::<Float64Type>().value(r)))
                            }
                            DataType::Boolean => Cell::B(a.is_valid(r).then(|| a.as_boolean().value(r))),
                            t => panic!("unexpected type {t}"),
                        }
                    })
                    .collect(),
            );
        }
    }
    Parquet { schema, table: Table { names, rows }, meta, kv }
}

/// A CSV sweep read back, typed like `like` (a Parquet table of the same columns).
pub(crate) fn parse_csv(text: &str, like: &Table) -> Table {
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(str::to_owned).collect();
    assert_eq!(names, like.names);
    let kinds: Vec<Cell> = like.rows[0].clone();
    let rows = lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), names.len(), "{l}");
            cells
                .iter()
                .zip(&kinds)
                .map(|(s, k)| match k {
                    Cell::U(_) => Cell::U(s.parse().unwrap()),
                    Cell::F(_) => Cell::F((!s.is_empty()).then(|| s.parse().unwrap())),
                    Cell::B(_) => Cell::B(match *s {
                        "" => None,
                        "true" => Some(true),
                        "false" => Some(false),
                        other => panic!("bad boolean {other:?}"),
                    }),
                })
                .collect()
        })
        .collect();
    Table { names, rows }
}

/// The files in a folder.
pub(crate) fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// `|a − b| ≤ 1e-12·max(|a|, |b|)`.
pub(crate) fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}
