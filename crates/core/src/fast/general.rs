//! The general (non-proportional) damped eigenvalues in lanes: the 12 roots of
//! `det(λ²N + λD + K) = 0` for any symmetric `D`, several poses at a time, no allocation.
//!
//! With `N = LLᵀ` and `z = Lᵀs` the problem is `z̈ + D̃ż + Ãz = 0`, `Ã = L⁻¹KL⁻ᵀ`,
//! `D̃ = L⁻¹DL⁻ᵀ` (the kernel's congruence; `L = diag(√d)` for massless legs). Its
//! first-order form in the state `(z, ż/ω)`,
//!
//! ```text
//! H = [[0, ωI], [−Ã/ω, −D̃]],
//! ```
//!
//! has the same eigenvalues for any `ω > 0`; `ω = √(tr Ã / 6)` (an rms undamped frequency)
//! makes its blocks of one size, as balancing would. `H` is reduced to upper Hessenberg
//! form by Householder reflectors and its eigenvalues found by Francis' implicit
//! double-shift QR (Golub & Van Loan, §7.5), written for this size:
//!
//! - Every lane runs its own iteration: its own active window `[lo, hi]`, shifts and
//!   deflations (scalar bookkeeping per lane between sweeps). A sweep's reflectors are
//!   applied in all lanes at once; in a lane whose window does not cover a step the
//!   reflector is the identity (`β = 0`), which leaves the lane's bits untouched. So each
//!   lane's eigenvalues are the same bits whatever the other lanes hold and whatever the
//!   instruction set (a test).
//! - The eigenvalues only are wanted, so the reflectors are applied only inside the union
//!   of the running lanes' windows (the parts outside a window do not change its
//!   eigenvalues and are never read again).
//! - Deflation where `|h_{l,l−1}| ≤ ε(|h_{l−1,l−1}| + |h_{l,l}|)` or where setting it to
//!   zero moves the eigenvalues by less than `ε` of them ([`negligible`]); ad-hoc shifts
//!   after every 10 iterations without one; a lane that has not converged after `30·12` iterations
//!   (never observed) is reported as such and the kernel solves it with faer instead.

use pulp::Simd;

use super::lanes::{F, M, MAX_LANES};
use super::tridiagonal::Lower;
use crate::math::Complex;

/// The state's size.
const S: usize = 12;

/// A 12×12 matrix per lane, padded with a zero row and column (so that a sweep's last
/// reflector, of two rows, is a three-row one with a zero third component).
type Square = [[[f64; MAX_LANES]; S + 1]; S + 1];

/// Iterations per eigenvalue before a lane gives up (as LAPACK's `dhseqr`).
const MAX_ITERATIONS: usize = 30 * S;

/// The 12 eigenvalues of each lane of `a` = `Ã`, `d` = `D̃` (lower triangles) in no
/// particular order; `None` in a lane that is not `live`, or whose iteration did not
/// converge or met a non-finite entry.
#[inline(always)]
pub(crate) fn damped_eigenvalues<S: Simd>(
    s: S,
    a: &Lower<S>,
    d: &Lower<S>,
    live: [bool; MAX_LANES],
) -> [Option<[Complex; S]>; MAX_LANES] {
    let mut h = state_matrix(s, a, d);
    hessenberg(s, &mut h);
    francis(s, &mut h, live)
}

/// `H = [[0, ωI], [−Ã/ω, −D̃]]` per lane, `ω = √(tr Ã / 6)` (1 where that is not a
/// positive number: a discarded lane).
#[inline(always)]
fn state_matrix<S: Simd>(s: S, a: &Lower<S>, d: &Lower<S>) -> Square {
    let zero = F::splat(s, 0.0);
    let mut trace = zero;
    for r in 0..6 {
        trace = trace + a[r][r];
    }
    let w = (trace * (1.0 / 6.0)).sqrt();
    let w = M::select(w.gt(zero), w, F::splat(s, 1.0));
    let inv = F::splat(s, 1.0) / w;
    let mut h = [[[0.0; MAX_LANES]; S + 1]; S + 1];
    for r in 0..6 {
        h[r][r + 6] = w.store();
        for c in 0..6 {
            let (ar, dr) = if c <= r { (a[r][c], d[r][c]) } else { (a[c][r], d[c][r]) };
            h[r + 6][c] = (-(ar * inv)).store();
            h[r + 6][c + 6] = (-dr).store();
        }
    }
    h
}

