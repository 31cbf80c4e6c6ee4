//! The model's inputs, validated on construction: the platform (joints, home pose) in this
//! file, the payload and the legs in theirs, the platform file's shape in `config`.

use std::path::Path;

pub(crate) mod actuator;
pub(crate) mod config;
pub(crate) mod joints;
pub(crate) mod legs;
pub(crate) mod load;
pub(crate) mod payload;

use crate::error::{Error, Result, finite};
use crate::math::Mat6;
use crate::math::{Mat3, Vec3};
use crate::pose::Pose;
pub use actuator::Actuator;
use config::{
    ActuatorFile, GeometryFile, HomeFile, JointFile, JointsFile, LegBodyFile, LegMassFile, LegsFile, LoadFile,
    PayloadFile, PerLeg, PlatformFile, SymmetricFile,
};
pub use joints::{Joint, Joints};
pub use legs::{LegBody, LegDamping, LegMass, LegState, LegStiffness, Legs, MIN_LEG_LENGTH};
pub use load::Load;
pub use payload::Payload;

/// A Stewart platform: six legs `aᵢ → bᵢ`, a rigid payload, a home pose — validated as a
/// whole: built by [`Platform::new`] or from a platform file, and changed only by the
/// `with_*` methods, which check the result again (a new stroke or geometry must still
/// hold the platform at home).
///
/// ```compile_fail,E0616
/// let mut platform = stewart_vib::Platform::default();
/// platform.legs = platform.legs().with_stroke(Some(5.0), None).unwrap(); // private: use `with_legs`
/// ```
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::struct_field_names, reason = "`platform_joints` is the platform file's name for them")]
pub struct Platform {
    /// For reports and metadata.
    pub(crate) name: String,
    /// Base joints `aᵢ`, base frame, m.
    pub(crate) base_joints: [Vec3; 6],
    /// Platform joints `bᵢᴾ`, platform frame, m.
    pub(crate) platform_joints: [Vec3; 6],
    /// The moving body.
    pub(crate) payload: Payload,
    /// The six legs.
    pub(crate) legs: Legs,
    /// Home pose: unnamed grid axes stay here.
    pub(crate) home: Pose,
    /// Joint stiffness and friction (free joints by default).
    pub(crate) joints: Joints,
    /// The load it carries (`None`: unloaded, the paper's unstressed equilibrium).
    pub(crate) load: Option<Load>,
}

/// The model's matrices at one pose in the base frame, and the legs' values there: the one
/// place `K`, `D` and `N` are assembled (the analysis, the home check and the certificate's
/// model read them from here; the fast kernel is tested against them).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct BaseModel {
    pub(crate) legs: LegState,
    /// `kᵢ` at the pose, N/m.
    pub(crate) leg_stiffness: [f64; 6],
    /// `δᵢ` at the pose, N s/m.
    pub(crate) leg_damping: [f64; 6],
    /// `K`: legs and joints, and the load's geometric stiffness when the platform is loaded.
    pub(crate) stiffness: Mat6,
    /// The legs' and joints' part of `K` (all of it without a load).
    pub(crate) stiffness_elastic: Mat6,
    /// With a non-zero load: its statics (`None` inside where the legs cannot hold it).
    #[allow(clippy::option_option, reason = "no load, and a load the legs cannot hold, are two different answers")]
    pub(crate) statics: Option<Option<crate::analysis::statics::Statics>>,
    /// The legs' part of `D`, `Σ δᵢ wᵢwᵢᵀ`.
    pub(crate) damping_legs: Mat6,
    /// The joints' part of `D`.
    pub(crate) damping_joints: Mat6,
    /// `N`: payload and legs' bodies.
    pub(crate) inertia: Mat6,
}

impl BaseModel {
    /// `D`, legs and joints.
    pub(crate) fn damping(&self) -> Mat6 {
        self.damping_legs + self.damping_joints
    }
}

