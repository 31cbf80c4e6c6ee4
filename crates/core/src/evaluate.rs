//! One pose → one row of the sweep's columns (the README's *Columns*). The column names, their units and
//! their types exist here once; the CLI and the Python module only write them.

#![allow(
    clippy::inline_always,
    reason = "generic SIMD code must inline into the body `pulp` compiles for the instruction set (lanes.rs)"
)]

use std::ops::Range;

use crate::analysis::Analysis;
use crate::error::{Error, Result};
use crate::frame::FrameChoice;
use crate::grid::{Grid, pose_from_coordinates};
use pulp::{Scalar, WithSimd};

use crate::kernel::{Chain, DefaultValues, Kernel, Located};
use crate::lanes::{F, MAX_LANES};
use crate::platform::Platform;
use crate::pose::Pose;

/// Length of the aligned blocks of pose ids inside which [`Evaluator::evaluate_ids`]
/// warm-starts each pose from the one before (ids `b·WARM_BLOCK .. (b+1)·WARM_BLOCK`).
///
/// Callers that split a sweep into pieces (threads, windows, shards) do the least work
/// when the pieces start on multiples of it; any split gives the same rows.
pub const WARM_BLOCK: u64 = 64;

/// `ids` cut into consecutive pieces for parallel [`Evaluator::evaluate_ids`] calls: every
/// piece but the first starts on a multiple of [`WARM_BLOCK`] (so no pose is evaluated
/// twice), and each holds about `size` ids (rounded up to whole blocks), at least one.
pub fn warm_pieces(ids: Range<u64>, size: u64) -> impl Iterator<Item = Range<u64>> {
    let step = size.max(1).div_ceil(WARM_BLOCK) * WARM_BLOCK;
    let mut lo = ids.start;
    std::iter::from_fn(move || {
        (lo < ids.end).then(|| {
            // the next multiple of `step` above `lo` (a multiple of WARM_BLOCK too)
            let hi = ids.end.min((lo / step + 1).saturating_mul(step));
            let piece = lo..hi;
            lo = hi;
            piece
        })
    })
}

/// A column of the sweep output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Column {
    /// `pose_id`: index in the grid (C order, yaw fastest).
    PoseId,
    /// `x_m`, `y_m`, `z_m`, `roll_deg`, `pitch_deg`, `yaw_deg` (index 0–5).
    Coord(u8),
    /// `reachable`: every leg inside its stroke.
    Reachable,
    /// `singular`: condition number of `W` above [`crate::SINGULAR_CONDITION`].
    Singular,
    /// `f_min_hz`: lowest undamped frequency `μ_min/2π`.
    FMin,
    /// `f_max_hz`: highest undamped frequency.
    FMax,
    /// `zeta_min`: least modal damping ratio.
    ZetaMin,
    /// `decay_min_per_s`: slowest decay rate `−max Re λ`, 1/s.
    DecayMin,
    /// `min_eig`: least eigenvalue of `ξ²K − 4N` in the chosen frame (mixed units; null
    /// when damping is not proportional).
    MinEig,
    /// `margin`: `ξ²μ_min² − 4` (null when damping is not proportional).
    Margin,
    /// `overdamped`: no eigen-solution oscillates.
    Overdamped,
    /// `xi_req_s`: `2/μ_min`, the least `ξ = δ/k` that over-damps this pose (null when
    /// singular).
    XiReq,
    /// `l1_m … l6_m`: leg lengths.
    Leg(u8),
    /// `f1_hz … f6_hz`: undamped frequencies, ascending.
    Freq(u8),
    /// `zeta1 … zeta6`: modal damping ratios, by ascending frequency.
    Zeta(u8),
    /// `h1_m … h6_m`: pitches of the harmonic screws (m/rad; `inf` for a pure translation).
    HarmonicPitch(u8),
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

const COORD_NAMES: [&str; 6] = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"];

/// The default columns, in order.
pub const DEFAULT_COLUMNS: [Column; 17] = [
    Column::PoseId,
    Column::Coord(0),
    Column::Coord(1),
    Column::Coord(2),
    Column::Coord(3),
    Column::Coord(4),
    Column::Coord(5),
    Column::Reachable,
    Column::Singular,
    Column::FMin,
    Column::FMax,
    Column::ZetaMin,
    Column::DecayMin,
    Column::MinEig,
    Column::Margin,
    Column::Overdamped,
    Column::XiReq,
];

