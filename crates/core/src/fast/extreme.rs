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

use super::tridiagonal::{Lower, N, Tridiagonal, Tridiagonals, lower, tridiagonalize, tridiagonalize_lanes};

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
    pub(super) fn extreme(&self, sign: f64) -> Option<f64> {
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
pub(super) fn lockstep_min<S: Simd, const L: usize>(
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
#[path = "extreme_tests.rs"]
mod tests;
