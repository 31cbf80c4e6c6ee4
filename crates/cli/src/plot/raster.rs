//! The 2-D raster of a plot, filled while the map's rows stream past: which grid axes are
//! the picture's x and y, which are fixed at one value (`--where`) and which are reduced
//! by min or max (`--reduce`), and per cell the reduced value, the reduced over-damping
//! boundary fields, and whether the cell's poses are reachable or singular.
//!
//! A row finds its cell from its pose id alone (the grid's C order), so no coordinate is
//! compared as a float.

use anyhow::Result;
use stewart_vib::{AXES, Axis, Column, Grid};

use crate::input_error;

/// How the axes that are not plotted are collapsed into one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Reduce {
    /// The least value over them (for a boolean: true only if true everywhere).
    Min,
    /// The greatest value over them (for a boolean: true if true anywhere).
    Max,
}

impl Reduce {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Reduce::Min => "min",
            Reduce::Max => "max",
        }
    }

    fn apply(self, acc: f64, v: f64) -> f64 {
        // `f64::min`/`max` return the other operand when one is NaN: NaN is "no value yet"
        match self {
            Reduce::Min => acc.min(v),
            Reduce::Max => acc.max(v),
        }
    }
}

/// The most cells a raster holds (4000 × 4000; about half a gigabyte).
pub(crate) const MAX_CELLS: u64 = 16_000_000;

/// What a non-plotted axis does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Role {
    /// The picture's x axis.
    X,
    /// The picture's y axis.
    Y,
    /// One grid value, by index (a single-valued axis, or `--where`).
    Fixed(u64),
    /// Every value, reduced.
    Reduced,
}

/// The unit of grid axis `i` (`m` or `deg`).
pub(crate) fn axis_unit(i: usize) -> &'static str {
    Column::coordinate(i).map_or("", Column::unit)
}

/// Which axis plays which role, from the grid and the arguments.
#[derive(Clone, Debug)]
pub(crate) struct Selection {
    axes: [Axis; 6],
    roles: [Role; 6],
    reduce: Reduce,
    /// Pose-id stride of each axis (yaw fastest).
    strides: [u64; 6],
    /// Cells across.
    nx: u64,
}

impl Selection {
    /// Axis `x` across, `y` up; `wheres` fix axes at a grid value (axis index and value in
    /// the grid's units); every other axis with more than one value is reduced by
    /// `reduce`, which is then required. Errors name the argument and the value.
    pub(crate) fn new(
        grid: &Grid,
        x: usize,
        y: usize,
        wheres: &[(usize, f64)],
        reduce: Option<Reduce>,
    ) -> Result<Selection> {
        let axes = *grid.axes();
        let mut roles = [Role::Reduced; 6];
        if x == y {
            return Err(input_error(format!("--x {} --y {}: the two axes must differ", AXES[x], AXES[y])));
        }
        for (flag, i, role) in [("--x", x, Role::X), ("--y", y, Role::Y)] {
            let a = axes[i];
            if a.count < 2 {
                let several: Vec<&str> = (0..6).filter(|&k| axes[k].count > 1).map(|k| AXES[k]).collect();
                return Err(input_error(format!(
                    "{flag} {}: the map's grid has the single {} value {} {}; plot an axis with several values ({})",
                    AXES[i],
                    AXES[i],
                    a.start,
                    axis_unit(i),
                    if several.is_empty() { "the grid has none".to_owned() } else { several.join(", ") }
                )));
            }
            roles[i] = role;
        }
        let cells = u128::from(axes[x].count) * u128::from(axes[y].count);
        if cells > u128::from(MAX_CELLS) {
            return Err(input_error(format!(
                "--x {} --y {}: {} × {} cells are more than a plot holds ({MAX_CELLS}, some 30 bytes each); plot a coarser grid or a part of it",
                AXES[x], AXES[y], axes[x].count, axes[y].count
            )));
        }
        let mut given = [false; 6];
        for &(i, v) in wheres {
            let arg = format!("--where {}={v}", AXES[i]);
            if i == x || i == y {
                return Err(input_error(format!(
                    "{arg}: {} is the plot's {} axis; --where fixes the other axes",
                    AXES[i],
                    if i == x { "--x" } else { "--y" }
                )));
            }
            if given[i] {
                return Err(input_error(format!("{arg}: axis {} is given twice", AXES[i])));
            }
            given[i] = true;
            roles[i] =
                Role::Fixed(grid_index(AXES[i], &axes[i], v).map_err(|why| input_error(format!("{arg}: {why}")))?);
        }
        for i in 0..6 {
            if roles[i] == Role::Reduced && axes[i].count == 1 {
                roles[i] = Role::Fixed(0);
            }
        }
        let reduced: Vec<usize> = (0..6).filter(|&i| roles[i] == Role::Reduced).collect();
        let reduce = match (reduce, reduced.first()) {
            (Some(r), _) => r,
            (None, None) => Reduce::Min,
            (None, Some(_)) => {
                let list: Vec<String> =
                    reduced.iter().map(|&i| format!("{} ({} values)", AXES[i], axes[i].count)).collect();
                let first = AXES[reduced[0]];
                return Err(input_error(format!(
                    "--x {} --y {}: the grid's other axes {} have several values; fix each with --where (e.g. --where {first}={}) or reduce over them with --reduce min|max",
                    AXES[x],
                    AXES[y],
                    list.join(", "),
                    axes[reduced[0]].start
                )));
            }
        };
        let mut strides = [1u64; 6];
        for i in (0..5).rev() {
            strides[i] = strides[i + 1] * axes[i + 1].count;
        }
        Ok(Selection { axes, roles, reduce, strides, nx: axes[x].count })
    }

