//! The legs: stiffness (constant or from a cylinder), damping, stroke and bodies
//! (validated), and their state at a pose — joint positions, lengths, unit wrenches.

use crate::error::{Error, Result, finite};
use crate::math::{Mat6, Vec3, Wrench};
use crate::platform::Platform;
use crate::platform::actuator::Actuator;
use crate::pose::Pose;
use crate::screw::skew;

/// The axial stiffness of the legs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LegStiffness {
    /// A constant `kᵢ` per leg, N/m (the paper's).
    Constant([f64; 6]),
    /// `k(L)` from the fluid columns of a cylinder ([`Actuator`]), the same for every leg.
    Actuator(Actuator),
}

/// The axial viscous damping of the legs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LegDamping {
    /// A constant `δᵢ` per leg, N s/m.
    Viscous([f64; 6]),
    /// `δᵢ = ξ·kᵢ(L)` at each pose, `ξ` in s: proportional damping whatever the stiffness.
    Xi(f64),
}

/// Leg stiffness, damping, stroke and mass, validated: built by [`Legs::new`] and changed
/// by the `with_*` methods, which check the new values, so a `Legs` is always valid.
///
/// ```compile_fail,E0451
/// // the fields are private: no struct literal, no assignment around the checks
/// let legs = stewart_vib::Legs { stiffness: [-1.0; 6], damping: [0.0; 6], length_min: None, length_max: None };
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Legs {
    /// Axial stiffness, N/m.
    pub(crate) stiffness: LegStiffness,
    /// Axial damping.
    pub(crate) damping: LegDamping,
    /// Shortest allowed leg length, m.
    pub(crate) length_min: Option<f64>,
    /// Longest allowed leg length, m.
    pub(crate) length_max: Option<f64>,
    /// The legs' bodies (`None`: massless legs, the paper's).
    pub(crate) mass: Option<LegMass>,
    /// The largest axial force each actuator holds, N (`None`: no limit).
    pub(crate) force_max: Option<[f64; 6]>,
}

impl Legs {
    /// Validated legs of constant stiffness `kᵢ` (N/m, > 0) and damping `δᵢ` (N s/m, ≥ 0),
    /// massless, with an optional stroke.
    pub fn new(
        stiffness: [f64; 6],
        damping: [f64; 6],
        length_min: Option<f64>,
        length_max: Option<f64>,
    ) -> Result<Self> {
        Legs {
            stiffness: LegStiffness::Constant(stiffness),
            damping: LegDamping::Viscous(damping),
            length_min,
            length_max,
            mass: None,
            force_max: None,
        }
        .validated()
    }

    fn validated(self) -> Result<Self> {
        match &self.stiffness {
            LegStiffness::Constant(stiffness) => {
                for (i, &k) in stiffness.iter().enumerate() {
                    let f = format!("legs.stiffness[{i}]");
                    finite(&f, k)?;
                    if k <= 0.0 {
                        return Err(Error::invalid(f, k, "must be > 0 N/m"));
                    }
                }
            }
            LegStiffness::Actuator(_) => {
                if self.length_min.is_none() || self.length_max.is_none() {
                    return Err(Error::invalid(
                        "legs.actuator",
                        format!("legs.length_min {:?}, legs.length_max {:?}", self.length_min, self.length_max),
                        "needs both legs.length_min and legs.length_max: the chambers' volumes are measured from the stroke's ends",
                    ));
                }
            }
        }
        match &self.damping {
            LegDamping::Viscous(damping) => {
                for (i, &d) in damping.iter().enumerate() {
                    let f = format!("legs.damping[{i}]");
                    finite(&f, d)?;
                    if d < 0.0 {
                        return Err(Error::invalid(f, d, "must be >= 0 N s/m"));
                    }
                }
            }
            LegDamping::Xi(xi) => {
                finite("legs.xi", *xi)?;
                if *xi < 0.0 {
                    return Err(Error::invalid("legs.xi", xi, "must be >= 0 s"));
                }
            }
        }
        if let Some(l) = self.length_min {
            finite("legs.length_min", l)?;
            if l < 0.0 {
                return Err(Error::invalid("legs.length_min", l, "must be >= 0 m"));
            }
        }
        if let Some(l) = self.length_max {
            finite("legs.length_max", l)?;
            if l <= 0.0 {
                return Err(Error::invalid("legs.length_max", l, "must be > 0 m"));
            }
        }
        if let (Some(a), Some(b)) = (self.length_min, self.length_max)
            && a >= b
        {
            return Err(Error::invalid(
                "legs.length_min",
                format!("{a} >= legs.length_max {b}"),
                "must be < legs.length_max",
            ));
        }
        if let Some(f) = &self.force_max {
            for (i, &v) in f.iter().enumerate() {
                let field = format!("legs.force_max[{i}]");
                finite(&field, v)?;
                if v <= 0.0 {
                    return Err(Error::invalid(field, v, "must be > 0 N"));
                }
            }
        }
        if let (Some(mass), Some(l)) = (&self.mass, self.length_min) {
            for (side, body) in [("lower", &mass.lower), ("upper", &mass.upper)] {
                for (i, &c) in body.com.iter().enumerate() {
                    if c > l {
                        return Err(Error::invalid(
                            format!("legs.mass.{side}.com[{i}]"),
                            format!("{c} m"),
                            format!("must be within the leg at every reachable pose: at most legs.length_min {l} m"),
                        ));
                    }
                }
            }
        }
        Ok(self)
    }

