//! The pose of the moving platform.

use crate::error::{Error, Result, finite};
use crate::math::{Rot3, Vec3};

/// The six coordinates of a pose, in the order of [`Pose::to_array_rad`] and of a grid's
/// pose ids: `x, y, z` (m), `roll, pitch, yaw` (rad in a [`Pose`], degrees in a grid and in
/// the pose columns of a map).
pub const AXES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// Position `p` of the platform frame's origin in the base frame (m) and orientation
/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (rad). A point `bᴾ` given in the platform frame sits
/// at `p + R bᴾ` in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Origin of the platform frame in the base frame, m.
    pub position: Vec3,
    /// Axes of the platform frame in the base frame.
    pub rotation: Rot3,
}

impl Pose {
    /// From `x, y, z` (m) and `roll, pitch, yaw` (rad), `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
    ///
    /// ```
    /// let p = stewart_vib::Pose::from_xyz_rpy(0.0, 0.0, 0.6, 0.0, 0.0, std::f64::consts::FRAC_PI_2);
    /// let b = p.transform_point(&nalgebra::Vector3::x());
    /// assert!((b - nalgebra::Vector3::new(0.0, 1.0, 0.6)).norm() < 1e-15);
    /// ```
    pub fn from_xyz_rpy(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Self {
        Pose { position: Vec3::new(x, y, z), rotation: rotation_rpy(roll, pitch, yaw) }
    }

    /// From `x, y, z` (m) and `roll, pitch, yaw` in degrees: [`Pose::from_xyz_rpy`] with
    /// the angles converted.
    ///
    /// ```
    /// use stewart_vib::Pose;
    /// let a = Pose::from_xyz_rpy_deg(0.0, 0.0, 0.6, 0.0, 0.0, 90.0);
    /// let b = Pose::from_xyz_rpy(0.0, 0.0, 0.6, 0.0, 0.0, std::f64::consts::FRAC_PI_2);
    /// assert_eq!(a, b);
    /// ```
    pub fn from_xyz_rpy_deg(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Self {
        Self::from_xyz_rpy(x, y, z, roll.to_radians(), pitch.to_radians(), yaw.to_radians())
    }

    /// From `[x, y, z, roll, pitch, yaw]` (m, rad); error on a non-finite entry.
    pub fn try_from_array_rad(a: [f64; 6]) -> Result<Self> {
        for (n, v) in AXES.iter().zip(a) {
            finite(&format!("pose {n}"), v)?;
        }
        Ok(Self::from_xyz_rpy(a[0], a[1], a[2], a[3], a[4], a[5]))
    }

    /// From `[x, y, z, roll, pitch, yaw]` in m and degrees: a map's pose columns and a
    /// grid's axes.
    pub fn from_array_deg(c: &[f64; 6]) -> Self {
        Self::from_xyz_rpy_deg(c[0], c[1], c[2], c[3], c[4], c[5])
    }

    /// `[x, y, z, roll, pitch, yaw]` in m and degrees (a map's pose columns):
    /// [`Pose::to_array_rad`] with the angles converted.
    pub fn to_array_deg(&self) -> [f64; 6] {
        let a = self.to_array_rad();
        [a[0], a[1], a[2], a[3].to_degrees(), a[4].to_degrees(), a[5].to_degrees()]
    }

    /// `[x, y, z, roll, pitch, yaw]` (m, rad). Roll/pitch/yaw are nalgebra's `euler_angles`
    /// (pitch in `[−π/2, π/2]`).
    pub fn to_array_rad(&self) -> [f64; 6] {
        let (r, p, y) = self.rotation.euler_angles();
        [self.position.x, self.position.y, self.position.z, r, p, y]
    }

    /// A point given in the platform frame, in the base frame: `p + R bᴾ`.
    pub fn transform_point(&self, b: &Vec3) -> Vec3 {
        self.position + self.rotation * b
    }

    /// Error unless position and rotation are finite.
    pub fn validate(&self) -> Result<()> {
        if self.position.iter().chain(self.rotation.matrix().iter()).all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(Error::invalid("pose", format!("{:?}", self.to_array_rad()), "must be finite"))
        }
    }
}

/// `Rz(yaw)·Ry(pitch)·Rx(roll)`: nalgebra's `Rotation3::from_euler_angles`, the same
/// bits (tested), with no `sin_cos` call for a zero angle (most grids hold some angles at
/// zero: two of three calls saved on them).
fn rotation_rpy(roll: f64, pitch: f64, yaw: f64) -> Rot3 {
    // sin(±0) = ±0 and cos(±0) = 1 exactly
    let sin_cos = |a: f64| if a == 0.0 { (a, 1.0) } else { a.sin_cos() };
    let ((sr, cr), (sp, cp), (sy, cy)) = (sin_cos(roll), sin_cos(pitch), sin_cos(yaw));
    Rot3::from_matrix_unchecked(crate::math::Mat3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    ))
}

impl Default for Pose {
    fn default() -> Self {
        Pose { position: Vec3::zeros(), rotation: Rot3::identity() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same bits as nalgebra's `from_euler_angles`, zero angles (of either sign)
    /// included.
    #[test]
    fn rotation_is_nalgebras_euler_angles() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            match x % 5 {
                0 => 0.0,
                1 => -0.0,
                _ => (x >> 11) as f64 / (1u64 << 53) as f64 * 8.0 - 4.0,
            }
        };
        for _ in 0..20_000 {
            let (r, p, y) = (next(), next(), next());
            let ours = rotation_rpy(r, p, y);
            let theirs = Rot3::from_euler_angles(r, p, y);
            let bits = |m: &Rot3| m.matrix().map(f64::to_bits);
            assert_eq!(bits(&ours), bits(&theirs), "roll {r} pitch {p} yaw {y}");
        }
    }
}
