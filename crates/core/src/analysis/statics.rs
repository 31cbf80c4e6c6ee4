//! The loaded platform: the leg forces that hold a [`Load`] at a pose, and the geometric
//! stiffness the load adds to `K`.
//!
//! The actuators hold the commanded leg lengths, so the pose is the equilibrium and each
//! leg's spring carries the force the statics ask of it. Coordinates about the pose are the
//! exponential chart of the twist `s = (θ; t)` (base frame): a point `x` of the platform
//! goes to `exp([θ]×) x + t`, to second order `x + θ×x + ½ θ×(θ×x) + t`. The stiffness is the
//! Hessian of the total potential `V` at the equilibrium, in four steps:
//!
//! 1. **The forces on the platform**, each at a point `x_j` that moves with it (base frame):
//!    the payload's weight `m g` at its centre of mass, `force` at `point`, and with massive
//!    legs each leg's weight as carried by its platform joint `bᵢ`: the upper body's
//!    potential `−m₂ g·(b − r₂u)` and the lower body's `−m₁ g·(a + r₁u)` make
//!    `V_leg = −m₂ g·b − αᵢ g·u + const`, `αᵢ = m₁r₁ − m₂r₂`, whose gradient is the force
//!    `fᵢ = m₂ g + αᵢ P⊥ g / L` at `bᵢ` (`P⊥ = I − uuᵀ`).
//! 2. **The statics.** The springs' forces `Tᵢ` (compression positive: the leg pushes the
//!    platform along `uᵢ`) balance the wrench `G = Σ_j (x_j × f_j; f_j)`:
//!    `Σ Tᵢ wᵢ + G = 0`, so `T = −W⁻¹ G`. A spring of stiffness `k` carrying `Tᵢ` has the
//!    rest length `L + Tᵢ/k`.
//! 3. **The Hessian of each potential term in the chart.** With `r = b − a`, `∂L/∂s = wᵀ`,
//!    `b` moving as `J_b s + ½ θ×(θ×b)`, `J_b = [−[b]×, I₃]`:
//!    - a spring, `½k(L − L₀)²`: `k wwᵀ − Tᵢ (J_bᵀ P⊥ J_b / L + R(u, b))`;
//!    - a dead force `f` at `x`, `−f·x`: `−R(f, x)`;
//!    - a leg's weight term `−αᵢ g·u(r)`: `−αᵢ (J_bᵀ ∇²φ J_b + R(∇φ, b))`, with
//!      `φ(r) = g·r/|r|`, `∇φ = P⊥g/L`, `∇²φ = (3(g·u)uuᵀ − (g·u)I − guᵀ − ugᵀ)/L²`;
//!
//!    where `R(f, x)` is the rotation block `sym(f xᵀ) − (f·x) I` (from `f·(θ×(θ×x))`) and
//!    zero elsewhere.
//! 4. **The sum.** `K = Σ kᵢwᵢwᵢᵀ + joints + K_g`, with the geometric stiffness
//!    `K_g = Σᵢ J_bᵢᵀ Hᵢ J_bᵢ + rot(Σ_j (f_j·x_j) I − sym(f_j x_jᵀ))`,
//!    `Hᵢ = −Tᵢ P⊥ᵢ/Lᵢ − αᵢ ∇²φᵢ`, the sum over `j` taking every force on the platform:
//!    the legs' `Tᵢuᵢ` at `bᵢ`, their weights `fᵢ` at `bᵢ`, the payload's weight and `force`.
//!
//! `K_g` is symmetric by construction. At the equilibrium the forces and their moments sum
//! to zero, so the rotation block does not depend on the origin and the Hessian is a tensor:
//! any other chart gives the same matrix, and a frame change is the congruence `Xᵀ K X`. The
//! joints stay at their rest angles (they carry no moment) and `D` is unchanged.

use crate::math::{Mat3, Mat6, Vec3, Wrench};
use crate::platform::{LegMass, LegState, Load, MIN_LEG_LENGTH};
use crate::pose::Pose;

/// The statics of a loaded pose (base frame).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Statics {
    /// Each leg's axial force, N, positive in compression (the leg pushes the platform).
    pub leg_forces: [f64; 6],
    /// `K_g`, what the load adds to the legs' and joints' stiffness (base frame).
    pub geometric_stiffness: Mat6,
}

/// At most: the payload's weight, the force, a weight per leg.
const MAX_FORCES: usize = 8;

/// The forces on the platform at points (step 1), base frame; `alpha[i]` is leg `i`'s `αᵢ`.
struct Forces {
    at: [(Vec3, Vec3); MAX_FORCES],
    count: usize,
    legs: [Vec3; 6],
    alpha: [f64; 6],
}