impl Platform {
    /// A validated platform. A leg of zero length at the home pose, a leg outside its
    /// stroke there, and legs that cannot hold the platform there (singular at home) are
    /// errors; coincident joints of 3-3 and 6-3 designs are legal.
    pub fn new(
        name: impl Into<String>,
        base_joints: [Vec3; 6],
        platform_joints: [Vec3; 6],
        payload: Payload,
        legs: Legs,
        home: Pose,
    ) -> Result<Self> {
        for (side, joints) in [("geometry.base_joints", &base_joints), ("geometry.platform_joints", &platform_joints)] {
            for (i, j) in joints.iter().enumerate() {
                for (c, v) in j.iter().enumerate() {
                    finite(&format!("{side}[{i}][{c}]"), *v)?;
                }
            }
        }
        home.validate().map_err(|_| Error::invalid("home", format!("{:?}", home.to_array_rad()), "must be finite"))?;
        let p = Platform {
            name: name.into(),
            base_joints,
            platform_joints,
            payload,
            legs,
            home,
            joints: Joints::default(),
            load: None,
        };
        for i in 0..6 {
            let l = (home.transform_point(&p.platform_joints[i]) - p.base_joints[i]).norm();
            if l <= 1e-12 {
                return Err(Error::invalid(
                    format!("leg {} at home", i + 1),
                    format!("length {l:e} m"),
                    "a leg of zero length has no direction",
                ));
            }
        }
        p.check_home()?;
        Ok(p)
    }

    /// The name, for reports and metadata.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Base joints `aᵢ`, base frame, m.
    pub fn base_joints(&self) -> &[Vec3; 6] {
        &self.base_joints
    }

    /// Platform joints `bᵢᴾ`, platform frame, m.
    pub fn platform_joints(&self) -> &[Vec3; 6] {
        &self.platform_joints
    }

    /// The moving body.
    pub fn payload(&self) -> &Payload {
        &self.payload
    }

    /// The six legs.
    pub fn legs(&self) -> &Legs {
        &self.legs
    }

    /// The home pose: axes a grid does not name stay here.
    pub fn home(&self) -> &Pose {
        &self.home
    }

    /// Joint stiffness and friction.
    pub fn joints(&self) -> &Joints {
        &self.joints
    }

    /// The load it carries (`None`: unloaded).
    pub fn load(&self) -> Option<&Load> {
        self.load.as_ref()
    }

    /// A load that is there and not zero: the loaded model applies (a zero load is the
    /// unloaded model exactly).
    pub(crate) fn active_load(&self) -> Option<&Load> {
        self.load.as_ref().filter(|l| !l.is_zero())
    }

    /// This platform carrying another load (`None`: unloaded). The home pose is not required
    /// to be stable under it: where the load makes the platform buckle, the analysis says so.
    #[must_use]
    pub fn with_load(self, load: Option<Load>) -> Self {
        Platform { load, ..self }
    }

    /// The axial force of each leg at a pose, N, compression positive: what the actuators
    /// carry to hold the load (`None` without a load; an error where the legs cannot hold it,
    /// a singular pose).
    pub fn leg_forces(&self, pose: &Pose) -> Result<Option<[f64; 6]>> {
        pose.validate()?;
        let Some(load) = self.load.as_ref() else { return Ok(None) };
        let legs = self.legs_at(pose);
        match crate::analysis::statics::statics(load, self.payload_mass_com(), pose, &legs, self.legs.mass.as_ref()) {
            Some(s) => Ok(Some(s.leg_forces)),
            None => Err(Error::invalid(
                "pose",
                format!("{:?}", pose.to_array_deg()),
                "the legs cannot hold the load here: their wrenches do not span six dimensions (a singular pose)",
            )),
        }
    }

    /// The payload's mass and centre of mass (platform frame), for the statics.
    pub(crate) fn payload_mass_com(&self) -> (f64, Vec3) {
        (self.payload.mass(), self.payload.com())
    }

    /// This platform with other joints (checked at home again: stiff joints never make it
    /// singular, but the check is the same for every change).
    pub fn with_joints(self, joints: Joints) -> Result<Self> {
        let p = Platform { joints, ..self };
        p.check_home()?;
        Ok(p)
    }

    /// `ξ` when the damping is proportional to the stiffness at every pose, `D = ξK`: the
    /// legs' `δᵢ = ξkᵢ` ([`Legs::proportional_xi`]) and every joint's `c_θ = ξk_θ` (free
    /// joints qualify). The closed forms and the fast kernel need it.
    ///
    /// A non-zero load breaks it: its geometric stiffness adds to `K` and not to `D`
    /// ([`Platform::elastic_xi`] is the legs' and joints' ratio then).
    pub fn proportional_xi(&self) -> Option<f64> {
        if self.active_load().is_some() {
            return None;
        }
        self.elastic_xi()
    }

