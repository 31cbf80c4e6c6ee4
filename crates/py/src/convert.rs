//! Arguments from Python (poses, frames, matrices, per-leg values, platform dicts) and
//! results to numpy.
//! A bad value raises [`StewartError`] and a wrong type `TypeError`, with a message that
//! names the argument and the value, in the core's format `field: reason (got value)`.

use std::panic::{AssertUnwindSafe, catch_unwind};

use numpy::ndarray::Array2;
use numpy::{
    AllowTypeChange, Complex64, IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayLikeDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use stewart_vib::{AXES, Column, Complex, Error, Frame, FrameChoice, Mat3, Mat6, Pose, Rot3, Vec3};

use crate::model::PyPose;

pyo3::create_exception!(
    stewart_vib,
    StewartError,
    pyo3::exceptions::PyValueError,
    "A bad argument or a failure of the analysis; the message names the argument and the value."
);

/// `StewartError` from the core's error.
pub(crate) fn raise(e: &Error) -> PyErr {
    StewartError::new_err(e.to_string())
}

/// `StewartError("{field}: {reason} (got {value})")`: a wrong value.
pub(crate) fn invalid(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> PyErr {
    raise(&Error::invalid(field, value, reason))
}

/// `TypeError("{field}: {reason} (got {value})")`: an argument of the wrong type (Python's
/// convention: wrong types raise `TypeError`, wrong values `ValueError`).
pub(crate) fn wrong_type(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> PyErr {
    PyTypeError::new_err(Error::invalid(field, value, reason).to_string())
}

/// Results of the core as Python results.
pub(crate) trait OrRaise<T> {
    fn or_raise(self) -> PyResult<T>;
}

impl<T> OrRaise<T> for stewart_vib::Result<T> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(|e| raise(&e))
    }
}

/// Run core code; a panic (a bug, never expected) becomes an error message instead of
/// unwinding into pyo3's `PanicException`.
pub(crate) fn guard<T>(what: &str, f: impl FnOnce() -> stewart_vib::Result<T>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(|e| e.to_string()),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(format!("internal error in {what}: {msg} (a bug: please report it with the input)"))
        }
    }
}

/// [`guard`] for code that runs with the interpreter attached.
pub(crate) fn guarded<T>(what: &str, f: impl FnOnce() -> stewart_vib::Result<T>) -> PyResult<T> {
    guard(what, f).map_err(StewartError::new_err)
}

/// `(2, 3)` in numpy's spelling.
pub(crate) fn fmt_shape(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")),
    }
}

pub(crate) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map_or_else(|_| "object".into(), |n| n.to_string())
}

/// A float array of any shape (C order) from anything numpy can convert. `what` says what the
/// argument must be, for the error. Not numbers (None, a string, complex numbers, objects)
/// raise `TypeError`; a masked array with masked entries raises `StewartError` (a masked
/// entry is a missing value, refused as NaN is, never read from under the mask).
pub(crate) fn float_array(obj: &Bound<'_, PyAny>, field: &str, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    if obj.is_none() || obj.is_instance_of::<PyString>() {
        return Err(wrong_type(field, type_name(obj), format!("must be {what}")));
    }
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if a.dtype().kind() == b'c' {
            return Err(wrong_type(
                field,
                format!("a complex array of shape {}", fmt_shape(a.shape())),
                format!("must be {what}"),
            ));
        }
        check_unmasked(obj, field)?;
    }
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> =
        obj.extract().map_err(|e| wrong_type(field, format!("{} ({e})", type_name(obj)), format!("must be {what}")))?;
    let shape = arr.shape().to_vec();
    let data = arr.as_array().iter().copied().collect();
    Ok((shape, data))
}

