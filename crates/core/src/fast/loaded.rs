//! The loaded platform on the kernel: the statics per lane, and the least `ξ` of dampers in
//! proportion to the springs that over-damps the loaded pose, in lanes.
//!
//! - **The statics** (leg forces `T = −W⁻¹G` and the geometric stiffness `K_g`) are the full
//!   analysis's own function ([`crate::analysis::statics`]), called per lane: a 6×6 solve and
//!   a few products, a small part of the pose's time. `K_g` goes to the com frame by the
//!   congruence of the frame change and is added to the lanes' `K`.
//! - **The damping requirement** is the full analysis's search
//!   ([`crate::analysis::overdamping::damping_scale_req`] of the pencil `(τN + K/τ,
//!   K_elastic)`), run in lanes: with `K_elastic = LLᵀ` (the kernel's Cholesky), `Ñ = L⁻¹NL⁻ᵀ`
//!   and `K̃ = L⁻¹KL⁻ᵀ` once per pose; then `f(t) = λ_max(eᵗÑ + e⁻ᵗK̃)` at each point of the
//!   same golden-section search on `t = ln τ` over `[ln μ_min, ln μ_max]`, down to the same
//!   width, every lane following its own bracket (lanes whose bracket is narrow enough wait,
//!   discarded). `λ_max` is the kernel's Laguerre iteration on the tridiagonal form
//!   (`extreme`), warm-started just above the bracket's values (a start inside the spectrum
//!   is rejected by its Sturm test: the Gershgorin start then). `f` is convex in `t` (`λ_max`
//!   is convex and non-decreasing in `(eᵗ, e⁻ᵗ)` on positive semi-definite `Ñ`, `K̃`), so the
//!   search finds its minimum.

#![allow(
    clippy::inline_always,
    reason = "generic SIMD code must inline into the body `pulp` compiles for the instruction set (lanes.rs)"
)]

use pulp::Simd;

use super::extreme::lockstep_min;
use super::lanes::{F, M, MAX_LANES};
use super::tridiagonal::{Lower, lane_matrix, tridiagonalize_lanes};
use crate::analysis::linalg::sym_max_eig;
use crate::analysis::statics::{Statics, statics};
use crate::error::Result;
use crate::math::Mat6;
use crate::platform::{Load, Platform};
use crate::pose::Pose;

/// What the kernel needs of a platform with a non-zero load.
#[derive(Clone, Debug)]
pub(crate) struct LoadTerms {
    /// The platform (its legs at a pose, its load, payload and legs' bodies).
    platform: Box<Platform>,
    load: Load,
    /// `ξ` of dampers in proportion to the springs ([`Platform::elastic_xi`]): the margin.
    pub(crate) elastic_xi: Option<f64>,
}

impl LoadTerms {
    pub(crate) fn new(p: &Platform, load: &Load) -> Self {
        LoadTerms { platform: Box::new(p.clone()), load: *load, elastic_xi: p.elastic_xi() }
    }

    /// The statics at `pose`, `K_g` in the com frame: `None` where the legs cannot hold the
    /// load (the full analysis's rule). Not inlined: scalar, the same bits on every
    /// instruction set.
    #[inline(never)]
    pub(crate) fn statics_com(&self, pose: &Pose) -> Option<Statics> {
        let p = &self.platform;
        let legs = p.legs_at(pose);
        let s = statics(&self.load, p.payload_mass_com(), pose, &legs, p.legs().mass())?;
        let f = p.payload().com_frame(pose);
        Some(Statics {
            leg_forces: s.leg_forces,
            geometric_stiffness: f.matrix_from_base_frame(&s.geometric_stiffness),
        })
    }

    /// Whether leg force `t` of leg `i` is beyond its actuator's limit.
    pub(crate) fn overloaded(&self, forces: &[f64; 6]) -> bool {
        (0..6).any(|i| self.platform.legs().overloaded(i, forces[i]))
    }
}

