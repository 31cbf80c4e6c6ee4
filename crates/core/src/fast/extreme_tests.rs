//! Tests of the extreme eigenvalues: against a full solver, lanes against the scalar
//! instance, warm starts, hard spectra.

use super::*;
use crate::fast::Isa;
use nalgebra::{Matrix6, SymmetricEigen};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn reference(m: &Mat6) -> (f64, f64) {
    let e = SymmetricEigen::new(*m);
    (e.eigenvalues.min(), e.eigenvalues.max())
}

fn orthogonal(r: &mut StdRng) -> Mat6 {
    let a = Matrix6::from_fn(|_, _| r.random_range(-1.0..1.0));
    a.qr().q()
}

fn check(m: &Mat6, what: &str) {
    let (lo, hi) = extreme_eigenvalues(m).unwrap_or_else(|| panic!("{what}: did not settle"));
    let (rlo, rhi) = reference(m);
    let norm = rlo.abs().max(rhi.abs());
    // 1e-10 relative to the eigenvalue, or to ‖M‖ for an eigenvalue at round-off level
    let ok = |a: f64, b: f64| (a - b).abs() <= 1e-10 * b.abs().max(1e-4 * norm).max(f64::MIN_POSITIVE);
    assert!(ok(lo, rlo), "{what}: λ_min {lo} vs {rlo}");
    assert!(ok(hi, rhi), "{what}: λ_max {hi} vs {rhi}");
    // the interleaved kernel path, with the same matrix and its negative as the second
    let (klo, khi, kmm) = kernel_extremes(m, &(-m)).unwrap_or_else(|| panic!("{what}: lockstep did not settle"));
    assert!(ok(klo, rlo), "{what}: lockstep λ_min {klo} vs {rlo}");
    assert!(ok(khi, rhi), "{what}: lockstep λ_max {khi} vs {rhi}");
    assert!(ok(kmm, -rhi), "{what}: lockstep λ_min(−M) {kmm} vs {}", -rhi);
    check_warm(m, what);
}

/// Warm starts of every kind (valid, at the root, on the wrong side, between roots, far
/// off, not finite) give the reference extremes: a bad start only costs steps.
fn check_warm(m: &Mat6, what: &str) {
    let mut ev: Vec<f64> = SymmetricEigen::new(*m).eigenvalues.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    let (rlo, rhi) = (ev[0], ev[5]);
    let norm = rlo.abs().max(rhi.abs());
    let ok = |a: f64, b: f64| (a - b).abs() <= 1e-10 * b.abs().max(1e-4 * norm).max(f64::MIN_POSITIVE);
    let tiny = 1e-12 * norm + f64::MIN_POSITIVE;
    // candidate starts for the least eigenvalue of a spectrum `s` (ascending)
    let starts = |s: &[f64]| {
        let (lo, next, top) = (s[0], s[1], s[5]);
        let wide = 1.0 + top.abs().max(lo.abs());
        [
            lo,                // exact
            lo - tiny,         // just below
            lo - 1e-6 * wide,  // a little below
            lo + tiny,         // slightly above the root
            lo + 1e-6 * wide,  // above
            0.5 * (lo + next), // between the two least roots
            0.5 * (lo + top),  // inside the spectrum
            top + wide,        // far above
            lo - 1e3 * wide,   // far below
            lo - 1e300,        // absurdly far below
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            -f64::MAX,
        ]
    };
    let up: Vec<f64> = ev.clone();
    let down: Vec<f64> = ev.iter().rev().map(|x| -x).collect();
    let (s_lo, s_hi) = (starts(&up), starts(&down));
    for (i, &x_lo) in s_lo.iter().enumerate() {
        for (j, &x_hi) in s_hi.iter().enumerate() {
            // `-m` as the second matrix: its least eigenvalue is −λ_max, its starts `s_hi`
            let (lo, hi, mm) = kernel_extremes_warm(m, &(-m), [x_lo, -x_hi, x_hi])
                .unwrap_or_else(|| panic!("{what}: warm starts {i}/{j} did not settle"));
            assert!(ok(lo, rlo), "{what}: warm start {i} ({x_lo}): λ_min {lo} vs {rlo}");
            assert!(ok(hi, rhi), "{what}: warm start {j} ({}): λ_max {hi} vs {rhi}", -x_hi);
            assert!(ok(mm, -rhi), "{what}: warm start {j} ({x_hi}): λ_min(−M) {mm} vs {}", -rhi);
        }
    }
}

/// Lane `j` of a matrix per lane from `ms[j]`.
fn pack<S: Simd>(s: S, ms: &[Mat6]) -> Lower<S> {
    std::array::from_fn(|r| std::array::from_fn(|c| F::load(s, &std::array::from_fn(|j| ms[j % ms.len()][(r, c)]))))
}

/// Two matrices per lane reduced at once, each lane's tridiagonals.
struct Reduce<'a>(&'a [Mat6], &'a [Mat6]);