/// Refuse a `numpy.ma.MaskedArray` that has masked entries (one without is its data).
fn check_unmasked(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<()> {
    if obj.get_type().name().is_ok_and(|n| n == "ndarray") {
        return Ok(()); // the common case, without importing numpy.ma
    }
    let ma = obj.py().import("numpy.ma")?;
    if !obj.is_instance(&ma.getattr("MaskedArray")?)? {
        return Ok(());
    }
    let masked: usize = ma.call_method1("count_masked", (obj,))?.extract()?;
    if masked == 0 {
        return Ok(());
    }
    let shape = obj.cast::<PyUntypedArray>().map(|a| fmt_shape(a.shape())).unwrap_or_default();
    Err(invalid(
        field,
        format!("a masked array of shape {shape} with {masked} masked entries"),
        "must not have masked (missing) entries: the values under a mask are not read; fill them (numpy.ma.filled) or drop those rows",
    ))
}

/// Error naming the first non-finite entry (`names` labels the last axis, if given).
pub(crate) fn check_finite(field: &str, shape: &[usize], data: &[f64], names: Option<&[&str]>) -> PyResult<()> {
    let Some(k) = data.iter().position(|v| !v.is_finite()) else { return Ok(()) };
    let mut idx = vec![0; shape.len()];
    let mut rem = k;
    for (d, n) in shape.iter().enumerate().rev() {
        idx[d] = rem % n;
        rem /= n;
    }
    let label = match (names, idx.last()) {
        (Some(names), Some(&j)) if j < names.len() => format!(" ({})", names[j]),
        _ => String::new(),
    };
    let at = idx.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ");
    Err(invalid(&format!("{field}[{at}]{label}"), data[k], "must be a finite number"))
}

const POSE_WHAT: &str = "a Pose or a sequence of 6 numbers x, y, z (m), roll, pitch, yaw (rad)";

/// A pose: a [`PyPose`] or 6 numbers `x, y, z` (m), `roll, pitch, yaw` (rad).
pub(crate) fn pose_arg(obj: &Bound<'_, PyAny>) -> PyResult<Pose> {
    pose_arg_array(obj).map(|(p, _)| p)
}

/// [`pose_arg`] and the 6 numbers as given.
pub(crate) fn pose_arg_array(obj: &Bound<'_, PyAny>) -> PyResult<(Pose, [f64; 6])> {
    if let Ok(p) = obj.cast::<PyPose>() {
        return Ok((p.get().pose, p.get().array));
    }
    let (shape, v) = float_array(obj, "pose", POSE_WHAT)?;
    if shape != [6] {
        return Err(invalid("pose", format!("shape {}", fmt_shape(&shape)), format!("must be {POSE_WHAT}")));
    }
    check_finite("pose", &shape, &v, Some(&AXES))?;
    let a = [v[0], v[1], v[2], v[3], v[4], v[5]];
    Ok((Pose::try_from_array_rad(a).or_raise()?, a))
}

/// The map's pose columns `x_m … yaw_deg` (angles in degrees), in the order of [`AXES`] (the
/// API's names, angles in radians).
fn pose_columns() -> [&'static str; 6] {
    std::array::from_fn(|i| Column::coordinate(i).expect("six pose coordinates").name())
}

/// Poses as grid coordinates `x, y, z` (m), `roll, pitch, yaw` (deg), one per row.
///
/// From an `(n, 6)` array (rows `x, y, z` in m, `roll, pitch, yaw` in rad, or in degrees
/// with `degrees`), or from a table read **by column name**: a dict of columns, a pandas or
/// polars DataFrame, a pyarrow Table. A table must have the sweep's columns `x_m … yaw_deg`
/// (angles in degrees, whatever `degrees` says) or `x, y, z, roll, pitch, yaw` (radians, or
/// degrees with `degrees`); other columns are ignored; anything else is refused.
pub(crate) fn poses_arg(obj: &Bound<'_, PyAny>, degrees: bool) -> PyResult<Vec<[f64; 6]>> {
    if let Some(names) = table_column_names(obj)? {
        return poses_from_table(obj, &names, degrees);
    }
    let what = format!(
        "an (n, 6) float array, rows x, y, z (m), roll, pitch, yaw (rad, or deg with degrees=True), or a table with columns {} or {}",
        pose_columns().join(", "),
        AXES.join(", ")
    );
    let what = what.as_str();
    let (shape, v) = float_array(obj, "poses", what)?;
    if shape.len() != 2 || shape[1] != 6 {
        return Err(invalid("poses", format!("shape {}", fmt_shape(&shape)), format!("must be {what}")));
    }
    check_finite("poses", &shape, &v, Some(&AXES))?;
    let angle = |a: f64| if degrees { a } else { a.to_degrees() };
    Ok(v.chunks_exact(6).map(|r| [r[0], r[1], r[2], angle(r[3]), angle(r[4]), angle(r[5])]).collect())
}

/// The column names of a table argument (a dict, or anything with `column_names` (pyarrow)
/// or `columns` (pandas, polars)); `None` for arrays and sequences.
fn table_column_names<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Option<Vec<Bound<'py, PyAny>>>> {
    if obj.cast::<PyUntypedArray>().is_ok() || obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        return Ok(None);
    }
    let names = if let Ok(d) = obj.cast::<PyDict>() {
        d.keys().into_any()
    } else if let Ok(c) = obj.getattr("column_names") {
        c
    } else if let Ok(c) = obj.getattr("columns") {
        c
    } else if obj.hasattr("keys")? && obj.hasattr("__getitem__")? {
        obj.call_method0("keys")?
    } else {
        return Ok(None);
    };
    Ok(Some(names.try_iter()?.collect::<PyResult<Vec<_>>>()?))
}