#[inline(always)]
fn ld<S: Simd>(s: S, h: &Square, r: usize, c: usize) -> F<S> {
    F::load(s, &h[r][c])
}

/// A reflector `P = I − β vvᵀ` of three rows (the third component zero for two), per lane,
/// with `Px = αe₁` for the `x` it was made from. `β = 0` (the identity) where `x = 0`.
#[derive(Clone, Copy)]
struct Reflector<S: Simd> {
    v: [F<S>; 3],
    beta: F<S>,
    alpha: F<S>,
}

impl<S: Simd> Reflector<S> {
    #[inline(always)]
    fn new(s: S, x: [F<S>; 3]) -> Self {
        let zero = F::splat(s, 0.0);
        let norm = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        let sign = M::select(x[0].ge(zero), F::splat(s, 1.0), F::splat(s, -1.0));
        let alpha = -(sign * norm);
        // vᵀv = 2‖x‖(‖x‖ + |x₀|)
        let nonzero = norm.gt(zero);
        let beta = M::select(nonzero, F::splat(s, 1.0) / (norm * (norm + x[0].abs())), zero);
        Reflector { v: [x[0] - alpha, x[1], x[2]], beta, alpha }
    }

    /// Rows `k..k+3` of `h` from the left, columns `cols`.
    #[inline(always)]
    fn left(&self, s: S, h: &mut Square, k: usize, cols: std::ops::Range<usize>) {
        for c in cols {
            let x = [ld(s, h, k, c), ld(s, h, k + 1, c), ld(s, h, k + 2, c)];
            let p = (self.v[0] * x[0] + self.v[1] * x[1] + self.v[2] * x[2]) * self.beta;
            for q in 0..3 {
                h[k + q][c] = (x[q] - p * self.v[q]).store();
            }
        }
    }

    /// Columns `k..k+3` of `h` from the right, rows `rows`.
    #[inline(always)]
    fn right(&self, s: S, h: &mut Square, k: usize, rows: std::ops::Range<usize>) {
        for r in rows {
            let x = [ld(s, h, r, k), ld(s, h, r, k + 1), ld(s, h, r, k + 2)];
            let p = (x[0] * self.v[0] + x[1] * self.v[1] + x[2] * self.v[2]) * self.beta;
            for q in 0..3 {
                h[r][k + q] = (x[q] - p * self.v[q]).store();
            }
        }
    }
}

/// Reduce `h` to upper Hessenberg form in every lane: `QᵀHQ` by the Householder reflectors
/// of columns `0..10` (the reflector of column `c` acts on rows and columns `c+1..12`).
#[inline(always)]
fn hessenberg<S: Simd>(s: S, h: &mut Square) {
    let zero = F::splat(s, 0.0);
    for c in 0..S - 2 {
        // x = h[c+1..12][c]
        let mut x = [zero; S];
        let mut norm2 = zero;
        for r in c + 1..S {
            x[r] = ld(s, h, r, c);
            norm2 = norm2 + x[r] * x[r];
        }
        let norm = norm2.sqrt();
        let x0 = x[c + 1];
        let sign = M::select(x0.ge(zero), F::splat(s, 1.0), F::splat(s, -1.0));
        let alpha = -(sign * norm);
        let beta = M::select(norm.gt(zero), F::splat(s, 1.0) / (norm * (norm + x0.abs())), zero);
        x[c + 1] = x0 - alpha;
        let v = x;
        // from the left: rows c+1..12, columns c..12 (column c becomes (α, 0, …))
        for col in c + 1..S {
            let mut p = zero;
            for r in c + 1..S {
                p = p + v[r] * ld(s, h, r, col);
            }
            p = p * beta;
            for r in c + 1..S {
                h[r][col] = (ld(s, h, r, col) - p * v[r]).store();
            }
        }
        // the lanes where the column was already reduced keep it
        let reduced = beta.gt(zero);
        h[c + 1][c] = M::select(reduced, alpha, ld(s, h, c + 1, c)).store();
        for r in c + 2..S {
            h[r][c] = M::select(reduced, zero, ld(s, h, r, c)).store();
        }
        // from the right: columns c+1..12, all rows
        for row in 0..S {
            let mut p = zero;
            for r in c + 1..S {
                p = p + ld(s, h, row, r) * v[r];
            }
            p = p * beta;
            for r in c + 1..S {
                h[row][r] = (ld(s, h, row, r) - p * v[r]).store();
            }
        }
    }
}

