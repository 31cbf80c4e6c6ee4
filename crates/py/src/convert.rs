//! Arguments from Python (poses, frames, matrices, per-leg values) and results to numpy.
//! Every bad argument raises [`StewartError`] with a message that names the argument and the
//! value, in the core's format `field: reason (got value)`.

use std::panic::{AssertUnwindSafe, catch_unwind};

use numpy::ndarray::Array2;
use numpy::{
    AllowTypeChange, Complex64, IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayLikeDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use stewart_vib::{Complex, Error, Frame, FrameChoice, Mat3, Mat6, Pose, Rot3, Vec3};

use crate::platform::PyPose;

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

/// `StewartError("{field}: {reason} (got {value})")`.
pub(crate) fn invalid(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> PyErr {
    raise(&Error::invalid(field, value, reason))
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

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map_or_else(|_| "object".into(), |n| n.to_string())
}

/// A float array of any shape (C order) from anything numpy can convert. `what` says what the
/// argument must be, for the error.
pub(crate) fn float_array(obj: &Bound<'_, PyAny>, field: &str, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    if let Ok(a) = obj.cast::<PyUntypedArray>()
        && a.dtype().kind() == b'c'
    {
        return Err(invalid(
            field,
            format!("a complex array of shape {}", fmt_shape(a.shape())),
            format!("must be {what}"),
        ));
    }
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> =
        obj.extract().map_err(|e| invalid(field, format!("{} ({e})", type_name(obj)), format!("must be {what}")))?;
    let shape = arr.shape().to_vec();
    let data = arr.as_array().iter().copied().collect();
    Ok((shape, data))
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

/// The six pose entries, in order.
pub(crate) const POSE_NAMES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
const POSE_WHAT: &str = "a Pose or a sequence of 6 numbers x, y, z (m), roll, pitch, yaw (rad)";

/// A pose: a [`PyPose`] or 6 numbers `x, y, z` (m), `roll, pitch, yaw` (rad).
pub(crate) fn pose_arg(obj: &Bound<'_, PyAny>) -> PyResult<Pose> {
    if let Ok(p) = obj.cast::<PyPose>() {
        return Ok(p.get().pose);
    }
    let (shape, v) = float_array(obj, "pose", POSE_WHAT)?;
    if shape != [6] {
        return Err(invalid("pose", format!("shape {}", fmt_shape(&shape)), format!("must be {POSE_WHAT}")));
    }
    check_finite("pose", &shape, &v, Some(&POSE_NAMES))?;
    Pose::try_from_array([v[0], v[1], v[2], v[3], v[4], v[5]]).or_raise()
}

/// Poses as an `(n, 6)` array, rows `x, y, z` (m), `roll, pitch, yaw` (rad).
pub(crate) fn poses_arg(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 6]>> {
    const WHAT: &str = "an (n, 6) float array, rows x, y, z (m), roll, pitch, yaw (rad)";
    let (shape, v) = float_array(obj, "poses", WHAT)?;
    if shape.len() != 2 || shape[1] != 6 {
        return Err(invalid("poses", format!("shape {}", fmt_shape(&shape)), format!("must be {WHAT}")));
    }
    check_finite("poses", &shape, &v, Some(&POSE_NAMES))?;
    Ok(v.chunks_exact(6).map(|r| [r[0], r[1], r[2], r[3], r[4], r[5]]).collect())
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
