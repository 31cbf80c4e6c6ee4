//! `evaluate` and `sweep`: many poses through the core's per-pose kernel (`Evaluator`), in
//! parallel with the interpreter released, into a dict of numpy columns named as the CLI's.
//!
//! Nulls: a nullable column (`Column::nullable`) is a `numpy.ma.MaskedArray`, masked where
//! the value is null (the analysis columns of an unreachable pose; `min_eig`/`margin` under
//! non-proportional damping; `xi_req_s` at a singular pose). The data under the mask is NaN
//! for floats and False for booleans. pandas reads such columns as NaN / missing, polars and
//! pyarrow as nulls. Other columns are plain arrays.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rayon::prelude::*;
use stewart_vib::{
    Column, ColumnType, Evaluator, FrameChoice, Grid, Platform, Row, Shard, Value, parse_columns, warm_pieces,
};

use crate::convert::{StewartError, guard, invalid};

/// Poses evaluated per release of the interpreter: between windows `Ctrl-C` is checked.
const WINDOW: usize = 1 << 15;

/// The largest result one call returns in memory; larger grids go in shards or to the CLI.
const MAX_ROWS: u64 = 50_000_000;

enum Buf {
    UInt64(Vec<u64>),
    /// Values and null mask (`true` = null).
    Float64(Vec<f64>, Vec<bool>),
    Boolean(Vec<bool>, Vec<bool>),
}

struct Table {
    columns: Vec<(Column, Buf)>,
}

impl Table {
    fn new(columns: &[Column], capacity: usize) -> Self {
        let columns = columns
            .iter()
            .map(|&c| {
                let buf = match c.column_type() {
                    ColumnType::UInt64 => Buf::UInt64(Vec::with_capacity(capacity)),
                    ColumnType::Float64 => Buf::Float64(Vec::with_capacity(capacity), Vec::with_capacity(capacity)),
                    ColumnType::Boolean => Buf::Boolean(Vec::with_capacity(capacity), Vec::with_capacity(capacity)),
                };
                (c, buf)
            })
            .collect();
        Table { columns }
    }

    fn push(&mut self, row: &Row) {
        for (c, buf) in &mut self.columns {
            match (buf, row.value(*c)) {
                (Buf::UInt64(v), Value::UInt64(x)) => v.push(x),
                (Buf::Float64(v, m), Value::Float64(x)) => {
                    v.push(x.unwrap_or(f64::NAN));
                    m.push(x.is_none());
                }
                (Buf::Boolean(v, m), Value::Boolean(x)) => {
                    v.push(x.unwrap_or(false));
                    m.push(x.is_none());
                }
                // a value of another type than its column's: impossible by construction of
                // the core's columns; keep the row count right and mark the cell null
                (Buf::UInt64(v), _) => v.push(0),
                (Buf::Float64(v, m), _) => {
                    v.push(f64::NAN);
                    m.push(true);
                }
                (Buf::Boolean(v, m), _) => {
                    v.push(false);
                    m.push(true);
                }
            }
        }
    }

    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let masked = py.import("numpy.ma")?.getattr("MaskedArray")?;
        let out = PyDict::new(py);
        for (c, buf) in self.columns {
            let (data, mask): (Bound<'_, PyAny>, Option<Vec<bool>>) = match buf {
                Buf::UInt64(v) => (PyArray1::from_vec(py, v).into_any(), None),
                Buf::Float64(v, m) => (PyArray1::from_vec(py, v).into_any(), Some(m)),
                Buf::Boolean(v, m) => (PyArray1::from_vec(py, v).into_any(), Some(m)),
            };
            let value = match mask {
                Some(m) if c.nullable() => {
                    let kwargs = PyDict::new(py);
                    kwargs.set_item("mask", PyArray1::from_vec(py, m))?;
                    masked.call((data,), Some(&kwargs))?
                }
                _ => data,
            };
            out.set_item(c.name(), value)?;
        }
        Ok(out)
    }
}

