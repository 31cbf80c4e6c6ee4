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
}

impl Verdict {
    /// A reachable pose's verdict, e.g. from a map's `singular`, `overdamped`, `margin` and
    /// `xi_req_s` columns.
    pub fn new(singular: bool, overdamped: bool, margin: Option<f64>, xi_req_s: Option<f64>) -> Self {
        Verdict { singular, overdamped, margin, xi_req_s }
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
        self.add_cells(
            row.pose_id,
            row.coordinates_deg,
            row.reachable,
            boolean(row.value(Column::SINGULAR)),
            boolean(row.value(Column::OVERDAMPED)),
            float(row.value(Column::MARGIN)),
            float(row.value(Column::XI_REQ)),
        );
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
    ) {
        let verdict = reachable.then_some(Verdict {
            singular: singular == Some(true),
            overdamped: overdamped == Some(true),
            margin,
            xi_req_s,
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
        if v.singular || v.xi_req_s.is_none() {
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
        if let Some(m) = later.min_margin {
            keep(&mut self.min_margin, m.value, m.pose_id, m.coordinates_deg, |a, b| a < b);
        }
        if let Some(x) = later.max_xi_req {
            keep(&mut self.max_xi_req, x.value, x.pose_id, x.coordinates_deg, |a, b| a > b);
        }
    }

    /// The leg damping `δ = ξ·k` (N s/m) of the largest `ξ` required, for legs of
    /// `stiffness` (N/m): what over-damps every non-singular reachable pose.
    pub fn leg_damping(&self, stiffness: &[f64; 6]) -> Option<[f64; 6]> {
        self.max_xi_req.map(|x| stiffness.map(|k| x.value * k))
    }

    /// The report: a few lines for a person. `stiffness` is each leg's `k` (N/m), `xi` the
    /// platform's `ξ = δ/k` when proportional; with `elapsed`, a last line of time and rate.
    pub fn report(&self, stiffness: &[f64; 6], xi: Option<f64>, elapsed: Option<Duration>) -> String {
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
        if let (Some(x), Some(delta)) = (self.max_xi_req, self.leg_damping(stiffness)) {
            let deltas: Vec<String> = delta.iter().map(|d| format!("{d:.4e}")).collect();
            let scope = if self.singular > 0 { "every non-singular reachable pose" } else { "every reachable pose" };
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
    /// per leg, for `stiffness`), `platform_xi_s` (`xi`, `null` unless proportional) and
    /// `xi_ratio` (the platform's ξ over the required).
    pub fn to_json(&self, stiffness: &[f64; 6], xi: Option<f64>) -> Json {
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
        json!({
            "poses": self.poses,
            "reachable": self.reachable,
            "overdamped": self.overdamped,
            "singular": self.singular,
            "first_singular": self.first_singular.map_or(Json::Null, |(id, c)| pose(id, &c)),
            "min_margin": min_margin,
            "max_xi_req_s": extreme(self.max_xi_req),
            "leg_damping_n_s_per_m": self.leg_damping(stiffness),
            "platform_xi_s": xi,
            "xi_ratio": xi.zip(self.max_xi_req).map(|(xi, x)| xi / x.value),
        })
    }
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
        let v = p.map(|(singular, overdamped, margin, xi_req_s)| Verdict { singular, overdamped, margin, xi_req_s });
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
        let text = s.report(&[2.0e7; 6], Some(0.004), Some(Duration::from_secs(2)));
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
        let j = s.to_json(&k, Some(0.004));
        let text = s.report(&k, Some(0.004), None);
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
        let empty = Summary::default().to_json(&k, None);
        for key in
            ["first_singular", "min_margin", "max_xi_req_s", "leg_damping_n_s_per_m", "platform_xi_s", "xi_ratio"]
        {
            assert!(empty[key].is_null(), "{key}: {empty}");
        }
    }

    #[test]
    fn singular_poses_are_called_out() {
        let mut s = Summary::default();
        add(&mut s, 0, Some((true, false, Some(-4.0), None)));
        add(&mut s, 1, Some((false, false, Some(-1.0), Some(0.01))));
        assert_eq!(s.singular, 1);
        let text = s.report(&[1.0; 6], None, Some(Duration::from_secs(1)));
        assert!(text.contains("no finite damping over-damps them"), "{text}");
        assert!(text.contains("every non-singular reachable pose"), "{text}");
    }

    #[test]
    fn non_proportional_damping_has_no_margin() {
        let mut s = Summary::default();
        add(&mut s, 0, Some((false, true, None, Some(0.002))));
        let text = s.report(&[1.0; 6], None, Some(Duration::ZERO));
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
        let mut s = Summary::default();
        s.add_all(&[home, far]);
        assert_eq!((s.poses, s.reachable, s.overdamped, s.singular), (2, 1, 1, 0));
        // the default platform at its home pose has margin 0.364 (the value tests/it/modes.rs pins)
        let m = s.min_margin.unwrap();
        assert!((m.value - 0.364).abs() < 5e-4 && m.pose_id == 0, "{m:?}");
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
