//! The columns of a map, defined once: [`COLUMNS`] holds each column's name, unit, group,
//! nullability, meaning and how its value is read from a [`Row`]. The CSV and Parquet
//! writers, the Python tables and the column list in the docs all read this table; adding a
//! column is one entry here plus the computation that fills its [`RowValues`] field.

use std::fmt::Write as _;

use crate::error::{Error, Result};

/// One row: a pose and its analysis. Analysis fields are `None` on unreachable poses.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Row {
    /// Index in the grid.
    pub pose_id: u64,
    /// The pose columns: `x, y, z` (m), `roll, pitch, yaw` (deg).
    pub coordinates_deg: [f64; 6],
    /// Leg lengths, m (known even when unreachable: they say why).
    pub leg_lengths: [f64; 6],
    /// Every leg inside its stroke, and with a load within its actuator's force limit.
    pub reachable: bool,
    /// Inside the stroke, but a leg's force is beyond its `legs.force_max` (so not
    /// reachable).
    pub overloaded: bool,
    /// The analysis, `None` when unreachable.
    pub values: Option<RowValues>,
}

/// The analysis columns of a reachable pose.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct RowValues {
    /// `μ_max/μ_min` above [`crate::SINGULAR_CONDITION`].
    pub singular: bool,
    /// Lowest undamped frequency, Hz (`None` where a load makes the pose unstable).
    pub f_min_hz: Option<f64>,
    /// Highest undamped frequency, Hz (`None` where unstable).
    pub f_max_hz: Option<f64>,
    /// Least modal damping ratio (`None` where unstable).
    pub zeta_min: Option<f64>,
    /// `−max Re λ`, 1/s: negative where a load makes the pose unstable (the divergence
    /// rate).
    pub decay_min_per_s: f64,
    /// Least eigenvalue of `ξ²K − 4N` in the frame (proportional case).
    pub min_eig: Option<f64>,
    /// `ξ²μ_min² − 4` (proportional case).
    pub margin: Option<f64>,
    /// No eigen-solution oscillates.
    pub overdamped: bool,
    /// `2/μ_min`, s (`None` when singular).
    pub xi_req_s: Option<f64>,
    /// All six modes, when the evaluator was asked for mode columns (boxed: most sweeps do
    /// not ask, and a row without them is 40 % smaller to move and to encode from).
    pub modes: Option<Box<ModeValues>>,
    /// Each leg's axial stiffness at the pose, N/m, when the evaluator was asked for the
    /// `legs` group's `k` columns.
    pub leg_stiffness: Option<Box<[f64; 6]>>,
    /// The least common factor on the legs' damping that over-damps the pose (the `design`
    /// group), when asked for; `None` too where no factor does (singular pose).
    pub damping_scale_req: Option<f64>,
    /// With a load: `K ≻ 0` (`None` without a load).
    pub stable: Option<bool>,
    /// With a load: each leg's axial force, N, compression positive (`None` without a load,
    /// or where the legs cannot hold it).
    pub leg_forces: Option<Box<[f64; 6]>>,
}

/// The per-mode columns.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ModeValues {
    /// Undamped frequencies, Hz, ascending.
    pub frequencies_hz: [f64; 6],
    /// Modal damping ratios by ascending frequency.
    pub damping_ratios: [f64; 6],
    /// Harmonic-screw pitches, m/rad (`inf` for a pure translation).
    pub pitches_m: [f64; 6],
}

impl Row {
    /// The cell of a column.
    pub fn value(&self, c: Column) -> Value {
        match c.def().read {
            Read::PoseId => Value::UInt64(self.pose_id),
            Read::Coordinate(i) => Value::Float64(Some(self.coordinates_deg[i])),
            Read::Leg(i) => Value::Float64(Some(self.leg_lengths[i])),
            Read::Reachable => Value::Boolean(Some(self.reachable)),
            Read::Overloaded => Value::Boolean(Some(self.overloaded)),
            Read::Float64(get) => Value::Float64(get(self)),
            Read::Boolean(get) => Value::Boolean(get(self)),
        }
    }

