//! The windowed parallel sweep. Pose ids are cut into windows of [`WINDOW`]; in the thread
//! pool, windows are evaluated one after the other (each in pieces of [`PIECE`] poses,
//! summarised and laid out for the writer as soon as they are evaluated) while the
//! evaluated windows are encoded, in order, by a task of the same pool (the Parquet
//! encoding column by column), and a writer thread appends the encoded bytes to the
//! output. At most [`QUEUED`] + 2 windows are alive at once, laid out (their rows are not
//! kept), so memory does not grow with the grid; the windows, the pieces and the encoding
//! do not depend on the thread count, so neither does the output.

use std::collections::VecDeque;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::sync::{Mutex, MutexGuard};

use anyhow::{Result, anyhow};
use indicatif::ProgressBar;
use rayon::prelude::*;
use stewart_vib::{Evaluator, Grid, Row, warm_pieces};

use crate::summary::{Summary, fmt_pose};
use crate::writer::{Encoded, Encoder, Layout, Prepared, Writer};

/// Poses per window.
pub(crate) const WINDOW: u64 = 1 << 15;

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

/// Windows evaluated but not yet encoded, at most: the evaluation runs ahead of the
/// encoding by this much before it helps with it.
const QUEUED: usize = 2;

/// Evaluate the poses `ids` of `grid` in `pool`, lay them out and encode them with
/// `writer` (in `pool` too) and write them, in pose-id order, with its sink on a thread of
/// its own (finished only when every window went through). `stop` is checked between
/// windows. Returns the summary of the rows.
///
/// The windows are evaluated one after the other, each in parallel pieces; each evaluated
/// window is queued for the encoding, which runs as a task of the same pool (one window at
/// a time, in order, its columns in parallel), so the two overlap with no barrier: a
/// worker that finds no evaluation piece left takes encoding work, and the other way
/// round. The evaluation waits (helping with the pool's tasks) only when [`QUEUED`]
/// windows wait for the encoding.
pub(crate) fn run(
    evaluator: &Evaluator,
    grid: &Grid,
    ids: Range<u64>,
    pool: &rayon::ThreadPool,
    writer: Writer,
    progress: &ProgressBar,
    stop: &AtomicBool,
) -> Result<Summary> {
    let Writer { layout, encoder, sink } = writer;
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
        let pipeline = Pipeline { queue: Mutex::new(Queue::default()), encoder: Mutex::new(encoder), tx, progress };
        let computed = pool.install(|| {
            rayon::scope(|tasks| -> Result<()> {
                let mut lo = ids.start;
                while lo < ids.end {
                    if stop.load(Ordering::SeqCst) {
                        return Err(Interrupted::default().into());
                    }
                    let hi = ids.end.min(lo + WINDOW);
                    let pieces = evaluate_window(evaluator, grid, lo..hi, &layout)?;
                    let mut laid_out = Vec::with_capacity(pieces.len());
                    let mut poses = 0;
                    for p in pieces {
                        poses += p.summary.poses;
                        summary.merge(&p.summary);
                        laid_out.push(p.data);
                    }
                    if !pipeline.wait(|q| q.windows.len() < QUEUED)? {
                        return Ok(()); // the writer thread stopped: its error is reported
                    }
                    let mut q = pipeline.lock();
                    q.windows.push_back((poses, laid_out));
                    if !q.active {
                        q.active = true;
                        tasks.spawn(|_| pipeline.drive());
                    }
                    drop(q);
                    lo = hi;
                }
                if !pipeline.wait(|q| !q.active)? {
                    return Ok(());
                }
                if stop.load(Ordering::SeqCst) {
                    return Err(Interrupted::default().into());
                }
                let rest = pipeline.encoder.lock().map_err(|_| anyhow!("the encoder panicked"))?.flush()?;
                if pipeline.tx.send(Some(rest)).is_ok() {
                    let _ = pipeline.tx.send(None);
                }
                Ok(())
            })
        });
        drop(pipeline);
        let written = writer_thread.join().map_err(|_| anyhow!("the writer thread panicked"))?;
        computed?;
        written
    })?;
    Ok(summary)
}

/// The windows waiting for the encoder.
#[derive(Default)]
struct Queue {
    /// Each window's poses and laid-out pieces, in order.
    windows: VecDeque<(u64, Vec<Prepared>)>,
    /// Whether an encoding task is running (it takes the windows in order until none is left).
    active: bool,
    /// The encoding failed.
    error: Option<anyhow::Error>,
    /// The writer thread stopped taking output.
    closed: bool,
}

