//! Screw vocabulary: skew matrices, the axis, pitch and point of a twist, the reciprocal
//! product. Order `(ω; v)`.

use crate::math::{Mat3, Screw, Vec3};

/// `[a]×`, the matrix with `[a]× x = a × x`.
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The reciprocal product `ω₁·v₂ + v₁·ω₂ = s₁ᵀ Q₀ s₂` (zero for reciprocal screws).
pub fn reciprocal_product(a: &Screw, b: &Screw) -> f64 {
    a.fixed_rows::<3>(0).dot(&b.fixed_rows::<3>(3)) + a.fixed_rows::<3>(3).dot(&b.fixed_rows::<3>(0))
}

/// The geometry of a twist `s = (ω; v)`: its axis, pitch and magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct ScrewAxis {
    /// Unit direction of the axis (of `ω`, or of `v` for a pure translation).
    pub direction: Vec3,
    /// The point of the axis nearest the frame's origin, `ω × v / |ω|²` (m); the origin for
    /// a pure translation, whose axis is only a direction.
    pub point: Vec3,
    /// Pitch `h = ω·v / ω·ω` (m/rad); `f64::INFINITY` for a pure translation.
    pub pitch: f64,
    /// `|ω|`, or `|v|` for a pure translation.
    pub magnitude: f64,
}

/// Axis, pitch and point of a twist. `None` for the zero twist.
///
/// A twist whose `|ω|` is below `1e-12 · |v|` (with `v` in m, `ω` in rad, at the scale of
/// a platform) is treated as a pure translation: pitch `∞`.
///
/// ```
/// use stewart_vib::{screw_axis, Screw};
/// // rotation about the z axis through (1, 0, 0) with pitch 0.5 m/rad
/// let s = Screw::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.5);
/// let a = screw_axis(&s).unwrap();
/// assert!((a.pitch - 0.5).abs() < 1e-15);
/// assert!((a.point - nalgebra::Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
/// ```
pub fn screw_axis(s: &Screw) -> Option<ScrewAxis> {
    let w: Vec3 = s.fixed_rows::<3>(0).into();
    let v: Vec3 = s.fixed_rows::<3>(3).into();
    let wn = w.norm();
    let vn = v.norm();
    if wn == 0.0 && vn == 0.0 {
        return None;
    }
    if wn <= 1e-12 * vn {
        return Some(ScrewAxis { direction: v / vn, point: Vec3::zeros(), pitch: f64::INFINITY, magnitude: vn });
    }
    let w2 = wn * wn;
    Some(ScrewAxis { direction: w / wn, point: w.cross(&v) / w2, pitch: w.dot(&v) / w2, magnitude: wn })
}
