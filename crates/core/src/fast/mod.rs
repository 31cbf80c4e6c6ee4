//! The fast path: the sweep's per-pose kernel for the default columns — no allocation, no
//! general dense library call, several poses per SIMD lane. It is private to the crate
//! (the evaluator chooses it); tests and benches reach its parts through the `internals`
//! feature. The reference model it is checked against is [`crate::analysis`].
//!
//! - `mod.rs` (this file): the kernel proper, matrices to the default values.
//! - `driver`: lanes of poses, warm-start chains, rows out.
//! - `tridiagonal`: the 6×6 matrices per lane, reduced to tridiagonal form.
//! - `extreme`: their extreme eigenvalues (Laguerre from outside the spectrum), in lanes.
//! - `general`: the 12 damped eigenvalues of non-proportional damping (Hessenberg QR), in
//!   lanes.
//! - `loaded`: a non-zero load's statics per lane and its damping requirement in lanes.
//! - `lanes`: the SIMD lane types over `pulp`.
//! - `modes`: all six modes (the `modes` column group), when asked for.
//!
//! What it serves: every platform. With proportional damping `D = ξK` at every pose
//! ([`Platform::proportional_xi`]: the paper's ideal legs, massive legs (`[legs.mass]`), a
//! cylinder's `k(L)` (`[legs.actuator]`) with `legs.xi`, joints with `c_θ = ξk_θ`) the
//! closed form from the undamped frequencies; otherwise (unequal dampers, a constant `δ`
//! with `k(L)`, joint friction) the general path: `K`, `D` and `N` per lane, `Ã` and `D̃`
//! by the same congruence, the 12 eigenvalues by [`general`], Duffin's certificate on the
//! lane's matrices. A non-zero load takes the general path too (its geometric stiffness adds
//! to `K` and not to `D`): the statics per lane, `K = K_elastic + K_g`, stability from
//! `λ_min(A)`, and the damping requirement's search in lanes ([`loaded`]).
//!
//! What it exploits:
//! - In the `com` frame (origin at the centre of mass, principal axes) the payload's `N` is
//!   `diag(d)` and the platform joints are constants; only the base joints move (the paper's
//!   §8 remark).
//! - Massless legs: `K s = μ² N s` becomes the symmetric `A = D^{-1/2} K D^{-1/2}`, no
//!   Cholesky. Massive legs add `βᵢ(L)·Pᵢ + (αᵢ − βᵢ) wᵢwᵢᵀ` to `N` ([`Bodies`]), `Pᵢ` the
//!   constant unit point mass at the platform joint and `wᵢ` the leg's unit wrench (`K`'s):
//!   then `A = L⁻¹ K L⁻ᵀ` from the Cholesky factor `N = LLᵀ`, per lane ([`congruence`]).
//! - `k(L)` of a cylinder per lane from the lane's leg lengths ([`Fluid`]); `δ` is never
//!   needed, only `ξ`.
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
pub(crate) mod general;
pub(crate) mod lanes;
pub(crate) mod loaded;
pub(crate) mod modes;
pub(crate) mod tridiagonal;

use pulp::{Scalar, Simd};

