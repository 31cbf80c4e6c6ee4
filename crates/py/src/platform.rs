//! `Platform`, `Pose`, `Payload`, `Legs`: the model and the per-pose methods.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use stewart_vib::{FrameChoice, Legs, Mat3, Payload, Platform, PlatformFile, Pose, Symmetric, Vec3};

use crate::convert::{
    OrRaise, fixed_array, frame_arg, frame_out, guarded, invalid, mat3_out, mat6_out, per_leg_arg, points_out,
    pose_arg, pose_arg_array, threads_arg, type_name, vec_out, wrong_type,
};
use crate::results::{Origin, PyAnalysis, PyModes, PyOverdamping};
use crate::table;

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
        PyPose { array: pose.to_array(), pose }
    }
}

#[pymethods]
impl PyPose {
    #[new]
    #[pyo3(signature = (x = 0.0, y = 0.0, z = 0.0, roll = 0.0, pitch = 0.0, yaw = 0.0))]
    fn new(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> PyResult<Self> {
        let array = [x, y, z, roll, pitch, yaw];
        Ok(PyPose { pose: Pose::try_from_array(array).or_raise()?, array })
    }

    /// A pose from 6 numbers `x, y, z` (m), `roll, pitch, yaw` (rad), or a `Pose`.
    #[staticmethod]
    fn from_array(a: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(p) = a.cast::<PyPose>() {
            return Ok(p.get().clone());
        }
        let pose = pose_arg(a)?;
        let v = fixed_array(a, "pose", &[6], "6 numbers")?;
        Ok(PyPose { pose, array: [v[0], v[1], v[2], v[3], v[4], v[5]] })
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
pub struct PyPayload(Payload);

#[pymethods]
impl PyPayload {
    /// kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.0.mass
    }
    /// Centre of mass in the platform frame, m, shape (3,).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.0.com.as_slice())
    }
    /// Inertia about the centre of mass in platform axes, kg m², shape (3, 3).
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat3_out(py, &self.0.inertia)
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
        format!("Payload(mass={}, com={:?})", self.0.mass, self.0.com.as_slice())
    }
}

/// Leg stiffness, damping and stroke (read-only).
#[pyclass(name = "Legs", module = "stewart_vib", frozen)]
pub struct PyLegs(Legs);

#[pymethods]
impl PyLegs {
    /// Axial stiffness `kᵢ` of each leg, N/m, shape (6,).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.0.stiffness)
    }
    /// Viscous damping `δᵢ` of each leg, N s/m, shape (6,).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.0.damping)
    }
    /// Shortest allowed leg length, m, or None.
    #[getter]
    fn length_min(&self) -> Option<f64> {
        self.0.length_min
    }
    /// Longest allowed leg length, m, or None.
    #[getter]
    fn length_max(&self) -> Option<f64> {
        self.0.length_max
    }
    /// `ξ = δ/k` (s) when equal for every leg (proportional damping `D = ξK`), else None.
    #[getter]
    fn proportional_xi(&self) -> Option<f64> {
        self.0.proportional_xi()
    }
    fn __repr__(&self) -> String {
        format!(
            "Legs(stiffness={:?}, damping={:?}, length_min={}, length_max={})",
            self.0.stiffness,
            self.0.damping,
            py_opt(self.0.length_min),
            py_opt(self.0.length_max)
        )
    }
}

/// A Stewart platform: six legs `aᵢ → bᵢ` (spring-dashpots), a rigid payload, a home pose.
///
/// Conventions: SI units and radians; screws (twists) `(ω; v)`, angular part first, `v` the
/// velocity of the point at the frame's origin; wrenches `(M; F)`; 6×6 matrices act on such
/// screws. `pose` arguments are a `Pose` or 6 numbers `x, y, z` (m), `roll, pitch, yaw`
/// (rad). `frame` arguments are `"base"`, `"platform"`, `"com"` (origin at the centre of
/// mass, principal axes) or a 4×4 homogeneous matrix, the frame's pose in the base frame;
/// a matrix `M` in frame F is `Xᵀ M X` with `X = [[R, 0], [[o]×R, R]]`.
#[pyclass(name = "Platform", module = "stewart_vib", frozen)]
pub struct PyPlatform {
    pub(crate) inner: Platform,
}

