//! The windowed parallel sweep. Pose ids are cut into windows of [`WINDOW`]; in the thread
//! pool, window `n + 1` is evaluated while window `n` is encoded (both in parallel: the
//! evaluation in pieces of [`PIECE`] poses, each summarised and laid out for the writer as
//! soon as it is evaluated; the Parquet encoding column by column), and a writer thread
//! appends the encoded bytes to the output. At most three windows are alive at once, laid
//! out (their rows are not kept), so memory does not grow with the grid; the windows, the
//! pieces and the encoding do not depend on the thread count, so neither does the output.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::sync_channel;

use anyhow::{Result, anyhow};
use indicatif::ProgressBar;
use rayon::prelude::*;
use stewart_vib::{Evaluator, Grid, Row, warm_pieces};

use crate::summary::{Summary, fmt_pose};
use crate::writer::{Encoded, Layout, Prepared, Writer};

/// Poses per window.
pub(crate) const WINDOW: u64 = 1 << 15;

/// The sweep was stopped by Ctrl-C.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Interrupted;

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("interrupted; no output was written")
    }
}

impl std::error::Error for Interrupted {}

/// Evaluate the poses `ids` of `grid` in `pool`, lay them out and encode them with
/// `writer` (in `pool` too) and write them, in pose-id order, with its sink on a thread of
/// its own (finished only when every window went through). `stop` is checked between
/// windows. Returns the summary of the rows.
pub(crate) fn run(
    evaluator: &Evaluator,
    grid: &Grid,
    ids: Range<u64>,
    pool: &rayon::ThreadPool,
    writer: Writer,
    progress: &ProgressBar,
    stop: &AtomicBool,
) -> Result<Summary> {
    let Writer { layout, mut encoder, sink } = writer;
    let mut summary = Summary::default();
    std::thread::scope(|scope| {
        // Some(output) to write, None to finish; a closed channel without None abandons.
        let (tx, rx) = sync_channel::<Option<Vec<Encoded>>>(1);
        let writer_thread = scope.spawn(move || -> Result<()> {
            let mut sink = sink;
            while let Ok(msg) = rx.recv() {
                match msg {
                    Some(encoded) => {
                        for e in encoded {
                            sink.write(e)?;
                        }
                    }
                    None => return sink.finish(),
                }
            }
            Ok(())
        });
        let computed = (|| -> Result<()> {
            // the window evaluated but not yet encoded
            let mut pending: Option<Vec<Piece>> = None;
            let mut lo = ids.start;
            loop {
                if stop.load(Ordering::SeqCst) {
                    return Err(Interrupted.into());
                }
                let hi = ids.end.min(lo + WINDOW);
                let (window, encoded) = pool.install(|| {
                    rayon::join(
                        || (lo < hi).then(|| evaluate_window(evaluator, grid, lo..hi, &layout)).transpose(),
                        || {
                            let pieces = pending.take()?;
                            let mut laid_out = Vec::with_capacity(pieces.len());
                            let mut poses = 0;
                            for p in pieces {
                                poses += p.summary.poses;
                                summary.merge(&p.summary);
                                laid_out.push(p.data);
                            }
                            Some((poses, encoder.encode(laid_out)))
                        },
                    )
                });
                if let Some((poses, encoded)) = encoded {
                    progress.inc(poses);
                    let e = encoded?;
                    if !e.is_empty() && tx.send(Some(e)).is_err() {
                        // the writer failed: its error is the one to report
                        return Ok(());
                    }
                }
                pending = window?;
                if pending.is_none() {
                    break;
                }
                lo = hi;
            }
            if stop.load(Ordering::SeqCst) {
                return Err(Interrupted.into());
            }
            let rest = pool.install(|| encoder.flush())?;
            if tx.send(Some(rest)).is_ok() {
                let _ = tx.send(None);
            }
            Ok(())
        })();
        drop(tx);
        let written = writer_thread.join().map_err(|_| anyhow!("the writer thread panicked"))?;
        computed?;
        written
    })?;
    Ok(summary)
}

/// Pose ids per parallel task of a window (whole warm-start blocks).
pub(crate) const PIECE: u64 = 1024;

/// A piece of a window: its rows laid out for the writer, and their summary.
pub(crate) struct Piece {
    data: Prepared,
    summary: Summary,
}

/// The pose ids `ids`, in order, evaluated in parallel (in the current pool) in pieces on
/// warm-start block boundaries ([`Evaluator::evaluate_ids`]: the rows do not depend on
/// the windows, the pieces or the thread count), each piece summarised and laid out by
/// `layout` at once, while its rows are in cache; the rows are not kept.
pub(crate) fn evaluate_window(
    evaluator: &Evaluator,
    grid: &Grid,
    ids: Range<u64>,
    layout: &Layout,
) -> Result<Vec<Piece>> {
    let pieces: Vec<Range<u64>> = warm_pieces(ids, PIECE).collect();
    pieces
        .into_par_iter()
        .map(|piece| {
            let rows = evaluate_piece(evaluator, grid, piece)?;
            let mut summary = Summary::default();
            summary.add_all(&rows);
            Ok(Piece { data: layout.prepare(&rows), summary })
        })
        .collect()
}

