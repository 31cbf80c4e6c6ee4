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
    Column, ColumnType, DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Group, PIECE_POSES, Platform, Row, Shard,
    Source, Value, WINDOW_POSES, pieces, select_columns,
};

use crate::convert::{OrRaise, StewartError, guard, invalid, type_name, wrong_type};
use crate::platform::PyPlatform;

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

/// `None` → the default columns (the CLI's); otherwise the pose columns (`pose_id`,
/// `x_m … yaw_deg`) and what is asked for: a string in the CLI's syntax (`"legs,modes"`,
/// `"default"`, `"all"`, `"f3_hz,zeta2"`) or a sequence of such strings. In canonical order
/// (the CLI's), without repeats. (The CLI's `--columns` always adds to the default columns:
/// `columns="default,legs"` is its `--columns legs`.)
fn columns_arg(columns: Option<&Bound<'_, PyAny>>, platform: Option<&Platform>) -> PyResult<Vec<Column>> {
    const WHAT: &str = "must be a string (\"default\", \"legs\", \"modes\", \"all\" or column names) or a list of them";
    let Some(c) = columns.filter(|c| !c.is_none()) else {
        // a loaded platform's default columns hold the `load` group
        return Ok(platform.map_or_else(|| DEFAULT_COLUMNS.to_vec(), stewart_vib::default_columns));
    };
    let items: Vec<String> = if let Ok(s) = c.extract::<String>() {
        vec![s]
    } else if c.is_instance_of::<PyList>() || c.is_instance_of::<PyTuple>() {
        c.extract().map_err(|_| wrong_type("columns", "a sequence with a non-string item", WHAT))?
    } else {
        return Err(wrong_type("columns", type_name(c), WHAT));
    };
    let selected = select_columns(&items.join(",")).or_raise()?;
    Ok(Column::all().into_iter().filter(|c| c.group_of() == Group::Pose || selected.contains(c)).collect())
}

/// `None` → the whole grid; `"K/N"` or `(K, N)`, 1-based.
fn shard_arg(shard: Option<&Bound<'_, PyAny>>) -> PyResult<Shard> {
    let Some(s) = shard else { return Ok(Shard::whole()) };
    let spec = if let Ok(s) = s.extract::<String>() {
        s
    } else if let Ok((k, n)) = s.extract::<(i64, i64)>() {
        format!("{k}/{n}")
    } else {
        return Err(wrong_type(
            "shard",
            s.repr().map_or_else(|_| "?".into(), |r| r.to_string()),
            "must be \"K/N\" or (K, N)",
        ));
    };
    spec.parse::<Shard>().or_raise()
}

/// `rows(i..j)`: the rows of result rows `i..j` in order, in pieces, evaluated in parallel
/// in the current pool.
type Rows<'a> = dyn Fn(std::ops::Range<usize>) -> stewart_vib::Result<Vec<Vec<Row>>> + Sync + 'a;

/// `progress=`: reported after every window of poses, with the interpreter attached.
pub(crate) enum Progress<'py> {
    None,
    /// `f(done, total)`.
    Call(Bound<'py, PyAny>),
    /// A `tqdm` bar.
    Bar(Bound<'py, PyAny>),
}

impl<'py> Progress<'py> {
    /// `None`/`False`: none; `True`: a tqdm bar (tqdm must be installed); a callable
    /// `f(done, total)`.
    pub(crate) fn new(obj: Option<&Bound<'py, PyAny>>, total: usize) -> PyResult<Self> {
        let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Progress::None) };
        if let Ok(b) = obj.cast::<pyo3::types::PyBool>() {
            if !b.is_true() {
                return Ok(Progress::None);
            }
            let tqdm = obj.py().import("tqdm.auto").map_err(|_| {
                pyo3::exceptions::PyImportError::new_err(
                    "progress=True needs tqdm (pip install tqdm); or pass a callable progress(done, total)",
                )
            })?;
            let kwargs = PyDict::new(obj.py());
            kwargs.set_item("total", total)?;
            kwargs.set_item("unit", "pose")?;
            return Ok(Progress::Bar(tqdm.getattr("tqdm")?.call((), Some(&kwargs))?));
        }
        if obj.is_callable() {
            return Ok(Progress::Call(obj.clone()));
        }
        Err(wrong_type(
            "progress",
            type_name(obj),
            "must be None, True (a tqdm bar) or a callable progress(done, total)",
        ))
    }

    fn update(&self, done: usize, step: usize, total: usize) -> PyResult<()> {
        match self {
            Progress::None => Ok(()),
            Progress::Call(f) => f.call1((done, total)).map(drop),
            Progress::Bar(bar) => bar.call_method1("update", (step,)).map(drop),
        }
    }

    fn close(&self) -> PyResult<()> {
        match self {
            Progress::Bar(bar) => bar.call_method0("close").map(drop),
            _ => Ok(()),
        }
    }
}