    fn analysis(&self) -> Option<&RowValues> {
        self.values.as_ref()
    }

    fn modes(&self) -> Option<&ModeValues> {
        self.values.as_ref()?.modes.as_deref()
    }
}

/// A value of one cell.
///
/// Deliberately exhaustive, like [`ColumnType`] and [`Read`]: they are the closed set of
/// storage types a map holds, and every writer must handle each one, so a new variant is
/// meant to break the build of a writer that does not (a semver-major change) rather than
/// fall into a catch-all arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// An integer.
    UInt64(u64),
    /// A float or null.
    Float64(Option<f64>),
    /// A boolean or null.
    Boolean(Option<bool>),
}

/// Storage type of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnType {
    /// Unsigned 64-bit integer.
    UInt64,
    /// 64-bit float.
    Float64,
    /// Boolean.
    Boolean,
}

/// How a column's cell is read from a row: the row's own fields by name (never null; what a
/// writer reads in a plain loop), the analysis through a reader (`None` for null).
#[derive(Clone, Copy, Debug)]
pub enum Read {
    /// [`Row::pose_id`] (UInt64).
    PoseId,
    /// [`Row::coordinates_deg`]`[i]` (Float64).
    Coordinate(usize),
    /// [`Row::leg_lengths`]`[i]` (Float64).
    Leg(usize),
    /// [`Row::reachable`] (Boolean).
    Reachable,
    /// [`Row::overloaded`] (Boolean).
    Overloaded,
    /// An analysis float.
    Float64(fn(&Row) -> Option<f64>),
    /// An analysis boolean.
    Boolean(fn(&Row) -> Option<bool>),
}

/// The groups a column selection is made of (`--columns`, `columns=`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Group {
    /// The pose: `pose_id` and the six grid coordinates; always written.
    Pose,
    /// The analysis every map has; always written.
    Default,
    /// Leg lengths (`legs`).
    Legs,
    /// All six modes (`modes`): frequencies, damping ratios, harmonic-screw pitches.
    Modes,
    /// Damping design (`design`): the factor on the legs' damping that over-damps the pose.
    Design,
    /// The load (`load`): static stability, leg forces, overloaded poses; written by default
    /// for a platform with a `[load]`.
    Load,
}

impl Group {
    /// The name a selection uses.
    pub fn name(self) -> &'static str {
        match self {
            Group::Pose => "pose",
            Group::Default => "default",
            Group::Legs => "legs",
            Group::Modes => "modes",
            Group::Design => "design",
            Group::Load => "load",
        }
    }
}

/// A column's definition: one entry of [`COLUMNS`].
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct ColumnDef {
    /// The name, unit included (`f_min_hz`).
    pub name: &'static str,
    /// The unit (`"–"` for a dimensionless number, a count or a flag).
    pub unit: &'static str,
    /// The group it belongs to.
    pub group: Group,
    /// Whether it can hold nulls (the analysis columns, null on unreachable poses).
    pub nullable: bool,
    /// What it means, one line (Markdown).
    pub meaning: &'static str,
    /// How its value is read from a row.
    pub read: Read,
}

fn frequency<const I: usize>(r: &Row) -> Option<f64> {
    Some(r.modes()?.frequencies_hz[I])
}
fn damping_ratio<const I: usize>(r: &Row) -> Option<f64> {
    Some(r.modes()?.damping_ratios[I])
}
fn pitch<const I: usize>(r: &Row) -> Option<f64> {
    Some(r.modes()?.pitches_m[I])
}
fn leg_stiffness<const I: usize>(r: &Row) -> Option<f64> {
    Some(r.analysis()?.leg_stiffness.as_ref()?[I])
}
fn leg_force<const I: usize>(r: &Row) -> Option<f64> {
    Some(r.analysis()?.leg_forces.as_ref()?[I])
}

