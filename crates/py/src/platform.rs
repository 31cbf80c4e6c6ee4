//! `Platform`: the model, its per-pose methods, `evaluate` and `sweep`.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt};
use stewart_vib::{FrameChoice, GeometryFile, LegState, Matrices, PerLeg, Platform, PlatformFile, Pose, SymmetricFile};

use crate::convert::{
    OrRaise, fixed_array, frame_arg, frame_out, guarded, invalid, mat6_out, per_leg_arg, points_out, pose_arg,
    pose_arg_array, py_opt, threads_arg, to_json_value, type_name, vec_out, wrong_type,
};
use crate::model::{PyJoints, PyLegs, PyLoad, PyPayload, PyPose};
use crate::results::{Origin, PyAnalysis, PyModes, PyOverdamping};
use crate::table;

/// A Stewart platform: six legs `aᵢ → bᵢ` (spring-dashpots, optionally with bodies and a
/// length-dependent stiffness), a rigid payload, joints (free, or stiff and rubbing), a home
/// pose.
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

/// The arguments of a per-pose method: the pose (and its 6 numbers as given) and the frame,
/// converted, with the stroke rule applied (see [`check_reachable`]).
fn per_pose_args(
    p: &Platform,
    pose: &Bound<'_, PyAny>,
    frame: Option<&Bound<'_, PyAny>>,
    check_stroke: bool,
) -> PyResult<(Pose, [f64; 6], FrameChoice)> {
    let (pose, array) = pose_arg_array(pose)?;
    let frame = frame_arg(frame, FrameChoice::Com)?;
    if check_stroke {
        check_reachable(p, &p.legs_at(&pose), &array)?;
    }
    Ok((pose, array, frame))
}

