//! The command line (clap derive). The sweep is the default action; `summary`, `inspect`,
//! `init`, `plot`, `certify`, `verify` and `merge` are subcommands. Structured arguments
//! are typed (`Shard`, `FrameChoice`, the column set); the grid spec stays a string because
//! its unnamed axes come from the platform's home pose, which is only known once
//! `--platform` has been read.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use stewart_vib::{AXES, COLUMNS, Column, FrameChoice, Group, Shard, parse_columns};

use crate::plot::Reduce;

/// The grid used when `--grid` is omitted: a 41×41 map of x and y around the home pose.
pub(crate) const DEFAULT_GRID: &str = "x=-0.1:0.1:41,y=-0.1:0.1:41";

/// The default `--max-poses`.
pub(crate) const DEFAULT_MAX_POSES: u64 = 100_000_000;

/// Map the vibration and over-damping of a Stewart platform over its workspace.
///
/// The default action is the sweep: every pose of `--grid` is analysed in parallel and
/// written as one row to `--out` (Parquet or CSV). `summary` prints the sweep's summary
/// of map files (e.g. the shards of a Slurm job array), `inspect` prints one pose in full,
/// `init` writes an annotated platform file, `plot` draws a map as a heat map, `certify`
/// bounds the required damping over a continuous box of poses. `completions` and `man`
/// print a shell's completion script and the manual page.
#[derive(Debug, Parser)]
#[command(name = "stewart-sweep", version = crate::VERSION, args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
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
    /// Draw one column of a map as a heat map over two grid axes (PNG or SVG), with the
    /// over-damping boundary, unreachable and singular poses marked.
    Plot(PlotArgs),
    /// Certify over-damping over a continuous box of poses: a sound lower bound and an
    /// attained value of the least harmonic frequency over every reachable pose of the box,
    /// hence the required xi = delta/k bracketed, and the verdict on the platform's xi
    /// (branch and bound; not only at grid points).
    Certify(CertifyArgs),
    /// Check map files: every page's checksum, the footers, and that the files cover their
    /// grid exactly once. One line per file; exit status 0 only when all is well.
    Verify(VerifyArgs),
    /// Merge the shards of one sweep into one map file: the files are verified (every
    /// page's checksum, the footers, the grid covered exactly once), the footer is kept
    /// with `shard` and `pose_ids` those of the whole, and the file appears only when
    /// complete. The result is what one sweep of the whole grid writes.
    Merge(MergeArgs),
    /// Print the completion script of a shell (bash, zsh, fish, elvish or powershell), e.g.
    /// `source <(stewart-sweep completions bash)`.
    Completions(CompletionsArgs),
    /// Print the manual page (roff): the sweep and every subcommand, with all their flags,
    /// e.g. `stewart-sweep man > ~/.local/share/man/man1/stewart-sweep.1`.
    Man,
}

/// `completions`.
#[derive(Debug, Args)]
pub(crate) struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub(crate) shell: clap_complete::Shell,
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
    /// Apache Parquet (zstd unless --compression).
    Parquet,
    /// Comma-separated values with a header row.
    Csv,
}

/// The compression codec of a Parquet map's column chunks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub(crate) enum Compression {
    /// zstd (level 1): the smallest files.
    #[default]
    Zstd,
    /// LZ4 (Parquet's LZ4_RAW codec): faster, larger files.
    Lz4,
    /// Snappy: faster, larger files; read by every Parquet reader, old ones included.
    Snappy,
    /// Uncompressed: the fastest to write, the largest files.
    None,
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
    /// Compression of a Parquet map [default: zstd]; Parquet only (an error with CSV).
    #[arg(long, value_enum, value_name = "CODEC")]
    pub(crate) compression: Option<Compression>,
    /// Columns: the default set always, plus the groups of the column table (see
    /// [`columns_help`]), `all`, or single column names.
    #[arg(long, value_name = "LIST", default_value = "default", value_parser = parse_column_set, help = columns_help())]
    pub(crate) columns: ColumnSet,
    /// Sweep only shard K of N (1-based): a contiguous block of pose ids. The shards of one
    /// grid concatenate to the whole sweep. `auto`: this task's shard of a Slurm job array
    /// (from SLURM_ARRAY_TASK_ID, _MIN, _MAX, _STEP and _COUNT).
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

/// `verify`.
#[derive(Debug, Args)]
pub(crate) struct VerifyArgs {
    /// Parquet map files, folders (every *.parquet below them) or glob patterns, as
    /// `summary` takes them.
    #[arg(value_name = "FILE|DIR|GLOB", required = true)]
    pub(crate) maps: Vec<PathBuf>,
}

