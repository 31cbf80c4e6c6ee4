//! The reference model, per pose: legs, `K`, `D`, `N` in a frame, harmonic screws, damped
//! eigenvalues, over-damping, singularity. The sweep's fast kernel is checked against it.

pub(crate) mod eigenstiffness;
pub(crate) mod linalg;
pub(crate) mod modes;
pub(crate) mod overdamping;

use nalgebra::SVD;

use crate::error::{Error, Result};
use crate::frame::{Frame, FrameChoice};
use crate::math::Mat6;
use crate::platform::{LegState, Platform};
use crate::pose::Pose;
use modes::{DampedModes, HarmonicModes, damped_general, damped_proportional, harmonic_modes};
use overdamping::{Overdamping, damping_scale_req, overdamping_general, overdamping_proportional};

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
}

impl Platform {
    /// `K`, `D`, `N` and the leg wrenches at `pose`, in `frame`.
    pub fn matrices(&self, pose: &Pose, frame: FrameChoice) -> Result<Matrices> {
        pose.validate()?;
        let m = self.base_model(pose)?;
        let f = frame.resolve(pose, &self.payload);
        let wrenches = f.twist_to_base().transpose() * m.legs.wrenches;
        Ok(Matrices {
            frame: f,
            wrenches,
            stiffness: f.matrix_from_base_frame(&m.stiffness),
            damping: f.matrix_from_base_frame(&m.damping()),
            inertia: f.matrix_from_base_frame(&m.inertia),
            damping_legs: f.matrix_from_base_frame(&m.damping_legs),
            leg_stiffness: m.leg_stiffness,
            leg_damping: m.leg_damping,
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
        } = self.matrices(pose, frame)?;
        let condition_number = condition_number(&legs.wrenches)?;
        let modes = harmonic_modes(&stiffness, &inertia)?;
        let singular = is_singular(modes.mu_squared[0], modes.mu_squared[5]);
        let (damped, overdamping) = if let Some(xi) = self.proportional_xi() {
            let d = damped_proportional(&modes, xi);
            let o = overdamping_proportional(&stiffness, &inertia, &modes, xi, singular)?;
            (d, o)
        } else {
            let g = damped_general(&stiffness, &damping, &inertia)?;
            let o = overdamping_general(&stiffness, &damping, &inertia, &modes, &g.modes, singular);
            (g.modes, o)
        };
        Ok(Analysis {
            pose: *pose,
            frame: f,
            reachable: legs.reachable(),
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
        })
    }
}

impl Analysis {
    /// The least common factor `s` on every leg's damping `δᵢ` (the joints' friction
    /// unchanged) that over-damps this pose ([`damping_scale_req`]); `None` where no factor
    /// does (a singular pose, or a leg without damping).
    pub fn damping_scale_req(&self) -> Result<Option<f64>> {
        if self.singular {
            return Ok(None);
        }
        let joints = self.damping - self.damping_legs;
        damping_scale_req(&self.stiffness, &self.damping_legs, &joints, &self.inertia, &self.modes)
    }
}
