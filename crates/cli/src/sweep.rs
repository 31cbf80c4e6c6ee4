//! The windowed parallel sweep. Pose ids are cut into windows of [`WINDOW`]; each window is
//! evaluated in parallel (rayon, order preserved) and handed to a writer thread, which
//! writes window `n` while window `n + 1` is computed. At most three windows are alive at
//! once, so memory does not grow with the grid; the window size does not depend on the
//! thread count, so neither does the output.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::sync_channel;

use anyhow::{Context, Result, anyhow};
use indicatif::ProgressBar;
use rayon::prelude::*;
use stewart_vib::{Evaluator, Grid, Row};

use crate::summary::{Summary, fmt_pose};
use crate::writer::RowWriter;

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

/// Evaluate the poses `ids` of `grid` in `pool` and write them, in pose-id order, with
/// `writer` (finished only when every window went through). `stop` is checked between
/// windows. Returns the summary of the rows.
pub(crate) fn run(
    evaluator: &Evaluator,
    grid: &Grid,
    ids: Range<u64>,
    pool: &rayon::ThreadPool,
    writer: Box<dyn RowWriter>,
    progress: &ProgressBar,
    stop: &AtomicBool,
) -> Result<Summary> {
    let mut summary = Summary::default();
    std::thread::scope(|scope| {
        // Some(window) to write, None to finish; a closed channel without None abandons.
        let (tx, rx) = sync_channel::<Option<Vec<Row>>>(1);
        let writer_thread = scope.spawn(move || -> Result<()> {
            let mut writer = writer;
            while let Ok(msg) = rx.recv() {
                match msg {
                    Some(rows) => writer.write_window(&rows)?,
                    None => return writer.finish(),
                }
            }
            Ok(())
        });
        let computed = (|| -> Result<()> {
            let mut lo = ids.start;
            while lo < ids.end {
                if stop.load(Ordering::SeqCst) {
                    return Err(Interrupted.into());
                }
                let hi = ids.end.min(lo + WINDOW);
                let rows = evaluate_window(evaluator, grid, lo..hi, pool)?;
                summary.add_all(&rows);
                progress.inc(hi - lo);
                if tx.send(Some(rows)).is_err() {
                    // the writer failed: its error is the one to report
                    return Ok(());
                }
                lo = hi;
            }
            if stop.load(Ordering::SeqCst) {
                return Err(Interrupted.into());
            }
            let _ = tx.send(None);
            Ok(())
        })();
        drop(tx);
        let written = writer_thread.join().map_err(|_| anyhow!("the writer thread panicked"))?;
        computed?;
        written
    })?;
    Ok(summary)
}

/// The rows of the pose ids `ids`, in order, evaluated in parallel.
pub(crate) fn evaluate_window(
    evaluator: &Evaluator,
    grid: &Grid,
    ids: Range<u64>,
    pool: &rayon::ThreadPool,
) -> Result<Vec<Row>> {
    let n = usize::try_from(ids.end - ids.start).context("window too large")?;
    pool.install(|| {
        (0..n)
            .into_par_iter()
            .map(|i| {
                let id = ids.start + i as u64;
                let c = grid.coordinates(id);
                evaluator.evaluate(id, c).with_context(|| format!("pose {id} ({})", fmt_pose(&c)))
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use stewart_vib::{FrameChoice, Platform};

    use super::*;

    /// Records the pose ids it is given.
    struct Recorder(Arc<Mutex<(Vec<u64>, bool)>>);

    impl RowWriter for Recorder {
        fn write_window(&mut self, rows: &[Row]) -> Result<()> {
            self.0.lock().unwrap().0.extend(rows.iter().map(|r| r.pose_id));
            Ok(())
        }
        fn finish(self: Box<Self>) -> Result<()> {
            self.0.lock().unwrap().1 = true;
            Ok(())
        }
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
        let log = Arc::new(Mutex::new((Vec::new(), false)));
        let stop = AtomicBool::new(false);
        let s = run(&e, &grid, 3..40, &pool, Box::new(Recorder(log.clone())), &ProgressBar::hidden(), &stop).unwrap();
        let (ids, finished) = log.lock().unwrap().clone();
        assert_eq!(ids, (3..40).collect::<Vec<_>>());
        assert!(finished);
        assert_eq!(s.poses, 37);
    }

    #[test]
    fn a_stop_request_abandons_the_writer() {
        let (e, grid, pool) = setup();
        let log = Arc::new(Mutex::new((Vec::new(), false)));
        let stop = AtomicBool::new(true);
        let err =
            run(&e, &grid, 0..45, &pool, Box::new(Recorder(log.clone())), &ProgressBar::hidden(), &stop).unwrap_err();
        assert!(err.downcast_ref::<Interrupted>().is_some());
        assert!(!log.lock().unwrap().1, "finish must not run after an interrupt");
    }

    #[test]
    fn window_rows_match_sequential_evaluation() {
        let (e, grid, pool) = setup();
        let rows = evaluate_window(&e, &grid, 0..45, &pool).unwrap();
        for (id, r) in (0..45).zip(&rows) {
            assert_eq!(*r, e.evaluate(id, grid.coordinates(id)).unwrap());
        }
    }
}
