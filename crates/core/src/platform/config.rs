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
    /// Joint stiffness and friction (frictionless, free joints without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<JointsFile>,
    /// The load: gravity and a constant force (an unloaded platform without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<LoadFile>,
}

/// `[load]`: gravity on every body and a constant force at a point of the platform.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct LoadFile {
    /// m/s², base frame (default none): acts on the payload and the legs' bodies.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::some_array")]
    pub gravity: Option<[f64; 3]>,
    /// N, base frame, constant in size and direction (default none).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::some_array")]
    pub force: Option<[f64; 3]>,
    /// m, platform frame: where `force` acts (default: the payload's centre of mass).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::some_array")]
    pub point: Option<[f64; 3]>,
    /// N m, base frame: must be zero (a constant torque is not a conservative load).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::some_array")]
    pub torque: Option<[f64; 3]>,
}

/// `[geometry]`: either `base_joints` + `platform_joints`, or `[geometry.symmetric]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct GeometryFile {
    /// Six base joints `aᵢ` in the base frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::some_points")]
    pub base_joints: Option<Vec<[f64; 3]>>,
    /// Six platform joints `bᵢᴾ` in the platform frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::some_points")]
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
    #[serde(deserialize_with = "exact::array")]
    pub com: [f64; 3],
    /// Inertia about the centre of mass, platform axes, kg m².
    #[serde(deserialize_with = "exact::matrix")]
    pub inertia: [[f64; 3]; 3],
}

/// One number for every leg, or six.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged, expecting = "one number for every leg, or a list of 6 numbers")]
pub enum PerLeg {
    /// The same value for every leg.
    One(f64),
    /// One value per leg.
    Each(Vec<f64>),
}

/// `[legs]`. The stiffness is either `stiffness` (constant) or `[legs.actuator]` (fluid
/// columns, `k(L)`); the damping either `damping` (δ, N s/m) or `xi` (s, `δᵢ = ξ·kᵢ(L)` at
/// each pose).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LegsFile {
    /// Axial stiffness `kᵢ`, N/m (absent when `actuator` is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<PerLeg>,
    /// Viscous damping `δᵢ`, N s/m (absent when `xi` is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<PerLeg>,
    /// `ξ = δ/k`, s: the damping of every leg proportional to its stiffness at each pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xi: Option<f64>,
    /// Shortest leg length allowed, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_min: Option<f64>,
    /// Longest leg length allowed, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_max: Option<f64>,
    /// `[legs.mass]`: the legs' two bodies (massless legs without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<LegMassFile>,
    /// `[legs.actuator]`: the stiffness from the fluid columns, `k(L)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorFile>,
    /// The largest axial force each actuator can hold, N (either sign): a pose whose load
    /// needs more is not reachable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_max: Option<PerLeg>,
}

/// `[legs.mass]`: the lower body (turning with the leg about the base joint) and the upper
/// body (moving with the platform joint) of every leg.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LegMassFile {
    /// The body on the base side.
    pub lower: LegBodyFile,
    /// The body on the platform side.
    pub upper: LegBodyFile,
}

/// One body of a leg, on the leg's axis: each field one number for every leg, or six.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LegBodyFile {
    /// kg, ≥ 0.
    pub mass: PerLeg,
    /// Distance of its centre of mass from its joint (the base joint for `lower`, the
    /// platform joint for `upper`), along the leg, m.
    pub com: PerLeg,
    /// Transverse moment of inertia about its centre of mass, kg m².
    pub inertia: PerLeg,
}

/// `[legs.actuator]`: a double-acting cylinder whose oil columns make the leg's stiffness,
/// `k(L) = β(A₁²/V₁ + A₂²/V₂)`, `V₁ = V₁⁰ + A₁(L − L_min)`, `V₂ = V₂⁰ + A₂(L_max − L)`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ActuatorFile {
    /// β, Pa: the oil's bulk modulus (for a gas spring, n·p).
    pub bulk_modulus: f64,
    /// `[A₁, A₂]`, m²: chamber 1 lengthens the leg, chamber 2 shortens it.
    #[serde(deserialize_with = "exact::array")]
    pub areas: [f64; 2],
    /// `[V₁⁰, V₂⁰]`, m³: chamber 1's volume at `length_min`, chamber 2's at `length_max`.
    #[serde(deserialize_with = "exact::array")]
    pub dead_volumes: [f64; 2],
    /// `k_s`, N/m: a structural stiffness in series with the fluid's (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series_stiffness: Option<f64>,
}

/// `[joints]`: isotropic stiffness and viscous friction of the joints.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct JointsFile {
    /// The universal joints at the base (the leg's two bending axes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<JointFile>,
    /// The spherical joints at the platform (all three axes of the platform relative to the leg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform: Option<JointFile>,
}

/// One kind of joint: each field one number for every leg, or six.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JointFile {
    /// `k_θ`, N m/rad, ≥ 0.
    #[serde(default = "PerLeg::zero")]
    pub stiffness: PerLeg,
    /// `c_θ`, N m s/rad, ≥ 0.
    #[serde(default = "PerLeg::zero")]
    pub damping: PerLeg,
}

impl PerLeg {
    fn zero() -> Self {
        PerLeg::One(0.0)
    }
}

/// `[home]`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HomeFile {
    /// m, base frame.
    #[serde(deserialize_with = "exact::array")]
    pub position: [f64; 3],
    /// Roll, pitch, yaw in degrees, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
    #[serde(default, deserialize_with = "exact::array")]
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

/// Arrays of a fixed length read exactly: toml (1.2) fills a `[f64; N]` from the first `N`
/// values of a longer array and drops the rest, so that `com = [0, 0, 0.05, 1]` would pass as
/// `[0, 0, 0.05]`; here any other length is an error naming the key.
mod exact {
    use serde::Deserialize;
    use serde::de::{Deserializer, Error};

    /// The `N` numbers of `v`, or an error.
    fn numbers<E: Error, const N: usize>(v: Vec<f64>) -> Result<[f64; N], E> {
        let n = v.len();
        <[f64; N]>::try_from(v).map_err(|_| E::invalid_length(n, &format!("an array of {N} numbers").as_str()))
    }

    /// `[f64; N]`.
    pub(super) fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
        numbers(Vec::deserialize(d)?)
    }

    /// `Option<[f64; N]>` (`None` when the key is absent: with `#[serde(default)]`).
    pub(super) fn some_array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
        numbers(Vec::deserialize(d)?).map(Some)
    }

    /// `[[f64; 3]; 3]`.
    pub(super) fn matrix<'de, D: Deserializer<'de>>(d: D) -> Result<[[f64; 3]; 3], D::Error> {
        let rows: Vec<Vec<f64>> = Vec::deserialize(d)?;
        let n = rows.len();
        let rows = rows.into_iter().map(numbers).collect::<Result<Vec<[f64; 3]>, D::Error>>()?;
        <[[f64; 3]; 3]>::try_from(rows).map_err(|_| D::Error::invalid_length(n, &"3 rows of 3 numbers"))
    }

    /// `Option<Vec<[f64; 3]>>`: points, each of exactly 3 coordinates.
    pub(super) fn some_points<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 3]>>, D::Error> {
        let points: Vec<Vec<f64>> = Vec::deserialize(d)?;
        points.into_iter().map(numbers).collect::<Result<Vec<_>, _>>().map(Some)
    }
}
