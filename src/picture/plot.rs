//! The empowerment plot as the visualiser shows it, as a file: each human's empowerment over
//! time in its own colour, their mean in black, discomfort events as red ticks under the axis.
//! One layout, drawn by one [`Pen`] into PNG pixels or into SVG text.

use std::fmt::Write;

use super::{Canvas, PictureError};
use crate::palette::{DISCOMFORT_RGB8, EMPOWERMENT_RANGE, human_rgb8};

/// Plot size in pixels.
pub const SIZE: (u32, u32) = (900, 500);
const MARGIN: (f32, f32, f32, f32) = (70.0, 30.0, 50.0, 60.0); // left, right, top, bottom
const BLACK: [u8; 3] = [0, 0, 0];
const AXIS: [u8; 3] = [90, 90, 90];
const GRID: [u8; 3] = [225, 225, 225];
const RED: [u8; 3] = DISCOMFORT_RGB8;

/// What the plot shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EmpowermentPlot {
    pub title: String,
    /// The time of each step.
    pub times: Vec<f64>,
    /// Per human, its empowerment at each step (shorter once it stops being scored).
    pub humans: Vec<Vec<f32>>,
    /// The mean over humans at each step.
    pub mean: Vec<f64>,
    /// (time, human) of each discomfort event.
    pub discomfort: Vec<(f64, usize)>,
}

/// Something the plot can be drawn with.
trait Pen {
    fn line(&mut self, a: (f32, f32), b: (f32, f32), width: f32, colour: [u8; 3]);
    fn polyline(&mut self, points: &[(f32, f32)], width: f32, colour: [u8; 3]) {
        for pair in points.windows(2) {
            self.line(pair[0], pair[1], width, colour);
        }
    }
    /// Text whose top-left corner (or top-centre, `centred`) is at `at`.
    fn text(&mut self, text: &str, at: (f32, f32), size: f32, colour: [u8; 3], centred: bool);
}

impl Pen for Canvas {
    fn line(&mut self, a: (f32, f32), b: (f32, f32), width: f32, colour: [u8; 3]) {
        Canvas::line(self, a, b, width, colour);
    }
    fn text(&mut self, text: &str, at: (f32, f32), size: f32, colour: [u8; 3], centred: bool) {
        let x = if centred { at.0 - Canvas::text_width(text, size) / 2.0 } else { at.0 };
        Canvas::text(self, text, (x, at.1), size, colour);
    }
}

/// SVG elements, appended as text.
struct Svg(String);

fn hex([r, g, b]: [u8; 3]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

impl Pen for Svg {
    fn line(&mut self, a: (f32, f32), b: (f32, f32), width: f32, colour: [u8; 3]) {
        let _ = writeln!(
            self.0,
            r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="{width}"/>"#,
            a.0,
            a.1,
            b.0,
            b.1,
            hex(colour)
        );
    }
    fn polyline(&mut self, points: &[(f32, f32)], width: f32, colour: [u8; 3]) {
        let points: Vec<String> = points.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
        let _ = writeln!(
            self.0,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{width}"/>"#,
            points.join(" "),
            hex(colour)
        );
    }
    fn text(&mut self, text: &str, at: (f32, f32), size: f32, colour: [u8; 3], centred: bool) {
        // SVG places text by its baseline: about 0.8 of the size below the top.
        let anchor = if centred { r#" text-anchor="middle""# } else { "" };
        let _ = writeln!(
            self.0,
            r#"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="{size}" fill="{}"{anchor}>{}</text>"#,
            at.0,
            at.1 + 0.8 * size,
            hex(colour),
            escape(text)
        );
    }
}

impl EmpowermentPlot {
    fn check(&self) -> Result<(), PictureError> {
        if self.times.is_empty() {
            return Err(PictureError::Empty("no step has been scored yet"));
        }
        Ok(())
    }

    /// The plot as an SVG document.
    pub fn svg(&self) -> Result<String, PictureError> {
        self.check()?;
        let (w, h) = SIZE;
        let mut svg = Svg(format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n\
             <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
        ));
        self.draw(&mut svg);
        svg.0.push_str("</svg>\n");
        Ok(svg.0)
    }

    /// The plot as a PNG file's bytes.
    pub fn png(&self) -> Result<Vec<u8>, PictureError> {
        self.check()?;
        let mut canvas = Canvas::new(SIZE.0, SIZE.1, [255, 255, 255]);
        self.draw(&mut canvas);
        canvas.png()
    }

    fn draw(&self, pen: &mut impl Pen) {
        let (w, h) = (SIZE.0 as f32, SIZE.1 as f32);
        let (left, right, top, bottom) = MARGIN;
        let t_max = self.times.last().copied().unwrap_or(1.0).max(self.times[0] + 1e-9);
        let t_min = self.times[0].min(t_max - 1e-9);
        let finite = self.humans.iter().flatten().map(|&v| f64::from(v)).chain(self.mean.iter().copied());
        let e_max = finite.filter(|v| v.is_finite()).fold(f64::from(EMPOWERMENT_RANGE.1), f64::max).ceil();
        let x = |t: f64| left + ((t - t_min) / (t_max - t_min)) as f32 * (w - left - right);
        let y = |e: f64| top + (1.0 - (e / e_max) as f32) * (h - top - bottom);
        // Grid and tick labels: whole nats, five time ticks.
        for k in 0..=(e_max as usize) {
            let at = y(k as f64);
            pen.line((left, at), (w - right, at), 1.0, GRID);
            pen.text(&k.to_string(), (left - 24.0, at - 8.0), 14.0, AXIS, false);
        }
        for k in 0..=5 {
            let t = t_min + (t_max - t_min) * f64::from(k) / 5.0;
            pen.text(&format!("{t:.1}"), (x(t), h - bottom + 8.0), 14.0, AXIS, true);
        }
        pen.line((left, top), (left, h - bottom), 1.5, AXIS);
        pen.line((left, h - bottom), (w - right, h - bottom), 1.5, AXIS);
        pen.text("time (s)", ((left + w - right) / 2.0, h - bottom + 30.0), 15.0, BLACK, true);
        pen.text("empowerment (nats)", (8.0, top - 22.0), 15.0, BLACK, false);
        pen.text(&self.title, (w / 2.0, 6.0), 17.0, BLACK, true);
        for (i, series) in self.humans.iter().enumerate() {
            let points: Vec<(f32, f32)> = series
                .iter()
                .zip(&self.times)
                .filter(|(v, _)| v.is_finite())
                .map(|(&v, &t)| (x(t), y(f64::from(v))))
                .collect();
            pen.polyline(&points, 1.5, human_rgb8(i));
        }
        let mean: Vec<(f32, f32)> = self
            .mean
            .iter()
            .zip(&self.times)
            .filter(|(v, _)| v.is_finite())
            .map(|(&v, &t)| (x(t), y(v)))
            .collect();
        pen.polyline(&mean, 3.0, BLACK);
        for &(t, _) in &self.discomfort {
            let at = x(t);
            pen.line((at, h - bottom - 8.0), (at, h - bottom), 2.0, RED);
        }
    }
}
