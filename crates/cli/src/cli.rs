//! The command line (clap derive). The sweep is the default action; `summary`, `inspect`
//! and `init` are subcommands. Structured arguments are typed (`Shard`, `FrameChoice`, the column
//! set); the grid spec stays a string because its unnamed axes come from the platform's
//! home pose, which is only known once `--platform` has been read.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use stewart_vib::{Column, FrameChoice, Shard, parse_columns};

/// The grid used when `--grid` is omitted: a 41×41 map of x and y around the home pose.
pub(crate) const DEFAULT_GRID: &str = "x=-0.1:0.1:41,y=-0.1:0.1:41";

/// The default `--max-poses`.
pub(crate) const DEFAULT_MAX_POSES: u64 = 100_000_000;

/// Map the vibration and over-damping of a Stewart platform over its workspace.
///
/// The default action is the sweep: every pose of `--grid` is analysed in parallel and
/// written as one row to `--out` (Parquet or CSV). `summary` prints the sweep's summary
/// of map files (e.g. the shards of a Slurm job array), `inspect` prints one pose in full,
/// `init` writes an annotated platform file.
#[derive(Debug, Parser)]
#[command(name = "stewart-sweep", version, args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(crate) struct Cli {
    /// A subcommand; without one, sweep.
    #[command(subcommand)]
    pub(crate) command: Option<Command>,
    /// The sweep's arguments.
    #[command(flatten)]
    pub(crate) sweep: SweepArgs,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Print the sweep's summary of map files: the shards of one sweep (`--shard K/N`), or
    /// a whole one. Missing or overlapping shards, or a file of another sweep, are an error
    /// (exit status 1) naming the shards to rerun or the file.
    Summary(SummaryArgs),
    /// Print one pose in full: legs, K, D, N, harmonic screws, damped eigenvalues,
    /// over-damping, eigenstiffnesses.
    Inspect(InspectArgs),
    /// Write an annotated platform file (the embedded default platform's values).
    Init(InitArgs),
}

/// Which platform, and the frame of the matrices.
#[derive(Debug, Args)]
pub(crate) struct ModelArgs {
    /// Platform file (TOML, or JSON by extension); the embedded default platform when
    /// omitted.
    #[arg(long, value_name = "FILE")]
    pub(crate) platform: Option<PathBuf>,
    /// Frame of K, D, N, the harmonic screws and min_eig: base, platform or com (centre of
    /// mass, principal axes).
    #[arg(long, value_name = "FRAME", default_value = "com", value_parser = parse_frame)]
    pub(crate) frame: FrameChoice,
}

/// Output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum Format {
    /// Apache Parquet (zstd).
    Parquet,
    /// Comma-separated values with a header row.
    Csv,
}

/// `--shard`: a shard, or `auto` (from a Slurm job array's environment, read when the
/// sweep starts).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ShardArg {
    /// `K/N`.
    Fixed(Shard),
    /// `auto`.
    SlurmArray,
}

/// A column selection, always containing the default columns.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ColumnSet(pub(crate) Vec<Column>);

/// The sweep (the default action).
#[derive(Debug, Args)]
pub(crate) struct SweepArgs {
    /// The model.
    #[command(flatten)]
    pub(crate) model: ModelArgs,
    /// Pose grid: comma list of AXIS=VALUE or AXIS=START:STOP:COUNT (inclusive), axes
    /// x, y, z (m) and roll, pitch, yaw (deg); unnamed axes stay at the home pose.
    #[arg(long, value_name = "SPEC", default_value = DEFAULT_GRID)]
    pub(crate) grid: String,
    /// Output file: `.parquet` or `.csv` by extension, `-` for CSV on stdout.
    #[arg(long, short, value_name = "PATH", required = true)]
    pub(crate) out: Option<PathBuf>,
    /// Output format, overriding the extension of --out.
    #[arg(long, value_enum)]
    pub(crate) format: Option<Format>,
    /// Columns: the default set always, plus groups `legs` (l1_m…l6_m), `modes`
    /// (f1_hz…f6_hz, zeta1…zeta6, h1_m…h6_m), `all`, or single column names.
    #[arg(long, value_name = "LIST", default_value = "default", value_parser = parse_column_set)]
    pub(crate) columns: ColumnSet,
    /// Sweep only shard K of N (1-based): a contiguous block of pose ids. The shards of one
    /// grid concatenate to the whole sweep. `auto`: this task's shard of a Slurm job array
    /// (from SLURM_ARRAY_TASK_ID, _MIN, _STEP and _COUNT).
    #[arg(long, value_name = "K/N|auto", value_parser = parse_shard)]
    pub(crate) shard: Option<ShardArg>,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub(crate) threads: Option<u16>,
    /// Refuse to sweep more poses than this in one run (a guard against typos in --grid).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_POSES)]
    pub(crate) max_poses: u64,
    /// No progress bar and no summary.
    #[arg(long, short)]
    pub(crate) quiet: bool,
}

