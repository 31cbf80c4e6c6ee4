//! Parquet column chunk statistics, computed by the sweep instead of arrow-rs: min, max
//! and null count per column chunk, in one tight loop per typed buffer, and the float
//! order key they are found with.

use arrow_schema::DataType;
use parquet::file::statistics::Statistics;

/// Min, max and null count of a column chunk, gathered as its buffers are written: what
/// arrow-rs writes as chunk statistics (the same values: a test), computed in one tight
/// loop per buffer (its non-null values only) instead of per value inside the column
/// writer. Floats are ordered by
/// `total_cmp` (so −0 < +0) with NaN skipped, as arrow-rs does; unsigned integers as
/// unsigned.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ChunkStats {
    /// The column's type.
    kind: DataType,
    range: Range,
    nulls: u64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
enum Range {
    #[default]
    Empty,
    F64(f64, f64),
    U64(u64, u64),
    Bool(bool, bool),
}

impl ChunkStats {
    /// No rows yet, of a column of type `kind` (Float64, UInt64 or Boolean).
    pub(super) fn new(kind: &DataType) -> Self {
        ChunkStats { kind: kind.clone(), range: Range::Empty, nulls: 0 }
    }

    /// Add a float column's non-null `values` and its `nulls`.
    pub(super) fn add_f64(&mut self, values: &[f64], nulls: u64) {
        self.nulls += nulls;
        self.merge(f64_range(values).map(|(lo, hi)| Range::F64(lo, hi)));
    }

    /// Add pose ids (UINT_64, the bits Parquet's INT64 stores).
    pub(super) fn add_u64(&mut self, values: &[i64]) {
        self.merge(u64_range(values).map(|(lo, hi)| Range::U64(lo, hi)));
    }

    /// Add a boolean column's non-null `values` and its `nulls`.
    pub(super) fn add_bool(&mut self, values: &[bool], nulls: u64) {
        self.nulls += nulls;
        let (t, f) = (values.contains(&true), values.contains(&false));
        self.merge((t || f).then_some(Range::Bool(!f, t)));
    }

    /// Widen the range by `next` (none: no values).
    fn merge(&mut self, next: Option<Range>) {
        let Some(next) = next else { return };
        self.range = match (self.range, next) {
            (Range::F64(a, b), Range::F64(c, d)) => {
                Range::F64(if c.total_cmp(&a).is_lt() { c } else { a }, if d.total_cmp(&b).is_gt() { d } else { b })
            }
            (Range::U64(a, b), Range::U64(c, d)) => Range::U64(a.min(c), b.max(d)),
            (Range::Bool(a, b), Range::Bool(c, d)) => Range::Bool(a && c, b || d),
            // the first values (a column has one type)
            (_, r) => r,
        };
    }

    /// The Parquet statistics.
    pub(super) fn statistics(&self) -> Statistics {
        let nulls = Some(self.nulls);
        match self.range {
            // all null (or no rows): no bounds
            Range::Empty => match self.kind {
                DataType::UInt64 => Statistics::int64(None, None, None, nulls, false),
                DataType::Boolean => Statistics::boolean(None, None, None, nulls, false),
                _ => Statistics::double(None, None, None, nulls, false),
            },
            // the footer declares TYPE_DEFINED_ORDER (see `footer`), whose rule for zeros
            // is: a zero minimum written as −0.0, a zero maximum as +0.0
            Range::F64(lo, hi) => {
                let (lo, hi) = (if lo == 0.0 { -0.0 } else { lo }, if hi == 0.0 { 0.0 } else { hi });
                Statistics::double(Some(lo), Some(hi), None, nulls, false)
            }
            // UINT_64 is stored as INT64, its bits; the bounds are in unsigned order
            #[allow(clippy::cast_possible_wrap)]
            Range::U64(lo, hi) => Statistics::int64(Some(lo as i64), Some(hi as i64), None, nulls, false),
            Range::Bool(lo, hi) => Statistics::boolean(Some(lo), Some(hi), None, nulls, false),
        }
    }
}

