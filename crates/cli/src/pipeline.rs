//! The ordered encoding pipeline, generic over the work: windows of pieces (ranges of ids)
//! are evaluated one window after the other, each window's pieces in parallel in a rayon
//! pool; the evaluated windows are encoded, in id order, by a task of the same pool (an
//! [`Encode`]); and a sink thread appends the encoded chunks to the output (a [`Sink`]).
//! At most [`QUEUED`] + 2 windows are alive at once, so memory does not grow with the
//! number of windows; the encoder sees the windows in order whatever the thread count, so
//! the output depends only on the windows and the pieces.
//!
//! The evaluation and the encoding overlap with no barrier: a worker that finds no
//! evaluation piece left takes encoding work, and the other way round. The evaluation
//! waits (helping with the pool's tasks) only when [`QUEUED`] windows wait for the
//! encoder. A stop request is honoured between windows: the sink is then abandoned, never
//! finished.

use std::collections::VecDeque;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::sync::{Mutex, MutexGuard};

use anyhow::{Result, anyhow};
use rayon::prelude::*;

/// Windows evaluated but not yet encoded, at most: the evaluation runs ahead of the
/// encoding by this much before it helps with it.
pub(crate) const QUEUED: usize = 2;

/// Encodes windows of evaluated pieces, in id order; runs in the pool, one window at a time.
pub(crate) trait Encode: Send {
    /// An evaluated piece.
    type Piece: Send;
    /// What the sink appends.
    type Chunk: Send;
    /// Encode a window (its pieces in id order); returns what is ready for the sink
    /// (possibly nothing yet).
    fn encode(&mut self, window: Vec<Self::Piece>) -> Result<Vec<Self::Chunk>>;
    /// Encode what is still buffered after the last window.
    fn flush(&mut self) -> Result<Vec<Self::Chunk>>;
}

/// Appends encoded chunks to the output; runs on the sink thread.
pub(crate) trait Sink: Send {
    /// What it appends.
    type Chunk: Send;
    /// Append.
    fn write(&mut self, chunk: Self::Chunk) -> Result<()>;
    /// Close the output (a footer, a flush); the output is complete after this.
    fn finish(self) -> Result<()>;
}

/// The pipeline was stopped by a request (the `stop` flag of [`run`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stopped;

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("stopped on request")
    }
}

impl std::error::Error for Stopped {}