use crate::analysis::linalg::sym_eigen;
use crate::analysis::modes::{damped_from_eigenvalues, damped_general, proportional_pair};
use crate::analysis::overdamping::duffin_certificate;
use crate::error::{Error, Result};
use crate::frame::FrameChoice;
use crate::math::{Mat6, Vec3};
use crate::platform::{Actuator, LegDamping, LegMass, LegStiffness, Payload, Platform};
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
    /// Least eigenvalue of `ξ²K − 4N` in the evaluator's frame (proportional damping).
    pub min_eig: Option<f64>,
    /// `ξ²μ_min² − 4` (proportional damping).
    pub margin: Option<f64>,
    /// No eigen-solution oscillates.
    pub overdamped: bool,
    /// `2/μ_min`, `None` when singular.
    pub xi_req_s: Option<f64>,
    /// All six modes, when the kernel was asked for them ([`Kernel::with_modes`]).
    pub modes: Option<modes::Modes>,
    /// With a non-zero load: `K ≻ 0` (`None` without one).
    pub stable: Option<bool>,
    /// With a non-zero load: each leg's axial force, compression positive (`None` without
    /// one, or where the legs cannot hold it).
    pub leg_forces: Option<[f64; 6]>,
    /// A leg force beyond its actuator's limit: the pose is not reachable.
    pub overloaded: bool,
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
    /// Proportional (`D = ξK`, the closed form) or general (constant `δᵢ`, [`general`]).
    damping: Damping,
    /// The legs' axial stiffness: constant, or `k(L)` per lane.
    k: LegK,
    /// The legs' bodies (`None`: massless legs, `N = diag(d)` in the com frame).
    bodies: Option<Bodies>,
    /// The joints' stiffness and friction (`None`: free joints).
    joints: Option<JointTerms>,
    /// Platform joints relative to the centre of mass, in principal axes.
    b_com: [Vec3; 6],
    /// The payload's `N` in the com frame: `(I₁, I₂, I₃, m, m, m)`.
    d: [f64; 6],
    /// `1/√(dᵣd꜀)`: `A = D^{-1/2} K D^{-1/2}` entry by entry (massless legs).
    inv_sqrt_dd: [[f64; 6]; 6],
    frame: FrameChoice,
    payload: Payload,
    /// The instruction set the sweep runs on (AVX2 when the CPU has it, else scalar).
    pub(crate) arch: Isa,
    /// Also compute all six modes ([`DefaultValues::modes`]).
    modes: bool,
    /// A non-zero load ([`loaded`]).
    load: Option<loaded::LoadTerms>,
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
    /// Proportional damping (`D = ξK`, joints included) takes the closed form, any other
    /// the general path ([`general`]); so does a non-zero load ([`loaded`]: `K` gains the
    /// geometric stiffness, `D` does not). A zero load is the unloaded model, whose `load`
    /// columns the evaluator fills.
    pub(crate) fn new(p: &Platform, frame: FrameChoice) -> Option<Self> {
        let damping = match (p.proportional_xi(), p.legs.damping_model()) {
            (Some(xi), _) => Damping::Proportional(xi),
            (None, LegDamping::Viscous(delta)) => Damping::General(LegDelta::Constant(*delta)),
            (None, LegDamping::Xi(xi)) => Damping::General(LegDelta::Xi(*xi)),
        };
        let k = match p.legs.stiffness_model() {
            LegStiffness::Constant(k) => LegK::Constant(*k),
            // `Legs` with an actuator always have both ends of the stroke
            LegStiffness::Actuator(a) => LegK::Fluid(Fluid::new(a, p.legs.length_min?, p.legs.length_max?)),
        };
        let pa = p.payload.principal_axes();
        let cp = p.payload.com();
        let b_com = p.platform_joints.map(|b| pa.inverse() * (b - cp));
        let im = p.payload.principal_moments();
        let m = p.payload.mass();
        let d = [im[0], im[1], im[2], m, m, m];
        let inv_sqrt_d = d.map(|x| 1.0 / x.sqrt());
        Some(Kernel {
            damping,
            k,
            bodies: p.legs.mass().filter(|m| !m.is_zero()).map(|m| Bodies::new(m, &b_com, p.legs.length_min)),
            joints: (!p.joints.is_free()).then(|| JointTerms::new(&p.joints, &b_com)),
            b_com,
            d,
            inv_sqrt_dd: inv_sqrt_d.map(|r| inv_sqrt_d.map(|c| r * c)),
            frame,
            payload: p.payload.clone(),
            arch: Isa::detect(),
            modes: false,
            load: p.active_load().map(|l| loaded::LoadTerms::new(p, l)),
        })
    }

    /// This kernel computing all six modes too (`modes`), or not. The modes' damping
    /// ratios `ξμᵢ/2` need proportional damping: the evaluator asks for them only then.
    pub(crate) fn with_modes(self, modes: bool) -> Self {
        debug_assert!(!modes || self.proportional_xi().is_some(), "modes on the general path");
        Kernel { modes, ..self }
    }

    /// `ξ` of proportional damping (`None`: the general path).
    pub(crate) fn proportional_xi(&self) -> Option<f64> {
        match self.damping {
            Damping::Proportional(xi) => Some(xi),
            Damping::General(_) => None,
        }
    }

    /// Whether the model is defined at a reachable pose whose legs have these lengths: the
    /// reference's error ([`Platform::base_model`]) where a leg's body has its centre
    /// beyond the leg. The driver checks every pose before it makes it a live lane.
    pub(crate) fn check(&self, lengths: &[f64; 6]) -> Result<()> {
        match &self.bodies {
            Some(b) if b.needs_check => b.mass.check_within(lengths),
            _ => Ok(()),
        }
    }

    /// Default values at a reachable pose located in lane 0 (cold: no warm start), where
    /// the model is defined ([`Kernel::check`]).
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

    /// The default values of the `live` lanes of `located` (reachable poses where the model
    /// is defined, [`Kernel::check`]; the other lanes are computed and discarded, whatever
    /// they hold: a `k(L)` out of the stroke, a zero-length leg) into `out`: the iterations
    /// of lane `j` warm-started from `starts[j]` (NaN: cold, see [`Chain`]); with each, the raw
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
        // platform joint from the centre of mass, u = Fᵀ l/|l| the leg's unit vector; with
        // massive legs, the legs' part of N from the same wrenches
        let ks = self.k.lanes(s, &located.lengths);
        let mut k: Lower<S> = [[zero; 6]; 6];
        let mut n: Lower<S> = [[zero; 6]; 6];
        let mut dl: Lower<S> = [[zero; 6]; 6];
        // the joints' Σβᵢ(1, bᵢ, bᵢbᵢᵀ) in K and in D
        let mut joint_moments: [Moments<S>; 2] = [[zero; 10]; 2];
        let mut moments: Moments<S> = [zero; 10];
        for (i, l) in located.legs.iter().enumerate() {
            let b = self.b_com[i];
            let inv = F::splat(s, 1.0) / located.lengths[i];
            let mut u = [zero; 3];
            for c in 0..3 {
                u[c] = (axes[0][c] * l[0] + axes[1][c] * l[1] + axes[2][c] * l[2]) * inv;
            }
            let w = [u[2] * b.y - u[1] * b.z, u[0] * b.z - u[2] * b.x, u[1] * b.x - u[0] * b.y, u[0], u[1], u[2]];
            for r in 0..6 {
                let kw = w[r] * ks[i];
                for c in 0..=r {
                    k[r][c] = k[r][c] + kw * w[c];
                }
            }
            if let Damping::General(delta) = &self.damping {
                let delta = match delta {
                    LegDelta::Constant(d) => F::splat(s, d[i]),
                    LegDelta::Xi(xi) => ks[i] * *xi,
                };
                for r in 0..6 {
                    let dw = w[r] * delta;
                    for c in 0..=r {
                        dl[r][c] = dl[r][c] + dw * w[c];
                    }
                }
            }
            if let Some(joints) = &self.joints {
                let general = matches!(self.damping, Damping::General(_));
                joints.add(s, i, joints.stiffness[i], inv, &u, &w, &mut k, &mut joint_moments[0]);
                if general {
                    joints.add(s, i, joints.damping[i], inv, &u, &w, &mut dl, &mut joint_moments[1]);
                }
            }
            if let Some(bodies) = &self.bodies {
                bodies.add_leg(s, i, inv, &w, &mut n, &mut moments);
            }
        }
        if self.joints.is_some() {
            add_point_masses(&joint_moments[0], &mut k);
            add_point_masses(&joint_moments[1], &mut dl);
        }
        // with a load: its statics per lane, and `K = K_elastic + K_g` (com frame)
        let k_elastic = k;
        let mut held = [None; MAX_LANES];
        if let Some(load) = &self.load {
            let mut kg = [Mat6::zeros(); MAX_LANES];
            for j in (0..F::<S>::LANES).filter(|&j| live[j]) {
                if let Some(st) = load.statics_com(&poses[j]) {
                    kg[j] = st.geometric_stiffness;
                    held[j] = Some(st.leg_forces);
                }
            }
            k = loaded::add(&k, &loaded::lanes_of(s, &kg));
        }
        let general = matches!(self.damping, Damping::General(_));
        let xi = match self.damping {
            Damping::Proportional(xi) => xi,
            Damping::General(_) => 0.0,
        };
        let xi2 = xi * xi;
        let mut a: Lower<S> = [[zero; 6]; 6];
        let mut m: Lower<S> = [[zero; 6]; 6];
        // the general path's D̃ = L⁻¹DL⁻ᵀ
        let mut dt: Lower<S> = [[zero; 6]; 6];
        if self.bodies.is_some() {
            add_point_masses(&moments, &mut n);
            for r in 0..6 {
                n[r][r] = n[r][r] + self.d[r];
            }
            let (l, inv) = cholesky(s, &n);
            a = congruence(s, &k, &l, &inv);
            if general {
                dt = congruence(s, &dl, &l, &inv);
            }
        } else {
            for r in 0..6 {
                for c in 0..=r {
                    a[r][c] = k[r][c] * self.inv_sqrt_dd[r][c];
                    dt[r][c] = dl[r][c] * self.inv_sqrt_dd[r][c];
                }
            }
        }
        if general {
            // only the extremes of A are wanted: M is A again (its value unused)
            m = a;
        } else if self.bodies.is_some() {
            for r in 0..6 {
                for c in 0..=r {
                    m[r][c] = k[r][c] * xi2 - n[r][c] * 4.0;
                }
            }
        } else {
            for r in 0..6 {
                for c in 0..=r {
                    m[r][c] = k[r][c] * xi2;
                }
                m[r][r] = m[r][r] - 4.0 * self.d[r];
            }
        }
        if !general && self.frame != FrameChoice::Com {
            m = transform_lanes(s, &m, &ys);
        }
        let lanes = kernel_lanes(s, a, m, st.map(|x| F::load(s, &x)), M::from_lanes(s, live));
        let found = lanes.extremes(live);
        let damped = if general { general::damped_eigenvalues(s, &a, &dt, live) } else { [None; MAX_LANES] };
        let mut extremes = [(0.0, 0.0, 0.0); MAX_LANES];
        for j in (0..F::<S>::LANES).filter(|&j| live[j]) {
            extremes[j] = match found[j] {
                Some(v) => v,
                None => full_extremes(&lane_matrix(&a, j), &lane_matrix(&m, j))?,
            };
        }
        if let Some(load) = &self.load {
            self.loaded_lanes(s, load, &extremes, &damped, held, [&k, &k_elastic, &n, &dl], live, out)?;
            return Ok(());
        }
        for j in (0..F::<S>::LANES).filter(|&j| live[j]) {
            let (lo, hi, min_eig) = extremes[j];
            out[j] = if general {
                let n = if self.bodies.is_some() { lane_matrix(&n, j) } else { Mat6::from_diagonal(&self.d.into()) };
                let (k, d) = (lane_matrix(&k, j), lane_matrix(&dl, j));
                (Self::general_values(lo, hi, damped[j], &k, &d, &n)?, [lo, hi, lo])
            } else {
                (Self::values(xi, lo, hi, min_eig), [lo, hi, min_eig])
            };
        }
        if self.modes {
            let mut found = [None; MAX_LANES];
            self.modes_lanes(s, &a, &k, &n, live, &mut found)?;
            for j in 0..MAX_LANES {
                out[j].0.modes = found[j];
            }
        }
        Ok(())
    }

    /// The default values of the loaded lanes (`live`): from the extremes of `A` (`K` the
    /// loaded stiffness), the damped eigenvalues, the statics `held` (`None` where the legs
    /// cannot hold the load), and the matrices `[K, K_elastic, N, D]` (com frame; `N` only
    /// with massive legs, else the payload's `diag(d)`); as the full analysis: unstable where
    /// `K` is not positive definite (or the load not held), then no frequencies, damping
    /// ratios, margin or `ξ_req`, and the decay rate `−max Re λ` negative.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn loaded_lanes<S: Simd>(
        &self,
        s: S,
        load: &loaded::LoadTerms,
        extremes: &[(f64, f64, f64); MAX_LANES],
        damped: &[Option<[crate::math::Complex; 12]>; MAX_LANES],
        held: [Option<[f64; 6]>; MAX_LANES],
        [k, k_elastic, n, dl]: [&Lower<S>; 4],
        live: [bool; MAX_LANES],
        out: &mut [(DefaultValues, [f64; 3]); MAX_LANES],
    ) -> Result<()> {
        let mut n = *n;
        if self.bodies.is_none() {
            for r in 0..6 {
                n[r][r] = F::splat(s, self.d[r]);
            }
        }
        let stable: [bool; MAX_LANES] = std::array::from_fn(|j| live[j] && held[j].is_some() && extremes[j].0 > 0.0);
        let mu2 = extremes.map(|(lo, hi, _)| (lo, hi));
        let req = loaded::scale_req_lanes(s, k, k_elastic, &n, mu2, stable)?;
        for j in (0..F::<S>::LANES).filter(|&j| live[j]) {
            let (lo, hi, _) = extremes[j];
            let (mu2_min, mu2_max) = (lo.max(0.0), hi.max(0.0));
            let (kj, dj, nj) = (lane_matrix(k, j), lane_matrix(dl, j), lane_matrix(&n, j));
            let modes = match damped[j] {
                Some(ev) => damped_from_eigenvalues(ev),
                None => damped_general(&kj, &dj, &nj)?.modes,
            };
            let max_re = modes.eigenvalues.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
            let st = stable[j];
            let xi_req_s = if st { req[j] } else { None };
            let margin = match (load.elastic_xi, xi_req_s) {
                (Some(xi), Some(r)) => Some(4.0 * ((xi / r).powi(2) - 1.0)),
                _ => None,
            };
            let overloaded = held[j].as_ref().is_some_and(|t| load.overloaded(t));
            out[j].0 = DefaultValues {
                mu_squared_min: mu2_min,
                mu_squared_max: mu2_max,
                singular: match held[j] {
                    None => true,
                    Some(_) => st && crate::analysis::is_singular(mu2_min, mu2_max),
                },
                zeta_min: modes.zeta_min(),
                decay_min_per_s: -max_re,
                min_eig: None,
                margin,
                overdamped: st && duffin_certificate(&kj, &dj, &nj, &modes),
                xi_req_s,
                modes: None,
                stable: Some(st),
                leg_forces: held[j],
                overloaded,
            };
            out[j].1 = [lo, hi, lo];
        }
        Ok(())
    }

    /// The default values of the general path from the extremes of `A` and the damped
    /// eigenvalues (`None`: the lane did not converge, solved by faer instead); `k`, `d`,
    /// `n` the matrices in the com frame, for Duffin's certificate (frame-invariant).
    fn general_values(
        lo: f64,
        hi: f64,
        eigenvalues: Option<[crate::math::Complex; 12]>,
        k: &Mat6,
        d: &Mat6,
        n: &Mat6,
    ) -> Result<DefaultValues> {
        let (mu2_min, mu2_max) = (lo.max(0.0), hi.max(0.0));
        let singular = crate::analysis::is_singular(mu2_min, mu2_max);
        let damped = match eigenvalues {
            Some(ev) => damped_from_eigenvalues(ev),
            None => damped_general(k, d, n)?.modes,
        };
        Ok(DefaultValues {
            mu_squared_min: mu2_min,
            mu_squared_max: mu2_max,
            singular,
            zeta_min: damped.zeta_min(),
            decay_min_per_s: damped.decay_min_per_s,
            min_eig: None,
            margin: None,
            overdamped: duffin_certificate(k, d, n, &damped),
            modes: None,
            xi_req_s: crate::analysis::overdamping::xi_req(mu2_min.sqrt(), singular),
            stable: None,
            leg_forces: None,
            overloaded: false,
        })
    }

    /// The default values from the extremes.
    fn values(xi: f64, lo: f64, hi: f64, min_eig: f64) -> DefaultValues {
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
            min_eig: Some(min_eig),
            margin: Some(xi * xi * mu2_min - 4.0),
            overdamped: xi * xi * mu2_min - 4.0 > 0.0,
            xi_req_s: crate::analysis::overdamping::xi_req(mu_min, singular),
            modes: None,
            stable: None,
            leg_forces: None,
            overloaded: false,
        }
    }
}