impl Column {
    /// The column's name, unit included.
    pub fn name(&self) -> String {
        match *self {
            Column::PoseId => "pose_id".into(),
            Column::Coord(i) => COORD_NAMES[i as usize].into(),
            Column::Reachable => "reachable".into(),
            Column::Singular => "singular".into(),
            Column::FMin => "f_min_hz".into(),
            Column::FMax => "f_max_hz".into(),
            Column::ZetaMin => "zeta_min".into(),
            Column::DecayMin => "decay_min_per_s".into(),
            Column::MinEig => "min_eig".into(),
            Column::Margin => "margin".into(),
            Column::Overdamped => "overdamped".into(),
            Column::XiReq => "xi_req_s".into(),
            Column::Leg(i) => format!("l{}_m", i + 1),
            Column::Freq(i) => format!("f{}_hz", i + 1),
            Column::Zeta(i) => format!("zeta{}", i + 1),
            Column::HarmonicPitch(i) => format!("h{}_m", i + 1),
        }
    }

    /// Storage type.
    pub fn column_type(&self) -> ColumnType {
        match self {
            Column::PoseId => ColumnType::UInt64,
            Column::Reachable | Column::Singular | Column::Overdamped => ColumnType::Boolean,
            _ => ColumnType::Float64,
        }
    }

    /// Whether the column can hold nulls (the analysis columns, null on unreachable poses).
    pub fn nullable(&self) -> bool {
        !matches!(self, Column::PoseId | Column::Coord(_) | Column::Reachable | Column::Leg(_))
    }

    /// Every column: default, then legs, modes (frequencies, damping ratios, pitches).
    pub fn all() -> Vec<Column> {
        let mut v = DEFAULT_COLUMNS.to_vec();
        v.extend(group("legs").unwrap_or_default());
        v.extend(group("modes").unwrap_or_default());
        v
    }
}

fn group(name: &str) -> Option<Vec<Column>> {
    match name {
        "default" => Some(DEFAULT_COLUMNS.to_vec()),
        "legs" => Some((0..6).map(Column::Leg).collect()),
        "modes" => Some(
            (0..6).map(Column::Freq).chain((0..6).map(Column::Zeta)).chain((0..6).map(Column::HarmonicPitch)).collect(),
        ),
        "all" => Some(Column::all()),
        _ => None,
    }
}

/// Parse a column selection: a comma list of groups (`default`, `legs`, `modes`, `all`)
/// and column names. The default columns are always written; the result is in canonical
/// order (default, legs, frequencies, damping ratios, pitches) without repeats.
pub fn parse_columns(spec: &str) -> Result<Vec<Column>> {
    let all = Column::all();
    let mut chosen = DEFAULT_COLUMNS.to_vec();
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if let Some(g) = group(item) {
            chosen.extend(g);
        } else if let Some(c) = all.iter().find(|c| c.name() == item) {
            chosen.push(*c);
        } else {
            return Err(Error::invalid(
                "columns",
                format!("{item:?}"),
                "unknown column; give default, legs, modes, all, or column names such as l1_m, f3_hz, zeta2, h6_m",
            ));
        }
    }
    Ok(all.into_iter().filter(|c| chosen.contains(c)).collect())
}

/// One row: a pose and its analysis. Analysis fields are `None` on unreachable poses.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Index in the grid.
    pub pose_id: u64,
    /// `x, y, z` (m), `roll, pitch, yaw` (deg).
    pub coordinates: [f64; 6],
    /// Leg lengths, m (known even when unreachable: they say why).
    pub leg_lengths: [f64; 6],
    /// Every leg inside its stroke.
    pub reachable: bool,
    /// The analysis, `None` when unreachable.
    pub values: Option<RowValues>,
}

