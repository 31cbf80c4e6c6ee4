//! Extreme eigenvalues of a symmetric 6×6 matrix, fast: Householder reduction to
//! tridiagonal form, then Laguerre's method on the characteristic polynomial from outside
//! the spectrum (Gershgorin bounds).
//!
//! Why this works: the characteristic polynomial of a symmetric matrix has only real roots,
//! and from a point below the smallest root Laguerre's iteration increases monotonically
//! and converges to that root (cubically for a simple root), never overshooting. Below the
//! spectrum every pivot `qₖ` of the `LDLᵀ` recurrence of `T − xI` is positive (Sturm), so
//! `p'/p` and `(p'/p)'` come from the pivots without overflow. Off-diagonals negligible
//! against their neighbours split the matrix, so an exact double eigenvalue (symmetric
//! poses of a symmetric platform) never slows the iteration; a near-double one takes a few
//! more steps. If the iteration ever fails to settle, the caller falls back to a full
//! solver (never observed; counted in tests).
//!
//! Warm start ([`kernel_extremes_warm`]): the sweep's consecutive poses have nearly equal
//! spectra, so the iteration may start from a point near the previous pose's eigenvalue
//! instead of the Gershgorin bound. Such a start is used only if the Sturm pivots there are
//! all positive, i.e. it is provably below the least eigenvalue; otherwise the iteration
//! falls back to the Gershgorin start. Since Laguerre's iteration from any point below the
//! spectrum converges monotonically to the least root, a start changes the number of
//! steps, never the root (to within round-off).

#![allow(
    clippy::inline_always,
    reason = "generic SIMD code must inline into the body `pulp` compiles for the instruction set (lanes.rs)"
)]

use pulp::{Scalar, Simd};

use super::lanes::{F, M, MAX_LANES};
use crate::math::Mat6;

/// Counts of the extreme-eigenvalue iterations on this thread (debug builds only: with
/// `debug_assertions` off nothing is counted and [`iteration_stats`] returns zeros).
///
/// A diagnostic for tests and profiling runs, not part of the results.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IterationStats {
    /// Eigenvalues computed (three per kernel call, one per block of a split tridiagonal).
    pub eigenvalues: u64,
    /// Evaluations of the pivot recurrence, over all eigenvalues.
    pub evaluations: u64,
    /// Rounds of the interleaved iteration (each evaluates every unsettled lane once).
    pub lockstep_rounds: u64,
    /// Warm starts used (their pivots were all positive).
    pub warm_accepted: u64,
    /// Warm starts rejected (not provably below the spectrum: the Gershgorin start was used).
    pub warm_rejected: u64,
    /// Iterations that did not settle within their cap (the caller then used a full solver).
    pub unsettled: u64,
}

#[cfg(debug_assertions)]
thread_local! {
    static STATS: std::cell::Cell<IterationStats> = const { std::cell::Cell::new(IterationStats {
        eigenvalues: 0, evaluations: 0, lockstep_rounds: 0, warm_accepted: 0, warm_rejected: 0, unsettled: 0,
    }) };
}

/// This thread's [`IterationStats`] since it started or since [`reset_iteration_stats`]
/// (all zero unless built with `debug_assertions`).
pub fn iteration_stats() -> IterationStats {
    #[cfg(debug_assertions)]
    {
        STATS.with(std::cell::Cell::get)
    }
    #[cfg(not(debug_assertions))]
    {
        IterationStats::default()
    }
}

/// Set this thread's [`IterationStats`] to zero.
pub fn reset_iteration_stats() {
    #[cfg(debug_assertions)]
    STATS.with(|s| s.set(IterationStats::default()));
}

/// Add to this thread's counts (nothing without `debug_assertions`).
#[inline]
#[cfg_attr(not(debug_assertions), allow(unused_variables))]
fn count(f: impl FnOnce(&mut IterationStats)) {
    #[cfg(debug_assertions)]
    STATS.with(|s| {
        let mut v = s.get();
        f(&mut v);
        s.set(v);
    });
}

const N: usize = 6;

/// A symmetric tridiagonal matrix: diagonal `d`, squared off-diagonals `e2` (`e2[k]`
/// couples `k` and `k+1`; `e2[5]` unused).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tridiagonal {
    d: [f64; N],
    e2: [f64; N],
    e: [f64; N],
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
    d: [F<S>; N],
    e2: [F<S>; N],
    e: [F<S>; N],
}

