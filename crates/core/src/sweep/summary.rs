//! A sweep's summary, accumulated row by row (memory does not grow with the grid):
//! how much of the grid is reachable and over-damped, the pose closest to oscillating, and
//! the damping that would over-damp every reachable pose — the paper's closing question.

use std::fmt::Write as _;
use std::time::Duration;

use serde_json::{Value as Json, json};

use super::columns::{Column, Group, Row, Value};

/// A pose worth naming, with the value that singles it out.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Extreme {
    /// The value (margin, or ξ required, s).
    pub value: f64,
    /// Its pose id.
    pub pose_id: u64,
    /// Its grid coordinates (m, deg).
    pub coordinates_deg: [f64; 6],
}

impl Extreme {
    /// A pose named by `value` (e.g. a summary read back from its parts).
    pub fn new(value: f64, pose_id: u64, coordinates_deg: [f64; 6]) -> Self {
        Extreme { value, pose_id, coordinates_deg }
    }
}

/// Running totals over the rows of a sweep.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct Summary {
    /// Rows seen.
    pub poses: u64,
    /// Reachable rows.
    pub reachable: u64,
    /// Reachable and over-damped rows.
    pub overdamped: u64,
    /// Reachable singular rows (no finite ξ over-damps them).
    pub singular: u64,
    /// The first singular reachable pose.
    pub first_singular: Option<(u64, [f64; 6])>,
    /// The smallest margin over reachable poses (proportional damping only).
    pub min_margin: Option<Extreme>,
    /// The largest `xi_req_s` over reachable non-singular poses.
    pub max_xi_req: Option<Extreme>,
    /// The largest `damping_scale_req` over reachable non-singular poses, when the map has
    /// the `design` column.
    pub max_damping_scale: Option<Extreme>,
    /// Whether the map is of a loaded platform (its rows carry `stable` and `overloaded`).
    pub loaded: bool,
    /// Reachable rows that the load makes statically unstable (`stable` false).
    pub unstable: u64,
    /// The first unstable reachable pose.
    pub first_unstable: Option<(u64, [f64; 6])>,
    /// Rows inside the stroke whose load needs more than a leg's `legs.force_max` (not
    /// reachable).
    pub overloaded: u64,
    /// The reachable pose of the largest leg force in magnitude: its `value` is that force,
    /// N, signed (compression positive), when the map has the `load` columns.
    pub max_leg_force: Option<Extreme>,
}

/// The platform's legs as a summary states its damping advice: `δ = ξ_req·k` needs constant
/// stiffnesses, the design factor times the legs' damping needs constant dampings (or `ξ`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct DampingBasis {
    /// Each leg's constant stiffness, N/m (`None` for `k(L)`).
    pub stiffness: Option<[f64; 6]>,
    /// Each leg's constant damping δ, N s/m (`None` when given as `ξ`).
    pub damping: Option<[f64; 6]>,
    /// The legs' `ξ` when their damping is given so (`δᵢ = ξ·kᵢ(L)`), s.
    pub leg_xi: Option<f64>,
    /// The platform's `ξ` when its damping is proportional, `D = ξK`, s.
    pub xi: Option<f64>,
}

impl DampingBasis {
    /// The basis of a platform.
    pub fn of(platform: &crate::Platform) -> Self {
        let legs = platform.legs();
        DampingBasis {
            stiffness: legs.stiffness().copied(),
            damping: legs.damping().copied(),
            leg_xi: legs.xi(),
            xi: platform.proportional_xi(),
        }
    }

    /// A basis from its parts (e.g. read back from a pickled summary).
    pub fn new(stiffness: Option<[f64; 6]>, damping: Option<[f64; 6]>, leg_xi: Option<f64>, xi: Option<f64>) -> Self {
        DampingBasis { stiffness, damping, leg_xi, xi }
    }
}