/// `total_cmp`'s order as a signed integer: the magnitude bits of negatives flipped.
fn order_key(x: f64) -> i64 {
    #[allow(clippy::cast_possible_wrap)]
    let b = x.to_bits() as i64;
    #[allow(clippy::cast_possible_wrap, clippy::cast_sign_loss)]
    let flip = (((b >> 63) as u64) >> 1) as i64;
    b ^ flip
}

/// The inverse of [`order_key`].
fn from_order_key(k: i64) -> f64 {
    #[allow(clippy::cast_possible_wrap, clippy::cast_sign_loss)]
    let flip = (((k >> 63) as u64) >> 1) as i64;
    #[allow(clippy::cast_sign_loss)]
    f64::from_bits((k ^ flip) as u64)
}

/// The least and greatest of `keys` (`None` if empty), in one branch-free pass.
fn key_range(keys: impl Iterator<Item = i64>) -> Option<(i64, i64)> {
    keys.fold(None, |r, k| Some(r.map_or((k, k), |(lo, hi): (i64, i64)| (lo.min(k), hi.max(k)))))
}

/// Min and max of the non-NaN `values` by `total_cmp`; `None` if there are none.
fn f64_range(values: &[f64]) -> Option<(f64, f64)> {
    let range = key_range(values.iter().map(|&x| order_key(x)));
    let (lo, hi) = range.map(|(lo, hi)| (from_order_key(lo), from_order_key(hi)))?;
    if !lo.is_nan() && !hi.is_nan() {
        return Some((lo, hi));
    }
    // a NaN sorts beyond ±inf: again without the NaNs (never in sweep output, but exact)
    let range = key_range(values.iter().filter(|x| !x.is_nan()).map(|&x| order_key(x)))?;
    Some((from_order_key(range.0), from_order_key(range.1)))
}

