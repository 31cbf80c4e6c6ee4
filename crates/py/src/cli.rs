//! The `stewart-sweep` command inside the extension module: the wheel's `stewart-sweep`
//! entry point and `python -m stewart_vib` (`python/stewart_vib/_cli.py`) call it with the
//! command line and exit with the status it returns. It is the CLI crate's `main`, the one
//! the cargo-built binary runs, so the two print the same bytes.

use std::ffi::OsString;
use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::prelude::*;

/// Run the command line `argv` (the program's name first) in this process, the interpreter
/// released: the exit status (101 after a panic, as the binary's).
#[pyfunction]
pub(crate) fn _cli_main(py: Python<'_>, argv: Vec<OsString>) -> u8 {
    py.detach(|| catch_unwind(AssertUnwindSafe(|| stewart_sweep::main(argv))).unwrap_or(101))
}
