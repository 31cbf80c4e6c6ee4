//! Over-damping (paper §7): no eigen-solution oscillates.
//!
//! Proportional case `D = ξK`: over-damped iff `ξ²K − 4N ≻ 0` iff `ξ μ_min > 2`.
//! General case: Duffin's condition `(zᵀDz)² > 4(zᵀNz)(zᵀKz)` for all `z ≠ 0`, certified by
//! all 12 eigenvalues real and `Q(σ) = σ²N + σD + K ≺ 0` at a σ between the 6th and 7th.

use crate::analysis::linalg::{sym_max_eig, sym_min_eig};
use crate::analysis::modes::{DampedModes, HarmonicModes};
use crate::error::Result;
use crate::math::{Mat6, symmetrize};

/// The over-damping verdict at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Overdamping {
    /// Least eigenvalue of `ξ²K − 4N` in the chosen frame (proportional case only). Its
    /// sign is frame-invariant (Sylvester), its size is not, and its units are mixed (the
    /// blocks of `K` and `N` have different units: kg m², kg m, kg).
    pub min_eig: Option<f64>,
    /// `ξ²μ_min² − 4`: dimensionless, frame-invariant, `> 0` iff over-damped (proportional
    /// case only).
    pub margin: Option<f64>,
    /// No eigen-solution oscillates.
    pub overdamped: bool,
    /// `2/μ_min`, s: the smallest `ξ = δ/k` (equal for every leg) that makes this pose
    /// over-damped; `None` at a singular pose.
    pub xi_req_s: Option<f64>,
}

/// `ξ²K − 4N`.
pub fn overdamping_matrix(k: &Mat6, n: &Mat6, xi: f64) -> Mat6 {
    symmetrize(&(k * (xi * xi) - n * 4.0))
}

/// The proportional verdict; `k`, `n` in the frame `min_eig` is wanted in.
pub fn overdamping_proportional(
    k: &Mat6,
    n: &Mat6,
    modes: &HarmonicModes,
    xi: f64,
    singular: bool,
) -> Result<Overdamping> {
    let mu = modes.mu_min();
    let margin = xi * xi * mu * mu - 4.0;
    let min_eig = sym_min_eig(&overdamping_matrix(k, n, xi), "ξ²K − 4N")?;
    Ok(Overdamping {
        min_eig: Some(min_eig),
        margin: Some(margin),
        overdamped: margin > 0.0,
        xi_req_s: xi_req(mu, singular),
    })
}

/// `2/μ_min`, `None` at a singular pose.
pub fn xi_req(mu_min: f64, singular: bool) -> Option<f64> {
    (!singular && mu_min > 0.0).then(|| 2.0 / mu_min)
}

/// Duffin's certificate for any damping: all 12 eigenvalues real, a gap between the 6th
/// and 7th (sorted ascending), and `−Q(σ)` positive definite (Cholesky) at their midpoint.
pub fn duffin_certificate(k: &Mat6, d: &Mat6, n: &Mat6, damped: &DampedModes) -> bool {
    if !damped.eigenvalues.iter().all(|l| l.im == 0.0) {
        return false;
    }
    let (l6, l7) = (damped.eigenvalues[5].re, damped.eigenvalues[6].re);
    if l6 >= l7 {
        return false;
    }
    let s = 0.5 * (l6 + l7);
    let q = symmetrize(&(n * (s * s) + d * s + k));
    (-q).cholesky().is_some()
}

/// The general (non-proportional) verdict: `min_eig` and `margin` are `None`.
pub fn overdamping_general(
    k: &Mat6,
    d: &Mat6,
    n: &Mat6,
    modes: &HarmonicModes,
    damped: &DampedModes,
    singular: bool,
) -> Overdamping {
    Overdamping {
        min_eig: None,
        margin: None,
        overdamped: duffin_certificate(k, d, n, damped),
        xi_req_s: xi_req(modes.mu_min(), singular),
    }
}

/// The paper's leg-wise form, for each principal screw `sᵢ` of `ξ²K − 4N`:
/// `(ξ² Σⱼ kⱼ (wⱼᵀsᵢ)², 4 sᵢᵀNsᵢ)`; with equal legs the condition
/// `Σⱼ (wⱼᵀsᵢ)² > (4k/δ²) sᵢᵀNsᵢ` is `lhs > rhs`. `w` holds the leg wrenches (columns) in
/// the frame of `n` and of the screws.
pub fn leg_wise_terms(w: &Mat6, stiffness: &[f64; 6], n: &Mat6, xi: f64, principal_screws: &Mat6) -> [(f64, f64); 6] {
    std::array::from_fn(|i| {
        let s = principal_screws.column(i);
        let lhs: f64 = (0..6).map(|j| stiffness[j] * w.column(j).dot(&s).powi(2)).sum::<f64>() * xi * xi;
        let rhs = 4.0 * (s.transpose() * n * s)[0];
        (lhs, rhs)
    })
}

/// The damping design of a pose: the least common factor `s` on the legs' damping `D_legs`
/// (the joints' `D_joints` unchanged) for which `N z̈ + (s D_legs + D_joints) ż + K z = 0` is
/// over-damped; `None` when `D_legs` is not positive definite (a singular pose, or a leg
/// without damping: no factor then suffices). `0` when the joints' friction alone over-damps.
///
/// Duffin: over-damped iff `Q(σ) = σ²N + σD + K ≺ 0` for some `σ < 0`. With `τ = −σ` that is
/// `s D_legs ≻ τN + K/τ − D_joints`, so
/// `s_req = min over τ > 0 of f(τ) = λ_max(τN + K/τ − D_joints, D_legs)` (the generalised
/// eigenvalue). `τN + K/τ` is matrix-convex in τ and `λ_max(·, D_legs)` is convex and
/// monotone, so `f` is convex; every `zᵀ(τN + K/τ)z / zᵀD_legs z` falls while
/// `τ² < zᵀKz / zᵀNz` and rises after, so `f` falls below `μ_min` and rises above `μ_max`,
/// and its minimum is found by golden-section search on `[μ_min, μ_max]` (in `ln τ`). With
/// proportional damping `D = ξK` it is `2/(ξ μ_min)`: `ξ_req/ξ`.
pub fn damping_scale_req(
    k: &Mat6,
    d_legs: &Mat6,
    d_joints: &Mat6,
    n: &Mat6,
    modes: &HarmonicModes,
) -> Result<Option<f64>> {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let Some(chol) = symmetrize(d_legs).cholesky() else { return Ok(None) };
    let Some(l_inv) = chol.l().try_inverse() else { return Ok(None) };
    let f = |ln_tau: f64| -> Result<f64> {
        let tau = ln_tau.exp();
        let x = n * tau + k / tau - d_joints;
        sym_max_eig(&(l_inv * x * l_inv.transpose()), "the damping design's pencil")
    };
    let (mu_min, mu_max) = (modes.mu_min(), modes.mu_max());
    if mu_min.is_nan() || mu_min <= 0.0 {
        return Ok(None);
    }
    let (mut a, mut b) = (mu_min.ln(), mu_max.ln());
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    // down to 1e-7 in ln τ: f is flat at its minimum, so its value is then exact to round-off
    while b - a > 1e-7 {
        if fc <= fd {
            (b, d, fd) = (d, c, fc);
            c = b - INV_PHI * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + INV_PHI * (b - a);
            fd = f(d)?;
        }
    }
    let best = [fc, fd, f(a)?, f(b)?].into_iter().fold(f64::INFINITY, f64::min);
    Ok(Some(best.max(0.0)))
}
