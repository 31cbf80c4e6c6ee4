//! The load the platform carries (`[load]` of the platform file): gravity on every body, a
//! constant force at a point of the platform, validated. What it does to the legs and to the
//! stiffness is in `analysis::statics`.

use crate::error::{Error, Result, finite};
use crate::math::Vec3;

/// A constant load on the platform, validated: built by [`Load::new`], read-only.
///
/// - `gravity` (m/s², base frame) acts on the payload at its centre of mass and on the legs'
///   bodies (`[legs.mass]`) at theirs;
/// - `force` (N, base frame) is constant in size and direction (a dead load: a cutting force,
///   a process force) and acts at `point` (m, platform frame: it turns with the platform),
///   by default the payload's centre of mass.
///
/// Both are conservative, so the loaded stiffness is the Hessian of a potential and
/// symmetric at an equilibrium. A constant torque in the base frame is not (its stiffness is
/// the skew `−½[τ]×`, no potential has it): the file's `torque` must be zero, and a moment is
/// modelled as the force at its point that makes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Load {
    gravity: Vec3,
    force: Vec3,
    point: Option<Vec3>,
}

impl Load {
    /// A validated load: every component finite; `point` `None` = the payload's centre of mass.
    pub fn new(gravity: Vec3, force: Vec3, point: Option<Vec3>) -> Result<Self> {
        for (name, v) in [("load.gravity", Some(gravity)), ("load.force", Some(force)), ("load.point", point)] {
            if let Some(v) = v {
                for c in 0..3 {
                    finite(&format!("{name}[{c}]"), v[c])?;
                }
            }
        }
        Ok(Load { gravity, force, point })
    }

    /// Gravity's acceleration, m/s², base frame.
    pub fn gravity(&self) -> Vec3 {
        self.gravity
    }

    /// The constant force, N, base frame.
    pub fn force(&self) -> Vec3 {
        self.force
    }

    /// Where `force` acts, m, platform frame; `None`: the payload's centre of mass.
    pub fn point(&self) -> Option<Vec3> {
        self.point
    }

    /// No gravity and no force: the unloaded model exactly.
    pub fn is_zero(&self) -> bool {
        self.gravity == Vec3::zeros() && self.force == Vec3::zeros()
    }
}

/// The file's `torque`: accepted only as zero, with the reason a constant torque is not
/// modelled.
pub(crate) fn check_torque(torque: Option<[f64; 3]>) -> Result<()> {
    let Some(t) = torque else { return Ok(()) };
    for (c, v) in t.iter().enumerate() {
        finite(&format!("load.torque[{c}]"), *v)?;
    }
    if t.iter().any(|&v| v != 0.0) {
        return Err(Error::invalid(
            "load.torque",
            format!("[{}, {}, {}] N m", t[0], t[1], t[2]),
            "must be zero: a constant torque in the base frame is not a conservative load (its stiffness \
             −½[τ]× is skew, so K would not be symmetric and the harmonic screws would not exist); give the \
             moment as load.force at a load.point off the centre of mass",
        ));
    }
    Ok(())
}
