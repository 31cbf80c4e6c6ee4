//! The workspace certificate: over every reachable pose of a box of poses, a sound lower
//! bound `μ_lo` and an attained value `μ_hi` (at a named pose) of the least harmonic
//! frequency `μ_min`, hence the smallest `ξ = δ/k` that over-damps the whole box bracketed
//! as `2/μ_hi ≤ ξ_req ≤ 2/μ_lo` — the paper's closing question answered on the continuum,
//! not at grid points. Branch and bound; the bound of one box is in `bound`, the derivation
//! in `docs/certify.md`.
//!
//! Assumes the model of the library as it stands: massless legs (`N` constant in the
//! centre-of-mass frame), stiffness constant per leg, and for the verdict proportional
//! damping `δᵢ = ξ kᵢ` ([`Platform::certify`] refuses other damping).

mod bound;
mod local;
mod model;

use std::fmt;

use crate::error::{Error, Result};
use crate::platform::Platform;
use crate::pose::{AXES, Pose};
use bound::{Cell, Linearised, Relaxation, Stroke};
use local::{Point, Rng, Space};
use model::Model;

/// A box of poses: per axis `x, y, z` (m), `roll, pitch, yaw` (deg) an interval
/// `[lo, hi]`, or a single value (`lo == hi`). Parsed from `x=-0.1:0.1,yaw=-10:10,z=0.6`;
/// unnamed axes stay at the home pose.
///
/// ```
/// use stewart_vib::{Platform, PoseBox};
/// let b = PoseBox::parse("x=-0.1:0.1,yaw=-10:10", Platform::default().home()).unwrap();
/// assert_eq!(b.lo_deg()[0], -0.1);
/// assert_eq!(b.hi_deg()[5], 10.0);
/// assert_eq!(b.lo_deg()[2], 0.6); // z at home
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PoseBox {
    lo: [f64; 6],
    hi: [f64; 6],
    named: [bool; 6],
    spec: String,
}

impl PoseBox {
    /// Parse a box spec: comma list of `AXIS=LO:HI` or `AXIS=VALUE`, axes `x, y, z` (m) and
    /// `roll, pitch, yaw` (deg); unnamed axes at `home` (m, rad).
    pub fn parse(spec: &str, home: &Pose) -> Result<Self> {
        let h = home.to_array_deg();
        let mut lo = h;
        let mut hi = h;
        let mut named = [false; 6];
        let trimmed = spec.trim();
        if trimmed.is_empty() {
            return Err(Error::invalid(
                "box",
                format!("{spec:?}"),
                "is empty; name at least one axis, e.g. x=-0.1:0.1,yaw=-10:10 (unnamed axes stay at home)",
            ));
        }
        {
            for part in trimmed.split(',') {
                let part = part.trim();
                let (name, val) = part.split_once('=').ok_or_else(|| {
                    Error::invalid("box", format!("{part:?}"), "each axis must be written NAME=LO:HI or NAME=VALUE")
                })?;
                let name = name.trim();
                let idx = AXES.iter().position(|a| *a == name).ok_or_else(|| {
                    Error::invalid(
                        "box axis",
                        format!("{name:?}"),
                        "unknown axis; the axes are x, y, z (m), roll, pitch, yaw (deg)",
                    )
                })?;
                if named[idx] {
                    return Err(Error::invalid("box axis", format!("{name:?}"), "is given twice"));
                }
                named[idx] = true;
                let num = |t: &str| -> Result<f64> {
                    let v: f64 = t.trim().parse().map_err(|_| {
                        Error::invalid(format!("box axis {name}"), format!("{:?}", t.trim()), "is not a number")
                    })?;
                    if v.is_finite() {
                        Ok(v)
                    } else {
                        Err(Error::invalid(format!("box axis {name}"), v, "must be a finite number"))
                    }
                };
                let (a, b) = if let Some((a, b)) = val.split_once(':') {
                    (num(a)?, num(b)?)
                } else {
                    let v = num(val)?;
                    (v, v)
                };
                if a > b {
                    return Err(Error::invalid(
                        format!("box axis {name}"),
                        format!("{a}:{b}"),
                        "LO must not exceed HI (write LO:HI)",
                    ));
                }
                if idx >= 3 && a.abs().max(b.abs()) > 360.0 {
                    return Err(Error::invalid(
                        format!("box axis {name}"),
                        format!("{a}:{b}"),
                        "angles must lie within -360:360 deg",
                    ));
                }
                lo[idx] = a;
                hi[idx] = b;
            }
        }
        Ok(PoseBox { lo, hi, named, spec: trimmed.to_owned() })
    }