/// The rows of `ids`, with the failing pose named in an error.
fn evaluate_piece(evaluator: &Evaluator, grid: &Grid, ids: Range<u64>) -> Result<Vec<Row>> {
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
        let c = grid.coordinates(id);
        evaluator.evaluate(id, c).err().map(|e| anyhow::Error::new(e).context(format!("pose {id} ({})", fmt_pose(&c))))
    })
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use stewart_vib::{Column, DEFAULT_COLUMNS, FrameChoice, Platform};

    use super::*;
    use crate::writer::{Encoder, Sink};

    /// Records the pose ids it is given (encoder, from one-column CSV lines) and whether it
    /// was finished (sink).
    #[derive(Clone)]
    struct Recorder(Arc<Mutex<(Vec<u64>, bool)>>);

    impl Encoder for Recorder {
        fn encode(&mut self, window: Vec<Prepared>) -> Result<Vec<Encoded>> {
            for p in window {
                let Prepared::Bytes(b) = p else { panic!("CSV lines expected") };
                let text = String::from_utf8(b).unwrap();
                self.0.lock().unwrap().0.extend(text.lines().map(|l| l.parse::<u64>().unwrap()));
            }
            Ok(vec![Encoded::Bytes(Vec::new())])
        }
        fn flush(&mut self) -> Result<Vec<Encoded>> {
            Ok(Vec::new())
        }
    }

    impl Sink for Recorder {
        fn write(&mut self, _: Encoded) -> Result<()> {
            Ok(())
        }
        fn finish(self: Box<Self>) -> Result<()> {
            self.0.lock().unwrap().1 = true;
            Ok(())
        }
    }

    type Log = Arc<Mutex<(Vec<u64>, bool)>>;

    fn recorder() -> (Log, Writer) {
        let r = Recorder(Arc::new(Mutex::new((Vec::new(), false))));
        let log = r.0.clone();
        (log, Writer { layout: Layout::Csv(vec![Column::PoseId]), encoder: Box::new(r.clone()), sink: Box::new(r) })
    }

    fn setup() -> (Evaluator, Grid, rayon::ThreadPool) {
        let p = Platform::default_platform();
        let grid = Grid::parse("x=-0.1:0.1:3,y=-0.1:0.1:3,yaw=-10:10:5", &p.home).unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        (Evaluator::new(p, FrameChoice::Com), grid, pool)
    }

    #[test]
    fn rows_arrive_in_pose_id_order_and_finish() {
        let (e, grid, pool) = setup();
        let (log, writer) = recorder();
        let stop = AtomicBool::new(false);
        let s = run(&e, &grid, 3..40, &pool, writer, &ProgressBar::hidden(), &stop).unwrap();
        let (ids, finished) = log.lock().unwrap().clone();
        assert_eq!(ids, (3..40).collect::<Vec<_>>());
        assert!(finished);
        let mut one = Summary::default();
        one.add_all(&(3..40).map(|id| e.evaluate(id, grid.coordinates(id)).unwrap()).collect::<Vec<_>>());
        assert_eq!(s, one);
    }

    #[test]
    fn a_stop_request_abandons_the_writer() {
        let (e, grid, pool) = setup();
        let (log, writer) = recorder();
        let stop = AtomicBool::new(true);
        let err = run(&e, &grid, 0..45, &pool, writer, &ProgressBar::hidden(), &stop).unwrap_err();
        assert!(err.downcast_ref::<Interrupted>().is_some());
        assert!(!log.lock().unwrap().1, "finish must not run after an interrupt");
    }

    /// The CSV lines of a window's pieces, and their merged summary.
    fn lines(pieces: Vec<Piece>) -> (Vec<u8>, Summary) {
        let mut s = Summary::default();
        let mut out = Vec::new();
        for p in pieces {
            s.merge(&p.summary);
            let Prepared::Bytes(b) = p.data else { panic!("CSV lines expected") };
            out.extend(b);
        }
        (out, s)
    }

    #[test]
    fn windows_match_one_sequential_evaluation() {
        // every column as shortest round-trip text: equal text is equal bits
        let layout = Layout::Csv(Column::all());
        let (e, grid, pool) = setup();
        let (text, summary) = lines(pool.install(|| evaluate_window(&e, &grid, 0..45, &layout)).unwrap());
        let mut one = Vec::new();
        e.evaluate_ids(&grid, 0..45, &mut one).unwrap();
        let Prepared::Bytes(want) = layout.prepare(&one) else { unreachable!() };
        assert_eq!(String::from_utf8(text).unwrap(), String::from_utf8(want).unwrap());
        let mut s = Summary::default();
        s.add_all(&one);
        assert_eq!(summary, s);
        // the fast kernel, warm-started: windows and pieces (1024 ids) change nothing
        let layout = Layout::Csv(DEFAULT_COLUMNS.to_vec());
        let p = Platform::default_platform();
        let fast = Evaluator::for_columns(p.clone(), FrameChoice::Com, &DEFAULT_COLUMNS);
        assert!(fast.is_fast());
        let big = Grid::parse("x=-0.1:0.1:5,y=-0.1:0.1:7,yaw=-10:10:90", &p.home).unwrap();
        let mut whole = Vec::new();
        fast.evaluate_ids(&big, 0..big.len(), &mut whole).unwrap();
        let Prepared::Bytes(want) = layout.prepare(&whole) else { unreachable!() };
        let mut got = Vec::new();
        for lo in (0..big.len()).step_by(777) {
            got.extend(
                lines(pool.install(|| evaluate_window(&fast, &big, lo..big.len().min(lo + 777), &layout)).unwrap()).0,
            );
        }
        assert!(got == want, "windows of 777 poses differ from one pass");
    }
}
