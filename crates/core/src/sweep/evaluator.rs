//! One platform in one frame → rows of a map: the front end of the sweep. It chooses the
//! fast kernel (the closed form with proportional damping, else its general path) or
//! the full analysis, and cuts a sweep into the pieces and windows that the CLI and the
//! Python module stream.

use std::ops::Range;

use super::columns::{Column, Group, ModeValues, Row, RowValues};
use super::grid::{Grid, checked_pose};
use crate::analysis::Analysis;
use crate::error::{Error, Result};
use crate::fast::Kernel;
use crate::fast::driver::{Driver, WARM_BLOCK, locate_lanes};
use crate::fast::lanes::MAX_LANES;
use crate::frame::FrameChoice;
use crate::platform::{Load, Platform};
use crate::pose::Pose;

/// Poses per piece: the unit of parallel work in a sweep (a whole number of warm-start
/// blocks), small enough to balance threads, large enough that a task's overhead vanishes.
pub const PIECE_POSES: u64 = 1024;

/// Poses per window: a streamed sweep evaluates, encodes and writes windows in id order,
/// so at most a few windows of rows are in memory at once.
pub const WINDOW_POSES: u64 = 1 << 15;

/// `ids` cut into the pieces of a sweep: consecutive, every piece but the first starting on
/// a warm-start block boundary (so no pose is evaluated twice), each of about
/// [`PIECE_POSES`] ids. Any cut gives the same rows; this one does the least work.
pub fn pieces(ids: Range<u64>) -> impl Iterator<Item = Range<u64>> {
    warm_pieces(ids, PIECE_POSES)
}