const fn def(
    name: &'static str,
    unit: &'static str,
    group: Group,
    nullable: bool,
    meaning: &'static str,
    read: Read,
) -> ColumnDef {
    ColumnDef { name, unit, group, nullable, meaning, read }
}

use Group::{Default as D, Design as De, Legs as L, Load as Lo, Modes as Mo, Pose as P};
use Read::{Boolean as B, Float64 as F};

/// Every column, in canonical order: pose, default analysis, legs (lengths, stiffnesses),
/// frequencies, damping ratios, pitches, design. A selection is always written in this order.
pub const COLUMNS: [ColumnDef; 56] = [
    def("pose_id", "–", P, false, "index in the grid (C order, yaw fastest)", Read::PoseId),
    def("x_m", "m", P, false, "position of the platform frame's origin, x", Read::Coordinate(0)),
    def("y_m", "m", P, false, "position of the platform frame's origin, y", Read::Coordinate(1)),
    def("z_m", "m", P, false, "position of the platform frame's origin, z", Read::Coordinate(2)),
    def("roll_deg", "deg", P, false, "orientation, roll (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`)", Read::Coordinate(3)),
    def("pitch_deg", "deg", P, false, "orientation, pitch", Read::Coordinate(4)),
    def("yaw_deg", "deg", P, false, "orientation, yaw", Read::Coordinate(5)),
    def(
        "reachable",
        "–",
        D,
        false,
        "every leg inside its stroke (if not, the analysis columns are null)",
        Read::Reachable,
    ),
    def(
        "singular",
        "–",
        D,
        true,
        "`μ_max/μ_min > 10⁶`: the leg wrenches, weighted by stiffness and mass, are (nearly) rank-deficient — a soft pose",
        B(|r| Some(r.analysis()?.singular)),
    ),
    def(
        "f_min_hz",
        "Hz",
        D,
        true,
        "lowest undamped natural frequency `μ_min/2π` (null where a load makes the pose unstable)",
        F(|r| r.analysis()?.f_min_hz),
    ),
    def("f_max_hz", "Hz", D, true, "highest undamped natural frequency", F(|r| r.analysis()?.f_max_hz)),
    def("zeta_min", "–", D, true, "least modal damping ratio", F(|r| r.analysis()?.zeta_min)),
    def(
        "decay_min_per_s",
        "1/s",
        D,
        true,
        "slowest decay rate `−max Re λ`: how fast the last vibration dies (negative where a load makes the pose unstable: the divergence rate)",
        F(|r| Some(r.analysis()?.decay_min_per_s)),
    ),
    def(
        "min_eig",
        "mixed",
        D,
        true,
        "least eigenvalue of `ξ²K − 4N` in the frame; its sign is frame-invariant, its size is not (null for non-proportional damping)",
        F(|r| r.analysis()?.min_eig),
    ),
    def(
        "margin",
        "–",
        D,
        true,
        "`ξ²μ_min² − 4`, frame-invariant; `> 0` ⇔ over-damped (null for non-proportional damping; with a load `4(ξ²/ξ_req² − 1)`)",
        F(|r| r.analysis()?.margin),
    ),
    def("overdamped", "–", D, true, "no mode oscillates", B(|r| Some(r.analysis()?.overdamped))),
    def(
        "xi_req_s",
        "s",
        D,
        true,
        "`2/μ_min`: the least `ξ = δ/k` that over-damps this pose (null at a singular pose; with a load, the least `ξ` of dampers `ξk` on every spring that over-damps the loaded pose, null where unstable)",
        F(|r| r.analysis()?.xi_req_s),
    ),
    def("l1_m", "m", L, false, "length of leg 1 (known even when unreachable)", Read::Leg(0)),
    def("l2_m", "m", L, false, "length of leg 2", Read::Leg(1)),
    def("l3_m", "m", L, false, "length of leg 3", Read::Leg(2)),
    def("l4_m", "m", L, false, "length of leg 4", Read::Leg(3)),
    def("l5_m", "m", L, false, "length of leg 5", Read::Leg(4)),
    def("l6_m", "m", L, false, "length of leg 6", Read::Leg(5)),
    def(
        "k1_n_per_m",
        "N/m",
        L,
        true,
        "axial stiffness of leg 1 at the pose: `k(L)` with `[legs.actuator]`, else the constant",
        F(leg_stiffness::<0>),
    ),
    def("k2_n_per_m", "N/m", L, true, "axial stiffness of leg 2", F(leg_stiffness::<1>)),
    def("k3_n_per_m", "N/m", L, true, "axial stiffness of leg 3", F(leg_stiffness::<2>)),
    def("k4_n_per_m", "N/m", L, true, "axial stiffness of leg 4", F(leg_stiffness::<3>)),
    def("k5_n_per_m", "N/m", L, true, "axial stiffness of leg 5", F(leg_stiffness::<4>)),
    def("k6_n_per_m", "N/m", L, true, "axial stiffness of leg 6", F(leg_stiffness::<5>)),
    def("f1_hz", "Hz", Mo, true, "undamped natural frequency 1 (ascending)", F(frequency::<0>)),
    def("f2_hz", "Hz", Mo, true, "undamped natural frequency 2", F(frequency::<1>)),
    def("f3_hz", "Hz", Mo, true, "undamped natural frequency 3", F(frequency::<2>)),
    def("f4_hz", "Hz", Mo, true, "undamped natural frequency 4", F(frequency::<3>)),
    def("f5_hz", "Hz", Mo, true, "undamped natural frequency 5", F(frequency::<4>)),
    def("f6_hz", "Hz", Mo, true, "undamped natural frequency 6", F(frequency::<5>)),
    def("zeta1", "–", Mo, true, "damping ratio of mode 1 (by ascending frequency)", F(damping_ratio::<0>)),
    def("zeta2", "–", Mo, true, "damping ratio of mode 2", F(damping_ratio::<1>)),
    def("zeta3", "–", Mo, true, "damping ratio of mode 3", F(damping_ratio::<2>)),
    def("zeta4", "–", Mo, true, "damping ratio of mode 4", F(damping_ratio::<3>)),
    def("zeta5", "–", Mo, true, "damping ratio of mode 5", F(damping_ratio::<4>)),
    def("zeta6", "–", Mo, true, "damping ratio of mode 6", F(damping_ratio::<5>)),
    def("h1_m", "m/rad", Mo, true, "pitch of harmonic screw 1 (`inf` for a pure translation)", F(pitch::<0>)),
    def("h2_m", "m/rad", Mo, true, "pitch of harmonic screw 2", F(pitch::<1>)),
    def("h3_m", "m/rad", Mo, true, "pitch of harmonic screw 3", F(pitch::<2>)),
    def("h4_m", "m/rad", Mo, true, "pitch of harmonic screw 4", F(pitch::<3>)),
    def("h5_m", "m/rad", Mo, true, "pitch of harmonic screw 5", F(pitch::<4>)),
    def("h6_m", "m/rad", Mo, true, "pitch of harmonic screw 6", F(pitch::<5>)),
    def(
        "damping_scale_req",
        "–",
        De,
        true,
        "the least factor on every leg's damping (joints unchanged) that over-damps this pose, by Duffin's condition; `ξ_req/ξ` for proportional damping (null at a singular pose)",
        F(|r| r.analysis()?.damping_scale_req),
    ),
    def(
        "stable",
        "–",
        Lo,
        true,
        "`K ≻ 0` under the load: statically stable (false where it buckles or the legs cannot hold the load; null without a `[load]`)",
        B(|r| r.analysis()?.stable),
    ),
    def(
        "leg_force1_n",
        "N",
        Lo,
        true,
        "axial force of leg 1 holding the load, compression positive (null where the legs cannot hold it)",
        F(leg_force::<0>),
    ),
    def("leg_force2_n", "N", Lo, true, "axial force of leg 2, compression positive", F(leg_force::<1>)),
    def("leg_force3_n", "N", Lo, true, "axial force of leg 3, compression positive", F(leg_force::<2>)),
    def("leg_force4_n", "N", Lo, true, "axial force of leg 4, compression positive", F(leg_force::<3>)),
    def("leg_force5_n", "N", Lo, true, "axial force of leg 5, compression positive", F(leg_force::<4>)),
    def("leg_force6_n", "N", Lo, true, "axial force of leg 6, compression positive", F(leg_force::<5>)),
    def(
        "overloaded",
        "–",
        Lo,
        false,
        "inside the stroke, but a leg needs more than its `legs.force_max` (then not reachable)",
        Read::Overloaded,
    ),
];