/// `merge`.
#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// The shards: Parquet map files, folders (every *.parquet below them) or glob
    /// patterns, as `summary` takes them.
    #[arg(value_name = "FILE|DIR|GLOB", required = true)]
    pub(crate) maps: Vec<PathBuf>,
    /// The merged map (Parquet); never one of the inputs.
    #[arg(long, short, value_name = "PATH")]
    pub(crate) out: PathBuf,
    /// Compression of the merged map [default: zstd, as the sweep's].
    #[arg(long, value_enum, value_name = "CODEC")]
    pub(crate) compression: Option<Compression>,
    /// No line on stderr when done.
    #[arg(long, short)]
    pub(crate) quiet: bool,
}

/// `inspect`.
#[derive(Debug, Args)]
pub(crate) struct InspectArgs {
    /// The model.
    #[command(flatten)]
    pub(crate) model: ModelArgs,
    /// The pose, with the grid's axis names and units, e.g.
    /// "x=0.05,y=0,z=0.62,roll=5,pitch=-3,yaw=10"; unnamed axes at home (default: home).
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    pub(crate) pose: Option<String>,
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
    /// Write to this file instead of stdout (`-`: stdout). An existing file is kept unless
    /// --force.
    #[arg(long, short, value_name = "PATH")]
    pub(crate) out: Option<PathBuf>,
    /// Replace the file of --out if it exists.
    #[arg(long, requires = "out")]
    pub(crate) force: bool,
}

/// The default `--tol` of `certify`.
pub(crate) const DEFAULT_TOL: f64 = 1e-3;

/// The default `--max-evals` of `certify`.
pub(crate) const DEFAULT_MAX_EVALS: u64 = 5_000_000;

/// `certify`.
#[derive(Debug, Args)]
pub(crate) struct CertifyArgs {
    /// Platform file (TOML, or JSON by extension); the embedded default platform when
    /// omitted.
    #[arg(long, value_name = "FILE")]
    pub(crate) platform: Option<PathBuf>,
    /// The box: comma list of AXIS=LO:HI or AXIS=VALUE, axes x, y, z (m) and roll, pitch,
    /// yaw (deg); unnamed axes stay at the home pose. E.g. "x=-0.1:0.1,y=-0.1:0.1,yaw=-10:10".
    #[arg(long = "box", value_name = "SPEC", required = true, allow_hyphen_values = true)]
    pub(crate) pose_box: String,
    /// Stop when (mu_hi - mu_lo)/mu_hi <= REL.
    #[arg(long, value_name = "REL", default_value_t = DEFAULT_TOL, value_parser = parse_tol, allow_hyphen_values = true)]
    pub(crate) tol: f64,
    /// Stop after this many box bounds with the bracket reached so far.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_EVALS, value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) max_evals: u64,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    pub(crate) json: bool,
    /// Also write the search's final cells (they tile the box) as Parquet: each cell's
    /// corners, what was proved about it and its lower bound of mu_min.
    #[arg(long, value_name = "FILE.parquet")]
    pub(crate) out: Option<PathBuf>,
}

fn parse_tol(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("{s:?} is not a number"))?;
    if v.is_finite() && v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err(format!("{v} must be a relative tolerance in (0, 1), e.g. 1e-3"))
    }
}

/// The default `--size` of a plot.
pub(crate) const DEFAULT_PLOT_SIZE: &str = "800x600";

/// `--where`: grid axes fixed at values (axis index, value in the grid's units).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Wheres(pub(crate) Vec<(usize, f64)>);

/// `--size`: width and height in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Size(pub(crate) u32, pub(crate) u32);

/// `plot`.
#[derive(Debug, Args)]
pub(crate) struct PlotArgs {
    /// Map files written by the sweep (Parquet): files, folders (every *.parquet below) or
    /// glob patterns; the shards of one grid are read together.
    #[arg(value_name = "MAP", required = true, num_args = 1..)]
    pub(crate) maps: Vec<PathBuf>,
    /// The grid axis across the picture: x, y, z (m), roll, pitch or yaw (deg).
    #[arg(long, value_name = "AXIS", value_parser = parse_axis)]
    pub(crate) x: usize,
    /// The grid axis up the picture.
    #[arg(long, value_name = "AXIS", value_parser = parse_axis)]
    pub(crate) y: usize,
    /// The column to colour by (any column of the map; a boolean such as overdamped is
    /// drawn in two colours).
    #[arg(long, value_name = "COLUMN", default_value = "margin", value_parser = parse_column)]
    pub(crate) value: Column,
    /// Fix other grid axes: AXIS=V,… in the grid's units (m, deg). V must be one of the
    /// axis's grid values (exactly, up to rounding in the last digits); otherwise the error
    /// names the nearest ones.
    #[arg(long = "where", value_name = "AXIS=V,…", allow_hyphen_values = true, value_parser = parse_wheres)]
    pub(crate) wheres: Option<Wheres>,
    /// Reduce the grid axes that are neither plotted nor fixed by --where: the least or the
    /// greatest value over them at each cell (e.g. the worst margin over all orientations:
    /// --reduce min). Required when such an axis has more than one value.
    #[arg(long, value_enum)]
    pub(crate) reduce: Option<Reduce>,
    /// Picture size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = DEFAULT_PLOT_SIZE, value_parser = parse_size)]
    pub(crate) size: Size,
    /// Output file: .png or .svg.
    #[arg(long, short, value_name = "PATH")]
    pub(crate) out: PathBuf,
    /// Print nothing on success.
    #[arg(long, short)]
    pub(crate) quiet: bool,
}