/// `None` → the default columns; a string in the CLI's syntax (`"legs,modes"`, `"all"`,
/// `"f3_hz,zeta2"`) or a sequence of such strings.
fn columns_arg(columns: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Column>> {
    let spec = match columns {
        None => String::new(),
        Some(c) => {
            if let Ok(s) = c.extract::<String>() {
                s
            } else if c.is_instance_of::<PyList>() || c.is_instance_of::<PyTuple>() {
                let items: Vec<String> = c.extract().map_err(|_| {
                    invalid("columns", "a sequence with a non-string item", "must be a string or a sequence of strings")
                })?;
                items.join(",")
            } else {
                return Err(invalid(
                    "columns",
                    c.get_type().name().map_or_else(|_| "object".into(), |n| n.to_string()),
                    "must be a string (\"default\", \"legs\", \"modes\", \"all\" or column names) or a list of them",
                ));
            }
        }
    };
    parse_columns(&spec).map_err(|e| StewartError::new_err(e.to_string()))
}

/// `None` → the whole grid; `"K/N"` or `(K, N)`, 1-based.
fn shard_arg(shard: Option<&Bound<'_, PyAny>>) -> PyResult<Shard> {
    let Some(s) = shard else { return Ok(Shard::whole()) };
    let spec = if let Ok(s) = s.extract::<String>() {
        s
    } else if let Ok((k, n)) = s.extract::<(i64, i64)>() {
        format!("{k}/{n}")
    } else {
        return Err(invalid(
            "shard",
            s.repr().map_or_else(|_| "?".into(), |r| r.to_string()),
            "must be \"K/N\" or (K, N)",
        ));
    };
    spec.parse::<Shard>().map_err(|e| StewartError::new_err(e.to_string()))
}

/// `rows(i..j)`: the rows of result rows `i..j` in order, in pieces, evaluated in parallel
/// in the current pool.
type Rows<'a> = dyn Fn(std::ops::Range<usize>) -> stewart_vib::Result<Vec<Vec<Row>>> + Sync + 'a;

/// Grid ids per parallel task of `sweep`, as the CLI's (the rows do not depend on it).
const PIECE: u64 = 1024;

fn run<'py>(
    py: Python<'py>,
    n: usize,
    rows: &Rows<'_>,
    columns: &[Column],
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let pool = match threads {
        None => None,
        Some(0) => return Err(invalid("threads", 0, "must be >= 1 (or None for all cores)")),
        Some(t) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| invalid("threads", t, format!("could not start the thread pool: {e}")))?,
        ),
    };
    // reserve a few windows, not `n`: an interrupted sweep of a large grid stays small
    let mut table = Table::new(columns, n.min(8 * WINDOW));
    let mut start = 0;
    while start < n {
        let end = (start + WINDOW).min(n);
        let table = &mut table;
        let pool = &pool;
        py.detach(move || {
            guard("the evaluation of poses", || {
                let work = || rows(start..end);
                let window = match pool {
                    Some(p) => p.install(work),
                    None => work(),
                }?;
                for r in window.iter().flatten() {
                    table.push(r);
                }
                Ok(())
            })
        })
        .map_err(StewartError::new_err)?;
        py.check_signals()?;
        start = end;
    }
    table.into_dict(py)
}

/// `evaluate(poses)`: rows `x, y, z` (m), `roll, pitch, yaw` (rad); `pose_id` = row index.
pub(crate) fn evaluate<'py>(
    py: Python<'py>,
    platform: &Platform,
    poses: &[[f64; 6]],
    frame: FrameChoice,
    columns: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let columns = columns_arg(columns)?;
    let evaluator = Evaluator::for_columns(platform.clone(), frame, &columns);
    // in parallel pieces, each pose as `Evaluator::evaluate` would (the same bits), several
    // at a time in SIMD lanes
    let rows = |range: std::ops::Range<usize>| {
        poses[range.clone()]
            .par_chunks(PIECE as usize)
            .enumerate()
            .map(|(k, chunk)| {
                let coordinates: Vec<[f64; 6]> = chunk
                    .iter()
                    .map(|p| [p[0], p[1], p[2], p[3].to_degrees(), p[4].to_degrees(), p[5].to_degrees()])
                    .collect();
                let mut out = Vec::with_capacity(chunk.len());
                let first = (range.start + k * PIECE as usize) as u64;
                evaluator.evaluate_poses(first, &coordinates, &mut out).map(|()| out)
            })
            .collect::<stewart_vib::Result<Vec<Vec<Row>>>>()
    };
    run(py, poses.len(), &rows, &columns, threads)
}