    /// Lower ends, `[x, y, z]` m, `[roll, pitch, yaw]` deg.
    pub fn lo_deg(&self) -> [f64; 6] {
        self.lo
    }

    /// Upper ends, `[x, y, z]` m, `[roll, pitch, yaw]` deg.
    pub fn hi_deg(&self) -> [f64; 6] {
        self.hi
    }

    /// Which axes the spec named.
    pub fn named(&self) -> [bool; 6] {
        self.named
    }

    /// The spec as given.
    pub fn spec(&self) -> &str {
        &self.spec
    }
}

impl fmt::Display for PoseBox {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = (0..6)
            .map(|j| {
                if self.lo[j] == self.hi[j] {
                    format!("{}={}", AXES[j], self.lo[j])
                } else {
                    format!("{}={}:{}", AXES[j], self.lo[j], self.hi[j])
                }
            })
            .collect();
        f.write_str(&parts.join(","))
    }
}

/// The certificate's options.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct CertifyOptions {
    /// Stop when `(μ_hi − μ_lo)/μ_hi ≤ tol` (relative, > 0).
    pub tol: f64,
    /// Stop after this many box bounds (≥ 1), with the bracket reached so far.
    pub max_evals: u64,
    /// Keep the final cells of the search ([`Certificate::cell_records`]).
    pub cells: bool,
}

impl Default for CertifyOptions {
    fn default() -> Self {
        CertifyOptions { tol: 1e-3, max_evals: 5_000_000, cells: false }
    }
}

impl CertifyOptions {
    /// Options with this tolerance and budget, validated.
    pub fn new(tol: f64, max_evals: u64) -> Result<Self> {
        if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
            return Err(Error::invalid("tol", tol, "must be a number in (0, 1)"));
        }
        if max_evals == 0 {
            return Err(Error::invalid("max_evals", max_evals, "must be >= 1"));
        }
        Ok(CertifyOptions { tol, max_evals, cells: false })
    }

    /// The same options, keeping the final cells of the search or not.
    pub fn with_cells(mut self, cells: bool) -> Self {
        self.cells = cells;
        self
    }
}

/// What the search proved about one of its final cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CellStatus {
    /// `μ_min ≥` the cell's bound at every reachable pose of it, proved.
    Certified,
    /// Every pose of the cell has a leg outside its stroke, proved.
    Unreachable,
    /// Left when the search stopped (tolerance reached, `max_evals`, or a singular pose).
    Open,
}

impl CellStatus {
    /// `certified`, `unreachable` or `open`.
    pub fn name(&self) -> &'static str {
        match self {
            CellStatus::Certified => "certified",
            CellStatus::Unreachable => "unreachable",
            CellStatus::Open => "open",
        }
    }
}

/// One final cell of the search: the cells tile the box.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct CellRecord {
    /// The cell's lower corner (m, deg).
    pub lo_deg: [f64; 6],
    /// Its upper corner (m, deg).
    pub hi_deg: [f64; 6],
    /// What was proved about it.
    pub status: CellStatus,
    /// A sound lower bound of `μ_min` over its reachable poses (rad/s): the level its test
    /// proved (certified), the best level its test proves (open); `None` for an unreachable
    /// cell and for the open cells of a search stopped at a singular pose.
    pub mu_lower_rad_s: Option<f64>,
}