/// The summary's view of a reachable pose.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Verdict {
    /// Singular pose.
    pub singular: bool,
    /// Over-damped pose.
    pub overdamped: bool,
    /// `ξ²μ_min² − 4` (proportional damping only).
    pub margin: Option<f64>,
    /// `2/μ_min`, s (`None` when singular).
    pub xi_req_s: Option<f64>,
    /// With a load: statically stable (`None` without a load).
    pub stable: Option<bool>,
}

impl Verdict {
    /// A reachable pose's verdict, e.g. from a map's `singular`, `overdamped`, `margin` and
    /// `xi_req_s` columns.
    pub fn new(singular: bool, overdamped: bool, margin: Option<f64>, xi_req_s: Option<f64>) -> Self {
        Verdict { singular, overdamped, margin, xi_req_s, stable: None }
    }

    /// This verdict with a loaded platform's `stable` cell.
    #[must_use]
    pub fn with_stable(self, stable: Option<bool>) -> Self {
        Verdict { stable, ..self }
    }
}

fn float(v: Value) -> Option<f64> {
    match v {
        Value::Float64(x) => x,
        _ => None,
    }
}

/// Keep `slot` as the extreme under `better(new, old)`; ties keep the lower pose id.
fn keep(slot: &mut Option<Extreme>, value: f64, pose_id: u64, coordinates: [f64; 6], better: fn(f64, f64) -> bool) {
    if slot.is_none_or(|old| better(value, old.value)) {
        *slot = Some(Extreme { value, pose_id, coordinates_deg: coordinates });
    }
}

fn boolean(v: Value) -> Option<bool> {
    match v {
        Value::Boolean(x) => x,
        _ => None,
    }
}

impl Summary {
    /// The columns of a map the summary reads ([`Summary::add_cells`]): `pose_id`, the six
    /// grid coordinates, `reachable`, `singular`, `overdamped`, `margin`, `xi_req_s`.
    pub fn columns() -> Vec<Column> {
        Column::group(Group::Pose)
            .chain([Column::REACHABLE, Column::SINGULAR, Column::OVERDAMPED, Column::MARGIN, Column::XI_REQ])
            .collect()
    }

    /// Account for one row.
    pub fn add(&mut self, row: &Row) {
        if row.reachable
            && let Some(x) = float(row.value(Column::DAMPING_SCALE_REQ))
        {
            self.add_damping_scale(row.pose_id, row.coordinates_deg, x);
        }
        let stable = boolean(row.value(Column::STABLE));
        if stable.is_some() || row.overloaded {
            let forces = row.values.as_ref().and_then(|v| v.leg_forces.as_deref().copied());
            self.add_load(row.pose_id, row.coordinates_deg, row.reachable, row.overloaded, forces);
        }
        self.add_cells(
            row.pose_id,
            row.coordinates_deg,
            row.reachable,
            boolean(row.value(Column::SINGULAR)),
            boolean(row.value(Column::OVERDAMPED)),
            float(row.value(Column::MARGIN)),
            float(row.value(Column::XI_REQ)),
            stable,
        );
    }

    /// Account for the `load` cells of one pose of a loaded platform's map (`overloaded`,
    /// and the six leg forces when the map has them): before or after [`Summary::add_cells`]
    /// of the same pose, in pose-id order.
    pub fn add_load(
        &mut self,
        pose_id: u64,
        coordinates: [f64; 6],
        reachable: bool,
        overloaded: bool,
        leg_forces: Option<[f64; 6]>,
    ) {
        self.loaded = true;
        if overloaded {
            self.overloaded += 1;
        }
        if reachable && let Some(f) = leg_forces {
            let big = f.iter().copied().fold(0.0_f64, |a, b| if b.abs() > a.abs() { b } else { a });
            keep(&mut self.max_leg_force, big, pose_id, coordinates, |a, b| a.abs() > b.abs());
        }
    }

