//! The per-pose kernel of the sweep for the default columns: no allocation, no full
//! eigen-decomposition.
//!
//! What it exploits:
//! - In the `com` frame (origin at the centre of mass, principal axes) `N = diag(d)` and
//!   the platform joints are constants; only the base joints move (the paper's §8 remark).
//! - `K s = μ² N s` becomes the symmetric `A = D^{-1/2} K D^{-1/2}`, no Cholesky.
//! - The default columns need only `μ_min`, `μ_max` and the least eigenvalue of
//!   `ξ²K − 4N`: extreme eigenvalues ([`crate::kernel_extremes_warm`]) instead of full
//!   solves. With proportional damping the decay rate of a mode rises with μ until
//!   `ξμ = 2`, then falls, so the slowest decay is at `μ_min` or `μ_max`; the least damping
//!   ratio `ξμ/2` is at `μ_min`.

use crate::error::{Error, Result};
use crate::extreme::kernel_extremes_warm;
use crate::frame::FrameChoice;
use crate::linalg::sym_eigen;
use crate::math::{Mat6, Vec3};
use crate::modes::proportional_pair;
use crate::platform::{Payload, Platform};
use crate::pose::Pose;

/// `singular` is flagged when `μ_max/μ_min` exceeds this (see [`crate::SINGULAR_CONDITION`]).
const SINGULAR_RATIO_SQ: f64 = crate::analysis::SINGULAR_CONDITION * crate::analysis::SINGULAR_CONDITION;

/// The default-column values of one reachable pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultValues {
    /// `μ_min²`, `μ_max²`, (rad/s)².
    pub mu_squared_min: f64,
    /// `μ_max²`.
    pub mu_squared_max: f64,
    /// `μ_max/μ_min` above [`crate::SINGULAR_CONDITION`].
    pub singular: bool,
    /// Least modal damping ratio `ξμ_min/2`.
    pub zeta_min: f64,
    /// Slowest decay rate, 1/s.
    pub decay_min_per_s: f64,
    /// Least eigenvalue of `ξ²K − 4N` in the evaluator's frame.
    pub min_eig: f64,
    /// `ξ²μ_min² − 4`.
    pub margin: f64,
    /// `2/μ_min`, `None` when singular.
    pub xi_req_s: Option<f64>,
}

/// The raw extremes `[λ_min(A), λ_max(A), λ_min(M)]` of the last poses of a warm-start
/// chain (consecutive poses along a grid line): where the next pose's iterations start.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Chain {
    /// The last three poses' values, newest first.
    last: [Option<[f64; 3]>; 3],
}

/// Warm-start margins, measured on the default platform's grids (iteration counts and
/// rejected starts): with three values the start is the quadratic extrapolation moved out
/// by `QUADRATIC` times the second difference, with two the linear one moved out by
/// `LINEAR` times the last step, with one the value moved out by `FIRST` relative; always
/// at least `FLOOR` relative.
const QUADRATIC: f64 = 0.3;
const LINEAR: f64 = 1.5;
const FIRST: f64 = 1e-2;
const FLOOR: f64 = 1e-9;

impl Chain {
    /// Warm starts for [`kernel_extremes_warm`] (NaN, i.e. cold, on an empty chain).
    fn starts(&self) -> [f64; 3] {
        std::array::from_fn(|l| {
            let outwards = if l == 1 { 1.0 } else { -1.0 };
            let (guess, margin) = match self.last.map(|v| v.map(|v| v[l])) {
                [Some(v1), Some(v2), Some(v3)] => {
                    (3.0 * (v1 - v2) + v3, QUADRATIC * (v1 - 2.0 * v2 + v3).abs() + FLOOR * v1.abs())
                }
                [Some(v1), Some(v2), None] => (2.0 * v1 - v2, LINEAR * (v1 - v2).abs() + FLOOR * v1.abs()),
                [Some(v1), None, _] => (v1, FIRST * v1.abs()),
                _ => return f64::NAN,
            };
            guess + outwards * margin
        })
    }

    fn push(&mut self, v: [f64; 3]) {
        self.last = [Some(v), self.last[0], self.last[1]];
    }
}

/// Precomputed per platform and frame.
#[derive(Clone, Debug)]
pub(crate) struct Kernel {
    xi: f64,
    k: [f64; 6],
    /// Platform joints relative to the centre of mass, in principal axes.
    b_com: [Vec3; 6],
    base: [Vec3; 6],
    /// `N` in the com frame: `(I₁, I₂, I₃, m, m, m)`.
    d: [f64; 6],
    inv_sqrt_d: [f64; 6],
    frame: FrameChoice,
    payload: Payload,
}