/// The verdict of a certificate on the platform's own `ξ`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CertifyVerdict {
    /// `ξ μ_lo > 2`: over-damped at every reachable pose of the box, proved.
    Overdamped,
    /// `ξ μ_hi ≤ 2` at the worst pose: not over-damped there.
    NotOverdamped,
    /// Neither, at this tolerance.
    Undecided,
    /// The box holds a singular pose (`μ_max/μ_min` above [`crate::SINGULAR_CONDITION`]):
    /// `ξ_req = ∞`.
    Singular,
}

impl CertifyVerdict {
    /// `overdamped`, `not_overdamped`, `undecided` or `singular`.
    pub fn name(&self) -> &'static str {
        match self {
            CertifyVerdict::Overdamped => "overdamped",
            CertifyVerdict::NotOverdamped => "not_overdamped",
            CertifyVerdict::Undecided => "undecided",
            CertifyVerdict::Singular => "singular",
        }
    }
}

/// A certificate over a box (see the module docs).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Certificate {
    /// The box.
    pub pose_box: PoseBox,
    /// A sound lower bound of `μ_min` over the reachable poses of the box, rad/s (0 when
    /// singular).
    pub mu_lower_rad_s: f64,
    /// `μ_min` at [`worst_pose_deg`](Self::worst_pose_deg) (the reference model's), rad/s: an
    /// attained value, so the least `μ_min` over the box is at most this.
    pub mu_upper_rad_s: f64,
    /// `2/μ_hi`, s: `ξ_req` is at least this (`∞` when singular).
    pub xi_req_lower_s: f64,
    /// `2/μ_lo`, s: `ξ ≥ this` over-damps every reachable pose of the box (`∞` when
    /// singular).
    pub xi_req_upper_s: f64,
    /// The reachable pose where `μ_hi` is attained, `[x, y, z]` m and `[roll, pitch, yaw]`
    /// deg.
    pub worst_pose_deg: [f64; 6],
    /// The platform's `ξ = δ/k`, s.
    pub xi_s: f64,
    /// The verdict on `xi_s`.
    pub verdict: CertifyVerdict,
    /// Whether `(μ_hi − μ_lo)/μ_hi ≤ tol` was reached (false: stopped at `max_evals`, or
    /// singular).
    pub converged: bool,
    /// The tolerance asked for.
    pub tol: f64,
    /// Cells (boxes) of the final partition: certified, unreachable and left open.
    pub cells: u64,
    /// Cells whose bound reached the target.
    pub cells_certified: u64,
    /// Cells proved to hold no reachable pose.
    pub cells_unreachable: u64,
    /// Cells left open at `max_evals` (their bounds, computed at the end, enter `μ_lo`).
    pub cells_open: u64,
    /// Box bounds computed (the budget `max_evals` counts these).
    pub evaluations: u64,
    /// Poses evaluated by the search for the attained value.
    pub pose_evaluations: u64,
    /// The final cells of the search, which tile the box, when asked for
    /// ([`CertifyOptions::with_cells`]); empty otherwise.
    pub cell_records: Vec<CellRecord>,
}

impl Certificate {
    /// The leg damping `δᵢ = ξ_req,upper · kᵢ` (N s/m) proved to over-damp every reachable
    /// pose of the box; `None` when singular.
    pub fn damping_sufficient(&self, platform: &Platform) -> Option<[f64; 6]> {
        let k = platform.legs().stiffness()?;
        self.xi_req_upper_s.is_finite().then(|| k.map(|k| self.xi_req_upper_s * k))
    }