/// `summary`.
#[derive(Debug, Args)]
pub(crate) struct SummaryArgs {
    /// Parquet map files written by the sweep, folders (every *.parquet below them, e.g.
    /// Hive-style shard=K/ folders) or glob patterns ("maps/*.parquet").
    #[arg(value_name = "FILE|DIR|GLOB", required = true)]
    pub(crate) maps: Vec<PathBuf>,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    pub(crate) json: bool,
}

/// `inspect`.
#[derive(Debug, Args)]
pub(crate) struct InspectArgs {
    /// The model.
    #[command(flatten)]
    pub(crate) model: ModelArgs,
    /// The pose, with the grid's axis names and units, e.g.
    /// "x=0.05,y=0,z=0.62,roll=5,pitch=-3,yaw=10"; unnamed axes at home (default: home).
    #[arg(long, value_name = "SPEC", default_value = "", allow_hyphen_values = true)]
    pub(crate) pose: String,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    pub(crate) json: bool,
}

/// `init`.
#[derive(Debug, Args)]
pub(crate) struct InitArgs {
    /// Write the [geometry.symmetric] generator instead of explicit joints.
    #[arg(long)]
    pub(crate) symmetric: bool,
    /// The platform's name in the file.
    #[arg(long, default_value = "default-6-6")]
    pub(crate) name: String,
    /// Write to this file instead of stdout.
    #[arg(long, short, value_name = "PATH")]
    pub(crate) out: Option<PathBuf>,
}

fn parse_frame(s: &str) -> Result<FrameChoice, stewart_vib::Error> {
    s.parse()
}

fn parse_shard(s: &str) -> Result<ShardArg, stewart_vib::Error> {
    if s.trim() == "auto" { Ok(ShardArg::SlurmArray) } else { s.parse().map(ShardArg::Fixed) }
}

fn parse_column_set(s: &str) -> Result<ColumnSet, stewart_vib::Error> {
    parse_columns(s).map(ColumnSet)
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use super::*;

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn defaults() {
        let cli = Cli::try_parse_from(["stewart-sweep", "--out", "m.parquet"]).unwrap();
        assert!(cli.command.is_none());
        assert_eq!(cli.sweep.grid, DEFAULT_GRID);
        assert_eq!(cli.sweep.model.frame, FrameChoice::Com);
        assert_eq!(cli.sweep.columns.0, stewart_vib::DEFAULT_COLUMNS.to_vec());
        assert_eq!(cli.sweep.max_poses, DEFAULT_MAX_POSES);
        assert!(cli.sweep.shard.is_none());
    }

    #[test]
    fn subcommands_do_not_need_out() {
        let cli = Cli::try_parse_from(["stewart-sweep", "inspect", "--pose", "x=0.01", "--json"]).unwrap();
        assert!(matches!(cli.command, Some(Command::Inspect(ref a)) if a.json && a.pose == "x=0.01"));
        let cli = Cli::try_parse_from(["stewart-sweep", "init", "--symmetric"]).unwrap();
        assert!(matches!(cli.command, Some(Command::Init(ref a)) if a.symmetric));
        let cli = Cli::try_parse_from(["stewart-sweep", "summary", "a.parquet", "maps/", "--json"]).unwrap();
        assert!(matches!(cli.command, Some(Command::Summary(ref a)) if a.json && a.maps.len() == 2));
        let e = Cli::try_parse_from(["stewart-sweep", "summary"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::MissingRequiredArgument);
    }

    #[test]
    fn typed_arguments() {
        let cli = Cli::try_parse_from([
            "stewart-sweep",
            "--out",
            "-",
            "--shard",
            "2/3",
            "--frame",
            "base",
            "--columns",
            "legs",
        ])
        .unwrap();
        assert_eq!(cli.sweep.shard, Some(ShardArg::Fixed(Shard::new(2, 3).unwrap())));
        assert_eq!(cli.sweep.model.frame, FrameChoice::Base);
        assert_eq!(cli.sweep.columns.0.len(), 17 + 6);
        let auto = Cli::try_parse_from(["stewart-sweep", "--out", "-", "--shard", "auto"]).unwrap();
        assert_eq!(auto.sweep.shard, Some(ShardArg::SlurmArray));
        for bad in [["--shard", "0/4"], ["--shard", "5/4"], ["--frame", "world"], ["--columns", "nope"]] {
            let e = Cli::try_parse_from(["stewart-sweep", "--out", "-", bad[0], bad[1]]).unwrap_err();
            assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation, "{bad:?}");
        }
    }
}