/// A column of a map: an index into [`COLUMNS`] (only valid ones exist).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Column(u8);

/// The columns every map has, in order: the pose, then the default analysis.
pub const DEFAULT_COLUMNS: [Column; 17] = {
    let mut out = [Column(0); 17];
    let mut i = 0;
    while i < 17 {
        out[i] = Column(i as u8);
        i += 1;
    }
    out
};

impl Column {
    /// `pose_id`.
    pub const POSE_ID: Column = Column(0);
    /// `reachable`.
    pub const REACHABLE: Column = Column(7);
    /// `singular`.
    pub const SINGULAR: Column = Column(8);
    /// `f_min_hz`.
    pub const F_MIN: Column = Column(9);
    /// `zeta_min`.
    pub const ZETA_MIN: Column = Column(11);
    /// `decay_min_per_s`.
    pub const DECAY_MIN: Column = Column(12);
    /// `min_eig`.
    pub const MIN_EIG: Column = Column(13);
    /// `margin`.
    pub const MARGIN: Column = Column(14);
    /// `overdamped`.
    pub const OVERDAMPED: Column = Column(15);
    /// `xi_req_s`.
    pub const XI_REQ: Column = Column(16);
    /// `damping_scale_req`.
    pub const DAMPING_SCALE_REQ: Column = Column(47);
    /// `stable`.
    pub const STABLE: Column = Column(48);
    /// `overloaded`.
    pub const OVERLOADED: Column = Column(55);