    /// The certificate as one JSON object (what `stewart-sweep certify --json` prints and
    /// Python's `Platform.certify` returns): `mu_lower_rad_s`, `mu_upper_rad_s`,
    /// `xi_req_lower_s`, `xi_req_upper_s` (`null` when infinite), `worst_pose` (`x_m …
    /// yaw_deg`), `worst_pose_spec` (`--pose` syntax), `verdict` (`overdamped`,
    /// `not_overdamped`, `undecided`, `singular`), `damping_sufficient_n_s_m`, `cells`,
    /// `evaluations`, and the rest of the fields.
    pub fn to_json(&self, platform: &Platform) -> serde_json::Value {
        let finite = |x: f64| if x.is_finite() { serde_json::json!(x) } else { serde_json::Value::Null };
        let w = &self.worst_pose_deg;
        let tau = std::f64::consts::TAU;
        serde_json::json!({
            "platform": platform.name(),
            "box": self.pose_box.to_string(),
            "tol": self.tol,
            "mu_lower_rad_s": self.mu_lower_rad_s,
            "mu_upper_rad_s": self.mu_upper_rad_s,
            "f_min_lower_hz": self.mu_lower_rad_s / tau,
            "f_min_upper_hz": self.mu_upper_rad_s / tau,
            "xi_req_lower_s": finite(self.xi_req_lower_s),
            "xi_req_upper_s": finite(self.xi_req_upper_s),
            "worst_pose": {
                "x_m": w[0], "y_m": w[1], "z_m": w[2], "roll_deg": w[3], "pitch_deg": w[4], "yaw_deg": w[5],
            },
            "worst_pose_spec": crate::sweep::fmt_pose(w),
            "xi_s": self.xi_s,
            "verdict": self.verdict.name(),
            "damping_sufficient_n_s_m": self.damping_sufficient(platform).map(|d| d.to_vec()),
            "converged": self.converged,
            "gap": self.gap(),
            "cells": self.cells,
            "cells_certified": self.cells_certified,
            "cells_unreachable": self.cells_unreachable,
            "cells_open": self.cells_open,
            "evaluations": self.evaluations,
            "pose_evaluations": self.pose_evaluations,
        })
    }

    /// The relative gap `(μ_hi − μ_lo)/μ_hi`.
    pub fn gap(&self) -> f64 {
        if self.mu_upper_rad_s > 0.0 { (self.mu_upper_rad_s - self.mu_lower_rad_s) / self.mu_upper_rad_s } else { 1.0 }
    }
}

/// `[x, y, z, roll, pitch, yaw]` from m and deg to m and rad (the conversion every pose of
/// the library uses).
fn to_rad(c: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|j| if j < 3 { c[j] } else { c[j].to_radians() })
}

fn to_deg(q: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|j| if j < 3 { q[j] } else { q[j].to_degrees() })
}

fn singular_point(p: &Point) -> bool {
    p.value.reachable && crate::analysis::is_singular(p.value.mu_min * p.value.mu_min, p.value.mu_max * p.value.mu_max)
}

/// The search for the attained value and for a singular pose.
struct Upper<'a> {
    space: Space<'a>,
    rng: Rng,
    best: Option<Point>,
    positive: Option<Point>,
    negative: Option<Point>,
    bisections: u32,
    singular: Option<Point>,
}

impl Upper<'_> {
    fn mu(&self) -> f64 {
        self.best.map_or(f64::INFINITY, |p| p.value.mu_min)
    }

    /// Take a point into account: the best value, a singular pose, a sign change of `det J`.
    fn offer(&mut self, p: Point) {
        if !p.value.reachable || self.singular.is_some() {
            return;
        }
        if singular_point(&p) {
            self.singular = Some(p);
            return;
        }
        if p.value.mu_min < self.mu() {
            self.best = Some(p);
        }
        let slot = if p.value.det > 0.0 { &mut self.positive } else { &mut self.negative };
        if slot.is_none() {
            *slot = Some(p);
            if let (Some(a), Some(b)) = (self.positive, self.negative)
                && self.bisections < 64
            {
                self.bisections += 1;
                if let Some(s) = self.space.bisect_singular(&a, &b) {
                    self.singular = Some(s);
                } else {
                    // try again with the next point of this sign
                    if p.value.det > 0.0 {
                        self.positive = None;
                    } else {
                        self.negative = None;
                    }
                }
            }
        }
    }

    fn descend_from(&mut self, p: &Point, budget: u64) {
        let q = self.space.descend(p, &mut self.rng, 1e-7, budget);
        self.offer(q);
    }
}

