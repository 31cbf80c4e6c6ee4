//! `stewart-sweep`: map the vibration and over-damping of a Stewart platform over its
//! workspace (Parquet or CSV), inspect one pose, or write a platform file.
//!
//! Exit status: 0 on success (and when the reader of stdout went away, as `head` does),
//! 2 for bad input (a message naming the argument and the value), 128 + the signal when
//! interrupted (130 for Ctrl-C, 143 for SIGTERM, 129 for SIGHUP), 1 for any other failure.

mod cli;
mod footer;
mod init;
mod inspect;
mod output;
mod signals;
mod summary;
mod sweep;
mod writer;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use stewart_vib::{Evaluator, Grid, Platform, Shard};

use crate::cli::{Cli, Command, Format, InitArgs, InspectArgs, ShardArg, SweepArgs};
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
        // the reader of stdout went away (`| head`): stop quietly, as grep and ripgrep do
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(what) = e.downcast_ref::<sweep::Interrupted>() {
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
        Some(Command::Inspect(args)) => inspect(&args),
        Some(Command::Init(args)) => init(&args),
        None => sweep(&cli.sweep),
    }
}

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
    if args.grid.trim().is_empty() {
        // most likely an unset shell variable: refuse rather than sweep the home pose alone
        return Err(input_error(format!(
            "--grid {:?}: the grid is empty; name at least one axis (e.g. --grid z={} for the home pose alone), or leave --grid out for the default grid {}",
            args.grid,
            platform.home.position.z,
            cli::DEFAULT_GRID
        )));
    }
    let grid =
        Grid::parse(&args.grid, &platform.home).map_err(|e| input_error(format!("--grid {:?}: {e}", args.grid)))?;
    let shard = match args.shard {
        None => Shard::whole(),
        Some(ShardArg::Fixed(s)) => s,
        Some(ShardArg::SlurmArray) => {
            Shard::from_slurm_array(|v| std::env::var(v).ok()).map_err(|e| input_error(format!("--shard auto: {e}")))?
        }
    };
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

    // from here on an interruption stops the sweep between windows
    let stop = signals::install();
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

    let progress = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(count);
        bar.set_style(progress_style());
        bar
    };
    let xi = platform.legs.proportional_xi();
    let stiffness = platform.legs.stiffness;
    let evaluator = Evaluator::for_columns(platform, args.model.frame, &args.columns.0);
    let result = sweep::run(&evaluator, &grid, ids, &pool, writer, &progress, &stop);
    progress.finish_and_clear();
    let interrupted = || anyhow::Error::from(sweep::Interrupted { to_stdout });
    let summary = result.map_err(|e| if e.is::<sweep::Interrupted>() { interrupted() } else { e })?;
    if signals::received().is_some() {
        // the signal came after the last window: still an interruption
        return Err(interrupted());
    }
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

/// The progress bar: poses done of all, the rate rounded (`1.74 M poses/s`), the time left.
fn progress_style() -> ProgressStyle {
    ProgressStyle::with_template("{bar:40} {human_pos}/{human_len} poses  {rate}  eta {eta}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .with_key("rate", |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = w.write_str(&fmt_rate(state.per_sec()));
        })
}

/// A rate of poses per second with three significant digits and an SI prefix:
/// `1.74 M poses/s`, `356 k poses/s`, `12.0 poses/s`.
fn fmt_rate(per_sec: f64) -> String {
    if !per_sec.is_finite() || per_sec <= 0.0 {
        return "- poses/s".to_owned();
    }
    let (value, prefix) = [(1e9, "G "), (1e6, "M "), (1e3, "k ")]
        .into_iter()
        .find(|(scale, _)| per_sec >= *scale * 0.9995)
        .map_or((per_sec, ""), |(scale, p)| (per_sec / scale, p));
    let digits = if value >= 99.95 {
        0
    } else if value >= 9.995 {
        1
    } else {
        2
    };
    format!("{value:.digits$} {prefix}poses/s")
}

#[cfg(test)]
mod tests {
    use super::fmt_rate;

    #[test]
    fn rates_read_well() {
        for (rate, text) in [
            (1_737_385.640_8, "1.74 M poses/s"),
            (356_400.0, "356 k poses/s"),
            (99_960.0, "100 k poses/s"),
            (999_600.0, "1.00 M poses/s"),
            (12.04, "12.0 poses/s"),
            (3.0e9, "3.00 G poses/s"),
            (0.0, "- poses/s"),
            (f64::NAN, "- poses/s"),
        ] {
            assert_eq!(fmt_rate(rate), text, "{rate}");
        }
    }
}
