//! Pose grids (`x=-0.1:0.1:41,y=0,yaw=-10:10:5`), pose ids and shards.
//!
//! Axes `x y z` (m) and `roll pitch yaw` (deg). `start:stop:count` is inclusive and
//! evaluated by index: value `i` is the double nearest to the grid written in decimal,
//! `start + (stop − start)·i/(count − 1)` computed exactly (see `decimal.rs`), so the ends
//! are exact, every value is finite and `-0.1:0.1:5` holds `-0.05`; a single value pins the
//! axis; unnamed axes stay at the home pose. Pose ids run in C order over
//! `x, y, z, roll, pitch, yaw` (yaw fastest).

use std::fmt;
use std::ops::Range;
use std::str::FromStr;
use std::sync::{Arc, OnceLock};

use super::decimal::Plan;
use crate::error::{Error, Result};
use crate::pose::{AXES, Pose};

/// One axis of a grid: `count` values from `start` to `stop` inclusive.
#[derive(Clone, Copy)]
#[non_exhaustive]
pub struct Axis {
    /// First value (m or deg).
    pub start: f64,
    /// Last value (m or deg).
    pub stop: f64,
    /// Number of values, ≥ 1.
    pub count: u64,
    /// Whether the axis was named in the spec (otherwise it holds the home value).
    pub named: bool,
    /// `start`, `stop` and `count` prepared for [`Axis::value`] (remade there if the fields
    /// changed since).
    plan: Plan,
}

impl Axis {
    fn new(start: f64, stop: f64, count: u64, named: bool) -> Self {
        Axis { start, stop, count, named, plan: Plan::new(start, stop, count) }
    }

    /// A pinned axis.
    pub fn fixed(v: f64) -> Self {
        Axis::new(v, v, 1, false)
    }

    /// Value `i`, by index (never by accumulating a step): the double nearest to
    /// `start + (stop − start)·i/(count − 1)` computed exactly with `start` and `stop` as the
    /// decimals they print as (ties to even). So `start` and `stop` are the ends exactly,
    /// every value lies between them (finite, even for `0:1e308:3`) and the values are
    /// monotonic; a value that is a short decimal prints as one:
    ///
    /// ```
    /// # use stewart_vib::{Grid, Platform};
    /// let grid = Grid::parse("x=-0.1:0.1:5,y=0:1:11", Platform::default().home()).unwrap();
    /// let x: Vec<f64> = (0..5).map(|i| grid.axes()[0].value(i)).collect();
    /// assert_eq!(x, [-0.1, -0.05, 0.0, 0.05, 0.1]); // not -0.04999999999999999
    /// assert_eq!(grid.axes()[1].value(3).to_string(), "0.3"); // not 0.30000000000000004
    /// ```
    pub fn value(&self, i: u64) -> f64 {
        if self.plan.is_for(self.start, self.stop, self.count) {
            self.plan.value(i)
        } else {
            Plan::new(self.start, self.stop, self.count).value(i)
        }
    }
}

impl PartialEq for Axis {
    fn eq(&self, other: &Self) -> bool {
        (self.start, self.stop, self.count, self.named) == (other.start, other.stop, other.count, other.named)
    }
}

impl fmt::Debug for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Axis")
            .field("start", &self.start)
            .field("stop", &self.stop)
            .field("count", &self.count)
            .field("named", &self.named)
            .finish_non_exhaustive()
    }
}

/// A pose grid over the six axes, validated by [`Grid::parse`]; its axes are read-only:
///
/// ```compile_fail,E0594
/// use stewart_vib::{Grid, Platform};
/// let grid = Grid::parse("x=-0.1:0.1:3", Platform::default().home()).unwrap();
/// grid.axes()[0].count = 0; // a shared reference: no way to a zero count
/// ```
#[derive(Clone)]
pub struct Grid {
    /// `x, y, z` in m, `roll, pitch, yaw` in degrees.
    axes: [Axis; 6],
    spec: String,
    /// Each axis's values ([`Axis::value`]), for axes of at most [`TABLE_VALUES`] values
    /// (empty otherwise), made on first use: the sweep's coordinates by lookup.
    tables: OnceLock<Arc<[Box<[f64]>; 6]>>,
}