    /// `ξ` when every damper is in proportion to its spring (`δᵢ = ξkᵢ`, `c_θ = ξk_θ`),
    /// whatever the load: `D = ξ K_elastic`, the legs' and joints' part of `K`.
    pub fn elastic_xi(&self) -> Option<f64> {
        let xi = self.legs.proportional_xi()?;
        let same = |k: f64, c: f64| (c - xi * k).abs() <= 1e-12 * c.abs().max((xi * k).abs());
        let joints_too = [&self.joints.base, &self.joints.platform]
            .iter()
            .all(|j| (0..6).all(|i| same(j.stiffness()[i], j.damping()[i])));
        joints_too.then_some(xi)
    }

    /// The paper's model: massless legs of constant stiffness, free joints.
    pub fn is_ideal(&self) -> bool {
        self.legs.is_ideal() && self.joints.is_free()
    }

    /// `K`, `D` and `N` at a pose in the base frame, with the legs there.
    ///
    /// Errors when the model is not defined at the pose: a leg's body whose centre lies
    /// beyond the leg, or a cylinder leg outside its stroke (its chambers' volumes are only
    /// meaningful inside).
    pub(crate) fn base_model(&self, pose: &Pose) -> Result<BaseModel> {
        let legs = self.legs_at(pose);
        if self.legs.actuator().is_some()
            && let Some(i) = (0..6).find(|&i| !self.legs.in_stroke(legs.lengths[i]))
        {
            return Err(Error::invalid(
                "legs.actuator",
                format!("leg {} of length {} m", i + 1, legs.lengths[i]),
                format!(
                    "k(L) of a cylinder is defined inside its stroke only (legs.length_min {}, legs.length_max {})",
                    self.legs.length_min.unwrap_or(f64::NAN),
                    self.legs.length_max.unwrap_or(f64::NAN)
                ),
            ));
        }
        let leg_stiffness = self.legs.stiffness_at(&legs.lengths);
        let leg_damping = self.legs.damping_for(&leg_stiffness);
        let mut stiffness = legs.weighted_gram(&leg_stiffness);
        let damping_legs = legs.weighted_gram(&leg_damping);
        let mut damping_joints = Mat6::zeros();
        if !self.joints.is_free() {
            for i in 0..6 {
                if legs.lengths[i] > MIN_LEG_LENGTH && legs.lengths[i].is_finite() {
                    self.joints.add_leg(
                        i,
                        &legs.base_joints[i],
                        &legs.platform_joints[i],
                        &mut stiffness,
                        &mut damping_joints,
                    );
                }
            }
        }
        let mut inertia = self.payload.inertia_base(pose);
        if let Some(mass) = self.legs.mass.as_ref().filter(|m| !m.is_zero()) {
            mass.check_within(&legs.lengths)?;
            inertia += mass.inertia_base(&legs);
        }
        let sym = |m: Mat6| (m + m.transpose()) * 0.5;
        let stiffness_elastic = sym(stiffness);
        let statics = self.active_load().map(|load| {
            crate::analysis::statics::statics(load, self.payload_mass_com(), pose, &legs, self.legs.mass.as_ref())
        });
        let stiffness = match &statics {
            Some(Some(s)) => stiffness_elastic + s.geometric_stiffness,
            _ => stiffness_elastic,
        };
        Ok(BaseModel {
            legs,
            leg_stiffness,
            leg_damping,
            stiffness,
            stiffness_elastic,
            statics,
            damping_legs,
            damping_joints: sym(damping_joints),
            inertia,
        })
    }

    /// Stiffness `K` at a pose, base frame: the legs' `Σ kᵢ wᵢ wᵢᵀ` and the joints' terms (N/m,
    /// N, N m/rad blocks); in any frame, [`Platform::matrices`].
    pub fn stiffness_base(&self, pose: &Pose) -> Result<Mat6> {
        Ok(self.base_model(pose)?.stiffness)
    }

    /// Damping `D` at a pose, base frame: the legs' `Σ δᵢ wᵢ wᵢᵀ` and the joints' friction.
    pub fn damping_base(&self, pose: &Pose) -> Result<Mat6> {
        Ok(self.base_model(pose)?.damping())
    }