/// The damping the kernel serves.
#[derive(Clone, Copy, Debug)]
enum Damping {
    /// `D = ξK` at every pose: the closed form from the undamped frequencies.
    Proportional(f64),
    /// Not proportional (unequal `δᵢ/kᵢ`, `δ` constant with a varying `k(L)`, joint
    /// friction): the 12 eigenvalues ([`general`]).
    General(LegDelta),
}

/// The legs' dampers on the general path.
#[derive(Clone, Copy, Debug)]
enum LegDelta {
    /// A constant `δᵢ` per leg.
    Constant([f64; 6]),
    /// `δᵢ = ξkᵢ(L)` (with joints whose friction is not `ξ` times their stiffness).
    Xi(f64),
}

/// The joints' terms in the com frame ([`crate::Joints`]): leg `i` of unit vector `u` and
/// length `L` adds `k_b G_bᵀG_b + k_p G_pᵀG_p` to `K` (and the same with the friction
/// coefficients to `D`), `G_b = [u]×J_b/L` and `G_p = E − G_b`, `J_b = [−[b]×, I]` the
/// platform joint's velocity, `E = [I, 0]` the platform's angular velocity. With
/// `J_bᵀJ_b = Pᵢ` (the unit point mass at `b`, as [`Bodies`]) and `J_bᵀu = wᵢ` (the leg's
/// wrench):
///
/// - `G_bᵀG_b = (Pᵢ − wᵢwᵢᵀ)/L²`,
/// - `G_pᵀG_p = EᵀE − (C + Cᵀ) + G_bᵀG_b`, `C = EᵀG_b`, whose only block is the top row's
///   `[((u·b)I − buᵀ)/L, [u]×/L]`.
#[derive(Clone, Copy, Debug)]
struct JointTerms {
    /// `[k_b, k_p]` per leg, N m/rad.
    stiffness: [[f64; 2]; 6],
    /// `[c_b, c_p]` per leg, N m s/rad.
    damping: [[f64; 2]; 6],
    /// The platform joints `b'ᵢ` in the com frame.
    b: [Vec3; 6],
    /// `(1, x, y, z, xx, xy, xz, yy, yz, zz)` of each `b'ᵢ` (as [`Bodies`]).
    joint_moments: [[f64; 10]; 6],
}