/// `λ_max` of each `live` lane of `x` (lower triangle); `start` a point believed to be just
/// above it (used only where it provably is). `None` in the other lanes, or where no solver
/// gave a value.
#[inline(always)]
fn max_eigenvalues<S: Simd>(s: S, x: &Lower<S>, start: F<S>, live: [bool; MAX_LANES]) -> [Option<f64>; MAX_LANES] {
    let [t] = tridiagonalize_lanes(s, [*x]);
    let unsplit = t.unsplit();
    let ([v], settled) = lockstep_min(s, [&t], [-1.0], [-start], M::from_lanes(s, live) & unsplit);
    let (v, settled) = (v.store(), settled.lanes());
    std::array::from_fn(|j| {
        if !live[j] {
            None
        } else if settled[j] {
            Some(-v[j])
        } else {
            // a split tridiagonal (block by block), or an iteration that did not settle
            t.lane(j).extreme(-1.0).map(|v| -v).or_else(|| sym_max_eig(&lane_matrix(x, j), "the loaded pencil").ok())
        }
    })
}

/// `1/φ`, the golden section's ratio (as the full analysis's search).
const INV_PHI: f64 = 0.618_033_988_749_894_8;

/// The width in `ln τ` the search ends at (as the full analysis's search).
const WIDTH: f64 = 1e-7;

/// The least `ξ` with which dampers `c = ξk` on every spring over-damp the loaded pose, in
/// each `live` lane: `min_τ λ_max(τN + K/τ, K_elastic)`; `k` the loaded `K`, `k_elastic` the
/// legs' and joints' part, `n` the inertia (com frame, lower triangles), `mu2[j]` lane `j`'s
/// `(μ²_min, μ²_max)` of `(K, N)`. `None` where it has none (`K_elastic` not positive definite,
/// `μ_min` not positive) and in the other lanes.
#[inline(always)]
pub(crate) fn scale_req_lanes<S: Simd>(
    s: S,
    k: &Lower<S>,
    k_elastic: &Lower<S>,
    n: &Lower<S>,
    mu2: [(f64, f64); MAX_LANES],
    live: [bool; MAX_LANES],
) -> Result<[Option<f64>; MAX_LANES]> {
    let (l, inv) = super::cholesky(s, k_elastic);
    let nt = super::congruence(s, n, &l, &inv);
    let kt = super::congruence(s, k, &l, &inv);
    // the lanes with a search: a positive μ_min and a factor L
    let diag = inv.map(F::store);
    let mut on = [false; MAX_LANES];
    let (mut a, mut b) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
    for j in 0..F::<S>::LANES {
        let factored = diag.iter().all(|d| d[j].is_finite() && d[j] > 0.0);
        let (lo, hi) = mu2[j];
        on[j] = live[j] && factored && lo > 0.0 && lo.is_finite() && hi.is_finite();
        if on[j] {
            (a[j], b[j]) = (lo.sqrt().ln(), hi.sqrt().ln());
        }
    }
    if !on.iter().any(|&o| o) {
        return Ok([None; MAX_LANES]);
    }
    let mut failed = [false; MAX_LANES];
    let nan = [f64::NAN; MAX_LANES];
    let mut c: [f64; MAX_LANES] = std::array::from_fn(|j| b[j] - INV_PHI * (b[j] - a[j]));
    let mut d: [f64; MAX_LANES] = std::array::from_fn(|j| a[j] + INV_PHI * (b[j] - a[j]));
    let (mut fc, mut fd) = (nan, nan);
    value(pencil_max(s, &nt, &kt, &c, &nan, on), on, &mut fc, &mut failed);
    value(pencil_max(s, &nt, &kt, &d, &fc, on), on, &mut fd, &mut failed);
    loop {
        let running: [bool; MAX_LANES] = std::array::from_fn(|j| on[j] && b[j] - a[j] > WIDTH);
        if !running.iter().any(|&r| r) {
            break;
        }
        // each running lane's next point: the new c (where fc ≤ fd) or the new d
        let mut next = [0.0; MAX_LANES];
        let mut left = [false; MAX_LANES];
        let mut above = [0.0; MAX_LANES];
        for j in (0..MAX_LANES).filter(|&j| running[j]) {
            above[j] = fc[j].max(fd[j]);
            if fc[j] <= fd[j] {
                (b[j], d[j], fd[j]) = (d[j], c[j], fc[j]);
                c[j] = b[j] - INV_PHI * (b[j] - a[j]);
                (next[j], left[j]) = (c[j], true);
            } else {
                (a[j], c[j], fc[j]) = (c[j], d[j], fd[j]);
                d[j] = a[j] + INV_PHI * (b[j] - a[j]);
                next[j] = d[j];
            }
        }
        let got = pencil_max(s, &nt, &kt, &next, &above, running);
        let mut fnext = nan;
        value(got, running, &mut fnext, &mut failed);
        for j in (0..MAX_LANES).filter(|&j| running[j]) {
            if left[j] {
                fc[j] = fnext[j];
            } else {
                fd[j] = fnext[j];
            }
        }
    }
    let (mut fa, mut fb) = (nan, nan);
    let above: [f64; MAX_LANES] = std::array::from_fn(|j| fc[j].max(fd[j]));
    value(pencil_max(s, &nt, &kt, &a, &above, on), on, &mut fa, &mut failed);
    value(pencil_max(s, &nt, &kt, &b, &above, on), on, &mut fb, &mut failed);
    let mut out = [None; MAX_LANES];
    for j in (0..MAX_LANES).filter(|&j| on[j]) {
        if failed[j] {
            return Err(crate::error::Error::Numerical("the loaded pencil's largest eigenvalue".into()));
        }
        let best = [fc[j], fd[j], fa[j], fb[j]].into_iter().fold(f64::INFINITY, f64::min);
        out[j] = Some(best.max(0.0));
    }
    Ok(out)
}