    /// Account for one pose given by the cells of its row in [`Summary::columns`] (a null
    /// cell as `None`), as a map file holds them: the same as [`Summary::add`] of the row.
    /// The analysis cells count only when `reachable`.
    pub fn add_cells(
        &mut self,
        pose_id: u64,
        coordinates: [f64; 6],
        reachable: bool,
        singular: Option<bool>,
        overdamped: Option<bool>,
        margin: Option<f64>,
        xi_req_s: Option<f64>,
        stable: Option<bool>,
    ) {
        let verdict = reachable.then_some(Verdict {
            singular: singular == Some(true),
            overdamped: overdamped == Some(true),
            margin,
            xi_req_s,
            stable,
        });
        self.add_verdict(pose_id, coordinates, verdict);
    }

    /// Account for one pose: `verdict` is `None` when it is unreachable.
    pub fn add_verdict(&mut self, pose_id: u64, coordinates: [f64; 6], verdict: Option<Verdict>) {
        self.poses += 1;
        let Some(v) = verdict else { return };
        self.reachable += 1;
        if v.overdamped {
            self.overdamped += 1;
        }
        if v.stable.is_some() {
            self.loaded = true;
        }
        if v.stable == Some(false) && !v.singular {
            self.unstable += 1;
            if self.first_unstable.is_none() {
                self.first_unstable = Some((pose_id, coordinates));
            }
        } else if v.singular || v.xi_req_s.is_none() {
            self.singular += 1;
            if self.first_singular.is_none() {
                self.first_singular = Some((pose_id, coordinates));
            }
        }
        if let Some(m) = v.margin {
            keep(&mut self.min_margin, m, pose_id, coordinates, |a, b| a < b);
        }
        if let Some(x) = v.xi_req_s {
            keep(&mut self.max_xi_req, x, pose_id, coordinates, |a, b| a > b);
        }
    }

    /// Account for the `damping_scale_req` of one reachable pose (a map with the `design`
    /// column): before or after [`Summary::add_cells`] of the same pose, in pose-id order.
    pub fn add_damping_scale(&mut self, pose_id: u64, coordinates: [f64; 6], value: f64) {
        keep(&mut self.max_damping_scale, value, pose_id, coordinates, |a, b| a > b);
    }

    /// Account for a window of rows (in pose-id order).
    pub fn add_all(&mut self, rows: &[Row]) {
        for r in rows {
            self.add(r);
        }
    }

    /// Account for the rows summarised in `later`, which all come after this summary's
    /// rows: the same as adding them here one by one (ties still keep the lower pose id).
    pub fn merge(&mut self, later: &Summary) {
        self.poses += later.poses;
        self.reachable += later.reachable;
        self.overdamped += later.overdamped;
        self.singular += later.singular;
        self.first_singular = self.first_singular.or(later.first_singular);
        self.loaded |= later.loaded;
        self.unstable += later.unstable;
        self.first_unstable = self.first_unstable.or(later.first_unstable);
        self.overloaded += later.overloaded;
        if let Some(f) = later.max_leg_force {
            keep(&mut self.max_leg_force, f.value, f.pose_id, f.coordinates_deg, |a, b| a.abs() > b.abs());
        }
        if let Some(m) = later.min_margin {
            keep(&mut self.min_margin, m.value, m.pose_id, m.coordinates_deg, |a, b| a < b);
        }
        if let Some(x) = later.max_xi_req {
            keep(&mut self.max_xi_req, x.value, x.pose_id, x.coordinates_deg, |a, b| a > b);
        }
        if let Some(x) = later.max_damping_scale {
            keep(&mut self.max_damping_scale, x.value, x.pose_id, x.coordinates_deg, |a, b| a > b);
        }
    }

    /// The leg damping `δ = ξ·k` (N s/m) of the largest `ξ` required, for legs of constant
    /// stiffness (the basis's): what over-damps every non-singular reachable pose.
    pub fn leg_damping(&self, basis: &DampingBasis) -> Option<[f64; 6]> {
        let k = basis.stiffness?;
        self.max_xi_req.map(|x| k.map(|k| x.value * k))
    }

