//! Drawing a raster as a heat map with `plotters`: the cells coloured by value (a colour
//! bar with the column's unit beside them; two colours for a boolean), unreachable cells
//! grey, singular poses crossed, the over-damping boundary as black lines, a title, axis
//! labels with units and a legend of what the marks mean. PNG (encoded in memory) or SVG.
//!
//! Text is drawn with DejaVu Sans embedded in the binary, registered with plotters before
//! anything is drawn (no system font is looked up); on the bitmap by [`Crisp`].

use std::sync::OnceLock;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::contour::Polyline;
use super::raster::Raster;
use super::text::Crisp;

/// The family every text uses (registered with the embedded font).
const FONT: &str = "sans-serif";

/// Cells where every pose is unreachable.
pub(crate) const UNREACHABLE: RGBColor = RGBColor(128, 128, 128);
/// Reachable cells without a value (a null in the column, e.g. `xi_req_s` at a singular pose).
pub(crate) const NO_VALUE: RGBColor = RGBColor(205, 205, 205);
/// A boolean column's `true` (blue, as a positive margin) and `false` (red).
pub(crate) const TRUE: RGBColor = RGBColor(33, 102, 172);
pub(crate) const FALSE: RGBColor = RGBColor(214, 96, 77);
/// ColorBrewer RdBu: negative half from white to dark red, positive half white to dark blue.
const NEGATIVE: [RGBColor; 6] = [
    RGBColor(247, 247, 247),
    RGBColor(253, 219, 199),
    RGBColor(244, 165, 130),
    RGBColor(214, 96, 77),
    RGBColor(178, 24, 43),
    RGBColor(103, 0, 31),
];
const POSITIVE: [RGBColor; 6] = [
    RGBColor(247, 247, 247),
    RGBColor(209, 229, 240),
    RGBColor(146, 197, 222),
    RGBColor(67, 147, 195),
    RGBColor(33, 102, 172),
    RGBColor(5, 48, 97),
];

/// The output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Output {
    Png,
    Svg,
}

/// What the colours mean.
#[derive(Clone, Debug)]
pub(crate) enum Kind {
    /// A number: a colour bar labelled `label`. `signed`: the sign means over-damped
    /// (`> 0`) or oscillating (`< 0`), drawn in a diverging scale white at zero.
    Continuous { label: String, signed: bool },
    /// A boolean: two colours, labelled for false and for true.
    Boolean { labels: [String; 2] },
}

/// Everything on the picture.
#[derive(Clone, Debug)]
pub(crate) struct Figure<'a> {
    pub(crate) title: String,
    /// The subtitle's parts, joined by `; ` into as many lines as the width needs.
    pub(crate) subtitle: Vec<String>,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) raster: &'a Raster,
    pub(crate) kind: Kind,
    /// The over-damping boundary, in the raster's index coordinates.
    pub(crate) boundary: &'a [Polyline],
    /// What the boundary is (`margin = 0`).
    pub(crate) boundary_label: String,
    /// The field the boundary is the level set of (the raster's margin or overdamped), and
    /// the level: ticks on the boundary point to where the field is at or below it.
    pub(crate) boundary_field: &'a [f64],
    pub(crate) boundary_level: f64,
}

/// Register the embedded font once; every later call returns the first call's result.
fn register() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok =
        *DONE.get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok());
    if ok { Ok(()) } else { Err(anyhow!("the embedded font (DejaVu Sans) could not be loaded")) }
}

