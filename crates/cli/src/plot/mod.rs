//! The heat map of `stewart-sweep plot`: a [`Raster`] filled from the map's rows while they
//! stream, the over-damping boundary traced through it by marching squares
//! ([`contour`]), and the picture drawn from both ([`render`]). Nothing here reads files:
//! `commands/plot.rs` streams the rows in.

pub(crate) mod contour;
pub(crate) mod raster;
pub(crate) mod render;
mod text;

use stewart_vib::{AXES, Column, ColumnType};

pub(crate) use self::contour::Polyline;
use self::raster::axis_unit;
pub(crate) use self::raster::{Accumulator, Raster, Reduce, Role, Sample, Selection};
pub(crate) use self::render::{Figure, Kind, Output};

/// Columns whose sign is the over-damping verdict (`> 0` over-damped): drawn in a
/// diverging scale, white at zero.
const SIGNED: [Column; 2] = [Column::MARGIN, Column::MIN_EIG];

/// An axis's unit as printed on the picture (`°` for degrees).
fn unit_text(i: usize) -> &'static str {
    match axis_unit(i) {
        "deg" => "°",
        u => u,
    }
}

/// A grid value with its unit: `0.6 m`, `-10°`.
fn with_unit(v: f64, i: usize) -> String {
    match unit_text(i) {
        "°" => format!("{v}°"),
        u => format!("{v} {u}"),
    }
}

/// The over-damping boundary of a raster: the level set of the reduced margin at 0 where
/// the map has margins, else where the reduced `overdamped` changes (its level ½).
#[derive(Clone, Debug)]
pub(crate) struct Boundary<'a> {
    pub(crate) lines: Vec<Polyline>,
    /// What the line is, for the legend.
    pub(crate) label: String,
    /// The field and the level it is traced at.
    pub(crate) field: &'a [f64],
    pub(crate) level: f64,
}

/// The [`Boundary`] of `r`.
pub(crate) fn boundary(r: &Raster) -> Boundary<'_> {
    let (field, level, what) = if r.margin.iter().any(|v| !v.is_nan()) {
        (&r.margin[..], 0.0, "margin = 0")
    } else {
        (&r.overdamped[..], 0.5, "overdamped changes")
    };
    Boundary {
        lines: contour::contour(field, r.nx, r.ny, level),
        label: format!("{what}: over-damping boundary, ticks towards oscillation"),
        field,
        level,
    }
}

/// How the colours of `column` read.
pub(crate) fn kind(column: Column) -> Kind {
    if column.column_type() == ColumnType::Boolean {
        let labels = if column == Column::OVERDAMPED {
            ["oscillates".to_owned(), "over-damped".to_owned()]
        } else {
            [format!("{} = false", column.name()), format!("{} = true", column.name())]
        };
        Kind::Boolean { labels }
    } else {
        Kind::Continuous { label: format!("{} ({})", column.name(), column.unit()), signed: SIGNED.contains(&column) }
    }
}

/// The share of the reachable cells whose (reduced) `overdamped` is true, when any has one.
fn overdamped_share(r: &Raster) -> Option<(usize, usize)> {
    let with: Vec<f64> = (0..r.rows.len()).filter(|&c| r.reachable[c] > 0).map(|c| r.overdamped[c]).collect();
    let known = with.iter().filter(|v| !v.is_nan()).count();
    (known > 0).then(|| (with.iter().filter(|&&v| v == 1.0).count(), known))
}

/// The picture of `column` in raster `r` of a map of `platform`, with `boundary` (from
/// [`boundary`]).
pub(crate) fn figure<'a>(r: &'a Raster, boundary: &'a Boundary<'a>, platform: &str, column: Column) -> Figure<'a> {
    let sel = &r.selection;
    let (x, y) = (sel.x(), sel.y());
    let axes = sel.axes();
    let mut fixed = Vec::new();
    let mut reduced = Vec::new();
    for i in 0..6 {
        match sel.roles()[i] {
            Role::Fixed(k) => fixed.push(format!("{} = {}", AXES[i], with_unit(axes[i].value(k), i))),
            Role::Reduced => reduced.push(format!(
                "{} {}…{} ({} values)",
                AXES[i],
                with_unit(axes[i].start, i),
                with_unit(axes[i].stop, i),
                axes[i].count
            )),
            Role::X | Role::Y => {}
        }
    }
    let mut parts = Vec::new();
    if !reduced.is_empty() {
        parts.push(format!("{} over {}", sel.reduce().name(), reduced.join(", ")));
    }
    if !fixed.is_empty() {
        parts.push(fixed.join(", "));
    }
    if let Some((yes, of)) = overdamped_share(r) {
        let pct = 100.0 * yes as f64 / of as f64;
        let pct = if yes > 0 && yes < of { format!("{:.1} %", pct.clamp(0.1, 99.9)) } else { format!("{pct:.0} %") };
        let how = match (reduced.is_empty(), sel.reduce()) {
            (true, _) => "",
            (false, Reduce::Min) => " at every pose",
            (false, Reduce::Max) => " at some pose",
        };
        parts.push(format!("over-damped{how} in {pct} of the reachable cells"));
    }
    let title = format!("{platform}: {} over {} and {}", column.name(), AXES[x], AXES[y]);
    Figure {
        title,
        subtitle: parts,
        x_label: format!("{} ({})", AXES[x], unit_text(x)),
        y_label: format!("{} ({})", AXES[y], unit_text(y)),
        raster: r,
        kind: kind(column),
        boundary: &boundary.lines,
        boundary_label: boundary.label.clone(),
        boundary_field: boundary.field,
        boundary_level: boundary.level,
    }
}