impl JointTerms {
    fn new(j: &crate::Joints, b_com: &[Vec3; 6]) -> Self {
        let (base, platform) = (j.base(), j.platform());
        JointTerms {
            stiffness: std::array::from_fn(|i| [base.stiffness()[i], platform.stiffness()[i]]),
            damping: std::array::from_fn(|i| [base.damping()[i], platform.damping()[i]]),
            b: *b_com,
            joint_moments: b_com
                .map(|b| [1.0, b.x, b.y, b.z, b.x * b.x, b.x * b.y, b.x * b.z, b.y * b.y, b.y * b.z, b.z * b.z]),
        }
    }

    /// Add leg `i`'s terms with the coefficients `[c_b, c_p]` (its stiffness into `K`, or
    /// its friction into `D`) to `m` (lower triangle), and their `βᵢ(1, b, bbᵀ)` to
    /// `moments`; `inv_length = 1/L`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add<S: Simd>(
        &self,
        s: S,
        i: usize,
        [cb, cp]: [f64; 2],
        inv_length: F<S>,
        u: &[F<S>; 3],
        w: &[F<S>; 6],
        m: &mut Lower<S>,
        moments: &mut Moments<S>,
    ) {
        if cb == 0.0 && cp == 0.0 {
            return;
        }
        // (c_b + c_p)(P − wwᵀ)/L²
        let beta = inv_length * inv_length * (cb + cp);
        for r in 0..6 {
            let bw = w[r] * beta;
            for c in 0..=r {
                m[r][c] = m[r][c] - bw * w[c];
            }
        }
        for q in 0..10 {
            moments[q] = moments[q] + beta * self.joint_moments[i][q];
        }
        if cp == 0.0 {
            return;
        }
        // c_p(EᵀE − C − Cᵀ)
        let b = self.b[i];
        let b = [F::splat(s, b.x), F::splat(s, b.y), F::splat(s, b.z)];
        let f = inv_length * cp;
        let ub = u[0] * b[0] + u[1] * b[1] + u[2] * b[2];
        for r in 0..3 {
            for c in 0..=r {
                // −c_p(2(u·b)δ − buᵀ − ubᵀ)/L
                let mut v = (b[r] * u[c] + u[r] * b[c]) * f;
                if r == c {
                    v = v - ub * f * 2.0 + cp;
                }
                m[r][c] = m[r][c] + v;
            }
        }
        // rows 3..6, columns 0..3: c_p[u]×/L
        let ux = [
            [None, Some((2, -1.0)), Some((1, 1.0))],
            [Some((2, 1.0)), None, Some((0, -1.0))],
            [Some((1, -1.0)), Some((0, 1.0)), None],
        ];
        for r in 0..3 {
            for c in 0..3 {
                if let Some((q, sign)) = ux[r][c] {
                    m[r + 3][c] = m[r + 3][c] + u[q] * f * sign;
                }
            }
        }
    }
}