    /// Inertia `N` at a pose, base frame: the payload ([`crate::Payload::inertia_base`]) and
    /// the legs' bodies ([`LegMass`]).
    pub fn inertia_base(&self, pose: &Pose) -> Result<Mat6> {
        Ok(self.base_model(pose)?.inertia)
    }

    /// This platform with another home pose, validated as [`Platform::new`] does.
    pub fn with_home(self, home: Pose) -> Result<Self> {
        let (joints, load) = (self.joints, self.load);
        Ok(Platform::new(self.name, self.base_joints, self.platform_joints, self.payload, self.legs, home)?
            .with_joints(joints)?
            .with_load(load))
    }

    /// This platform with other legs, validated as [`Platform::new`] does (the home pose
    /// must be inside the new stroke).
    pub fn with_legs(self, legs: Legs) -> Result<Self> {
        let (joints, load) = (self.joints, self.load);
        Ok(Platform::new(self.name, self.base_joints, self.platform_joints, self.payload, legs, self.home)?
            .with_joints(joints)?
            .with_load(load))
    }

    /// This platform carrying another payload, validated as [`Platform::new`] does.
    pub fn with_payload(self, payload: Payload) -> Result<Self> {
        let (joints, load) = (self.joints, self.load);
        Ok(Platform::new(self.name, self.base_joints, self.platform_joints, payload, self.legs, self.home)?
            .with_joints(joints)?
            .with_load(load))
    }

    /// This platform under another name.
    #[must_use]
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// The home pose must be one the platform can stand in: every leg inside its stroke,
    /// and legs that hold the platform in all six directions there (not singular: the
    /// leg wrenches span six dimensions). Six base joints at one point, or six parallel
    /// legs, fail the second test.
    fn check_home(&self) -> Result<()> {
        let home = self.home.to_array_rad();
        let shown = || {
            let r = |x: f64| x.to_degrees();
            format!(
                "position [{}, {}, {}] m, rpy_deg [{}, {}, {}]",
                home[0],
                home[1],
                home[2],
                r(home[3]),
                r(home[4]),
                r(home[5])
            )
        };
        let legs = self.legs_at(&self.home);
        for (i, &l) in legs.lengths.iter().enumerate() {
            if !self.legs.in_stroke(l) {
                let stroke = |b: Option<f64>| b.map_or_else(|| "none".to_owned(), |b| format!("{b} m"));
                return Err(Error::invalid(
                    "home",
                    shown(),
                    format!(
                        "leg {} is {l} m long at the home pose, outside its stroke (legs.length_min {}, legs.length_max {})",
                        i + 1,
                        stroke(self.legs.length_min),
                        stroke(self.legs.length_max)
                    ),
                ));
            }
        }
        // a home pose the model cannot be evaluated at (legs of 1e300 m, say, whose bodies'
        // inertia overflows) is the home pose's fault: named as such, not as a numerical failure
        let numerical = |e: Error| match e {
            Error::Numerical(why) => {
                let why = format!(
                    "the model cannot be evaluated at the home pose ({why}): check the magnitudes of payload.mass, \
                     payload.com, payload.inertia, legs.mass, the geometry and the stiffnesses"
                );
                Error::invalid("home", shown(), why)
            }
            e => e,
        };
        let m = self.base_model(&self.home).map_err(numerical)?;
        let mu2 =
            crate::analysis::modes::harmonic_modes(&m.stiffness_elastic, &m.inertia).map_err(numerical)?.mu_squared;
        if crate::analysis::is_singular(mu2[0], mu2[5]) {
            let ratio = if mu2[0] > 0.0 { format!("{:.3e}", (mu2[5] / mu2[0]).sqrt()) } else { "inf".to_owned() };
            return Err(Error::invalid(
                "geometry",
                format!("mu_max/mu_min = {ratio} at the home pose {}", shown()),
                format!(
                    "the legs cannot hold the platform at the home pose: their wrenches do not span six \
                     dimensions (singular: mu_max/mu_min above {:e}); check geometry.base_joints and \
                     geometry.platform_joints (six joints at one point, or six parallel legs, cannot hold a platform)",
                    crate::analysis::SINGULAR_CONDITION
                ),
            ));
        }
        Ok(())
    }