    /// The grid's axes.
    pub(crate) fn axes(&self) -> &[Axis; 6] {
        &self.axes
    }

    /// The role of each axis.
    pub(crate) fn roles(&self) -> &[Role; 6] {
        &self.roles
    }

    /// The reduction (meaningful when some axis is reduced).
    pub(crate) fn reduce(&self) -> Reduce {
        self.reduce
    }

    fn axis_of(&self, role: Role) -> usize {
        self.roles.iter().position(|&r| r == role).expect("x and y are set")
    }

    /// The picture's x axis (grid axis index).
    pub(crate) fn x(&self) -> usize {
        self.axis_of(Role::X)
    }

    /// The picture's y axis (grid axis index).
    pub(crate) fn y(&self) -> usize {
        self.axis_of(Role::Y)
    }

    /// The grid's poses that fall into each cell.
    #[cfg(test)]
    pub(crate) fn poses_per_cell(&self) -> u64 {
        (0..6).filter(|&i| self.roles[i] == Role::Reduced).map(|i| self.axes[i].count).product()
    }

    /// The cell of pose `id` (`ix + nx·iy`), or `None` when a fixed axis has another
    /// value there (or the id is past the grid).
    #[inline]
    fn cell(&self, id: u64) -> Option<usize> {
        let (mut ix, mut iy) = (0, 0);
        for i in 0..6 {
            let a = &self.axes[i];
            if a.count == 1 {
                continue;
            }
            let k = (id / self.strides[i]) % a.count;
            match self.roles[i] {
                Role::X => ix = k,
                Role::Y => iy = k,
                Role::Fixed(f) if f != k => return None,
                Role::Fixed(_) | Role::Reduced => {}
            }
        }
        if id / self.strides[0] >= self.axes[0].count {
            return None;
        }
        Some((ix + self.nx * iy) as usize)
    }
}

/// The index of `v` on `axis`: a grid value, up to rounding in its last digits (a millionth
/// of the step), else an error naming the nearest values.
fn grid_index(name: &str, axis: &Axis, v: f64) -> Result<u64, String> {
    let spec = if axis.count == 1 {
        format!("the single value {}", axis.start)
    } else {
        format!("{}:{}:{}", axis.start, axis.stop, axis.count)
    };
    if axis.count == 1 {
        let tol = 1e-9 * axis.start.abs().max(1.0);
        return if (v - axis.start).abs() <= tol {
            Ok(0)
        } else {
            Err(format!("the grid's {name} axis has {spec}; {v} is not on it"))
        };
    }
    let last = (axis.count - 1) as f64;
    let step = axis.stop / last - axis.start / last; // finite for any finite ends
    let nearest = ((v - axis.start) / step).round().clamp(0.0, last) as u64;
    if (axis.value(nearest) - v).abs() <= 1e-6 * step.abs() {
        return Ok(nearest);
    }
    // the grid values on either side of v
    let below = ((v - axis.start) / step).floor().clamp(0.0, last) as u64;
    let above = (below + 1).min(axis.count - 1);
    let near = if below == above || (v - axis.value(below)).signum() == (v - axis.value(above)).signum() {
        format!("the nearest is {}", axis.value(nearest))
    } else {
        format!("the nearest are {} and {}", axis.value(below), axis.value(above))
    };
    Err(format!("{v} is not a value of the grid's {name} axis {spec}; {near}"))
}