    /// The grid coordinate column `i` (`x_m, y_m, z_m, roll_deg, pitch_deg, yaw_deg`, `i < 6`).
    pub fn coordinate(i: usize) -> Option<Column> {
        (i < 6).then(|| Column(1 + i as u8))
    }

    /// Every column, in canonical order.
    pub fn all() -> Vec<Column> {
        Column::every().collect()
    }

    fn every() -> impl Iterator<Item = Column> + Clone {
        (0..COLUMNS.len() as u8).map(Column)
    }

    /// The columns of a group, in order.
    pub fn group(g: Group) -> impl Iterator<Item = Column> + Clone {
        Column::every().filter(move |c| c.def().group == g)
    }

    /// The column of this name.
    pub fn named(name: &str) -> Option<Column> {
        Column::every().find(|c| c.name() == name)
    }

    /// Its definition.
    pub fn def(self) -> &'static ColumnDef {
        &COLUMNS[self.0 as usize]
    }

    /// The name, unit included.
    pub fn name(self) -> &'static str {
        self.def().name
    }

    /// The unit (`"–"`: dimensionless, a count or a flag).
    pub fn unit(self) -> &'static str {
        self.def().unit
    }

    /// The group.
    pub fn group_of(self) -> Group {
        self.def().group
    }

    /// Storage type.
    pub fn column_type(self) -> ColumnType {
        match self.def().read {
            Read::PoseId => ColumnType::UInt64,
            Read::Coordinate(_) | Read::Leg(_) | Read::Float64(_) => ColumnType::Float64,
            Read::Reachable | Read::Overloaded | Read::Boolean(_) => ColumnType::Boolean,
        }
    }

    /// Whether the column can hold nulls.
    pub fn nullable(self) -> bool {
        self.def().nullable
    }

    /// How its value is read from a row.
    pub fn read(self) -> Read {
        self.def().read
    }

    /// A leg's stiffness, `k1_n_per_m … k6_n_per_m` (the `legs` group's computed columns).
    pub fn is_leg_stiffness(self) -> bool {
        (23..29).contains(&self.0)
    }

    /// A leg's force, `leg_force1_n … leg_force6_n` (the `load` group).
    pub fn is_leg_force(self) -> bool {
        (49..55).contains(&self.0)
    }

    /// A grid coordinate (`x_m … yaw_deg`): values the grid repeats, not computed.
    pub fn is_coordinate(self) -> bool {
        matches!(self.def().read, Read::Coordinate(_))
    }
}