/// The encoding side of [`run`].
struct Pipeline<'a> {
    queue: Mutex<Queue>,
    encoder: Mutex<Box<dyn Encoder>>,
    tx: SyncSender<Option<Vec<Encoded>>>,
    progress: &'a ProgressBar,
}

impl Pipeline<'_> {
    fn lock(&self) -> MutexGuard<'_, Queue> {
        self.queue.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The encoding task: the queued windows in order, until none is left.
    fn drive(&self) {
        loop {
            let (poses, window) = {
                let mut q = self.lock();
                match q.windows.pop_front() {
                    Some(w) if q.error.is_none() && !q.closed => w,
                    _ => {
                        q.windows.clear();
                        q.active = false;
                        return;
                    }
                }
            };
            let encoded = match self.encoder.lock() {
                Ok(mut e) => e.encode(window),
                Err(_) => Err(anyhow!("the encoder panicked")),
            };
            match encoded {
                Ok(e) => {
                    self.progress.inc(poses);
                    if !e.is_empty() && self.tx.send(Some(e)).is_err() {
                        self.lock().closed = true;
                    }
                }
                Err(e) => self.lock().error = Some(e),
            }
        }
    }

    /// Help with the pool's tasks until `done` holds of the queue; `Ok(false)` if the
    /// writer thread stopped, the encoding's error if it failed.
    fn wait(&self, done: impl Fn(&Queue) -> bool) -> Result<bool> {
        loop {
            {
                let mut q = self.lock();
                if let Some(e) = q.error.take() {
                    return Err(e);
                }
                if q.closed {
                    return Ok(false);
                }
                if done(&q) {
                    return Ok(true);
                }
            }
            if !matches!(rayon::yield_now(), Some(rayon::Yield::Executed)) {
                std::thread::yield_now();
            }
        }
    }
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
        let p = Platform::default();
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

    /// Windows queued for the encoding task arrive in order on any thread count, and the
    /// summary is the one of a single pass.
    #[test]
    fn many_windows_arrive_in_order_on_one_and_two_threads() {
        let p = Platform::default();
        let grid = Grid::parse("x=-0.3:0.3:31,y=-0.3:0.3:31,yaw=-20:20:200", &p.home).unwrap();
        let e = Evaluator::for_columns(p, FrameChoice::Com, &DEFAULT_COLUMNS);
        let ids = 77..grid.len() - 5;
        assert!(ids.end - ids.start > (QUEUED as u64 + 3) * WINDOW);
        let mut rows = Vec::new();
        e.evaluate_ids(&grid, ids.clone(), &mut rows).unwrap();
        let mut one = Summary::default();
        one.add_all(&rows);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let (log, writer) = recorder();
            let s =
                run(&e, &grid, ids.clone(), &pool, writer, &ProgressBar::hidden(), &AtomicBool::new(false)).unwrap();
            let (got, finished) = log.lock().unwrap().clone();
            assert!(got == ids.clone().collect::<Vec<_>>() && finished, "{threads} threads");
            assert_eq!(s, one, "{threads} threads");
        }
    }

    /// Fails on its third window.
    struct Failing(usize);

    impl Encoder for Failing {
        fn encode(&mut self, _: Vec<Prepared>) -> Result<Vec<Encoded>> {
            self.0 += 1;
            if self.0 == 3 { Err(anyhow!("disk on fire")) } else { Ok(vec![Encoded::Bytes(Vec::new())]) }
        }
        fn flush(&mut self) -> Result<Vec<Encoded>> {
            Ok(Vec::new())
        }
    }

    #[test]
    fn an_encoding_error_stops_the_sweep_unfinished() {
        let p = Platform::default();
        let grid = Grid::parse("x=-0.1:0.1:20,y=-0.1:0.1:20,yaw=-10:10:2000", &p.home).unwrap();
        let e = Evaluator::for_columns(p, FrameChoice::Com, &DEFAULT_COLUMNS);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let (log, mut writer) = recorder();
            writer.encoder = Box::new(Failing(0));
            let err = run(&e, &grid, 0..grid.len(), &pool, writer, &ProgressBar::hidden(), &AtomicBool::new(false))
                .unwrap_err();
            assert!(err.to_string().contains("disk on fire"), "{err}");
            assert!(!log.lock().unwrap().1, "finish must not run after an error");
        }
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
        let p = Platform::default();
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