impl pulp::WithSimd for Reduce<'_> {
    type Output = Vec<(Tridiagonal, Tridiagonal)>;
    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) -> Self::Output {
        let [ta, tb] = tridiagonalize_lanes(s, [pack(s, self.0), pack(s, self.1)]);
        (0..F::<S>::LANES).map(|j| (ta.lane(j), tb.lane(j))).collect()
    }
}

/// The tridiagonal form has the matrix's eigenvalues (nalgebra on both), and reducing
/// matrices in SIMD lanes, two at a time, gives each one's scalar reduction bit for bit.
#[test]
fn tridiagonal_form_keeps_the_eigenvalues() {
    let mut r = StdRng::seed_from_u64(11);
    let sorted = |m: &Mat6| {
        let mut v: Vec<f64> = SymmetricEigen::new(*m).eigenvalues.iter().copied().collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let bits = |t: &Tridiagonal| [t.d, t.e, t.e2].map(|v| v.map(f64::to_bits));
    for i in 0..100 {
        let (mut ss, mut ts) = (Vec::new(), Vec::new());
        for j in 0..MAX_LANES {
            let a = Matrix6::from_fn(|_, _| r.random_range(-1.0..1.0));
            let b = Matrix6::from_fn(|_, _| r.random_range(-1.0..1.0));
            let (s, t) = if (i + j) % 2 == 0 {
                (a + a.transpose(), b * b.transpose())
            } else {
                (a * a.transpose(), b + b.transpose())
            };
            // reduced columns (and diagonal matrices) take the identity reflection
            let t = if j == 3 {
                Mat6::from_fn(|r, c| if r.abs_diff(c) <= 1 { t[(r.max(c), r.min(c))] } else { 0.0 })
            } else {
                t
            };
            ss.push(s);
            ts.push(if j == 5 { Mat6::from_diagonal(&t.diagonal()) } else { t });
        }
        let lanes = Isa::detect().dispatch(Reduce(&ss, &ts));
        for (j, (ls, lt)) in lanes.iter().enumerate() {
            for (m, tri) in [(&ss[j], ls), (&ts[j], lt)] {
                let alone = tridiagonalize(m);
                assert_eq!(bits(&alone), bits(tri), "{i}: lane {j} vs alone");
                let rebuilt = Mat6::from_fn(|i, j| match i.abs_diff(j) {
                    0 => tri.d[i],
                    1 => tri.e[i.min(j)],
                    _ => 0.0,
                });
                let (want, got) = (sorted(m), sorted(&rebuilt));
                let norm = want[0].abs().max(want[5].abs());
                for k in 0..N {
                    assert!((want[k] - got[k]).abs() <= 1e-13 * norm, "{i}: eigenvalue {k}: {} vs {}", got[k], want[k]);
                }
            }
        }
    }
}

/// [`kernel_lanes`] over SIMD lanes, with some lanes idle.
struct Extremes<'a> {
    a: &'a [Mat6],
    m: &'a [Mat6],
    starts: &'a [[f64; 3]],
    live: usize,
}

impl pulp::WithSimd for Extremes<'_> {
    type Output = Vec<Option<(f64, f64, f64)>>;
    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) -> Self::Output {
        let starts =
            std::array::from_fn(|l| F::load(s, &std::array::from_fn(|j| self.starts[j % self.starts.len()][l])));
        let live = M::from_lanes(s, std::array::from_fn(|j| j < self.live));
        let k = kernel_lanes(s, pack(s, self.a), pack(s, self.m), starts, live);
        k.extremes(std::array::from_fn(|j| j < self.live))[..F::<S>::LANES].to_vec()
    }
}

/// The sweep's lanes give each lane's scalar [`kernel_extremes_warm`] bit for bit, for
/// random, split (diagonal, block) and singular matrices and warm starts good and bad;
/// idle lanes give nothing.
#[test]
fn lanes_give_the_scalar_extremes_bit_for_bit() {
    let mut r = StdRng::seed_from_u64(13);
    let bits = |v: Option<(f64, f64, f64)>| v.map(|(a, b, c)| [a, b, c].map(f64::to_bits));
    for i in 0..300 {
        let (mut a, mut m, mut starts) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..MAX_LANES {
            let x = Matrix6::from_fn(|_, _| r.random_range(-1.0..1.0));
            let s = match (i + j) % 5 {
                0 => Mat6::from_diagonal(&(x * x.transpose()).diagonal()),
                1 => {
                    let w = Matrix6::from_fn(|_, c| if c < 3 { x[(0, c)] } else { 0.0 });
                    w * w.transpose()
                }
                2 => x + x.transpose(),
                _ => x * x.transpose() + Mat6::identity(),
            };
            let (lo, hi, mm) = kernel_extremes(&s, &(-s)).unwrap();
            let d = [1e-7, 0.0, -1e-6, f64::NAN, 1e-2][(i + 2 * j) % 5];
            starts.push([lo - d * lo.abs(), hi + d * hi.abs(), mm - d * mm.abs()]);
            a.push(s);
            m.push(-s);
        }
        let live = 1 + i % MAX_LANES;
        let got = Isa::detect().dispatch(Extremes { a: &a, m: &m, starts: &starts, live });
        for (j, g) in got.iter().enumerate() {
            if j < live {
                assert!(g.is_some(), "{i}: lane {j} did not settle");
                assert_eq!(bits(*g), bits(kernel_extremes_warm(&a[j], &m[j], starts[j])), "{i}: lane {j}");
            } else {
                assert!(g.is_none(), "{i}: idle lane {j}");
            }
        }
    }
}

