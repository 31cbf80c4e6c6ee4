//! The commands: the sweep (the default action), `summary`, `inspect`, `init`, `plot` and
//! `certify`, each from its parsed arguments to its output.

pub(crate) mod certify;
pub(crate) mod init;
pub(crate) mod inspect;
pub(crate) mod merge;
mod metadata;
pub(crate) mod plot;
pub(crate) mod shell;
pub(crate) mod summary;
pub(crate) mod sweep;
pub(crate) mod verify;

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use stewart_vib::Platform;

use crate::input_error;

/// The platform of `--platform`, or the embedded default.
fn load_platform(path: Option<&Path>) -> Result<Platform> {
    match path {
        None => Ok(Platform::default()),
        Some(p) => Platform::from_path(p).map_err(|e| match e {
            stewart_vib::Error::Io { .. } => input_error(format!("--platform {:?}: {e}", p.display().to_string())),
            e => input_error(format!("--platform {:?}: invalid platform file: {e}", p.display().to_string())),
        }),
    }
}

/// Write `text` to stdout and flush it.
fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).context("could not write to stdout")
}