impl PyPlatform {
    fn legs_and_frame(
        &self,
        pose: &Bound<'_, PyAny>,
        frame: Option<&Bound<'_, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<(Pose, stewart_vib::LegState, stewart_vib::Frame)> {
        let (pose, array) = pose_arg_array(pose)?;
        let frame = frame_arg(frame, FrameChoice::Com)?;
        let legs = self.inner.legs_at(&pose);
        if check_stroke {
            check_reachable(&self.inner, &legs, &array)?;
        }
        Ok((pose, legs, frame.resolve(&pose, &self.inner.payload)))
    }
}

/// The one rule of the per-pose methods: a pose with a leg outside its stroke (where the
/// sweep writes nulls) raises, unless `check_stroke=False`.
fn check_reachable(p: &Platform, legs: &stewart_vib::LegState, pose: &[f64; 6]) -> PyResult<()> {
    let Some(i) = legs.in_stroke.iter().position(|&ok| !ok) else { return Ok(()) };
    let stroke = format!("[{}, {}]", py_opt(p.legs.length_min), py_opt(p.legs.length_max));
    Err(invalid(
        "pose",
        format!("{pose:?}"),
        format!(
            "is unreachable: leg {} is {} m long, outside its stroke {stroke} m (the sweep writes nulls here); pass check_stroke=False for the model's numbers anyway",
            i + 1,
            legs.lengths[i]
        ),
    ))
}

/// The analysis of one pose by the per-pose rule (see [`check_reachable`]), and what
/// pickling its result needs to rebuild it.
pub(crate) fn analyze_pose(
    slf: &Bound<'_, PyPlatform>,
    pose: &Bound<'_, PyAny>,
    frame: Option<&Bound<'_, PyAny>>,
    check_stroke: bool,
) -> PyResult<(stewart_vib::Analysis, Origin)> {
    let (pose, array) = pose_arg_array(pose)?;
    let frame = frame_arg(frame, FrameChoice::Com)?;
    let inner = &slf.get().inner;
    if check_stroke {
        check_reachable(inner, &inner.legs_at(&pose), &array)?;
    }
    let analysis = guarded("analyze", || inner.analyze(&pose, frame))?;
    Ok((analysis, Origin { platform: slf.clone().unbind(), pose: array, frame, check_stroke }))
}

#[pymethods]
impl PyPlatform {
    /// The embedded default platform: symmetric 6-6 (radii 0.5 m and 0.3 m, gaps 20°),
    /// 50 kg, legs k = 2e7 N/m, δ = 8e4 N s/m, stroke 0.55–0.85 m, home (0, 0, 0.6) m.
    #[staticmethod]
    fn default() -> Self {
        PyPlatform { inner: Platform::default() }
    }

