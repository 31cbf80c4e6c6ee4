//! Read-only result objects: `Modes`, `Overdamping`, `Eigenstiffnesses`, `Analysis`.

use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use stewart_vib::{Analysis, DampedModes, Eigenstiffnesses, FrameChoice, HarmonicModes, Overdamping};

use crate::convert::py_opt;
use crate::convert::{complex_out, frame_out, guarded, mat6_arg, mat6_out, vec_out};
use crate::model::PyPose;
use crate::platform::{PyPlatform, analyze_pose};

/// How a per-pose result was made: what pickling it needs to make it again (the analysis
/// is deterministic, so the rebuilt result has the same bits).
pub(crate) struct Origin {
    pub(crate) platform: Py<PyPlatform>,
    pub(crate) pose: [f64; 6],
    pub(crate) frame: FrameChoice,
    pub(crate) check_stroke: bool,
}

impl Origin {
    fn clone_ref(&self, py: Python<'_>) -> Self {
        Origin { platform: self.platform.clone_ref(py), ..*self }
    }

    /// `(stewart_vib._native._rebuild, (kind, platform, pose, frame, check_stroke))`.
    fn reduce<'py>(&self, py: Python<'py>, kind: &str) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let rebuild = py.import("stewart_vib._native")?.getattr("_rebuild")?;
        let frame = match self.frame {
            FrameChoice::Custom(f) => frame_out(py, &f).into_any(),
            named => named.name().into_pyobject(py)?.into_any(),
        };
        let pose = PyTuple::new(py, self.pose)?;
        let args = (kind, self.platform.clone_ref(py), pose, frame, self.check_stroke).into_pyobject(py)?;
        Ok((rebuild, args))
    }
}

/// Unpickle a `Modes`, `Overdamping` or `Analysis` by analysing the pose again.
#[pyfunction]
pub(crate) fn _rebuild<'py>(
    kind: &str,
    platform: &Bound<'py, PyPlatform>,
    pose: &Bound<'py, PyAny>,
    frame: &Bound<'py, PyAny>,
    check_stroke: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let py = platform.py();
    let (a, origin) = analyze_pose(platform, pose, Some(frame), check_stroke)?;
    Ok(match kind {
        "modes" => PyModes::from_analysis(&a, origin).into_pyobject(py)?.into_any(),
        "overdamping" => PyOverdamping::from_analysis(&a, origin)?.into_pyobject(py)?.into_any(),
        _ => PyAnalysis(a, origin).into_pyobject(py)?.into_any(),
    })
}

fn py_bool(b: bool) -> &'static str {
    if b { "True" } else { "False" }
}

/// Harmonic screws (`K s = μ² N s`) and the 12 damped eigen-solutions
/// (`(λ²N + λD + K) z = 0`) at one pose. Screws are `(ω; v)` columns in the frame asked for.
#[pyclass(name = "Modes", module = "stewart_vib", frozen)]
pub struct PyModes {
    harmonic: HarmonicModes,
    damped: DampedModes,
    origin: Origin,
}

impl PyModes {
    pub(crate) fn from_analysis(a: &Analysis, origin: Origin) -> Self {
        PyModes { harmonic: a.modes.clone(), damped: a.damped.clone(), origin }
    }
}

#[pymethods]
impl PyModes {
    /// Undamped natural frequencies `μᵢ`, ascending, rad/s, shape (6,).
    #[getter]
    fn frequencies_rad_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.harmonic.frequencies_rad_s)
    }
    /// `μᵢ / 2π`, ascending, Hz, shape (6,).
    #[getter]
    fn frequencies_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.harmonic.frequencies_hz())
    }
    /// Harmonic screws as columns `(ω; v)`, shape (6, 6), in the order of the frequencies,
    /// normalised `sᵢᵀ N sᵢ = 1`, largest-|·| component positive.
    #[getter]
    fn harmonic_screws<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_out(py, &self.harmonic.screws)
    }
    /// Pitches `h = ω·v / ω·ω` of the harmonic screws, m/rad (`inf` for a pure translation),
    /// shape (6,).
    #[getter]
    fn pitches<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.harmonic.pitches())
    }
    /// The 12 damped eigenvalues `λ`, sorted by real then imaginary part, 1/s, complex128,
    /// shape (12,).
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        complex_out(py, &self.damped.eigenvalues)
    }
    /// Modal damping ratios by ascending natural frequency, shape (6,).
    #[getter]
    fn damping_ratios<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.damped.damping_ratios)
    }
    /// Least modal damping ratio.
    #[getter]
    fn zeta_min(&self) -> f64 {
        self.damped.zeta_min()
    }
    /// Slowest decay rate `−max Re λ`, 1/s.
    #[getter]
    fn decay_min_per_s(&self) -> f64 {
        self.damped.decay_min_per_s
    }
    /// `ξ` (s) when `D = ξK` and the closed form was used, else None.
    #[getter]
    fn proportional_xi(&self) -> Option<f64> {
        self.damped.proportional_xi
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        self.origin.reduce(py, "modes")
    }
    fn __repr__(&self) -> String {
        format!(
            "Modes(frequencies_hz={:?}, damping_ratios={:?})",
            self.harmonic.frequencies_hz(),
            self.damped.damping_ratios
        )
    }
}

