//! The vocabulary shared by every module: fixed-size nalgebra aliases.
//!
//! Screws (twists) are `(ω; v)`, angular part first, `v` the velocity of the point at the
//! frame's origin; wrenches are `(M; F)`, moment first. `Wᵀ s` is work.

use nalgebra as na;

/// A 3-vector (m, rad/s, …: the unit is stated where it is used).
pub type Vec3 = na::Vector3<f64>;
/// A 3×3 matrix.
pub type Mat3 = na::Matrix3<f64>;
/// A screw (twist) `(ω; v)`: angular part first.
pub type Screw = na::Vector6<f64>;
/// A wrench `(M; F)`: moment first.
pub type Wrench = na::Vector6<f64>;
/// A 6×6 matrix acting on screws (stiffness, damping, inertia).
pub type Mat6 = na::Matrix6<f64>;
/// A rotation matrix.
pub type Rot3 = na::Rotation3<f64>;
/// A complex number (the same type faer and nalgebra use).
pub type Complex = na::Complex<f64>;

/// `Q₀ = [[0, I], [I, 0]]`: `aᵀ Q₀ b` is the reciprocal product of two screws.
pub fn q0() -> Mat6 {
    let mut q = Mat6::zeros();
    for i in 0..3 {
        q[(i, i + 3)] = 1.0;
        q[(i + 3, i)] = 1.0;
    }
    q
}

/// Symmetric part `(M + Mᵀ)/2`, to remove round-off asymmetry before a symmetric solver.
pub fn symmetrize(m: &Mat6) -> Mat6 {
    (m + m.transpose()) * 0.5
}

/// `|(x, y, z)|` of finite components whose squares overflow: scaled by the largest
/// component (for when the plain `√(x² + y² + z²)` is infinite; infinite only if the norm
/// itself exceeds the largest double).
pub(crate) fn norm3_scaled(x: f64, y: f64, z: f64) -> f64 {
    let m = x.abs().max(y.abs()).max(z.abs());
    if m == 0.0 || !m.is_finite() {
        return (x * x + y * y + z * z).sqrt();
    }
    let (a, b, c) = (x / m, y / m, z / m);
    m * (a * a + b * b + c * c).sqrt()
}