/// A grid axis by name.
fn parse_axis(s: &str) -> Result<usize, String> {
    let name = s.trim();
    AXES.iter()
        .position(|a| *a == name)
        .ok_or_else(|| format!("{name:?} is not a grid axis; the axes are x, y, z (m), roll, pitch, yaw (deg)"))
}

fn parse_column(s: &str) -> Result<Column, String> {
    let name = s.trim();
    Column::named(name).ok_or_else(|| {
        let names: Vec<&str> = COLUMNS.iter().map(|c| c.name).collect();
        format!("{name:?} is not a column of a map; the columns are {}", names.join(", "))
    })
}

fn parse_wheres(s: &str) -> Result<Wheres, String> {
    let mut out: Vec<(usize, f64)> = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, v) = part.split_once('=').ok_or_else(|| format!("{part:?} must be written AXIS=VALUE"))?;
        let axis = parse_axis(name)?;
        let v: f64 = v.trim().parse().map_err(|_| format!("{part:?}: {:?} is not a number", v.trim()))?;
        if !v.is_finite() {
            return Err(format!("{part:?}: the value must be finite"));
        }
        if out.iter().any(|&(a, _)| a == axis) {
            return Err(format!("axis {} is given twice", AXES[axis]));
        }
        out.push((axis, v));
    }
    if out.is_empty() {
        return Err("empty; write AXIS=VALUE,… (e.g. yaw=0)".to_owned());
    }
    Ok(Wheres(out))
}

