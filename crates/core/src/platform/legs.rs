//! The legs: stiffness, damping and stroke (validated), and their state at a pose — joint
//! positions, lengths, unit wrenches, stiffness `K` and damping `D`.

use crate::error::{Error, Result, finite};
use crate::math::{Mat6, Vec3, Wrench};
use crate::platform::Platform;
use crate::pose::Pose;

/// Leg stiffness, damping and stroke, validated: built by [`Legs::new`] and changed by the
/// `with_*` methods, which check the new values, so a `Legs` is always valid.
///
/// ```compile_fail,E0451
/// // the fields are private: no struct literal, no assignment around the checks
/// let legs = stewart_vib::Legs { stiffness: [-1.0; 6], damping: [0.0; 6], length_min: None, length_max: None };
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Legs {
    /// Axial stiffness `kᵢ` of each leg, N/m, > 0.
    pub(crate) stiffness: [f64; 6],
    /// Viscous damping `δᵢ` of each leg, N s/m, ≥ 0.
    pub(crate) damping: [f64; 6],
    /// Shortest allowed leg length, m.
    pub(crate) length_min: Option<f64>,
    /// Longest allowed leg length, m.
    pub(crate) length_max: Option<f64>,
}

impl Legs {
    /// Validated legs.
    pub fn new(
        stiffness: [f64; 6],
        damping: [f64; 6],
        length_min: Option<f64>,
        length_max: Option<f64>,
    ) -> Result<Self> {
        for (i, &k) in stiffness.iter().enumerate() {
            let f = format!("legs.stiffness[{i}]");
            finite(&f, k)?;
            if k <= 0.0 {
                return Err(Error::invalid(f, k, "must be > 0 N/m"));
            }
        }
        for (i, &d) in damping.iter().enumerate() {
            let f = format!("legs.damping[{i}]");
            finite(&f, d)?;
            if d < 0.0 {
                return Err(Error::invalid(f, d, "must be >= 0 N s/m"));
            }
        }
        if let Some(l) = length_min {
            finite("legs.length_min", l)?;
            if l < 0.0 {
                return Err(Error::invalid("legs.length_min", l, "must be >= 0 m"));
            }
        }
        if let Some(l) = length_max {
            finite("legs.length_max", l)?;
            if l <= 0.0 {
                return Err(Error::invalid("legs.length_max", l, "must be > 0 m"));
            }
        }
        if let (Some(a), Some(b)) = (length_min, length_max)
            && a >= b
        {
            return Err(Error::invalid(
                "legs.length_min",
                format!("{a} >= legs.length_max {b}"),
                "must be < legs.length_max",
            ));
        }
        Ok(Legs { stiffness, damping, length_min, length_max })
    }

    /// Axial stiffness `kᵢ` of each leg, N/m (> 0).
    pub fn stiffness(&self) -> &[f64; 6] {
        &self.stiffness
    }

    /// Viscous damping `δᵢ` of each leg, N s/m (≥ 0).
    pub fn damping(&self) -> &[f64; 6] {
        &self.damping
    }

    /// Shortest allowed leg length, m (`None`: no lower stroke limit).
    pub fn length_min(&self) -> Option<f64> {
        self.length_min
    }

    /// Longest allowed leg length, m (`None`: no upper stroke limit).
    pub fn length_max(&self) -> Option<f64> {
        self.length_max
    }

    /// These legs with other stiffnesses, N/m, validated as [`Legs::new`] does.
    pub fn with_stiffness(&self, stiffness: [f64; 6]) -> Result<Self> {
        Legs::new(stiffness, self.damping, self.length_min, self.length_max)
    }

    /// These legs with other dampings, N s/m, validated as [`Legs::new`] does.
    pub fn with_damping(&self, damping: [f64; 6]) -> Result<Self> {
        Legs::new(self.stiffness, damping, self.length_min, self.length_max)
    }

    /// These legs with another stroke, m, validated as [`Legs::new`] does.
    pub fn with_stroke(&self, length_min: Option<f64>, length_max: Option<f64>) -> Result<Self> {
        Legs::new(self.stiffness, self.damping, length_min, length_max)
    }

    /// `ξ = δ/k` when it is the same for every leg (relative tolerance `1e-12`): the paper's
    /// proportional case `D = ξK`. `None` otherwise.
    pub fn proportional_xi(&self) -> Option<f64> {
        let xi0 = self.damping[0] / self.stiffness[0];
        let same = (0..6).all(|i| {
            let xi = self.damping[i] / self.stiffness[i];
            (xi - xi0).abs() <= 1e-12 * xi0.abs().max(xi.abs())
        });
        same.then_some(xi0)
    }

    /// Whether a leg of this length is inside the stroke — and long enough
    /// ([`MIN_LEG_LENGTH`]) to have a direction: the one reachability rule.
    pub fn in_stroke(&self, length: f64) -> bool {
        length > MIN_LEG_LENGTH
            && self.length_min.is_none_or(|l| length >= l)
            && self.length_max.is_none_or(|l| length <= l)
    }
}

/// The legs at one pose, everything in the base frame.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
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

    /// Stiffness `K = Σ kᵢ wᵢ wᵢᵀ` at a pose, base frame (N/m, N, N m/rad blocks); in any
    /// frame, [`Platform::matrices`].
    pub fn stiffness_base(&self, pose: &Pose) -> Mat6 {
        self.legs_at(pose).weighted_gram(&self.legs.stiffness)
    }

    /// Damping `D = Σ δᵢ wᵢ wᵢᵀ` at a pose, base frame.
    pub fn damping_base(&self, pose: &Pose) -> Mat6 {
        self.legs_at(pose).weighted_gram(&self.legs.damping)
    }

    /// Inertia `N` of the payload at a pose, base frame ([`crate::Payload::inertia_base`]).
    pub fn inertia_base(&self, pose: &Pose) -> Mat6 {
        self.payload.inertia_base(pose)
    }
}
