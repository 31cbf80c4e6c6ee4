//! The sweep: from its arguments to the grid, the shard, the output and the format, then
//! every pose evaluated, summarised and written through the [`pipeline`](crate::pipeline).
//! Pose ids are cut into windows of [`WINDOW_POSES`], each window into pieces of [`PIECE_POSES`] on
//! warm-start block boundaries; each piece is evaluated, summarised and laid out for the
//! format at once, while its rows are in cache (the rows are not kept). The windows, the
//! pieces and the encoding do not depend on the thread count, so neither does the output.

use std::io::IsTerminal;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use stewart_vib::{Evaluator, Grid, Row, Shard, Summary, WINDOW_POSES, fmt_pose, pieces};

use super::load_platform;
use super::metadata::footer_metadata;
use crate::cli::{self, ShardArg, SweepArgs};
use crate::format::{self, Format, Out, Writer};
use crate::input_error;
use crate::output::{self, TempOutput};
use crate::pipeline::{self, Encode, Stopped};
use crate::signals;

/// The sweep was stopped by a signal (see `signals`).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Interrupted {
    /// The output went to stdout, where what was written stays written.
    pub(crate) to_stdout: bool,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.to_stdout { "the output on stdout is incomplete" } else { "no output was written" })
    }
}

impl std::error::Error for Interrupted {}