/// The analysis columns of a reachable pose.
#[derive(Clone, Debug, PartialEq)]
pub struct RowValues {
    /// `μ_max/μ_min` above [`crate::SINGULAR_CONDITION`].
    pub singular: bool,
    /// Lowest undamped frequency, Hz.
    pub f_min_hz: f64,
    /// Highest undamped frequency, Hz.
    pub f_max_hz: f64,
    /// Least modal damping ratio.
    pub zeta_min: f64,
    /// `−max Re λ`, 1/s.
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
}

/// The per-mode columns.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeValues {
    /// Undamped frequencies, Hz, ascending.
    pub frequencies_hz: [f64; 6],
    /// Modal damping ratios by ascending frequency.
    pub damping_ratios: [f64; 6],
    /// Harmonic-screw pitches, m/rad (`inf` for a pure translation).
    pub pitches_m: [f64; 6],
}

/// A value of one cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// An integer.
    UInt64(u64),
    /// A float or null.
    Float64(Option<f64>),
    /// A boolean or null.
    Boolean(Option<bool>),
}

impl Row {
    /// The cell of a column.
    pub fn value(&self, c: Column) -> Value {
        let v = self.values.as_ref();
        let f = |g: &dyn Fn(&RowValues) -> Option<f64>| Value::Float64(v.and_then(g));
        match c {
            Column::PoseId => Value::UInt64(self.pose_id),
            Column::Coord(i) => Value::Float64(Some(self.coordinates[i as usize])),
            Column::Reachable => Value::Boolean(Some(self.reachable)),
            Column::Singular => Value::Boolean(v.map(|v| v.singular)),
            Column::Overdamped => Value::Boolean(v.map(|v| v.overdamped)),
            Column::FMin => f(&|v| Some(v.f_min_hz)),
            Column::FMax => f(&|v| Some(v.f_max_hz)),
            Column::ZetaMin => f(&|v| Some(v.zeta_min)),
            Column::DecayMin => f(&|v| Some(v.decay_min_per_s)),
            Column::MinEig => f(&|v| v.min_eig),
            Column::Margin => f(&|v| v.margin),
            Column::XiReq => f(&|v| v.xi_req_s),
            Column::Leg(i) => Value::Float64(Some(self.leg_lengths[i as usize])),
            Column::Freq(i) => f(&|v| v.modes.as_ref().map(|m| m.frequencies_hz[i as usize])),
            Column::Zeta(i) => f(&|v| v.modes.as_ref().map(|m| m.damping_ratios[i as usize])),
            Column::HarmonicPitch(i) => f(&|v| v.modes.as_ref().map(|m| m.pitches_m[i as usize])),
        }
    }
}

/// Evaluates poses of one platform in one frame: the per-pose kernel of the sweep.
///
/// With proportional damping and no per-mode column requested it uses the fast kernel
/// (extreme eigenvalues only, see [`DefaultValues`]); otherwise the full analysis
/// ([`Platform::analyze`]). Both give the same numbers (a test).
#[derive(Clone, Debug)]
pub struct Evaluator {
    platform: Platform,
    frame: FrameChoice,
    kernel: Option<Kernel>,
}

impl Evaluator {
    /// An evaluator for every column (`min_eig` in `frame`).
    pub fn new(platform: Platform, frame: FrameChoice) -> Self {
        Evaluator { platform, frame, kernel: None }
    }

    /// An evaluator for these columns: the fast kernel when it can serve them.
    pub fn for_columns(platform: Platform, frame: FrameChoice, columns: &[Column]) -> Self {
        let needs_modes =
            columns.iter().any(|c| matches!(c, Column::Freq(_) | Column::Zeta(_) | Column::HarmonicPitch(_)));
        let kernel = if needs_modes { None } else { Kernel::new(&platform, frame) };
        Evaluator { platform, frame, kernel }
    }

    /// The platform.
    pub fn platform(&self) -> &Platform {
        &self.platform
    }

    /// The frame of `min_eig`.
    pub fn frame(&self) -> FrameChoice {
        self.frame
    }

    /// This evaluator running its lane code on the scalar instance (one pose per lane)
    /// whatever the CPU has: for tests that the rows are the same bits on every
    /// instruction set. Not part of the stable API.
    #[doc(hidden)]
    pub fn with_scalar_lanes(mut self) -> Self {
        if let Some(k) = &mut self.kernel {
            k.arch = pulp::Arch::Scalar;
        }
        self
    }