fn run<'py>(
    py: Python<'py>,
    n: usize,
    rows: &Rows<'_>,
    columns: &[Column],
    threads: Option<usize>,
    progress: &Progress<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = run_windows(py, n, rows, columns, threads, progress);
    progress.close()?;
    out
}

fn run_windows<'py>(
    py: Python<'py>,
    n: usize,
    rows: &Rows<'_>,
    columns: &[Column],
    threads: Option<usize>,
    progress: &Progress<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let Some(t) = threads else { return windows(py, n, rows, columns, None, progress) };
    // the pool's threads are joined before this returns (a dropped pool's threads exit in
    // their own time, and `build_scoped` waits for their work only, not for the threads), so
    // that a sweep runs on exactly `t` threads of its own even when another sweep starts
    // right after it (one Dask task after another)
    let handles = std::sync::Mutex::new(Vec::with_capacity(t));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(t)
        // named, so that `top -H` (and a test) can tell the sweep's threads apart
        .thread_name(|i| format!("stewart-vib-{i}"))
        .spawn_handler(|thread| {
            let mut builder = std::thread::Builder::new();
            if let Some(name) = thread.name() {
                builder = builder.name(name.to_owned());
            }
            if let Some(size) = thread.stack_size() {
                builder = builder.stack_size(size);
            }
            let handle = builder.spawn(move || thread.run())?;
            handles.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(handle);
            Ok(())
        })
        .build()
        .map_err(|e| invalid("threads", t, format!("could not start the thread pool: {e}")))?;
    let out = windows(py, n, rows, columns, Some(&pool), progress);
    drop(pool);
    let handles = handles.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
    // a thread's panic was caught in its job and reported there
    py.detach(move || handles.into_iter().for_each(|h| drop(h.join())));
    out
}

/// The sweep's windows in turn, on `pool` (the global pool when `None`).
fn windows<'py>(
    py: Python<'py>,
    n: usize,
    rows: &Rows<'_>,
    columns: &[Column],
    pool: Option<&rayon::ThreadPool>,
    progress: &Progress<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    // the core's windows: each is evaluated with the interpreter released, and between
    // windows Ctrl-C is checked and progress reported; reserve a few windows, not `n`, so
    // that an interrupted sweep of a large grid stays small
    let window = WINDOW_POSES as usize;
    let mut table = Table::new(columns, n.min(8 * window));
    let mut start = 0;
    while start < n {
        let end = (start + window).min(n);
        let table = &mut table;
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
        progress.update(end, end - start, n)?;
        start = end;
    }
    table.into_dict(py)
}

/// The columns as a `stewart_vib.Result` (a dict with the platform and the metadata).
fn result<'py>(
    slf: &Bound<'py, PyPlatform>,
    columns: Bound<'py, PyDict>,
    metadata: Vec<(String, String)>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = slf.py();
    let meta = PyDict::new(py);
    for (k, v) in metadata {
        meta.set_item(k, v)?;
    }
    py.import("stewart_vib._result")?.getattr("Result")?.call1((columns, meta, slf))
}

/// `evaluate(poses)`: grid coordinates `x, y, z` (m), `roll, pitch, yaw` (deg); `pose_id` =
/// row index.
pub(crate) fn evaluate<'py>(
    slf: &Bound<'py, PyPlatform>,
    poses: &[[f64; 6]],
    frame: FrameChoice,
    columns_obj: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = slf.py();
    let platform = &slf.get().inner;
    let columns = columns_arg(columns_obj, Some(platform))?;
    let progress = Progress::new(progress, poses.len())?;
    let evaluator = Evaluator::new(platform.clone(), frame, &columns);
    // in parallel pieces, each pose as `Evaluator::evaluate` would (the same bits), several
    // at a time in SIMD lanes
    let piece = PIECE_POSES as usize;
    let rows = |range: std::ops::Range<usize>| {
        poses[range.clone()]
            .par_chunks(piece)
            .enumerate()
            .map(|(k, coordinates)| {
                let mut out = Vec::with_capacity(coordinates.len());
                let first = (range.start + k * piece) as u64;
                evaluator.evaluate_table_deg(first, coordinates, &mut out).map(|()| out)
            })
            .collect::<stewart_vib::Result<Vec<Vec<Row>>>>()
    };
    let table = run(py, poses.len(), &rows, &columns, threads, &progress)?;
    result(slf, table, stewart_vib::metadata(TOOL, stewart_sweep::VERSION, platform, frame, &columns, Source::Table))
}