/// Parse a column selection: a comma list of groups (`default`, `legs`, `modes`, `all`)
/// and column names. The default columns are always written; the result is in canonical
/// order without repeats.
pub fn parse_columns(spec: &str) -> Result<Vec<Column>> {
    let selected = select_columns(spec)?;
    Ok(Column::every().filter(|c| DEFAULT_COLUMNS.contains(c) || selected.contains(c)).collect())
}

/// The columns a map of `platform` holds by default: [`DEFAULT_COLUMNS`], and the `load`
/// group when the platform has a `[load]`.
pub fn default_columns(platform: &crate::Platform) -> Vec<Column> {
    with_platform_defaults(&DEFAULT_COLUMNS, platform)
}

/// `columns` (a selection) with the default columns of `platform` ([`default_columns`]) added:
/// in canonical order without repeats.
pub fn with_platform_defaults(columns: &[Column], platform: &crate::Platform) -> Vec<Column> {
    let loaded = platform.load().is_some();
    Column::every()
        .filter(|c| DEFAULT_COLUMNS.contains(c) || columns.contains(c) || (loaded && c.group_of() == Group::Load))
        .collect()
}

/// The columns a selection names (the syntax of [`parse_columns`]), without the default
/// columns it does not name: in canonical order without repeats.
pub fn select_columns(spec: &str) -> Result<Vec<Column>> {
    let mut chosen = [false; COLUMNS.len()];
    // the groups a selection names: the column table's, but the pose columns (always written)
    let group_named = |name: &str| COLUMNS.iter().map(|d| d.group).find(|g| *g != Group::Pose && g.name() == name);
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let group = group_named(item);
        if item == "all" {
            chosen = [true; COLUMNS.len()];
        } else if let Some(g) = group {
            Column::group(g).for_each(|c| chosen[c.0 as usize] = true);
        } else if let Some(c) = Column::named(item) {
            chosen[c.0 as usize] = true;
        } else {
            let mut groups: Vec<&str> = Vec::new();
            for g in COLUMNS.iter().map(|d| d.group).filter(|g| *g != Group::Pose) {
                if !groups.contains(&g.name()) {
                    groups.push(g.name());
                }
            }
            return Err(Error::invalid(
                "columns",
                format!("{item:?}"),
                format!(
                    "unknown column; give {}, all, or column names such as l1_m, k1_n_per_m, f3_hz, zeta2, h6_m, damping_scale_req, leg_force1_n",
                    groups.join(", ")
                ),
            ));
        }
    }
    Ok(Column::every().filter(|c| chosen[c.0 as usize]).collect())
}