    /// The constant axial stiffness `kᵢ` of each leg, N/m (> 0); `None` when it depends on
    /// the length ([`Legs::actuator`], see [`Legs::stiffness_at`]).
    pub fn stiffness(&self) -> Option<&[f64; 6]> {
        match &self.stiffness {
            LegStiffness::Constant(k) => Some(k),
            LegStiffness::Actuator(_) => None,
        }
    }

    /// How the stiffness is given.
    pub fn stiffness_model(&self) -> &LegStiffness {
        &self.stiffness
    }

    /// The cylinder that makes `k(L)`, if the stiffness is its.
    pub fn actuator(&self) -> Option<&Actuator> {
        match &self.stiffness {
            LegStiffness::Constant(_) => None,
            LegStiffness::Actuator(a) => Some(a),
        }
    }

    /// The constant viscous damping `δᵢ` of each leg, N s/m (≥ 0); `None` when it is given
    /// as `ξ` ([`Legs::xi`], see [`Legs::damping_at`]).
    pub fn damping(&self) -> Option<&[f64; 6]> {
        match &self.damping {
            LegDamping::Viscous(d) => Some(d),
            LegDamping::Xi(_) => None,
        }
    }

    /// How the damping is given.
    pub fn damping_model(&self) -> &LegDamping {
        &self.damping
    }

    /// `ξ`, s, when the damping is given as `δᵢ = ξ·kᵢ`.
    pub fn xi(&self) -> Option<f64> {
        match self.damping {
            LegDamping::Viscous(_) => None,
            LegDamping::Xi(xi) => Some(xi),
        }
    }

    /// The legs' bodies (`None`: massless).
    pub fn mass(&self) -> Option<&LegMass> {
        self.mass.as_ref()
    }

    /// Shortest allowed leg length, m (`None`: no lower stroke limit).
    pub fn length_min(&self) -> Option<f64> {
        self.length_min
    }

    /// Longest allowed leg length, m (`None`: no upper stroke limit).
    pub fn length_max(&self) -> Option<f64> {
        self.length_max
    }

    /// The axial stiffness of each leg at these lengths (m, inside the stroke), N/m.
    pub fn stiffness_at(&self, lengths: &[f64; 6]) -> [f64; 6] {
        match &self.stiffness {
            LegStiffness::Constant(k) => *k,
            LegStiffness::Actuator(a) => {
                let (lo, hi) = (self.length_min.unwrap_or(0.0), self.length_max.unwrap_or(0.0));
                lengths.map(|l| a.stiffness(l, lo, hi))
            }
        }
    }

    /// The axial damping `δᵢ` of each leg given its stiffness `kᵢ` at the pose, N s/m.
    pub fn damping_for(&self, stiffness: &[f64; 6]) -> [f64; 6] {
        match self.damping {
            LegDamping::Viscous(d) => d,
            LegDamping::Xi(xi) => stiffness.map(|k| xi * k),
        }
    }

    /// These legs with constant stiffnesses, N/m, validated as [`Legs::new`] does.
    pub fn with_stiffness(&self, stiffness: [f64; 6]) -> Result<Self> {
        Legs { stiffness: LegStiffness::Constant(stiffness), ..self.clone() }.validated()
    }

    /// These legs with their stiffness from a cylinder's fluid columns (needs the stroke).
    pub fn with_actuator(&self, actuator: Actuator) -> Result<Self> {
        Legs { stiffness: LegStiffness::Actuator(actuator), ..self.clone() }.validated()
    }

    /// These legs with constant dampings, N s/m, validated as [`Legs::new`] does.
    pub fn with_damping(&self, damping: [f64; 6]) -> Result<Self> {
        Legs { damping: LegDamping::Viscous(damping), ..self.clone() }.validated()
    }