/// The one rule of the per-pose methods: a pose with a leg outside its stroke (where the
/// sweep writes nulls) raises, unless `check_stroke=False`.
fn check_reachable(p: &Platform, legs: &LegState, pose: &[f64; 6]) -> PyResult<()> {
    let Some(i) = legs.in_stroke.iter().position(|&ok| !ok) else { return Ok(()) };
    let stroke = format!("[{}, {}]", py_opt(p.legs().length_min()), py_opt(p.legs().length_max()));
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

/// The analysis of one pose by the per-pose rule, and what pickling its result needs to
/// rebuild it.
pub(crate) fn analyze_pose(
    slf: &Bound<'_, PyPlatform>,
    pose: &Bound<'_, PyAny>,
    frame: Option<&Bound<'_, PyAny>>,
    check_stroke: bool,
) -> PyResult<(stewart_vib::Analysis, Origin)> {
    let inner = &slf.get().inner;
    let (pose, array, frame) = per_pose_args(inner, pose, frame, check_stroke)?;
    let analysis = guarded("analyze", || inner.analyze(&pose, frame))?;
    Ok((analysis, Origin { platform: slf.clone().unbind(), pose: array, frame, check_stroke }))
}

impl PyPlatform {
    /// `K`, `D`, `N`, the leg wrenches and the frame at a pose, by the per-pose rule.
    fn matrices(
        &self,
        pose: &Bound<'_, PyAny>,
        frame: Option<&Bound<'_, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<Matrices> {
        let (pose, _, frame) = per_pose_args(&self.inner, pose, frame, check_stroke)?;
        guarded("matrices", || self.inner.matrices(&pose, frame))
    }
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
    /// `payload`, `legs`, `joints`, `home`); numpy arrays are accepted where the file has
    /// lists.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !d.is_instance_of::<PyDict>() {
            return Err(wrong_type("platform dict", type_name(d), "must be a dict with the platform file's fields"));
        }
        let value = to_json_value(d, "platform dict")?;
        let file: PlatformFile = serde_json::from_value(value).map_err(|e| {
            invalid(
                "platform dict",
                e,
                "must have the platform file's fields (name, geometry, payload, legs, joints, home)",
            )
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
        let mut file = Platform::default_file();
        file.name = Some(name.to_owned());
        file.geometry = GeometryFile {
            symmetric: Some(SymmetricFile {
                base_radius,
                platform_radius,
                base_gap_deg: base_gap.to_degrees(),
                platform_gap_deg: platform_gap.to_degrees(),
            }),
            ..GeometryFile::default()
        };
        file.payload.mass = mass;
        if let Some(c) = com {
            let v = fixed_array(c, "com", &[3], "3 numbers (m, platform frame)")?;
            file.payload.com = [v[0], v[1], v[2]];
        }
        if let Some(i) = inertia {
            let v = fixed_array(i, "inertia", &[3, 3], "a 3×3 array (kg m², about the centre of mass)")?;
            file.payload.inertia = [[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]];
        }
        if let Some(k) = stiffness {
            file.legs.stiffness = Some(PerLeg::Each(per_leg_arg(k, "stiffness")?.to_vec()));
        }
        if let Some(d) = damping {
            file.legs.damping = Some(PerLeg::Each(per_leg_arg(d, "damping")?.to_vec()));
        }
        (file.legs.length_min, file.legs.length_max) = (length_min, length_max);
        let inner = match home {
            None => Platform::from_file(file),
            Some(h) => Platform::from_file_at(file, pose_arg(h)?),
        };
        Ok(PyPlatform { inner: inner.or_raise()? })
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
        self.inner.name()
    }
    /// Base joints `aᵢ`, base frame, m, shape (6, 3).
    #[getter]
    fn base_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_out(py, self.inner.base_joints())
    }
    /// Platform joints `bᵢᴾ`, platform frame, m, shape (6, 3).
    #[getter]
    fn platform_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_out(py, self.inner.platform_joints())
    }
    #[getter]
    fn payload(&self) -> PyPayload {
        PyPayload(self.inner.payload().clone())
    }
    #[getter]
    fn legs(&self) -> PyLegs {
        PyLegs(self.inner.legs().clone())
    }
    /// The joints' stiffness and friction (free joints unless the file has ``[joints]``).
    #[getter]
    fn joints(&self) -> PyJoints {
        PyJoints(*self.inner.joints())
    }
    /// The home pose (unnamed grid axes stay here).
    /// The constant load it carries (``[load]``), or None (unloaded).
    #[getter]
    fn load(&self) -> Option<PyLoad> {
        self.inner.load().map(|l| PyLoad(*l))
    }
    #[getter]
    fn home(&self) -> PyPose {
        PyPose::from_core(*self.inner.home())
    }
    /// `ξ` (s) when the damping is proportional to the stiffness at every pose, `D = ξK`:
    /// the legs' `δᵢ = ξkᵢ` (``Legs.proportional_xi``) and every joint's `c_θ = ξk_θ` (free
    /// joints qualify); else None. The closed forms (``margin``, ``min_eig``) need it.
    #[getter]
    fn proportional_xi(&self) -> Option<f64> {
        self.inner.proportional_xi()
    }
    /// The paper's model: massless legs of constant stiffness, free joints.
    #[getter]
    fn is_ideal(&self) -> bool {
        self.inner.is_ideal()
    }

    /// Leg lengths `|bᵢ − aᵢ|` at a pose, m, shape (6,).
    fn leg_lengths<'py>(&self, py: Python<'py>, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let pose = pose_arg(pose)?;
        Ok(vec_out(py, &self.inner.legs_at(&pose).lengths))
    }

    /// Each leg's axial force at a pose, N, compression positive (the leg pushes the
    /// platform), shape (6,): what the actuators carry to hold the ``[load]``; None without
    /// a load. Raises StewartError where the legs cannot hold it (a singular pose).
    fn leg_forces<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let pose = pose_arg(pose)?;
        let forces = guarded("leg_forces", || self.inner.leg_forces(&pose))?;
        Ok(forces.map(|f| vec_out(py, &f)))
    }

    /// Whether every leg is inside its stroke at a pose.
    fn reachable(&self, pose: &Bound<'_, PyAny>) -> PyResult<bool> {
        let pose = pose_arg(pose)?;
        Ok(self.inner.legs_at(&pose).reachable())
    }

    /// Each leg's axial stiffness `kᵢ` at a pose, N/m, shape (6,): `k(L)` of the cylinder
    /// with ``[legs.actuator]``, else the constant (the sweep's ``k1_n_per_m … k6_n_per_m``).
    #[pyo3(signature = (pose, *, check_stroke = true))]
    fn leg_stiffness<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.matrices(pose, None, check_stroke)?.leg_stiffness))
    }

    /// Each leg's axial damping `δᵢ` at a pose, N s/m, shape (6,): `ξ·kᵢ(L)` with ``legs.xi``,
    /// else the constant.
    #[pyo3(signature = (pose, *, check_stroke = true))]
    fn leg_damping<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.matrices(pose, None, check_stroke)?.leg_damping))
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
        Ok(mat6_out(py, &self.matrices(pose, frame, check_stroke)?.wrenches))
    }

    /// Stiffness `K = Σ kᵢ wᵢwᵢᵀ` (plus the joints' stiffness) at a pose in `frame` (default
    /// "com"), shape (6, 6), acting on twists `(ω; v)`.
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn stiffness<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(mat6_out(py, &self.matrices(pose, frame, check_stroke)?.stiffness))
    }

    /// Damping `D = Σ δᵢ wᵢwᵢᵀ` (plus the joints' friction) at a pose in `frame` (default
    /// "com"), shape (6, 6).
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn damping<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(mat6_out(py, &self.matrices(pose, frame, check_stroke)?.damping))
    }

    /// Inertia `N = [[I_o, mC], [mCᵀ, m I]]` about the frame's origin at a pose (plus the
    /// legs' bodies), in `frame` (default "com"), shape (6, 6); `½ sᵀNs` is the kinetic
    /// energy of the twist `s`.
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn inertia<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(mat6_out(py, &self.matrices(pose, frame, check_stroke)?.inertia))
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
        Ok(frame_out(py, &self.matrices(pose, frame, false)?.frame))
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

    /// The over-damping verdict at a pose, with the damping design `damping_scale_req`;
    /// `min_eig` (the least eigenvalue of `ξ²K − 4N`) is in `frame` (default "com").
    #[pyo3(signature = (pose, frame = None, *, check_stroke = true))]
    fn overdamping(
        slf: &Bound<'_, Self>,
        pose: &Bound<'_, PyAny>,
        frame: Option<&Bound<'_, PyAny>>,
        check_stroke: bool,
    ) -> PyResult<PyOverdamping> {
        let (a, origin) = analyze_pose(slf, pose, frame, check_stroke)?;
        PyOverdamping::from_analysis(&a, origin)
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

    /// The workspace certificate over a box of poses (the CLI's box syntax, e.g.
    /// `"x=-0.1:0.1,y=-0.1:0.1,yaw=-10:10"`, m and degrees; unnamed axes stay at home): a
    /// sound lower bound `mu_lower_rad_s` and an attained value `mu_upper_rad_s` (at
    /// `worst_pose`) of the least `μ_min` over every reachable pose of the box, the bracket
    /// `xi_req_lower_s ≤ ξ_req ≤ xi_req_upper_s` (`None` when infinite), the `verdict`
    /// (`"overdamped"`, `"not_overdamped"`, `"undecided"`, `"singular"`), the damping
    /// `damping_sufficient_n_s_m` proved to over-damp the box, `cells` and `evaluations`:
    /// the fields of `stewart-sweep certify --json`, as a dict. Runs with the interpreter
    /// released. Stops when `(μ_hi − μ_lo)/μ_hi ≤ tol` or after `max_evals` box bounds.
    #[pyo3(signature = (r#box, *, tol = 1e-3, max_evals = 5_000_000))]
    fn certify<'py>(&self, py: Python<'py>, r#box: &str, tol: f64, max_evals: u64) -> PyResult<Bound<'py, PyAny>> {
        let pose_box = stewart_vib::PoseBox::parse(r#box, self.inner.home()).or_raise()?;
        let options = stewart_vib::CertifyOptions::new(tol, max_evals).or_raise()?;
        let platform = &self.inner;
        let cert = py.detach(|| platform.certify(&pose_box, &options)).or_raise()?;
        let text = cert.to_json(platform).to_string();
        py.import("json")?.call_method1("loads", (text,))
    }

    fn __repr__(&self) -> String {
        format!("Platform(name={:?})", self.inner.name())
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