impl Platform {
    /// The workspace certificate over the reachable poses of `pose_box` (see
    /// [`Certificate`]): a sound lower bound and an attained value of the least `μ_min`,
    /// the bracket of `ξ_req` and the verdict on the platform's `ξ`.
    ///
    /// Errors: damping not proportional (`δᵢ/kᵢ` not the same for every leg: the
    /// certificate's verdict covers `D = ξK` only); a box with no reachable pose.
    ///
    /// ```
    /// use stewart_vib::{CertifyOptions, CertifyVerdict, Platform, PoseBox};
    /// let p = Platform::default();
    /// let b = PoseBox::parse("x=-0.02:0.02,yaw=-2:2", p.home()).unwrap();
    /// let c = p.certify(&b, &CertifyOptions::new(1e-3, 1_000_000).unwrap()).unwrap();
    /// assert!(c.mu_lower_rad_s <= c.mu_upper_rad_s && c.gap() <= 1e-3);
    /// assert_eq!(c.verdict, CertifyVerdict::Overdamped);
    /// ```
    pub fn certify(&self, pose_box: &PoseBox, options: &CertifyOptions) -> Result<Certificate> {
        let options = CertifyOptions::new(options.tol, options.max_evals)?.with_cells(options.cells);
        if self.load().is_some() {
            return Err(Error::invalid(
                "[load]",
                "given",
                "the workspace certificate does not yet bound the loaded platform (its leg forces and \
                 geometric stiffness vary over the box); certify the platform without [load], or map the \
                 loaded one with the sweep",
            ));
        }
        if !self.is_ideal() {
            let what = if self.legs().mass().is_some() {
                "legs.mass"
            } else if self.legs().actuator().is_some() {
                "legs.actuator"
            } else {
                "joints"
            };
            return Err(Error::invalid(
                what,
                "given",
                "the workspace certificate is implemented for the paper's model only (massless legs of \
                 constant stiffness, free joints); it is not available for this platform",
            ));
        }
        let Some(xi) = self.proportional_xi() else {
            let d = self.legs().damping().copied().unwrap_or([f64::NAN; 6]);
            let k = self.legs().stiffness().copied().unwrap_or([f64::NAN; 6]);
            let ratios: Vec<String> = (0..6).map(|i| format!("{:e}", d[i] / k[i])).collect();
            return Err(Error::invalid(
                "legs.damping",
                format!("delta/k = [{}] s", ratios.join(", ")),
                "the workspace certificate is implemented for proportional damping only (the same \
                 xi = delta/k on every leg); it is not available for this platform",
            ));
        };
        let model = Model::new(self);
        let deg_cell = Cell { lo: pose_box.lo, hi: pose_box.hi };
        let root = Cell { lo: to_rad(&pose_box.lo), hi: to_rad(&pose_box.hi) };
        let mut up = Upper {
            space: Space::new(&model, &deg_cell),
            rng: Rng::new(0x9e37_79b9_7f4a_7c15),
            best: None,
            positive: None,
            negative: None,
            bisections: 0,
            singular: None,
        };
        seed(&mut up);
        let mut state = Search {
            stack: vec![root],
            stuck: Vec::new(),
            certified_min: f64::INFINITY,
            cells_certified: 0,
            cells_unreachable: 0,
            evaluations: 0,
            since_polish: None,
            records: options.cells.then(Vec::new),
        };
        if up.singular.is_none() {
            branch_and_bound(&model, &mut up, &mut state, &options);
        }
        state.stack.append(&mut state.stuck);
        let pose_evaluations = up.space.evaluations;
        if let Some(s) = up.singular {
            let mu = self.reference_mu(&s.q).map_or(s.value.mu_min, |(m, _)| m);
            for cell in std::mem::take(&mut state.stack) {
                state.record(&cell, CellStatus::Open, None);
                state.stack.push(cell);
            }
            return Ok(Certificate {
                pose_box: pose_box.clone(),
                mu_lower_rad_s: 0.0,
                mu_upper_rad_s: mu,
                xi_req_lower_s: f64::INFINITY,
                xi_req_upper_s: f64::INFINITY,
                worst_pose_deg: s.q,
                xi_s: xi,
                verdict: CertifyVerdict::Singular,
                converged: false,
                tol: options.tol,
                cells: state.cells_certified + state.cells_unreachable + state.stack.len() as u64,
                cells_certified: state.cells_certified,
                cells_unreachable: state.cells_unreachable,
                cells_open: state.stack.len() as u64,
                evaluations: state.evaluations,
                pose_evaluations,
                cell_records: state.records.unwrap_or_default(),
            });
        }
        let Some(best) = up.best else {
            return Err(if state.stack.is_empty() {
                Error::invalid(
                    "box",
                    pose_box,
                    "holds no reachable pose: every pose of it has a leg outside its stroke \
                     (legs.length_min/length_max), proved cell by cell",
                )
            } else {
                Error::invalid(
                    "box",
                    pose_box,
                    format!(
                        "no reachable pose was found in {} evaluations (raise max_evals, or check the box \
                         against the stroke legs.length_min/length_max)",
                        state.evaluations
                    ),
                )
            });
        };
        // the attained value, by the reference model at the pose as printed
        let (mu_hi, worst) = match self.reference_mu(&best.q) {
            Some((m, true)) => (m, best.q),
            _ => {
                return Err(Error::Numerical(format!(
                    "the worst pose {} is not reachable by the reference model",
                    crate::sweep::fmt_pose(&best.q)
                )));
            }
        };
        let mut open_min = f64::INFINITY;
        for cell in std::mem::take(&mut state.stack) {
            let bound = cell_value_bound(&model, &cell, mu_hi);
            open_min = open_min.min(bound);
            state.record(&cell, CellStatus::Open, bound.is_finite().then_some(bound));
            state.stack.push(cell);
        }
        let mu_lo = state.certified_min.min(open_min).min(mu_hi).max(0.0);
        let gap = (mu_hi - mu_lo) / mu_hi;
        let xi_lo = 2.0 / mu_hi;
        let xi_hi = if mu_lo > 0.0 { 2.0 / mu_lo } else { f64::INFINITY };
        let verdict = if xi * mu_lo > 2.0 {
            CertifyVerdict::Overdamped
        } else if xi * mu_hi <= 2.0 {
            CertifyVerdict::NotOverdamped
        } else {
            CertifyVerdict::Undecided
        };
        let cells_open = state.stack.len() as u64;
        Ok(Certificate {
            pose_box: pose_box.clone(),
            mu_lower_rad_s: mu_lo,
            mu_upper_rad_s: mu_hi,
            xi_req_lower_s: xi_lo,
            xi_req_upper_s: xi_hi,
            worst_pose_deg: worst,
            xi_s: xi,
            verdict,
            converged: gap <= options.tol,
            tol: options.tol,
            cells: state.cells_certified + state.cells_unreachable + cells_open,
            cells_certified: state.cells_certified,
            cells_unreachable: state.cells_unreachable,
            cells_open,
            evaluations: state.evaluations,
            pose_evaluations,
            cell_records: state.records.unwrap_or_default(),
        })
    }

