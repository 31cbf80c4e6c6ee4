//! The reference model, per pose: legs, `K`, `D`, `N` in a frame, harmonic screws, damped
//! eigenvalues, over-damping, singularity. The sweep's fast kernel is checked against it.

pub(crate) mod eigenstiffness;
pub(crate) mod linalg;
pub(crate) mod modes;
pub(crate) mod overdamping;
pub(crate) mod statics;

use nalgebra::SVD;

use crate::error::{Error, Result};
use crate::frame::{Frame, FrameChoice};
use crate::math::Mat6;
use crate::platform::{LegState, Platform};
use crate::pose::Pose;
use modes::{DampedModes, HarmonicModes, damped_general, damped_proportional, harmonic_modes};
use overdamping::{Overdamping, damping_scale_req, duffin_certificate, overdamping_general, overdamping_proportional};

/// A pose is flagged singular when `μ_max/μ_min` exceeds this: the condition number of
/// the leg wrenches weighted by stiffness and mass, `N^{-1/2} W diag(√k)`, whose squared
/// singular values are the `μᵢ²`. Unlike the plain condition number of `W` it is
/// frame-invariant and dimensionless (the moment rows of `W` are lengths, so its
/// condition number depends on the frame's origin and on the unit of length), and it is
/// what decides whether `μ_min` is above round-off. It is also free in the sweep kernel.
pub const SINGULAR_CONDITION: f64 = 1e6;

/// The singular rule on the extreme `μ²` (clamped at 0): `μ_max/μ_min > SINGULAR_CONDITION`,
/// or `μ_min = 0`. The one place the rule is written: the full analysis, the sweep kernel
/// and the platform's home check call it.
pub(crate) fn is_singular(mu2_min: f64, mu2_max: f64) -> bool {
    const RATIO_SQ: f64 = SINGULAR_CONDITION * SINGULAR_CONDITION;
    mu2_min * RATIO_SQ <= mu2_max
}

/// Everything about one pose.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Analysis {
    /// The pose analysed.
    pub pose: Pose,
    /// The frame of `stiffness`, `damping`, `inertia`, `wrenches`, screws and `min_eig`.
    pub frame: Frame,
    /// Legs (base frame).
    pub legs: LegState,
    /// Every leg inside its stroke.
    pub reachable: bool,
    /// Condition number of `W` (base frame, 2-norm; informative); `∞` when rank-deficient.
    pub condition_number: f64,
    /// `μ_max/μ_min > SINGULAR_CONDITION` (or `μ_min = 0`).
    pub singular: bool,
    /// Unit leg wrenches (columns) in `frame`.
    pub wrenches: Mat6,
    /// `K` in `frame`.
    pub stiffness: Mat6,
    /// `D` in `frame`.
    pub damping: Mat6,
    /// `N` in `frame`.
    pub inertia: Mat6,
    /// The legs' part of `D`, `Σ δᵢ wᵢwᵢᵀ`, in `frame` (`damping` less the joints' friction).
    pub damping_legs: Mat6,
    /// Each leg's axial stiffness `kᵢ` at the pose, N/m.
    pub leg_stiffness: [f64; 6],
    /// Each leg's axial damping `δᵢ` at the pose, N s/m.
    pub leg_damping: [f64; 6],
    /// Harmonic screws (in `frame`) and frequencies.
    pub modes: HarmonicModes,
    /// The 12 damped eigenvalues and damping ratios.
    pub damped: DampedModes,
    /// Over-damping verdict (`min_eig` in `frame`).
    pub overdamping: Overdamping,
    /// With a load: `K ≻ 0`, statically stable (`false` where it buckles, or where the legs
    /// cannot hold the load); `None` without a load.
    pub stable: Option<bool>,
    /// With a load: each leg's axial force, N, compression positive (`None` without a load,
    /// or where the legs cannot hold it).
    pub leg_forces: Option<[f64; 6]>,
    /// With a load: its geometric stiffness `K_g` in `frame`, the part of `stiffness` the
    /// load adds (see [`crate::Statics`]).
    pub geometric_stiffness: Option<Mat6>,
    /// A leg force beyond its actuator's `legs.force_max`: then `reachable` is false.
    pub overloaded: bool,
}

/// Condition number `σ_max/σ_min` of `W`.
pub fn condition_number(w: &Mat6) -> Result<f64> {
    let svd = SVD::try_new(*w, false, false, 1e-15, 10_000)
        .ok_or_else(|| Error::Numerical("SVD of the leg wrenches did not converge".into()))?;
    let s = svd.singular_values;
    let (lo, hi) = (s.min(), s.max());
    Ok(if lo > 0.0 { hi / lo } else { f64::INFINITY })
}