    /// The default platform as a file structure (what `stewart-sweep init` writes).
    pub fn default_file() -> PlatformFile {
        PlatformFile {
            name: Some("default-6-6".into()),
            geometry: GeometryFile {
                symmetric: Some(SymmetricFile {
                    base_radius: 0.5,
                    platform_radius: 0.3,
                    base_gap_deg: 20.0,
                    platform_gap_deg: 20.0,
                }),
                ..GeometryFile::default()
            },
            payload: PayloadFile {
                mass: 50.0,
                com: [0.0, 0.0, 0.05],
                inertia: [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.5]],
            },
            legs: LegsFile {
                stiffness: Some(PerLeg::One(2.0e7)),
                damping: Some(PerLeg::One(8.0e4)),
                xi: None,
                length_min: Some(0.55),
                length_max: Some(0.85),
                mass: None,
                actuator: None,
                force_max: None,
            },
            home: Some(HomeFile { position: [0.0, 0.0, 0.6], rpy_deg: [0.0, 0.0, 0.0] }),
            joints: None,
            load: None,
        }
    }

    /// Validate and normalise a parsed platform file.
    pub fn from_file(f: PlatformFile) -> Result<Self> {
        Self::from_file_home(f, home_pose)
    }

    /// The platform of a parsed platform file at the home pose `home` (m, rad) instead of
    /// the file's `home` (not read): validated there, as [`Platform::new`] does.
    pub fn from_file_at(f: PlatformFile, home: Pose) -> Result<Self> {
        Self::from_file_home(f, |_| Ok(home))
    }

    /// The file's geometry, payload and legs, validated in that order, then the home pose
    /// that `home` makes of the file's `[home]`.
    fn from_file_home(f: PlatformFile, home: impl FnOnce(Option<HomeFile>) -> Result<Pose>) -> Result<Self> {
        let g = &f.geometry;
        let (a, b) = match (&g.base_joints, &g.platform_joints, &g.symmetric) {
            (None, None, Some(s)) => s.joints()?,
            (Some(a), Some(b), None) => {
                (six_points("geometry.base_joints", a)?, six_points("geometry.platform_joints", b)?)
            }
            (_, _, Some(_)) => {
                return Err(Error::invalid(
                    "geometry",
                    "both joints and [geometry.symmetric]",
                    "give either explicit joints or the symmetric generator, not both",
                ));
            }
            (Some(_), None, None) => {
                return Err(Error::invalid(
                    "geometry.platform_joints",
                    "missing",
                    "is required with geometry.base_joints",
                ));
            }
            (None, Some(_), None) => {
                return Err(Error::invalid(
                    "geometry.base_joints",
                    "missing",
                    "is required with geometry.platform_joints",
                ));
            }
            (None, None, None) => {
                return Err(Error::invalid(
                    "geometry",
                    "empty",
                    "give base_joints and platform_joints, or [geometry.symmetric]",
                ));
            }
        };
        let p = &f.payload;
        let inertia = Mat3::from_fn(|r, c| p.inertia[r][c]);
        let payload = Payload::new(p.mass, Vec3::from(p.com), inertia)?;
        let legs = legs_from_file(&f.legs)?;
        let joints = match &f.joints {
            None => Joints::default(),
            Some(j) => {
                let kind = |field: &str, j: &Option<JointFile>| -> Result<Joint> {
                    match j {
                        None => Ok(Joint::default()),
                        Some(j) => Joint::new(
                            field,
                            per_leg(&format!("{field}.stiffness"), &j.stiffness)?,
                            per_leg(&format!("{field}.damping"), &j.damping)?,
                        ),
                    }
                };
                Joints::new(kind("joints.base", &j.base)?, kind("joints.platform", &j.platform)?)
            }
        };
        let load = match &f.load {
            None => None,
            Some(l) => {
                load::check_torque(l.torque)?;
                let v = |x: Option<[f64; 3]>| x.map_or_else(Vec3::zeros, Vec3::from);
                Some(Load::new(v(l.gravity), v(l.force), l.point.map(Vec3::from))?)
            }
        };
        let home = home(f.home)?;
        Ok(Platform::new(f.name.unwrap_or_else(|| "unnamed".into()), a, b, payload, legs, home)?
            .with_joints(joints)?
            .with_load(load))
    }

    /// Parse a TOML platform file (errors carry the line and column, and the key when the
    /// document parses but not as a platform file).
    pub fn from_toml_str(s: &str) -> Result<Self> {
        let syntax = |message| Error::Syntax { format: "TOML", message };
        let table: toml::Table = s.parse().map_err(|e| syntax(toml_message(s, &e, None)))?;
        tables_are_tables(&toml::Value::Table(table), "", &|v| match v {
            toml::Value::Table(t) => Some(t.iter().collect()),
            _ => None,
        })?;
        let document = toml::Deserializer::parse(s).map_err(|e| syntax(toml_message(s, &e, None)))?;
        let f: PlatformFile = serde_path_to_error::deserialize(document)
            .map_err(|e| syntax(toml_message(s, e.inner(), Some(e.path()))))?;
        Self::from_file(f)
    }

    /// Parse a JSON platform file with the same fields (errors as in TOML).
    pub fn from_json_str(s: &str) -> Result<Self> {
        if let Ok(value) = serde_json::from_str::<serde_json::Value>(s) {
            tables_are_tables(&value, "", &|v| match v {
                serde_json::Value::Object(t) => Some(t.iter().collect()),
                _ => None,
            })?;
        }
        let mut document = serde_json::Deserializer::from_str(s);
        let f: PlatformFile = serde_path_to_error::deserialize(&mut document).map_err(|e| {
            let key = key_of(e.path());
            Error::Syntax { format: "JSON", message: format!("{key}{}", e.inner()) }
        })?;
        document.end().map_err(|e| Error::Syntax { format: "JSON", message: e.to_string() })?;
        Self::from_file(f)
    }

    /// Read a platform file: JSON if the extension is `.json`, TOML otherwise.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let s = std::fs::read_to_string(path).map_err(|error| Error::Io { path: path.to_owned(), error })?;
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
            Self::from_json_str(&s)
        } else {
            Self::from_toml_str(&s)
        }
    }

    /// The normalised file: explicit joints, six values per leg. Parses back to an equal
    /// platform.
    pub fn to_file(&self) -> PlatformFile {
        let pts = |j: &[Vec3; 6]| j.iter().map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>();
        let (r, p, y) = self.home.rotation.euler_angles();
        let i = &self.payload.inertia();
        PlatformFile {
            name: Some(self.name.clone()),
            geometry: GeometryFile {
                base_joints: Some(pts(&self.base_joints)),
                platform_joints: Some(pts(&self.platform_joints)),
                symmetric: None,
            },
            payload: PayloadFile {
                mass: self.payload.mass(),
                com: self.payload.com().into(),
                inertia: [
                    [i[(0, 0)], i[(0, 1)], i[(0, 2)]],
                    [i[(1, 0)], i[(1, 1)], i[(1, 2)]],
                    [i[(2, 0)], i[(2, 1)], i[(2, 2)]],
                ],
            },
            legs: legs_to_file(&self.legs),
            home: Some(HomeFile {
                position: [self.home.position.x, self.home.position.y, self.home.position.z],
                rpy_deg: [r.to_degrees(), p.to_degrees(), y.to_degrees()],
            }),
            joints: (!self.joints.is_free()).then(|| {
                let kind = |j: &Joint| {
                    (!j.is_free()).then(|| JointFile {
                        stiffness: PerLeg::Each(j.stiffness().to_vec()),
                        damping: PerLeg::Each(j.damping().to_vec()),
                    })
                };
                JointsFile { base: kind(&self.joints.base), platform: kind(&self.joints.platform) }
            }),
            load: self.load.map(|l| {
                let a = |v: Vec3| [v.x, v.y, v.z];
                LoadFile {
                    gravity: Some(a(l.gravity())),
                    force: Some(a(l.force())),
                    point: l.point().map(a),
                    torque: None,
                }
            }),
        }
    }

    /// The normalised platform as compact JSON (for file metadata).
    pub fn to_json(&self) -> String {
        serde_json::to_string(&self.to_file()).expect("a platform file always serialises")
    }
}