    /// Whether the fast default-column kernel is in use.
    pub fn is_fast(&self) -> bool {
        self.kernel.is_some()
    }

    /// One row from grid coordinates (`x, y, z` m, `roll, pitch, yaw` deg), evaluated on
    /// its own (cold: no warm start, see [`Evaluator::evaluate_ids`]).
    pub fn evaluate(&self, pose_id: u64, coordinates: [f64; 6]) -> Result<Row> {
        let pose = finite_pose(pose_id, coordinates)?;
        let sc = Scalar::new();
        let (located, lengths, reachable) = self.locate_lanes(sc, &[pose; MAX_LANES]);
        let row = Row { pose_id, coordinates, leg_lengths: lengths[0], reachable: reachable[0], values: None };
        if !row.reachable {
            return Ok(row);
        }
        let values = match &self.kernel {
            Some(k) => kernel_row_values(&k.evaluate(&located, &pose)?),
            None => row_values(&self.platform.analyze(&pose, self.frame)?),
        };
        Ok(Row { values: Some(values), ..row })
    }

    /// Append the rows of the pose ids `ids` of `grid` to `out`, in id order.
    ///
    /// With the fast kernel, consecutive poses are warm-started: the extreme-eigenvalue
    /// iterations of a pose start next to the previous pose's eigenvalues (used only where
    /// provably below the spectrum, see [`crate::kernel_extremes_warm`]), which saves about
    /// half of their steps. So that the rows depend on the pose id alone, never on how a
    /// sweep is split, the chains run inside aligned blocks of [`WARM_BLOCK`] ids: the first
    /// pose of a block starts cold, and a pose is warm-started from the previous id only if
    /// that id is in the same block, on the same line of the grid (the previous value of
    /// its fastest-varying axis, not the wrap to the next line), and was reachable and
    /// evaluated without error. A range
    /// that starts inside a block first evaluates (and discards) the block's earlier poses.
    /// The rows can therefore differ from [`Evaluator::evaluate`]'s in the last bits (both
    /// agree with the full analysis to 1e-10, tested), and are bit-identical for any split of an id
    /// range into calls. Without the fast kernel this is [`Evaluator::evaluate`] per id.
    ///
    /// Errors as [`Evaluator::evaluate`]'s for an id of `ids` (then `out` is left as it
    /// was), or if `ids` goes beyond the grid.
    pub fn evaluate_ids(&self, grid: &Grid, ids: Range<u64>, out: &mut Vec<Row>) -> Result<()> {
        if ids.is_empty() {
            return Ok(());
        }
        if ids.end > grid.len() {
            return Err(Error::invalid(
                "pose ids",
                format!("{}..{}", ids.start, ids.end),
                format!("must lie in the grid's 0..{}", grid.len()),
            ));
        }
        let before = out.len();
        out.reserve((ids.end - ids.start) as usize);
        let done = self.append_ids(grid, ids, out);
        if done.is_err() {
            out.truncate(before);
        }
        done
    }

    fn append_ids(&self, grid: &Grid, ids: Range<u64>, out: &mut Vec<Row>) -> Result<()> {
        let Some(kernel) = &self.kernel else {
            for id in ids {
                out.push(self.evaluate(id, grid.coordinates(id))?);
            }
            return Ok(());
        };
        let before = out.len();
        out.resize(before + (ids.end - ids.start) as usize, placeholder_row());
        let rows = &mut out[before..];
        let done = kernel.arch.dispatch(Blocks { ev: self, kernel, grid, ids: ids.clone(), rows: &mut *rows });
        if done.is_err() {
            // one pose at a time, in id order, for the first failing id's error
            return Blocks { ev: self, kernel, grid, ids, rows }.with_simd(pulp::Scalar::new());
        }
        done
    }