    /// The damping design over the map: the largest `damping_scale_req` times the legs'
    /// damping, as constant dampings `δᵢ` (N s/m) or as `ξ` (s) when the legs' damping is
    /// given so.
    pub fn designed_damping(&self, basis: &DampingBasis) -> Option<DesignedDamping> {
        let s = self.max_damping_scale?.value;
        match (basis.damping, basis.leg_xi) {
            (Some(d), _) => Some(DesignedDamping::Delta(d.map(|d| s * d))),
            (None, Some(xi)) => Some(DesignedDamping::Xi(s * xi)),
            (None, None) => None,
        }
    }

    /// The poses a damping advice covers: reachable, and neither singular nor unstable (no
    /// damping over-damps those).
    fn scope(&self) -> &'static str {
        match (self.singular > 0, self.unstable > 0) {
            (false, false) => "every reachable pose",
            (true, false) => "every non-singular reachable pose",
            (false, true) => "every stable reachable pose",
            (true, true) => "every stable, non-singular reachable pose",
        }
    }

    /// The report: a few lines for a person, the damping advice in the platform's terms
    /// (`basis`); with `elapsed`, a last line of time and rate.
    pub fn report(&self, basis: &DampingBasis, elapsed: Option<Duration>) -> String {
        let xi = basis.xi;
        let pct = |n: u64, of: u64| if of == 0 { 0.0 } else { 100.0 * n as f64 / of as f64 };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} poses: {} reachable ({:.1} %), {} of them over-damped ({:.1} % of reachable)",
            self.poses,
            self.reachable,
            pct(self.reachable, self.poses),
            self.overdamped,
            pct(self.overdamped, self.reachable),
        );
        if self.loaded {
            let _ = writeln!(
                s,
                "not reachable: {} out of stroke, {} overloaded (a leg beyond legs.force_max)",
                self.poses - self.reachable - self.overloaded,
                self.overloaded
            );
        }
        if let Some((id, c)) = self.first_unstable {
            let _ = writeln!(
                s,
                "{} reachable poses are unstable under the load (first: pose {id}: {}): K is not positive definite, the platform buckles",
                self.unstable,
                fmt_pose(&c)
            );
        }
        if let Some(f) = self.max_leg_force {
            let kind = if f.value >= 0.0 { "compression" } else { "tension" };
            let _ = writeln!(
                s,
                "largest leg force {:.6e} N ({kind}) at pose {}: {}",
                f.value.abs(),
                f.pose_id,
                fmt_pose(&f.coordinates_deg)
            );
        }
        if let Some(m) = self.min_margin {
            let verdict = verdict(m.value);
            let _ = writeln!(
                s,
                "smallest margin {:.4} ({verdict}) at pose {}: {}",
                m.value,
                m.pose_id,
                fmt_pose(&m.coordinates_deg)
            );
        } else if self.reachable > 0 {
            let _ = writeln!(s, "margin: not defined (leg damping is not proportional to stiffness)");
        }
        if let Some((id, c)) = self.first_singular {
            let _ = writeln!(
                s,
                "{} reachable poses are singular (first: pose {id}: {}): no finite damping over-damps them",
                self.singular,
                fmt_pose(&c)
            );
        }
        if let (Some(x), Some(delta)) = (self.max_xi_req, self.leg_damping(basis)) {
            let deltas: Vec<String> = delta.iter().map(|d| format!("{d:.4e}")).collect();
            let scope = self.scope();
            let _ = writeln!(
                s,
                "over-damping {scope} needs xi = delta/k >= {:.6e} s (worst at pose {}: {}), i.e. leg damping delta = [{}] N s/m",
                x.value,
                x.pose_id,
                fmt_pose(&x.coordinates_deg),
                deltas.join(", ")
            );
            if let Some(xi) = xi {
                let ratio = xi / x.value;
                let _ = writeln!(s, "  the platform has xi = {xi:.6e} s ({ratio:.3} x the required)");
            }
        }
        if let (Some(x), Some(design)) = (self.max_damping_scale, self.designed_damping(basis)) {
            let scope = self.scope();
            let what = match design {
                DesignedDamping::Delta(d) => {
                    let d: Vec<String> = d.iter().map(|d| format!("{d:.4e}")).collect();
                    format!("leg damping delta = [{}] N s/m", d.join(", "))
                }
                DesignedDamping::Xi(xi) => format!("legs.xi = {xi:.6e} s"),
            };
            let _ = writeln!(
                s,
                "damping design: {:.6} x the legs' damping over-damps {scope} (worst at pose {}: {}), i.e. {what}",
                x.value,
                x.pose_id,
                fmt_pose(&x.coordinates_deg),
            );
        }
        if let Some(elapsed) = elapsed {
            let secs = elapsed.as_secs_f64();
            let rate = if secs > 0.0 { self.poses as f64 / secs } else { 0.0 };
            let _ = writeln!(s, "{secs:.2} s, {rate:.0} poses/s");
        }
        s
    }
}

