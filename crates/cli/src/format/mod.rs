//! The output formats, one [`Format`] each, in three parts: the format itself lays out
//! each piece of rows inside the evaluation's tasks, while the rows are still in cache
//! (typed column buffers for Parquet, text for CSV); its encoder turns a window of such pieces into
//! file bytes on the sweep's worker threads (Parquet column by column, in parallel); its
//! sink, on a thread of its own, only appends those bytes to the output. The parts of one
//! format fit only each other: the types say which pieces an encoder takes and which chunks
//! a sink appends. The output depends only on the rows, never on how they were cut into
//! pieces or windows, so it is the same for any thread count.

pub(crate) mod csv;
mod footer;
pub(crate) mod parquet;
mod stats;

use std::io::Write;

use stewart_vib::Row;

use crate::pipeline::{Encode, Sink};

/// Where a format writes to.
pub(crate) type Out = Box<dyn Write + Send>;

/// An output format: how a piece of rows is laid out, and the types of its encoder and its
/// sink.
pub(crate) trait Format: Sync {
    /// A piece of rows, laid out for the encoder.
    type Piece: Send;
    /// Encoded output, for the sink.
    type Chunk: Send;
    /// Encodes windows of pieces, in pose-id order; runs in the pool.
    type Encoder: Encode<Piece = Self::Piece, Chunk = Self::Chunk>;
    /// Appends the chunks to the output; runs on the sink thread.
    type Sink: Sink<Chunk = Self::Chunk>;
    /// Lay out `rows` (consecutive pose ids); runs in the evaluation's tasks.
    fn prepare(&self, rows: &[Row]) -> Self::Piece;
}

/// A format opened on an output.
pub(crate) struct Writer<F: Format> {
    /// Runs in the evaluation's tasks.
    pub(crate) format: F,
    /// Runs in the pool, one window at a time.
    pub(crate) encoder: F::Encoder,
    /// Runs on the sink thread.
    pub(crate) sink: F::Sink,
}

#[cfg(test)]
pub(crate) mod tests {
    use std::sync::{Arc, Mutex};

    use anyhow::Result;
    use stewart_vib::{Column, Pose};

    use super::*;

    /// Two rows: home (reachable) and far away (unreachable).
    pub(crate) fn rows() -> Vec<Row> {
        let e = stewart_vib::Evaluator::reference(stewart_vib::Platform::default(), stewart_vib::FrameChoice::Com);
        vec![
            e.evaluate(0, &Pose::from_xyz_rpy(0.0, 0.0, 0.6, 0.0, 0.0, 0.0)).unwrap(),
            e.evaluate(1, &Pose::from_xyz_rpy(0.0, 0.0, 2.0, 0.0, 0.0, 0.0)).unwrap(),
        ]
    }

    /// Rows of every kind: reachable and not, modes included.
    pub(crate) fn many_rows() -> Vec<Row> {
        let p = stewart_vib::Platform::default();
        let grid = stewart_vib::Grid::parse("x=-0.3:0.3:7,y=-0.3:0.3:5,yaw=-40:40:3", p.home()).unwrap();
        let e = stewart_vib::Evaluator::reference(p, stewart_vib::FrameChoice::Com);
        (0..grid.pose_count()).map(|id| e.evaluate_id(&grid, id).unwrap()).collect()
    }

    /// A shared in-memory output.
    #[derive(Clone, Default)]
    pub(crate) struct Shared(pub(crate) Arc<Mutex<Vec<u8>>>);

    impl Shared {
        /// A boxed handle on the same bytes.
        pub(crate) fn out(&self) -> Out {
            Box::new(self.clone())
        }

        /// The bytes written so far.
        pub(crate) fn bytes(&self) -> Vec<u8> {
            self.0.lock().unwrap().clone()
        }
    }

    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    /// Everything a writer makes of `rows`, given as windows of 1, 2, 3, … rows, each cut
    /// into two pieces (the first possibly empty).
    pub(crate) fn encode_all<F: Format>(make: impl FnOnce(Out) -> Result<Writer<F>>, rows: &[Row]) -> Vec<u8> {
        let buf = Shared::default();
        let Writer { format, encoder: mut enc, mut sink } = make(buf.out()).unwrap();
        let mut rest = rows;
        let mut n = 1;
        while !rest.is_empty() {
            let (w, tail) = rest.split_at(n.min(rest.len()));
            let (a, b) = w.split_at(w.len() / 3);
            for e in enc.encode(vec![format.prepare(a), format.prepare(b)]).unwrap() {
                sink.write(e).unwrap();
            }
            rest = tail;
            n += 1;
        }
        for e in enc.flush().unwrap() {
            sink.write(e).unwrap();
        }
        sink.finish().unwrap();
        buf.bytes()
    }

    /// Everything a writer makes of `rows` given as one window of one piece.
    fn encode_once<F: Format>(make: impl FnOnce(Out) -> Result<Writer<F>>, rows: &[Row]) -> Vec<u8> {
        let buf = Shared::default();
        let Writer { format, encoder: mut enc, mut sink } = make(buf.out()).unwrap();
        let window = vec![format.prepare(rows)];
        for e in enc.encode(window).unwrap().into_iter().chain(enc.flush().unwrap()) {
            sink.write(e).unwrap();
        }
        sink.finish().unwrap();
        buf.bytes()
    }

    #[test]
    fn output_does_not_depend_on_the_windows() {
        let rows = many_rows();
        let cols = Column::all();
        let pq = |out: Out| parquet::open_grouped(out, &cols, Vec::new(), 16);
        assert_eq!(encode_once(pq, &rows), encode_all(pq, &rows));
        let cs = |out: Out| csv::open(out, &cols);
        assert_eq!(encode_once(cs, &rows), encode_all(cs, &rows));
    }
}
