//! Over-damping (paper §7): no eigen-solution oscillates.
//!
//! Proportional case `D = ξK`: over-damped iff `ξ²K − 4N ≻ 0` iff `ξ μ_min > 2`.
//! General case: Duffin's condition `(zᵀDz)² > 4(zᵀNz)(zᵀKz)` for all `z ≠ 0`, certified by
//! all 12 eigenvalues real and `Q(σ) = σ²N + σD + K ≺ 0` at a σ between the 6th and 7th.

use crate::analysis::linalg::sym_min_eig;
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
