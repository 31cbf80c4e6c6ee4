//! Legs at a pose: joint positions, lengths, unit wrenches, stiffness `K` and damping `D`.

use crate::math::{Mat6, Vec3, Wrench};
use crate::platform::Platform;
use crate::pose::Pose;

/// The legs at one pose, everything in the base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LegState {
    /// Base joints `aᵢ`, m.
    pub base_joints: [Vec3; 6],
    /// Platform joints `bᵢ = p + R bᵢᴾ`, m.
    pub platform_joints: [Vec3; 6],
    /// `|bᵢ − aᵢ|`, m.
    pub lengths: [f64; 6],
    /// Whether each leg is inside its stroke (and of non-zero length).
    pub in_stroke: [bool; 6],
    /// `W = [w₁ … w₆]`, columns the unit leg wrenches `wᵢ = (aᵢ × uᵢ; uᵢ)` (the transposed
    /// Jacobian: leg rates are `L̇ = Wᵀ s`). Zero columns for zero-length legs.
    pub wrenches: Mat6,
}

/// Legs shorter than this (m) have no direction; such a pose is unreachable.
pub const MIN_LEG_LENGTH: f64 = 1e-12;

impl LegState {
    /// Every leg in its stroke and of non-zero length.
    pub fn reachable(&self) -> bool {
        self.in_stroke.iter().all(|&b| b)
    }

    /// The unit wrench of leg `i` (base frame).
    pub fn wrench(&self, i: usize) -> Wrench {
        self.wrenches.column(i).into_owned()
    }

    /// `Σ cᵢ wᵢ wᵢᵀ` — `K` for `c = k`, `D` for `c = δ` (base frame).
    pub fn weighted_gram(&self, c: &[f64; 6]) -> Mat6 {
        let mut m = Mat6::zeros();
        for i in 0..6 {
            let w = self.wrenches.column(i);
            m.ger(c[i], &w, &w, 1.0);
        }
        m
    }
}

impl Platform {
    /// Legs at a pose (base frame).
    pub fn legs_at(&self, pose: &Pose) -> LegState {
        let mut s = LegState {
            base_joints: self.base_joints,
            platform_joints: [Vec3::zeros(); 6],
            lengths: [0.0; 6],
            in_stroke: [false; 6],
            wrenches: Mat6::zeros(),
        };
        for i in 0..6 {
            let a = self.base_joints[i];
            let b = pose.transform_point(&self.platform_joints[i]);
            let d = b - a;
            let l = d.norm();
            s.platform_joints[i] = b;
            s.lengths[i] = l;
            if l > MIN_LEG_LENGTH && l.is_finite() {
                let u = d / l;
                let m = a.cross(&u);
                s.wrenches.set_column(i, &Wrench::new(m.x, m.y, m.z, u.x, u.y, u.z));
                s.in_stroke[i] = self.legs.in_stroke(l);
            }
        }
        s
    }

    /// Stiffness `K = Σ kᵢ wᵢ wᵢᵀ` at a pose, base frame (N/m, N, N m/rad blocks).
    pub fn stiffness_base(&self, legs: &LegState) -> Mat6 {
        legs.weighted_gram(&self.legs.stiffness)
    }

    /// Damping `D = Σ δᵢ wᵢ wᵢᵀ` at a pose, base frame.
    pub fn damping_base(&self, legs: &LegState) -> Mat6 {
        legs.weighted_gram(&self.legs.damping)
    }
}
