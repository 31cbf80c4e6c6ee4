//! The platform file (TOML, or JSON with the same fields): its serde shape. Validation and
//! normalisation live in [`crate::platform`].

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, finite};
use crate::math::Vec3;

/// The whole platform file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlatformFile {
    /// A name for reports and file metadata.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Joint positions, explicit or generated.
    pub geometry: GeometryFile,
    /// The moving platform with what it carries.
    pub payload: PayloadFile,
    /// Leg stiffness, damping and stroke.
    pub legs: LegsFile,
    /// The home pose (unnamed grid axes stay here). Defaults to the origin, level.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home: Option<HomeFile>,
}

/// `[geometry]`: either `base_joints` + `platform_joints`, or `[geometry.symmetric]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct GeometryFile {
    /// Six base joints `aᵢ` in the base frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_joints: Option<Vec<[f64; 3]>>,
    /// Six platform joints `bᵢᴾ` in the platform frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform_joints: Option<Vec<[f64; 3]>>,
    /// The symmetric 6-6 generator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symmetric: Option<SymmetricFile>,
}

/// `[geometry.symmetric]`: base pair `k` at `120k° ± base_gap/2`, its legs going to the
/// platform joints at `120k° ± (60° − platform_gap/2)`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SymmetricFile {
    /// Radius of the base joint circle, m.
    pub base_radius: f64,
    /// Radius of the platform joint circle, m.
    pub platform_radius: f64,
    /// Angle between the two joints of a base pair, degrees.
    pub base_gap_deg: f64,
    /// Angle between the two joints of a platform pair, degrees.
    pub platform_gap_deg: f64,
}

/// `[payload]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PayloadFile {
    /// kg.
    pub mass: f64,
    /// Centre of mass in the platform frame, m.
    pub com: [f64; 3],
    /// Inertia about the centre of mass, platform axes, kg m².
    pub inertia: [[f64; 3]; 3],
}

/// One number for every leg, or six.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum PerLeg {
    /// The same value for every leg.
    One(f64),
    /// One value per leg.
    Each(Vec<f64>),
}

/// `[legs]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LegsFile {
    /// Axial stiffness `kᵢ`, N/m.
    pub stiffness: PerLeg,
    /// Viscous damping `δᵢ`, N s/m.
    pub damping: PerLeg,
    /// Shortest leg length allowed, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_min: Option<f64>,
    /// Longest leg length allowed, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_max: Option<f64>,
}

/// `[home]`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HomeFile {
    /// m, base frame.
    pub position: [f64; 3],
    /// Roll, pitch, yaw in degrees, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

impl SymmetricFile {
    /// The joints: leg `2k` joins the base joint at `120k° − g_b/2` to the platform joint at
    /// `120k° − (60° − g_p/2)`, leg `2k+1` joins `120k° + g_b/2` to `120k° + (60° − g_p/2)`.
    pub fn joints(&self) -> Result<([Vec3; 6], [Vec3; 6])> {
        let f = [
            ("geometry.symmetric.base_radius", self.base_radius),
            ("geometry.symmetric.platform_radius", self.platform_radius),
            ("geometry.symmetric.base_gap_deg", self.base_gap_deg),
            ("geometry.symmetric.platform_gap_deg", self.platform_gap_deg),
        ];
        for (n, v) in f {
            finite(n, v)?;
        }
        for (n, v) in &f[..2] {
            if *v <= 0.0 {
                return Err(Error::invalid(*n, v, "must be > 0 m"));
            }
        }
        for (n, v) in &f[2..] {
            if !(0.0..120.0).contains(v) {
                return Err(Error::invalid(*n, v, "must be in [0, 120) degrees"));
            }
        }
        let at = |r: f64, deg: f64| {
            let t = deg.to_radians();
            Vec3::new(r * t.cos(), r * t.sin(), 0.0)
        };
        let mut a = [Vec3::zeros(); 6];
        let mut b = [Vec3::zeros(); 6];
        for k in 0..3 {
            let c = 120.0 * k as f64;
            let half_b = self.base_gap_deg / 2.0;
            let half_p = 60.0 - self.platform_gap_deg / 2.0;
            a[2 * k] = at(self.base_radius, c - half_b);
            a[2 * k + 1] = at(self.base_radius, c + half_b);
            b[2 * k] = at(self.platform_radius, c - half_p);
            b[2 * k + 1] = at(self.platform_radius, c + half_p);
        }
        Ok((a, b))
    }
}