/// One lane's state in the QR iteration.
#[derive(Clone, Copy)]
struct Lane {
    /// Still iterating.
    running: bool,
    /// The active window `[lo, hi]` (rows and columns).
    lo: usize,
    hi: usize,
    /// Iterations since the last deflation, and in all.
    its: usize,
    total: usize,
    /// The sweep's first column `(x, y, z)` at row `lo`.
    first: [f64; 3],
    /// Eigenvalues found so far.
    found: [Complex; S],
    count: usize,
    failed: bool,
}

/// Whether the subdiagonal `sub = h_{l,l−1}` can be set to zero: `|sub| ≤ ε(|h_{l−1,l−1}| +
/// |h_{l,l}|)`, or the perturbation that setting it to zero makes to the eigenvalues,
/// about `|h_{l,l−1}h_{l−1,l}| / |h_{l−1,l−1} − h_{l,l}|`, is below `ε` of them (Ahues &
/// Tisseur's criterion). The second deflates two nearly equal blocks coupled by a tiny
/// entry, where the shifts cannot tell the blocks apart and the first never holds (two
/// critically damped modes of one frequency: a double Jordan block).
fn negligible(sub: f64, sup: f64, a: f64, d: f64) -> bool {
    if sub == 0.0 || sub.abs() <= f64::EPSILON * (a.abs() + d.abs()) {
        return true;
    }
    let (ab, ba) = (sub.abs().max(sup.abs()), sub.abs().min(sup.abs()));
    let (aa, bb) = (d.abs().max((a - d).abs()), d.abs().min((a - d).abs()));
    let s = aa + ab;
    s > 0.0 && ba * (ab / s) <= f64::EPSILON * (bb * (aa / s))
}

/// The eigenvalues of the 2×2 block `[[a, b], [c, d]]`.
fn block_eigenvalues(a: f64, b: f64, c: f64, d: f64) -> [Complex; 2] {
    let p = 0.5 * (a - d);
    let q = p * p + b * c;
    if q >= 0.0 {
        let z = p + q.sqrt().copysign(p);
        let l1 = d + z;
        let l2 = if z == 0.0 { d } else { d - (b / z) * c };
        [Complex::new(l1, 0.0), Complex::new(l2, 0.0)]
    } else {
        let (re, im) = (d + p, (-q).sqrt());
        [Complex::new(re, im), Complex::new(re, -im)]
    }
}

impl Lane {
    /// Deflate what has converged at the bottom of the window; then, unless finished, the
    /// next sweep's window and first column. `h` is this lane's matrix (lane `j` of it).
    fn prepare(&mut self, h: &mut Square, j: usize) {
        let at = |h: &Square, r: usize, c: usize| h[r][c][j];
        loop {
            if self.count == S {
                self.running = false;
                return;
            }
            let hi = self.hi;
            // the lowest l whose subdiagonal entries from l+1 to hi are not negligible
            let mut l = hi;
            while l > 0 {
                let sub = at(h, l, l - 1);
                if !sub.is_finite() {
                    self.fail();
                    return;
                }
                if negligible(sub, at(h, l - 1, l), at(h, l - 1, l - 1), at(h, l, l)) {
                    break;
                }
                l -= 1;
            }
            if l > 0 {
                h[l][l - 1][j] = 0.0;
            }
            if l == hi {
                self.push(Complex::new(at(h, hi, hi), 0.0));
                self.next_window(1);
            } else if l + 1 == hi {
                let [e1, e2] = block_eigenvalues(at(h, l, l), at(h, l, hi), at(h, hi, l), at(h, hi, hi));
                self.push(e1);
                self.push(e2);
                self.next_window(2);
            } else {
                self.lo = l;
                break;
            }
        }
        self.its += 1;
        self.total += 1;
        if self.total > MAX_ITERATIONS {
            self.fail();
            return;
        }
        let (lo, hi) = (self.lo, self.hi);
        let (trace, det) = if self.its.is_multiple_of(10) {
            // ad-hoc shifts (EISPACK's): break a cycle
            let x = at(h, hi, hi - 1).abs() + at(h, hi - 1, hi - 2).abs();
            (1.5 * x, x * x)
        } else {
            let (a, b, c, d) = (at(h, hi - 1, hi - 1), at(h, hi - 1, hi), at(h, hi, hi - 1), at(h, hi, hi));
            (a + d, a * d - b * c)
        };
        let (a, b, c, d, e) =
            (at(h, lo, lo), at(h, lo, lo + 1), at(h, lo + 1, lo), at(h, lo + 1, lo + 1), at(h, lo + 2, lo + 1));
        self.first = [a * a + b * c - trace * a + det, c * (a + d - trace), c * e];
        if !self.first.iter().all(|x| x.is_finite()) {
            self.fail();
        }
    }