/// The legs' axial stiffness, per lane.
#[derive(Clone, Copy, Debug)]
enum LegK {
    /// A constant `kᵢ` per leg.
    Constant([f64; 6]),
    /// `k(L)` of a cylinder.
    Fluid(Fluid),
}

impl LegK {
    /// Each leg's `kᵢ` in every lane, at the lanes' leg lengths (computed in every lane: a
    /// lane outside the stroke may get a negative or non-finite `k`, discarded with it).
    #[inline(always)]
    fn lanes<S: Simd>(&self, s: S, lengths: &[F<S>; 6]) -> [F<S>; 6] {
        let mut k = [F::splat(s, 0.0); 6];
        for i in 0..6 {
            k[i] = match self {
                LegK::Constant(k) => F::splat(s, k[i]),
                LegK::Fluid(f) => f.stiffness(s, lengths[i]),
            };
        }
        k
    }
}

/// [`Actuator::stiffness`] on the stroke `[length_min, length_max]`, per lane: the same
/// operations in the same order, so the same bits as the scalar function (a test).
#[derive(Clone, Copy, Debug)]
struct Fluid {
    bulk_modulus: f64,
    areas: [f64; 2],
    /// `[A₁², A₂²]`.
    squared_areas: [f64; 2],
    dead_volumes: [f64; 2],
    length_min: f64,
    length_max: f64,
    series_stiffness: Option<f64>,
}

