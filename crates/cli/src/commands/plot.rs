//! `stewart-sweep plot`: a heat map of one column of a map over two grid axes, as PNG or
//! SVG. The files are read with [`crate::maps`], only the columns the picture needs, and
//! every batch of rows goes into the raster as it comes (memory holds the raster, not the
//! rows); the picture appears under its name only once complete.

use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use arrow_array::{Array, BooleanArray};
use stewart_vib::{Column, ColumnType};

use crate::cli::PlotArgs;
use crate::input_error;
use crate::maps::{MapBatch, Maps};
use crate::output::TempOutput;
use crate::plot::{self, Accumulator, Output, Raster, Sample, Selection};

/// The columns besides the plotted one that every picture reads: reachability (grey), the
/// singular flag (crosses) and the two over-damping columns (the boundary).
const MARKS: [Column; 4] = [Column::REACHABLE, Column::SINGULAR, Column::MARGIN, Column::OVERDAMPED];

/// The format of `--out`, by its extension.
fn output_format(out: &Path) -> Result<Output> {
    match out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => Ok(Output::Png),
        Some("svg") => Ok(Output::Svg),
        _ => Err(input_error(format!(
            "--out {:?}: the plot is written as PNG or SVG; name the file .png or .svg",
            out.display().to_string()
        ))),
    }
}

/// `plot`: the picture into `--out`, one line on stderr unless `--quiet`.
pub(crate) fn run(args: &PlotArgs) -> Result<()> {
    let format = output_format(&args.out)?;
    let maps = Maps::open(&args.maps)?;
    if !maps.columns().contains(&args.value) {
        let names: Vec<&str> = maps.columns().iter().map(|c| c.name()).collect();
        return Err(input_error(format!(
            "--value {}: the map has no column {} (its columns: {}); sweep with --columns {} to add it",
            args.value.name(),
            args.value.name(),
            names.join(","),
            args.value.name()
        )));
    }
    maps.require(&MARKS, "the plot")?;
    let wheres = args.wheres.as_ref().map_or(&[][..], |w| &w.0[..]);
    let selection = Selection::new(maps.grid(), args.x, args.y, wheres, args.reduce)?;
    let coverage = maps.coverage();
    if !coverage.is_complete() && !args.quiet {
        eprintln!("warning: {}; plotting the rows there are", coverage.describe(&maps));
    }
    let raster = read(&maps, selection, args.value)?;
    if !raster.reachable.iter().zip(&raster.value).any(|(&n, v)| n > 0 && !v.is_nan()) {
        let why = if raster.reachable.iter().all(|&n| n == 0) {
            "no pose of the picture is reachable"
        } else {
            "the column is null at every reachable pose of the picture (margin and min_eig are null for non-proportional damping: try --value overdamped)"
        };
        return Err(input_error(format!("--value {}: nothing to plot: {why}", args.value.name())));
    }
    let boundary = plot::boundary(&raster);
    let figure = plot::figure(&raster, &boundary, maps.platform().name(), args.value);
    let bytes = plot::render::render(&figure, (args.size.0, args.size.1), format)?;
    write(&args.out, &bytes)?;
    if !args.quiet {
        let rows: u64 = raster.rows.iter().map(|&n| u64::from(n)).sum();
        eprintln!("wrote {} ({} × {} cells from {rows} rows)", args.out.display(), raster.nx, raster.ny);
    }
    Ok(())
}

/// Stream the rows of `maps` into a raster of `column` over `selection`: only the columns
/// the picture needs are read.
pub(crate) fn read(maps: &Maps, selection: Selection, column: Column) -> Result<Raster> {
    let mut columns = MARKS.to_vec();
    if !columns.contains(&column) {
        columns.push(column);
    }
    let mut acc = Accumulator::new(selection);
    for batch in maps.batches(&columns) {
        add_batch(&mut acc, &batch?, column)?;
    }
    Ok(acc.finish())
}

/// One batch of rows into the raster.
fn add_batch(acc: &mut Accumulator, b: &MapBatch<'_>, column: Column) -> Result<()> {
    let reachable = b.boolean(Column::REACHABLE)?;
    let singular = b.boolean(Column::SINGULAR)?;
    let margin = b.float64(Column::MARGIN)?;
    let overdamped = b.boolean(Column::OVERDAMPED)?;
    let flag = |a: &BooleanArray, k: usize| a.is_valid(k).then(|| a.value(k));
    let number = |b: Option<bool>| b.map_or(f64::NAN, |b| f64::from(u8::from(b)));
    let value: Box<dyn Fn(usize) -> f64 + '_> = match column.column_type() {
        ColumnType::Float64 => {
            let a = b.float64(column)?;
            Box::new(move |k| if a.is_valid(k) { a.value(k) } else { f64::NAN })
        }
        ColumnType::Boolean => {
            let a = b.boolean(column)?;
            Box::new(move |k| number(flag(a, k)))
        }
        ColumnType::UInt64 => {
            let a = b.uint64(column)?;
            Box::new(move |k| a.value(k) as f64)
        }
    };
    for (k, pose_id) in b.pose_ids().enumerate() {
        acc.add(Sample {
            pose_id,
            reachable: reachable.is_valid(k) && reachable.value(k),
            singular: flag(singular, k),
            value: value(k),
            margin: if margin.is_valid(k) { margin.value(k) } else { f64::NAN },
            overdamped: number(flag(overdamped, k)),
        });
    }
    Ok(())
}