    /// `μ_min` (rad/s) and reachability at coordinates `c` (m, deg), by the reference
    /// model (harmonic screws in the com frame).
    fn reference_mu(&self, c: &[f64; 6]) -> Option<(f64, bool)> {
        let m = self.matrices(&Pose::from_array_deg(c), crate::frame::FrameChoice::Com).ok()?;
        let modes = crate::analysis::modes::harmonic_modes(&m.stiffness, &m.inertia).ok()?;
        Some((modes.mu_min(), m.legs.reachable()))
    }
}

/// Multistart: the centre, the vertices and random poses of the box; local searches from
/// the best few.
fn seed(up: &mut Upper<'_>) {
    let n = up.space.dim();
    let mut points = Vec::new();
    let centre = vec![0.0; n];
    points.push(up.space.eval(&centre));
    if n <= 10 {
        for k in 0u32..(1u32 << n) {
            let u: Vec<f64> = (0..n).map(|j| if k >> j & 1 == 1 { 1.0 } else { -1.0 }).collect();
            points.push(up.space.eval(&u));
        }
    }
    for _ in 0..(64 * n) {
        let u: Vec<f64> = (0..n).map(|_| up.rng.sym()).collect();
        points.push(up.space.eval(&u));
    }
    for p in &points {
        up.offer(*p);
        if up.singular.is_some() {
            return;
        }
    }
    points.retain(|p| p.value.reachable);
    points.sort_by(|a, b| a.value.mu_min.total_cmp(&b.value.mu_min));
    for p in points.iter().take(8) {
        up.descend_from(p, 20_000);
        if up.singular.is_some() {
            return;
        }
    }
}

