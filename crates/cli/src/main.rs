//! `stewart-sweep`: map the vibration and over-damping of a Stewart platform over its
//! workspace (Parquet or CSV), summarise map files, inspect one pose, write a platform
//! file, plot a map, or certify over-damping over a box of poses.
//!
//! Exit status: 0 on success (and when the reader of stdout went away, as `head` does),
//! 2 for bad input (a message naming the argument and the value), 128 + the signal when
//! interrupted (130 for Ctrl-C, 143 for SIGTERM, 129 for SIGHUP), 1 for any other failure.

mod cli;
mod commands;
mod format;
mod maps;
mod output;
mod pages;
mod pipeline;
mod plot;
mod signals;

use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;

use crate::cli::{Cli, Command};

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

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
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
                return ExitCode::from(2);
            }
            e.exit()
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // the reader of stdout went away (`| head`): stop quietly, as grep and ripgrep do
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(what) = e.downcast_ref::<commands::sweep::Interrupted>() {
                let (signal, name) = signals::received().unwrap_or((2, "SIGINT"));
                eprintln!("Error: interrupted by {name}; {what}");
                ExitCode::from(u8::try_from(128 + signal).unwrap_or(1))
            } else if e.downcast_ref::<InputError>().is_some() {
                eprintln!("Error: {e:#}");
                ExitCode::from(2)
            } else {
                eprintln!("Error: {e:#}");
                ExitCode::FAILURE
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
        None => commands::sweep::run(&cli.sweep),
    }
}