impl Fluid {
    fn new(a: &Actuator, length_min: f64, length_max: f64) -> Self {
        let areas = a.areas();
        Fluid {
            bulk_modulus: a.bulk_modulus(),
            areas,
            squared_areas: [areas[0] * areas[0], areas[1] * areas[1]],
            dead_volumes: a.dead_volumes(),
            length_min,
            length_max,
            series_stiffness: a.series_stiffness(),
        }
    }

    /// `k(L)` in every lane.
    #[inline(always)]
    fn stiffness<S: Simd>(&self, s: S, length: F<S>) -> F<S> {
        let v1 = F::splat(s, self.dead_volumes[0]) + F::splat(s, self.areas[0]) * (length - self.length_min);
        let v2 =
            F::splat(s, self.dead_volumes[1]) + F::splat(s, self.areas[1]) * (F::splat(s, self.length_max) - length);
        let fluid = F::splat(s, self.bulk_modulus)
            * (F::splat(s, self.squared_areas[0]) / v1 + F::splat(s, self.squared_areas[1]) / v2);
        match self.series_stiffness {
            Some(ks) => fluid * ks / (fluid + ks),
            None => fluid,
        }
    }
}

/// The legs' bodies in the com frame ([`LegMass`]): leg `i` of length `L` adds
/// `J_bᵀ M_eff J_b = βᵢ(L)·Pᵢ + (αᵢ − βᵢ) wᵢwᵢᵀ` to `N`, with `Pᵢ = J_bᵀJ_b` the unit point
/// mass at the platform joint `b'ᵢ` (constant in the com frame), `wᵢ = J_bᵀuᵢ` the leg's
/// unit wrench, `αᵢ = m₂` and `βᵢ = (m₁r₁² + I₁ + I₂)/L² + m₂(1 − r₂/L)²`.
///
/// `Pᵢ = [[|b|²I − bbᵀ, [b]×], [[b]×ᵀ, I]]` is linear in `(1, b, bbᵀ)`, so `Σ βᵢPᵢ` is
/// assembled from the ten sums `Σβᵢ`, `Σβᵢbᵢ`, `Σβᵢbᵢbᵢᵀ` ([`Moments`]) instead of six
/// 6×6 matrices.
#[derive(Clone, Debug)]
struct Bodies {
    /// For [`Kernel::check`].
    mass: LegMass,
    /// Whether a reachable pose can have a body's centre beyond its leg: not with a
    /// `legs.length_min` at or above every centre (what `Legs` enforces when it is given).
    needs_check: bool,
    /// `αᵢ = m₂`.
    alpha: [f64; 6],
    /// `m₁r₁² + I₁ + I₂`.
    transverse: [f64; 6],
    /// `r₂`.
    upper_com: [f64; 6],
    /// `(1, x, y, z, xx, xy, xz, yy, yz, zz)` of each `b'ᵢ = (x, y, z)`.
    joint_moments: [[f64; 10]; 6],
}

/// `Σβᵢ(1, bᵢ, bᵢbᵢᵀ)` per lane, in [`Bodies::joint_moments`]' order.
type Moments<S> = [F<S>; 10];

impl Bodies {
    fn new(mass: &LegMass, b_com: &[Vec3; 6], length_min: Option<f64>) -> Self {
        let (lo, up) = (mass.lower(), mass.upper());
        let within = |l: f64| lo.com().iter().chain(up.com()).all(|&c| c <= l);
        Bodies {
            mass: *mass,
            needs_check: !length_min.is_some_and(within),
            alpha: *up.mass(),
            transverse: std::array::from_fn(|i| {
                lo.mass()[i] * lo.com()[i] * lo.com()[i] + lo.inertia()[i] + up.inertia()[i]
            }),
            upper_com: *up.com(),
            joint_moments: b_com
                .map(|b| [1.0, b.x, b.y, b.z, b.x * b.x, b.x * b.y, b.x * b.z, b.y * b.y, b.y * b.z, b.z * b.z]),
        }
    }

    /// Add leg `i`'s `(αᵢ − βᵢ) wᵢwᵢᵀ` to `n` (lower triangle) and its `βᵢ(1, bᵢ, bᵢbᵢᵀ)`
    /// to `moments`; `inv_length = 1/L`.
    #[inline(always)]
    fn add_leg<S: Simd>(
        &self,
        s: S,
        i: usize,
        inv_length: F<S>,
        w: &[F<S>; 6],
        n: &mut Lower<S>,
        moments: &mut Moments<S>,
    ) {
        let t = F::splat(s, 1.0) - inv_length * self.upper_com[i];
        let beta = inv_length * inv_length * self.transverse[i] + t * t * self.alpha[i];
        let gamma = F::splat(s, self.alpha[i]) - beta;
        for r in 0..6 {
            let gw = w[r] * gamma;
            for c in 0..=r {
                n[r][c] = n[r][c] + gw * w[c];
            }
        }
        for k in 0..10 {
            moments[k] = moments[k] + beta * self.joint_moments[i][k];
        }
    }
}

