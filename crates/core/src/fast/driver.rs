//! The sweep's SIMD driver: poses into lanes, warm-start chains along the grid's lines
//! inside aligned blocks of [`WARM_BLOCK`] ids, and each lane's row out. Generic over
//! `pulp::Simd` (AVX2 on four poses at once where the CPU has it, else scalar), with the
//! same bits per pose either way.

#![allow(
    clippy::inline_always,
    reason = "generic SIMD code must inline into the body `pulp` compiles for the instruction set (lanes.rs)"
)]

use std::ops::Range;

use pulp::WithSimd;

use super::lanes::{F, MAX_LANES};
use super::{Chain, DefaultValues, Kernel, Located};
use crate::error::Result;
use crate::platform::Platform;
use crate::pose::Pose;
use crate::sweep::columns::{ModeValues, Row, RowValues};
use crate::sweep::grid::{Grid, checked_pose};

/// Length of the aligned blocks of pose ids inside which a sweep warm-starts each pose from
/// the one before (ids `b·WARM_BLOCK .. (b+1)·WARM_BLOCK`).
///
/// Callers that split a sweep into pieces (threads, windows, shards) do the least work
/// when the pieces start on multiples of it; any split gives the same rows.
#[cfg_attr(not(feature = "internals"), allow(unreachable_pub))]
pub const WARM_BLOCK: u64 = 64;

/// The fast kernel with the platform whose legs it locates.
#[derive(Clone, Copy)]
pub(crate) struct Driver<'a> {
    pub(crate) platform: &'a Platform,
    pub(crate) kernel: &'a Kernel,
}

impl Driver<'_> {
    /// The rows of `ids` of `grid` into `rows` (one per id, in order), warm-started in
    /// aligned blocks; on an error, the first failing id's, in id order.
    pub(crate) fn grid_rows(self, grid: &Grid, ids: Range<u64>, rows: &mut [Row]) -> Result<()> {
        let done = self.kernel.arch.dispatch(Blocks { driver: self, grid, ids: ids.clone(), rows: &mut *rows });
        if done.is_err() {
            // one pose at a time, in id order, for the first failing id's error
            return Blocks { driver: self, grid, ids, rows }.with_simd(pulp::Scalar::new());
        }
        done
    }

    /// The rows of the poses at `coordinates` (pose ids `first_id`, …) into `rows`, cold,
    /// several at a time in lanes.
    pub(crate) fn table_rows(self, first_id: u64, coordinates: &[[f64; 6]], rows: &mut [Row]) -> Result<()> {
        self.kernel.arch.dispatch(Poses { driver: self, first_id, coordinates, rows })
    }

    /// The row of one pose, cold (lane 0 of the scalar instance).
    pub(crate) fn row(self, pose_id: u64, coordinates: [f64; 6], pose: &Pose) -> Result<Row> {
        let s = pulp::Scalar::new();
        let (located, lengths, reachable) = locate_lanes(s, self.platform, &[*pose; MAX_LANES]);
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
        self.kernel.check(&lengths[0])?;
        let v = self.kernel.evaluate(&located, pose)?;
        if v.overloaded {
            return Ok(Row { reachable: false, overloaded: true, ..row });
        }
        Ok(Row { values: Some(row_values(&v)), ..row })
    }

    /// The warm-start blocks of `ids`, one per SIMD lane at a time, into `rows` (one row per
    /// id, in order).
    #[inline(always)]
    fn blocks<S: pulp::Simd>(self, s: S, grid: &Grid, ids: Range<u64>, rows: &mut [Row]) -> Result<()> {
        let lanes = F::<S>::LANES as u64;
        // ids along one line of the grid: the count of its fastest-varying axis
        let line = grid.line_len();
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
                    let coordinates = grid.coordinates_deg(id);
                    match checked_pose(id, &coordinates) {
                        Ok(p) => (poses[j], which[j], valid[j]) = (p, (id, coordinates), true),
                        Err(e) if id >= ids.start => return Err(e),
                        Err(_) => chains[j] = Chain::default(),
                    }
                }
                self.step(s, &mut poses, &mut which, valid, &mut chains, rows, ids.start)?;
            }
        }
        Ok(())
    }

    /// [`Driver::table_rows`] in lanes of consecutive poses.
    #[inline(always)]
    fn poses<S: pulp::Simd>(self, s: S, first_id: u64, coordinates: &[[f64; 6]], rows: &mut [Row]) -> Result<()> {
        for (k, chunk) in coordinates.chunks(F::<S>::LANES).enumerate() {
            let mut poses = [Pose::default(); MAX_LANES];
            let mut which = [(0u64, [0.0; 6]); MAX_LANES];
            let mut valid = [false; MAX_LANES];
            for (j, c) in chunk.iter().enumerate() {
                let id = first_id + (k * F::<S>::LANES + j) as u64;
                (poses[j], which[j], valid[j]) = (checked_pose(id, c)?, (id, *c), true);
            }
            let mut cold = [Chain::default(); MAX_LANES];
            self.step(s, &mut poses, &mut which, valid, &mut cold, rows, first_id)?;
        }
        Ok(())
    }

    /// One step of the lanes: lane `j` (where `valid[j]`) is pose `poses[j]` of id and
    /// coordinates `which[j]`, warm-started from `chains[j]` (then appended to it, or the
    /// chain emptied where the pose is unreachable). The row of an id `≥ base` is filled in
    /// `rows[id − base]`. A reachable pose where the model is not defined
    /// ([`Kernel::check`]) is the reference's error if its id is `≥ base`; before `base`
    /// (a block's pose evaluated for the chain only) it empties the chain, as a pose that
    /// is not one does ([`Driver::blocks`]), since the reference never evaluates it.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn step<S: pulp::Simd>(
        self,
        s: S,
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
        let (located, lengths, reachable) = locate_lanes(s, self.platform, poses);
        let mut live = [false; MAX_LANES];
        let mut starts = [[f64::NAN; 3]; MAX_LANES];
        for j in (0..MAX_LANES).filter(|&j| valid[j]) {
            live[j] = reachable[j];
            if live[j]
                && let Err(e) = self.kernel.check(&lengths[j])
            {
                if which[j].0 >= base {
                    return Err(e);
                }
                live[j] = false;
            }
            if live[j] {
                starts[j] = chains[j].starts();
            } else {
                chains[j] = Chain::default();
            }
            let (id, coordinates) = which[j];
            if let Some(k) = id.checked_sub(base) {
                // in place: the row holds no values yet
                let row = &mut rows[k as usize];
                (row.pose_id, row.coordinates_deg, row.leg_lengths, row.reachable, row.overloaded) =
                    (id, coordinates, lengths[j], reachable[j], false);
            }
        }
        if !live.iter().any(|&v| v) {
            return Ok(());
        }
        let mut values = [(DefaultValues::default(), [0.0; 3]); MAX_LANES];
        self.kernel.evaluate_lanes(s, &located, poses, live, &starts, &mut values)?;
        for j in (0..MAX_LANES).filter(|&j| live[j]) {
            let (v, raw) = &values[j];
            let row = which[j].0.checked_sub(base).map(|k| &mut rows[k as usize]);
            if v.overloaded {
                // beyond an actuator's force limit: not reachable, as the full analysis says
                chains[j] = Chain::default();
                if let Some(row) = row {
                    (row.reachable, row.overloaded) = (false, true);
                }
                continue;
            }
            chains[j].push(*raw);
            if let Some(row) = row {
                row.values = Some(row_values(v));
            }
        }
        Ok(())
    }
}