/// `ids` cut into consecutive pieces: every piece but the first starts on a multiple of
/// [`WARM_BLOCK`], and each holds about `size` ids (rounded up to whole blocks), at least one.
pub(crate) fn warm_pieces(ids: Range<u64>, size: u64) -> impl Iterator<Item = Range<u64>> {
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

/// Evaluates poses of one platform in one frame: the per-pose kernel of the sweep.
///
/// It uses the fast kernel for every platform: with proportional damping extreme
/// eigenvalues only (all six modes by Jacobi rotations in lanes when a per-mode column is
/// requested); otherwise (unequal dampers, a constant `δ` with a cylinder's `k(L)`, joint
/// friction, a non-zero load) its general path, the 12 damped eigenvalues in lanes (with a
/// load, its statics per lane and the damping requirement's search in lanes too). The full analysis
/// ([`Platform::analyze`]) serves the per-mode columns without proportional damping, and
/// the `design` group without proportional damping and free joints (its closed form
/// scales the legs' dampers alone). Both give the same numbers to 1e-10 (a test).
#[derive(Clone, Debug)]
pub struct Evaluator {
    platform: Platform,
    frame: FrameChoice,
    kernel: Option<Kernel>,
    /// Fill [`RowValues::leg_stiffness`] (the `k` columns of the `legs` group).
    leg_stiffness: bool,
    /// Fill [`RowValues::damping_scale_req`] (the `design` group).
    design: bool,
}

impl Evaluator {
    /// An evaluator for these columns (`min_eig` in `frame`): the fast kernel when it can
    /// serve them ([`Evaluator::is_fast`]), else the full analysis.
    pub fn new(platform: Platform, frame: FrameChoice, columns: &[Column]) -> Self {
        let needs_modes = columns.iter().any(|c| c.group_of() == Group::Modes);
        let leg_stiffness = columns.iter().any(|c| c.is_leg_stiffness());
        let design = columns.contains(&Column::DAMPING_SCALE_REQ);
        // the design factor in closed form needs proportional damping and free joints (it
        // scales the legs' dampers alone); else the full analysis's search
        let closed_form = platform.proportional_xi().is_some() && platform.joints().is_free();
        let general_design = design && !closed_form;
        // the per-mode columns on the kernel: Ball's screws, with proportional damping only
        let general_modes = needs_modes && platform.proportional_xi().is_none();
        let kernel = if general_modes || general_design {
            None
        } else {
            Kernel::new(&platform, frame).map(|k| k.with_modes(needs_modes))
        };
        Evaluator { platform, frame, kernel, leg_stiffness, design }
    }

    /// The reference evaluator: the full analysis ([`Platform::analyze`]) at every pose,
    /// every column filled — what the fast kernel is tested against, several times slower.
    pub fn reference(platform: Platform, frame: FrameChoice) -> Self {
        Evaluator { platform, frame, kernel: None, leg_stiffness: true, design: true }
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
    /// instruction set.
    #[cfg(feature = "internals")]
    pub fn with_scalar_lanes(mut self) -> Self {
        if let Some(k) = &mut self.kernel {
            k.arch = crate::fast::Isa::Scalar;
        }
        self
    }

    /// Whether the fast kernel is in use.
    pub fn is_fast(&self) -> bool {
        self.kernel.is_some()
    }

    /// The row of one pose, evaluated on its own (cold: no warm start, see
    /// [`Evaluator::evaluate_ids`]); its pose columns are [`Pose::to_array_deg`].
    pub fn evaluate(&self, pose_id: u64, pose: &Pose) -> Result<Row> {
        pose.validate()?;
        self.row(pose_id, pose.to_array_deg(), pose)
    }

    /// The row of pose `id` of `grid`, on its own (cold), with the grid's coordinates.
    pub fn evaluate_id(&self, grid: &Grid, id: u64) -> Result<Row> {
        Self::check_ids(grid, &(id..id + 1))?;
        let coordinates = grid.coordinates_deg(id);
        self.row(id, coordinates, &checked_pose(id, &coordinates)?)
    }

    fn row(&self, pose_id: u64, coordinates: [f64; 6], pose: &Pose) -> Result<Row> {
        if let Some(kernel) = &self.kernel {
            let mut row = Driver { platform: &self.platform, kernel }.row(pose_id, coordinates, pose)?;
            self.finish_fast(std::slice::from_mut(&mut row));
            return Ok(row);
        }
        let (_, lengths, reachable) = locate_lanes(pulp::Scalar::new(), &self.platform, &[*pose; MAX_LANES]);
        let row = Row {
            pose_id,
            coordinates_deg: coordinates,
            leg_lengths: lengths[0],
            reachable: reachable[0],
            overloaded: false,
            values: None,
        };
        if !row.reachable {
            return Ok(row);
        }
        let analysis = self.platform.analyze(pose, self.frame)?;
        if analysis.overloaded {
            return Ok(Row { reachable: false, overloaded: true, ..row });
        }
        let mut values = row_values(&analysis);
        if self.leg_stiffness {
            values.leg_stiffness = Some(Box::new(analysis.leg_stiffness));
        }
        if self.design {
            values.damping_scale_req = analysis.damping_scale_req()?;
        }
        Ok(Row { values: Some(values), ..row })
    }

    /// The columns the fast kernel leaves to the evaluator, in rows it made: the legs'
    /// stiffness at the row's lengths, and the damping design in closed form (asked for,
    /// the kernel is used with proportional damping and free joints only: `D_legs = ξK`
    /// and no joint terms, so the factor is `ξ_req/ξ`; the full analysis's general search
    /// agrees, a test).
    fn finish_fast(&self, rows: &mut [Row]) {
        // a zero `[load]` (the kernel leaves its columns empty: it is the unloaded model):
        // the legs carry nothing, and the platform stands where it is not singular, as the
        // full analysis says
        let zero_load = self.platform.load().is_some_and(Load::is_zero);
        if !self.leg_stiffness && !self.design && !zero_load {
            return;
        }
        let xi = self.platform.proportional_xi();
        for row in rows {
            let lengths = row.leg_lengths;
            if let Some(v) = &mut row.values {
                if zero_load {
                    v.stable = Some(!v.singular);
                    v.leg_forces = Some(Box::new([0.0; 6]));
                }
                if self.leg_stiffness {
                    v.leg_stiffness = Some(Box::new(self.platform.legs.stiffness_at(&lengths)));
                }
                if self.design {
                    v.damping_scale_req = match (v.xi_req_s, xi) {
                        (Some(req), Some(xi)) if xi > 0.0 => Some(req / xi),
                        _ => None,
                    };
                }
            }
        }
    }

    fn check_ids(grid: &Grid, ids: &Range<u64>) -> Result<()> {
        if ids.end > grid.pose_count() {
            return Err(Error::invalid(
                "pose ids",
                format!("{}..{}", ids.start, ids.end),
                format!("must lie in the grid's 0..{}", grid.pose_count()),
            ));
        }
        Ok(())
    }

    /// Append the rows of the pose ids `ids` of `grid` to `out`, in id order.
    ///
    /// With the fast kernel, consecutive poses are warm-started: the extreme-eigenvalue
    /// iterations of a pose start next to the previous pose's eigenvalues (used only where
    /// provably below the spectrum), which saves about half of their steps. So that the
    /// rows depend on the pose id alone, never on how a sweep is split, the chains run
    /// inside aligned blocks of 64 ids: the first pose of a block starts cold, and a pose
    /// is warm-started from the previous id only if that id is in the same block, on the
    /// same line of the grid (the previous value of its fastest-varying axis, not the wrap
    /// to the next line), and was reachable and evaluated without error. A range that
    /// starts inside a block first evaluates (and discards) the block's earlier poses.
    /// The rows can therefore differ from [`Evaluator::evaluate_id`]'s in the last bits
    /// (both agree with the full analysis to 1e-10, tested), and are bit-identical for any
    /// split of an id range into calls. Without the fast kernel this is
    /// [`Evaluator::evaluate_id`] per id.
    ///
    /// Errors as [`Evaluator::evaluate_id`]'s for an id of `ids` (then `out` is left as it
    /// was), or if `ids` goes beyond the grid.
    pub fn evaluate_ids(&self, grid: &Grid, ids: Range<u64>, out: &mut Vec<Row>) -> Result<()> {
        if ids.is_empty() {
            return Ok(());
        }
        Self::check_ids(grid, &ids)?;
        let before = out.len();
        out.reserve((ids.end - ids.start) as usize);
        let done = match &self.kernel {
            None => ids.clone().try_for_each(|id| self.evaluate_id(grid, id).map(|row| out.push(row))),
            Some(kernel) => {
                out.resize(before + (ids.end - ids.start) as usize, placeholder_row());
                let done = Driver { platform: &self.platform, kernel }.grid_rows(grid, ids, &mut out[before..]);
                self.finish_fast(&mut out[before..]);
                done
            }
        };
        if done.is_err() {
            out.truncate(before);
        }
        done
    }

    /// Append the rows of a table's poses to `out`: `coordinates` are the pose columns
    /// (`x, y, z` m, `roll, pitch, yaw` deg, kept as given), pose ids `first_id`,
    /// `first_id + 1`, …; each row is evaluated on its own (cold, no warm start), several
    /// at a time in SIMD lanes, the same bits as one by one. On an error (the first
    /// failing pose's, in order) `out` is left as it was.
    pub fn evaluate_table_deg(&self, first_id: u64, coordinates: &[[f64; 6]], out: &mut Vec<Row>) -> Result<()> {
        let before = out.len();
        let one = |id: u64, c: &[f64; 6]| self.row(id, *c, &checked_pose(id, c)?);
        let done = match &self.kernel {
            None => coordinates.iter().zip(first_id..).try_for_each(|(c, id)| one(id, c).map(|row| out.push(row))),
            Some(kernel) => {
                out.resize(before + coordinates.len(), placeholder_row());
                let done =
                    Driver { platform: &self.platform, kernel }.table_rows(first_id, coordinates, &mut out[before..]);
                self.finish_fast(&mut out[before..]);
                done
            }
        };
        if done.is_err() {
            out.truncate(before);
            // one pose at a time, in order, for the first failing pose's error
            let first = coordinates.iter().zip(first_id..).find_map(|(c, id)| one(id, c).err());
            return Err(first.unwrap_or_else(|| done.unwrap_err()));
        }
        done
    }
}

fn placeholder_row() -> Row {
    Row {
        pose_id: 0,
        coordinates_deg: [0.0; 6],
        leg_lengths: [0.0; 6],
        reachable: false,
        overloaded: false,
        values: None,
    }
}

/// The analysis columns of an [`Analysis`] (all of them, modes included).
pub(crate) fn row_values(a: &Analysis) -> RowValues {
    let pitches_m = a.modes.pitches();
    let f = a.modes.frequencies_hz();
    // an unstable pose (a load makes K indefinite) has no frequencies or damping ratios
    let stable = a.stable != Some(false);
    RowValues {
        singular: a.singular,
        f_min_hz: stable.then_some(f[0]),
        f_max_hz: stable.then_some(f[5]),
        zeta_min: stable.then(|| a.damped.zeta_min()),
        decay_min_per_s: a.damped.decay_min_per_s,
        min_eig: a.overdamping.min_eig,
        margin: a.overdamping.margin,
        overdamped: a.overdamping.overdamped,
        xi_req_s: a.overdamping.xi_req_s,
        modes: stable
            .then(|| Box::new(ModeValues { frequencies_hz: f, damping_ratios: a.damped.damping_ratios, pitches_m })),
        leg_stiffness: None,
        damping_scale_req: None,
        stable: a.stable,
        leg_forces: a.leg_forces.map(Box::new),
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