/// The over-damping verdict at one pose (paper §7), and the damping design there.
#[pyclass(name = "Overdamping", module = "stewart_vib", frozen)]
pub struct PyOverdamping(pub(crate) Overdamping, pub(crate) Origin, Option<f64>);

impl PyOverdamping {
    /// The verdict of an analysis, with its damping design ([`Analysis::damping_scale_req`]).
    pub(crate) fn from_analysis(a: &Analysis, origin: Origin) -> PyResult<Self> {
        let scale = guarded("damping_scale_req", || a.damping_scale_req())?;
        Ok(PyOverdamping(a.overdamping, origin, scale))
    }
}

#[pymethods]
impl PyOverdamping {
    /// Least eigenvalue of `ξ²K − 4N` in the frame asked for (proportional damping only, else
    /// None). Its sign is frame-invariant, its size is not, and its units are mixed.
    #[getter]
    fn min_eig(&self) -> Option<f64> {
        self.0.min_eig
    }
    /// `ξ²μ_min² − 4`: dimensionless, frame-invariant, `> 0` iff over-damped (proportional
    /// damping only, else None).
    #[getter]
    fn margin(&self) -> Option<f64> {
        self.0.margin
    }
    /// No eigen-solution oscillates (Duffin's certificate when damping is not proportional).
    #[getter]
    fn overdamped(&self) -> bool {
        self.0.overdamped
    }
    /// `2/μ_min`, s: the least `ξ = δ/k` (equal for every leg) that over-damps this pose;
    /// None at a singular pose (the sweep's column `xi_req_s`).
    #[getter]
    fn xi_req_s(&self) -> Option<f64> {
        self.0.xi_req_s
    }
    /// The least common factor on every leg's damping `δᵢ` (the joints' friction unchanged)
    /// that over-damps this pose, by Duffin's condition (`ξ_req/ξ` when `D = ξK`); None at a
    /// singular pose or where a leg has no damping (no factor suffices). The sweep's column
    /// ``damping_scale_req`` (group ``design``).
    #[getter]
    fn damping_scale_req(&self) -> Option<f64> {
        self.2
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        self.1.reduce(py, "overdamping")
    }
    fn __repr__(&self) -> String {
        format!(
            "Overdamping(min_eig={}, margin={}, overdamped={}, xi_req_s={}, damping_scale_req={})",
            py_opt(self.0.min_eig),
            py_opt(self.0.margin),
            py_bool(self.0.overdamped),
            py_opt(self.0.xi_req_s),
            py_opt(self.2)
        )
    }
}

/// Patterson–Lipkin eigenstiffnesses of a symmetric 6×6 matrix: `M s = γ Q₀ s`.
#[pyclass(name = "Eigenstiffnesses", module = "stewart_vib", frozen)]
pub struct PyEigenstiffnesses(Eigenstiffnesses);

#[pymethods]
impl PyEigenstiffnesses {
    /// `γᵢ`, sorted by real then imaginary part, complex128, shape (6,).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        complex_out(py, &self.0.values)
    }
    /// Principal screws as unit columns `(ω; v)`, shape (6, 6); None when some γ is complex.
    #[getter]
    fn screws<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.0.screws.as_ref().map(|s| mat6_out(py, s))
    }
    /// Pitches of the principal screws, m/rad, shape (6,); None when some γ is complex.
    #[getter]
    fn pitches<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.0.pitches.as_ref().map(|p| vec_out(py, p))
    }
    /// `M ≻ 0`, by the correct test: every γ real and every `sᵢᵀ M sᵢ > 0` (three positive
    /// and three negative γ is not enough: `−I` has that too).
    #[getter]
    fn positive_definite(&self) -> bool {
        self.0.positive_definite
    }
    fn __repr__(&self) -> String {
        let v: Vec<String> = self.0.values.iter().map(|g| format!("({:?}{:+?}j)", g.re, g.im)).collect();
        format!("Eigenstiffnesses(values=[{}], positive_definite={})", v.join(", "), py_bool(self.0.positive_definite))
    }
}

