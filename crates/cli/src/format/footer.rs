//! Float statistics that every Parquet reader trusts.
//!
//! arrow-rs declares the column order of every float column in the footer as
//! `IEEE_754_TOTAL_ORDER`, the newest order of the format. Readers that do not know it
//! (pyarrow 26, and with it Dask and `pyarrow.dataset`) take it as "no usable statistics"
//! (`has_min_max False`), so they cannot skip row groups by a float column; arrow-rs has no setting to write the older order. Our float
//! statistics also satisfy the older `TYPE_DEFINED_ORDER`'s rules — no NaN in a bound (the
//! sweep writes none, and [`super::stats`] skips them), a zero minimum written as −0.0 and
//! a zero maximum as +0.0 — so the footer can declare that order instead, which every
//! reader understands and which is what pyarrow and DuckDB write themselves.
//!
//! The column orders are the last field of the footer's Thrift `FileMetaData`, right
//! before the footer length and the `PAR1` magic, and each order is three bytes in the
//! compact protocol (`0x2C 0 0` for `IEEE_754_TOTAL_ORDER`, `0x1C 0 0` for
//! `TYPE_DEFINED_ORDER`). [`FooterPatch`] passes the file through but for its last bytes,
//! and at the end swaps those three bytes per float column if, and only if, the tail is
//! exactly the one expected for the schema; otherwise the file is left as written (a test
//! reads the column orders back, so a change in arrow-rs's encoding cannot go unnoticed).

use std::io::{self, Write};

use arrow_schema::{DataType, Schema};

/// `TYPE_DEFINED_ORDER`, `IEEE_754_TOTAL_ORDER`: a union field (ids 1 and 2, type struct)
/// holding an empty struct, then the union's end.
const TYPE_DEFINED: [u8; 3] = [0x1C, 0, 0];
const TOTAL_ORDER: [u8; 3] = [0x2C, 0, 0];

/// A writer that holds back the file's last bytes and patches the column orders in them.
pub(crate) struct FooterPatch<W: Write> {
    inner: W,
    /// The bytes held back (the last `expected.len()` written so far, or fewer).
    tail: Vec<u8>,
    /// The footer's tail as arrow-rs writes it, up to the length field (exclusive).
    expected: Vec<u8>,
    /// The same with the float columns' orders replaced.
    patched: Vec<u8>,
}

impl<W: Write> FooterPatch<W> {
    /// Pass the bytes of a Parquet file of `schema` (flat, one leaf per field) to `inner`.
    pub(crate) fn new(inner: W, schema: &Schema) -> Self {
        let n = schema.fields().len();
        // field 7 (after created_by, field 6), a list of structs
        let mut head = vec![0x19];
        if n < 15 {
            head.push(((n as u8) << 4) | 0x0C);
        } else {
            head.push(0xFC);
            let mut v = n;
            while v >= 0x80 {
                head.push((v as u8 & 0x7F) | 0x80);
                v >>= 7;
            }
            head.push(v as u8);
        }
        let (mut expected, mut patched) = (head.clone(), head);
        for f in schema.fields() {
            let float = matches!(f.data_type(), DataType::Float64 | DataType::Float32);
            expected.extend_from_slice(if float { &TOTAL_ORDER } else { &TYPE_DEFINED });
            patched.extend_from_slice(&TYPE_DEFINED);
        }
        // the end of FileMetaData
        expected.push(0);
        patched.push(0);
        FooterPatch { inner, tail: Vec::new(), expected, patched }
    }

    /// Bytes held back: the expected tail, the footer length and `PAR1`.
    fn keep(&self) -> usize {
        self.expected.len() + 8
    }

    /// Patch the held-back tail if it is the expected one, write it, and return the writer.
    pub(crate) fn finish(mut self) -> io::Result<W> {
        let n = self.expected.len();
        if self.tail.len() == n + 8 && self.tail[..n] == self.expected[..] && &self.tail[n + 4..] == b"PAR1" {
            self.tail[..n].copy_from_slice(&self.patched);
        }
        self.inner.write_all(&self.tail)?;
        self.inner.flush()?;
        Ok(self.inner)
    }
}

impl<W: Write> Write for FooterPatch<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let keep = self.keep();
        let total = self.tail.len() + buf.len();
        if total <= keep {
            self.tail.extend_from_slice(buf);
            return Ok(buf.len());
        }
        // everything but the last `keep` bytes goes through, the held-back ones first
        let out = total - keep;
        let from_tail = out.min(self.tail.len());
        self.inner.write_all(&self.tail[..from_tail])?;
        self.tail.drain(..from_tail);
        let from_buf = out - from_tail;
        self.inner.write_all(&buf[..from_buf])?;
        self.tail.extend_from_slice(&buf[from_buf..]);
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_expected_tail_is_patched_and_bytes_pass_in_order() {
        use arrow_schema::Field;
        let schema = Schema::new(vec![
            Field::new("a", DataType::UInt64, false),
            Field::new("b", DataType::Float64, true),
            Field::new("c", DataType::Boolean, true),
        ]);
        let body: Vec<u8> = (0..5000u32).map(|i| (i * 7 % 251) as u8).collect();
        let tail = |orders: &[[u8; 3]]| {
            let mut t = vec![0x19, 0x3C];
            for o in orders {
                t.extend_from_slice(o);
            }
            t.push(0);
            t.extend_from_slice(&[1, 2, 3, 4]);
            t.extend_from_slice(b"PAR1");
            t
        };
        let run = |file: &[u8], chunk: usize| {
            let mut w = FooterPatch::new(Vec::new(), &schema);
            for c in file.chunks(chunk) {
                w.write_all(c).unwrap();
            }
            w.finish().unwrap()
        };
        let written = [body.clone(), tail(&[TYPE_DEFINED, TOTAL_ORDER, TYPE_DEFINED])].concat();
        let want = [body.clone(), tail(&[TYPE_DEFINED, TYPE_DEFINED, TYPE_DEFINED])].concat();
        for chunk in [1, 3, 17, 4096, 1 << 20] {
            assert_eq!(run(&written, chunk), want, "chunks of {chunk}");
        }
        // any other tail passes unchanged
        let other = [body, tail(&[TYPE_DEFINED, TOTAL_ORDER, TOTAL_ORDER])].concat();
        assert_eq!(run(&other, 100), other);
        assert_eq!(run(b"short", 2), b"short");
    }
}