    fn push(&mut self, e: Complex) {
        self.found[self.count] = e;
        self.count += 1;
    }

    /// The window's bottom moved up by `n` rows.
    fn next_window(&mut self, n: usize) {
        self.its = 0;
        if self.count < S {
            self.hi -= n;
        }
    }

    fn fail(&mut self) {
        self.running = false;
        self.failed = true;
    }
}

/// Francis double-shift QR on the Hessenberg `h` of every `live` lane.
#[inline(always)]
fn francis<S: Simd>(s: S, h: &mut Square, live: [bool; MAX_LANES]) -> [Option<[Complex; S]>; MAX_LANES] {
    let zero = F::splat(s, 0.0);
    let mut lanes = [Lane {
        running: false,
        lo: 0,
        hi: S - 1,
        its: 0,
        total: 0,
        first: [0.0; 3],
        found: [Complex::new(0.0, 0.0); S],
        count: 0,
        failed: false,
    }; MAX_LANES];
    for j in 0..F::<S>::LANES {
        lanes[j].running = live[j];
    }
    loop {
        for (j, lane) in lanes.iter_mut().enumerate() {
            if lane.running {
                lane.prepare(h, j);
            }
        }
        let running = lanes.map(|l| l.running);
        if !running.iter().any(|&r| r) {
            break;
        }
        let from = lanes.iter().filter(|l| l.running).map(|l| l.lo).min().unwrap_or(0);
        let to = lanes.iter().filter(|l| l.running).map(|l| l.hi).max().unwrap_or(0);
        let first = [0, 1, 2].map(|q| F::load(s, &lanes.map(|l| l.first[q])));
        for k in from..to {
            // the lanes at this step: starting (k = lo), chasing (lo < k < hi), and of those
            // the ones whose window still has a row k+2
            let starting = M::from_lanes(s, std::array::from_fn(|j| running[j] && lanes[j].lo == k));
            let chasing = M::from_lanes(s, std::array::from_fn(|j| running[j] && lanes[j].lo < k && k < lanes[j].hi));
            let three = M::from_lanes(s, std::array::from_fn(|j| k + 2 <= lanes[j].hi));
            let mut x = first;
            if k > 0 {
                let bulge = [ld(s, h, k, k - 1), ld(s, h, k + 1, k - 1), ld(s, h, k + 2, k - 1)];
                for q in 0..3 {
                    x[q] = M::select(chasing, bulge[q], x[q]);
                }
            }
            let on = starting | chasing;
            for q in 0..3 {
                x[q] = M::select(on, x[q], zero);
            }
            x[2] = M::select(three, x[2], zero);
            let p = Reflector::new(s, x);
            // only the running lanes' windows matter: columns up to the last `hi`, rows from
            // the first `lo` (entries outside a lane's window are never read again)
            p.left(s, h, k, k.saturating_sub(1)..to + 1);
            if k > 0 {
                // the bulge's column: exactly (α, 0, 0) where chasing
                h[k][k - 1] = M::select(chasing, p.alpha, ld(s, h, k, k - 1)).store();
                h[k + 1][k - 1] = M::select(chasing, zero, ld(s, h, k + 1, k - 1)).store();
                h[k + 2][k - 1] = M::select(chasing, zero, ld(s, h, k + 2, k - 1)).store();
            }
            p.right(s, h, k, from..(k + 4).min(to + 1));
        }
    }
    std::array::from_fn(|j| (live[j] && !lanes[j].failed && lanes[j].count == S).then_some(lanes[j].found))
}

#[cfg(test)]
#[path = "general_tests.rs"]
mod tests;
