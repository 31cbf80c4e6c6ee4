//! `stewart-sweep`: map the vibration and over-damping of a Stewart platform over its
//! workspace (Parquet or CSV), inspect one pose, or write a platform file.
//!
//! Exit status: 0 on success, 2 for bad input (a message naming the argument and the
//! value), 130 when interrupted, 1 for any other failure.

mod cli;
mod init;
mod inspect;
mod output;
mod summary;
mod sweep;
mod writer;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use stewart_vib::{Evaluator, Grid, Platform, Shard};

use crate::cli::{Cli, Command, Format, InitArgs, InspectArgs, SweepArgs};
use crate::output::TempOutput;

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
                let text = e.render().to_string();
                let line = text.lines().next().unwrap_or_default();
                eprintln!("Error: {}", line.strip_prefix("error: ").unwrap_or(line));
                return ExitCode::from(2);
            }
            e.exit()
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:#}");
            if e.downcast_ref::<sweep::Interrupted>().is_some() {
                ExitCode::from(130)
            } else if e.downcast_ref::<InputError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Inspect(args)) => inspect(&args),
        Some(Command::Init(args)) => init(&args),
        None => sweep(&cli.sweep),
    }
}

/// The platform of `--platform`, or the embedded default.
fn load_platform(path: Option<&Path>) -> Result<Platform> {
    match path {
        None => Ok(Platform::default_platform()),
        Some(p) => Platform::from_path(p).map_err(|e| match e {
            stewart_vib::Error::Io { .. } => input_error(format!("--platform {:?}: {e}", p.display().to_string())),
            e => input_error(format!("--platform {:?}: invalid platform file: {e}", p.display().to_string())),
        }),
    }
}

fn inspect(args: &InspectArgs) -> Result<()> {
    let platform = load_platform(args.model.platform.as_deref())?;
    let c = inspect::parse_pose(&args.pose, &platform)?;
    let a = inspect::analyze(&platform, &c, args.model.frame)?;
    let text = if args.json {
        let mut t = serde_json::to_string_pretty(&inspect::to_json(&platform, &c, args.model.frame, &a)?)?;
        t.push('\n');
        t
    } else {
        inspect::report(&platform, &c, args.model.frame, &a)?
    };
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).context("could not write to stdout")
}

fn init(args: &InitArgs) -> Result<()> {
    let text = init::platform_file(args.symmetric, &args.name);
    match &args.out {
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes()).and_then(|()| out.flush()).context("could not write to stdout")
        }
        Some(path) if path == Path::new("-") => {
            std::io::stdout().write_all(text.as_bytes()).context("could not write to stdout")
        }
        Some(path) => {
            let (tmp, mut w) = TempOutput::create(path)?;
            w.write_all(text.as_bytes())
                .and_then(|()| w.flush())
                .with_context(|| format!("could not write {}", path.display()))?;
            drop(w);
            tmp.commit()
        }
    }
}

/// Footer key-value metadata of a Parquet sweep.
fn metadata(
    platform: &Platform,
    grid: &Grid,
    args: &SweepArgs,
    shard: Shard,
    ids: &std::ops::Range<u64>,
) -> Vec<(String, String)> {
    let cols: Vec<String> = args.columns.0.iter().map(stewart_vib::Column::name).collect();
    [
        ("stewart_vib.version", env!("CARGO_PKG_VERSION").to_owned()),
        ("stewart_vib.tool", format!("stewart-sweep {}", env!("CARGO_PKG_VERSION"))),
        ("stewart_vib.platform", platform.to_json()),
        ("stewart_vib.grid", grid.to_string()),
        ("stewart_vib.grid_spec", grid.spec().to_owned()),
        ("stewart_vib.grid_poses", grid.len().to_string()),
        ("stewart_vib.frame", args.model.frame.name().to_owned()),
        ("stewart_vib.shard", shard.to_string()),
        ("stewart_vib.pose_ids", format!("{}..{}", ids.start, ids.end)),
        ("stewart_vib.columns", cols.join(",")),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect()
}

fn sweep(args: &SweepArgs) -> Result<()> {
    let started = Instant::now();
    let platform = load_platform(args.model.platform.as_deref())?;
    let grid =
        Grid::parse(&args.grid, &platform.home).map_err(|e| input_error(format!("--grid {:?}: {e}", args.grid)))?;
    let shard = args.shard.unwrap_or_else(Shard::whole);
    let ids = shard.range(grid.len());
    let count = ids.end - ids.start;
    if count > args.max_poses {
        let of =
            if shard.count > 1 { format!(" (shard {shard} of a {}-pose grid)", grid.len()) } else { String::new() };
        return Err(input_error(format!(
            "--grid {:?}: {count} poses{of} is more than --max-poses {}; raise --max-poses (e.g. --max-poses {count}) if this is intended",
            args.grid, args.max_poses
        )));
    }
    let out: PathBuf = args.out.clone().ok_or_else(|| input_error("--out is required for a sweep"))?;
    let format = output::resolve_format(&out, args.format)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.map_or(0, usize::from))
        .build()
        .context("could not start the worker threads")?;

    // open the output before the long work, so that a bad path fails at once
    let to_stdout = out == Path::new("-");
    let (temp, sink): (Option<TempOutput>, Box<dyn Write + Send>) = if to_stdout {
        (None, Box::new(output::stdout()))
    } else {
        let (t, w) = TempOutput::create(&out)?;
        (Some(t), Box::new(w))
    };
    let writer = match format {
        Format::Parquet => writer::parquet(sink, &args.columns.0, metadata(&platform, &grid, args, shard, &ids))?,
        Format::Csv => writer::csv(sink, &args.columns.0)?,
    };

    let stop = install_ctrlc(temp.as_ref().map(|t| t.path().to_path_buf()));
    let progress = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(count);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} poses  {per_sec}  eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    };
    let xi = platform.legs.proportional_xi();
    let stiffness = platform.legs.stiffness;
    let evaluator = Evaluator::for_columns(platform, args.model.frame, &args.columns.0);
    let result = sweep::run(&evaluator, &grid, ids, &pool, writer, &progress, &stop);
    progress.finish_and_clear();
    let summary = result?;
    if let Some(t) = temp {
        t.commit()?;
    }
    if !args.quiet {
        let elapsed: Duration = started.elapsed();
        eprint!("{}", summary.report(&stiffness, xi, elapsed));
        if !to_stdout {
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}

/// A Ctrl-C handler: the first press asks the sweep to stop between windows (it then
/// deletes its temporary file and exits 130); a second press deletes it and exits at once.
fn install_ctrlc(temp: Option<PathBuf>) -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            if let Some(t) = &temp {
                let _ = std::fs::remove_file(t);
            }
            eprintln!("Error: interrupted; no output was written");
            std::process::exit(130);
        }
    });
    stop
}
