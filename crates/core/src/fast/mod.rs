//! The fast path: the sweep's per-pose kernel for the default columns with proportional
//! damping — no allocation, no full eigen-decomposition, several poses per SIMD lane. It is
//! private to the crate (the evaluator chooses it); tests and benches reach its parts
//! through the `internals` feature. The reference model it is checked against is
//! [`crate::analysis`].
//!
//! - `mod.rs` (this file): the kernel proper, matrices to the default values.
//! - `driver`: lanes of poses, warm-start chains, rows out.
//! - `tridiagonal`: the 6×6 matrices per lane, reduced to tridiagonal form.
//! - `extreme`: their extreme eigenvalues (Laguerre from outside the spectrum), in lanes.
//! - `lanes`: the SIMD lane types over `pulp`.
//!
//! What it exploits:
//! - In the `com` frame (origin at the centre of mass, principal axes) `N = diag(d)` and
//!   the platform joints are constants; only the base joints move (the paper's §8 remark).
//! - `K s = μ² N s` becomes the symmetric `A = D^{-1/2} K D^{-1/2}`, no Cholesky.
//! - The default columns need only `μ_min`, `μ_max` and the least eigenvalue of
//!   `ξ²K − 4N`: extreme eigenvalues (`extreme::kernel_extremes_warm`) instead of full
//!   solves. With proportional damping the decay rate of a mode rises with μ until
//!   `ξμ = 2`, then falls, so the slowest decay is at `μ_min` or `μ_max`; the least damping
//!   ratio `ξμ/2` is at `μ_min`.
//! - One pose per SIMD lane (`lanes`): the code is generic over `pulp::Simd`, run
//!   with AVX2 on four poses at once when the CPU has it, with the same bits per pose as
//!   the scalar instance.

#![allow(
    clippy::inline_always,
    reason = "generic SIMD code must inline into the body `pulp` compiles for the instruction set (lanes.rs)"
)]

pub(crate) mod driver;
// without `internals`, what only the tests, benches and that feature use is unreachable
#[cfg_attr(not(feature = "internals"), allow(unreachable_pub, dead_code))]
pub(crate) mod extreme;
pub(crate) mod lanes;
pub(crate) mod tridiagonal;

use pulp::{Scalar, Simd};

use crate::analysis::linalg::sym_eigen;
use crate::analysis::modes::proportional_pair;
use crate::error::{Error, Result};
use crate::frame::FrameChoice;
use crate::math::{Mat6, Vec3};
use crate::platform::{Payload, Platform};
use crate::pose::Pose;
use extreme::kernel_lanes;
pub(crate) use lanes::Isa;
use lanes::{F, M, MAX_LANES};
use tridiagonal::{Lower, lane_matrix};