/// `sweep(grid, shard)`: the CLI's grid and shard semantics.
#[allow(clippy::too_many_arguments, reason = "the keyword arguments of Platform.sweep")]
pub(crate) fn sweep<'py>(
    slf: &Bound<'py, PyPlatform>,
    grid_spec: &str,
    shard_obj: Option<&Bound<'py, PyAny>>,
    frame: FrameChoice,
    columns_obj: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    max_poses: Option<u64>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = slf.py();
    let platform = &slf.get().inner;
    let Sweep { grid, shard, ids, columns } = Sweep::new(platform, grid_spec, shard_obj, columns_obj)?;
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
    if let Some(m) = max_poses
        && n > m
    {
        return Err(invalid(
            "grid",
            format!("{:?} ({n} poses in this shard)", grid.spec()),
            format!(
                "has more poses than max_poses={m} (a guard against a typo in the grid): raise max_poses, or shard it"
            ),
        ));
    }
    let progress = Progress::new(progress, n as usize)?;
    let evaluator = Evaluator::new(platform.clone(), frame, &columns);
    // the CLI's evaluation (warm-started in aligned pieces), so the rows are the CLI's bit
    // for bit whatever the windows and threads
    let first = ids.start;
    let rows = |range: std::ops::Range<usize>| {
        let pieces: Vec<_> = pieces(first + range.start as u64..first + range.end as u64).collect();
        pieces
            .into_par_iter()
            .map(|piece| {
                let mut out = Vec::new();
                evaluator.evaluate_ids(&grid, piece, &mut out).map(|()| out)
            })
            .collect()
    };
    let table = run(py, n as usize, &rows, &columns, threads, &progress)?;
    let source = Source::Grid { grid: &grid, shard, ids: &ids };
    result(slf, table, stewart_vib::metadata(TOOL, stewart_sweep::VERSION, platform, frame, &columns, source))
}

/// The `tool` of the metadata (the version follows: the command's, the commit it was built
/// from included, as in the CLI's maps).
const TOOL: &str = "stewart_vib (Python)";

/// What `sweep` and `sweep_metadata` take: the grid (unnamed axes at `platform`'s home), the
/// shard and its pose ids, the columns.
struct Sweep {
    grid: Grid,
    shard: Shard,
    ids: std::ops::Range<u64>,
    columns: Vec<Column>,
}

impl Sweep {
    fn new(
        platform: &Platform,
        grid: &str,
        shard: Option<&Bound<'_, PyAny>>,
        columns: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let columns = columns_arg(columns, Some(platform))?;
        let shard = shard_arg(shard)?;
        let grid = Grid::parse(grid, platform.home()).or_raise()?;
        let ids = shard.range(grid.pose_count());
        Ok(Sweep { grid, shard, ids, columns })
    }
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
    let Sweep { grid, shard, ids, columns } = Sweep::new(platform, grid, shard, columns)?;
    Ok(stewart_vib::metadata(
        TOOL,
        stewart_sweep::VERSION,
        platform,
        frame,
        &columns,
        Source::Grid { grid: &grid, shard, ids: &ids },
    ))
}

/// `(name, dtype, nullable)` of each column of a selection (`None` = the default columns),
/// in output order; dtype is `"uint64"`, `"float64"` or `"bool"`.
#[pyfunction]
#[pyo3(signature = (columns = None))]
pub(crate) fn column_info(columns: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(&'static str, &'static str, bool)>> {
    Ok(columns_arg(columns, None)?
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

/// `{name: unit}` of every column: the core's units, with `""` for a dimensionless number, a
/// count or a flag (the core's `"–"`; `Result.to_xarray` writes CF's `"1"` for it).
#[pyfunction]
pub(crate) fn _column_units() -> std::collections::BTreeMap<&'static str, &'static str> {
    Column::all().into_iter().map(|c| (c.name(), if c.unit() == "–" { "" } else { c.unit() })).collect()
}

/// `(axis, column, named, values)` of one grid axis.
type AxisInfo<'py> = (&'static str, &'static str, bool, Bound<'py, PyArray1<f64>>);

/// The axes of a grid (the CLI's syntax; unnamed axes at `platform`'s home) as
/// `(normalised grid, [(axis, column, named, values)])`, values by index as the sweep
/// computes them.
#[pyfunction]
pub(crate) fn _grid_axes<'py>(
    py: Python<'py>,
    grid: &str,
    platform: &Bound<'py, PyPlatform>,
) -> PyResult<(String, Vec<AxisInfo<'py>>)> {
    let g = Grid::parse(grid, platform.get().inner.home()).or_raise()?;
    let axes = g
        .axes()
        .iter()
        .zip(stewart_vib::AXES)
        .enumerate()
        .map(|(i, (a, axis))| {
            let values: Vec<f64> = (0..a.count).map(|k| a.value(k)).collect();
            let column = Column::coordinate(i).expect("six pose coordinates").name();
            (axis, column, a.named, PyArray1::from_vec(py, values))
        })
        .collect();
    Ok((g.to_string(), axes))
}
