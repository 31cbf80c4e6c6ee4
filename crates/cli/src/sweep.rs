//! The windowed parallel sweep. Pose ids are cut into windows of [`WINDOW`]; in the thread
//! pool, window `n + 1` is evaluated while window `n` is encoded (both in parallel: poses,
//! then columns or blocks of CSV rows), and a writer thread appends the encoded bytes to the
//! output. At most three windows of rows are alive at once, so memory does not grow with
//! the grid; the windows and the encoding do not depend on the thread count, so neither
//! does the output.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::sync_channel;

use anyhow::{Context, Result, anyhow};
use indicatif::ProgressBar;
use rayon::prelude::*;
use stewart_vib::{Evaluator, Grid, Row};

use crate::summary::{Summary, fmt_pose};
use crate::writer::{Encoded, Writer};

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

/// Evaluate the poses `ids` of `grid` in `pool`, encode them with `encoder` (in `pool`
/// too) and write them, in pose-id order, with `sink` on a thread of its own (finished only
/// when every window went through). `stop` is checked between windows. Returns the summary
/// of the rows.
pub(crate) fn run(
    evaluator: &Evaluator,
    grid: &Grid,
    ids: Range<u64>,
    pool: &rayon::ThreadPool,
    (mut encoder, sink): Writer,
    progress: &ProgressBar,
    stop: &AtomicBool,
) -> Result<Summary> {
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
            // the rows evaluated but not yet encoded
            let mut pending: Option<Vec<Row>> = None;
            let mut lo = ids.start;
            loop {
                if stop.load(Ordering::SeqCst) {
                    return Err(Interrupted.into());
                }
                let hi = ids.end.min(lo + WINDOW);
                let (rows, encoded) = pool.install(|| {
                    rayon::join(
                        || (lo < hi).then(|| evaluate_window(evaluator, grid, lo..hi)).transpose(),
                        || pending.as_deref().map(|p| encoder.encode(p)).transpose(),
                    )
                });
                if let Some(p) = pending.take() {
                    summary.add_all(&p);
                    progress.inc(p.len() as u64);
                }
                if let Some(e) = encoded?
                    && !e.is_empty()
                    && tx.send(Some(e)).is_err()
                {
                    // the writer failed: its error is the one to report
                    return Ok(());
                }
                pending = rows?;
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

/// The rows of the pose ids `ids`, in order, evaluated in parallel (in the current pool).
pub(crate) fn evaluate_window(evaluator: &Evaluator, grid: &Grid, ids: Range<u64>) -> Result<Vec<Row>> {
    let n = usize::try_from(ids.end - ids.start).context("window too large")?;
    (0..n)
        .into_par_iter()
        .map(|i| {
            let id = ids.start + i as u64;
            let c = grid.coordinates(id);
            evaluator.evaluate(id, c).with_context(|| format!("pose {id} ({})", fmt_pose(&c)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use stewart_vib::{FrameChoice, Platform};

    use super::*;
    use crate::writer::{Encoder, Sink};

    /// Records the pose ids it is given (encoder) and whether it was finished (sink).
    #[derive(Clone)]
    struct Recorder(Arc<Mutex<(Vec<u64>, bool)>>);

    impl Encoder for Recorder {
        fn encode(&mut self, rows: &[Row]) -> Result<Vec<Encoded>> {
            self.0.lock().unwrap().0.extend(rows.iter().map(|r| r.pose_id));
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
        (r.0.clone(), (Box::new(r.clone()), Box::new(r)))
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
        assert_eq!(s.poses, 37);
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

    #[test]
    fn window_rows_match_sequential_evaluation() {
        let (e, grid, pool) = setup();
        let rows = pool.install(|| evaluate_window(&e, &grid, 0..45)).unwrap();
        for (id, r) in (0..45).zip(&rows) {
            assert_eq!(*r, e.evaluate(id, grid.coordinates(id)).unwrap());
        }
    }
}