/// The most values of an axis [`Grid::coordinates_deg`] keeps in a table (32 KiB).
const TABLE_VALUES: u64 = 4096;

impl PartialEq for Grid {
    fn eq(&self, other: &Self) -> bool {
        (&self.axes, &self.spec) == (&other.axes, &other.spec)
    }
}

impl fmt::Debug for Grid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Grid").field("axes", &self.axes).field("spec", &self.spec).finish_non_exhaustive()
    }
}

impl Grid {
    /// Parse a spec; unnamed axes take the home pose's values (`home` in m and rad).
    pub fn parse(spec: &str, home: &Pose) -> Result<Self> {
        let h = home.to_array_rad();
        let mut axes: [Axis; 6] = std::array::from_fn(|i| Axis::fixed(if i < 3 { h[i] } else { h[i].to_degrees() }));
        let trimmed = spec.trim();
        if !trimmed.is_empty() {
            for part in trimmed.split(',') {
                let part = part.trim();
                let (name, val) = part.split_once('=').ok_or_else(|| {
                    Error::invalid(
                        "grid",
                        format!("{part:?}"),
                        "each axis must be written NAME=VALUE or NAME=START:STOP:COUNT",
                    )
                })?;
                let name = name.trim();
                let idx = AXES.iter().position(|a| *a == name).ok_or_else(|| {
                    Error::invalid(
                        "grid axis",
                        format!("{name:?}"),
                        "unknown axis; the axes are x, y, z (m), roll, pitch, yaw (deg)",
                    )
                })?;
                if axes[idx].named {
                    return Err(Error::invalid("grid axis", format!("{name:?}"), "is given twice"));
                }
                axes[idx] = parse_axis(name, val.trim())?;
            }
        }
        let g = Grid { axes, spec: trimmed.to_owned(), tables: OnceLock::new() };
        g.checked_len()?;
        Ok(g)
    }

    /// The spec as given.
    pub fn spec(&self) -> &str {
        &self.spec
    }

    fn checked_len(&self) -> Result<u64> {
        self.axes
            .iter()
            .try_fold(1u64, |acc, a| acc.checked_mul(a.count))
            .ok_or_else(|| Error::invalid("grid", format!("{:?}", self.spec), "has more than 2^64 poses"))
    }

    /// Number of poses (≥ 1: every axis has at least one value).
    pub fn pose_count(&self) -> u64 {
        self.checked_len().expect("checked at construction")
    }

    /// The pose ids, `0..pose_count()`.
    pub fn ids(&self) -> Range<u64> {
        0..self.pose_count()
    }

    /// Every pose of the grid with its id, in id order (m, rad).
    ///
    /// ```
    /// use stewart_vib::{Grid, Platform};
    /// let platform = Platform::default();
    /// let grid = Grid::parse("x=-0.1:0.1:3,yaw=0:10:2", platform.home()).unwrap();
    /// assert_eq!(grid.poses().count(), 6);
    /// let (id, pose) = grid.poses().last().unwrap();
    /// assert_eq!((id, pose), (5, grid.pose(5)));
    /// ```
    pub fn poses(&self) -> impl Iterator<Item = (u64, Pose)> + '_ {
        self.ids().map(|id| (id, self.pose(id)))
    }

    /// The grid coordinates of pose `id`: `[x, y, z]` in m, `[roll, pitch, yaw]` in deg.
    pub fn coordinates_deg(&self, id: u64) -> [f64; 6] {
        let tables = self.tables.get_or_init(|| {
            Arc::new(std::array::from_fn(|i| {
                let a = &self.axes[i];
                if a.count > 1 && a.count <= TABLE_VALUES {
                    (0..a.count).map(|k| a.value(k)).collect()
                } else {
                    [].into()
                }
            }))
        });
        let mut rem = id;
        let mut out = [0.0; 6];
        for i in (0..6).rev() {
            let a = &self.axes[i];
            // the same values as `a.value(rem % c)` with `rem /= c` on every axis, cheaper:
            // single-valued axes divide by nothing, 32-bit division where it fits, and the
            // values of an axis looked up in its table
            out[i] = if a.count == 1 {
                a.start
            } else {
                let (q, r) = match (u32::try_from(rem), u32::try_from(a.count)) {
                    (Ok(x), Ok(c)) => (u64::from(x / c), u64::from(x % c)),
                    _ => (rem / a.count, rem % a.count),
                };
                rem = q;
                match tables[i].get(r as usize) {
                    Some(&v) => v,
                    None => a.value(r),
                }
            };
        }
        out
    }

    /// The pose of `id` (m, rad).
    pub fn pose(&self, id: u64) -> Pose {
        Pose::from_array_deg(&self.coordinates_deg(id))
    }

    /// The axes, `x, y, z` in m, `roll, pitch, yaw` in degrees.
    pub fn axes(&self) -> &[Axis; 6] {
        &self.axes
    }

    /// Pose ids along one line of the grid: the count of its fastest-varying axis with more
    /// than one value (`u64::MAX` for a single pose).
    pub(crate) fn line_len(&self) -> u64 {
        self.axes.iter().rev().find(|a| a.count > 1).map_or(u64::MAX, |a| a.count)
    }
}

