//! CSV: a header row, then one line per row; shortest round-trip floats, empty cells for
//! nulls. The lines are made in the evaluation's tasks, so the encoder has nothing left to
//! do and the sink only appends them.

use std::io::Write;

use anyhow::{Context, Result};
use stewart_vib::{Column, Row, Value};

use super::{Format, Out, Writer};
use crate::pipeline::{Encode, Sink};

/// CSV lines of a column selection.
pub(crate) struct Csv {
    columns: Vec<Column>,
}

impl Format for Csv {
    type Piece = Vec<u8>;
    type Chunk = Vec<Vec<u8>>;
    type Encoder = CsvEncoder;
    type Sink = CsvSink;

    fn prepare(&self, rows: &[Row]) -> Vec<u8> {
        csv_lines(&self.columns, rows)
    }
}

/// A CSV writer of `columns` to `out`; writes the header row at once.
pub(crate) fn open(mut out: Out, columns: &[Column]) -> Result<Writer<Csv>> {
    let header: Vec<&str> = columns.iter().map(|c| c.name()).collect();
    writeln!(out, "{}", header.join(",")).context("could not write the CSV header")?;
    Ok(Writer { format: Csv { columns: columns.to_vec() }, encoder: CsvEncoder, sink: CsvSink { out } })
}

/// The CSV lines of `rows`.
fn csv_lines(columns: &[Column], rows: &[Row]) -> Vec<u8> {
    let mut s = String::with_capacity(rows.len() * 24 * columns.len());
    let mut buf = zmij::Buffer::new();
    let mut int = itoa::Buffer::new();
    for r in rows {
        for (i, &c) in columns.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            match r.value(c) {
                Value::UInt64(x) => s.push_str(int.format(x)),
                Value::Float64(Some(x)) => fmt_f64(x, &mut s, &mut buf),
                Value::Boolean(Some(b)) => s.push_str(if b { "true" } else { "false" }),
                Value::Float64(None) | Value::Boolean(None) => {}
            }
        }
        s.push('\n');
    }
    s.into_bytes()
}

/// CSV needs no encoding beyond its lines: a window's pieces go to the sink as they are.
pub(crate) struct CsvEncoder;

impl Encode for CsvEncoder {
    type Piece = Vec<u8>;
    type Chunk = Vec<Vec<u8>>;

    fn encode(&mut self, window: Vec<Vec<u8>>) -> Result<Vec<Vec<Vec<u8>>>> {
        Ok(vec![window])
    }

    fn flush(&mut self) -> Result<Vec<Vec<Vec<u8>>>> {
        Ok(Vec::new())
    }
}

/// Appends CSV lines.
pub(crate) struct CsvSink {
    out: Out,
}

impl Sink for CsvSink {
    type Chunk = Vec<Vec<u8>>;

    fn write(&mut self, blocks: Vec<Vec<u8>>) -> Result<()> {
        for b in blocks {
            self.out.write_all(&b).context("could not write CSV rows")?;
        }
        Ok(())
    }

    fn finish(mut self) -> Result<()> {
        self.out.flush().context("could not flush the CSV output")
    }
}

/// A float as the shortest decimal string that parses back to the same `f64` (zmij, the
/// Schubfach-based printer serde_json uses; ~10x the speed of `{:e}` from std): plain
/// notation for magnitudes in `[1e-5, 1e16)`, always with a decimal point (`2.0`, so that a
/// column of whole numbers still reads as floats), scientific outside (`1.5e-7`,
/// `6.02e+23`), `inf`/`-inf`. (No NaN reaches a cell: nulls are empty cells.)
pub(crate) fn fmt_f64(x: f64, s: &mut String, buf: &mut zmij::Buffer) {
    if x.is_finite() {
        s.push_str(buf.format_finite(x));
    } else {
        s.push_str(if x > 0.0 {
            "inf"
        } else if x < 0.0 {
            "-inf"
        } else {
            "NaN"
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::tests::{encode_all, rows};

    #[test]
    fn floats_round_trip_and_stay_short() {
        let mut buf = zmij::Buffer::new();
        let fmt = |x: f64, buf: &mut zmij::Buffer| {
            let mut s = String::new();
            fmt_f64(x, &mut s, buf);
            s
        };
        for (x, want) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (2.0, "2.0"),
            (0.1, "0.1"),
            (83.12345678901234, "83.12345678901234"),
            (1e-5, "0.00001"),
            (-2.5e-5, "-0.000025"),
            (1e-7, "1e-7"),
            (1.5e-300, "1.5e-300"),
            (9.999e15, "9999000000000000.0"),
            (1e16, "1e+16"),
            (6.02e23, "6.02e+23"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(fmt(x, &mut buf), want);
        }
        // every finite f64 comes back bit for bit, with no more digits than std's shortest
        // representation (a second printer), on random bit patterns of all magnitudes
        let mut r = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            let x = f64::from_bits(r);
            if !x.is_finite() {
                continue;
            }
            let s = fmt(x, &mut buf);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x:e} -> {s}");
            let digits = |t: &str| t.split(['e', 'E']).next().unwrap().bytes().filter(u8::is_ascii_digit).count();
            let std_digits = format!("{x:e}");
            let ours = s.split(['e', 'E']).next().unwrap().trim_start_matches(['-', '0', '.']).replace('.', "");
            let ours = ours.trim_end_matches('0');
            assert!(ours.len() <= digits(&std_digits), "{x:e} -> {s}");
            assert!(s.len() <= 24, "{s}");
        }
    }

    #[test]
    fn csv_nulls_are_empty_cells() {
        let rows = rows();
        assert!(rows[0].reachable && !rows[1].reachable);
        let cols = stewart_vib::DEFAULT_COLUMNS;
        let text = String::from_utf8(encode_all(|out| open(out, &cols), &rows)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("pose_id,x_m,y_m,z_m,roll_deg"));
        // unreachable: coordinates, reachable=false, then nine empty analysis cells
        assert_eq!(lines[2], "1,0.0,0.0,2.0,0.0,0.0,0.0,false,,,,,,,,,");
        let home: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(home.len(), cols.len());
        assert_eq!(home[7], "true");
        // the analysis's value, to the last bit (shortest round-trip text)
        assert_eq!(cols[9], Column::named("f_min_hz").unwrap());
        assert_eq!(home[9].parse::<f64>().unwrap(), rows[0].values.as_ref().unwrap().f_min_hz.unwrap());
    }
}