    /// The warm-start blocks of `ids`, one per SIMD lane at a time, into `rows` (one row per
    /// id, in order).
    #[inline(always)]
    fn append_blocks<S: pulp::Simd>(
        &self,
        s: S,
        kernel: &Kernel,
        grid: &Grid,
        ids: Range<u64>,
        rows: &mut [Row],
    ) -> Result<()> {
        let lanes = F::<S>::LANES as u64;
        // ids along one line of the grid: the count of its fastest-varying axis
        let line = grid.axes.iter().rev().find(|a| a.count > 1).map_or(u64::MAX, |a| a.count);
        let blocks = ids.start / WARM_BLOCK..ids.end.div_ceil(WARM_BLOCK);
        let mut first = blocks.start;
        while first < blocks.end {
            let group = first..blocks.end.min(first + lanes);
            first = group.end;
            let mut chains = [Chain::default(); MAX_LANES];
            for t in 0..WARM_BLOCK {
                // this step of each block, one per lane
                let mut poses = [Pose::default(); MAX_LANES];
                let mut which = [(0u64, [0.0; 6]); MAX_LANES];
                let mut valid = [false; MAX_LANES];
                for (j, b) in group.clone().enumerate() {
                    let id = b * WARM_BLOCK + t;
                    if id >= ids.end {
                        continue;
                    }
                    if id.is_multiple_of(line) {
                        chains[j] = Chain::default();
                    }
                    let coordinates = grid.coordinates(id);
                    match finite_pose(id, coordinates) {
                        Ok(p) => (poses[j], which[j], valid[j]) = (p, (id, coordinates), true),
                        Err(e) if id >= ids.start => return Err(e),
                        Err(_) => chains[j] = Chain::default(),
                    }
                }
                self.step_lanes(s, kernel, &mut poses, &mut which, valid, &mut chains, rows, ids.start)?;
            }
        }
        Ok(())
    }