/// `f(t) = λ_max(eᵗÑ + e⁻ᵗK̃)` at `t[j]` in the lanes `at`, warm-started above `above[j]`.
/// (A function, not a closure: a closure is compiled out of line, without the instruction
/// set's features, and its intrinsics become calls.)
#[inline(always)]
fn pencil_max<S: Simd>(
    s: S,
    nt: &Lower<S>,
    kt: &Lower<S>,
    t: &[f64; MAX_LANES],
    above: &[f64; MAX_LANES],
    at: [bool; MAX_LANES],
) -> [Option<f64>; MAX_LANES] {
    let tau = F::load(s, &t.map(f64::exp));
    let inv_tau = F::splat(s, 1.0) / tau;
    let mut x: Lower<S> = [[F::splat(s, 0.0); 6]; 6];
    for r in 0..6 {
        for c in 0..=r {
            x[r][c] = nt[r][c] * tau + kt[r][c] * inv_tau;
        }
    }
    let start = F::load(s, &above.map(|v| v + 1e-3 * v.abs()));
    max_eigenvalues(s, &x, start, at)
}

/// The values `got` of the lanes `at` into `into`; a lane without one is `failed`.
#[inline(always)]
fn value(
    got: [Option<f64>; MAX_LANES],
    at: [bool; MAX_LANES],
    into: &mut [f64; MAX_LANES],
    failed: &mut [bool; MAX_LANES],
) {
    for j in 0..MAX_LANES {
        if at[j] {
            match got[j] {
                Some(v) => into[j] = v,
                None => failed[j] = true,
            }
        }
    }
}

/// `Σ` of two lower triangles (loops, not closures: see [`pencil_max`]).
#[inline(always)]
pub(crate) fn add<S: Simd>(a: &Lower<S>, b: &Lower<S>) -> Lower<S> {
    let mut out = *a;
    for r in 0..6 {
        for c in 0..=r {
            out[r][c] = a[r][c] + b[r][c];
        }
    }
    out
}

/// A 6×6 matrix per lane (lower triangles) from one per lane.
#[inline(always)]
pub(crate) fn lanes_of<S: Simd>(s: S, m: &[Mat6; MAX_LANES]) -> Lower<S> {
    let mut out: Lower<S> = [[F::splat(s, 0.0); 6]; 6];
    for r in 0..6 {
        for c in 0..=r {
            let mut x = [0.0; MAX_LANES];
            for (j, m) in m.iter().enumerate() {
                x[j] = m[(r, c)];
            }
            out[r][c] = F::load(s, &x);
        }
    }
    out
}