/// The pose at grid coordinates (or a map's pose columns); an error naming the pose and
/// axis unless all are finite.
pub(crate) fn checked_pose(pose_id: u64, coordinates: &[f64; 6]) -> Result<Pose> {
    for (n, v) in AXES.iter().zip(coordinates) {
        if !v.is_finite() {
            return Err(Error::invalid(format!("pose {pose_id} {n}"), v, "must be finite"));
        }
    }
    Ok(Pose::from_array_deg(coordinates))
}

impl fmt::Display for Grid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = AXES
            .iter()
            .zip(&self.axes)
            .map(|(n, a)| {
                if a.count == 1 {
                    format!("{n}={}", a.start)
                } else {
                    format!("{n}={}:{}:{}", a.start, a.stop, a.count)
                }
            })
            .collect();
        f.write_str(&parts.join(","))
    }
}

fn parse_num(axis: &str, s: &str) -> Result<f64> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| Error::invalid(format!("grid axis {axis}"), format!("{s:?}"), "is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(format!("grid axis {axis}"), format!("{s:?}"), "must be finite"))
    }
}

fn parse_axis(name: &str, val: &str) -> Result<Axis> {
    let parts: Vec<&str> = val.split(':').collect();
    match parts.as_slice() {
        [v] => {
            let v = parse_num(name, v)?;
            Ok(Axis::new(v, v, 1, true))
        }
        [a, b, c] => {
            let (start, stop) = (parse_num(name, a)?, parse_num(name, b)?);
            let count: u64 = c.trim().parse().map_err(|_| {
                Error::invalid(format!("grid axis {name}"), format!("count {c:?}"), "must be a whole number >= 1")
            })?;
            if count == 0 {
                return Err(Error::invalid(format!("grid axis {name}"), format!("{val:?}"), "count must be >= 1"));
            }
            if count == 1 && start != stop {
                return Err(Error::invalid(
                    format!("grid axis {name}"),
                    format!("{val:?}"),
                    "count 1 needs start == stop (or write a single value)",
                ));
            }
            Ok(Axis::new(start, stop, count, true))
        }
        _ => Err(Error::invalid(format!("grid axis {name}"), format!("{val:?}"), "must be VALUE or START:STOP:COUNT")),
    }
}

/// Shard `k` of `n` (1-based): the contiguous pose-id block `[⌊(k−1)P/n⌋, ⌊kP/n⌋)`. Built
/// by [`Shard::new`], which refuses `k = 0` or `k > n`:
///
/// ```compile_fail,E0451
/// let shard = stewart_vib::Shard { index: 0, count: 4 }; // private: Shard::new(0, 4) is an error
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    index: u64,
    count: u64,
}

impl Shard {
    /// Shard `index` of `count` (1-based): an error unless `1 ≤ index ≤ count`.
    pub fn new(index: u64, count: u64) -> Result<Self> {
        if index == 0 || count == 0 || index > count {
            return Err(Error::invalid("shard", format!("{index}/{count}"), "must be K/N with 1 <= K <= N"));
        }
        Ok(Shard { index, count })
    }

    /// The 1-based index.
    pub fn index(&self) -> u64 {
        self.index
    }

