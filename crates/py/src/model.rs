//! `Pose`, `Payload`, `Legs`: a pose of the moving platform, and read-only views of a
//! platform's payload and legs.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use stewart_vib::{Legs, Payload, Pose};

use crate::convert::{OrRaise, frame_out, mat3_out, pose_arg_array, py_opt, vec_out};

/// A pose of the moving platform: position `x, y, z` (m) of the platform frame's origin in the
/// base frame and orientation `roll, pitch, yaw` (rad), `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
#[pyclass(name = "Pose", module = "stewart_vib", frozen)]
#[derive(Clone)]
pub struct PyPose {
    pub(crate) pose: Pose,
    pub(crate) array: [f64; 6],
}

impl PyPose {
    pub(crate) fn from_core(pose: Pose) -> Self {
        PyPose { array: pose.to_array_rad(), pose }
    }
}

#[pymethods]
impl PyPose {
    #[new]
    #[pyo3(signature = (x = 0.0, y = 0.0, z = 0.0, roll = 0.0, pitch = 0.0, yaw = 0.0))]
    fn new(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> PyResult<Self> {
        let array = [x, y, z, roll, pitch, yaw];
        Ok(PyPose { pose: Pose::try_from_array_rad(array).or_raise()?, array })
    }

    /// A pose from 6 numbers `x, y, z` (m), `roll, pitch, yaw` (rad), or a `Pose`.
    #[staticmethod]
    fn from_array(a: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(p) = a.cast::<PyPose>() {
            return Ok(p.get().clone());
        }
        let (pose, array) = pose_arg_array(a)?;
        Ok(PyPose { pose, array })
    }

    /// `[x, y, z, roll, pitch, yaw]` (m, rad) as given.
    fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.array)
    }

    #[getter]
    fn x(&self) -> f64 {
        self.array[0]
    }
    #[getter]
    fn y(&self) -> f64 {
        self.array[1]
    }
    #[getter]
    fn z(&self) -> f64 {
        self.array[2]
    }
    #[getter]
    fn roll(&self) -> f64 {
        self.array[3]
    }
    #[getter]
    fn pitch(&self) -> f64 {
        self.array[4]
    }
    #[getter]
    fn yaw(&self) -> f64 {
        self.array[5]
    }

    /// Origin of the platform frame in the base frame, m, shape (3,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.pose.position.as_slice())
    }

    /// `R = Rz(yaw)·Ry(pitch)·Rx(roll)`, shape (3, 3): columns are the platform axes in the
    /// base frame.
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat3_out(py, self.pose.rotation.matrix())
    }

    /// The 4×4 homogeneous matrix `[[R, p], [0, 1]]` (the platform frame in the base frame).
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        frame_out(py, &stewart_vib::Frame::new(self.pose.rotation, self.pose.position))
    }

    fn __repr__(&self) -> String {
        let [x, y, z, r, p, w] = self.array;
        format!("Pose(x={x}, y={y}, z={z}, roll={r}, pitch={p}, yaw={w})")
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyPose>().is_ok_and(|o| o.get().array == self.array)
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for v in self.array {
            v.to_bits().hash(&mut h);
        }
        h.finish()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let cls = slf.get_type().into_any();
        let args = PyTuple::new(slf.py(), slf.get().array)?;
        Ok((cls, args))
    }
}

/// The moving platform with what it carries (read-only).
#[pyclass(name = "Payload", module = "stewart_vib", frozen)]
pub struct PyPayload(pub(crate) Payload);

#[pymethods]
impl PyPayload {
    /// kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.0.mass()
    }
    /// Centre of mass in the platform frame, m, shape (3,).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.com().as_slice())
    }
    /// Inertia about the centre of mass in platform axes, kg m², shape (3, 3).
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat3_out(py, &self.0.inertia())
    }
    /// Principal moments about the centre of mass, ascending, kg m², shape (3,).
    #[getter]
    fn principal_moments<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.principal_moments().as_slice())
    }
    /// Principal axes as columns (platform axes), in the order of `principal_moments`,
    /// right-handed, shape (3, 3).
    #[getter]
    fn principal_axes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat3_out(py, self.0.principal_axes().matrix())
    }
    fn __repr__(&self) -> String {
        format!("Payload(mass={}, com={:?})", self.0.mass(), self.0.com().as_slice())
    }
}

/// Leg stiffness, damping and stroke (read-only).
#[pyclass(name = "Legs", module = "stewart_vib", frozen)]
pub struct PyLegs(pub(crate) Legs);

#[pymethods]
impl PyLegs {
    /// Constant axial stiffness `kᵢ` of each leg, N/m, shape (6,); None when it depends on
    /// the length (``[legs.actuator]``: see ``Platform.matrices``' ``leg_stiffness``).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.0.stiffness().map(|k| vec_out(py, k))
    }
    /// Constant viscous damping `δᵢ` of each leg, N s/m, shape (6,); None when given as ``xi``.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.0.damping().map(|d| vec_out(py, d))
    }
    /// ``ξ`` (s) when the damping is given as ``δᵢ = ξ·kᵢ`` (``legs.xi``), else None.
    #[getter]
    fn xi(&self) -> Option<f64> {
        self.0.xi()
    }
    /// Whether the legs have bodies (``[legs.mass]``).
    #[getter]
    fn massive(&self) -> bool {
        self.0.mass().is_some()
    }
    /// Whether the stiffness comes from a cylinder's fluid columns (``[legs.actuator]``).
    #[getter]
    fn fluid(&self) -> bool {
        self.0.actuator().is_some()
    }
    /// Shortest allowed leg length, m, or None.
    #[getter]
    fn length_min(&self) -> Option<f64> {
        self.0.length_min()
    }
    /// Longest allowed leg length, m, or None.
    #[getter]
    fn length_max(&self) -> Option<f64> {
        self.0.length_max()
    }
    /// `ξ = δ/k` (s) when equal for every leg (proportional damping `D = ξK`), else None.
    #[getter]
    fn proportional_xi(&self) -> Option<f64> {
        self.0.proportional_xi()
    }
    fn __repr__(&self) -> String {
        format!(
            "Legs(stiffness={}, damping={}, length_min={}, length_max={})",
            self.0.stiffness().map_or_else(|| "None (k(L), legs.actuator)".to_owned(), |k| format!("{k:?}")),
            self.0.damping().map_or_else(|| format!("None (xi = {:?} s)", self.0.xi()), |d| format!("{d:?}")),
            py_opt(self.0.length_min()),
            py_opt(self.0.length_max())
        )
    }
}