struct Search {
    stack: Vec<Cell>,
    /// Tiny cells that failed their bound: deferred, then left open.
    stuck: Vec<Cell>,
    certified_min: f64,
    cells_certified: u64,
    cells_unreachable: u64,
    evaluations: u64,
    /// The best centre found by the branch and bound since the last local search.
    since_polish: Option<Point>,
    /// The final cells, when kept.
    records: Option<Vec<CellRecord>>,
}

impl Search {
    fn record(&mut self, cell: &Cell, status: CellStatus, mu_lower_rad_s: Option<f64>) {
        if let Some(r) = &mut self.records {
            r.push(CellRecord { lo_deg: to_deg(&cell.lo), hi_deg: to_deg(&cell.hi), status, mu_lower_rad_s });
        }
    }
}

/// The margin by which the target stays below `μ_hi`: a fraction of `tol`, so that the
/// final gap is within `tol` whatever the rounding of the attained value.
const TARGET_FRACTION: f64 = 0.98;

fn branch_and_bound(model: &Model, up: &mut Upper<'_>, s: &mut Search, options: &CertifyOptions) {
    let root_w: [f64; 6] = std::array::from_fn(|j| s.stack[0].hi[j] - s.stack[0].lo[j]);
    while let Some(cell) = s.stack.pop() {
        if s.evaluations >= options.max_evals {
            s.stack.push(cell);
            break;
        }
        s.evaluations += 1;
        if s.evaluations.is_multiple_of(4096)
            && let Some(p) = s.since_polish.take()
        {
            up.descend_from(&p, 5_000);
        }
        let lin = Linearised::new(model, &cell);
        if lin.stroke == Stroke::Unreachable {
            s.cells_unreachable += 1;
            s.record(&cell, CellStatus::Unreachable, None);
            continue;
        }
        let rel = Relaxation::new(&lin);
        if lin.centre_reachable
            && let Some(r) = &rel
            && r.f0 < up.mu()
        {
            // the centre in the user's units, evaluated as `--pose` would be
            let p = up.space.eval_q(to_deg(&lin.centre));
            up.offer(p);
            if p.value.reachable && s.since_polish.is_none_or(|b| p.value.mu_min < b.value.mu_min) {
                s.since_polish = Some(p);
            }
            if up.singular.is_some() {
                s.stack.push(cell);
                return;
            }
        }
        let target = up.mu() * (1.0 - TARGET_FRACTION * options.tol);
        let (proved, split_axis) = match rel {
            None => (false, widest(&lin)),
            Some(mut r) => {
                let model_value = if lin.stroke == Stroke::Straddles {
                    r.choose_multipliers(&lin.constraints)
                } else {
                    r.choose_multipliers(&[])
                };
                let proved =
                    target.is_finite() && model_value + r.bilinear_slack >= target + r.margin && r.proves(target);
                let axis = (0..6)
                    .filter(|&j| lin.half[j] > 0.0)
                    .max_by(|&a, &b| {
                        let w = |j: usize| r.spread[j] + r.constraint_weight(j);
                        w(a).total_cmp(&w(b))
                    })
                    .unwrap_or(0);
                (proved, axis)
            }
        };
        if proved {
            s.certified_min = s.certified_min.min(target);
            s.cells_certified += 1;
            s.record(&cell, CellStatus::Certified, Some(target));
        } else if (0..6).all(|j| cell.hi[j] - cell.lo[j] <= TINY * root_w[j]) {
            // a tiny cell that fails: its value is within the slack of the target (a local
            // minimum at the target's level); deferred to the end, when the target may have
            // dropped, instead of split down to the last bit
            s.stuck.push(cell);
        } else {
            let (a, b) = cell.split(split_axis);
            s.stack.push(b);
            s.stack.push(a);
        }
    }
    // the deferred cells, once more against the final target
    let target = up.mu() * (1.0 - TARGET_FRACTION * options.tol);
    let deferred = std::mem::take(&mut s.stuck);
    for cell in deferred {
        let lin = Linearised::new(model, &cell);
        let proved = lin.stroke == Stroke::Unreachable
            || Relaxation::new(&lin).is_some_and(|mut r| {
                if lin.stroke == Stroke::Straddles {
                    r.choose_multipliers(&lin.constraints);
                } else {
                    r.choose_multipliers(&[]);
                }
                target.is_finite() && r.proves(target)
            });
        if !proved {
            s.stuck.push(cell);
        } else if lin.stroke == Stroke::Unreachable {
            s.cells_unreachable += 1;
            s.record(&cell, CellStatus::Unreachable, None);
        } else {
            s.certified_min = s.certified_min.min(target);
            s.cells_certified += 1;
            s.record(&cell, CellStatus::Certified, Some(target));
        }
    }
}

