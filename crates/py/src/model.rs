//! `Pose`, `Payload`, `Legs` (with `LegMass`, `LegBody`, `Actuator`), `Joints` (with
//! `Joint`): a pose of the moving platform, and read-only views of a platform's payload,
//! legs and joints.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use stewart_vib::{Actuator, Joint, Joints, LegBody, LegMass, Legs, Load, Payload, Pose};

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

/// Leg stiffness, damping, stroke and bodies (read-only).
#[pyclass(name = "Legs", module = "stewart_vib", frozen)]
pub struct PyLegs(pub(crate) Legs);

#[pymethods]
impl PyLegs {
    /// Constant axial stiffness `kᵢ` of each leg, N/m, shape (6,); None when it depends on
    /// the length (``[legs.actuator]``: ``Platform.leg_stiffness(pose)`` gives it at a pose).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.0.stiffness().map(|k| vec_out(py, k))
    }
    /// Constant viscous damping `δᵢ` of each leg, N s/m, shape (6,); None when given as
    /// ``xi`` (``Platform.leg_damping(pose)`` gives it at a pose).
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
    /// The legs' two bodies (``[legs.mass]``), or None (massless legs).
    #[getter]
    fn mass(&self) -> Option<PyLegMass> {
        self.0.mass().map(|m| PyLegMass(*m))
    }
    /// The cylinder whose fluid columns make ``k(L)`` (``[legs.actuator]``), or None.
    #[getter]
    fn actuator(&self) -> Option<PyActuator> {
        self.0.actuator().map(|a| PyActuator(*a))
    }
    /// The largest axial force each actuator holds, N, either sign, shape (6,)
    /// (``legs.force_max``), or None (no limit).
    #[getter]
    fn force_max<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.0.force_max().map(|f| vec_out(py, f))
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
    /// The legs' part of proportional damping: `ξ = δ/k` (s) when the same for every leg at
    /// every pose (given as ``xi``, or constant ``δᵢ`` and ``kᵢ`` in one ratio), else None.
    /// The joints' friction is not counted: ``Platform.proportional_xi`` is ``D = ξK`` as a
    /// whole.
    #[getter]
    fn proportional_xi(&self) -> Option<f64> {
        self.0.proportional_xi()
    }
    /// Massless legs of constant stiffness (the paper's legs).
    #[getter]
    fn is_ideal(&self) -> bool {
        self.0.is_ideal()
    }
    fn __repr__(&self) -> String {
        format!(
            "Legs(stiffness={}, damping={}, length_min={}, length_max={}, massive={}, fluid={})",
            self.0.stiffness().map_or_else(|| "None (k(L), legs.actuator)".to_owned(), |k| format!("{k:?}")),
            self.0.damping().map_or_else(|| format!("None (xi = {} s)", py_opt(self.0.xi())), |d| format!("{d:?}")),
            py_opt(self.0.length_min()),
            py_opt(self.0.length_max()),
            py_bool(self.0.mass().is_some()),
            py_bool(self.0.actuator().is_some()),
        )
    }
}

fn py_bool(b: bool) -> &'static str {
    if b { "True" } else { "False" }
}

/// The two bodies of every leg (read-only): ``lower`` turns with the leg about the base
/// joint (a cylinder's housing), ``upper`` moves with the platform joint (its rod).
#[pyclass(name = "LegMass", module = "stewart_vib", frozen)]
pub struct PyLegMass(LegMass);

#[pymethods]
impl PyLegMass {
    /// The body on the base side.
    #[getter]
    fn lower(&self) -> PyLegBody {
        PyLegBody(*self.0.lower())
    }
    /// The body on the platform side.
    #[getter]
    fn upper(&self) -> PyLegBody {
        PyLegBody(*self.0.upper())
    }
    /// No mass and no inertia in any body (the same as massless legs).
    #[getter]
    fn is_zero(&self) -> bool {
        self.0.is_zero()
    }
    fn __repr__(&self) -> String {
        format!(
            "LegMass(lower={}, upper={})",
            PyLegBody(*self.0.lower()).__repr__(),
            PyLegBody(*self.0.upper()).__repr__()
        )
    }
}

/// One rigid body of each leg, on the leg's axis (read-only).
#[pyclass(name = "LegBody", module = "stewart_vib", frozen)]
pub struct PyLegBody(LegBody);

#[pymethods]
impl PyLegBody {
    /// kg, shape (6,).
    #[getter]
    fn mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.mass())
    }
    /// Distance of the centre of mass from the body's joint along the leg, m, shape (6,).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.com())
    }
    /// Transverse moment of inertia about the centre of mass, kg m², shape (6,).
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.inertia())
    }
    fn __repr__(&self) -> String {
        format!("LegBody(mass={:?}, com={:?}, inertia={:?})", self.0.mass(), self.0.com(), self.0.inertia())
    }
}