/// Min and max of `values`' bits as unsigned integers; `None` if there are none.
fn u64_range(values: &[i64]) -> Option<(u64, u64)> {
    #[allow(clippy::cast_sign_loss)]
    let fold = |r: Option<(u64, u64)>, &v: &i64| {
        let v = v as u64;
        Some(r.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
    };
    values.iter().fold(None, fold)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use parquet::arrow::ArrowWriter;
    use parquet::file::properties::EnabledStatistics;
    use stewart_vib::Column;

    use super::*;
    use crate::format::parquet::{arrow_schema, column_array, open_grouped, properties};
    use crate::format::tests::{encode_all, many_rows};

    /// Values and their range.
    type Case<'a> = (&'a [f64], Option<(f64, f64)>);

    #[test]
    fn ranges_follow_total_order_skip_nan_and_nulls() {
        let nan = f64::NAN;
        let cases: [Case; 7] = [
            (&[], None),
            (&[nan, -nan], None),
            (&[0.0, -0.0], Some((-0.0, 0.0))),
            (&[-0.0], Some((-0.0, -0.0))),
            (&[3.0, nan, -1.5, f64::INFINITY, -nan], Some((-1.5, f64::INFINITY))),
            (&[f64::NEG_INFINITY, 2.0, -f64::MIN_POSITIVE], Some((f64::NEG_INFINITY, 2.0))),
            (&[-2.0, -5.0, -3.0], Some((-5.0, -2.0))),
        ];
        let bits = |r: Option<(f64, f64)>| r.map(|(a, b)| (a.to_bits(), b.to_bits()));
        for (v, want) in cases {
            assert_eq!(bits(f64_range(v)), bits(want), "{v:?}");
        }
        // pose ids in unsigned order, past 2^63 included
        #[allow(clippy::cast_possible_wrap)]
        let ids = [5, 1, u64::MAX as i64, 7];
        assert_eq!(u64_range(&ids), Some((1, u64::MAX)));
        assert_eq!(u64_range(&[]), None);
        let mut b = ChunkStats::new(&DataType::Boolean);
        b.add_bool(&[], 3);
        assert_eq!(b.range, Range::Empty);
        b.add_bool(&[true, true], 1);
        assert_eq!(b.range, Range::Bool(true, true));
        b.add_bool(&[false], 0);
        assert_eq!((b.range, b.nulls), (Range::Bool(false, true), 4));
        // the key is total_cmp's order on random bit patterns
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let (a, b) = (f64::from_bits(x), f64::from_bits(x.rotate_left(29)));
            assert_eq!(order_key(a).cmp(&order_key(b)), a.total_cmp(&b));
            assert_eq!(from_order_key(order_key(a)).to_bits(), a.to_bits());
        }
    }

    /// The chunk statistics we compute are the ones arrow-rs computes from the same
    /// arrays (with the zero rule of the column order our footer declares): bounds
    /// (bytes), null counts and exactness, per row group and column, over rows of every
    /// kind plus an all-null stretch, signed zeros and pose ids past 2⁶³.
    #[test]
    fn chunk_statistics_are_arrow_rs_own() {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let mut rows = many_rows();
        let far = rows.iter().find(|r| !r.reachable).unwrap().clone();
        for k in 0..40 {
            // a stretch of unreachable rows: whole row groups of nulls
            let mut row = far.clone();
            row.pose_id = 1000 + k;
            rows.push(row);
        }
        for (k, r) in rows.iter_mut().enumerate() {
            // z: signed zeros only (min −0, max +0); roll stays +0 everywhere
            r.coordinates_deg[2] = if k % 3 == 0 { -0.0 } else { 0.0 };
            match k % 7 {
                0 => r.coordinates_deg[0] = -0.0,
                1 => r.coordinates_deg[0] = 0.0,
                2 => r.coordinates_deg[1] = -0.0,
                _ => {}
            }
            if (50..60).contains(&k) {
                r.pose_id = u64::MAX - k as u64 * 3; // above 2⁶³: unsigned order
            }
        }
        let cols = Column::all();
        let ours = encode_all(|out| open_grouped(out, &cols, Vec::new(), 16), &rows);
        let props = properties(&cols, Vec::new(), crate::cli::Compression::Zstd)
            .unwrap()
            .into_builder()
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_max_row_group_row_count(Some(16))
            .build();
        let schema = Arc::new(arrow_schema(&cols));
        let arrays = cols.iter().map(|&c| column_array(c, &rows)).collect();
        let batch = arrow_array::RecordBatch::try_new(schema.clone(), arrays).unwrap();
        let mut theirs = Vec::new();
        let mut w = ArrowWriter::try_new(&mut theirs, schema, Some(props)).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let meta = |b: Vec<u8>| {
            let path = dir.path().join("s.parquet");
            std::fs::write(&path, b).unwrap();
            SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap().metadata().clone()
        };
        let (a, b) = (meta(ours), meta(theirs));
        assert_eq!(a.num_row_groups(), b.num_row_groups());
        assert!(a.num_row_groups() >= 9);
        let mut all_null = 0;
        for g in 0..a.num_row_groups() {
            for (j, c) in cols.iter().enumerate() {
                let (x, y) = (a.row_group(g).column(j).statistics(), b.row_group(g).column(j).statistics());
                let (x, y) = (x.expect("ours"), y.expect("arrow-rs's"));
                let what = format!("row group {g}, {}", c.name());
                // arrow-rs's bounds (total order), with TYPE_DEFINED_ORDER's rule for zeros
                let (y_min, y_max) = match y {
                    Statistics::Double(d) => {
                        let zero = |v: Option<&f64>, z: f64| v.map(|&v| if v == 0.0 { z } else { v });
                        let bytes = |v: Option<f64>| v.map(|v| v.to_le_bytes().to_vec());
                        (bytes(zero(d.min_opt(), -0.0)), bytes(zero(d.max_opt(), 0.0)))
                    }
                    _ => (y.min_bytes_opt().map(<[u8]>::to_vec), y.max_bytes_opt().map(<[u8]>::to_vec)),
                };
                assert_eq!(x.min_bytes_opt().map(<[u8]>::to_vec), y_min, "{what}: min");
                assert_eq!(x.max_bytes_opt().map(<[u8]>::to_vec), y_max, "{what}: max");
                assert_eq!(x.null_count_opt(), y.null_count_opt(), "{what}: nulls");
                assert_eq!((x.min_is_exact(), x.max_is_exact()), (y.min_is_exact(), y.max_is_exact()), "{what}");
                all_null += usize::from(y.min_bytes_opt().is_none());
            }
        }
        assert!(all_null > 0, "an all-null chunk is covered");
    }
}
