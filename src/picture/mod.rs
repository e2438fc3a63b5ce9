//! Pictures of the simulation as files: an episode as an animated GIF ([`episode`]), the
//! empowerment plot as PNG and SVG ([`plot`]). Drawn by hand into RGB pixels ([`Canvas`]), with
//! text from egui's own font, so the desktop, the browser and `empowernav render` make the same
//! bytes and the browser build needs no canvas or system font.

pub mod episode;
pub mod plot;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};

/// What went wrong making a picture.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange { field: &'static str, value: String, allowed: String },
    #[error("there is nothing to draw: {0}")]
    Empty(&'static str),
    #[error("encoding the {0}: {1}")]
    Encode(&'static str, String),
}

/// 8-bit RGB pixels, row by row, drawn on with anti-aliased discs, lines and text.
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

/// The font text is drawn in (`store::page::font`, the panels' own). The browser page starts the
/// app only once its font is in, and the panels refuse a font that fails its digest first.
fn font() -> FontRef<'static> {
    let bytes = crate::store::page::font().expect("the page's font (checked when the panels start)");
    FontRef::try_from_slice(bytes).expect("egui's bundled font parses")
}

impl Canvas {
    pub fn new(width: u32, height: u32, background: [u8; 3]) -> Self {
        let rgb = background.iter().copied().cycle().take((width * height * 3) as usize).collect();
        Self { width, height, rgb }
    }

    /// Blends `colour` into pixel (x, y) with coverage `alpha` in [0, 1].
    fn blend(&mut self, x: i64, y: i64, colour: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) || alpha <= 0.0 {
            return;
        }
        let at = ((y as usize) * self.width as usize + x as usize) * 3;
        let a = alpha.min(1.0);
        for (c, p) in colour.iter().zip(&mut self.rgb[at..at + 3]) {
            *p = (f32::from(*p) * (1.0 - a) + f32::from(*c) * a).round() as u8;
        }
    }

    /// A filled disc of radius `r` pixels about (cx, cy).
    pub fn disc(&mut self, (cx, cy): (f32, f32), r: f32, colour: [u8; 3]) {
        self.ring_or_disc((cx, cy), 0.0, r, colour);
    }

    /// A ring between radii `inner` and `outer` pixels.
    pub fn ring(&mut self, centre: (f32, f32), inner: f32, outer: f32, colour: [u8; 3]) {
        self.ring_or_disc(centre, inner, outer, colour);
    }

    fn ring_or_disc(&mut self, (cx, cy): (f32, f32), inner: f32, outer: f32, colour: [u8; 3]) {
        let (x0, x1) = ((cx - outer - 1.0).floor() as i64, (cx + outer + 1.0).ceil() as i64);
        let (y0, y1) = ((cy - outer - 1.0).floor() as i64, (cy + outer + 1.0).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let d = ((x as f32 + 0.5 - cx).powi(2) + (y as f32 + 0.5 - cy).powi(2)).sqrt();
                let cover = (outer + 0.5 - d).clamp(0.0, 1.0)
                    * if inner > 0.0 { (d - inner + 0.5).clamp(0.0, 1.0) } else { 1.0 };
                self.blend(x, y, colour, cover);
            }
        }
    }

    /// A line `width` pixels wide from `a` to `b`.
    pub fn line(&mut self, a: (f32, f32), b: (f32, f32), width: f32, colour: [u8; 3]) {
        let half = width / 2.0;
        let (x0, x1) =
            ((a.0.min(b.0) - half - 1.0).floor() as i64, (a.0.max(b.0) + half + 1.0).ceil() as i64);
        let (y0, y1) =
            ((a.1.min(b.1) - half - 1.0).floor() as i64, (a.1.max(b.1) + half + 1.0).ceil() as i64);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let length2 = (dx * dx + dy * dy).max(1e-12);
        let (x0, x1, y0, y1) = self.clip(x0, x1, y0, y1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let t = (((px - a.0) * dx + (py - a.1) * dy) / length2).clamp(0.0, 1.0);
                let d = ((px - a.0 - t * dx).powi(2) + (py - a.1 - t * dy).powi(2)).sqrt();
                self.blend(x, y, colour, (half + 0.5 - d).clamp(0.0, 1.0));
            }
        }
    }

    /// The pixel box (inclusive) cut to the canvas, so a shape far off it costs nothing.
    fn clip(&self, x0: i64, x1: i64, y0: i64, y1: i64) -> (i64, i64, i64, i64) {
        (x0.max(0), x1.min(i64::from(self.width) - 1), y0.max(0), y1.min(i64::from(self.height) - 1))
    }

    /// A filled polygon (even-odd rule, pixel centres inside).
    pub fn polygon(&mut self, points: &[(f32, f32)], colour: [u8; 3]) {
        if points.len() < 3 {
            return;
        }
        let lo =
            |f: fn(&(f32, f32)) -> f32| points.iter().map(f).fold(f32::INFINITY, f32::min).floor() as i64;
        let hi =
            |f: fn(&(f32, f32)) -> f32| points.iter().map(f).fold(f32::NEG_INFINITY, f32::max).ceil() as i64;
        let (x0, x1, y0, y1) = self.clip(lo(|p| p.0), hi(|p| p.0), lo(|p| p.1), hi(|p| p.1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let mut inside = false;
                for (i, a) in points.iter().enumerate() {
                    let b = points[(i + 1) % points.len()];
                    if (a.1 > py) != (b.1 > py) && px < a.0 + (py - a.1) * (b.0 - a.0) / (b.1 - a.1) {
                        inside = !inside;
                    }
                }
                if inside {
                    self.blend(x, y, colour, 1.0);
                }
            }
        }
    }

    /// A filled axis-aligned rectangle, pixel corners included.
    pub fn rect(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), colour: [u8; 3]) {
        for y in y0..y1 {
            for x in x0..x1 {
                self.blend(x, y, colour, 1.0);
            }
        }
    }

    /// Text `size` pixels high whose top-left corner is at (x, y); returns its width.
    pub fn text(&mut self, text: &str, (x, y): (f32, f32), size: f32, colour: [u8; 3]) -> f32 {
        let font = font();
        let scaled = font.as_scaled(PxScale::from(size));
        let mut caret = x;
        let baseline = y + scaled.ascent();
        for c in text.chars() {
            let glyph = scaled.scaled_glyph(c);
            let advance = scaled.h_advance(glyph.id);
            let mut glyph = glyph;
            glyph.position = ab_glyph::point(caret, baseline);
            if let Some(outline) = font.outline_glyph(glyph) {
                let bounds = outline.px_bounds();
                outline.draw(|gx, gy, cover| {
                    self.blend(
                        bounds.min.x as i64 + i64::from(gx),
                        bounds.min.y as i64 + i64::from(gy),
                        colour,
                        cover,
                    );
                });
            }
            caret += advance;
        }
        caret - x
    }

    /// The width `text` would take at `size` pixels.
    pub fn text_width(text: &str, size: f32) -> f32 {
        let font = font();
        let scaled = font.as_scaled(PxScale::from(size));
        text.chars().map(|c| scaled.h_advance(scaled.glyph_id(c))).sum()
    }

    /// The canvas as a PNG file's bytes.
    pub fn png(&self) -> Result<Vec<u8>, PictureError> {
        let mut bytes = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut bytes, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let failed = |e: png::EncodingError| PictureError::Encode("PNG", e.to_string());
            let mut writer = encoder.write_header().map_err(failed)?;
            writer.write_image_data(&self.rgb).map_err(failed)?;
        }
        Ok(bytes)
    }
}