fn forces(load: &Load, payload: (f64, Vec3), pose: &Pose, legs: &LegState, mass: Option<&LegMass>) -> Forces {
    let g = load.gravity();
    let (m, com) = payload;
    let c = pose.transform_point(&com);
    let x_f = pose.transform_point(&load.point().unwrap_or(com));
    let mut out = Forces {
        at: [(Vec3::zeros(), Vec3::zeros()); MAX_FORCES],
        count: 2,
        legs: [Vec3::zeros(); 6],
        alpha: [0.0; 6],
    };
    out.at[0] = (c, g * m);
    out.at[1] = (x_f, load.force());
    if let Some(mass) = mass.filter(|m| !m.is_zero()) {
        for i in 0..6 {
            let l = legs.lengths[i];
            let (lo, up) = (mass.lower(), mass.upper());
            let alpha = lo.mass()[i] * lo.com()[i] - up.mass()[i] * up.com()[i];
            let u = legs.wrenches.fixed_view::<3, 1>(3, i).into_owned();
            let pg = g - u * u.dot(&g);
            out.legs[i] = g * up.mass()[i] + pg * (alpha / l);
            out.alpha[i] = alpha;
        }
    }
    out
}

/// `rot(f·x I − sym(f xᵀ))` added to `k` (step 4's rotation block).
fn add_rotation_block(k: &mut Mat6, x: &Vec3, f: &Vec3) {
    let fx = f * x.transpose();
    let block = Mat3::identity() * f.dot(x) - (fx + fx.transpose()) * 0.5;
    let mut v = k.fixed_view_mut::<3, 3>(0, 0);
    v += block;
}

/// `J_bᵀ H J_b` added to `k`, `J_b = [−[b]×, I₃]`.
fn add_joint_block(k: &mut Mat6, b: &Vec3, h: &Mat3) {
    let mut jb = nalgebra::SMatrix::<f64, 3, 6>::zeros();
    jb.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-crate::screw::skew(b)));
    jb.fixed_view_mut::<3, 3>(0, 3).copy_from(&Mat3::identity());
    *k += jb.transpose() * h * jb;
}

/// The statics and geometric stiffness at a pose where the legs are `legs` (steps 1–4):
/// `None` where the legs cannot hold the load (`W` singular, or a leg of no length), never a
/// non-finite force.
pub(crate) fn statics(
    load: &Load,
    payload: (f64, Vec3),
    pose: &Pose,
    legs: &LegState,
    mass: Option<&LegMass>,
) -> Option<Statics> {
    if legs.lengths.iter().any(|&l| !(l > MIN_LEG_LENGTH && l.is_finite())) {
        return None;
    }
    let f = forces(load, payload, pose, legs, mass);
    // step 2: G = Σ (x × f; f), T = −W⁻¹G
    let mut g = Wrench::zeros();
    let mut add = |x: &Vec3, force: &Vec3| {
        let m = x.cross(force);
        g += Wrench::new(m.x, m.y, m.z, force.x, force.y, force.z);
    };
    for (x, force) in &f.at[..f.count] {
        add(x, force);
    }
    for i in 0..6 {
        add(&legs.platform_joints[i], &f.legs[i]);
    }
    let t = legs.wrenches.lu().solve(&(-g))?;
    if !t.iter().all(|v| v.is_finite()) {
        return None;
    }
    let leg_forces: [f64; 6] = std::array::from_fn(|i| t[i]);
    // steps 3 and 4
    let grav = load.gravity();
    let mut k = Mat6::zeros();
    for i in 0..6 {
        let l = legs.lengths[i];
        let b = legs.platform_joints[i];
        let u = legs.wrenches.fixed_view::<3, 1>(3, i).into_owned();
        let p = Mat3::identity() - u * u.transpose();
        let mut h = p * (-leg_forces[i] / l);
        if f.alpha[i] != 0.0 {
            let gu = grav.dot(&u);
            let gut = grav * u.transpose();
            let hess_phi = (u * u.transpose() * (3.0 * gu) - Mat3::identity() * gu - gut - gut.transpose()) / (l * l);
            h -= hess_phi * f.alpha[i];
        }
        add_joint_block(&mut k, &b, &h);
        add_rotation_block(&mut k, &b, &(u * leg_forces[i]));
        add_rotation_block(&mut k, &b, &f.legs[i]);
    }
    for (x, force) in &f.at[..f.count] {
        add_rotation_block(&mut k, x, force);
    }
    let k = (k + k.transpose()) * 0.5;
    k.iter().all(|v| v.is_finite()).then_some(Statics { leg_forces, geometric_stiffness: k })
}