/// The picture, `size` pixels (width, height), as PNG or SVG bytes.
pub(crate) fn render(fig: &Figure<'_>, size: (u32, u32), format: Output) -> Result<Vec<u8>> {
    register()?;
    let failed = |e: String| anyhow!("could not draw the plot: {e}");
    match format {
        Output::Png => {
            let (w, h) = (size.0 as usize, size.1 as usize);
            let mut rgb = vec![0u8; w * h * 3];
            {
                let root = Crisp(BitMapBackend::with_buffer(&mut rgb, size)).into_drawing_area();
                draw(&root, fig).map_err(|e| failed(e.to_string()))?;
                root.present().map_err(|e| failed(e.to_string()))?;
            }
            encode_png(&rgb, size)
        }
        Output::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                draw(&root, fig).map_err(|e| failed(e.to_string()))?;
                root.present().map_err(|e| failed(e.to_string()))?;
            }
            Ok(svg.into_bytes())
        }
    }
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::High);
    let mut writer = enc.write_header().map_err(|e| anyhow!("could not encode the PNG: {e}"))?;
    writer.write_image_data(rgb).map_err(|e| anyhow!("could not encode the PNG: {e}"))?;
    writer.finish().map_err(|e| anyhow!("could not encode the PNG: {e}"))?;
    Ok(out)
}

/// The colour scale of a continuous column over `[lo, hi]`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scale {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) signed: bool,
}

impl Scale {
    /// The scale of the finite values of `values` (an empty or single-valued set gets a
    /// range around its value).
    pub(crate) fn of(values: &[f64], signed: bool) -> Scale {
        let (mut lo, mut hi) = values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        if lo > hi {
            (lo, hi) = (0.0, 1.0);
        } else if lo == hi {
            let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.05 };
            (lo, hi) = (lo - d, hi + d);
        }
        Scale { lo, hi, signed }
    }

    /// The colour of `v` (infinities at the ends).
    pub(crate) fn color(&self, v: f64) -> RGBColor {
        if self.signed {
            // each side of zero scaled to its own extreme: white at zero, full red at the
            // most negative value, full blue at the largest
            if v < 0.0 {
                ramp(&NEGATIVE, if self.lo < 0.0 { v / self.lo } else { 1.0 })
            } else {
                ramp(&POSITIVE, if self.hi > 0.0 { v / self.hi } else { 0.0 })
            }
        } else {
            let t = (v - self.lo) / (self.hi - self.lo);
            ViridisRGB.get_color_normalized(if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } as f32, 0.0, 1.0)
        }
    }
}