/// The sweep of `args`: the map into `--out`, the summary on stderr.
pub(crate) fn run(args: &SweepArgs) -> Result<()> {
    let started = Instant::now();
    let platform = load_platform(args.model.platform.as_deref())?;
    if args.grid.trim().is_empty() {
        // most likely an unset shell variable: refuse rather than sweep the home pose alone
        return Err(input_error(format!(
            "--grid {:?}: the grid is empty; name at least one axis (e.g. --grid z={} for the home pose alone), or leave --grid out for the default grid {}",
            args.grid,
            platform.home().position.z,
            cli::DEFAULT_GRID
        )));
    }
    let grid =
        Grid::parse(&args.grid, platform.home()).map_err(|e| input_error(format!("--grid {:?}: {e}", args.grid)))?;
    let shard = match args.shard {
        None => Shard::whole(),
        Some(ShardArg::Fixed(s)) => s,
        Some(ShardArg::SlurmArray) => {
            Shard::from_slurm_array(|v| std::env::var(v).ok()).map_err(|e| input_error(format!("--shard auto: {e}")))?
        }
    };
    let ids = shard.range(grid.pose_count());
    let count = ids.end - ids.start;
    if count > args.max_poses {
        let of = if shard.count() > 1 {
            format!(" (shard {shard} of a {}-pose grid)", grid.pose_count())
        } else {
            String::new()
        };
        return Err(input_error(format!(
            "--grid {:?}: {count} poses{of} is more than --max-poses {}; raise --max-poses (e.g. --max-poses {count}) if this is intended",
            args.grid, args.max_poses
        )));
    }
    let out: PathBuf = args.out.clone().ok_or_else(|| input_error("--out is required for a sweep"))?;
    let format = output::resolve_format(&out, args.format)?;
    if let (cli::Format::Csv, Some(c)) = (format, args.compression) {
        return Err(input_error(format!(
            "--compression {}: applies to Parquet only, and the output {:?} is CSV; leave --compression out, or write a .parquet file",
            c.to_possible_value().map_or_else(String::new, |v| v.get_name().to_owned()),
            out.display().to_string()
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.map_or(0, usize::from))
        .build()
        .context("could not start the worker threads")?;

    // from here on an interruption stops the sweep between windows
    let stop = signals::install();
    // open the output before the long work, so that a bad path fails at once
    let to_stdout = out == Path::new("-");
    let (temp, sink): (Option<TempOutput>, Out) = if to_stdout {
        (None, Box::new(output::stdout()))
    } else {
        let (t, w) = TempOutput::create(&out)?;
        (Some(t), Box::new(w))
    };
    // a loaded platform's maps hold the `load` group too
    let columns = &stewart_vib::with_platform_defaults(&args.columns.0, &platform);
    let opened = match format {
        cli::Format::Parquet => {
            let metadata = footer_metadata(&platform, &grid, args, columns, shard, &ids);
            let compression = args.compression.unwrap_or_default();
            Opened::Parquet(Box::new(format::parquet::open(sink, columns, metadata, compression)?))
        }
        cli::Format::Csv => Opened::Csv(format::csv::open(sink, columns)?),
    };

    let progress = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(count);
        bar.set_style(progress_style());
        bar
    };
    let basis = stewart_vib::DampingBasis::of(&platform);
    let evaluator = Evaluator::new(platform, args.model.frame, columns);
    let result = match opened {
        Opened::Parquet(w) => sweep(&evaluator, &grid, ids, &pool, *w, &progress, &stop),
        Opened::Csv(w) => sweep(&evaluator, &grid, ids, &pool, w, &progress, &stop),
    };
    progress.finish_and_clear();
    let interrupted = || anyhow::Error::from(Interrupted { to_stdout });
    let summary = result.map_err(|e| if e.is::<Stopped>() { interrupted() } else { e })?;
    if signals::received().is_some() {
        // the signal came after the last window: still an interruption
        return Err(interrupted());
    }
    if let Some(t) = temp {
        t.commit()?;
    }
    if !args.quiet {
        let elapsed: Duration = started.elapsed();
        eprint!("{}", summary.report(&basis, Some(elapsed)));
        if !to_stdout {
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}

/// The writer of `--format`, opened.
enum Opened {
    Parquet(Box<Writer<format::parquet::Parquet>>),
    Csv(Writer<format::csv::Csv>),
}

/// Evaluate the poses `ids` of `grid` in `pool` and write them with `writer`, in pose-id
/// order (see [`pipeline::run`]); `stop` is checked between windows. Returns the summary
/// of the rows.
pub(crate) fn sweep<F: Format>(
    evaluator: &Evaluator,
    grid: &Grid,
    ids: Range<u64>,
    pool: &rayon::ThreadPool,
    writer: Writer<F>,
    progress: &ProgressBar,
    stop: &AtomicBool,
) -> Result<Summary> {
    let Writer { format, encoder, sink } = writer;
    let encoder = Summarised { encoder, summary: Summary::default() };
    let windows = pipeline::windows(ids, WINDOW_POSES, pieces);
    let evaluate = |piece| evaluate_piece(evaluator, grid, &format, piece);
    let done = pipeline::run(pool, windows, evaluate, encoder, sink, &|n| progress.inc(n), stop)?;
    Ok(done.summary)
}

/// A format's encoder, and the summary of the rows, merged in pose-id order as the
/// windows are encoded.
struct Summarised<E> {
    encoder: E,
    summary: Summary,
}

impl<E: Encode> Encode for Summarised<E> {
    type Piece = (Summary, E::Piece);
    type Chunk = E::Chunk;

    fn encode(&mut self, window: Vec<Self::Piece>) -> Result<Vec<E::Chunk>> {
        let mut pieces = Vec::with_capacity(window.len());
        for (summary, piece) in window {
            self.summary.merge(&summary);
            pieces.push(piece);
        }
        self.encoder.encode(pieces)
    }

    fn flush(&mut self) -> Result<Vec<E::Chunk>> {
        self.encoder.flush()
    }
}

/// The pose ids `ids` (a piece of a window), evaluated ([`Evaluator::evaluate_ids`]: the
/// rows do not depend on the windows, the pieces or the thread count), summarised and laid
/// out by `format` at once, while the rows are in cache.
fn evaluate_piece<F: Format>(
    evaluator: &Evaluator,
    grid: &Grid,
    format: &F,
    ids: Range<u64>,
) -> Result<(Summary, F::Piece)> {
    let rows = evaluate_rows(evaluator, grid, ids)?;
    let mut summary = Summary::default();
    summary.add_all(&rows);
    Ok((summary, format.prepare(&rows)))
}

/// The rows of `ids`, with the failing pose named in an error.
fn evaluate_rows(evaluator: &Evaluator, grid: &Grid, ids: Range<u64>) -> Result<Vec<Row>> {
    let mut rows = Vec::with_capacity(usize::try_from(ids.end - ids.start).unwrap_or(0));
    match evaluator.evaluate_ids(grid, ids.clone(), &mut rows) {
        Ok(()) => Ok(rows),
        Err(e) => Err(failing_pose(evaluator, grid, ids.clone())
            .unwrap_or_else(|| anyhow::Error::new(e).context(format!("poses {}..{}", ids.start, ids.end)))),
    }
}

/// The first pose of `ids` that fails on its own, with its id and coordinates in the error.
fn failing_pose(evaluator: &Evaluator, grid: &Grid, ids: Range<u64>) -> Option<anyhow::Error> {
    ids.into_iter().find_map(|id| {
        let c = grid.coordinates_deg(id);
        evaluator
            .evaluate_id(grid, id)
            .err()
            .map(|e| anyhow::Error::new(e).context(format!("pose {id} ({})", fmt_pose(&c))))
    })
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
    use std::sync::{Arc, Mutex};

    use stewart_vib::{Column, DEFAULT_COLUMNS, FrameChoice, Platform};

    use super::*;
    use crate::pipeline::{QUEUED, Sink};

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

    /// What a [`Recorder`] saw: the pose ids encoded, in order, and whether it finished.
    type Log = Arc<Mutex<(Vec<u64>, bool)>>;

    /// A format that records the pose ids of its rows (encoder) and whether it was
    /// finished (sink).
    struct Recorder(Log);

    impl Format for Recorder {
        type Piece = Vec<u64>;
        type Chunk = ();
        type Encoder = Recorder;
        type Sink = Recorder;
        fn prepare(&self, rows: &[Row]) -> Vec<u64> {
            rows.iter().map(|r| r.pose_id).collect()
        }
    }

    impl Encode for Recorder {
        type Piece = Vec<u64>;
        type Chunk = ();
        fn encode(&mut self, window: Vec<Vec<u64>>) -> Result<Vec<()>> {
            for p in window {
                self.0.lock().unwrap().0.extend(p);
            }
            Ok(vec![()])
        }
        fn flush(&mut self) -> Result<Vec<()>> {
            Ok(Vec::new())
        }
    }

    impl Sink for Recorder {
        type Chunk = ();
        fn write(&mut self, (): ()) -> Result<()> {
            Ok(())
        }
        fn finish(self) -> Result<()> {
            self.0.lock().unwrap().1 = true;
            Ok(())
        }
    }

    fn recorder() -> (Log, Writer<Recorder>) {
        let log = Log::default();
        let writer =
            Writer { format: Recorder(log.clone()), encoder: Recorder(log.clone()), sink: Recorder(log.clone()) };
        (log, writer)
    }

    fn setup() -> (Evaluator, Grid, rayon::ThreadPool) {
        let p = Platform::default();
        let grid = Grid::parse("x=-0.1:0.1:3,y=-0.1:0.1:3,yaw=-10:10:5", p.home()).unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        (Evaluator::reference(p, FrameChoice::Com), grid, pool)
    }

    #[test]
    fn rows_arrive_in_pose_id_order_and_finish() {
        let (e, grid, pool) = setup();
        let (log, writer) = recorder();
        let stop = AtomicBool::new(false);
        let s = sweep(&e, &grid, 3..40, &pool, writer, &ProgressBar::hidden(), &stop).unwrap();
        let (ids, finished) = log.lock().unwrap().clone();
        assert_eq!(ids, (3..40).collect::<Vec<_>>());
        assert!(finished);
        let mut one = Summary::default();
        one.add_all(&(3..40).map(|id| e.evaluate_id(&grid, id).unwrap()).collect::<Vec<_>>());
        assert_eq!(s, one);
    }

    /// Windows of the sweep arrive in order on any thread count, and the summary is the one
    /// of a single pass.
    #[test]
    fn many_windows_arrive_in_order_on_one_and_two_threads() {
        let p = Platform::default();
        let grid = Grid::parse("x=-0.3:0.3:31,y=-0.3:0.3:31,yaw=-20:20:200", p.home()).unwrap();
        let e = Evaluator::new(p, FrameChoice::Com, &DEFAULT_COLUMNS);
        let ids = 77..grid.pose_count() - 5;
        assert!(ids.end - ids.start > (QUEUED as u64 + 3) * WINDOW_POSES);
        let mut rows = Vec::new();
        e.evaluate_ids(&grid, ids.clone(), &mut rows).unwrap();
        let mut one = Summary::default();
        one.add_all(&rows);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let (log, writer) = recorder();
            let s =
                sweep(&e, &grid, ids.clone(), &pool, writer, &ProgressBar::hidden(), &AtomicBool::new(false)).unwrap();
            let (got, finished) = log.lock().unwrap().clone();
            assert!(got == ids.clone().collect::<Vec<_>>() && finished, "{threads} threads");
            assert_eq!(s, one, "{threads} threads");
        }
    }

    #[test]
    fn a_stop_request_abandons_the_writer() {
        let (e, grid, pool) = setup();
        let (log, writer) = recorder();
        let stop = AtomicBool::new(true);
        let err = sweep(&e, &grid, 0..45, &pool, writer, &ProgressBar::hidden(), &stop).unwrap_err();
        assert!(err.downcast_ref::<Stopped>().is_some());
        assert!(!log.lock().unwrap().1, "finish must not run after an interrupt");
    }

    /// The CSV lines of the pieces of `ids`, evaluated in `pool`, and their merged summary.
    fn lines(
        pool: &rayon::ThreadPool,
        e: &Evaluator,
        grid: &Grid,
        csv: &format::csv::Csv,
        ids: Range<u64>,
    ) -> (Vec<u8>, Summary) {
        use rayon::prelude::*;
        let pieces: Vec<Range<u64>> = pieces(ids).collect();
        let evaluated: Vec<(Summary, Vec<u8>)> = pool
            .install(|| pieces.into_par_iter().map(|p| evaluate_piece(e, grid, csv, p)).collect::<Result<_>>())
            .unwrap();
        let mut s = Summary::default();
        let mut out = Vec::new();
        for (summary, b) in evaluated {
            s.merge(&summary);
            out.extend(b);
        }
        (out, s)
    }

    /// A CSV layout of `columns` (its header dropped).
    fn csv(columns: &[Column]) -> format::csv::Csv {
        format::csv::open(Box::new(std::io::sink()), columns).unwrap().format
    }

    #[test]
    fn windows_match_one_sequential_evaluation() {
        // every column as shortest round-trip text: equal text is equal bits
        let layout = csv(&Column::all());
        let (e, grid, pool) = setup();
        let (text, summary) = lines(&pool, &e, &grid, &layout, 0..45);
        let mut one = Vec::new();
        e.evaluate_ids(&grid, 0..45, &mut one).unwrap();
        let want = layout.prepare(&one);
        assert_eq!(String::from_utf8(text).unwrap(), String::from_utf8(want).unwrap());
        let mut s = Summary::default();
        s.add_all(&one);
        assert_eq!(summary, s);
        // the fast kernel, warm-started: windows and pieces (1024 ids) change nothing
        let layout = csv(&DEFAULT_COLUMNS);
        let p = Platform::default();
        let fast = Evaluator::new(p.clone(), FrameChoice::Com, &DEFAULT_COLUMNS);
        assert!(fast.is_fast());
        let big = Grid::parse("x=-0.1:0.1:5,y=-0.1:0.1:7,yaw=-10:10:90", p.home()).unwrap();
        let mut whole = Vec::new();
        fast.evaluate_ids(&big, 0..big.pose_count(), &mut whole).unwrap();
        let want = layout.prepare(&whole);
        let mut got = Vec::new();
        for lo in (0..big.pose_count()).step_by(777) {
            got.extend(lines(&pool, &fast, &big, &layout, lo..big.pose_count().min(lo + 777)).0);
        }
        assert!(got == want, "windows of 777 poses differ from one pass");
    }
}