impl Summary {
    /// The summary as one JSON object for scripts, with the numbers of [`Summary::report`]
    /// unrounded: `poses`, `reachable`, `overdamped`, `singular` (counts); `first_singular`,
    /// `min_margin` and `max_xi_req_s` (each `null` or a pose: `pose_id`, `pose` in the
    /// `--pose` syntax, `coordinates` in m and deg; the last two with their `value`, the margin
    /// with its `verdict`, `over-damped` or `oscillates`); `leg_damping_n_s_per_m` (`δ = ξ·k`
    /// per leg, `null` unless the legs' stiffness is constant), `platform_xi_s` (`null`
    /// unless proportional), `xi_ratio` (the platform's ξ over the required), and the
    /// damping design: `max_damping_scale_req` (a pose with its `value`, `null` without the
    /// `design` column), `designed_leg_damping_n_s_per_m` and `designed_leg_xi_s` (the
    /// factor times the legs' δ or ξ; `null` when not applicable).
    pub fn to_json(&self, basis: &DampingBasis) -> Json {
        let xi = basis.xi;
        let pose = |pose_id: u64, c: &[f64; 6]| json!({"pose_id": pose_id, "pose": fmt_pose(c), "coordinates": c});
        let extreme = |e: Option<Extreme>| {
            e.map_or(Json::Null, |e| {
                let mut o = pose(e.pose_id, &e.coordinates_deg);
                o["value"] = json!(e.value);
                o
            })
        };
        let mut min_margin = extreme(self.min_margin);
        if let Some(m) = self.min_margin {
            min_margin["verdict"] = json!(verdict(m.value));
        }
        let mut out = json!({
            "poses": self.poses,
            "reachable": self.reachable,
            "overdamped": self.overdamped,
            "singular": self.singular,
            "first_singular": self.first_singular.map_or(Json::Null, |(id, c)| pose(id, &c)),
            "min_margin": min_margin,
            "max_xi_req_s": extreme(self.max_xi_req),
            "leg_damping_n_s_per_m": self.leg_damping(basis),
            "platform_xi_s": xi,
            "xi_ratio": xi.zip(self.max_xi_req).map(|(xi, x)| xi / x.value),
            "max_damping_scale_req": extreme(self.max_damping_scale),
            "designed_leg_damping_n_s_per_m": match self.designed_damping(basis) {
                Some(DesignedDamping::Delta(d)) => json!(d),
                _ => Json::Null,
            },
            "designed_leg_xi_s": match self.designed_damping(basis) {
                Some(DesignedDamping::Xi(x)) => json!(x),
                _ => Json::Null,
            },
        });
        if self.loaded {
            out["unstable"] = json!(self.unstable);
            out["first_unstable"] = self.first_unstable.map_or(Json::Null, |(id, c)| pose(id, &c));
            out["overloaded"] = json!(self.overloaded);
            out["out_of_stroke"] = json!(self.poses - self.reachable - self.overloaded);
            out["max_leg_force_n"] = extreme(self.max_leg_force);
        }
        out
    }
}