/// Each lane's legs, their lengths and its reachability (every lane is computed; those
/// beyond [`F::LANES`] are false and zero). Also the reference path's leg lengths, so that
/// both give the same bits.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(crate) fn locate_lanes<S: pulp::Simd>(
    s: S,
    platform: &Platform,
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
        let (b, a) = (platform.platform_joints[i], platform.base_joints[i]);
        let mut l = [F::splat(s, 0.0); 3];
        for r in 0..3 {
            l[r] = pos[r] + (rotation[r][0] * b.x + rotation[r][1] * b.y + rotation[r][2] * b.z) - a[r];
        }
        (legs[i], lengths[i]) = (l, (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt());
    }
    let mut stored = lengths.map(F::store);
    for i in 0..6 {
        if stored[i].iter().any(|l| !l.is_finite()) {
            // far poses: the squares overflow, not the length (the reference path's rule)
            let c = legs[i].map(F::store);
            for j in 0..MAX_LANES {
                if !stored[i][j].is_finite() {
                    stored[i][j] = crate::math::norm3_scaled(c[0][j], c[1][j], c[2][j]);
                }
            }
            lengths[i] = F::load(s, &stored[i]);
        }
    }
    let per_lane: [[f64; 6]; MAX_LANES] = std::array::from_fn(|j| std::array::from_fn(|i| stored[i][j]));
    // the one reachability rule, per lane
    let reachable =
        std::array::from_fn(|j| j < F::<S>::LANES && per_lane[j].iter().all(|&l| platform.legs.in_stroke(l)));
    (Located { rotation, legs, lengths }, per_lane, reachable)
}

/// [`Driver::blocks`] for [`pulp::Arch::dispatch`].
struct Blocks<'a> {
    driver: Driver<'a>,
    grid: &'a Grid,
    ids: Range<u64>,
    rows: &'a mut [Row],
}

impl pulp::WithSimd for Blocks<'_> {
    type Output = Result<()>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, s: S) -> Result<()> {
        self.driver.blocks(s, self.grid, self.ids, self.rows)
    }
}

/// [`Driver::poses`] for [`pulp::Arch::dispatch`].
struct Poses<'a> {
    driver: Driver<'a>,
    first_id: u64,
    coordinates: &'a [[f64; 6]],
    rows: &'a mut [Row],
}

impl pulp::WithSimd for Poses<'_> {
    type Output = Result<()>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, s: S) -> Result<()> {
        self.driver.poses(s, self.first_id, self.coordinates, self.rows)
    }
}

/// The analysis columns from the fast kernel's values.
fn row_values(v: &DefaultValues) -> RowValues {
    let hz = |mu2: f64| mu2.sqrt() / std::f64::consts::TAU;
    // an unstable pose (a load makes K indefinite) has no frequencies or damping ratios
    let stable = v.stable != Some(false);
    RowValues {
        singular: v.singular,
        f_min_hz: stable.then(|| hz(v.mu_squared_min)),
        f_max_hz: stable.then(|| hz(v.mu_squared_max)),
        zeta_min: stable.then_some(v.zeta_min),
        decay_min_per_s: v.decay_min_per_s,
        min_eig: v.min_eig,
        margin: v.margin,
        overdamped: v.overdamped,
        xi_req_s: v.xi_req_s,
        modes: v.modes.map(|m| {
            Box::new(ModeValues {
                frequencies_hz: m.frequencies_hz,
                damping_ratios: m.damping_ratios,
                pitches_m: m.pitches_m,
            })
        }),
        leg_stiffness: None,
        damping_scale_req: None,
        stable: v.stable,
        leg_forces: v.leg_forces.map(Box::new),
    }
}
