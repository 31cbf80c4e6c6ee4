//! The native half of the Python package `stewart_vib` (imported as `stewart_vib._native`
//! and re-exported by `python/stewart_vib/__init__.py`).
//!
//! A thin layer over the core crate: every function converts its arguments (checking shapes,
//! finiteness and frames, and naming the argument in the error), calls the core, and converts
//! the result to numpy. The sweep and `evaluate` run in parallel (rayon) with the interpreter
//! released. Conventions are the core's: SI units and radians, screws `(ω; v)` and wrenches
//! `(M; F)`, eigen-output sorted ascending. An argument of the wrong type raises `TypeError`;
//! every other error, including a (never expected) panic of the core, is raised as
//! `stewart_vib.StewartError`, a `ValueError`.

mod cli;
mod convert;
mod model;
mod platform;
mod results;
mod summary;
mod table;

use pyo3::prelude::*;

pub use convert::StewartError;

/// Vibration and over-damping analysis of Stewart platforms (native module).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("StewartError", m.py().get_type::<StewartError>())?;
    m.add_class::<platform::PyPlatform>()?;
    m.add_class::<model::PyPose>()?;
    m.add_class::<model::PyPayload>()?;
    m.add_class::<model::PyLegs>()?;
    m.add_class::<model::PyLegMass>()?;
    m.add_class::<model::PyLegBody>()?;
    m.add_class::<model::PyActuator>()?;
    m.add_class::<model::PyJoints>()?;
    m.add_class::<model::PyJoint>()?;
    m.add_class::<model::PyLoad>()?;
    m.add_class::<results::PyModes>()?;
    m.add_class::<results::PyOverdamping>()?;
    m.add_class::<results::PyEigenstiffnesses>()?;
    m.add_class::<results::PyAnalysis>()?;
    m.add_class::<summary::PySummary>()?;
    m.add_function(wrap_pyfunction!(results::eigenstiffnesses, m)?)?;
    m.add_function(wrap_pyfunction!(table::column_info, m)?)?;
    m.add_function(wrap_pyfunction!(results::_rebuild, m)?)?;
    m.add_function(wrap_pyfunction!(table::_column_units, m)?)?;
    m.add_function(wrap_pyfunction!(table::_grid_axes, m)?)?;
    m.add_function(wrap_pyfunction!(cli::_cli_main, m)?)?;
    Ok(())
}