    /// Read a platform file (TOML, or JSON if the extension is `.json`).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Ok(PyPlatform { inner: Platform::from_path(path).or_raise()? })
    }

    /// A platform from a dict with the fields of the platform file (`name`, `geometry`,
    /// `payload`, `legs`, `home`); numpy arrays are accepted where the file has lists.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !d.is_instance_of::<PyDict>() {
            return Err(wrong_type("platform dict", type_name(d), "must be a dict with the platform file's fields"));
        }
        let value = to_json_value(d, "platform dict")?;
        let file: PlatformFile = serde_json::from_value(value).map_err(|e| {
            invalid("platform dict", e, "must have the platform file's fields (name, geometry, payload, legs, home)")
        })?;
        Ok(PyPlatform { inner: Platform::from_file(file).or_raise()? })
    }

    /// A platform from its JSON (what `to_json` writes).
    #[staticmethod]
    fn from_json(s: &str) -> PyResult<Self> {
        Ok(PyPlatform { inner: Platform::from_json_str(s).or_raise()? })
    }

    /// The symmetric 6-6 generator: base pair `k` at `120k° ± base_gap/2`, its legs going to
    /// the platform joints at `120k° ± (60° − platform_gap/2)`. Gaps in radians (the default
    /// 0.349… is 20°). The defaults are the default platform's, except the stroke (None: no
    /// limits) and the name.
    #[staticmethod]
    #[pyo3(signature = (
        base_radius = 0.5, platform_radius = 0.3, base_gap = 0.3490658503988659,
        platform_gap = 0.3490658503988659, *, mass = 50.0, com = None, inertia = None,
        stiffness = None, damping = None, length_min = None, length_max = None, home = None,
        name = "symmetric-6-6"
    ))]
    fn symmetric(
        base_radius: f64,
        platform_radius: f64,
        base_gap: f64,
        platform_gap: f64,
        mass: f64,
        com: Option<&Bound<'_, PyAny>>,
        inertia: Option<&Bound<'_, PyAny>>,
        stiffness: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        length_min: Option<f64>,
        length_max: Option<f64>,
        home: Option<&Bound<'_, PyAny>>,
        name: &str,
    ) -> PyResult<Self> {
        for (field, v) in [("base_gap", base_gap), ("platform_gap", platform_gap)] {
            if !(v.is_finite() && (0.0..120f64.to_radians()).contains(&v)) {
                return Err(invalid(field, v, "must be in [0, 2π/3) rad"));
            }
        }
        let (a, b) = Symmetric {
            base_radius,
            platform_radius,
            base_gap_deg: base_gap.to_degrees(),
            platform_gap_deg: platform_gap.to_degrees(),
        }
        .joints()
        .or_raise()?;
        let com = match com {
            Some(c) => Vec3::from_column_slice(&fixed_array(c, "com", &[3], "3 numbers (m, platform frame)")?),
            None => Vec3::new(0.0, 0.0, 0.05),
        };
        let inertia = match inertia {
            Some(i) => {
                let v = fixed_array(i, "inertia", &[3, 3], "a 3×3 array (kg m², about the centre of mass)")?;
                Mat3::from_fn(|r, c| v[3 * r + c])
            }
            None => Mat3::from_diagonal(&Vec3::new(2.0, 2.0, 3.5)),
        };
        let stiffness = stiffness.map_or(Ok([2.0e7; 6]), |s| per_leg_arg(s, "stiffness"))?;
        let damping = damping.map_or(Ok([8.0e4; 6]), |s| per_leg_arg(s, "damping"))?;
        let home = home.map_or(Ok(Pose::from_xyz_rpy(0.0, 0.0, 0.6, 0.0, 0.0, 0.0)), pose_arg)?;
        let payload = Payload::new(mass, com, inertia).or_raise()?;
        let legs = Legs::new(stiffness, damping, length_min, length_max).or_raise()?;
        Ok(PyPlatform { inner: Platform::new(name, a, b, payload, legs, home).or_raise()? })
    }

    /// The normalised platform file as compact JSON (explicit joints, six values per leg).
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The normalised platform file as a dict (`Platform.from_dict` takes it back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.inner.to_json(),))
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    /// Base joints `aᵢ`, base frame, m, shape (6, 3).
    #[getter]
    fn base_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_out(py, &self.inner.base_joints)
    }
    /// Platform joints `bᵢᴾ`, platform frame, m, shape (6, 3).
    #[getter]
    fn platform_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_out(py, &self.inner.platform_joints)
    }
    #[getter]
    fn payload(&self) -> PyPayload {
        PyPayload(self.inner.payload.clone())
    }
    #[getter]
    fn legs(&self) -> PyLegs {
        PyLegs(self.inner.legs.clone())
    }
    /// The home pose (unnamed grid axes stay here).
    #[getter]
    fn home(&self) -> PyPose {
        PyPose::from_core(self.inner.home)
    }

    /// Leg lengths `|bᵢ − aᵢ|` at a pose, m, shape (6,).
    fn leg_lengths<'py>(&self, py: Python<'py>, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let pose = pose_arg(pose)?;
        Ok(vec_out(py, &self.inner.legs_at(&pose).lengths))
    }

    /// Whether every leg is inside its stroke at a pose.
    fn reachable(&self, pose: &Bound<'_, PyAny>) -> PyResult<bool> {
        let pose = pose_arg(pose)?;
        Ok(self.inner.legs_at(&pose).reachable())
    }

    /// `W = [w₁ … w₆]`, shape (6, 6): column `i` is the unit wrench `(aᵢ × uᵢ; uᵢ)` of leg `i`
    /// (moment first) in `frame` (default "com"), `uᵢ = (bᵢ − aᵢ)/|bᵢ − aᵢ|`. Leg rates are
    /// `L̇ = Wᵀ s` for a twist `s = (ω; v)` in the same frame.
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn leg_wrenches<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (_, legs, f) = self.legs_and_frame(pose, frame, check_stroke)?;
        Ok(mat6_out(py, &(f.twist_to_base().transpose() * legs.wrenches)))
    }

    /// Stiffness `K = Σ kᵢ wᵢwᵢᵀ` at a pose in `frame` (default "com"), shape (6, 6), acting on
    /// twists `(ω; v)`.
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn stiffness<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (_, legs, f) = self.legs_and_frame(pose, frame, check_stroke)?;
        Ok(mat6_out(py, &f.matrix_from_base_frame(&self.inner.stiffness_base(&legs))))
    }

    /// Damping `D = Σ δᵢ wᵢwᵢᵀ` at a pose in `frame` (default "com"), shape (6, 6).
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn damping<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (_, legs, f) = self.legs_and_frame(pose, frame, check_stroke)?;
        Ok(mat6_out(py, &f.matrix_from_base_frame(&self.inner.damping_base(&legs))))
    }

    /// Inertia `N = [[I_o, mC], [mCᵀ, m I]]` about the frame's origin at a pose, in `frame`
    /// (default "com"), shape (6, 6); `½ sᵀNs` is the kinetic energy of the twist `s`.
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn inertia<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (pose, _, f) = self.legs_and_frame(pose, frame, check_stroke)?;
        Ok(mat6_out(py, &f.matrix_from_base_frame(&self.inner.payload.inertia_base(&pose))))
    }

    /// The 4×4 homogeneous matrix of a frame at a pose (its axes and origin in the base
    /// frame), e.g. `frame_matrix(pose, "com")`.
    #[pyo3(signature = (pose, frame = None))]
    fn frame_matrix<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (_, _, f) = self.legs_and_frame(pose, frame, false)?;
        Ok(frame_out(py, &f))
    }

    /// Harmonic screws (`K s = μ² N s`) and the 12 damped eigenvalues at a pose. The screws
    /// are in `frame` (default "com"); frequencies and eigenvalues do not depend on it.
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn modes(
        slf: &Bound<'_, Self>,
        pose: &Bound<'_, PyAny>,
        frame: Option<&Bound<'_, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<PyModes> {
        let (a, origin) = analyze_pose(slf, pose, frame, check_stroke)?;
        Ok(PyModes::from_analysis(&a, origin))
    }

    /// The over-damping verdict at a pose; `min_eig` (the least eigenvalue of `ξ²K − 4N`) is
    /// in `frame` (default "com").
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn overdamping(
        slf: &Bound<'_, Self>,
        pose: &Bound<'_, PyAny>,
        frame: Option<&Bound<'_, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<PyOverdamping> {
        let (a, origin) = analyze_pose(slf, pose, frame, check_stroke)?;
        Ok(PyOverdamping(a.overdamping, origin))
    }

    /// Everything about one pose (matrices, screws and `min_eig` in `frame`, default "com").
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn analyze(
        slf: &Bound<'_, Self>,
        pose: &Bound<'_, PyAny>,
        frame: Option<&Bound<'_, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<PyAnalysis> {
        let (a, origin) = analyze_pose(slf, pose, frame, check_stroke)?;
        Ok(PyAnalysis(a, origin))
    }

    /// The sweep's columns for many poses, in parallel with the interpreter released: an
    /// `(n, 6)` array (rows `x, y, z` in m, `roll, pitch, yaw` in rad, or in degrees with
    /// `degrees=True`), or a table read by column name (a dict, pandas or polars DataFrame,
    /// pyarrow Table with columns `x_m … yaw_deg` in degrees, or `x, y, z, roll, pitch, yaw`
    /// in radians, or degrees with `degrees=True`). Returns a `Result` (a dict of numpy
    /// columns named as the CLI's; `pose_id` is the row index; angles in degrees); nullable
    /// columns are `numpy.ma.MaskedArray`, masked where null.
    #[pyo3(signature = (poses, *, frame = None, columns = None, degrees = false, threads = None, progress = None))]
    fn evaluate<'py>(
        slf: &Bound<'py, Self>,
        poses: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        columns: Option<&Bound<'py, PyAny>>,
        degrees: bool,
        threads: Option<&Bound<'py, PyAny>>,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let poses = crate::convert::poses_arg(poses, degrees)?;
        let frame = frame_arg(frame, FrameChoice::Com)?;
        let threads = threads_arg(threads)?;
        table::evaluate(slf, &poses, frame, columns, threads, progress)
    }

    /// A grid sweep (the CLI's grid syntax, e.g. `"x=-0.1:0.1:41,yaw=-10:10:5"`; unnamed axes
    /// stay at home), optionally one shard `"K/N"` of it, in parallel with the interpreter
    /// released. Returns the dict of numpy columns of `evaluate`, rows in pose-id order.
    #[pyo3(signature = (
        grid = None, *, columns = None, shard = None, frame = None, threads = None, max_poses = None,
        progress = None
    ))]
    #[allow(clippy::too_many_arguments, reason = "Python keyword arguments")]
    fn sweep<'py>(
        slf: &Bound<'py, Self>,
        grid: Option<&Bound<'py, PyAny>>,
        columns: Option<&Bound<'py, PyAny>>,
        shard: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        threads: Option<&Bound<'py, PyAny>>,
        max_poses: Option<&Bound<'py, PyAny>>,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let grid = grid_arg(grid)?;
        let frame = frame_arg(frame, FrameChoice::Com)?;
        let threads = threads_arg(threads)?;
        let max_poses = max_poses_arg(max_poses)?;
        table::sweep(slf, &grid, shard, frame, columns, threads, max_poses, progress)
    }

    /// The key-value metadata of `sweep(grid, ...)` with the CLI's `stewart_vib.*` keys
    /// (version, normalised platform JSON, grid, frame, shard, pose ids, columns).
    #[pyo3(signature = (grid = None, *, columns = None, shard = None, frame = None))]
    fn sweep_metadata(
        &self,
        grid: Option<&Bound<'_, PyAny>>,
        columns: Option<&Bound<'_, PyAny>>,
        shard: Option<&Bound<'_, PyAny>>,
        frame: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<std::collections::BTreeMap<String, String>> {
        let grid = grid_arg(grid)?;
        let frame = frame_arg(frame, FrameChoice::Com)?;
        Ok(table::metadata(&self.inner, &grid, shard, frame, columns)?.into_iter().collect())
    }

    fn __repr__(&self) -> String {
        format!("Platform(name={:?})", self.inner.name)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyPlatform>().is_ok_and(|o| o.get().inner == self.inner)
    }

    /// Pickle as the normalised platform file (for multiprocessing, Dask, Ray).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        let from_dict = slf.get_type().getattr("from_dict")?;
        Ok((from_dict, (slf.get().to_dict(slf.py())?,)))
    }
}

/// `max_poses=`: `None` (no limit but the in-memory one) or a whole number ≥ 1.
fn max_poses_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    if obj.is_instance_of::<PyBool>() || !obj.is_instance_of::<PyInt>() {
        return Err(wrong_type("max_poses", type_name(obj), "must be a whole number or None"));
    }
    match obj.extract::<u64>() {
        Ok(m) if m >= 1 => Ok(Some(m)),
        _ => Err(invalid("max_poses", obj.repr().map_or_else(|_| "?".into(), |r| r.to_string()), "must be >= 1")),
    }
}

/// A grid spec in the CLI's syntax (`None`: the home pose alone).
fn grid_arg(grid: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    grid.map_or_else(
        || Ok(String::new()),
        |g| crate::convert::str_arg(g, "grid", "a grid spec such as \"x=-0.1:0.1:41,yaw=-10:10:5\""),
    )
}

/// `None` or the number, as Python prints them.
pub(crate) fn py_opt(x: Option<f64>) -> String {
    x.map_or_else(|| "None".into(), |v| format!("{v:?}"))
}

/// A Python value (dicts, lists, tuples, numbers, strings, None, numpy arrays and scalars)
/// as JSON.
fn to_json_value(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<serde_json::Value> {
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