/// `sweep(grid, shard)`: the CLI's grid and shard semantics.
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    platform: &Platform,
    grid: &str,
    shard: Option<&Bound<'py, PyAny>>,
    frame: FrameChoice,
    columns: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let columns = columns_arg(columns)?;
    let shard = shard_arg(shard)?;
    let grid = Grid::parse(grid, &platform.home).map_err(|e| StewartError::new_err(e.to_string()))?;
    let ids = shard.range(grid.len());
    let n = ids.end - ids.start;
    if n > MAX_ROWS {
        return Err(invalid(
            "grid",
            format!("{:?} ({n} poses in this shard)", grid.spec()),
            format!(
                "is too large for one in-memory result (at most {MAX_ROWS} poses): split it with shard=\"K/N\", or write it to Parquet with the stewart-sweep CLI"
            ),
        ));
    }
    let evaluator = Evaluator::for_columns(platform.clone(), frame, &columns);
    // the CLI's evaluation (warm-started in aligned pieces), so the rows are the CLI's bit
    // for bit whatever the windows and threads
    let first = ids.start;
    let rows = |range: std::ops::Range<usize>| {
        let pieces: Vec<_> = warm_pieces(first + range.start as u64..first + range.end as u64, PIECE).collect();
        pieces
            .into_par_iter()
            .map(|piece| {
                let mut out = Vec::new();
                evaluator.evaluate_ids(&grid, piece, &mut out).map(|()| out)
            })
            .collect()
    };
    run(py, n as usize, &rows, &columns, threads)
}

/// The key-value metadata of a sweep, with the CLI's keys (`stewart_vib.*`): what
/// `stewart_vib.sweep_table` puts in the schema, as the CLI does in the Parquet footer.
pub(crate) fn metadata(
    platform: &Platform,
    grid: &str,
    shard: Option<&Bound<'_, PyAny>>,
    frame: FrameChoice,
    columns: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<(String, String)>> {
    let columns = columns_arg(columns)?;
    let shard = shard_arg(shard)?;
    let grid = Grid::parse(grid, &platform.home).map_err(|e| StewartError::new_err(e.to_string()))?;
    let ids = shard.range(grid.len());
    let names: Vec<String> = columns.iter().map(Column::name).collect();
    let version = env!("CARGO_PKG_VERSION");
    Ok([
        ("stewart_vib.version", version.to_owned()),
        ("stewart_vib.tool", format!("stewart_vib (Python) {version}")),
        ("stewart_vib.platform", platform.to_json()),
        ("stewart_vib.grid", grid.to_string()),
        ("stewart_vib.grid_spec", grid.spec().to_owned()),
        ("stewart_vib.grid_poses", grid.len().to_string()),
        ("stewart_vib.frame", frame.name().to_owned()),
        ("stewart_vib.shard", shard.to_string()),
        ("stewart_vib.pose_ids", format!("{}..{}", ids.start, ids.end)),
        ("stewart_vib.columns", names.join(",")),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect())
}

/// `(name, dtype, nullable)` of each column of a selection (`None` = the default columns),
/// in output order; dtype is `"uint64"`, `"float64"` or `"bool"`.
#[pyfunction]
#[pyo3(signature = (columns = None))]
pub(crate) fn column_info(columns: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, &'static str, bool)>> {
    Ok(columns_arg(columns)?
        .into_iter()
        .map(|c| {
            let t = match c.column_type() {
                ColumnType::UInt64 => "uint64",
                ColumnType::Float64 => "float64",
                ColumnType::Boolean => "bool",
            };
            (c.name(), t, c.nullable())
        })
        .collect())
}