/// The legs' damping that over-damps every non-singular reachable pose of a map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DesignedDamping {
    /// Constant dampings `δᵢ`, N s/m.
    Delta([f64; 6]),
    /// `ξ`, s (`δᵢ = ξ·kᵢ(L)`).
    Xi(f64),
}

/// The verdict on a margin: `over-damped` when positive.
fn verdict(margin: f64) -> &'static str {
    if margin > 0.0 { "over-damped" } else { "oscillates" }
}

/// Grid coordinates as a `--pose` spec (m, deg), ready to paste into `inspect`.
pub fn fmt_pose(c: &[f64; 6]) -> String {
    crate::pose::AXES.iter().zip(c).map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pose for the summary: `None` = unreachable, else (singular, overdamped, margin, xi_req).
    type Pose = Option<(bool, bool, Option<f64>, Option<f64>)>;

    fn add(s: &mut Summary, id: u64, p: Pose) {
        let v = p.map(|(singular, overdamped, margin, xi_req_s)| Verdict::new(singular, overdamped, margin, xi_req_s));
        s.add_verdict(id, [id as f64, 0.0, 0.6, 0.0, 0.0, 0.0], v);
    }

    #[test]
    fn counts_and_extremes() {
        let poses: [Pose; 5] = [
            None,
            Some((false, true, Some(0.5), Some(0.003))),
            Some((false, false, Some(-0.2), Some(0.005))),
            Some((false, true, Some(0.1), Some(0.005))), // ties keep the first
            None,
        ];
        let mut s = Summary::default();
        for (id, p) in (0..).zip(poses) {
            add(&mut s, id, p);
        }
        assert_eq!((s.poses, s.reachable, s.overdamped, s.singular), (5, 3, 2, 0));
        assert_eq!(s.min_margin.map(|m| (m.value, m.pose_id)), Some((-0.2, 2)));
        assert_eq!(s.max_xi_req.map(|m| (m.value, m.pose_id)), Some((0.005, 2)));
        let basis = DampingBasis::new(Some([2.0e7; 6]), Some([8.0e4; 6]), None, Some(0.004));
        let text = s.report(&basis, Some(Duration::from_secs(2)));
        assert!(text.contains("5 poses: 3 reachable (60.0 %), 2 of them over-damped (66.7 % of reachable)"), "{text}");
        assert!(text.contains("smallest margin -0.2000 (oscillates) at pose 2: x=2,y=0,z=0.6"), "{text}");
        // δ = ξ·k = 0.005 s · 2e7 N/m = 1e5 N s/m
        assert!(text.contains("xi = delta/k >= 5.000000e-3 s"), "{text}");
        assert!(text.contains("[1.0000e5, 1.0000e5"), "{text}");
        assert!(text.contains("0.800 x the required"), "{text}");
        assert!(text.contains("2.00 s, 2 poses/s"), "{text}");
        assert!(!text.contains("singular"), "{text}");
    }

    #[test]
    fn json_holds_the_reports_numbers_unrounded() {
        let mut s = Summary::default();
        add(&mut s, 0, None);
        add(&mut s, 1, Some((false, true, Some(0.25), Some(0.003))));
        add(&mut s, 2, Some((false, false, Some(-0.125), Some(0.0045))));
        add(&mut s, 3, Some((true, false, Some(-3.0), None)));
        let k = [2.0e7, 2.0e7, 2.0e7, 3.0e7, 3.0e7, 3.0e7];
        let basis = DampingBasis::new(Some(k), None, None, Some(0.004));
        let j = s.to_json(&basis);
        let text = s.report(&basis, None);
        assert_eq!((j["poses"].as_u64(), j["reachable"].as_u64()), (Some(4), Some(3)));
        assert_eq!((j["overdamped"].as_u64(), j["singular"].as_u64()), (Some(1), Some(1)));
        assert!(
            text.starts_with("4 poses: 3 reachable (75.0 %), 1 of them over-damped (33.3 % of reachable)"),
            "{text}"
        );
        assert_eq!(j["first_singular"]["pose_id"], 3);
        assert_eq!(j["first_singular"]["pose"], "x=3,y=0,z=0.6,roll=0,pitch=0,yaw=0");
        // the worst margin is the singular pose's -3
        assert_eq!(j["min_margin"]["value"], -3.0);
        assert_eq!(j["min_margin"]["verdict"], "oscillates");
        assert_eq!(j["min_margin"]["coordinates"], json!([3.0, 0.0, 0.6, 0.0, 0.0, 0.0]));
        assert!(text.contains("smallest margin -3.0000 (oscillates) at pose 3: x=3,y=0,z=0.6"), "{text}");
        assert_eq!(
            (j["max_xi_req_s"]["value"].as_f64(), j["max_xi_req_s"]["pose_id"].as_u64()),
            (Some(0.0045), Some(2))
        );
        // δ = ξ·k: 0.0045 s · 2e7 N/m = 9e4, · 3e7 N/m = 1.35e5 N s/m
        assert_eq!(j["leg_damping_n_s_per_m"], json!([9.0e4, 9.0e4, 9.0e4, 1.35e5, 1.35e5, 1.35e5]));
        assert!(text.contains("[9.0000e4, 9.0000e4, 9.0000e4, 1.3500e5, 1.3500e5, 1.3500e5] N s/m"), "{text}");
        assert_eq!(j["platform_xi_s"], 0.004);
        assert!((j["xi_ratio"].as_f64().unwrap() - 0.004 / 0.0045).abs() < 1e-15);
        assert!(text.contains("(0.889 x the required)"), "{text}");
        let empty = Summary::default().to_json(&DampingBasis::new(Some(k), None, None, None));
        for key in [
            "first_singular",
            "min_margin",
            "max_xi_req_s",
            "leg_damping_n_s_per_m",
            "platform_xi_s",
            "xi_ratio",
            "max_damping_scale_req",
            "designed_leg_damping_n_s_per_m",
            "designed_leg_xi_s",
        ] {
            assert!(empty[key].is_null(), "{key}: {empty}");
        }
    }

    /// The design factor's extreme keeps the largest (ties: the lower id), merges like the
    /// rest, and is stated as δ or as ξ, whichever the legs have: `2.5 × [8e4, 9e4, …]`.
    #[test]
    fn the_damping_design_is_the_largest_factor_times_the_legs_damping() {
        let mut a = Summary::default();
        let mut b = Summary::default();
        for (id, x) in [(0u64, 1.5), (1, 2.5), (2, 2.5), (3, 0.5)] {
            let s = if id < 2 { &mut a } else { &mut b };
            add(s, id, Some((false, x < 1.0, None, Some(0.004))));
            s.add_damping_scale(id, [id as f64, 0.0, 0.6, 0.0, 0.0, 0.0], x);
        }
        a.merge(&b);
        assert_eq!(a.max_damping_scale.map(|e| (e.value, e.pose_id)), Some((2.5, 1)));
        let d = [8.0e4, 9.0e4, 8.0e4, 9.0e4, 8.0e4, 9.0e4];
        let delta = DampingBasis::new(Some([2.0e7; 6]), Some(d), None, None);
        assert_eq!(a.designed_damping(&delta), Some(DesignedDamping::Delta(d.map(|d| 2.5 * d))));
        let text = a.report(&delta, None);
        assert!(
            text.contains(
                "damping design: 2.500000 x the legs' damping over-damps every reachable pose (worst at pose 1: x=1,"
            ),
            "{text}"
        );
        assert!(text.contains("delta = [2.0000e5, 2.2500e5, 2.0000e5"), "{text}");
        let xi = DampingBasis::new(None, None, Some(0.004), Some(0.004));
        assert_eq!(a.designed_damping(&xi), Some(DesignedDamping::Xi(0.01)));
        let j = a.to_json(&xi);
        assert_eq!(j["designed_leg_xi_s"], 0.01);
        assert!(j["designed_leg_damping_n_s_per_m"].is_null() && j["leg_damping_n_s_per_m"].is_null(), "{j}");
        assert_eq!(j["max_damping_scale_req"]["pose_id"], 1);
    }

    #[test]
    fn singular_poses_are_called_out() {
        let mut s = Summary::default();
        add(&mut s, 0, Some((true, false, Some(-4.0), None)));
        add(&mut s, 1, Some((false, false, Some(-1.0), Some(0.01))));
        assert_eq!(s.singular, 1);
        let text = s.report(&DampingBasis::new(Some([1.0; 6]), None, None, None), Some(Duration::from_secs(1)));
        assert!(text.contains("no finite damping over-damps them"), "{text}");
        assert!(text.contains("every non-singular reachable pose"), "{text}");
    }

    #[test]
    fn non_proportional_damping_has_no_margin() {
        let mut s = Summary::default();
        add(&mut s, 0, Some((false, true, None, Some(0.002))));
        let text = s.report(&DampingBasis::new(Some([1.0; 6]), None, None, None), Some(Duration::ZERO));
        assert!(text.contains("not proportional"), "{text}");
        assert!(text.contains("0 poses/s"), "{text}");
    }
}