    /// These legs with the damping `δᵢ = ξ·kᵢ` (ξ in s, ≥ 0) at every pose.
    pub fn with_xi(&self, xi: f64) -> Result<Self> {
        Legs { damping: LegDamping::Xi(xi), ..self.clone() }.validated()
    }

    /// These legs with another stroke, m, validated as [`Legs::new`] does.
    pub fn with_stroke(&self, length_min: Option<f64>, length_max: Option<f64>) -> Result<Self> {
        Legs { length_min, length_max, ..self.clone() }.validated()
    }

    /// The largest axial force each actuator holds, N, either sign (`None`: no limit).
    pub fn force_max(&self) -> Option<&[f64; 6]> {
        self.force_max.as_ref()
    }

    /// These legs with actuator force limits, N (`> 0`; `None`: no limit). A loaded pose
    /// whose statics need more than a leg's limit is not reachable.
    pub fn with_force_max(&self, force_max: Option<[f64; 6]>) -> Result<Self> {
        Legs { force_max, ..self.clone() }.validated()
    }

    /// Whether a leg force (N, either sign) is beyond leg `i`'s limit.
    pub(crate) fn overloaded(&self, i: usize, force: f64) -> bool {
        self.force_max.is_some_and(|f| force.abs() > f[i])
    }

    /// These legs with bodies (`None`: massless), validated (centres within the stroke).
    pub fn with_mass(&self, mass: Option<LegMass>) -> Result<Self> {
        Legs { mass, ..self.clone() }.validated()
    }

    /// `ξ = δ/k` when it is the same for every leg at every pose: given as `xi`, or constant
    /// `δᵢ` and `kᵢ` in the same ratio (relative tolerance `1e-12`). The legs' part of the
    /// paper's proportional case `D = ξK` ([`Platform::proportional_xi`] adds the joints').
    pub fn proportional_xi(&self) -> Option<f64> {
        match (&self.stiffness, &self.damping) {
            (_, LegDamping::Xi(xi)) => Some(*xi),
            (LegStiffness::Constant(k), LegDamping::Viscous(d)) => {
                let xi0 = d[0] / k[0];
                let same = (0..6).all(|i| {
                    let xi = d[i] / k[i];
                    (xi - xi0).abs() <= 1e-12 * xi0.abs().max(xi.abs())
                });
                same.then_some(xi0)
            }
            (LegStiffness::Actuator(_), LegDamping::Viscous(_)) => None,
        }
    }

    /// Whether a leg of this length is inside the stroke — and long enough
    /// ([`MIN_LEG_LENGTH`]) to have a direction: the one reachability rule.
    pub fn in_stroke(&self, length: f64) -> bool {
        length > MIN_LEG_LENGTH
            && self.length_min.is_none_or(|l| length >= l)
            && self.length_max.is_none_or(|l| length <= l)
    }

    /// The paper's legs: massless, of constant stiffness (the model the certificate and the
    /// closed forms are written for).
    pub fn is_ideal(&self) -> bool {
        self.mass.is_none_or(|m| m.is_zero()) && matches!(self.stiffness, LegStiffness::Constant(_))
    }
}

/// One rigid body of each leg, on the leg's axis, validated: mass (kg), the distance of its
/// centre of mass from its joint along the leg (m), and its transverse moment of inertia
/// about that centre (kg m²). Legs do not spin about their axis (universal joints at the
/// base), so the axial moment of inertia plays no part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegBody {
    mass: [f64; 6],
    com: [f64; 6],
    inertia: [f64; 6],
}

impl LegBody {
    /// A validated body per leg (`field`, `legs.mass.lower` or `legs.mass.upper`, names it in
    /// errors): every value finite and `≥ 0`.
    pub fn new(field: &str, mass: [f64; 6], com: [f64; 6], inertia: [f64; 6]) -> Result<Self> {
        for (name, values, unit) in [("mass", &mass, "kg"), ("com", &com, "m"), ("inertia", &inertia, "kg m²")] {
            for (i, &v) in values.iter().enumerate() {
                let f = format!("{field}.{name}[{i}]");
                finite(&f, v)?;
                if v < 0.0 {
                    return Err(Error::invalid(f, v, format!("must be >= 0 {unit}")));
                }
            }
        }
        Ok(LegBody { mass, com, inertia })
    }

    /// kg.
    pub fn mass(&self) -> &[f64; 6] {
        &self.mass
    }

    /// Distance of the centre of mass from the body's joint, m.
    pub fn com(&self) -> &[f64; 6] {
        &self.com
    }