#[test]
fn random_symmetric_matrices() {
    let mut r = StdRng::seed_from_u64(7);
    for i in 0..2000 {
        let a = Matrix6::from_fn(|_, _| r.random_range(-1.0..1.0));
        let s = if i % 2 == 0 { a + a.transpose() } else { a * a.transpose() };
        check(&(s * 10f64.powi(r.random_range(-8..8))), "random");
    }
}

#[test]
fn repeated_and_clustered_eigenvalues() {
    let mut r = StdRng::seed_from_u64(8);
    let spectra: [[f64; 6]; 6] = [
        [1.0, 1.0, 2.0, 3.0, 3.0, 3.0],
        [5.0; 6],
        [1.0, 1.0 + 1e-9, 2.0, 2.0, 7.0, 7.0 + 1e-7],
        [-4.0, -4.0, -4.0, 1.0, 1.0, 2.0],
        [0.0, 0.0, 0.0, 1.0, 2.0, 3.0],
        [1e-3, 1e-3, 1.0, 1e3, 1e3, 1e3],
    ];
    for (i, s) in spectra.iter().enumerate() {
        for _ in 0..200 {
            let q = orthogonal(&mut r);
            let m = q * Mat6::from_diagonal(&nalgebra::Vector6::from_row_slice(s)) * q.transpose();
            check(&((m + m.transpose()) * 0.5), &format!("spectrum {i}"));
        }
        check(&Mat6::from_diagonal(&nalgebra::Vector6::from_row_slice(s)), &format!("diagonal spectrum {i}"));
    }
}

#[test]
fn warm_starts_are_counted_and_never_unsettle() {
    let mut r = StdRng::seed_from_u64(10);
    reset_iteration_stats();
    for _ in 0..200 {
        let a = Matrix6::from_fn(|_, _| r.random_range(-1.0..1.0));
        let m = a * a.transpose() + Mat6::identity();
        let (lo, hi, mm) = kernel_extremes(&m, &(-m)).unwrap();
        // the exact roots nudged outwards, then the roots themselves, then the wrong side
        for d in [1e-9, 0.0, -1e-6] {
            let s = [lo - d * lo.abs(), hi + d * hi.abs(), mm - d * mm.abs()];
            assert!(kernel_extremes_warm(&m, &(-m), s).is_some());
        }
    }
    let s = iteration_stats();
    if cfg!(debug_assertions) {
        assert_eq!(s.unsettled, 0, "{s:?}");
        assert_eq!(s.eigenvalues, 200 * 4 * 3, "{s:?}");
        assert!(s.warm_accepted >= 200 * 3 && s.warm_rejected >= 200 * 3, "{s:?}");
    } else {
        assert_eq!(s, IterationStats::default());
    }
}

/// A warm start just below the root settles in two evaluations: the step from the
/// start, then the bracket `[x + |step|, x − G/H]` below round-off (debug builds count).
#[test]
fn close_warm_starts_settle_in_two_evaluations() {
    let mut r = StdRng::seed_from_u64(12);
    let mut worst = 0;
    for _ in 0..200 {
        let a = Matrix6::from_fn(|_, _| r.random_range(-1.0..1.0));
        let m = a * a.transpose() + Mat6::identity();
        let (lo, hi, mm) = kernel_extremes(&m, &(-m)).unwrap();
        reset_iteration_stats();
        let s = [lo - 1e-6 * lo.abs(), hi + 1e-6 * hi.abs(), mm - 1e-6 * mm.abs()];
        let (wlo, whi, wmm) = kernel_extremes_warm(&m, &(-m), s).unwrap();
        let ok = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(hi.abs());
        assert!(ok(wlo, lo) && ok(whi, hi) && ok(wmm, mm), "{wlo} {whi} {wmm} vs {lo} {hi} {mm}");
        worst = worst.max(iteration_stats().lockstep_rounds);
    }
    if cfg!(debug_assertions) {
        assert_eq!(worst, 2);
    }
}

#[test]
fn singular_gram_matrices() {
    let mut r = StdRng::seed_from_u64(9);
    for rank in 0..6 {
        for _ in 0..200 {
            let w = Matrix6::from_fn(|_, j| if j < rank { r.random_range(-1.0..1.0) } else { 0.0 });
            check(&(w * w.transpose() * 1e7), &format!("rank {rank}"));
        }
    }
}