    /// The number of shards.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The whole grid.
    pub fn whole() -> Self {
        Shard { index: 1, count: 1 }
    }
    /// The pose ids of this shard of a grid of `total` poses.
    pub fn range(&self, total: u64) -> Range<u64> {
        let at = |k: u64| ((u128::from(k) * u128::from(total)) / u128::from(self.count)) as u64;
        at(self.index - 1)..at(self.index)
    }

    /// The shard of this task of a Slurm job array, from the variables Slurm gives every
    /// array task (`var` reads one: `|v| std::env::var(v).ok()`): index
    /// `(SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP + 1` (the step is
    /// 1 when unset), count `SLURM_ARRAY_TASK_COUNT`. So `--array=0-15`, `--array=1-16`,
    /// `--array=1-31:2` and `--array=0-15%4` each give shards 1/16 … 16/16. The ids must be
    /// evenly spaced, `SLURM_ARRAY_TASK_MAX = MIN + (COUNT − 1)·STEP`: for a list such as
    /// `--array=1,3,7` Slurm (22.05) sets `MIN=1 MAX=7 STEP=1 COUNT=3`, which every task
    /// refuses (task 3 would otherwise sweep shard 3/3). An uneven array, or no array at
    /// all, is an error naming the variables.
    ///
    /// ```
    /// # use stewart_vib::Shard;
    /// let env = [("SLURM_ARRAY_TASK_ID", "7"), ("SLURM_ARRAY_TASK_MIN", "1"),
    ///            ("SLURM_ARRAY_TASK_MAX", "31"), ("SLURM_ARRAY_TASK_STEP", "2"),
    ///            ("SLURM_ARRAY_TASK_COUNT", "16")];
    /// let var = |v: &str| env.iter().find(|(k, _)| *k == v).map(|(_, x)| x.to_string());
    /// assert_eq!(Shard::from_slurm_array(var)?, Shard::new(4, 16)?);
    /// # Ok::<(), stewart_vib::Error>(())
    /// ```
    pub fn from_slurm_array(var: impl Fn(&str) -> Option<String>) -> Result<Self> {
        let read = |name: &str, default: Option<u64>| -> Result<u64> {
            match (var(name), default) {
                (Some(v), _) => v
                    .trim()
                    .parse::<u64>()
                    .map_err(|_| Error::invalid(name, format!("{v:?}"), "must be a whole number (as Slurm sets it)")),
                (None, Some(d)) => Ok(d),
                (None, None) => Err(Error::invalid(
                    name,
                    "unset",
                    "must be set: a shard from the environment needs a Slurm job array (sbatch --array=...); elsewhere give --shard K/N",
                )),
            }
        };
        let id = read("SLURM_ARRAY_TASK_ID", None)?;
        let min = read("SLURM_ARRAY_TASK_MIN", None)?;
        let max = read("SLURM_ARRAY_TASK_MAX", None)?;
        let step = read("SLURM_ARRAY_TASK_STEP", Some(1))?;
        let count = read("SLURM_ARRAY_TASK_COUNT", None)?;
        let ids = format!(
            "SLURM_ARRAY_TASK_ID={id}, SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_MAX={max}, SLURM_ARRAY_TASK_STEP={step}, SLURM_ARRAY_TASK_COUNT={count}"
        );
        let uneven = || {
            Error::invalid(
                "Slurm job array",
                &ids,
                "needs a job array of evenly spaced task ids (e.g. --array=0-15, 1-16 or 1-31:2)",
            )
        };
        let even =
            count.checked_sub(1).and_then(|n| n.checked_mul(step)).and_then(|span| span.checked_add(min)) == Some(max);
        if step == 0 || count == 0 || !even || id < min || id > max || (id - min) % step != 0 {
            return Err(uneven());
        }
        let index = (id - min) / step + 1;
        if index > count {
            return Err(uneven());
        }
        Ok(Shard { index, count })
    }
}

impl FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || Error::invalid("shard", format!("{s:?}"), "must be K/N with 1 <= K <= N");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: u64 = k.trim().parse().map_err(|_| bad())?;
        let n: u64 = n.trim().parse().map_err(|_| bad())?;
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { index: k, count: n })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