fn poses_from_table(obj: &Bound<'_, PyAny>, names: &[Bound<'_, PyAny>], degrees: bool) -> PyResult<Vec<[f64; 6]>> {
    let has = |n: &str| names.iter().any(|k| k.extract::<String>().is_ok_and(|k| k == n));
    let (map_names, api_names) = (pose_columns(), AXES);
    let (map_list, api_list) = (map_names.join(", "), api_names.join(", "));
    let map_found = map_names.iter().filter(|n| has(n)).count();
    let api_found = api_names.iter().filter(|n| has(n)).count();
    let got = || {
        let shown: Vec<String> =
            names.iter().map(|k| k.repr().map_or_else(|_| "?".into(), |r| r.to_string())).collect();
        format!("a {} with columns [{}]", type_name(obj), shown.join(", "))
    };
    let (columns, in_degrees) = match (map_found, api_found) {
        (6, 0) => (map_names, true),
        (0, 6) => (api_names, degrees),
        (6, _) | (_, 6) => {
            return Err(invalid(
                "poses",
                got(),
                format!(
                    "must have either the columns {map_list} or {api_list}, not both (which to read would be a guess)"
                ),
            ));
        }
        (m, a) => {
            let closer = if m >= a { map_names } else { api_names };
            let missing: Vec<&str> = closer.iter().copied().filter(|n| !has(n)).collect();
            return Err(invalid(
                "poses",
                got(),
                format!(
                    "a table is read by column name and must have the columns {map_list} (the sweep's: angles in degrees) or {api_list} (angles in radians, or degrees with degrees=True); missing {}",
                    missing.join(", ")
                ),
            ));
        }
    };
    let mut data: Vec<Vec<f64>> = Vec::with_capacity(6);
    for name in columns {
        let field = format!("poses[{name:?}]");
        let mut col = obj.get_item(name)?;
        if col.cast::<PyUntypedArray>().is_err()
            && let Ok(to_numpy) = col.getattr("to_numpy")
        {
            col = to_numpy.call0()?;
        }
        let (shape, v) = float_array(&col, &field, "a column of numbers")?;
        if shape.len() != 1 {
            return Err(invalid(&field, format!("shape {}", fmt_shape(&shape)), "must be a 1-d column"));
        }
        if let Some(first) = data.first()
            && first.len() != v.len()
        {
            return Err(invalid(
                &field,
                format!("{} rows", v.len()),
                format!("must have as many rows as {:?} ({})", columns[0], first.len()),
            ));
        }
        check_finite(&field, &shape, &v, None)?;
        data.push(v);
    }
    let angle = |a: f64| if in_degrees { a } else { a.to_degrees() };
    Ok((0..data[0].len())
        .map(|i| [data[0][i], data[1][i], data[2][i], angle(data[3][i]), angle(data[4][i]), angle(data[5][i])])
        .collect())
}