/// Add `Σ βᵢPᵢ` from its [`Moments`] `(s₀, s₁, s₂)` to `n` (lower triangle):
/// `[[tr(s₂)I − s₂, [s₁]×], [[s₁]×ᵀ, s₀I]]`.
#[inline(always)]
fn add_point_masses<S: Simd>(m: &Moments<S>, n: &mut Lower<S>) {
    let [s0, x, y, z, xx, xy, xz, yy, yz, zz] = *m;
    n[0][0] = n[0][0] + (yy + zz);
    n[1][0] = n[1][0] - xy;
    n[1][1] = n[1][1] + (xx + zz);
    n[2][0] = n[2][0] - xz;
    n[2][1] = n[2][1] - yz;
    n[2][2] = n[2][2] + (xx + yy);
    // [s₁]×ᵀ = −[s₁]×: rows (0, z, −y), (−z, 0, x), (y, −x, 0)
    n[3][1] = n[3][1] + z;
    n[3][2] = n[3][2] - y;
    n[4][0] = n[4][0] - z;
    n[4][2] = n[4][2] + x;
    n[5][0] = n[5][0] + y;
    n[5][1] = n[5][1] - x;
    for r in 3..6 {
        n[r][r] = n[r][r] + s0;
    }
}

/// The Cholesky factor `N = LLᵀ` in every lane (lower triangle) and the reciprocals of its
/// diagonal. One call per column with a constant index, so that every loop has constant
/// bounds and is unrolled (as `tridiagonal::reflect`). A lane whose `N` is not positive
/// definite (a discarded one) gets NaN, never a panic.
#[inline(always)]
fn cholesky<S: Simd>(s: S, n: &Lower<S>) -> (Lower<S>, [F<S>; 6]) {
    let zero = F::splat(s, 0.0);
    let mut l: Lower<S> = [[zero; 6]; 6];
    let mut inv = [zero; 6];
    cholesky_column::<S, 0>(s, n, &mut l, &mut inv);
    cholesky_column::<S, 1>(s, n, &mut l, &mut inv);
    cholesky_column::<S, 2>(s, n, &mut l, &mut inv);
    cholesky_column::<S, 3>(s, n, &mut l, &mut inv);
    cholesky_column::<S, 4>(s, n, &mut l, &mut inv);
    cholesky_column::<S, 5>(s, n, &mut l, &mut inv);
    (l, inv)
}

/// `A = L⁻¹ K L⁻ᵀ` from the factor of [`cholesky`] (`l`, `inv` the reciprocals of its
/// diagonal), in every lane (lower triangles): `K s = μ² N s` as the symmetric
/// `A z = μ² z`, `z = Lᵀs`. Two triangular solves, `X = L⁻¹K` and `A = L⁻¹Xᵀ`, the second
/// only below the diagonal (the entries above from the symmetry), unrolled as [`cholesky`].
#[inline(always)]
fn congruence<S: Simd>(s: S, k: &Lower<S>, l: &Lower<S>, inv: &[F<S>; 6]) -> Lower<S> {
    let zero = F::splat(s, 0.0);
    let mut x = [[zero; 6]; 6];
    forward_row::<S, 0>(k, l, inv, &mut x);
    forward_row::<S, 1>(k, l, inv, &mut x);
    forward_row::<S, 2>(k, l, inv, &mut x);
    forward_row::<S, 3>(k, l, inv, &mut x);
    forward_row::<S, 4>(k, l, inv, &mut x);
    forward_row::<S, 5>(k, l, inv, &mut x);
    let mut a: Lower<S> = [[zero; 6]; 6];
    congruence_row::<S, 0>(&x, l, inv, &mut a);
    congruence_row::<S, 1>(&x, l, inv, &mut a);
    congruence_row::<S, 2>(&x, l, inv, &mut a);
    congruence_row::<S, 3>(&x, l, inv, &mut a);
    congruence_row::<S, 4>(&x, l, inv, &mut a);
    congruence_row::<S, 5>(&x, l, inv, &mut a);
    a
}

/// Column `J` of the Cholesky factor (below the diagonal) and `1/L[J][J]`.
#[inline(always)]
fn cholesky_column<S: Simd, const J: usize>(s: S, n: &Lower<S>, l: &mut Lower<S>, inv: &mut [F<S>; 6]) {
    let mut d = n[J][J];
    for q in 0..J {
        d = d - l[J][q] * l[J][q];
    }
    inv[J] = F::splat(s, 1.0) / d.sqrt();
    for i in J + 1..6 {
        let mut v = n[i][J];
        for q in 0..J {
            v = v - l[i][q] * l[J][q];
        }
        l[i][J] = v * inv[J];
    }
}

/// Row `R` of `X = L⁻¹K` (`K` symmetric, from its lower triangle).
#[inline(always)]
fn forward_row<S: Simd, const R: usize>(k: &Lower<S>, l: &Lower<S>, inv: &[F<S>; 6], x: &mut [[F<S>; 6]; 6]) {
    for c in 0..6 {
        let mut v = if c <= R { k[R][c] } else { k[c][R] };
        for q in 0..R {
            v = v - l[R][q] * x[q][c];
        }
        x[R][c] = v * inv[R];
    }
}

