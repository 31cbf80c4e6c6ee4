//! Joint stiffness and viscous friction (validated), and what they add to `K` and `D`.
//!
//! A leg is held at the base by a universal joint (it cannot spin about its own axis) and
//! at the platform by a spherical joint. Linearised about the pose, taken as an unstressed
//! equilibrium, the leg turns with the angular velocity `Ω = u × v_b / L`, where `v_b` is
//! the velocity of the platform joint `b` (the base joint is fixed), `u` the leg's unit
//! vector and `L` its length: `Ω` is the leg's rotation perpendicular to its axis.
//!
//! - The base joint turns by `Ω` relative to the base: a torque `−k_θ θ − c_θ Ω` on its two
//!   bending axes.
//! - The platform joint turns by `ω − Ω` relative to the leg (`ω` the platform's angular
//!   velocity), on all three axes: the platform's spin about the leg is resisted too.
//!
//! With `G` the 3×6 map from the twist `s` to the joint's relative angular velocity, the
//! joint's potential energy `½ k_θ |θ|²` and Rayleigh dissipation `½ c_θ |θ̇|²` add
//! `k_θ GᵀG` to `K` and `c_θ GᵀG` to `D` (at the unstressed pose the Hessian of the energy
//! is exactly this Gauss–Newton term). In base-frame coordinates `v_b = J_b s` with
//! `J_b = [−[b]×, I₃]`, so `G_base = [u]× J_b / L` and `G_platform = [I₃, 0] − G_base`.

use crate::error::{Error, Result, finite};
use crate::math::{Mat3, Mat6, Vec3};
use crate::screw::skew;

/// Isotropic stiffness `k_θ` (N m/rad) and viscous friction `c_θ` (N m s/rad) of one kind of
/// joint, per leg.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Joint {
    stiffness: [f64; 6],
    damping: [f64; 6],
}

impl Joint {
    /// A validated joint (`field`, `joints.base` or `joints.platform`, names it in errors):
    /// every value finite and `≥ 0`.
    pub fn new(field: &str, stiffness: [f64; 6], damping: [f64; 6]) -> Result<Self> {
        for (name, values, unit) in [("stiffness", &stiffness, "N m/rad"), ("damping", &damping, "N m s/rad")] {
            for (i, &v) in values.iter().enumerate() {
                let f = format!("{field}.{name}[{i}]");
                finite(&f, v)?;
                if v < 0.0 {
                    return Err(Error::invalid(f, v, format!("must be >= 0 {unit}")));
                }
            }
        }
        Ok(Joint { stiffness, damping })
    }

    /// `k_θ` of each leg's joint, N m/rad.
    pub fn stiffness(&self) -> &[f64; 6] {
        &self.stiffness
    }

    /// `c_θ` of each leg's joint, N m s/rad.
    pub fn damping(&self) -> &[f64; 6] {
        &self.damping
    }

    /// No stiffness and no friction: a free joint (the paper's).
    pub fn is_free(&self) -> bool {
        self.stiffness.iter().chain(&self.damping).all(|&v| v == 0.0)
    }
}

/// The joints of a platform: universal at the base, spherical at the platform.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Joints {
    /// The universal joints at the base.
    pub(crate) base: Joint,
    /// The spherical joints at the platform.
    pub(crate) platform: Joint,
}

impl Joints {
    /// Joints of both kinds.
    pub fn new(base: Joint, platform: Joint) -> Self {
        Joints { base, platform }
    }

    /// The universal joints at the base.
    pub fn base(&self) -> &Joint {
        &self.base
    }

    /// The spherical joints at the platform.
    pub fn platform(&self) -> &Joint {
        &self.platform
    }

    /// Both kinds free: `K` and `D` are the legs' alone.
    pub fn is_free(&self) -> bool {
        self.base.is_free() && self.platform.is_free()
    }

    /// Add the joints' terms to `K` and `D` (base frame) for leg `i` from its base joint `a`
    /// to its platform joint `b` (base frame, `|b − a| > 0`).
    pub(crate) fn add_leg(&self, i: usize, a: &Vec3, b: &Vec3, k: &mut Mat6, d: &mut Mat6) {
        if self.base.stiffness[i] == 0.0
            && self.base.damping[i] == 0.0
            && self.platform.stiffness[i] == 0.0
            && self.platform.damping[i] == 0.0
        {
            return;
        }
        let (g_base, g_platform) = relative_rotation_maps(a, b);
        let gram_base = g_base.transpose() * g_base;
        let gram_platform = g_platform.transpose() * g_platform;
        *k += gram_base * self.base.stiffness[i] + gram_platform * self.platform.stiffness[i];
        *d += gram_base * self.base.damping[i] + gram_platform * self.platform.damping[i];
    }
}

/// The 3×6 maps `G` from a twist (base frame) to the relative angular velocity at the base
/// joint (leg against base) and at the platform joint (platform against leg).
pub(crate) fn relative_rotation_maps(
    a: &Vec3,
    b: &Vec3,
) -> (nalgebra::SMatrix<f64, 3, 6>, nalgebra::SMatrix<f64, 3, 6>) {
    let l = b - a;
    let len = l.norm();
    let u = l / len;
    // J_b = [−[b]×, I]: the velocity of the platform joint
    let mut jb = nalgebra::SMatrix::<f64, 3, 6>::zeros();
    jb.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-skew(b)));
    jb.fixed_view_mut::<3, 3>(0, 3).copy_from(&Mat3::identity());
    let g_base = skew(&u) * jb / len;
    let mut g_platform = -g_base;
    for r in 0..3 {
        g_platform[(r, r)] += 1.0;
    }
    (g_base, g_platform)
}