/// Cells narrower than this fraction of the box on every axis are not split further.
const TINY: f64 = 1e-7;

fn widest(lin: &Linearised) -> usize {
    (0..6)
        .filter(|&j| lin.half[j] > 0.0)
        .max_by(|&a, &b| {
            let w = |j: usize| lin.dj[j].norm();
            w(a).total_cmp(&w(b)).then(lin.half[a].total_cmp(&lin.half[b]))
        })
        .unwrap_or(0)
}

/// A lower bound of `μ_min` over the reachable poses of one cell: the largest target the
/// cell's test proves, by bisection on `[0, upper]` (`∞` for an unreachable cell).
fn cell_value_bound(model: &Model, cell: &Cell, upper: f64) -> f64 {
    let lin = Linearised::new(model, cell);
    if lin.stroke == Stroke::Unreachable {
        return f64::INFINITY;
    }
    let Some(mut r) = Relaxation::new(&lin) else { return 0.0 };
    if lin.stroke == Stroke::Straddles {
        r.choose_multipliers(&lin.constraints);
    } else {
        r.choose_multipliers(&[]);
    }
    let (mut lo, mut hi) = (0.0, upper);
    if r.proves(hi) {
        return hi;
    }
    if !r.proves(lo) {
        return 0.0;
    }
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if r.proves(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The bound of one box by the certificate's method (for tests and diagnostics): a lower
/// bound of `μ_min` (rad/s) over the reachable poses of the box `[lo, hi]` (m, deg), `∞`
/// when the box is proved unreachable.
#[cfg(test)]
pub(crate) fn box_bound(platform: &Platform, lo: [f64; 6], hi: [f64; 6]) -> f64 {
    let model = Model::new(platform);
    let cell = Cell { lo: to_rad(&lo), hi: to_rad(&hi) };
    cell_value_bound(&model, &cell, 1e9)
}

#[cfg(test)]
mod tests;