const FRAME_WHAT: &str = "\"base\", \"platform\", \"com\" or a 4×4 homogeneous matrix [[R, o], [0, 1]] (the frame's axes R and origin o in the base frame)";

/// A frame: a name or a 4×4 homogeneous matrix. `None` gives `default`.
pub(crate) fn frame_arg(obj: Option<&Bound<'_, PyAny>>, default: FrameChoice) -> PyResult<FrameChoice> {
    let Some(obj) = obj else { return Ok(default) };
    if let Ok(s) = obj.extract::<String>() {
        return s.parse::<FrameChoice>().or_raise();
    }
    let (shape, v) = float_array(obj, "frame", FRAME_WHAT)?;
    if shape != [4, 4] {
        return Err(invalid("frame", format!("shape {}", fmt_shape(&shape)), format!("must be {FRAME_WHAT}")));
    }
    check_finite("frame", &shape, &v, None)?;
    let m = |i: usize, j: usize| v[4 * i + j];
    let last = [m(3, 0), m(3, 1), m(3, 2), m(3, 3)];
    if last[..3].iter().any(|x| x.abs() > 1e-12) || (last[3] - 1.0).abs() > 1e-12 {
        return Err(invalid(
            "frame",
            format!("last row {last:?}"),
            "the last row of a homogeneous matrix must be [0, 0, 0, 1]",
        ));
    }
    let r = Mat3::from_fn(m);
    let dev = (r.transpose() * r - Mat3::identity()).abs().max();
    if dev > 1e-9 {
        return Err(invalid(
            "frame",
            format!("max |RᵀR − I| = {dev:e}"),
            "the upper-left 3×3 block must be a rotation matrix (orthonormal columns)",
        ));
    }
    if r.determinant() < 0.0 {
        return Err(invalid("frame", "det R = -1", "the upper-left 3×3 block must be a proper rotation (det R = +1)"));
    }
    Ok(FrameChoice::Custom(Frame::new(Rot3::from_matrix_unchecked(r), Vec3::new(m(0, 3), m(1, 3), m(2, 3)))))
}

/// A symmetric 6×6 matrix.
pub(crate) fn mat6_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Mat6> {
    const WHAT: &str = "a symmetric 6×6 float array";
    let (shape, v) = float_array(obj, field, WHAT)?;
    if shape != [6, 6] {
        return Err(invalid(field, format!("shape {}", fmt_shape(&shape)), format!("must be {WHAT}")));
    }
    check_finite(field, &shape, &v, None)?;
    let m = Mat6::from_fn(|i, j| v[6 * i + j]);
    let asym = (m - m.transpose()).abs().max();
    if asym > 1e-9 * m.abs().max() {
        return Err(invalid(field, format!("max |M − Mᵀ| = {asym:e}"), "must be symmetric"));
    }
    Ok((m + m.transpose()) * 0.5)
}

/// A float array of exactly `shape`, finite.
pub(crate) fn fixed_array(obj: &Bound<'_, PyAny>, field: &str, shape: &[usize], what: &str) -> PyResult<Vec<f64>> {
    let (s, v) = float_array(obj, field, what)?;
    if s != shape {
        return Err(invalid(field, format!("shape {}", fmt_shape(&s)), format!("must be {what}")));
    }
    check_finite(field, &s, &v, None)?;
    Ok(v)
}

/// One number for every leg, or six.
pub(crate) fn per_leg_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<[f64; 6]> {
    const WHAT: &str = "one number for every leg or a sequence of 6";
    let (s, v) = float_array(obj, field, WHAT)?;
    check_finite(field, &s, &v, None)?;
    match s.as_slice() {
        [] => Ok([v[0]; 6]),
        [6] => Ok([v[0], v[1], v[2], v[3], v[4], v[5]]),
        _ => Err(invalid(field, format!("shape {}", fmt_shape(&s)), format!("must be {WHAT}"))),
    }
}

