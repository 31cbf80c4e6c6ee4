//! Symmetric 6×6 matrices per SIMD lane by their lower triangle, and their Householder
//! reduction to tridiagonal form: the first half of the extreme-eigenvalue iteration
//! (`extreme`), with the Gershgorin and norm bounds it starts from.

#![allow(
    clippy::inline_always,
    reason = "generic SIMD code must inline into the body `pulp` compiles for the instruction set (lanes.rs)"
)]

use pulp::{Scalar, Simd};

use super::lanes::{F, M, MAX_LANES};
use crate::math::Mat6;

pub(crate) const N: usize = 6;

/// A symmetric tridiagonal matrix: diagonal `d`, squared off-diagonals `e2` (`e2[k]`
/// couples `k` and `k+1`; `e2[5]` unused).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tridiagonal {
    pub(super) d: [f64; N],
    pub(super) e2: [f64; N],
    pub(super) e: [f64; N],
}

/// A symmetric 6×6 matrix per lane by its lower triangle: `[r][c]` for `c ≤ r` (the rest
/// unread).
pub(crate) type Lower<S> = [[F<S>; N]; N];

/// The lower triangle of a symmetric matrix, in every lane.
#[inline(always)]
pub(crate) fn lower<S: Simd>(s: S, m: &Mat6) -> Lower<S> {
    std::array::from_fn(|r| std::array::from_fn(|c| F::splat(s, if c <= r { m[(r, c)] } else { 0.0 })))
}

/// The full symmetric matrix of lane `j` from its lower triangle.
#[inline(always)]
pub(crate) fn lane_matrix<S: Simd>(m: &Lower<S>, j: usize) -> Mat6 {
    let rows: [[[f64; MAX_LANES]; N]; N] = m.map(|r| r.map(F::store));
    Mat6::from_fn(|r, c| rows[r.max(c)][r.min(c)][j])
}

/// A tridiagonal per lane (as [`Tridiagonal`]).
#[derive(Clone, Copy)]
pub(crate) struct Tridiagonals<S: Simd> {
    pub(super) d: [F<S>; N],
    pub(super) e2: [F<S>; N],
    pub(super) e: [F<S>; N],
}

impl<S: Simd> Tridiagonals<S> {
    /// Lane `j`.
    #[inline(always)]
    pub(super) fn lane(&self, j: usize) -> Tridiagonal {
        let get = |v: &[F<S>; N]| v.map(|x| x.store()[j]);
        Tridiagonal { d: get(&self.d), e2: get(&self.e2), e: get(&self.e) }
    }

    /// Where no off-diagonal is negligible (see [`tridiagonalize`]).
    #[inline(always)]
    pub(super) fn unsplit(&self) -> M<S> {
        let zero = F::splat(self.d[0].simd(), 0.0);
        let mut split = self.e2[0].le(zero);
        for k in 1..N - 1 {
            split = split | self.e2[k].le(zero);
        }
        !split
    }

    /// A bound on the norm (the largest Gershgorin radius plus centre), per lane.
    #[inline(always)]
    pub(super) fn norm_bound(&self) -> F<S> {
        let zero = F::splat(self.d[0].simd(), 0.0);
        let mut s = zero;
        for k in 0..N {
            let l = if k > 0 { self.e[k - 1].abs() } else { zero };
            s = s.max(self.d[k].abs() + l + self.e[k].abs());
        }
        s
    }

    /// A Gershgorin lower bound of the block `[lo, hi)` of `sign·T`, nudged below, per lane.
    #[inline(always)]
    pub(super) fn gershgorin_below(&self, lo: usize, hi: usize, sign: f64, scale: F<S>) -> F<S> {
        let zero = F::splat(self.d[0].simd(), 0.0);
        let mut x = F::splat(self.d[0].simd(), f64::INFINITY);
        for k in lo..hi {
            let l = if k > lo { self.e[k - 1].abs() } else { zero };
            let r = if k + 1 < hi { self.e[k].abs() } else { zero };
            x = x.min(self.d[k] * sign - l - r);
        }
        x - scale * 1e-12 - f64::MIN_POSITIVE
    }
}

/// Householder reduction `QᵀMQ = T` (values only). Reads the lower triangle.
pub(crate) fn tridiagonalize(m: &Mat6) -> Tridiagonal {
    let s = Scalar::new();
    let [t] = tridiagonalize_lanes(s, [lower(s, m)]);
    t.lane(0)
}

