//! `Summary`: the sweep's summary (the core's, the one the CLI prints), built from a sweep's
//! columns, merged over shards (e.g. the tasks of a Dask map), printed or as a dict.

use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use stewart_vib::{DampingBasis, DesignedDamping, Extreme, Summary};

use crate::convert::{invalid, vec_out};
use crate::platform::PyPlatform;

/// A pose named in a summary, as pickled: `(value, pose_id, coordinates)`.
type ExtremeState = Option<(f64, u64, [f64; 6])>;

/// The legs' part of the pickled state: [`DampingBasis`]'s fields.
type BasisState = (Option<[f64; 6]>, Option<[f64; 6]>, Option<f64>, Option<f64>);

/// The loaded platform's part of the pickled state: loaded, unstable, first unstable pose,
/// overloaded, the largest leg force.
type LoadState = (bool, u64, Option<(u64, [f64; 6])>, u64, ExtremeState);

/// The pickled state: counts, first singular pose, the three extremes (margin, ξ required,
/// design factor), the legs' damping basis, the load's counts.
type State =
    ((u64, u64, u64, u64), Option<(u64, [f64; 6])>, (ExtremeState, ExtremeState, ExtremeState), BasisState, LoadState);

/// The summary of a sweep (or of its shards, merged): counts of reachable, over-damped and
/// singular poses, the pose of smallest margin, the pose that needs the most damping and
/// the leg damping that over-damps every reachable pose, and with the ``design`` column the
/// largest ``damping_scale_req`` and the legs' damping it makes, exactly as
/// ``stewart-sweep`` prints it (``str(summary)``) and as ``stewart-sweep summary --json``
/// (``to_dict()``). Made by ``Result.summary()``; ``merge`` adds the summary of the rows
/// that follow.
#[pyclass(name = "Summary", module = "stewart_vib", frozen)]
pub struct PySummary {
    summary: Summary,
    basis: DampingBasis,
}

fn extreme_state(e: Option<Extreme>) -> ExtremeState {
    e.map(|e| (e.value, e.pose_id, e.coordinates_deg))
}

fn extreme_from(e: ExtremeState) -> Option<Extreme> {
    e.map(|(value, id, c)| Extreme::new(value, id, c))
}

/// `(n,)` → slice, checking the length against the pose ids'.
fn column<'a, T: numpy::Element>(a: &'a PyReadonlyArray1<'_, T>, name: &str, n: usize) -> PyResult<&'a [T]> {
    let s = a.as_slice().map_err(|_| invalid(name, "a strided array", "must be a contiguous array"))?;
    if s.len() != n {
        return Err(invalid(name, s.len(), format!("must have one value per pose ({n} pose ids)")));
    }
    Ok(s)
}

