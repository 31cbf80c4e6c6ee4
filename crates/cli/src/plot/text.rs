//! Text on the bitmap, laid out glyph by glyph with the embedded font: a drawing backend
//! that passes everything to the one it wraps except text. plotters' own `ab_glyph` text
//! drops each glyph's left side bearing (letters of one word drift apart and together);
//! here every glyph is drawn where the font puts it, kerned, anchored and rotated as
//! plotters asks, and its size is measured the same way.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters::prelude::DrawingBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind};

/// The embedded DejaVu Sans, parsed once.
pub(crate) fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(dejavu::sans::regular()).ok()).as_ref()
}

/// A backend whose text is drawn by [`draw_glyphs`].
pub(crate) struct Crisp<B>(pub(crate) B);

/// The width of `text` at `size` pixels, its height (ascent − descent), its ascent.
fn measure(font: &FontRef<'static>, size: f64, text: &str) -> (f32, f32, f32) {
    let f = font.as_scaled(PxScale::from(size as f32));
    let mut caret = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        caret += f.h_advance(id);
        prev = Some(id);
    }
    (caret, f.ascent() - f.descent(), f.ascent())
}

/// Call `pixel(x, y, coverage)` for every pixel of `text` drawn at `size` pixels with its
/// box's top left at the origin, before anchoring and rotation.
fn draw_glyphs(font: &FontRef<'static>, size: f64, text: &str, mut pixel: impl FnMut(i32, i32, f32)) {
    let f = font.as_scaled(PxScale::from(size as f32));
    let ascent = f.ascent();
    let mut caret = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        let glyph = id.with_scale_and_position(f.scale(), point(caret, ascent));
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|x, y, cov| pixel(b.min.x as i32 + x.cast_signed(), b.min.y as i32 + y.cast_signed(), cov));
        }
        caret += f.h_advance(id);
        prev = Some(id);
    }
}

impl<B: DrawingBackend> DrawingBackend for Crisp<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        let Some(font) = font() else { return self.0.draw_text(text, style, pos) };
        if color.alpha == 0.0 {
            return Ok(());
        }
        let (w, h, _) = measure(font, style.size(), text);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -w / 2.0,
            HPos::Right => -w,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0.0,
            VPos::Center => -h / 2.0,
            VPos::Bottom => -h,
        };
        let (dx, dy) = (dx.round() as i32, dy.round() as i32);
        let trans = style.transform();
        let mut result = Ok(());
        draw_glyphs(font, style.size(), text, |x, y, cov| {
            if result.is_ok() && cov > 0.0 {
                let (x, y) = trans.transform(x + dx, y + dy);
                let c = BackendColor { alpha: color.alpha * f64::from(cov.min(1.0)), rgb: color.rgb };
                result = self.0.draw_pixel((pos.0 + x, pos.1 + y), c);
            }
        });
        result
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let Some(font) = font() else { return self.0.estimate_text_size(text, style) };
        let (w, h, _) = measure(font, style.size(), text);
        Ok((w.ceil() as u32, h.ceil() as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_are_drawn_inside_the_measured_box_in_order() {
        let font = font().expect("the embedded font parses");
        let size = 20.0;
        let (w, h, ascent) = measure(font, size, "Hx");
        assert!(w > 10.0 && w < 40.0 && h > 15.0 && h < 30.0 && ascent < h, "{w} {h} {ascent}");
        let mut pixels = Vec::new();
        draw_glyphs(font, size, "Hx", |x, y, c| {
            if c > 0.5 {
                pixels.push((x, y));
            }
        });
        // every inked pixel inside the box (a pixel of slack for antialiasing)
        assert!(pixels.iter().all(|&(x, y)| x >= -1 && (x as f32) <= w + 1.0 && y >= -1 && (y as f32) <= h + 1.0));
        // "H" sits on the baseline: its lowest inked row is the baseline row
        let mut h_only = Vec::new();
        draw_glyphs(font, size, "H", |x, y, c| {
            if c > 0.5 {
                h_only.push((x, y));
            }
        });
        let bottom = h_only.iter().map(|p| p.1).max().unwrap();
        assert!((bottom as f32 - ascent).abs() <= 1.5, "baseline at {ascent}, H ends at {bottom}");
        // the "H" starts at its side bearing, not at 0, and "x" after its advance
        let h_left = h_only.iter().map(|p| p.0).min().unwrap();
        let f = font.as_scaled(PxScale::from(size as f32));
        let bearing = f.h_side_bearing(f.glyph_id('H'));
        assert!((h_left as f32 - bearing).abs() <= 1.0, "H at {h_left}, bearing {bearing}");
        let x_left = pixels.iter().filter(|p| !h_only.contains(p)).map(|p| p.0).min().unwrap();
        assert!(x_left as f32 >= f.h_advance(f.glyph_id('H')) - 1.0, "x at {x_left}");
    }
}