/// Linear interpolation along evenly spaced colour stops, `t` in `[0, 1]` (clamped).
fn ramp(stops: &[RGBColor], t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (stops.len() - 1) as f64;
    let k = (x.floor() as usize).min(stops.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    let (a, b) = (stops[k], stops[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The fill of cell `c`: `None` for a cell no row fell into.
pub(crate) fn cell_color(r: &Raster, c: usize, kind: &Kind, scale: &Scale) -> Option<RGBColor> {
    if r.rows[c] == 0 {
        return None;
    }
    if r.reachable[c] == 0 {
        return Some(UNREACHABLE);
    }
    let v = r.value[c];
    if v.is_nan() {
        return Some(NO_VALUE);
    }
    Some(match kind {
        Kind::Boolean { .. } => {
            if v > 0.5 {
                TRUE
            } else {
                FALSE
            }
        }
        Kind::Continuous { .. } => scale.color(v),
    })
}

/// Tick labels for an axis spanning `range`: as few decimals as its size needs, trailing
/// zeros dropped; an exponent for very large or very small numbers.
fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let range = (hi - lo).abs();
    let big = lo.abs().max(hi.abs());
    let decimals = if range > 0.0 { (2 - range.log10().floor() as i32).clamp(0, 12) as usize } else { 3 };
    move |v: &f64| {
        if big >= 1e5 || (big > 0.0 && big < 1e-4) {
            return format!("{v:.2e}");
        }
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s };
        if s == "-0" { "0".to_owned() } else { s }
    }
}

/// Ticks of length `len` pixels every `spacing` pixels along the boundary, each from the
/// line towards the side where the boundary's field is at or below its level (the
/// oscillating side); `to_px` maps index coordinates to pixels. A tick is left out where
/// the field does not tell the sides apart.
fn boundary_ticks(
    fig: &Figure<'_>,
    to_px: &dyn Fn([f64; 2]) -> (f64, f64),
    spacing: f64,
    len: f64,
) -> Vec<((f64, f64), (f64, f64))> {
    let r = fig.raster;
    // pixels per index step along each axis (the map is axis-aligned and linear)
    let o = to_px([0.0, 0.0]);
    let (sx, sy) = (to_px([1.0, 0.0]).0 - o.0, to_px([0.0, 1.0]).1 - o.1);
    if sx == 0.0 || sy == 0.0 {
        return Vec::new();
    }
    // probe a third of a cell (at least 0.3 pixels) off the line
    let probe = (sx.abs().min(sy.abs()) / 3.0).max(0.3);
    let mut out = Vec::new();
    for line in fig.boundary {
        let mut pts = line.points.clone();
        if line.closed {
            pts.push(pts[0]);
        }
        let (mut walked, mut next) = (0.0, spacing / 2.0);
        for w in pts.windows(2) {
            let (a, b) = (to_px(w[0]), to_px(w[1]));
            let seg = (b.0 - a.0).hypot(b.1 - a.1);
            if seg == 0.0 {
                continue;
            }
            let n = (-(b.1 - a.1) / seg, (b.0 - a.0) / seg);
            while next <= walked + seg {
                let t = (next - walked) / seg;
                let q = [w[0][0] + t * (w[1][0] - w[0][0]), w[0][1] + t * (w[1][1] - w[0][1])];
                let d = [n.0 * probe / sx, n.1 * probe / sy];
                let below = super::contour::side_below(fig.boundary_field, r.nx, r.ny, fig.boundary_level, q, d);
                if let Some(sign) = below {
                    let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                    out.push((p, (p.0 + sign * n.0 * len, p.1 + sign * n.1 * len)));
                }
                next += spacing;
            }
            walked += seg;
        }
    }
    out
}

/// A legend entry's mark.
enum Mark {
    Swatch(RGBColor),
    /// An empty box: no rows.
    Hollow,
    Cross,
    Line,
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let r = fig.raster;
    let (w, h) = root.dim_in_pixel();
    let s = (f64::from(w) / 800.0).min(f64::from(h) / 600.0).clamp(0.6, 3.0);
    let px = |v: f64| (v * s).round().max(1.0) as i32;
    let font = |size: f64| TextStyle::from((FONT, size * s).into_font());
    root.fill(&WHITE)?;

    // title and subtitle, the subtitle's parts in as many lines as fit the width
    let sub_font = font(13.0).color(&RGBColor(70, 70, 70));
    let mut lines: Vec<String> = Vec::new();
    for part in &fig.subtitle {
        let joined = lines.last().map(|l| format!("{l}; {part}"));
        match joined {
            Some(j) if root.estimate_text_size(&j, &sub_font)?.0 + 2 * px(12.0).cast_unsigned() <= w => {
                *lines.last_mut().expect("a line") = j;
            }
            _ => lines.push(part.clone()),
        }
    }
    let line_h = px(18.0);
    let (top, rest) = root.split_vertically(px(36.0) + line_h * i32::try_from(lines.len().max(1)).unwrap_or(1));
    let centre = Pos::new(HPos::Center, VPos::Top);
    top.draw(&Text::new(fig.title.clone(), (w.cast_signed() / 2, px(8.0)), font(20.0).pos(centre)))?;
    for (k, line) in (0..).zip(lines) {
        top.draw(&Text::new(line, (w.cast_signed() / 2, px(34.0) + line_h * k), sub_font.pos(centre)))?;
    }

    let scale = match &fig.kind {
        Kind::Continuous { signed, .. } => {
            let with_value: Vec<f64> = (0..r.value.len()).filter(|&c| r.reachable[c] > 0).map(|c| r.value[c]).collect();
            Scale::of(&with_value, *signed)
        }
        Kind::Boolean { .. } => Scale::of(&[0.0, 1.0], false),
    };

    // the legend's entries, those that occur
    let mut legend: Vec<(Mark, String)> = Vec::new();
    match &fig.kind {
        Kind::Continuous { signed: true, label } => {
            let name = label.split(' ').next().unwrap_or_default();
            legend.push((Mark::Swatch(POSITIVE[4]), format!("{name} > 0: over-damped")));
            legend.push((Mark::Swatch(NEGATIVE[4]), format!("{name} < 0: oscillates")));
        }
        Kind::Boolean { labels } => {
            legend.push((Mark::Swatch(TRUE), labels[1].clone()));
            legend.push((Mark::Swatch(FALSE), labels[0].clone()));
        }
        Kind::Continuous { .. } => {}
    }
    if !fig.boundary.is_empty() {
        legend.push((Mark::Line, fig.boundary_label.clone()));
    }
    let n = r.rows.len();
    if (0..n).any(|c| r.rows[c] > 0 && r.reachable[c] == 0) {
        legend.push((Mark::Swatch(UNREACHABLE), "unreachable".to_owned()));
    }
    if (0..n).any(|c| r.reachable[c] > 0 && r.value[c].is_nan()) {
        legend.push((Mark::Swatch(NO_VALUE), "no value (null)".to_owned()));
    }
    if (0..n).any(|c| r.singular[c]) {
        legend.push((Mark::Cross, "singular pose".to_owned()));
    }
    if r.rows.contains(&0) {
        legend.push((Mark::Hollow, "not in the files".to_owned()));
    }
    // lay the legend out in rows
    let legend_font = font(13.0);
    let (lw, rest_h) = (rest.dim_in_pixel().0.cast_signed(), rest.dim_in_pixel().1.cast_signed());
    let (mark_w, gap, row_h, left) = (px(22.0), px(20.0), px(22.0), px(20.0));
    let mut placed = Vec::new();
    let (mut x, mut row) = (left, 0);
    for (mark, text) in legend {
        let tw = rest.estimate_text_size(&text, &legend_font)?.0.cast_signed();
        let item = mark_w + px(6.0) + tw;
        if x > left && x + item > lw - left {
            (x, row) = (left, row + 1);
        }
        placed.push((x, row, mark, text));
        x += item + gap;
    }
    let legend_h = if placed.is_empty() { px(6.0) } else { (row + 1) * row_h + px(10.0) };
    let (middle, bottom) = rest.split_vertically(rest_h - legend_h);
    for (x, row, mark, text) in placed {
        let y = px(4.0) + row * row_h;
        let (a, b) = ((x, y + px(3.0)), (x + mark_w, y + px(17.0)));
        let mid = (y + px(10.0), x + mark_w / 2);
        match mark {
            Mark::Swatch(c) => {
                bottom.draw(&Rectangle::new([a, b], c.filled()))?;
                bottom.draw(&Rectangle::new([a, b], BLACK.stroke_width(1)))?;
            }
            Mark::Hollow => bottom.draw(&Rectangle::new([a, b], BLACK.stroke_width(1)))?,
            Mark::Cross => bottom.draw(&Cross::new((mid.1, mid.0), px(5.0), BLACK.stroke_width(px(1.5) as u32)))?,
            Mark::Line => {
                bottom.draw(&PathElement::new(vec![(a.0, mid.0), (b.0, mid.0)], BLACK.stroke_width(px(2.5) as u32)))?;
            }
        }
        let style = legend_font.pos(Pos::new(HPos::Left, VPos::Center));
        bottom.draw(&Text::new(text, (x + mark_w + px(6.0), mid.0), style))?;
    }

    // the map and, beside it, the colour bar or the boolean key
    let (mw, _) = middle.dim_in_pixel();
    let side_w = px(if matches!(fig.kind, Kind::Boolean { .. }) { 30.0 } else { 130.0 });
    let (main, side) = middle.split_horizontally(mw.cast_signed() - side_w);
    let (x0, x1) = (r.x_value(-0.5), r.x_value(r.nx as f64 - 0.5));
    let (y0, y1) = (r.y_value(-0.5), r.y_value(r.ny as f64 - 0.5));
    let (xa, xb) = (x0.min(x1), x0.max(x1));
    let (ya, yb) = (y0.min(y1), y0.max(y1));
    let (top_m, bottom_m, x_area) = (px(6.0), px(6.0), px(46.0));
    let mut chart = ChartBuilder::on(&main)
        .margin_top(top_m)
        .margin_bottom(bottom_m)
        .margin_left(px(10.0))
        .margin_right(px(14.0))
        .x_label_area_size(x_area)
        .y_label_area_size(px(70.0))
        .build_cartesian_2d(xa..xb, ya..yb)?;
    let (fx, fy) = (tick_format(xa, xb), tick_format(ya, yb));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(8)
        .y_labels(8)
        .label_style(font(13.0))
        .axis_desc_style(font(15.0))
        .x_desc(fig.x_label.clone())
        .y_desc(fig.y_label.clone())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .draw()?;

    // cells: one rectangle per run of equal colour along x; a raster finer than the
    // pixels is shown by the cell at the centre of each pixel's block
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let (bx, by) = (r.nx.min(pw.max(1) as usize), r.ny.min(ph.max(1) as usize));
    let block = |k: usize, blocks: usize, cells: usize| (k * cells / blocks, (k + 1) * cells / blocks);
    let mut rects = Vec::new();
    for b in 0..by {
        let (j0, j1) = block(b, by, r.ny);
        let j = (j0 + j1 - 1) / 2;
        let (ylo, yhi) = (r.y_value(j0 as f64 - 0.5), r.y_value(j1 as f64 - 0.5));
        let mut run: Option<(usize, RGBColor)> = None;
        for a in 0..=bx {
            let color = (a < bx).then(|| {
                let (i0, i1) = block(a, bx, r.nx);
                cell_color(r, (i0 + i1 - 1) / 2 + r.nx * j, &fig.kind, &scale)
            });
            let same = matches!((run, color), (Some((_, c)), Some(Some(d))) if c == d);
            if same {
                continue;
            }
            if let Some((start, c)) = run.take() {
                let (i_start, _) = block(start, bx, r.nx);
                let (_, i_end) = block(a - 1, bx, r.nx);
                let (xlo, xhi) = (r.x_value(i_start as f64 - 0.5), r.x_value(i_end as f64 - 0.5));
                rects.push(Rectangle::new([(xlo, ylo), (xhi, yhi)], c.filled()));
            }
            if let Some(Some(c)) = color {
                run = Some((a, c));
            }
        }
    }
    chart.draw_series(rects)?;

    // singular poses
    let cross = px(4.0).max((f64::from(pw) / r.nx as f64 / 3.0) as i32).min(px(8.0));
    let crosses: Vec<_> = (0..n)
        .filter(|&c| r.singular[c])
        .map(|c| {
            let (i, j) = (c % r.nx, c / r.nx);
            Cross::new((r.x_value(i as f64), r.y_value(j as f64)), cross, BLACK.stroke_width(px(1.5) as u32))
        })
        .collect();
    chart.draw_series(crosses)?;

    // the over-damping boundary: black on a thin white halo, visible on any colour
    let path = |l: &Polyline| {
        let mut pts: Vec<(f64, f64)> = l.points.iter().map(|p| (r.x_value(p[0]), r.y_value(p[1]))).collect();
        if l.closed {
            pts.push(pts[0]);
        }
        pts
    };
    for (color, width) in [(WHITE, 4.5), (BLACK, 2.5)] {
        chart.draw_series(
            fig.boundary.iter().map(|l| PathElement::new(path(l), color.stroke_width(px(width) as u32))),
        )?;
    }
    // short ticks along it on the oscillating side, as on a map's depression contours
    let to_px = |p: [f64; 2]| {
        let (x, y) = chart.backend_coord(&(r.x_value(p[0]), r.y_value(p[1])));
        (f64::from(x), f64::from(y))
    };
    let ticks = boundary_ticks(fig, &to_px, f64::from(px(16.0)), f64::from(px(6.0)));
    let base = chart.plotting_area().get_base_pixel();
    let pixels = chart.plotting_area().strip_coord_spec();
    for (a, b) in ticks {
        let at = |p: (f64, f64)| (p.0.round() as i32 - base.0, p.1.round() as i32 - base.1);
        pixels.draw(&PathElement::new(vec![at(a), at(b)], BLACK.stroke_width(px(2.0) as u32)))?;
    }
    // a frame around the map
    chart.plotting_area().draw(&Rectangle::new([(xa, ya), (xb, yb)], BLACK.stroke_width(1)))?;

    match &fig.kind {
        Kind::Continuous { label, signed } => {
            // the colour bar, as tall as the map
            // the tick labels' width (the widest of a few), then the label beside them
            let fv = tick_format(scale.lo, scale.hi);
            let mut ticks_w = 0;
            for k in 0..=8 {
                let v = scale.lo + (scale.hi - scale.lo) * f64::from(k) / 8.0;
                ticks_w = ticks_w.max(side.estimate_text_size(&fv(&v), &font(13.0))?.0.cast_signed());
            }
            let bar_w = px(24.0);
            let labels_w = (ticks_w + px(34.0)).min(side_w - bar_w - px(6.0));
            let mut bar = ChartBuilder::on(&side)
                .margin_top(top_m)
                .margin_bottom(bottom_m + x_area)
                .margin_left(px(6.0))
                .margin_right(side_w - px(6.0) - bar_w - labels_w)
                .right_y_label_area_size(labels_w)
                .build_cartesian_2d(0.0..1.0, scale.lo..scale.hi)?;
            bar.configure_mesh()
                .set_tick_mark_size(LabelAreaPosition::Right, px(5.0))
                .disable_mesh()
                .disable_x_axis()
                .y_labels(8)
                .label_style(font(13.0))
                .axis_desc_style(font(15.0))
                .y_desc(label.clone())
                .y_label_formatter(&fv)
                .draw()?;
            let bands = 256;
            let step = (scale.hi - scale.lo) / f64::from(bands);
            bar.draw_series((0..bands).map(|k| {
                let v = scale.lo + step * f64::from(k);
                Rectangle::new([(0.0, v), (1.0, v + step)], scale.color(v + step / 2.0).filled())
            }))?;
            if *signed && scale.lo < 0.0 && scale.hi > 0.0 {
                bar.draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, 0.0), (1.0, 0.0)],
                    BLACK.stroke_width(px(2.0) as u32),
                )))?;
            }
            bar.plotting_area().draw(&Rectangle::new([(0.0, scale.lo), (1.0, scale.hi)], BLACK.stroke_width(1)))?;
        }
        Kind::Boolean { .. } => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_scale_is_white_at_zero_and_saturated_at_each_end() {
        let s = Scale::of(&[-0.03, 0.1, 3.5, f64::NAN, f64::INFINITY], true);
        assert_eq!((s.lo, s.hi), (-0.03, 3.5), "finite values only");
        assert_eq!(s.color(0.0), RGBColor(247, 247, 247));
        assert_eq!(s.color(-0.03), NEGATIVE[5]);
        assert_eq!(s.color(3.5), POSITIVE[5]);
        assert_eq!(s.color(f64::INFINITY), POSITIVE[5]);
        // reddish below zero, bluish above, however small
        let (neg, pos) = (s.color(-0.001), s.color(0.01));
        assert!(neg.0 > neg.2 && pos.2 > pos.0, "{neg:?} {pos:?}");
        // halfway on each side: between the middle stops
        assert_eq!(s.color(-0.015), ramp(&NEGATIVE, 0.5));
    }

    #[test]
    fn sequential_scale_runs_through_viridis() {
        let s = Scale::of(&[2.0, 4.0], false);
        assert_eq!(s.color(2.0), RGBColor(68, 1, 84));
        assert_eq!(s.color(4.0), RGBColor(254, 232, 37));
        assert_eq!(s.color(100.0), RGBColor(254, 232, 37), "clamped");
        // a single value or none still gives a range
        let one = Scale::of(&[5.0], false);
        assert!(one.lo < 5.0 && one.hi > 5.0);
        let none = Scale::of(&[], false);
        assert!(none.lo < none.hi);
    }

    #[test]
    fn ramp_hits_its_stops() {
        for (k, c) in POSITIVE.iter().enumerate() {
            assert_eq!(ramp(&POSITIVE, k as f64 / 5.0), *c);
        }
        assert_eq!(ramp(&POSITIVE, -1.0), POSITIVE[0]);
        assert_eq!(ramp(&POSITIVE, f64::NAN), POSITIVE[0]);
    }

    #[test]
    fn boundary_ticks_point_to_the_oscillating_side() {
        use stewart_vib::{Grid, Platform};

        use crate::plot::{Selection, boundary};
        // a disc of negative margin (oscillating) in an over-damped plane
        let grid = Grid::parse("x=-1:1:41,y=-1:1:41", Platform::default().home()).unwrap();
        let mut r = Raster::new(Selection::new(&grid, 0, 1, &[], None).unwrap());
        for j in 0..41 {
            for i in 0..41 {
                let (x, y) = (r.x_value(i as f64), r.y_value(j as f64));
                r.margin[i + 41 * j] = x * x + y * y - 0.36;
            }
        }
        let b = boundary(&r);
        let kind = Kind::Continuous { label: "margin (–)".into(), signed: true };
        let fig = Figure {
            title: String::new(),
            subtitle: Vec::new(),
            x_label: String::new(),
            y_label: String::new(),
            raster: &r,
            kind,
            boundary: &b.lines,
            boundary_label: b.label.clone(),
            boundary_field: b.field,
            boundary_level: b.level,
        };
        // 10 pixels per cell, y downwards as on a screen
        let to_px = |p: [f64; 2]| (100.0 + 10.0 * p[0], 600.0 - 10.0 * p[1]);
        let ticks = boundary_ticks(&fig, &to_px, 16.0, 6.0);
        let centre = to_px([20.0, 20.0]);
        let radius = 0.6 / 0.05 * 10.0; // 0.6 m at 0.05 m per cell, 10 pixels per cell
        let expected = std::f64::consts::TAU * radius / 16.0;
        assert!((ticks.len() as f64 - expected).abs() <= 2.0, "{} ticks, {expected} expected", ticks.len());
        let d = |p: (f64, f64)| (p.0 - centre.0).hypot(p.1 - centre.1);
        for (a, z) in ticks {
            assert!((d(a) - radius).abs() < 1.0, "tick at {a:?} off the circle");
            assert!((d(a) - d(z) - 6.0).abs() < 0.1, "tick {a:?} → {z:?} not inwards");
        }
    }

    #[test]
    fn tick_labels_are_short() {
        let f = tick_format(-0.1, 0.1);
        assert_eq!(f(&-0.1), "-0.1");
        assert_eq!(f(&0.05), "0.05");
        assert_eq!(f(&0.30000000000000004), "0.3");
        assert_eq!(f(&-0.0), "0");
        let f = tick_format(-10.0, 10.0);
        assert_eq!(f(&5.0), "5");
        let f = tick_format(0.0, 2e6);
        assert_eq!(f(&1.5e6), "1.50e6");
    }
}