/// The model's matrices at one pose, in one frame.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Matrices {
    /// The frame they are in.
    pub frame: Frame,
    /// Legs (base frame).
    pub legs: LegState,
    /// Unit leg wrenches (columns) in `frame`.
    pub wrenches: Mat6,
    /// Stiffness `K` in `frame`: the legs' `Σ kᵢ wᵢ wᵢᵀ` and the joints' stiffness.
    pub stiffness: Mat6,
    /// Damping `D` in `frame`: the legs' `Σ δᵢ wᵢ wᵢᵀ` and the joints' friction.
    pub damping: Mat6,
    /// Inertia `N` in `frame`: the payload's and the legs' bodies'.
    pub inertia: Mat6,
    /// The legs' part of `D`, `Σ δᵢ wᵢwᵢᵀ`, in `frame`.
    pub damping_legs: Mat6,
    /// Each leg's axial stiffness `kᵢ` at the pose, N/m (`k(L)` with a cylinder).
    pub leg_stiffness: [f64; 6],
    /// Each leg's axial damping `δᵢ` at the pose, N s/m.
    pub leg_damping: [f64; 6],
    /// The legs' and joints' part of `K` in `frame` (all of `stiffness` without a load).
    pub stiffness_elastic: Mat6,
    /// With a non-zero load: the statics (leg forces; `K_g` in `frame`), `None` inside where
    /// the legs cannot hold the load.
    #[allow(clippy::option_option, reason = "no load, and a load the legs cannot hold, are two different answers")]
    pub statics: Option<Option<statics::Statics>>,
}

impl Platform {
    /// `K`, `D`, `N` and the leg wrenches at `pose`, in `frame`.
    pub fn matrices(&self, pose: &Pose, frame: FrameChoice) -> Result<Matrices> {
        pose.validate()?;
        let m = self.base_model(pose)?;
        let f = frame.resolve(pose, &self.payload);
        let wrenches = f.twist_to_base().transpose() * m.legs.wrenches;
        let (stiffness, inertia) = (f.matrix_from_base_frame(&m.stiffness), f.matrix_from_base_frame(&m.inertia));
        let finite = |ms: &[&Mat6]| ms.iter().all(|x| x.iter().all(|v| v.is_finite()));
        if finite(&[&m.legs.wrenches, &m.stiffness, &m.inertia]) && !finite(&[&wrenches, &stiffness, &inertia]) {
            // a frame far from the platform (the matrices grow as the square of the distance)
            return Err(Error::invalid(
                "frame",
                format!("origin {:?} m", [f.origin.x, f.origin.y, f.origin.z]),
                "is too far from the platform: K and N in this frame exceed the range of a double",
            ));
        }
        Ok(Matrices {
            frame: f,
            wrenches,
            stiffness,
            damping: f.matrix_from_base_frame(&m.damping()),
            inertia,
            damping_legs: f.matrix_from_base_frame(&m.damping_legs),
            leg_stiffness: m.leg_stiffness,
            leg_damping: m.leg_damping,
            stiffness_elastic: f.matrix_from_base_frame(&m.stiffness_elastic),
            statics: m.statics.map(|s| {
                s.map(|s| statics::Statics {
                    leg_forces: s.leg_forces,
                    geometric_stiffness: f.matrix_from_base_frame(&s.geometric_stiffness),
                })
            }),
            legs: m.legs,
        })
    }