/// One row as the raster needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Sample {
    pub(crate) pose_id: u64,
    pub(crate) reachable: bool,
    /// `None` where the file has no value (unreachable).
    pub(crate) singular: Option<bool>,
    /// The plotted column, booleans as 0 or 1; NaN for null.
    pub(crate) value: f64,
    /// `margin`; NaN for null.
    pub(crate) margin: f64,
    /// `overdamped` as 0 or 1; NaN for null.
    pub(crate) overdamped: f64,
}

/// The raster: `nx × ny` cells, stored `ix + nx·iy`.
#[derive(Clone, Debug)]
pub(crate) struct Raster {
    pub(crate) selection: Selection,
    pub(crate) nx: usize,
    pub(crate) ny: usize,
    /// Rows that fell into each cell.
    pub(crate) rows: Vec<u32>,
    /// Reachable rows in each cell.
    pub(crate) reachable: Vec<u32>,
    /// Whether any pose of the cell is singular.
    pub(crate) singular: Vec<bool>,
    /// The reduced value; NaN where no row has one.
    pub(crate) value: Vec<f64>,
    /// The reduced margin; NaN where none.
    pub(crate) margin: Vec<f64>,
    /// The reduced `overdamped` (0 or 1); NaN where none.
    pub(crate) overdamped: Vec<f64>,
}

impl Raster {
    /// An empty raster for `selection`.
    pub(crate) fn new(selection: Selection) -> Raster {
        let nx = selection.axes[selection.x()].count as usize;
        let ny = selection.axes[selection.y()].count as usize;
        let n = nx * ny;
        Raster {
            selection,
            nx,
            ny,
            rows: vec![0; n],
            reachable: vec![0; n],
            singular: vec![false; n],
            value: vec![f64::NAN; n],
            margin: vec![f64::NAN; n],
            overdamped: vec![f64::NAN; n],
        }
    }

    /// The grid value of node `i` of the picture's x axis (and of y).
    pub(crate) fn x_value(&self, i: f64) -> f64 {
        linear(&self.selection.axes[self.selection.x()], i)
    }

    /// The grid value at fractional index `j` of the picture's y axis.
    pub(crate) fn y_value(&self, j: f64) -> f64 {
        linear(&self.selection.axes[self.selection.y()], j)
    }
}

/// One cell while the rows stream in: all its accumulators side by side, so that a row
/// touches one cache line whatever the order of the cells.
#[derive(Clone, Copy, Debug)]
struct Acc {
    value: f64,
    margin: f64,
    overdamped: f64,
    rows: u32,
    reachable: u32,
    singular: bool,
}

/// A raster being filled: [`Accumulator::add`] each row, then [`Accumulator::finish`].
#[derive(Clone, Debug)]
pub(crate) struct Accumulator {
    selection: Selection,
    cells: Vec<Acc>,
}

impl Accumulator {
    /// No rows yet.
    pub(crate) fn new(selection: Selection) -> Accumulator {
        let n = (selection.axes[selection.x()].count * selection.axes[selection.y()].count) as usize;
        let empty =
            Acc { value: f64::NAN, margin: f64::NAN, overdamped: f64::NAN, rows: 0, reachable: 0, singular: false };
        Accumulator { selection, cells: vec![empty; n] }
    }