/// Row `R` of `A = L⁻¹Xᵀ` below the diagonal: `A[R][c] = (X[c][R] − Σ_q L[R][q] A[q][c]) / L[R][R]`,
/// `A[q][c]` above the diagonal (`q < c`) read as `A[c][q]`.
#[inline(always)]
fn congruence_row<S: Simd, const R: usize>(x: &[[F<S>; 6]; 6], l: &Lower<S>, inv: &[F<S>; 6], a: &mut Lower<S>) {
    for c in 0..=R {
        let mut v = x[c][R];
        for q in 0..R {
            let z = if q < c { a[c][q] } else { a[q][c] };
            v = v - l[R][q] * z;
        }
        a[R][c] = v * inv[R];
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

#[cfg(test)]
mod tests {
    use super::*;

    /// [`Fluid::stiffness`] of every length in `lengths`, lane by lane, against
    /// [`Actuator::stiffness`].
    struct FluidBits<'a> {
        fluid: &'a Fluid,
        actuator: &'a Actuator,
        lengths: &'a [f64],
    }

    impl pulp::WithSimd for FluidBits<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, s: S) {
            let (lo, hi) = (self.fluid.length_min, self.fluid.length_max);
            for chunk in self.lengths.chunks(F::<S>::LANES) {
                let mut x = [0.0; MAX_LANES];
                x[..chunk.len()].copy_from_slice(chunk);
                let got = self.fluid.stiffness(s, F::load(s, &x)).store();
                for j in 0..chunk.len() {
                    let want = self.actuator.stiffness(x[j], lo, hi);
                    let same = got[j].to_bits() == want.to_bits() || (got[j].is_nan() && want.is_nan());
                    assert!(same, "k({}) = {} in lanes, {} by Actuator::stiffness", x[j], got[j], want);
                }
            }
        }
    }

    /// The kernel's `k(L)` is the actuator's, bit for bit, on every instruction set, inside
    /// the stroke and outside it (where a chamber's volume is negative or zero).
    #[test]
    fn fluid_stiffness_in_lanes_is_the_actuators_bit_for_bit() {
        let lengths: Vec<f64> = (0..=400).map(|i| 0.4 + 0.6 * f64::from(i) / 400.0).chain([0.0, 0.55, 0.85]).collect();
        for series in [None, Some(1e9)] {
            let a = Actuator::new(1.5e9, [2.0e-3, 1.2e-3], [2.0e-5, 2.0e-5], series).unwrap();
            let fluid = Fluid::new(&a, 0.55, 0.85);
            // a volume exactly zero somewhere outside the stroke: an infinite k
            let zero = Actuator::new(1.5e9, [2.0e-3, 1.0e-3], [1.0e-4, 1.0e-4], series).unwrap();
            for (f, a) in [(fluid, a), (Fluid::new(&zero, 0.55, 0.85), zero)] {
                for isa in [Isa::detect(), Isa::Scalar] {
                    isa.dispatch(FluidBits { fluid: &f, actuator: &a, lengths: &lengths });
                }
            }
        }
    }

    /// [`add_point_masses`] of one joint's moments is `J_bᵀJ_b` as `LegMass::inertia_base`
    /// writes it: `[[−[b]×², [b]×], [[b]×ᵀ, I]]`.
    #[test]
    fn point_mass_moments_are_the_unit_point_mass() {
        let s = Scalar::new();
        let mass = LegMass::new(
            crate::platform::LegBody::new("lower", [1.0; 6], [0.1; 6], [0.0; 6]).unwrap(),
            crate::platform::LegBody::new("upper", [1.0; 6], [0.1; 6], [0.0; 6]).unwrap(),
        );
        let joints =
            [Vec3::new(0.3, -0.2, 0.05), Vec3::new(-0.1, 0.25, -0.4), Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::z()];
        let bodies = Bodies::new(&mass, &joints, None);
        for (i, b) in joints.iter().enumerate() {
            let bx = crate::screw::skew(b);
            let mut want = Mat6::identity();
            want.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-bx * bx));
            want.fixed_view_mut::<3, 3>(0, 3).copy_from(&bx);
            want.fixed_view_mut::<3, 3>(3, 0).copy_from(&bx.transpose());
            let moments = bodies.joint_moments[i].map(|m| F::splat(s, m));
            let mut n: Lower<Scalar> = [[F::splat(s, 0.0); 6]; 6];
            add_point_masses(&moments, &mut n);
            let got = tridiagonal::lane_matrix(&n, 0);
            assert!((got - want).abs().max() <= 1e-15, "joint {i}: {got} vs {want}");
        }
    }

    /// [`congruence`] is `L⁻¹KL⁻ᵀ` of nalgebra's Cholesky factor.
    #[test]
    fn congruence_is_the_cholesky_congruence() {
        let s = Scalar::new();
        for seed in 0..20u64 {
            // xorshift: uniform in [−1, 1)
            let mut x = 0x2545_f491_4f6c_dd1d_u64 ^ (seed + 1);
            let mut next = || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            };
            let g = Mat6::from_fn(|_, _| next());
            let n = g * g.transpose() + Mat6::identity() * 0.1;
            let h = Mat6::from_fn(|_, _| next());
            let k = h + h.transpose();
            let l = n.cholesky().unwrap().l();
            let li = l.try_inverse().unwrap();
            let want = li * k * li.transpose();
            let (lf, inv) = cholesky(s, &tridiagonal::lower(s, &n));
            let got = tridiagonal::lane_matrix(&congruence(s, &tridiagonal::lower(s, &k), &lf, &inv), 0);
            assert!((got - want).abs().max() <= 1e-11 * want.abs().max(), "{got} vs {want}");
        }
    }
}