    /// One step of the lanes: lane `j` (where `valid[j]`) is pose `poses[j]` of id and
    /// coordinates `which[j]`, warm-started from `chains[j]` (then appended to it, or the
    /// chain emptied where the pose is unreachable). The row of an id `≥ base` is filled in
    /// `rows[id − base]`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn step_lanes<S: pulp::Simd>(
        &self,
        s: S,
        kernel: &Kernel,
        poses: &mut [Pose; MAX_LANES],
        which: &mut [(u64, [f64; 6]); MAX_LANES],
        valid: [bool; MAX_LANES],
        chains: &mut [Chain; MAX_LANES],
        rows: &mut [Row],
        base: u64,
    ) -> Result<()> {
        let Some(first) = valid.iter().position(|&v| v) else { return Ok(()) };
        // idle lanes repeat a valid pose (computed, discarded)
        for j in 0..MAX_LANES {
            if !valid[j] {
                (poses[j], which[j]) = (poses[first], which[first]);
            }
        }
        let (located, lengths, reachable) = self.locate_lanes(s, poses);
        let mut live = [false; MAX_LANES];
        let mut starts = [[f64::NAN; 3]; MAX_LANES];
        for j in (0..MAX_LANES).filter(|&j| valid[j]) {
            live[j] = reachable[j];
            if live[j] {
                starts[j] = chains[j].starts();
            } else {
                chains[j] = Chain::default();
            }
            let (id, coordinates) = which[j];
            if let Some(k) = id.checked_sub(base) {
                // in place: the row holds no values yet
                let row = &mut rows[k as usize];
                (row.pose_id, row.coordinates, row.leg_lengths, row.reachable) =
                    (id, coordinates, lengths[j], reachable[j]);
            }
        }
        if !live.iter().any(|&v| v) {
            return Ok(());
        }
        let mut values = [(DefaultValues::default(), [0.0; 3]); MAX_LANES];
        kernel.evaluate_lanes(s, &located, poses, live, &starts, &mut values)?;
        for j in (0..MAX_LANES).filter(|&j| live[j]) {
            let (v, raw) = &values[j];
            chains[j].push(*raw);
            if let Some(k) = which[j].0.checked_sub(base) {
                rows[k as usize].values = Some(kernel_row_values(v));
            }
        }
        Ok(())
    }

    /// Append the rows of the poses at grid coordinates `coordinates` (as
    /// [`Evaluator::evaluate`]'s, pose ids `first_id`, `first_id + 1`, …) to `out`: the same
    /// rows as [`Evaluator::evaluate`] on each, bit for bit (cold, no warm start), several
    /// at a time in SIMD lanes. On an error (the first pose's that fails, in order) `out`
    /// is left as it was.
    pub fn evaluate_poses(&self, first_id: u64, coordinates: &[[f64; 6]], out: &mut Vec<Row>) -> Result<()> {
        let before = out.len();
        let done = match &self.kernel {
            None => coordinates
                .iter()
                .zip(first_id..)
                .try_for_each(|(c, id)| self.evaluate(id, *c).map(|row| out.push(row))),
            Some(kernel) => {
                out.resize(before + coordinates.len(), placeholder_row());
                let rows = &mut out[before..];
                kernel.arch.dispatch(Poses { ev: self, kernel, first_id, coordinates, rows })
            }
        };
        if done.is_err() {
            out.truncate(before);
            // one pose at a time, in order, for the first failing pose's error
            let first = coordinates.iter().zip(first_id..).find_map(|(c, id)| self.evaluate(id, *c).err());
            return Err(first.unwrap_or_else(|| done.unwrap_err()));
        }
        done
    }

    /// [`Evaluator::evaluate_poses`] with the fast kernel: lanes of consecutive poses.
    #[inline(always)]
    fn poses_lanes<S: pulp::Simd>(
        &self,
        s: S,
        kernel: &Kernel,
        first_id: u64,
        coordinates: &[[f64; 6]],
        rows: &mut [Row],
    ) -> Result<()> {
        for (k, chunk) in coordinates.chunks(F::<S>::LANES).enumerate() {
            let mut poses = [Pose::default(); MAX_LANES];
            let mut which = [(0u64, [0.0; 6]); MAX_LANES];
            let mut valid = [false; MAX_LANES];
            for (j, c) in chunk.iter().enumerate() {
                let id = first_id + (k * F::<S>::LANES + j) as u64;
                (poses[j], which[j], valid[j]) = (finite_pose(id, *c)?, (id, *c), true);
            }
            let mut cold = [Chain::default(); MAX_LANES];
            self.step_lanes(s, kernel, &mut poses, &mut which, valid, &mut cold, rows, first_id)?;
        }
        Ok(())
    }

    /// Each lane's legs, their lengths and its reachability (every lane is computed; those
    /// beyond [`F::LANES`] are false and zero).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn locate_lanes<S: pulp::Simd>(
        &self,
        s: S,
        poses: &[Pose; MAX_LANES],
    ) -> (Located<S>, [[f64; 6]; MAX_LANES], [bool; MAX_LANES]) {
        let mut rot = [[[0.0; MAX_LANES]; 3]; 3];
        let mut pos = [[0.0; MAX_LANES]; 3];
        for (j, p) in poses.iter().enumerate() {
            let r = p.rotation.matrix();
            for a in 0..3 {
                for b in 0..3 {
                    rot[a][b][j] = r[(a, b)];
                }
                pos[a][j] = p.position[a];
            }
        }
        let rotation = rot.map(|r| r.map(|x| F::load(s, &x)));
        let pos = pos.map(|x| F::load(s, &x));
        let mut legs = [[F::splat(s, 0.0); 3]; 6];
        let mut lengths = [F::splat(s, 0.0); 6];
        for i in 0..6 {
            // p + R b − a
            let (b, a) = (self.platform.platform_joints[i], self.platform.base_joints[i]);
            let mut l = [F::splat(s, 0.0); 3];
            for r in 0..3 {
                l[r] = pos[r] + (rotation[r][0] * b.x + rotation[r][1] * b.y + rotation[r][2] * b.z) - a[r];
            }
            (legs[i], lengths[i]) = (l, (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt());
        }
        let stored = lengths.map(F::store);
        let per_lane: [[f64; 6]; MAX_LANES] = std::array::from_fn(|j| std::array::from_fn(|i| stored[i][j]));
        // the one reachability rule, per lane
        let reachable =
            std::array::from_fn(|j| j < F::<S>::LANES && per_lane[j].iter().all(|&l| self.platform.legs.in_stroke(l)));
        (Located { rotation, legs, lengths }, per_lane, reachable)
    }
}