    /// Add one row (rows of other cells of a fixed axis are skipped).
    #[inline]
    pub(crate) fn add(&mut self, s: Sample) {
        let Some(c) = self.selection.cell(s.pose_id) else { return };
        let r = self.selection.reduce;
        let a = &mut self.cells[c];
        // counts saturate (a cell of more than 4·10⁹ poses only needs to know it has some)
        a.rows = a.rows.saturating_add(1);
        a.reachable = a.reachable.saturating_add(u32::from(s.reachable));
        a.singular |= s.singular == Some(true);
        a.value = r.apply(a.value, s.value);
        a.margin = r.apply(a.margin, s.margin);
        a.overdamped = r.apply(a.overdamped, s.overdamped);
    }

    /// The raster of the rows added.
    pub(crate) fn finish(self) -> Raster {
        let mut r = Raster::new(self.selection);
        for (c, a) in self.cells.into_iter().enumerate() {
            (r.rows[c], r.reachable[c], r.singular[c]) = (a.rows, a.reachable, a.singular);
            (r.value[c], r.margin[c], r.overdamped[c]) = (a.value, a.margin, a.overdamped);
        }
        r
    }
}

/// An axis's value at a fractional index: the grid's own value at a whole index, linear
/// between and beyond (the ends weighted, so that no difference of two huge ends overflows).
fn linear(a: &Axis, i: f64) -> f64 {
    let last = a.count.saturating_sub(1) as f64;
    if a.count <= 1 {
        a.start
    } else if i.fract() == 0.0 && (0.0..=last).contains(&i) {
        a.value(i as u64)
    } else {
        let t = i / last;
        a.start * (1.0 - t) + a.stop * t
    }
}

#[cfg(test)]
mod tests {
    use stewart_vib::Platform;

    use super::*;

    fn grid(spec: &str) -> Grid {
        Grid::parse(spec, Platform::default().home()).unwrap()
    }

    fn err(r: Result<Selection>) -> String {
        let e = r.unwrap_err();
        assert!(e.is::<crate::InputError>(), "{e}");
        e.to_string()
    }

    #[test]
    fn every_pose_of_the_grid_lands_in_its_own_cell() {
        // the cell from the pose id agrees with the grid's own coordinates of that id
        let g = grid("x=-0.1:0.1:4,y=0:0.2:3,z=0.55:0.65:2,yaw=-10:10:5");
        let s = Selection::new(&g, 0, 1, &[], Some(Reduce::Min)).unwrap();
        let a = g.axes();
        let index = |axis: &Axis, v: f64| (0..axis.count).find(|&i| axis.value(i) == v).unwrap();
        let mut hits = [0; 12];
        for id in 0..g.pose_count() {
            let c = g.coordinates_deg(id);
            let want = index(&a[0], c[0]) + 4 * index(&a[1], c[1]);
            assert_eq!(s.cell(id), Some(want as usize), "pose {id} {c:?}");
            hits[want as usize] += 1;
        }
        assert!(hits.iter().all(|&h| h == 10));
        assert_eq!(s.poses_per_cell(), 10);
        assert_eq!(s.cell(g.pose_count()), None, "past the grid");
        // y across and yaw up, z fixed at its second value: only those poses
        let s = Selection::new(&g, 1, 5, &[(2, 0.65)], Some(Reduce::Max)).unwrap();
        for id in 0..g.pose_count() {
            let c = g.coordinates_deg(id);
            let want = (c[2] == 0.65).then(|| (index(&a[1], c[1]) + 3 * index(&a[5], c[5])) as usize);
            assert_eq!(s.cell(id), want, "pose {id} {c:?}");
        }
        assert_eq!(s.poses_per_cell(), 4);
    }