impl Default for Platform {
    /// The embedded default platform, the one `stewart-sweep init` writes (README, *The platform
    /// file*): symmetric 6-6, base radius 0.5 m, platform radius 0.3 m, both gaps 20°; 50 kg,
    /// centre of mass (0, 0, 0.05) m, inertia diag(2, 2, 3.5) kg m²; every leg k = 2·10⁷ N/m,
    /// δ = 8·10⁴ N s/m; stroke 0.55–0.85 m; home (0, 0, 0.6) m, level.
    fn default() -> Self {
        Self::from_file(Self::default_file()).expect("the embedded default platform is valid")
    }
}

/// The file's `[home]` (degrees) as a pose; the origin, level, when it has none.
fn home_pose(h: Option<HomeFile>) -> Result<Pose> {
    let Some(h) = h else { return Ok(Pose::default()) };
    for (i, v) in h.position.iter().chain(h.rpy_deg.iter()).enumerate() {
        finite(
            &format!(
                "home.{}",
                ["position[0]", "position[1]", "position[2]", "rpy_deg[0]", "rpy_deg[1]", "rpy_deg[2]"][i]
            ),
            *v,
        )?;
    }
    let [r, p, y] = h.rpy_deg.map(f64::to_radians);
    Ok(Pose::from_xyz_rpy(h.position[0], h.position[1], h.position[2], r, p, y))
}