/// A double-acting cylinder whose two fluid columns make each leg's stiffness depend on its
/// length (read-only): `k(L) = β(A₁²/V₁ + A₂²/V₂)` with `V₁ = V₁⁰ + A₁(L − L_min)`,
/// `V₂ = V₂⁰ + A₂(L_max − L)`, in series with `k_s` if given.
#[pyclass(name = "Actuator", module = "stewart_vib", frozen)]
pub struct PyActuator(Actuator);

#[pymethods]
impl PyActuator {
    /// β, Pa.
    #[getter]
    fn bulk_modulus(&self) -> f64 {
        self.0.bulk_modulus()
    }
    /// ``(A₁, A₂)``, m²: piston side (extends the leg), rod side.
    #[getter]
    fn areas(&self) -> (f64, f64) {
        let [a1, a2] = self.0.areas();
        (a1, a2)
    }
    /// ``(V₁⁰, V₂⁰)``, m³: chamber 1 at ``length_min``, chamber 2 at ``length_max``.
    #[getter]
    fn dead_volumes(&self) -> (f64, f64) {
        let [v1, v2] = self.0.dead_volumes();
        (v1, v2)
    }
    /// `k_s`, N/m, or None.
    #[getter]
    fn series_stiffness(&self) -> Option<f64> {
        self.0.series_stiffness()
    }
    fn __repr__(&self) -> String {
        format!(
            "Actuator(bulk_modulus={:?}, areas={:?}, dead_volumes={:?}, series_stiffness={})",
            self.0.bulk_modulus(),
            self.0.areas(),
            self.0.dead_volumes(),
            py_opt(self.0.series_stiffness())
        )
    }
}

/// The constant load a platform carries (``[load]``, read-only): ``gravity`` on every body,
/// ``force`` at ``point``.
#[pyclass(name = "Load", module = "stewart_vib", frozen)]
pub struct PyLoad(pub(crate) Load);

#[pymethods]
impl PyLoad {
    /// Gravity's acceleration, m/s², base frame, shape (3,): on the payload at its centre
    /// of mass and on the legs' bodies at theirs.
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.gravity().as_slice())
    }
    /// The constant force, N, base frame, shape (3,).
    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.force().as_slice())
    }
    /// Where ``force`` acts, m, platform frame, shape (3,); None: the payload's centre of
    /// mass.
    #[getter]
    fn point<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.0.point().map(|p| vec_out(py, p.as_slice()))
    }
    /// No gravity and no force: the unloaded model exactly.
    #[getter]
    fn is_zero(&self) -> bool {
        self.0.is_zero()
    }
    fn __repr__(&self) -> String {
        format!(
            "Load(gravity={:?}, force={:?}, point={})",
            self.0.gravity().as_slice(),
            self.0.force().as_slice(),
            self.0.point().map_or_else(|| "None".to_owned(), |p| format!("{:?}", p.as_slice()))
        )
    }
}

/// The joints of a platform (read-only): universal at the base, spherical at the platform.
#[pyclass(name = "Joints", module = "stewart_vib", frozen)]
pub struct PyJoints(pub(crate) Joints);

#[pymethods]
impl PyJoints {
    /// The universal joints at the base.
    #[getter]
    fn base(&self) -> PyJoint {
        PyJoint(*self.0.base())
    }
    /// The spherical joints at the platform.
    #[getter]
    fn platform(&self) -> PyJoint {
        PyJoint(*self.0.platform())
    }
    /// Both kinds free (no stiffness, no friction): ``K`` and ``D`` are the legs' alone.
    #[getter]
    fn is_free(&self) -> bool {
        self.0.is_free()
    }
    fn __repr__(&self) -> String {
        format!(
            "Joints(base={}, platform={})",
            PyJoint(*self.0.base()).__repr__(),
            PyJoint(*self.0.platform()).__repr__()
        )
    }
}

/// Isotropic stiffness and viscous friction of one kind of joint, per leg (read-only).
#[pyclass(name = "Joint", module = "stewart_vib", frozen)]
pub struct PyJoint(Joint);

#[pymethods]
impl PyJoint {
    /// `k_θ` of each leg's joint, N m/rad, shape (6,).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.stiffness())
    }
    /// `c_θ` of each leg's joint, N m s/rad, shape (6,).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.damping())
    }
    /// No stiffness and no friction (the paper's free joint).
    #[getter]
    fn is_free(&self) -> bool {
        self.0.is_free()
    }
    fn __repr__(&self) -> String {
        format!("Joint(stiffness={:?}, damping={:?})", self.0.stiffness(), self.0.damping())
    }
}