/// Write `bytes` to `path`, appearing whole or not at all.
fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    let (tmp, mut w) = TempOutput::create(path)?;
    w.write_all(bytes).and_then(|()| w.flush()).with_context(|| format!("could not write {}", path.display()))?;
    drop(w);
    tmp.commit()
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;
    use std::fs::File;
    use std::path::PathBuf;

    use arrow_array::cast::AsArray;
    use arrow_array::types::Float64Type;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use stewart_vib::{DEFAULT_COLUMNS, Grid, Platform, Shard};

    use super::*;
    use crate::maps::tests::write_map;
    use crate::plot::{Reduce, Role};

    /// A row of a map file read back with the parquet crate alone, by column name: the grid
    /// coordinates and a few cells (NaN for null, booleans as 0/1).
    struct Cells {
        coordinates: [f64; 6],
        reachable: bool,
        margin: f64,
        overdamped: f64,
        f_min: f64,
    }

    fn read_cells(paths: &[PathBuf]) -> Vec<Cells> {
        let mut out = Vec::new();
        for p in paths {
            let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(p).unwrap()).unwrap().build().unwrap();
            for b in reader {
                let b = b.unwrap();
                let f = |name: &str| b.column_by_name(name).unwrap().as_primitive::<Float64Type>().clone();
                let flag = |name: &str| b.column_by_name(name).unwrap().as_boolean().clone();
                let coords: Vec<_> = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"].map(f).into();
                let (margin, f_min, reach, od) = (f("margin"), f("f_min_hz"), flag("reachable"), flag("overdamped"));
                for k in 0..b.num_rows() {
                    let num = |a: &arrow_array::Float64Array| if a.is_null(k) { f64::NAN } else { a.value(k) };
                    out.push(Cells {
                        coordinates: std::array::from_fn(|i| coords[i].value(k)),
                        reachable: reach.value(k),
                        margin: num(&margin),
                        overdamped: if od.is_null(k) { f64::NAN } else { f64::from(u8::from(od.value(k))) },
                        f_min: num(&f_min),
                    });
                }
            }
        }
        out
    }

    /// The cell of a row found from its coordinates (not its pose id): the index of the
    /// grid value equal to the row's coordinate on the picture's axes.
    fn cell_of(grid: &Grid, x: usize, y: usize, c: &[f64; 6]) -> usize {
        let index = |i: usize| {
            let a = grid.axes()[i];
            (0..a.count).position(|k| a.value(k) == c[i]).expect("a grid value")
        };
        index(x) + grid.axes()[x].count as usize * index(y)
    }

    /// Min or max of the non-NaN values, NaN when there are none.
    fn fold(values: &[f64], r: Reduce) -> f64 {
        let v = values.iter().copied().filter(|v| !v.is_nan());
        match r {
            Reduce::Min => v.fold(f64::NAN, f64::min),
            Reduce::Max => v.fold(f64::NAN, f64::max),
        }
    }

    /// A map of `spec` written in `shards` shards into a temporary folder.
    fn map_files(spec: &str, shards: u64) -> (tempfile::TempDir, Vec<PathBuf>) {
        let dir = tempfile::tempdir().unwrap();
        let p = Platform::default();
        let paths = (1..=shards)
            .map(|k| {
                let shard = Shard::new(k, shards).unwrap();
                write_map(dir.path(), &format!("m-{k}.parquet"), &p, spec, shard, &DEFAULT_COLUMNS, |_| {})
            })
            .collect();
        (dir, paths)
    }

    #[test]
    fn reduce_is_the_brute_force_reduction_of_the_rows() {
        // near the middle every pose is reachable, further out only some of a cell's (at
        // some heights and yaws), at the corners none
        let spec = "x=-0.4:0.4:9,y=-0.3:0.3:5,z=0.6:0.7:3,yaw=-20:20:3";
        let (_dir, paths) = map_files(spec, 3);
        let maps = Maps::open(&paths).unwrap();
        let rows = read_cells(&paths);
        let grid = maps.grid().clone();
        for reduce in [Reduce::Min, Reduce::Max] {
            for column in [Column::MARGIN, Column::F_MIN, Column::OVERDAMPED] {
                let sel = Selection::new(&grid, 0, 1, &[], Some(reduce)).unwrap();
                let r = read(&maps, sel, column).unwrap();
                let mut by_cell: HashMap<usize, Vec<&Cells>> = HashMap::new();
                for c in &rows {
                    by_cell.entry(cell_of(&grid, 0, 1, &c.coordinates)).or_default().push(c);
                }
                assert_eq!(by_cell.len(), 45);
                let (mut grey, mut partly) = (0, 0);
                for (cell, cs) in &by_cell {
                    let value: Vec<f64> = cs
                        .iter()
                        .map(|c| match column {
                            Column::MARGIN => c.margin,
                            Column::F_MIN => c.f_min,
                            _ => c.overdamped,
                        })
                        .collect();
                    let want = fold(&value, reduce);
                    let got = r.value[*cell];
                    assert!(
                        got == want || (got.is_nan() && want.is_nan()),
                        "{reduce:?} {column:?} cell {cell}: {got} vs {want}"
                    );
                    let margins: Vec<f64> = cs.iter().map(|c| c.margin).collect();
                    let m = fold(&margins, reduce);
                    assert!(r.margin[*cell] == m || (m.is_nan() && r.margin[*cell].is_nan()));
                    let reachable = cs.iter().filter(|c| c.reachable).count();
                    assert_eq!((r.rows[*cell] as usize, r.reachable[*cell] as usize), (cs.len(), reachable));
                    grey += usize::from(reachable == 0);
                    partly += usize::from(reachable > 0 && reachable < cs.len());
                }
                // the test covers all three kinds of cell
                assert!(grey > 0 && partly > 0 && grey + partly < 45, "{grey} grey, {partly} partly reachable");
            }
        }
    }

    #[test]
    fn where_keeps_the_rows_at_that_grid_value() {
        let spec = "x=-0.3:0.3:9,y=-0.2:0.2:5,z=0.6:0.7:3,yaw=-20:20:3";
        let (_dir, paths) = map_files(spec, 2);
        let maps = Maps::open(&paths).unwrap();
        let rows = read_cells(&paths);
        let grid = maps.grid().clone();
        // x across, yaw up, z fixed at 0.65 (in the grid's text 0.6 + 0.1·1/2), y reduced
        let sel = Selection::new(&grid, 0, 5, &[(2, 0.65)], Some(Reduce::Min)).unwrap();
        assert_eq!(sel.roles()[2], Role::Fixed(1));
        let r = read(&maps, sel, Column::F_MIN).unwrap();
        let z = grid.axes()[2].value(1);
        let mut want: HashMap<usize, Vec<f64>> = HashMap::new();
        for c in rows.iter().filter(|c| c.coordinates[2] == z) {
            want.entry(cell_of(&grid, 0, 5, &c.coordinates)).or_default().push(c.f_min);
        }
        assert_eq!(want.len(), 27);
        for (cell, v) in want {
            assert_eq!(r.rows[cell], 5, "the 5 values of y");
            let w = fold(&v, Reduce::Min);
            assert!(r.value[cell] == w || (w.is_nan() && r.value[cell].is_nan()), "cell {cell}");
        }
    }

    #[test]
    fn the_boundary_is_where_the_margin_changes_sign() {
        // at z = 0.62 m the default platform is over-damped in a lobe around the middle
        let spec = "x=-0.25:0.25:41,y=-0.25:0.25:37,z=0.62";
        let (_dir, paths) = map_files(spec, 1);
        let maps = Maps::open(&paths).unwrap();
        let grid = maps.grid().clone();
        let r = read(&maps, Selection::new(&grid, 0, 1, &[], None).unwrap(), Column::MARGIN).unwrap();
        let b = plot::boundary(&r);
        assert!(b.label.starts_with("margin = 0"));
        let lines = b.lines;
        assert!(!lines.is_empty());
        // the margin at each node, from the file's rows by their coordinates
        let mut margin = vec![f64::NAN; 41 * 37];
        for c in read_cells(&paths) {
            margin[cell_of(&grid, 0, 1, &c.coordinates)] = c.margin;
        }
        let (pos, neg) = (margin.iter().filter(|&&m| m > 0.0).count(), margin.iter().filter(|&&m| m < 0.0).count());
        assert!(pos > 20 && neg > 20, "both signs on the map: {pos} > 0, {neg} < 0");
        let at = |i: usize, j: usize| margin[i + 41 * j];
        // every point lies on a grid edge whose two nodes have margins of opposite sign
        let mut points = 0;
        for l in &lines {
            for p in &l.points {
                let (i, j) = (p[0].floor() as usize, p[1].floor() as usize);
                let (a, b) = if p[0].fract() == 0.0 { (at(i, j), at(i, j + 1)) } else { (at(i, j), at(i + 1, j)) };
                assert!((a > 0.0) != (b > 0.0) && !a.is_nan() && !b.is_nan(), "{p:?}: margins {a} and {b}");
                // and where the linear interpolation of the two puts zero
                let t = p[0].fract().max(p[1].fract());
                assert!((a + (b - a) * t).abs() < 1e-9 * a.abs().max(b.abs()), "{p:?}");
                points += 1;
            }
        }
        // and every such edge has its point: the contour misses no sign change
        let mut changes = 0;
        for j in 0..37 {
            for i in 0..41 {
                for (di, dj) in [(1, 0), (0, 1)] {
                    if i + di < 41 && j + dj < 37 {
                        let (a, b) = (at(i, j), at(i + di, j + dj));
                        changes += usize::from(!a.is_nan() && !b.is_nan() && (a > 0.0) != (b > 0.0));
                    }
                }
            }
        }
        assert_eq!(points, changes);
    }
}