/// A 6×6 matrix as a numpy array (row `i`, column `j`).
pub(crate) fn mat6_out<'py>(py: Python<'py>, m: &Mat6) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((6, 6), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A 3×3 matrix as a numpy array.
pub(crate) fn mat3_out<'py>(py: Python<'py>, m: &Mat3) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((3, 3), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// The 4×4 homogeneous matrix `[[R, o], [0, 1]]` of a frame.
pub(crate) fn frame_out<'py>(py: Python<'py>, f: &Frame) -> Bound<'py, PyArray2<f64>> {
    let r = f.rotation.matrix();
    Array2::from_shape_fn((4, 4), |(i, j)| match (i, j) {
        (3, 3) => 1.0,
        (3, _) => 0.0,
        (_, 3) => f.origin[i],
        _ => r[(i, j)],
    })
    .into_pyarray(py)
}

/// Points as an `(n, 3)` array.
pub(crate) fn points_out<'py>(py: Python<'py>, p: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((p.len(), 3), |(i, j)| p[i][j]).into_pyarray(py)
}

/// A float vector.
pub(crate) fn vec_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A complex vector (`complex128`).
pub(crate) fn complex_out<'py>(py: Python<'py>, v: &[Complex]) -> Bound<'py, PyArray1<Complex64>> {
    PyArray1::from_iter(py, v.iter().map(|c| Complex64::new(c.re, c.im)))
}

/// The most worker threads a call may ask for.
pub(crate) const MAX_THREADS: i64 = 1024;

/// `threads=`: `None` (one per core) or a whole number in `1..=MAX_THREADS`.
pub(crate) fn threads_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    if obj.is_instance_of::<pyo3::types::PyBool>() || !obj.is_instance_of::<pyo3::types::PyInt>() {
        return Err(wrong_type("threads", type_name(obj), "must be a whole number of threads or None (one per core)"));
    }
    let shown = obj.repr().map_or_else(|_| "?".into(), |r| r.to_string());
    match obj.extract::<i64>() {
        Ok(t) if (1..=MAX_THREADS).contains(&t) => Ok(Some(t as usize)),
        _ => Err(invalid("threads", shown, format!("must be between 1 and {MAX_THREADS} (or None for one per core)"))),
    }
}

/// A string argument (`TypeError` naming the argument otherwise).
pub(crate) fn str_arg(obj: &Bound<'_, PyAny>, field: &str, what: &str) -> PyResult<String> {
    obj.extract::<String>().map_err(|_| wrong_type(field, type_name(obj), format!("must be {what}")))
}

/// A Python value (dicts, lists, tuples, numbers, strings, None, numpy arrays and scalars)
/// as JSON.
pub(crate) fn to_json_value(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() || obj.is_instance_of::<PyFloat>() {
        let x: f64 = obj.extract()?;
        return serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| invalid(path, x, "must be a finite number"));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key: String =
                k.extract().map_err(|_| wrong_type(path, format!("key {}", type_name(&k)), "keys must be strings"))?;
            let sub = if path == "platform dict" { key.clone() } else { format!("{path}.{key}") };
            map.insert(key, to_json_value(&v, &sub)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = obj.try_iter()?.collect::<PyResult<_>>()?;
        return items.iter().enumerate().map(|(i, v)| to_json_value(v, &format!("{path}[{i}]"))).collect();
    }
    // numpy arrays and scalars
    if let Ok(tolist) = obj.getattr("tolist")
        && let Ok(v) = tolist.call0()
    {
        return to_json_value(&v, path);
    }
    Err(wrong_type(path, type_name(obj), "must be a dict, list, number, string or None"))
}

/// `None` or the number, as Python prints them.
pub(crate) fn py_opt(x: Option<f64>) -> String {
    x.map_or_else(|| "None".into(), |v| format!("{v:?}"))
}