/// The pose at grid coordinates; an error naming the pose and axis unless all are finite.
fn finite_pose(pose_id: u64, coordinates: [f64; 6]) -> Result<Pose> {
    for (n, v) in crate::grid::AXES.iter().zip(coordinates) {
        if !v.is_finite() {
            return Err(Error::invalid(format!("pose {pose_id} {n}"), v, "must be finite"));
        }
    }
    Ok(pose_from_coordinates(&coordinates))
}

/// [`Evaluator::append_blocks`] for [`pulp::Arch::dispatch`].
struct Blocks<'a> {
    ev: &'a Evaluator,
    kernel: &'a Kernel,
    grid: &'a Grid,
    ids: Range<u64>,
    rows: &'a mut [Row],
}

impl pulp::WithSimd for Blocks<'_> {
    type Output = Result<()>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, s: S) -> Result<()> {
        self.ev.append_blocks(s, self.kernel, self.grid, self.ids, self.rows)
    }
}

/// [`Evaluator::poses_lanes`] for [`pulp::Arch::dispatch`].
struct Poses<'a> {
    ev: &'a Evaluator,
    kernel: &'a Kernel,
    first_id: u64,
    coordinates: &'a [[f64; 6]],
    rows: &'a mut [Row],
}

impl pulp::WithSimd for Poses<'_> {
    type Output = Result<()>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, s: S) -> Result<()> {
        self.ev.poses_lanes(s, self.kernel, self.first_id, self.coordinates, self.rows)
    }
}

fn placeholder_row() -> Row {
    Row { pose_id: 0, coordinates: [0.0; 6], leg_lengths: [0.0; 6], reachable: false, values: None }
}

/// The analysis columns from the fast kernel's values.
fn kernel_row_values(v: &DefaultValues) -> RowValues {
    let hz = |mu2: f64| mu2.sqrt() / std::f64::consts::TAU;
    RowValues {
        singular: v.singular,
        f_min_hz: hz(v.mu_squared_min),
        f_max_hz: hz(v.mu_squared_max),
        zeta_min: v.zeta_min,
        decay_min_per_s: v.decay_min_per_s,
        min_eig: Some(v.min_eig),
        margin: Some(v.margin),
        overdamped: v.margin > 0.0,
        xi_req_s: v.xi_req_s,
        modes: None,
    }
}

/// The analysis columns of an [`Analysis`] (all of them, modes included).
pub fn row_values(a: &Analysis) -> RowValues {
    let pitches_m = std::array::from_fn(|i| {
        crate::screw::screw_axis(&a.modes.screws.column(i).into_owned()).map_or(0.0, |ax| ax.pitch)
    });
    let f = a.modes.frequencies_hz();
    RowValues {
        singular: a.singular,
        f_min_hz: f[0],
        f_max_hz: f[5],
        zeta_min: a.damped.zeta_min(),
        decay_min_per_s: a.damped.decay_min_per_s,
        min_eig: a.overdamping.min_eig,
        margin: a.overdamping.margin,
        overdamped: a.overdamping.overdamped,
        xi_req_s: a.overdamping.xi_required_s,
        modes: Some(Box::new(ModeValues { frequencies_hz: f, damping_ratios: a.damped.damping_ratios, pitches_m })),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warm_pieces_cover_the_ids_once_on_block_boundaries() {
        for (start, end, size) in [(0, 0, 100), (0, 1, 1), (5, 6, 1000), (0, 1000, 100), (37, 10_000, 1), (63, 129, 64)]
            .into_iter()
            .chain((0..50).map(|i| (i * 37 % 211, 500 + i * 91, 1 + i * 13)))
        {
            let pieces: Vec<_> = warm_pieces(start..end, size).collect();
            let mut next = start;
            for (k, p) in pieces.iter().enumerate() {
                assert_eq!(p.start, next, "{start}..{end} by {size}: {pieces:?}");
                assert!(p.end > p.start);
                if k > 0 {
                    assert_eq!(p.start % WARM_BLOCK, 0, "{pieces:?}");
                }
                let blocks = size.div_ceil(WARM_BLOCK);
                assert!(p.end - p.start <= blocks * WARM_BLOCK, "{pieces:?}");
                next = p.end;
            }
            assert_eq!(next, end.max(start), "{start}..{end} by {size}");
        }
    }
}