/// The column list as a Markdown table (`column | unit | meaning`), for the docs: one row
/// per column of the groups given, in order.
pub fn markdown_table(groups: &[Group]) -> String {
    let mut s = String::from("| column | unit | meaning |\n|---|---|---|\n");
    for c in Column::every().filter(|c| groups.contains(&c.group_of())) {
        let _ = writeln!(s, "| `{}` | {} | {} |", c.name(), c.unit(), c.def().meaning);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_carry_their_unit() {
        let names: Vec<&str> = Column::every().map(Column::name).collect();
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "{names:?}");
        for c in Column::every() {
            let suffix = match c.unit() {
                "m" | "m/rad" => "_m",
                "deg" => "_deg",
                "Hz" => "_hz",
                "1/s" => "_per_s",
                "N/m" => "_n_per_m",
                "N" => "_n",
                "s" => "_s",
                _ => "",
            };
            assert!(c.name().ends_with(suffix), "{} in {}", c.name(), c.unit());
        }
    }

    #[test]
    fn a_selection_is_what_it_names_and_parse_adds_the_default_columns() {
        let names = |cs: Vec<Column>| cs.into_iter().map(Column::name).collect::<Vec<_>>();
        assert_eq!(names(select_columns("f2_hz, legs,l3_m,pose_id").unwrap())[..2], ["pose_id", "l1_m"]);
        assert_eq!(select_columns("f2_hz, legs,l3_m").unwrap().len(), 13);
        assert_eq!(names(select_columns("zeta_min,,x_m").unwrap()), ["x_m", "zeta_min"]);
        assert_eq!(select_columns("default").unwrap(), Column::group(Group::Default).collect::<Vec<_>>());
        assert_eq!(select_columns("all").unwrap(), Column::all());
        assert!(select_columns("").unwrap().is_empty());
        assert!(select_columns("legs,f7_hz").unwrap_err().to_string().contains("\"f7_hz\""));
        for spec in ["", "legs", "f2_hz,zeta_min", "modes,legs", "all"] {
            let parsed = parse_columns(spec).unwrap();
            let selected = select_columns(spec).unwrap();
            let want: Vec<Column> =
                Column::every().filter(|c| DEFAULT_COLUMNS.contains(c) || selected.contains(c)).collect();
            assert_eq!(parsed, want, "{spec}");
            assert_eq!(parsed[..DEFAULT_COLUMNS.len()], DEFAULT_COLUMNS, "{spec}");
        }
    }

    #[test]
    fn exactly_the_row_fields_are_never_null() {
        for c in Column::every() {
            let field = matches!(
                c.read(),
                Read::PoseId | Read::Coordinate(_) | Read::Leg(_) | Read::Reachable | Read::Overloaded
            );
            assert_eq!(c.nullable(), !field, "{}", c.name());
        }
    }

    #[test]
    fn the_named_constants_are_their_columns() {
        let pairs = [
            (Column::POSE_ID, "pose_id"),
            (Column::REACHABLE, "reachable"),
            (Column::SINGULAR, "singular"),
            (Column::F_MIN, "f_min_hz"),
            (Column::ZETA_MIN, "zeta_min"),
            (Column::DECAY_MIN, "decay_min_per_s"),
            (Column::MIN_EIG, "min_eig"),
            (Column::MARGIN, "margin"),
            (Column::OVERDAMPED, "overdamped"),
            (Column::XI_REQ, "xi_req_s"),
            (Column::DAMPING_SCALE_REQ, "damping_scale_req"),
            (Column::STABLE, "stable"),
            (Column::OVERLOADED, "overloaded"),
        ];
        let f: Vec<&str> = Column::every().filter(|c| c.is_leg_force()).map(Column::name).collect();
        assert_eq!(f, ["leg_force1_n", "leg_force2_n", "leg_force3_n", "leg_force4_n", "leg_force5_n", "leg_force6_n"]);
        for (c, n) in pairs {
            assert_eq!(c.name(), n);
        }
        let coords: Vec<&str> = (0..6).filter_map(Column::coordinate).map(Column::name).collect();
        assert_eq!(coords, ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"]);
        assert!((0..6).filter_map(Column::coordinate).all(Column::is_coordinate));
        assert_eq!(Column::every().filter(|c| c.is_coordinate()).count(), 6);
        let k: Vec<&str> = Column::every().filter(|c| c.is_leg_stiffness()).map(Column::name).collect();
        assert_eq!(k, ["k1_n_per_m", "k2_n_per_m", "k3_n_per_m", "k4_n_per_m", "k5_n_per_m", "k6_n_per_m"]);
        let default: Vec<Column> = Column::group(Group::Pose).chain(Column::group(Group::Default)).collect();
        assert_eq!(default, DEFAULT_COLUMNS);
    }
}