/// The default-column values of one reachable pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct DefaultValues {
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
    /// Warm starts for `extreme::kernel_extremes_warm` (NaN, i.e. cold, on an empty chain).
    pub(crate) fn starts(&self) -> [f64; 3] {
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

    pub(crate) fn push(&mut self, v: [f64; 3]) {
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
    /// `N` in the com frame: `(I₁, I₂, I₃, m, m, m)`.
    d: [f64; 6],
    /// `1/√(dᵣd꜀)`: `A = D^{-1/2} K D^{-1/2}` entry by entry.
    inv_sqrt_dd: [[f64; 6]; 6],
    frame: FrameChoice,
    payload: Payload,
    /// The instruction set the sweep runs on (AVX2 when the CPU has it, else scalar).
    pub(crate) arch: Isa,
}

/// Poses located, one per lane: the rotation `R` of each pose, and its legs
/// `lᵢ = p + R bᵢᴾ − aᵢ` (base frame: from the base joint `aᵢ` to the platform joint) and
/// their lengths.
#[derive(Clone, Copy)]
pub(crate) struct Located<S: Simd> {
    pub(crate) rotation: [[F<S>; 3]; 3],
    pub(crate) legs: [[F<S>; 3]; 6],
    pub(crate) lengths: [F<S>; 6],
}

impl Kernel {
    /// `None` unless the damping is proportional (the closed form needs `D = ξK`).
    pub(crate) fn new(p: &Platform, frame: FrameChoice) -> Option<Self> {
        let xi = p.proportional_xi()?;
        let k = *p.legs.stiffness()?;
        if !p.is_ideal() {
            return None;
        }
        let pa = p.payload.principal_axes();
        let cp = p.payload.com();
        let b_com = p.platform_joints.map(|b| pa.inverse() * (b - cp));
        let im = p.payload.principal_moments();
        let m = p.payload.mass();
        let d = [im[0], im[1], im[2], m, m, m];
        let inv_sqrt_d = d.map(|x| 1.0 / x.sqrt());
        Some(Kernel {
            xi,
            k,
            b_com,
            d,
            inv_sqrt_dd: inv_sqrt_d.map(|r| inv_sqrt_d.map(|c| r * c)),
            frame,
            payload: p.payload.clone(),
            arch: Isa::detect(),
        })
    }

    /// Default values at a reachable pose located in lane 0 (cold: no warm start).
    pub(crate) fn evaluate(&self, located: &Located<Scalar>, pose: &Pose) -> Result<DefaultValues> {
        let mut out = [(DefaultValues::default(), [0.0; 3]); MAX_LANES];
        let live = std::array::from_fn(|j| j == 0);
        self.evaluate_lanes(Scalar::new(), located, &[*pose; MAX_LANES], live, &[[f64::NAN; 3]; MAX_LANES], &mut out)?;
        Ok(out[0].0)
    }

    /// For another frame than com: the twist transform `Y` to the com frame,
    /// `s_com = Y s_F`, so that `M_F = Yᵀ M_com Y`.
    fn to_com(&self, pose: &Pose) -> Result<Option<Mat6>> {
        if self.frame == FrameChoice::Com {
            return Ok(None);
        }
        let f = self.payload.com_frame(pose);
        let target = self.frame.resolve(pose, &self.payload);
        let inv = f.twist_to_base().try_inverse().ok_or_else(|| Error::Numerical("com frame transform".into()))?;
        Ok(Some(inv * target.twist_to_base()))
    }

    /// The default values of the `live` lanes of `located` (reachable poses; the other
    /// lanes are computed and discarded) into `out`: the iterations of lane `j`
    /// warm-started from `starts[j]` (NaN: cold, see [`Chain`]); with each, the raw
    /// extremes `[λ_min(A), λ_max(A), λ_min(M)]` for the chain. `poses` are needed for
    /// another frame than com only. Every lane's values are the same bits whatever `S` and
    /// the other lanes are.
    #[inline(always)]
    pub(crate) fn evaluate_lanes<S: Simd>(
        &self,
        s: S,
        located: &Located<S>,
        poses: &[Pose; MAX_LANES],
        live: [bool; MAX_LANES],
        starts: &[[f64; 3]; MAX_LANES],
        out: &mut [(DefaultValues, [f64; 3]); MAX_LANES],
    ) -> Result<()> {
        let mut ys = [None; MAX_LANES];
        let mut st = [[f64::NAN; MAX_LANES]; 3];
        for j in 0..F::<S>::LANES {
            if live[j] {
                ys[j] = self.to_com(&poses[j])?;
                for l in 0..3 {
                    st[l][j] = starts[j][l];
                }
            }
        }
        let zero = F::splat(s, 0.0);
        // the com frame's axes F = R·P (P: the principal axes)
        let rot = &located.rotation;
        let pa = *self.payload.principal_axes().matrix();
        let mut axes = [[zero; 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                axes[r][c] = rot[r][0] * pa[(0, c)] + rot[r][1] * pa[(1, c)] + rot[r][2] * pa[(2, c)];
            }
        }
        // K in the com frame, lower triangle, from wrenches (b' × u; u): b' = Pᵀ(b − c) the
        // platform joint from the centre of mass, u = Fᵀ l/|l| the leg's unit vector
        let mut k: Lower<S> = [[zero; 6]; 6];
        for (i, l) in located.legs.iter().enumerate() {
            let b = self.b_com[i];
            let inv = F::splat(s, 1.0) / located.lengths[i];
            let mut u = [zero; 3];
            for c in 0..3 {
                u[c] = (axes[0][c] * l[0] + axes[1][c] * l[1] + axes[2][c] * l[2]) * inv;
            }
            let w = [u[2] * b.y - u[1] * b.z, u[0] * b.z - u[2] * b.x, u[1] * b.x - u[0] * b.y, u[0], u[1], u[2]];
            for r in 0..6 {
                let kw = w[r] * self.k[i];
                for c in 0..=r {
                    k[r][c] = k[r][c] + kw * w[c];
                }
            }
        }
        let mut a: Lower<S> = [[zero; 6]; 6];
        let mut m: Lower<S> = [[zero; 6]; 6];
        let xi2 = self.xi * self.xi;
        for r in 0..6 {
            for c in 0..=r {
                a[r][c] = k[r][c] * self.inv_sqrt_dd[r][c];
                m[r][c] = k[r][c] * xi2;
            }
            m[r][r] = m[r][r] - 4.0 * self.d[r];
        }
        if self.frame != FrameChoice::Com {
            m = transform_lanes(s, &m, &ys);
        }
        let lanes = kernel_lanes(s, a, m, st.map(|x| F::load(s, &x)), M::from_lanes(s, live));
        let found = lanes.extremes(live);
        for j in (0..F::<S>::LANES).filter(|&j| live[j]) {
            let (lo, hi, min_eig) = match found[j] {
                Some(v) => v,
                None => full_extremes(&lane_matrix(&a, j), &lane_matrix(&m, j))?,
            };
            out[j] = (self.values(lo, hi, min_eig), [lo, hi, min_eig]);
        }
        Ok(())
    }

    /// The default values from the extremes.
    fn values(&self, lo: f64, hi: f64, min_eig: f64) -> DefaultValues {
        let xi = self.xi;
        let (mu2_min, mu2_max) = (lo.max(0.0), hi.max(0.0));
        let singular = crate::analysis::is_singular(mu2_min, mu2_max);
        let (mu_min, mu_max) = (mu2_min.sqrt(), mu2_max.sqrt());
        let decay = |mu: f64| -proportional_pair(mu, xi).0.re;
        DefaultValues {
            mu_squared_min: mu2_min,
            mu_squared_max: mu2_max,
            singular,
            zeta_min: xi * mu_min / 2.0,
            decay_min_per_s: decay(mu_min).min(decay(mu_max)).max(0.0),
            min_eig,
            margin: xi * xi * mu2_min - 4.0,
            xi_req_s: crate::analysis::overdamping::xi_req(mu_min, singular),
        }
    }
}

/// `Yⱼᵀ Mⱼ Yⱼ` in every lane `j` with a `Y` (scalar: another frame than com is rare).
fn transform_lanes<S: Simd>(s: S, m: &Lower<S>, ys: &[Option<Mat6>; MAX_LANES]) -> Lower<S> {
    let mut rows: [[[f64; MAX_LANES]; 6]; 6] = m.map(|r| r.map(F::store));
    for (j, y) in ys.iter().enumerate() {
        if let Some(y) = y {
            let t = y.transpose() * lane_matrix(m, j) * y;
            for r in 0..6 {
                for c in 0..=r {
                    rows[r][c][j] = t[(r, c)];
                }
            }
        }
    }
    rows.map(|r| r.map(|x| F::load(s, &x)))
}

/// The extremes from full solves: where the fast iteration did not settle (never observed).
fn full_extremes(a: &Mat6, m: &Mat6) -> Result<(f64, f64, f64)> {
    let (va, _) = sym_eigen(a, "D^-1/2 K D^-1/2")?;
    let (vm, _) = sym_eigen(m, "ξ²K − 4N")?;
    Ok((va[0], va[5], vm[0]))
}