impl Kernel {
    /// `None` unless the damping is proportional (the closed form needs `D = ξK`).
    pub(crate) fn new(p: &Platform, frame: FrameChoice) -> Option<Self> {
        let xi = p.legs.proportional_xi()?;
        let pa = p.payload.principal_axes();
        let cp = p.payload.com;
        let b_com = p.platform_joints.map(|b| pa.inverse() * (b - cp));
        let im = p.payload.principal_moments();
        let m = p.payload.mass;
        let d = [im[0], im[1], im[2], m, m, m];
        Some(Kernel {
            xi,
            k: p.legs.stiffness,
            b_com,
            base: p.base_joints,
            d,
            inv_sqrt_d: d.map(|x| 1.0 / x.sqrt()),
            frame,
            payload: p.payload.clone(),
        })
    }

    /// Default values at a reachable pose; `legs_ok` must have been checked by the caller.
    pub(crate) fn evaluate(&self, pose: &Pose) -> Result<DefaultValues> {
        self.evaluate_chained(pose, &mut Chain::default())
    }

    /// [`Kernel::evaluate`] warm-started from the poses in `chain`, to which this pose is
    /// then appended (on an error the chain is emptied).
    pub(crate) fn evaluate_chained(&self, pose: &Pose, chain: &mut Chain) -> Result<DefaultValues> {
        let mut next = std::mem::take(chain);
        let starts = next.starts();
        let f = self.payload.com_frame(pose);
        let qt = f.rotation.inverse();
        // K in the com frame, lower triangle, from wrenches (b' × u; u), b' = b − c
        let mut k = Mat6::zeros();
        for i in 0..6 {
            let a = qt * (self.base[i] - f.origin);
            let b = self.b_com[i];
            let dv = b - a;
            let u = dv / dv.norm();
            let mo = b.cross(&u);
            let w = [mo.x, mo.y, mo.z, u.x, u.y, u.z];
            let ki = self.k[i];
            for r in 0..6 {
                let kw = ki * w[r];
                for c in 0..=r {
                    k[(r, c)] += kw * w[c];
                }
            }
        }
        let mut a = Mat6::zeros();
        for r in 0..6 {
            for c in 0..=r {
                a[(r, c)] = k[(r, c)] * self.inv_sqrt_d[r] * self.inv_sqrt_d[c];
            }
        }
        let xi = self.xi;
        let mut m = k * (xi * xi);
        for i in 0..6 {
            m[(i, i)] -= 4.0 * self.d[i];
        }
        if self.frame != FrameChoice::Com {
            // s_com = Y s_F with Y = X_com⁻¹ X_F; M_F = Yᵀ M_com Y
            let target = self.frame.resolve(pose, &self.payload);
            let y = f.twist_to_base().try_inverse().ok_or_else(|| Error::Numerical("com frame transform".into()))?
                * target.twist_to_base();
            m = y.transpose() * full(&m) * y;
        }
        let (lo, hi, min_eig) = if let Some(v) = kernel_extremes_warm(&a, &m, starts) {
            v
        } else {
            let (va, _) = sym_eigen(&full(&a), "D^-1/2 K D^-1/2")?;
            let (vm, _) = sym_eigen(&full(&m), "ξ²K − 4N")?;
            (va[0], va[5], vm[0])
        };
        next.push([lo, hi, min_eig]);
        *chain = next;
        let (mu2_min, mu2_max) = (lo.max(0.0), hi.max(0.0));
        let singular = mu2_min * SINGULAR_RATIO_SQ <= mu2_max;
        let (mu_min, mu_max) = (mu2_min.sqrt(), mu2_max.sqrt());
        let decay = |mu: f64| -proportional_pair(mu, xi).0.re;
        Ok(DefaultValues {
            mu_squared_min: mu2_min,
            mu_squared_max: mu2_max,
            singular,
            zeta_min: xi * mu_min / 2.0,
            decay_min_per_s: decay(mu_min).min(decay(mu_max)).max(0.0),
            min_eig,
            margin: xi * xi * mu2_min - 4.0,
            xi_req_s: crate::overdamping::xi_required(mu_min, singular),
        })
    }
}

/// The full symmetric matrix from its lower triangle.
fn full(m: &Mat6) -> Mat6 {
    Mat6::from_fn(|r, c| m[(r.max(c), r.min(c))])
}