#[cfg(test)]
mod row_tests {
    use super::*;
    use crate::{Evaluator, FrameChoice, Grid, Platform, Pose};

    #[test]
    fn rows_feed_the_summary() {
        let e = Evaluator::reference(Platform::default(), FrameChoice::Com);
        let home = e.evaluate(0, &Pose::from_xyz_rpy(0.0, 0.0, 0.6, 0.0, 0.0, 0.0)).unwrap();
        let far = e.evaluate(1, &Pose::from_xyz_rpy(0.0, 0.0, 2.0, 0.0, 0.0, 0.0)).unwrap();
        let home_margin = home.values.as_ref().unwrap().margin.unwrap();
        let mut s = Summary::default();
        s.add_all(&[home, far]);
        assert_eq!((s.poses, s.reachable, s.overdamped, s.singular), (2, 1, 1, 0));
        // the smallest margin is the reachable home's
        let m = s.min_margin.unwrap();
        assert_eq!((m.value, m.pose_id), (home_margin, 0), "{m:?}");
        assert!(s.max_xi_req.unwrap().value < 0.004, "over-damped at home: xi_req below xi");
    }

    #[test]
    fn merged_summaries_equal_one_pass() {
        // reachable, unreachable and singular-free poses; equal margins at mirrored poses
        let p = Platform::default();
        let grid = Grid::parse("x=-0.3:0.3:7,y=-0.2:0.2:5,yaw=-30:30:3", &p.home).unwrap();
        let e = Evaluator::reference(p, FrameChoice::Com);
        let rows: Vec<Row> = (0..grid.pose_count()).map(|id| e.evaluate_id(&grid, id).unwrap()).collect();
        let mut whole = Summary::default();
        whole.add_all(&rows);
        assert!(whole.reachable > 0 && whole.reachable < whole.poses);
        for cuts in [vec![0], vec![1, 2, 50], vec![17, 17, 60, 104], (0..105).collect::<Vec<_>>()] {
            let mut merged = Summary::default();
            let mut lo = 0;
            for hi in cuts.into_iter().chain([rows.len()]) {
                let mut part = Summary::default();
                part.add_all(&rows[lo..hi]);
                merged.merge(&part);
                lo = hi;
            }
            assert_eq!(merged, whole);
        }
    }
}
