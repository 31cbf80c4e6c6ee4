//! `stewart-sweep`: map the vibration and over-damping of a Stewart platform over its
//! workspace (Parquet or CSV), summarise, verify or merge map files, inspect one pose,
//! write a platform file, plot a map, or certify over-damping over a box of poses.
//!
//! Exit status: 0 on success (and when the reader of stdout went away, as `head` does),
//! 2 for bad input (a message naming the argument and the value), 128 + the signal when
//! interrupted (130 for Ctrl-C, 143 for SIGTERM, 129 for SIGHUP), 1 for any other failure.
//!
//! The command is this library's [`main`]: the binary `stewart-sweep` calls it, and so does
//! the Python wheel's `stewart-sweep` entry point (the same command in the extension
//! module). It is not an API: everything else but [`VERSION`] is private.

mod cli;
mod commands;
mod format;
#[cfg(test)]
mod fuzz;
mod maps;
mod output;
mod pages;
mod pipeline;
mod plot;
mod signals;

use std::ffi::OsString;
use std::io::Write;

use anyhow::Result;
use clap::Parser;

use crate::cli::{Cli, Command};

/// The version `--version` prints and a map's `stewart_vib.version` holds: the crate's, and
/// the short hash of the commit it was built from when built from a git checkout
/// (`0.1.0 (abc1234)`; see build.rs).
pub const VERSION: &str = if env!("STEWART_SWEEP_COMMIT").is_empty() {
    env!("CARGO_PKG_VERSION")
} else {
    concat!(env!("CARGO_PKG_VERSION"), " (", env!("STEWART_SWEEP_COMMIT"), ")")
};

/// Bad input from the user (exit status 2). The message names the argument and the value.
#[derive(Debug)]
pub(crate) struct InputError(String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// An [`InputError`] as an `anyhow` error.
pub(crate) fn input_error(msg: impl Into<String>) -> anyhow::Error {
    InputError(msg.into()).into()
}

/// The command line `args` (the program's name first) run to its end: the exit status.
///
/// Everything the command prints goes to the process's stdout and stderr, flushed before
/// it returns; it does not exit the process (except on a second interrupting signal during
/// a sweep, see the README).
pub fn main(args: impl IntoIterator<Item = OsString>) -> u8 {
    let status = main_inner(args);
    // a binary's runtime flushes stdout at exit, a host process (Python) may not
    let _ = std::io::stdout().flush();
    status
}

fn main_inner(args: impl IntoIterator<Item = OsString>) -> u8 {
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::ValueValidation | ErrorKind::InvalidValue) {
                // one line naming the argument and the value, like every other input error
                // (with clap's list of the accepted values, when it has one)
                let text = e.render().to_string();
                let line = text.lines().next().unwrap_or_default();
                let choices = text.lines().find_map(|l| l.trim().strip_prefix("[possible values: "));
                let choices = choices.and_then(|c| c.strip_suffix(']')).map(|c| format!(" (possible values: {c})"));
                eprintln!("Error: {}{}", line.strip_prefix("error: ").unwrap_or(line), choices.unwrap_or_default());
                return 2;
            }
            // what `e.exit()` does (help and --version on stdout, status 0; usage errors on
            // stderr, status 2), without ending the process
            let _ = e.print();
            return u8::try_from(e.exit_code()).unwrap_or(2);
        }
    };
    match run(cli) {
        Ok(()) => 0,
        // the reader of stdout went away (`| head`): stop quietly, as grep and ripgrep do
        Err(e) if is_broken_pipe(&e) => 0,
        Err(e) => {
            if let Some(what) = e.downcast_ref::<commands::sweep::Interrupted>() {
                let (signal, name) = signals::received().unwrap_or((2, "SIGINT"));
                eprintln!("Error: interrupted by {name}; {what}");
                u8::try_from(128 + signal).unwrap_or(1)
            } else if e.downcast_ref::<InputError>().is_some() {
                eprintln!("Error: {e:#}");
                2
            } else {
                eprintln!("Error: {e:#}");
                1
            }
        }
    }
}

/// Whether `e` comes from writing into a pipe whose reader has closed it.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe))
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Summary(args)) => commands::summary::run(&args),
        Some(Command::Inspect(args)) => commands::inspect::run(&args),
        Some(Command::Init(args)) => commands::init::run(&args),
        Some(Command::Plot(args)) => commands::plot::run(&args),
        Some(Command::Certify(args)) => commands::certify::run(&args),
        Some(Command::Verify(args)) => commands::verify::run(&args),
        Some(Command::Merge(args)) => commands::merge::run(&args),
        Some(Command::Completions(args)) => commands::shell::completions(&args),
        Some(Command::Man) => commands::shell::man(),
        None => commands::sweep::run(&cli.sweep),
    }
}