/// [`tridiagonalize`] of every lane of `L` matrices at once, each step of the `L`
/// reductions interleaved so that their chains (a square root and a division per column)
/// overlap. Works on the lower triangles only: the symmetric rank-two updates touch half
/// the entries. Branch-free, so that lanes are independent.
#[inline(always)]
pub(crate) fn tridiagonalize_lanes<S: Simd, const L: usize>(s: S, a: [Lower<S>; L]) -> [Tridiagonals<S>; L] {
    let mut a = a;
    let zero = F::splat(s, 0.0);
    let mut d = [[zero; N]; L];
    let mut e = [[zero; N]; L];
    // one call per column with a constant `K`, so that every loop has constant bounds and
    // is unrolled (measured: a third of the instructions of the loop over k)
    reflect::<S, 0, L>(s, &mut a, &mut d, &mut e);
    reflect::<S, 1, L>(s, &mut a, &mut d, &mut e);
    reflect::<S, 2, L>(s, &mut a, &mut d, &mut e);
    reflect::<S, 3, L>(s, &mut a, &mut d, &mut e);
    // (loops, not `array::from_fn`, here and in all lane code: LLVM may leave a closure
    // called from `from_fn` out of line, compiled without the instruction set)
    let mut out = [Tridiagonals { d: [zero; N], e2: [zero; N], e: [zero; N] }; L];
    for l in 0..L {
        let (mut d, mut e, a) = (d[l], e[l], &a[l]);
        d[N - 2] = a[N - 2][N - 2];
        d[N - 1] = a[N - 1][N - 1];
        e[N - 2] = a[N - 1][N - 2];
        e[N - 1] = zero;
        let mut e2 = [zero; N];
        for k in 0..N - 1 {
            // split where the coupling is negligible against its neighbours
            let negligible = e[k].abs().le((d[k].abs() + d[k + 1].abs()) * f64::EPSILON);
            e2[k] = M::select(negligible, zero, e[k] * e[k]);
        }
        out[l] = Tridiagonals { d, e2, e };
    }
    out
}

/// Householder step `K` of each lane: reflect column `K` below the diagonal onto `e[K]·e₁`
/// (lower triangles). Where the column is already reduced the reflection is the identity
/// (`β = 0`).
#[inline(always)]
fn reflect<S: Simd, const K: usize, const L: usize>(
    s: S,
    a: &mut [Lower<S>; L],
    d: &mut [[F<S>; N]; L],
    e: &mut [[F<S>; N]; L],
) {
    let zero = F::splat(s, 0.0);
    // `A₂₂ v` from the lower triangle
    let sym = |a: &Lower<S>, i: usize, j: usize| if j <= i { a[i][j] } else { a[j][i] };
    let mut v = [[zero; N]; L];
    let mut beta = [zero; L];
    for l in 0..L {
        let a = &a[l];
        let mut tail2 = zero;
        for i in K + 2..N {
            tail2 = tail2 + a[i][K] * a[i][K];
        }
        let x0 = a[K + 1][K];
        d[l][K] = a[K][K];
        let norm2 = tail2 + x0 * x0;
        let reduced = tail2.le(F::splat(s, f64::MIN_POSITIVE));
        let norm = norm2.sqrt();
        let alpha = M::select(x0.gt(zero), -norm, norm);
        for i in K + 1..N {
            v[l][i] = a[i][K];
        }
        v[l][K + 1] = v[l][K + 1] - alpha;
        let vtv = tail2 + v[l][K + 1] * v[l][K + 1];
        beta[l] = M::select(reduced, zero, F::splat(s, 2.0) / vtv);
        e[l][K] = M::select(reduced, x0, alpha);
    }
    for l in 0..L {
        let (a, v) = (&mut a[l], &v[l]);
        // p = beta · A₂₂ v, then p − (beta vᵀp/2) v
        let mut p = [zero; N];
        for i in K + 1..N {
            let mut acc = zero;
            for j in K + 1..N {
                acc = acc + sym(a, i, j) * v[j];
            }
            p[i] = beta[l] * acc;
        }
        let mut vp = zero;
        for i in K + 1..N {
            vp = vp + v[i] * p[i];
        }
        let kk = beta[l] * vp * 0.5;
        for i in K + 1..N {
            p[i] = p[i] - kk * v[i];
        }
        for i in K + 1..N {
            for j in K + 1..=i {
                a[i][j] = a[i][j] - (v[i] * p[j] + p[i] * v[j]);
            }
        }
    }
}

impl Tridiagonal {
    /// This tridiagonal as the one lane of the scalar instance.
    pub(super) fn as_lane(&self) -> Tridiagonals<Scalar> {
        let splat = |v: &[f64; N]| v.map(|x| F::splat(Scalar::new(), x));
        Tridiagonals { d: splat(&self.d), e2: splat(&self.e2), e: splat(&self.e) }
    }

    /// [`Tridiagonals::norm_bound`] of this one.
    pub(super) fn norm_bound(&self) -> f64 {
        self.as_lane().norm_bound().store()[0]
    }

    /// [`Tridiagonals::gershgorin_below`] of this one.
    pub(super) fn gershgorin_below(&self, lo: usize, hi: usize, sign: f64, scale: f64) -> f64 {
        self.as_lane().gershgorin_below(lo, hi, sign, F::splat(Scalar::new(), scale)).store()[0]
    }
}