/// Eigenstiffnesses of a symmetric 6×6 matrix (e.g. `ξ²K − 4N`), acting on screws `(ω; v)`.
#[pyfunction]
pub(crate) fn eigenstiffnesses(matrix: &Bound<'_, PyAny>) -> PyResult<PyEigenstiffnesses> {
    let m = mat6_arg(matrix, "matrix")?;
    Ok(PyEigenstiffnesses(guarded("eigenstiffnesses", || stewart_vib::eigenstiffnesses(&m))?))
}

/// Everything about one pose: legs (lengths, stiffness, damping), `K`, `D`, `N`, screws and
/// `min_eig` in one frame, and the damping design.
#[pyclass(name = "Analysis", module = "stewart_vib", frozen)]
pub struct PyAnalysis(pub(crate) Analysis, pub(crate) Origin);

#[pymethods]
impl PyAnalysis {
    #[getter]
    fn pose(&self) -> PyPose {
        PyPose::from_core(self.0.pose)
    }
    /// The frame of the matrices, screws and `min_eig`: 4×4 homogeneous matrix in the base
    /// frame.
    #[getter]
    fn frame<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        frame_out(py, &self.0.frame)
    }
    /// Leg lengths, m, shape (6,).
    #[getter]
    fn leg_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.0.legs.lengths)
    }
    /// Every leg inside its stroke (False only with `check_stroke=False`).
    #[getter]
    fn reachable(&self) -> bool {
        self.0.reachable
    }
    /// Condition number of `W` (base frame) above the core's threshold.
    #[getter]
    fn singular(&self) -> bool {
        self.0.singular
    }
    /// Condition number of `W` (base frame); `inf` when rank-deficient.
    #[getter]
    fn condition_number(&self) -> f64 {
        self.0.condition_number
    }
    /// Unit leg wrenches (columns `(M; F)`) in the frame, shape (6, 6).
    #[getter]
    fn wrenches<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_out(py, &self.0.wrenches)
    }
    /// `K` in the frame, shape (6, 6).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_out(py, &self.0.stiffness)
    }
    /// `D` in the frame, shape (6, 6).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_out(py, &self.0.damping)
    }
    /// `N` in the frame, shape (6, 6).
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_out(py, &self.0.inertia)
    }
    /// The legs' part of `D`, `Σ δᵢ wᵢwᵢᵀ`, in the frame, shape (6, 6): `damping` less the
    /// joints' friction.
    #[getter]
    fn damping_legs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_out(py, &self.0.damping_legs)
    }
    /// Each leg's axial stiffness `kᵢ` at the pose, N/m, shape (6,).
    #[getter]
    fn leg_stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.0.leg_stiffness)
    }
    /// Each leg's axial damping `δᵢ` at the pose, N s/m, shape (6,).
    #[getter]
    fn leg_damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.0.leg_damping)
    }
    /// The least common factor on every leg's damping (joints unchanged) that over-damps
    /// the pose, or None (``Overdamping.damping_scale_req``).
    #[getter]
    fn damping_scale_req(&self) -> PyResult<Option<f64>> {
        guarded("damping_scale_req", || self.0.damping_scale_req())
    }
    /// With ``[load]``: whether the loaded ``K`` is positive definite (False where the
    /// platform buckles, or where the legs cannot hold the load); None without a load.
    #[getter]
    fn stable(&self) -> Option<bool> {
        self.0.stable
    }
    /// With ``[load]``: each leg's axial force, N, compression positive, shape (6,); None
    /// without a load or where the legs cannot hold it.
    #[getter]
    fn leg_forces<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.0.leg_forces.as_ref().map(|f| vec_out(py, f))
    }
    /// With ``[load]``: the geometric stiffness ``K_g`` the load adds to ``stiffness``, in the
    /// frame, shape (6, 6); None without a load or where the legs cannot hold it.
    #[getter]
    fn geometric_stiffness<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.0.geometric_stiffness.as_ref().map(|m| mat6_out(py, m))
    }
    /// A leg force beyond its ``legs.force_max``: then ``reachable`` is False.
    #[getter]
    fn overloaded(&self) -> bool {
        self.0.overloaded
    }
    #[getter]
    fn modes(&self, py: Python<'_>) -> PyModes {
        PyModes::from_analysis(&self.0, self.1.clone_ref(py))
    }
    #[getter]
    fn overdamping(&self, py: Python<'_>) -> PyResult<PyOverdamping> {
        PyOverdamping::from_analysis(&self.0, self.1.clone_ref(py))
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        self.1.reduce(py, "analysis")
    }
    fn __repr__(&self) -> String {
        format!(
            "Analysis(pose={:?}, reachable={}, singular={}, f_min_hz={}, overdamped={})",
            self.0.pose.to_array_rad(),
            py_bool(self.0.reachable),
            py_bool(self.0.singular),
            self.0.modes.frequencies_hz()[0],
            py_bool(self.0.overdamping.overdamped)
        )
    }
}