impl<S: Simd> Tridiagonals<S> {
    /// Lane `j`.
    #[inline(always)]
    fn lane(&self, j: usize) -> Tridiagonal {
        let get = |v: &[F<S>; N]| v.map(|x| x.store()[j]);
        Tridiagonal { d: get(&self.d), e2: get(&self.e2), e: get(&self.e) }
    }

    /// Where no off-diagonal is negligible (see [`tridiagonalize`]).
    #[inline(always)]
    fn unsplit(&self) -> M<S> {
        let zero = F::splat(self.d[0].simd(), 0.0);
        let mut split = self.e2[0].le(zero);
        for k in 1..N - 1 {
            split = split | self.e2[k].le(zero);
        }
        !split
    }

    /// A bound on the norm (the largest Gershgorin radius plus centre), per lane.
    #[inline(always)]
    fn norm_bound(&self) -> F<S> {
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
    fn gershgorin_below(&self, lo: usize, hi: usize, sign: f64, scale: F<S>) -> F<S> {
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

/// What one Laguerre iteration proposes from `x` below the spectrum, with
/// `(G, H) = (p′/p, −(p′/p)′)` at `x` (degree `n`).
enum Step {
    /// The step was below round-off: the root.
    Settled(f64),
    /// `safe`: Laguerre's point, never past the least root. `pair`: the step for a double
    /// root, further right, to be kept only if the Sturm pivots there are still positive.
    Next { safe: f64, pair: Option<f64> },
}

/// [`laguerre_steps`] of one lane.
fn laguerre_step(n: f64, x: f64, g: f64, h: f64, scale: f64) -> Step {
    let s = Scalar::new();
    let st = laguerre_steps(s, n, F::splat(s, x), F::splat(s, g), F::splat(s, h), F::splat(s, scale));
    let one = |v: F<Scalar>| v.store()[0];
    if st.settled.lanes()[0] {
        Step::Settled(one(st.value))
    } else {
        Step::Next { safe: one(st.safe), pair: st.pair.lanes()[0].then(|| one(st.pair_point)) }
    }
}

/// A [`Step`] per lane.
struct Steps<S: Simd> {
    /// Where the step was below round-off; the root is then `value`.
    settled: M<S>,
    value: F<S>,
    /// Laguerre's point.
    safe: F<S>,
    /// Where the double-root step `pair_point` is proposed.
    pair: M<S>,
    pair_point: F<S>,
}

/// One Laguerre step per lane. Far from a pair of close roots (the symmetric platforms'
/// modes come in pairs) `G²/H ≈ 2` and the plain step only shrinks the distance by a
/// constant factor; the step for a double root jumps to the pair. (Larger multiplicities
/// overshoot more often than they help: measured.)
#[inline(always)]
fn laguerre_steps<S: Simd>(s: S, n: f64, x: F<S>, g: F<S>, h: F<S>, scale: F<S>) -> Steps<S> {
    let zero = F::splat(s, 0.0);
    let spread = h * n - g * g;
    let spread = M::select(spread.gt(zero), spread, zero);
    let step = F::splat(s, n) / (g - (spread * (n - 1.0)).sqrt());
    let finite = step.is_finite();
    let safe = x - step;
    // settled if the step is below round-off, or, one evaluation sooner, if the least root
    // is known to within round-off: it is in [x + |step|, x − G/H] (Laguerre's point is
    // below it; above, with yᵢ = 1/(λᵢ − x) > 0, S₂ ≤ y₁S₁ for S₁ = Σyᵢ = −G, S₂ = Σyᵢ² = H)
    let tol = safe.abs() * (4.0 * f64::EPSILON) + scale * 1e-17;
    let settled = !finite | step.abs().le(tol) | (step * h - g).le(tol * h);
    // round(G²/H) clamped to {1, 2}
    let pair_point = x - F::splat(s, n) / (g - (spread * ((n - 2.0) / 2.0)).sqrt());
    let pair = (g * g).ge(h * 2.5) & pair_point.gt(safe);
    Steps { settled, value: M::select(finite, safe, x), safe, pair, pair_point }
}

impl Tridiagonal {
    /// This tridiagonal as the one lane of the scalar instance.
    fn as_lane(&self) -> Tridiagonals<Scalar> {
        let splat = |v: &[f64; N]| v.map(|x| F::splat(Scalar::new(), x));
        Tridiagonals { d: splat(&self.d), e2: splat(&self.e2), e: splat(&self.e) }
    }

    /// [`Tridiagonals::norm_bound`] of this one.
    fn norm_bound(&self) -> f64 {
        self.as_lane().norm_bound().store()[0]
    }

    /// [`Tridiagonals::gershgorin_below`] of this one.
    fn gershgorin_below(&self, lo: usize, hi: usize, sign: f64, scale: f64) -> f64 {
        self.as_lane().gershgorin_below(lo, hi, sign, F::splat(Scalar::new(), scale)).store()[0]
    }

    /// Least eigenvalue of the block `[lo, hi)` (unreduced or not), or `None` if the
    /// iteration did not settle within its cap.
    fn block_min(&self, lo: usize, hi: usize, sign: f64, scale: f64) -> Option<f64> {
        let n = (hi - lo) as f64;
        let d = |k: usize| sign * self.d[k];
        let mut x = self.gershgorin_below(lo, hi, sign, scale);
        count(|s| s.eigenvalues += 1);
        if hi - lo == 1 {
            return Some(d(lo));
        }
        let Some(mut cur) = self.laguerre_terms(lo, hi, sign, x) else { return Some(x) };
        for _ in 0..100 {
            let (g, h) = cur;
            let (safe, pair) = match laguerre_step(n, x, g, h, scale) {
                Step::Settled(v) => return Some(v),
                Step::Next { safe, pair } => (safe, pair),
            };
            if let Some(xm) = pair
                && let Some(t) = self.laguerre_terms(lo, hi, sign, xm)
            {
                (x, cur) = (xm, t);
                continue;
            }
            match self.laguerre_terms(lo, hi, sign, safe) {
                Some(t) => (x, cur) = (safe, t),
                None => return Some(safe), // at the root to within round-off
            }
        }
        count(|s| s.unsettled += 1);
        None
    }

    /// `(G, H) = (p'/p, −(p'/p)')` of `p(x) = det(sign·T − xI)` on the block `[lo, hi)`,
    /// from the pivots `qₖ` of the `LDLᵀ` recurrence and their derivatives; `None` if a
    /// pivot is not positive (`x` is not below the spectrum).
    #[inline]
    fn laguerre_terms(&self, lo: usize, hi: usize, sign: f64, x: f64) -> Option<(f64, f64)> {
        count(|s| s.evaluations += 1);
        let mut q = sign * self.d[lo] - x;
        if q <= 0.0 {
            return None;
        }
        let (mut q1, mut q2) = (-1.0f64, 0.0f64);
        let mut r = 1.0 / q;
        let mut g = q1 * r;
        let mut h = g * g;
        for k in lo + 1..hi {
            let b2 = self.e2[k - 1];
            let r2 = r * r;
            let nq2 = b2 * r2 * (q2 - 2.0 * q1 * q1 * r);
            q1 = -1.0 + b2 * q1 * r2;
            q2 = nq2;
            q = sign * self.d[k] - x - b2 * r;
            if q <= 0.0 {
                return None;
            }
            r = 1.0 / q;
            let gk = q1 * r;
            g += gk;
            h += gk * gk - q2 * r;
        }
        Some((g, h))
    }

    /// Least eigenvalue (`sign = 1`) or minus the largest (`sign = −1`).
    fn extreme(&self, sign: f64) -> Option<f64> {
        let scale = self.norm_bound();
        let mut best = f64::INFINITY;
        let mut lo = 0;
        for k in 0..N {
            if k == N - 1 || self.e2[k] == 0.0 {
                best = best.min(self.block_min(lo, k + 1, sign, scale)?);
                lo = k + 1;
            }
        }
        Some(best)
    }
}

/// `(λ_min, λ_max)` of a symmetric 6×6 matrix (lower triangle read). `None` if the
/// iteration did not settle (the caller then uses a full solver).
pub fn extreme_eigenvalues(m: &Mat6) -> Option<(f64, f64)> {
    let t = tridiagonalize(m);
    Some((t.extreme(1.0)?, -t.extreme(-1.0)?))
}

/// `λ_min` of a symmetric 6×6 matrix (lower triangle read).
pub fn min_eigenvalue(m: &Mat6) -> Option<f64> {
    tridiagonalize(m).extreme(1.0)
}

/// The least eigenvalue of `signs[l]·tₗ` for every lane of `L` unsplit tridiagonals at
/// once: the iteration of [`Tridiagonal::extreme`], with the `L` pivot recurrences
/// (independent chains of divisions) interleaved in one loop so that their latencies
/// overlap, and every lane following its own steps (selects, no branches per lane).
///
/// `starts[l]` is a warm start per lane (a point believed to be just below the least
/// eigenvalue of `signs[l]·tₗ`): used if it is finite, above the Gershgorin bound, and its
/// Sturm pivots are all positive; otherwise the lane starts from the Gershgorin bound.
/// Only the `live` lanes are iterated. Returns the eigenvalues and the lanes where all `L`
/// settled (live lanes only).
#[inline(always)]
fn lockstep_min<S: Simd, const L: usize>(
    s: S,
    ts: [&Tridiagonals<S>; L],
    signs: [f64; L],
    starts: [F<S>; L],
    live: M<S>,
) -> ([F<S>; L], M<S>) {
    let n = N as f64;
    let zero = F::splat(s, 0.0);
    let no = M::splat(s, false);
    let (mut scale, mut cold, mut warm, mut cand) = ([zero; L], [zero; L], [no; L], [zero; L]);
    for l in 0..L {
        scale[l] = ts[l].norm_bound();
        cold[l] = ts[l].gershgorin_below(0, N, signs[l], scale[l]);
        warm[l] = starts[l].is_finite() & starts[l].gt(cold[l]);
        // a rejected warm start falls back on the Gershgorin start, as a passed pair step
        // does on the plain step: `cand` is evaluated, `safe` (where `has_safe`) is the
        // fallback
        cand[l] = M::select(warm[l], starts[l], cold[l]);
    }
    let mut safe = cold;
    let mut has_safe = warm;
    let mut done = [!live; L];
    let mut x = [zero; L];
    count(|c| c.eigenvalues += (L * count_lanes(live)) as u64);
    for round in 0..200 {
        let mut active = [no; L];
        let mut any = false;
        for l in 0..L {
            active[l] = !done[l];
            any |= active[l].any();
        }
        if !any {
            break;
        }
        count(|c| {
            c.lockstep_rounds += 1;
            c.evaluations += active.iter().map(|&a| count_lanes(a) as u64).sum::<u64>();
        });
        // evaluate every lane's candidate, the recurrences interleaved
        let (mut q, mut ok, mut r, mut g, mut h) = ([zero; L], [no; L], [zero; L], [zero; L], [zero; L]);
        let mut q1 = [F::splat(s, -1.0); L];
        let mut q2 = [zero; L];
        for l in 0..L {
            q[l] = ts[l].d[0] * signs[l] - cand[l];
            ok[l] = q[l].gt(zero);
            r[l] = F::splat(s, 1.0) / q[l];
            g[l] = q1[l] * r[l];
            h[l] = g[l] * g[l];
        }
        for k in 1..N {
            for l in 0..L {
                let b2 = ts[l].e2[k - 1];
                let r2 = r[l] * r[l];
                let nq2 = b2 * r2 * (q2[l] - q1[l] * q1[l] * r[l] * 2.0);
                q1[l] = b2 * q1[l] * r2 - 1.0;
                q2[l] = nq2;
                q[l] = ts[l].d[k] * signs[l] - cand[l] - b2 * r[l];
                ok[l] = ok[l] & q[l].gt(zero);
                r[l] = F::splat(s, 1.0) / q[l];
                let gk = q1[l] * r[l];
                g[l] = g[l] + gk;
                h[l] = h[l] + (gk * gk - q2[l] * r[l]);
            }
        }
        for l in 0..L {
            count(|c| {
                if round == 0 {
                    c.warm_accepted += count_lanes(active[l] & warm[l] & ok[l]) as u64;
                    c.warm_rejected += count_lanes(active[l] & warm[l] & !ok[l]) as u64;
                }
            });
            let bad = active[l] & !ok[l];
            // the double-root step (or the warm start) passed the root: take the plain step
            // (or the Gershgorin start) instead
            let back = bad & has_safe[l];
            // the plain step can only pass it by round-off: settled
            let stop = bad & !has_safe[l];
            let st = laguerre_steps(s, n, cand[l], g[l], h[l], scale[l]);
            let good = active[l] & ok[l];
            let settled = good & st.settled;
            let pair = good & !st.settled & st.pair;
            x[l] = M::select(stop, cand[l], M::select(settled, st.value, x[l]));
            done[l] = done[l] | stop | settled;
            let next = M::select(back, safe[l], M::select(pair, st.pair_point, st.safe));
            cand[l] = M::select(active[l], next, cand[l]);
            safe[l] = M::select(pair, st.safe, safe[l]);
            has_safe[l] = pair | (has_safe[l] & !active[l]);
        }
    }
    let mut settled = live;
    for d in done {
        settled = settled & d;
    }
    count(|c| c.unsettled += count_lanes(live & !settled) as u64);
    (x, settled)
}

/// The number of lanes where `m` holds.
#[inline(always)]
#[cfg_attr(not(debug_assertions), allow(dead_code))]
fn count_lanes<S: Simd>(m: M<S>) -> usize {
    m.lanes().iter().filter(|&&b| b).count()
}

/// What [`kernel_lanes`] found in each lane.
pub(crate) struct KernelLanes<S: Simd> {
    ta: Tridiagonals<S>,
    tm: Tridiagonals<S>,
    /// `[λ_min(A), −λ_max(A), λ_min(M)]` where `settled`.
    x: [F<S>; 3],
    settled: M<S>,
    unsplit: M<S>,
}

/// [`kernel_extremes_warm`] of every lane: the tridiagonal forms and the iterations of the
/// unsplit ones (of the `live` lanes); [`KernelLanes::extremes`] finishes the others.
#[inline(always)]
pub(crate) fn kernel_lanes<S: Simd>(s: S, a: Lower<S>, m: Lower<S>, starts: [F<S>; 3], live: M<S>) -> KernelLanes<S> {
    let [ta, tm] = tridiagonalize_lanes(s, [a, m]);
    let unsplit = ta.unsplit() & tm.unsplit();
    let (x, settled) =
        lockstep_min(s, [&ta, &ta, &tm], [1.0, -1.0, 1.0], [starts[0], -starts[1], starts[2]], live & unsplit);
    KernelLanes { ta, tm, x, settled, unsplit }
}

impl<S: Simd> KernelLanes<S> {
    /// `(λ_min(a), λ_max(a), λ_min(m))` of the `live` lanes; `None` where an iteration did
    /// not settle (the caller then uses a full solver), and in the other lanes. A
    /// tridiagonal that splits into blocks is iterated block by block, from the Gershgorin
    /// bounds.
    #[inline(always)]
    pub(crate) fn extremes(&self, live: [bool; MAX_LANES]) -> [Option<(f64, f64, f64)>; MAX_LANES] {
        let x = self.x.map(F::store);
        let (settled, unsplit) = (self.settled.lanes(), self.unsplit.lanes());
        std::array::from_fn(|j| {
            if !live[j] {
                None
            } else if settled[j] {
                Some((x[0][j], -x[1][j], x[2][j]))
            } else if unsplit[j] {
                None
            } else {
                split_extremes(&self.ta.lane(j), &self.tm.lane(j))
            }
        })
    }
}

/// The extremes of two tridiagonals of which one splits (not inlined: rare).
fn split_extremes(ta: &Tridiagonal, tm: &Tridiagonal) -> Option<(f64, f64, f64)> {
    Some((ta.extreme(1.0)?, -ta.extreme(-1.0)?, tm.extreme(1.0)?))
}

/// `(λ_min(a), λ_max(a), λ_min(m))` of two symmetric 6×6 matrices (lower triangles read):
/// what the sweep kernel needs, the three iterations interleaved. `None` if an iteration
/// did not settle.
pub fn kernel_extremes(a: &Mat6, m: &Mat6) -> Option<(f64, f64, f64)> {
    kernel_extremes_warm(a, m, [f64::NAN; 3])
}

/// [`kernel_extremes`] from warm starts `[below λ_min(a), above λ_max(a), below λ_min(m)]`,
/// e.g. the previous pose's eigenvalues moved a little away from the spectrum.
///
/// A start is used only if it is provably outside the spectrum on its side (the Sturm
/// pivots there are all positive); a start inside or beyond the spectrum, or one that is
/// not finite, is harmless: that iteration starts from its Gershgorin bound, as in
/// [`kernel_extremes`]. The results agree with [`kernel_extremes`]' to within round-off,
/// not necessarily bit for bit. (A tridiagonal that splits into blocks ignores the starts.)
/// The sweep runs the same code over several poses at once (one per SIMD lane), with the
/// same results bit for bit.
pub fn kernel_extremes_warm(a: &Mat6, m: &Mat6, starts: [f64; 3]) -> Option<(f64, f64, f64)> {
    let s = Scalar::new();
    let k = kernel_lanes(s, lower(s, a), lower(s, m), starts.map(|x| F::splat(s, x)), M::splat(s, true));
    k.extremes(std::array::from_fn(|j| j == 0))[0]
}

#[cfg(test)]
mod tests {
    use super::*;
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
            let lanes = pulp::Arch::new().dispatch(Reduce(&ss, &ts));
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
                        assert!(
                            (want[k] - got[k]).abs() <= 1e-13 * norm,
                            "{i}: eigenvalue {k}: {} vs {}",
                            got[k],
                            want[k]
                        );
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
            let got = pulp::Arch::new().dispatch(Extremes { a: &a, m: &m, starts: &starts, live });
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
}