    /// Transverse moment of inertia about the centre of mass, kg m².
    pub fn inertia(&self) -> &[f64; 6] {
        &self.inertia
    }
}

/// The two bodies of every leg: the lower one turns with the leg about the base joint (a
/// cylinder's housing), the upper one moves with the platform joint (its rod and piston).
///
/// Their kinetic energy in terms of the velocity `v_b` of the platform joint (`L` the leg's
/// length, `u` its unit vector, `P⊥ = I − uuᵀ`): the leg turns at `Ω = u × v_b / L`; the
/// lower centre, at `r₁` from the base joint, moves at `(r₁/L) P⊥ v_b`; the upper centre, at
/// `r₂` from the platform joint, at `uuᵀ v_b + (1 − r₂/L) P⊥ v_b`. So
/// `T = ½ v_bᵀ M_eff v_b` with `M_eff = m₂ uuᵀ + β P⊥`,
/// `β = (m₁r₁² + I₁ + I₂)/L² + m₂(1 − r₂/L)²`, and with `v_b = J_b s`, `J_b = [−[b]×, I₃]`,
/// each leg adds `J_bᵀ M_eff J_b` to `N`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegMass {
    /// The body on the base side.
    pub(crate) lower: LegBody,
    /// The body on the platform side.
    pub(crate) upper: LegBody,
}

impl LegMass {
    /// The two bodies of every leg.
    pub fn new(lower: LegBody, upper: LegBody) -> Self {
        LegMass { lower, upper }
    }

    /// The body on the base side.
    pub fn lower(&self) -> &LegBody {
        &self.lower
    }

    /// The body on the platform side.
    pub fn upper(&self) -> &LegBody {
        &self.upper
    }

    /// No mass and no inertia in any body: massless legs, exactly.
    pub fn is_zero(&self) -> bool {
        [&self.lower, &self.upper].iter().all(|b| b.mass.iter().chain(&b.inertia).all(|&v| v == 0.0))
    }

    /// `(α, β)` of leg `i` at length `l`: `M_eff = α uuᵀ + β (I − uuᵀ)`.
    pub(crate) fn effective(&self, i: usize, l: f64) -> (f64, f64) {
        let (lo, up) = (&self.lower, &self.upper);
        let s = 1.0 - up.com[i] / l;
        let beta = (lo.mass[i] * lo.com[i] * lo.com[i] + lo.inertia[i] + up.inertia[i]) / (l * l) + up.mass[i] * s * s;
        (up.mass[i], beta)
    }

    /// The first leg (1-based) and body whose centre of mass lies beyond the leg at these
    /// lengths, as an error naming the field.
    pub(crate) fn check_within(&self, lengths: &[f64; 6]) -> Result<()> {
        for (side, body) in [("lower", &self.lower), ("upper", &self.upper)] {
            for i in 0..6 {
                if body.com[i] > lengths[i] {
                    return Err(Error::invalid(
                        format!("legs.mass.{side}.com[{i}]"),
                        format!("{} m", body.com[i]),
                        format!("lies beyond leg {}, which is {} m long at this pose", i + 1, lengths[i]),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The legs' inertia `Σ J_bᵢᵀ M_eff,i J_bᵢ` (base frame) at a pose where the legs are
    /// `legs`: what they add to the payload's `N`.
    pub(crate) fn inertia_base(&self, legs: &LegState) -> Mat6 {
        let mut n = Mat6::zeros();
        for i in 0..6 {
            let l = legs.lengths[i];
            if l <= MIN_LEG_LENGTH || !l.is_finite() {
                continue;
            }
            let (alpha, beta) = self.effective(i, l);
            // J_bᵀ J_b is a unit point mass at b; J_bᵀ u is the leg's unit wrench w
            let b = legs.platform_joints[i];
            let bx = skew(&b);
            let mut point = Mat6::zeros();
            point.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-bx * bx));
            point.fixed_view_mut::<3, 3>(0, 3).copy_from(&bx);
            point.fixed_view_mut::<3, 3>(3, 0).copy_from(&bx.transpose());
            for r in 3..6 {
                point[(r, r)] = 1.0;
            }
            let w = legs.wrenches.column(i);
            n += point * beta;
            n.ger(alpha - beta, &w, &w, 1.0);
        }
        (n + n.transpose()) * 0.5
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
            // far poses: the squares overflow, not the length
            let l = match d.norm() {
                l if l.is_finite() => l,
                _ => crate::math::norm3_scaled(d.x, d.y, d.z),
            };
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
}