fn parse_size(s: &str) -> Result<Size, String> {
    const RANGE: std::ops::RangeInclusive<u32> = 200..=10_000;
    let (w, h) = s.trim().split_once(['x', 'X']).ok_or("must be WIDTHxHEIGHT in pixels, e.g. 800x600")?;
    let px = |t: &str| -> Result<u32, String> {
        let v: u32 = t.trim().parse().map_err(|_| format!("{t:?} is not a whole number of pixels"))?;
        if RANGE.contains(&v) {
            Ok(v)
        } else {
            Err(format!("{v} pixels is outside {}..={}", RANGE.start(), RANGE.end()))
        }
    };
    Ok(Size(px(w)?, px(h)?))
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

/// `--columns`' help: every group a selection can name (the column table's groups but the
/// pose and the default columns, which are always written), each with its columns, read
/// from the core's column table as docs/COLUMNS.md is.
fn columns_help() -> String {
    let mut groups: Vec<(Group, Vec<&str>)> = Vec::new();
    for def in COLUMNS.iter().filter(|d| !matches!(d.group, Group::Pose | Group::Default)) {
        match groups.iter_mut().find(|(g, _)| *g == def.group) {
            Some((_, names)) => names.push(def.name),
            None => groups.push((def.group, vec![def.name])),
        }
    }
    let groups: Vec<String> = groups.iter().map(|(g, names)| format!("{} ({})", g.name(), name_runs(names))).collect();
    format!(
        "Columns: the default set always, plus groups {}, all, or single column names (e.g. legs,f2_hz). \
         A platform with a [load] writes the load group by default.",
        groups.join(", ")
    )
}

/// Column names, runs of names that differ only in their number written `first…last`
/// (`l1_m…l6_m, k1_n_per_m…k6_n_per_m`).
fn name_runs(names: &[&str]) -> String {
    // the name with its digits replaced: the names of a run share it
    let shape = |n: &str| n.chars().map(|c| if c.is_ascii_digit() { '#' } else { c }).collect::<String>();
    let mut runs: Vec<(String, &str, &str)> = Vec::new();
    for &n in names {
        match runs.last_mut() {
            Some((s, _, last)) if *s == shape(n) && s.contains('#') => *last = n,
            _ => runs.push((shape(n), n, n)),
        }
    }
    let runs: Vec<String> = runs
        .into_iter()
        .map(|(_, first, last)| if first == last { first.to_owned() } else { format!("{first}…{last}") })
        .collect();
    runs.join(", ")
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
        assert!(cli.sweep.compression.is_none());
    }

    #[test]
    fn subcommands_do_not_need_out() {
        let cli = Cli::try_parse_from(["stewart-sweep", "inspect", "--pose", "x=0.01", "--json"]).unwrap();
        assert!(matches!(cli.command, Some(Command::Inspect(ref a)) if a.json && a.pose.as_deref() == Some("x=0.01")));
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
        assert_eq!(cli.sweep.columns.0.len(), 17 + 12);
        let auto = Cli::try_parse_from(["stewart-sweep", "--out", "-", "--shard", "auto"]).unwrap();
        assert_eq!(auto.sweep.shard, Some(ShardArg::SlurmArray));
        for (name, want) in [
            ("zstd", Compression::Zstd),
            ("lz4", Compression::Lz4),
            ("snappy", Compression::Snappy),
            ("none", Compression::None),
        ] {
            let cli = Cli::try_parse_from(["stewart-sweep", "--out", "m.parquet", "--compression", name]).unwrap();
            assert_eq!(cli.sweep.compression, Some(want));
        }
        let e = Cli::try_parse_from(["stewart-sweep", "--out", "m.parquet", "--compression", "gzip"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::InvalidValue);
        assert!(e.to_string().contains("--compression") && e.to_string().contains("gzip"), "{e}");
        for bad in [["--shard", "0/4"], ["--shard", "5/4"], ["--frame", "world"], ["--columns", "nope"]] {
            let e = Cli::try_parse_from(["stewart-sweep", "--out", "-", bad[0], bad[1]]).unwrap_err();
            assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation, "{bad:?}");
        }
    }

    #[test]
    fn plot_arguments() {
        let cli =
            Cli::try_parse_from(["stewart-sweep", "plot", "a.parquet", "b/", "--x", "x", "--y", "yaw", "-o", "m.png"])
                .unwrap();
        let Some(Command::Plot(a)) = cli.command else { panic!("not plot") };
        assert_eq!(a.maps, [PathBuf::from("a.parquet"), PathBuf::from("b/")]);
        assert_eq!((a.x, a.y), (0, 5));
        assert_eq!(a.value, Column::MARGIN);
        assert_eq!(a.size, Size(800, 600));
        assert!(a.wheres.is_none() && a.reduce.is_none());
        let cli = Cli::try_parse_from([
            "stewart-sweep",
            "plot",
            "m.parquet",
            "--x",
            "roll",
            "--y",
            "pitch",
            "--value",
            "overdamped",
            "--where",
            "x=-0.05, yaw=10",
            "--reduce",
            "max",
            "--size",
            "1200X900",
            "--out",
            "m.svg",
        ])
        .unwrap();
        let Some(Command::Plot(a)) = cli.command else { panic!("not plot") };
        assert_eq!(a.value, Column::OVERDAMPED);
        assert_eq!(a.wheres, Some(Wheres(vec![(0, -0.05), (5, 10.0)])));
        assert_eq!(a.reduce, Some(Reduce::Max));
        assert_eq!(a.size, Size(1200, 900));
        for (flag, bad, why) in [
            ("--x", "q", "not a grid axis"),
            ("--value", "nope", "not a column"),
            ("--where", "q=1", "not a grid axis"),
            ("--where", "yaw", "AXIS=VALUE"),
            ("--where", "yaw=a", "not a number"),
            ("--where", "yaw=inf", "finite"),
            ("--where", "yaw=1,yaw=2", "twice"),
            ("--where", "", "empty"),
            ("--size", "800", "WIDTHxHEIGHT"),
            ("--size", "80x600", "outside"),
            ("--size", "axb", "whole number"),
        ] {
            let mut argv = vec!["stewart-sweep", "plot", "m.parquet", "--x", "x", "--y", "y", "-o", "m.png"];
            if flag == "--x" {
                argv[4] = bad;
            } else {
                argv.extend([flag, bad]);
            }
            let e = Cli::try_parse_from(argv).unwrap_err();
            assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation, "{flag} {bad}");
            assert!(e.to_string().contains(why), "{flag} {bad}: {e}");
        }
        // MAP, --x, --y and --out are required
        assert!(Cli::try_parse_from(["stewart-sweep", "plot", "--x", "x", "--y", "y", "-o", "m.png"]).is_err());
        assert!(Cli::try_parse_from(["stewart-sweep", "plot", "m.parquet", "--y", "y", "-o", "m.png"]).is_err());
        assert!(Cli::try_parse_from(["stewart-sweep", "plot", "m.parquet", "--x", "x", "--y", "y"]).is_err());
    }
}