    /// Analyse one pose. Matrices, screws and `min_eig` are in `frame`; everything else is
    /// frame-invariant. Unreachable poses are analysed too (`reachable = false`).
    pub fn analyze(&self, pose: &Pose, frame: FrameChoice) -> Result<Analysis> {
        let Matrices {
            frame: f,
            legs,
            wrenches,
            stiffness,
            damping,
            inertia,
            damping_legs,
            leg_stiffness,
            leg_damping,
            stiffness_elastic,
            statics,
        } = self.matrices(pose, frame)?;
        let condition_number = condition_number(&legs.wrenches)?;
        let modes = harmonic_modes(&stiffness, &inertia)?;
        let mut singular = is_singular(modes.mu_squared[0], modes.mu_squared[5]);
        let (mut stable, mut leg_forces, mut geometric_stiffness, mut overloaded) = (None, None, None, false);
        let (damped, overdamping) = if let Some(xi) = self.proportional_xi() {
            let d = damped_proportional(&modes, xi);
            let o = overdamping_proportional(&stiffness, &inertia, &modes, xi, singular)?;
            (d, o)
        } else if let Some(held) = statics {
            // the loaded platform: K = K_elastic + K_g, D unchanged, so never D = ξK
            let mut g = damped_general(&stiffness, &damping, &inertia)?;
            let max_re = g.modes.eigenvalues.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
            g.modes.decay_min_per_s = -max_re;
            let is_stable = held.is_some() && linalg::sym_min_eig(&reduced(&stiffness, &inertia)?, "L⁻¹KL⁻ᵀ")? > 0.0;
            singular = match &held {
                None => true,
                Some(_) => is_stable && singular,
            };
            if let Some(s) = held {
                overloaded = (0..6).any(|i| self.legs.overloaded(i, s.leg_forces[i]));
                leg_forces = Some(s.leg_forces);
                geometric_stiffness = Some(s.geometric_stiffness);
            }
            stable = Some(is_stable);
            let o = if is_stable {
                overdamping_loaded(
                    &stiffness,
                    &stiffness_elastic,
                    &damping,
                    &inertia,
                    &modes,
                    &g.modes,
                    self.elastic_xi(),
                )?
            } else {
                Overdamping { min_eig: None, margin: None, overdamped: false, xi_req_s: None }
            };
            (g.modes, o)
        } else {
            let g = damped_general(&stiffness, &damping, &inertia)?;
            let o = overdamping_general(&stiffness, &damping, &inertia, &modes, &g.modes, singular);
            (g.modes, o)
        };
        if self.load.is_some() && stable.is_none() {
            // a zero load: the unloaded model's numbers, its legs carrying nothing; it stands
            // where it is not singular (K ≻ 0 beyond round-off)
            stable = Some(!singular);
            leg_forces = Some([0.0; 6]);
            geometric_stiffness = Some(Mat6::zeros());
        }
        Ok(Analysis {
            pose: *pose,
            frame: f,
            reachable: legs.reachable() && !overloaded,
            legs,
            condition_number,
            singular,
            wrenches,
            stiffness,
            damping,
            inertia,
            damping_legs,
            leg_stiffness,
            leg_damping,
            modes,
            damped,
            overdamping,
            stable,
            leg_forces,
            geometric_stiffness,
            overloaded,
        })
    }
}

/// `L⁻¹KL⁻ᵀ` with `N = LLᵀ`: its eigenvalues are the `μ²` of `K s = μ² N s`, unclamped (their
/// signs are `K`'s, by Sylvester's law of inertia).
fn reduced(k: &Mat6, n: &Mat6) -> Result<Mat6> {
    let chol = n.cholesky().ok_or_else(|| Error::Numerical("inertia matrix is not positive definite".into()))?;
    let linv =
        chol.l().try_inverse().ok_or_else(|| Error::Numerical("inertia matrix Cholesky factor is singular".into()))?;
    Ok(crate::math::symmetrize(&(linv * k * linv.transpose())))
}

/// The loaded verdict at a stable pose (`K ≻ 0`): Duffin's certificate for over-damping;
/// `xi_req_s` the least `ξ` with which dampers `c = ξk` on every spring (legs and joints,
/// `D = ξ K_elastic`) over-damp the loaded pose — [`damping_scale_req`] of the pencil
/// `(τN + K/τ, K_elastic)`, `2/μ_min` again when the load vanishes; `margin = 4(ξ²/ξ_req² − 1)`
/// when the platform's dampers are so (`ξ` = [`Platform::elastic_xi`]): `ξ²μ_min² − 4` when the
/// load vanishes, `> 0` iff over-damped; `min_eig` `None` (`ξ²K − 4N` is not the test when `D`
/// is not `ξK`).
fn overdamping_loaded(
    k: &Mat6,
    k_elastic: &Mat6,
    d: &Mat6,
    n: &Mat6,
    modes: &HarmonicModes,
    damped: &DampedModes,
    xi: Option<f64>,
) -> Result<Overdamping> {
    let xi_req_s = damping_scale_req(k, k_elastic, &Mat6::zeros(), n, modes)?;
    let margin = match (xi, xi_req_s) {
        (Some(xi), Some(req)) => Some(4.0 * ((xi / req).powi(2) - 1.0)),
        _ => None,
    };
    Ok(Overdamping { min_eig: None, margin, overdamped: duffin_certificate(k, d, n, damped), xi_req_s })
}

impl Analysis {
    /// The least common factor `s` on every leg's damping `δᵢ` (the joints' friction
    /// unchanged) that over-damps this pose ([`damping_scale_req`]); `None` where no factor
    /// does (a singular pose, or a leg without damping).
    pub fn damping_scale_req(&self) -> Result<Option<f64>> {
        if self.singular || self.stable == Some(false) {
            return Ok(None);
        }
        let joints = self.damping - self.damping_legs;
        damping_scale_req(&self.stiffness, &self.damping_legs, &joints, &self.inertia, &self.modes)
    }
}
