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
use crate::plot::{self, Output, Raster, Sample, Selection};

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
    let (boundary, label) = plot::boundary(&raster);
    let figure = plot::figure(&raster, &boundary, label, &maps.platform().name, args.value);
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
    let mut raster = Raster::new(selection);
    for batch in maps.batches(&columns) {
        add_batch(&mut raster, &batch?, column)?;
    }
    Ok(raster)
}

/// One batch of rows into the raster.
fn add_batch(raster: &mut Raster, b: &MapBatch<'_>, column: Column) -> Result<()> {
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
        raster.add(Sample {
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