#[pymethods]
impl PySummary {
    /// The summary of a sweep's columns (``Result.summary()`` calls this): pose ids,
    /// coordinates ``(n, 6)`` (m, deg), ``reachable``, and ``singular``, ``overdamped``,
    /// ``margin``, ``xi_req_s`` and (optionally) ``damping_scale_req`` with nulls filled
    /// (False, NaN); rows in pose-id order.
    #[staticmethod]
    #[pyo3(signature = (
        platform, pose_id, coordinates, reachable, singular, overdamped, margin, xi_req_s, damping_scale_req = None,
        stable = None, overloaded = None, leg_forces = None
    ))]
    // pyo3 extracts the arrays as owned read-only borrows
    #[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)]
    fn _from_columns(
        platform: &Bound<'_, PyPlatform>,
        pose_id: PyReadonlyArray1<'_, u64>,
        coordinates: PyReadonlyArray2<'_, f64>,
        reachable: PyReadonlyArray1<'_, bool>,
        singular: PyReadonlyArray1<'_, bool>,
        overdamped: PyReadonlyArray1<'_, bool>,
        margin: PyReadonlyArray1<'_, f64>,
        xi_req_s: PyReadonlyArray1<'_, f64>,
        damping_scale_req: Option<PyReadonlyArray1<'_, f64>>,
        stable: Option<PyReadonlyArray1<'_, bool>>,
        overloaded: Option<PyReadonlyArray1<'_, bool>>,
        leg_forces: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Self> {
        let ids = pose_id.as_slice().map_err(|_| invalid("pose_id", "a strided array", "must be contiguous"))?;
        let n = ids.len();
        let coords = coordinates.as_array();
        if coords.shape() != [n, 6] {
            return Err(invalid("coordinates", format!("{:?}", coords.shape()), format!("must have shape ({n}, 6)")));
        }
        let reachable = column(&reachable, "reachable", n)?;
        let singular = column(&singular, "singular", n)?;
        let overdamped = column(&overdamped, "overdamped", n)?;
        let margin = column(&margin, "margin", n)?;
        let xi_req = column(&xi_req_s, "xi_req_s", n)?;
        let scale = damping_scale_req.as_ref().map(|a| column(a, "damping_scale_req", n)).transpose()?;
        let stable = stable.as_ref().map(|a| column(a, "stable", n)).transpose()?;
        let overloaded = overloaded.as_ref().map(|a| column(a, "overloaded", n)).transpose()?;
        let forces = leg_forces.as_ref().map(PyReadonlyArray2::as_array);
        if let Some(f) = &forces
            && f.shape() != [n, 6]
        {
            return Err(invalid("leg_forces", format!("{:?}", f.shape()), format!("must have shape ({n}, 6)")));
        }
        let loaded = stable.is_some() || overloaded.is_some();
        let some = |x: f64| (!x.is_nan()).then_some(x);
        let mut summary = Summary::default();
        for i in 0..n {
            let c = std::array::from_fn(|j| coords[[i, j]]);
            if let Some(x) = scale.and_then(|s| some(s[i]))
                && reachable[i]
            {
                summary.add_damping_scale(ids[i], c, x);
            }
            if loaded {
                let f = forces.as_ref().and_then(|f| {
                    let row: [f64; 6] = std::array::from_fn(|j| f[[i, j]]);
                    row.iter().all(|v| !v.is_nan()).then_some(row)
                });
                summary.add_load(ids[i], c, reachable[i], overloaded.is_some_and(|o| o[i]), f);
            }
            summary.add_cells(
                ids[i],
                c,
                reachable[i],
                Some(singular[i]),
                Some(overdamped[i]),
                some(margin[i]),
                some(xi_req[i]),
                stable.map(|s| s[i]),
            );
        }
        Ok(PySummary { summary, basis: DampingBasis::of(&platform.get().inner) })
    }

    /// The summary of this summary's rows followed by ``later``'s (the next shards, in
    /// pose-id order): the same as one summary of all the rows. Both must be of one platform's
    /// legs.
    fn merge(&self, later: &Bound<'_, PySummary>) -> PyResult<Self> {
        let later = later.get();
        if later.basis != self.basis {
            return Err(invalid(
                "later",
                format!("a summary of legs {:?}", later.basis),
                format!("must be of the same legs as this one ({:?})", self.basis),
            ));
        }
        let mut summary = self.summary.clone();
        summary.merge(&later.summary);
        Ok(PySummary { summary, ..*self })
    }

    /// Poses summarised.
    #[getter]
    fn poses(&self) -> u64 {
        self.summary.poses
    }
    /// Reachable poses.
    #[getter]
    fn reachable(&self) -> u64 {
        self.summary.reachable
    }
    /// Reachable and over-damped poses.
    #[getter]
    fn overdamped(&self) -> u64 {
        self.summary.overdamped
    }
    /// Reachable singular poses.
    #[getter]
    fn singular(&self) -> u64 {
        self.summary.singular
    }
    /// The largest ``ξ = δ/k`` required over the reachable non-singular poses (s), or None.
    #[getter]
    fn xi_req_s(&self) -> Option<f64> {
        self.summary.max_xi_req.map(|x| x.value)
    }
    /// The smallest margin over the reachable poses, or None (no proportional damping).
    #[getter]
    fn min_margin(&self) -> Option<f64> {
        self.summary.min_margin.map(|x| x.value)
    }
    /// ``δ = ξ·k`` per leg (N s/m) for the largest ``ξ`` required, shape (6,); None when
    /// nothing is required or the legs' stiffness is not constant (``[legs.actuator]``).
    #[getter]
    fn leg_damping_n_s_per_m<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray1<f64>>> {
        self.summary.leg_damping(&self.basis).map(|d| vec_out(py, &d))
    }

    /// Reachable poses a load makes statically unstable (0 without a load).
    #[getter]
    fn unstable(&self) -> u64 {
        self.summary.unstable
    }
    /// Poses inside the stroke whose load needs more than ``legs.force_max`` (not reachable).
    #[getter]
    fn overloaded(&self) -> u64 {
        self.summary.overloaded
    }
    /// The leg force of largest magnitude over the reachable poses (N, compression positive),
    /// or None (no load columns).
    #[getter]
    fn max_leg_force_n(&self) -> Option<f64> {
        self.summary.max_leg_force.map(|x| x.value)
    }

    /// The largest ``damping_scale_req`` over the reachable non-singular poses (the least
    /// factor on every leg's damping that over-damps them all), or None (no ``design``
    /// column).
    #[getter]
    fn damping_scale_req(&self) -> Option<f64> {
        self.summary.max_damping_scale.map(|x| x.value)
    }
    /// The damping design as constant leg dampings: ``damping_scale_req`` times the legs'
    /// ``δᵢ`` (N s/m), shape (6,); None without the ``design`` column or when the legs'
    /// damping is given as ``xi`` (see ``designed_leg_xi_s``).
    #[getter]
    fn designed_leg_damping_n_s_per_m<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray1<f64>>> {
        match self.summary.designed_damping(&self.basis)? {
            DesignedDamping::Delta(d) => Some(vec_out(py, &d)),
            DesignedDamping::Xi(_) => None,
        }
    }
    /// The damping design as ``legs.xi``: ``damping_scale_req`` times the legs' ``ξ`` (s),
    /// when their damping is given so; else None.
    #[getter]
    fn designed_leg_xi_s(&self) -> Option<f64> {
        match self.summary.designed_damping(&self.basis)? {
            DesignedDamping::Xi(x) => Some(x),
            DesignedDamping::Delta(_) => None,
        }
    }

    /// The summary as ``stewart-sweep summary --json`` prints it (without the keys of the
    /// files: ``grid``, ``frame``, ``platform``, ``files``), numbers unrounded.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self.summary.to_json(&self.basis).to_string();
        py.import("json")?.call_method1("loads", (text,))
    }

    fn __str__(&self) -> String {
        self.summary.report(&self.basis, None)
    }

    fn __repr__(&self) -> String {
        format!(
            "Summary(poses={}, reachable={}, overdamped={}, singular={}, xi_req_s={}, damping_scale_req={})",
            self.summary.poses,
            self.summary.reachable,
            self.summary.overdamped,
            self.summary.singular,
            crate::convert::py_opt(self.xi_req_s()),
            crate::convert::py_opt(self.damping_scale_req())
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PySummary>().is_ok_and(|o| {
            let o = o.get();
            o.summary == self.summary && o.basis == self.basis
        })
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let s = &self.summary;
        let state: State = (
            (s.poses, s.reachable, s.overdamped, s.singular),
            s.first_singular,
            (extreme_state(s.min_margin), extreme_state(s.max_xi_req), extreme_state(s.max_damping_scale)),
            (self.basis.stiffness, self.basis.damping, self.basis.leg_xi, self.basis.xi),
            (s.loaded, s.unstable, s.first_unstable, s.overloaded, extreme_state(s.max_leg_force)),
        );
        let rebuild = py.import("stewart_vib._native")?.getattr("Summary")?.getattr("_from_state")?;
        Ok((rebuild, PyTuple::new(py, [state.into_pyobject(py)?.into_any()])?))
    }

    /// Unpickle.
    #[staticmethod]
    #[allow(clippy::large_types_passed_by_value)] // pyo3 extracts the tuple by value
    fn _from_state(state: State) -> Self {
        let (
            (poses, reachable, overdamped, singular),
            first_singular,
            (min_margin, max_xi_req, max_scale),
            basis,
            (loaded, unstable, first_unstable, overloaded, max_leg_force),
        ) = state;
        let mut summary = Summary::default();
        summary.poses = poses;
        summary.reachable = reachable;
        summary.overdamped = overdamped;
        summary.singular = singular;
        summary.first_singular = first_singular;
        summary.min_margin = extreme_from(min_margin);
        summary.max_xi_req = extreme_from(max_xi_req);
        summary.max_damping_scale = extreme_from(max_scale);
        summary.loaded = loaded;
        summary.unstable = unstable;
        summary.first_unstable = first_unstable;
        summary.overloaded = overloaded;
        summary.max_leg_force = extreme_from(max_leg_force);
        let (stiffness, damping, leg_xi, xi) = basis;
        PySummary { summary, basis: DampingBasis::new(stiffness, damping, leg_xi, xi) }
    }
}