/// Evaluate `windows` (each a list of pieces of ids, in id order) in `pool`, each piece by
/// `evaluate`, encode them with `encoder` (in `pool` too) and append the chunks with `sink`
/// on a thread of its own, finished only when every window went through. `progress` is
/// told the ids of each window once it is encoded; `stop` is checked between windows (an
/// error [`Stopped`] then). Returns the encoder, flushed.
pub(crate) fn run<E, S>(
    pool: &rayon::ThreadPool,
    windows: impl Iterator<Item = Vec<Range<u64>>> + Send,
    evaluate: impl Fn(Range<u64>) -> Result<E::Piece> + Sync,
    encoder: E,
    sink: S,
    progress: &(impl Fn(u64) + Sync),
    stop: &AtomicBool,
) -> Result<E>
where
    E: Encode,
    S: Sink<Chunk = E::Chunk>,
{
    std::thread::scope(|scope| {
        // Some(output) to write, None to finish; a closed channel without None abandons.
        let (tx, rx) = sync_channel::<Option<Vec<E::Chunk>>>(1);
        let sink_thread = scope.spawn(move || -> Result<()> {
            let mut sink = sink;
            while let Ok(msg) = rx.recv() {
                match msg {
                    Some(chunks) => {
                        for c in chunks {
                            sink.write(c)?;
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
                for pieces in windows {
                    if stop.load(Ordering::SeqCst) {
                        return Err(Stopped.into());
                    }
                    let ids = pieces.iter().map(|p| p.end - p.start).sum();
                    let evaluated = pieces.into_par_iter().map(&evaluate).collect::<Result<Vec<_>>>()?;
                    if !pipeline.wait(|q| q.windows.len() < QUEUED)? {
                        return Ok(()); // the sink thread stopped: its error is reported
                    }
                    let mut q = pipeline.lock();
                    q.windows.push_back((ids, evaluated));
                    if !q.active {
                        q.active = true;
                        tasks.spawn(|_| pipeline.drive());
                    }
                }
                if !pipeline.wait(|q| !q.active)? {
                    return Ok(());
                }
                if stop.load(Ordering::SeqCst) {
                    return Err(Stopped.into());
                }
                let rest = pipeline.encoder.lock().map_err(|_| anyhow!("the encoder panicked"))?.flush()?;
                if pipeline.tx.send(Some(rest)).is_ok() {
                    let _ = pipeline.tx.send(None);
                }
                Ok(())
            })
        });
        let Pipeline { encoder, tx, .. } = pipeline;
        drop(tx);
        let written = sink_thread.join().map_err(|_| anyhow!("the sink thread panicked"))?;
        computed?;
        written?;
        encoder.into_inner().map_err(|_| anyhow!("the encoder panicked"))
    })
}

/// The windows waiting for the encoder.
struct Queue<P> {
    /// Each window's number of ids and evaluated pieces, in order.
    windows: VecDeque<(u64, Vec<P>)>,
    /// Whether an encoding task is running (it takes the windows in order until none is left).
    active: bool,
    /// The encoding failed.
    error: Option<anyhow::Error>,
    /// The sink thread stopped taking output.
    closed: bool,
}

impl<P> Default for Queue<P> {
    fn default() -> Self {
        Queue { windows: VecDeque::new(), active: false, error: None, closed: false }
    }
}

/// The encoding side of [`run`].
struct Pipeline<'a, E: Encode, G> {
    queue: Mutex<Queue<E::Piece>>,
    encoder: Mutex<E>,
    tx: SyncSender<Option<Vec<E::Chunk>>>,
    progress: &'a G,
}

impl<E: Encode, G: Fn(u64) + Sync> Pipeline<'_, E, G> {
    fn lock(&self) -> MutexGuard<'_, Queue<E::Piece>> {
        self.queue.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The encoding task: the queued windows in order, until none is left.
    fn drive(&self) {
        loop {
            let (ids, window) = {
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
                    (self.progress)(ids);
                    if !e.is_empty() && self.tx.send(Some(e)).is_err() {
                        self.lock().closed = true;
                    }
                }
                Err(e) => self.lock().error = Some(e),
            }
        }
    }

    /// Help with the pool's tasks until `done` holds of the queue; `Ok(false)` if the
    /// sink thread stopped, the encoding's error if it failed.
    fn wait(&self, done: impl Fn(&Queue<E::Piece>) -> bool) -> Result<bool> {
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

/// `ids` cut into windows of `window` ids, each window cut into pieces by `pieces`.
pub(crate) fn windows<I: Iterator<Item = Range<u64>>>(
    ids: Range<u64>,
    window: u64,
    pieces: impl Fn(Range<u64>) -> I + Send,
) -> impl Iterator<Item = Vec<Range<u64>>> + Send {
    let end = ids.end;
    (ids.start..end)
        .step_by(usize::try_from(window).unwrap_or(usize::MAX))
        .map(move |lo| pieces(lo..end.min(lo + window)).collect())
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicU64;
    use std::sync::{Arc, Mutex};

    use super::*;

    /// What a [`Recorder`] saw: the ids encoded, in order, and whether the sink finished.
    type Log = Arc<Mutex<(Vec<u64>, bool)>>;

    /// Records the ids it is given (encoder) and whether it was finished (sink); fails on
    /// window number `fail_at` (1-based) when set.
    #[derive(Debug)]
    struct Recorder {
        log: Log,
        windows: usize,
        fail_at: Option<usize>,
    }

    impl Encode for Recorder {
        type Piece = Vec<u64>;
        type Chunk = Vec<u64>;
        fn encode(&mut self, window: Vec<Vec<u64>>) -> Result<Vec<Vec<u64>>> {
            self.windows += 1;
            if self.fail_at == Some(self.windows) {
                return Err(anyhow!("disk on fire"));
            }
            for p in window {
                self.log.lock().unwrap().0.extend(p);
            }
            Ok(vec![Vec::new()])
        }
        fn flush(&mut self) -> Result<Vec<Vec<u64>>> {
            Ok(Vec::new())
        }
    }

    /// Finishes into the log; fails on chunk number `fail_at` (1-based) when set.
    struct Finisher {
        log: Log,
        chunks: usize,
        fail_at: Option<usize>,
    }

    impl Sink for Finisher {
        type Chunk = Vec<u64>;
        fn write(&mut self, _: Vec<u64>) -> Result<()> {
            self.chunks += 1;
            if self.fail_at == Some(self.chunks) { Err(anyhow!("no space left")) } else { Ok(()) }
        }
        fn finish(self) -> Result<()> {
            self.log.lock().unwrap().1 = true;
            Ok(())
        }
    }

    fn recorder() -> (Log, Recorder, Finisher) {
        let log = Log::default();
        (
            log.clone(),
            Recorder { log: log.clone(), windows: 0, fail_at: None },
            Finisher { log, chunks: 0, fail_at: None },
        )
    }

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
    }

    /// Pieces of 3 ids, the last one possibly shorter.
    fn threes(r: Range<u64>) -> impl Iterator<Item = Range<u64>> {
        let end = r.end;
        (r.start..end).step_by(3).map(move |lo| lo..end.min(lo + 3))
    }

    /// The ids of a piece, evaluated slowly for the first pieces of each window so that
    /// the windows finish out of step with the encoder.
    #[allow(clippy::unnecessary_wraps)] // the pipeline's evaluation returns a Result
    fn ids(r: Range<u64>) -> Result<Vec<u64>> {
        if r.start.is_multiple_of(7) {
            std::thread::yield_now();
        }
        Ok(r.collect())
    }

    #[test]
    fn windows_cut_ids_and_their_pieces() {
        let w: Vec<_> = windows(5..19, 5, threes).collect();
        assert_eq!(w, [vec![5..8, 8..10], vec![10..13, 13..15], vec![15..18, 18..19]]);
        assert_eq!(windows(4..4, 5, threes).count(), 0);
    }

    /// Windows queued for the encoding task arrive in order on one and two threads, every
    /// window's ids reach the progress, and the sink is finished.
    #[test]
    fn many_windows_arrive_in_order_on_one_and_two_threads() {
        let ids_in = 77..4000;
        let window = 50;
        assert!(ids_in.end - ids_in.start > (QUEUED as u64 + 3) * window);
        for threads in [1, 2] {
            let (log, enc, sink) = recorder();
            let done = AtomicU64::new(0);
            let progress = |n| {
                done.fetch_add(n, Ordering::SeqCst);
            };
            let stop = AtomicBool::new(false);
            let enc =
                run(&pool(threads), windows(ids_in.clone(), window, threes), ids, enc, sink, &progress, &stop).unwrap();
            let (got, finished) = log.lock().unwrap().clone();
            assert!(got == ids_in.clone().collect::<Vec<_>>() && finished, "{threads} threads");
            assert_eq!(enc.windows, 79, "{threads} threads");
            assert_eq!(done.load(Ordering::SeqCst), ids_in.end - ids_in.start, "{threads} threads");
        }
    }

    #[test]
    fn an_encoding_error_stops_it_unfinished() {
        for threads in [1, 2] {
            let (log, mut enc, sink) = recorder();
            enc.fail_at = Some(3);
            let stop = AtomicBool::new(false);
            let err = run(&pool(threads), windows(0..10_000, 40, threes), ids, enc, sink, &|_| {}, &stop).unwrap_err();
            assert!(err.to_string().contains("disk on fire"), "{err}");
            let (got, finished) = log.lock().unwrap().clone();
            assert!(!finished, "finish must not run after an error");
            assert_eq!(got, (0..80).collect::<Vec<_>>(), "nothing is encoded after the failing window");
        }
    }

    #[test]
    fn an_evaluation_error_stops_it_unfinished() {
        for threads in [1, 2] {
            let (log, enc, sink) = recorder();
            let failing = |r: Range<u64>| if r.contains(&500) { Err(anyhow!("pose 500 failed")) } else { ids(r) };
            let stop = AtomicBool::new(false);
            let err =
                run(&pool(threads), windows(0..10_000, 40, threes), failing, enc, sink, &|_| {}, &stop).unwrap_err();
            assert!(err.to_string().contains("pose 500"), "{err}");
            let (got, finished) = log.lock().unwrap().clone();
            assert!(!finished, "finish must not run after an error");
            assert!(got.len() <= 480 && got.iter().copied().eq(0..got.len() as u64), "{} ids", got.len());
        }
    }

    #[test]
    fn a_sink_error_stops_it_unfinished() {
        for threads in [1, 2] {
            let (log, enc, mut sink) = recorder();
            sink.fail_at = Some(2);
            let stop = AtomicBool::new(false);
            let err = run(&pool(threads), windows(0..10_000, 40, threes), ids, enc, sink, &|_| {}, &stop).unwrap_err();
            assert!(err.to_string().contains("no space left"), "{err}");
            assert!(!log.lock().unwrap().1, "finish must not run after an error");
        }
    }

    #[test]
    fn a_stop_request_abandons_the_sink() {
        let (log, enc, sink) = recorder();
        let stop = AtomicBool::new(true);
        let err = run(&pool(2), windows(0..45, 10, threes), ids, enc, sink, &|_| {}, &stop).unwrap_err();
        assert!(err.downcast_ref::<Stopped>().is_some());
        assert!(!log.lock().unwrap().1, "finish must not run after a stop request");
        // a request during the run stops it at the next window
        let (log, enc, sink) = recorder();
        let stop = AtomicBool::new(false);
        let stopping = |r: Range<u64>| {
            if r.start == 200 {
                stop.store(true, Ordering::SeqCst);
            }
            ids(r)
        };
        let err = run(&pool(2), windows(0..10_000, 40, threes), stopping, enc, sink, &|_| {}, &stop).unwrap_err();
        assert!(err.downcast_ref::<Stopped>().is_some());
        let (got, finished) = log.lock().unwrap().clone();
        assert!(!finished, "finish must not run after a stop request");
        assert!(got.len() <= 240, "{} ids", got.len());
    }
}