    #[test]
    fn where_takes_grid_values_only() {
        let g = grid("x=-0.1:0.1:5,y=-0.1:0.1:5,yaw=-10:10:5,z=0.6");
        let s = Selection::new(&g, 0, 1, &[(5, 5.0)], None).unwrap();
        assert_eq!(s.roles()[5], Role::Fixed(3));
        assert_eq!(s.roles()[2], Role::Fixed(0), "single-valued axes are fixed");
        // rounding in the last digits is accepted
        let s = Selection::new(&g, 5, 1, &[(0, 0.05 + 1e-15)], None).unwrap();
        assert_eq!(s.roles()[0], Role::Fixed(3));
        let e = err(Selection::new(&g, 0, 1, &[(5, 3.0)], None));
        assert!(e.contains("--where yaw=3") && e.contains("-10:10:5") && e.contains("0 and 5"), "{e}");
        let e = err(Selection::new(&g, 0, 1, &[(5, 12.0)], None));
        assert!(e.contains("--where yaw=12") && e.contains("nearest is 10"), "{e}");
        let e = err(Selection::new(&g, 0, 1, &[(2, 0.7)], None));
        assert!(e.contains("--where z=0.7") && e.contains("single value 0.6"), "{e}");
        let e = err(Selection::new(&g, 0, 1, &[(0, 0.0)], None));
        assert!(e.contains("--where x=0") && e.contains("--x axis"), "{e}");
        let e = err(Selection::new(&g, 0, 1, &[(5, 0.0), (5, 5.0)], None));
        assert!(e.contains("twice"), "{e}");
    }

    #[test]
    fn other_axes_need_where_or_reduce() {
        let g = grid("x=-0.1:0.1:5,y=-0.1:0.1:5,yaw=-10:10:5,roll=-1:1:3");
        let e = err(Selection::new(&g, 0, 1, &[], None));
        assert!(
            e.contains("roll (3 values), yaw (5 values)") && e.contains("--where") && e.contains("--reduce"),
            "{e}"
        );
        let e = err(Selection::new(&g, 0, 1, &[(5, 0.0)], None));
        assert!(e.contains("roll (3 values)") && !e.contains("yaw ("), "{e}");
        let s = Selection::new(&g, 0, 1, &[(5, 0.0)], Some(Reduce::Max)).unwrap();
        assert_eq!(s.roles()[3], Role::Reduced);
        assert_eq!(s.poses_per_cell(), 3);
        let e = err(Selection::new(&g, 0, 2, &[], Some(Reduce::Min)));
        assert!(e.contains("--y z") && e.contains("single z value 0.6") && e.contains("x, y, roll, yaw"), "{e}");
        let e = err(Selection::new(&g, 1, 1, &[], Some(Reduce::Min)));
        assert!(e.contains("must differ"), "{e}");
        let big = grid("x=0:1:4001,y=0:1:4000");
        let e = err(Selection::new(&big, 0, 1, &[], None));
        assert!(e.contains("4001 × 4000 cells") && e.contains("16000000"), "{e}");
        assert!(Selection::new(&grid("x=0:1:4000,y=0:1:4000"), 0, 1, &[], None).is_ok());
    }

    #[test]
    fn cells_reduce_by_min_and_max_and_skip_nulls() {
        let g = grid("x=0:1:2,y=0:1:2,yaw=0:2:3");
        for (r, want) in [(Reduce::Min, [1.0, 4.0]), (Reduce::Max, [3.0, 4.0])] {
            let mut acc = Accumulator::new(Selection::new(&g, 0, 1, &[], Some(r)).unwrap());
            let sample = |id, v: f64| Sample {
                pose_id: id,
                reachable: !v.is_nan(),
                singular: (!v.is_nan()).then_some(id == 1),
                value: v,
                margin: v - 2.0,
                overdamped: f64::from(u8::from(v > 2.0)),
            };
            // cell 0: poses 0, 1, 2; cell 1 (x = 1): poses 6, 7, 8
            for (id, v) in [(0, 3.0), (1, 1.0), (2, f64::NAN), (6, f64::NAN), (7, 4.0), (8, f64::NAN)] {
                acc.add(sample(id, v));
            }
            let raster = acc.finish();
            assert_eq!((raster.nx, raster.ny), (2, 2));
            assert_eq!(raster.value[0], want[0], "{r:?}");
            assert_eq!(raster.value[1], want[1], "{r:?}");
            assert_eq!(raster.margin[0], want[0] - 2.0);
            assert_eq!(&raster.rows, &[3, 3, 0, 0]);
            assert_eq!(&raster.reachable, &[2, 1, 0, 0]);
            assert_eq!(&raster.singular, &[true, false, false, false]);
            assert!(raster.value[2].is_nan() && raster.value[3].is_nan());
            assert_eq!(raster.overdamped[0], if r == Reduce::Min { 0.0 } else { 1.0 });
        }
    }
}