/// One line: `at line L, column C: KEY: message` (toml's own Display spans several lines);
/// the key where the document parsed but a value does not fit the platform file.
fn toml_message(src: &str, e: &toml::de::Error, path: Option<&serde_path_to_error::Path>) -> String {
    let msg = format!("{}{}", path.map(key_of).unwrap_or_default(), e.message().trim().replace('\n', "; "));
    match e.span() {
        Some(span) => {
            let before = &src[..span.start.min(src.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("at line {line}, column {col}: {msg}")
        }
        None => msg,
    }
}

/// The platform file's tables: a value of another type there is an error naming the key
/// (serde would read a table from an array of its fields in order, `load = []` as a load of
/// nothing).
const TABLES: [&str; 14] = [
    "",
    "geometry",
    "geometry.symmetric",
    "payload",
    "legs",
    "legs.mass",
    "legs.mass.lower",
    "legs.mass.upper",
    "legs.actuator",
    "home",
    "joints",
    "joints.base",
    "joints.platform",
    "load",
];

/// A document's table as its entries (`None`: not a table).
type Entries<V> = dyn Fn(&V) -> Option<Vec<(&String, &V)>>;

/// Every table of the schema present in the document `v` (at `path`) is a table (`entries`
/// gives a table's entries, `None` for any other value; a document that is not a table is
/// left to the parser's own error).
fn tables_are_tables<V>(v: &V, path: &str, entries: &Entries<V>) -> Result<()> {
    let Some(children) = entries(v) else {
        if path.is_empty() {
            return Ok(());
        }
        return Err(Error::invalid(
            path,
            "a value that is not a table",
            "must be a table of its keys (a TOML table or inline { ... }, a JSON object)",
        ));
    };
    for (k, child) in children {
        let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
        if TABLES.contains(&p.as_str()) {
            tables_are_tables(child, &p, entries)?;
        }
    }
    Ok(())
}

/// `KEY: ` for the key of a platform file at `path` (`payload.com[2]: `), nothing at the
/// top level.
fn key_of(path: &serde_path_to_error::Path) -> String {
    let key = path.to_string();
    if key == "." { String::new() } else { format!("{key}: ") }
}

fn six_points(field: &str, pts: &[[f64; 3]]) -> Result<[Vec3; 6]> {
    if pts.len() != 6 {
        return Err(Error::invalid(field, format!("{} joints", pts.len()), "must list exactly 6 joints"));
    }
    Ok(std::array::from_fn(|i| Vec3::from(pts[i])))
}

/// `[legs]` validated: the stiffness from `stiffness` or `[legs.actuator]`, the damping from
/// `damping` or `xi`, the bodies from `[legs.mass]`.
fn legs_from_file(f: &LegsFile) -> Result<Legs> {
    let (stiffness, actuator) = match (&f.stiffness, &f.actuator) {
        (Some(k), None) => (per_leg("legs.stiffness", k)?, None),
        (None, Some(a)) => (
            std::array::from_fn(|_| 1.0),
            Some(Actuator::new(a.bulk_modulus, a.areas, a.dead_volumes, a.series_stiffness)?),
        ),
        (Some(_), Some(_)) => {
            return Err(Error::invalid(
                "legs.stiffness",
                "both legs.stiffness and [legs.actuator]",
                "give the stiffness either as legs.stiffness or from the fluid columns of [legs.actuator], not both",
            ));
        }
        (None, None) => {
            return Err(Error::invalid("legs.stiffness", "missing", "give legs.stiffness (N/m) or [legs.actuator]"));
        }
    };
    let (damping, xi) = match (&f.damping, f.xi) {
        (Some(d), None) => (per_leg("legs.damping", d)?, None),
        (None, Some(xi)) => ([0.0; 6], Some(xi)),
        (Some(_), Some(xi)) => {
            return Err(Error::invalid(
                "legs.xi",
                format!("{xi} with legs.damping"),
                "give the damping either as legs.damping (N s/m) or as legs.xi (s, δ = ξ·k), not both",
            ));
        }
        (None, None) => {
            return Err(Error::invalid("legs.damping", "missing", "give legs.damping (N s/m) or legs.xi (s)"));
        }
    };
    let mut legs = Legs::new(stiffness, damping, f.length_min, f.length_max)?;
    if let Some(a) = actuator {
        legs = legs.with_actuator(a)?;
    }
    if let Some(xi) = xi {
        legs = legs.with_xi(xi)?;
    }
    if let Some(fm) = &f.force_max {
        legs = legs.with_force_max(Some(per_leg("legs.force_max", fm)?))?;
    }
    if let Some(m) = &f.mass {
        let body = |side: &str, b: &LegBodyFile| {
            let field = format!("legs.mass.{side}");
            LegBody::new(
                &field,
                per_leg(&format!("{field}.mass"), &b.mass)?,
                per_leg(&format!("{field}.com"), &b.com)?,
                per_leg(&format!("{field}.inertia"), &b.inertia)?,
            )
        };
        legs = legs.with_mass(Some(LegMass::new(body("lower", &m.lower)?, body("upper", &m.upper)?)))?;
    }
    Ok(legs)
}

/// `[legs]` normalised: six values per leg.
fn legs_to_file(legs: &Legs) -> LegsFile {
    let each = |v: &[f64; 6]| PerLeg::Each(v.to_vec());
    let body = |b: &LegBody| LegBodyFile { mass: each(b.mass()), com: each(b.com()), inertia: each(b.inertia()) };
    LegsFile {
        stiffness: legs.stiffness().map(each),
        damping: legs.damping().map(each),
        xi: legs.xi(),
        length_min: legs.length_min,
        length_max: legs.length_max,
        mass: legs.mass().map(|m| LegMassFile { lower: body(m.lower()), upper: body(m.upper()) }),
        actuator: legs.actuator().map(|a| ActuatorFile {
            bulk_modulus: a.bulk_modulus(),
            areas: a.areas(),
            dead_volumes: a.dead_volumes(),
            series_stiffness: a.series_stiffness(),
        }),
        force_max: legs.force_max().map(each),
    }
}

fn per_leg(field: &str, v: &PerLeg) -> Result<[f64; 6]> {
    match v {
        PerLeg::One(x) => Ok([*x; 6]),
        PerLeg::Each(xs) if xs.len() == 6 => Ok(std::array::from_fn(|i| xs[i])),
        PerLeg::Each(xs) => {
            Err(Error::invalid(field, format!("{} values", xs.len()), "must be one number or exactly 6"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `from_file_at` validates at the home given alone: a stroke that the file's own home
    /// is outside of, a `[home]` that is not even finite.
    #[test]
    fn from_file_at_stands_at_the_home_given() {
        let mut f = Platform::default_file();
        (f.legs.length_min, f.legs.length_max) = (Some(0.9), Some(1.1));
        let err = Platform::from_file(f.clone()).unwrap_err().to_string();
        assert!(err.contains("outside its stroke"), "{err}");
        f.home = Some(HomeFile { position: [0.0, 0.0, f64::NAN], rpy_deg: [0.0; 3] });
        let home = Pose::from_xyz_rpy(0.0, 0.01, 1.0, 0.1, 0.0, -0.2);
        let p = Platform::from_file_at(f, home).unwrap();
        assert_eq!(p.home, home);
        assert!(p.legs_at(&home).reachable());
        let d = Platform::default();
        assert_eq!(Platform::from_file_at(Platform::default_file(), d.home).unwrap(), d);
        let err = Platform::from_file_at(Platform::default_file(), Pose::from_xyz_rpy(0.0, 0.0, 2.0, 0.0, 0.0, 0.0));
        assert!(err.unwrap_err().to_string().contains("outside its stroke"));
    }
}
