//! An episode as an animated GIF, one frame per state, drawn as the visualiser draws the scene:
//! humans on the empowerment colour scale with their numbers, the robot blue (pale while
//! invisible) with its heading, goals, a red ring on discomfort, and the scale's legend.

use super::{Canvas, PictureError};
use crate::palette::{ColourScale, DISCOMFORT_RGB8, ROBOT_HIDDEN_RGB8, ROBOT_RGB8, human_rgb8};
use crate::scenario::Scene;

/// Widths a GIF may have (pixels; square frames plus the legend strip).
pub const WIDTH_RANGE: (u32, u32) = (200, 800);
/// Pixels under the scene for the legend and the clock.
const LEGEND: u32 = 56;
const BACKGROUND: [u8; 3] = [245, 245, 240];
const GREY: [u8; 3] = [170, 170, 170];
const RED: [u8; 3] = DISCOMFORT_RGB8;
const BLACK: [u8; 3] = [0, 0, 0];

/// One agent in one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    pub position: [f64; 2],
    pub velocity: [f64; 2],
    pub radius: f64,
}

impl Body {
    /// From a simulation state's position, velocity and radius.
    pub fn new(position: bevy::math::DVec2, velocity: bevy::math::DVec2, radius: f64) -> Self {
        Self { position: [position.x, position.y], velocity: [velocity.x, velocity.y], radius }
    }
}

/// One state of the episode, as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Shot {
    pub time: f64,
    /// None where the crowd walks alone (compare mode's no-robot pane).
    pub robot: Option<Body>,
    pub humans: Vec<Body>,
    /// Each human's colour value (grey where none is known yet).
    pub empowerment: Vec<Option<f32>>,
    pub discomforted: Vec<usize>,
}

/// The GIF of `shots` of the episode that started from `scene`; `width` in [`WIDTH_RANGE`],
/// each frame shown for `time_step` seconds.
pub fn episode_gif(
    scene: &Scene,
    shots: &[Shot],
    visible: bool,
    time_step: f64,
    width: u32,
    scale: ColourScale,
) -> Result<Vec<u8>, PictureError> {
    if !(WIDTH_RANGE.0..=WIDTH_RANGE.1).contains(&width) {
        return Err(PictureError::OutOfRange {
            field: "width",
            value: width.to_string(),
            allowed: format!("{}..={} pixels", WIDTH_RANGE.0, WIDTH_RANGE.1),
        });
    }
    if shots.is_empty() {
        return Err(PictureError::Empty("the episode has no states"));
    }
    let extent = extent_of(scene, shots);
    let height = width + LEGEND;
    let delay = (time_step * 100.0).round().clamp(2.0, 65535.0) as u16;
    let failed = |e: gif::EncodingError| PictureError::Encode("GIF", e.to_string());
    let mut gif = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut gif, width as u16, height as u16, &[]).map_err(failed)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(failed)?;
        for shot in shots {
            let canvas = draw(scene, shot, visible, extent, width, height, scale);
            let mut frame = gif::Frame::from_rgb_speed(width as u16, height as u16, &canvas.rgb, 10);
            frame.delay = delay;
            encoder.write_frame(&frame).map_err(failed)?;
        }
    }
    Ok(gif)
}

/// The view's half-width (m): every start, goal and visited position, with a metre to spare.
fn extent_of(scene: &Scene, shots: &[Shot]) -> f64 {
    std::iter::once(&scene.robot)
        .chain(&scene.humans)
        .flat_map(|a| [a.position, a.goal])
        .chain(shots.iter().flat_map(|s| s.robot.iter().chain(&s.humans).map(|b| b.position)))
        .fold(1.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()))
        + 1.0
}

/// A PNG of the scene's start (`render --still`): its walls, bodies and goals, the humans grey
/// (no step has been scored); `width` in [`WIDTH_RANGE`].
pub fn scene_png(scene: &Scene, visible: bool, width: u32) -> Result<Vec<u8>, PictureError> {
    if !(WIDTH_RANGE.0..=WIDTH_RANGE.1).contains(&width) {
        return Err(PictureError::OutOfRange {
            field: "width",
            value: width.to_string(),
            allowed: format!("{}..={} pixels", WIDTH_RANGE.0, WIDTH_RANGE.1),
        });
    }
    let body = |a: &crate::scenario::AgentInit| Body {
        position: a.position,
        velocity: a.velocity,
        radius: a.radius,
    };
    let shot = Shot {
        time: 0.0,
        robot: Some(body(&scene.robot)),
        humans: scene.humans.iter().map(body).collect(),
        empowerment: vec![None; scene.humans.len()],
        discomforted: Vec::new(),
    };
    let extent = extent_of(scene, std::slice::from_ref(&shot));
    draw(scene, &shot, visible, extent, width, width + LEGEND, ColourScale::PAPER).png()
}

fn draw(
    scene: &Scene,
    s: &Shot,
    visible: bool,
    extent: f64,
    width: u32,
    height: u32,
    scale: ColourScale,
) -> Canvas {
    let mut canvas = Canvas::new(width, height, BACKGROUND);
    let w = width as f64;
    let px = |p: [f64; 2]| -> (f32, f32) {
        (((p[0] / extent + 1.0) * w / 2.0) as f32, ((1.0 - p[1] / extent) * w / 2.0) as f32)
    };
    let metres = |m: f64| ((m / extent) * w / 2.0).max(2.0) as f32;
    // Walls under everything: solids filled, every edge dark.
    for polygon in &scene.obstacles {
        if polygon.len() >= 3 {
            canvas
                .polygon(&polygon.iter().map(|&p| px(p)).collect::<Vec<_>>(), crate::palette::WALL_FILL_RGB8);
        }
        for (a, b) in crate::walls::polygon_edges(polygon) {
            canvas.line(px(a), px(b), metres(crate::palette::WALL_WIDTH), crate::palette::WALL_RGB8);
        }
    }
    // Goals: the humans' as small grey dots, the robot's as a red cross.
    for h in &scene.humans {
        canvas.disc(px(h.goal), 3.0, GREY);
    }
    let (gx, gy) = px(scene.robot.goal);
    canvas.line((gx - 6.0, gy - 6.0), (gx + 6.0, gy + 6.0), 3.0, RED);
    canvas.line((gx - 6.0, gy + 6.0), (gx + 6.0, gy - 6.0), 3.0, RED);
    for (i, h) in s.humans.iter().enumerate() {
        let colour = s.empowerment.get(i).copied().flatten().map_or(GREY, |v| scale.rgb8(v));
        let (at, r) = (px(h.position), metres(h.radius));
        canvas.disc(at, r, colour);
        if s.discomforted.contains(&i) {
            canvas.ring(at, r + 1.5, r + 4.5, RED);
        }
        canvas.text(&i.to_string(), (at.0 + r, at.1 - r - 14.0), 14.0, human_rgb8(i));
    }
    if let Some(robot) = &s.robot {
        let (at, r) = (px(robot.position), metres(robot.radius));
        canvas.disc(at, r, if visible { ROBOT_RGB8 } else { ROBOT_HIDDEN_RGB8 });
        let v = robot.velocity;
        let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
        if speed > 1e-6 {
            let p = robot.position;
            let tip = px([p[0] + v[0] / speed * robot.radius, p[1] + v[1] / speed * robot.radius]);
            canvas.line(at, tip, 3.0, RED);
        }
    }
    // The legend: the colour scale, its ends, and the clock.
    let top = i64::from(width) + 8;
    let bar = (i64::from(width) - 40).max(40);
    for k in 0..bar {
        let (lo, hi) = scale.range;
        let v = lo + (hi - lo) * k as f32 / bar as f32;
        canvas.rect((20 + k, top), (21 + k, top + 14), scale.rgb8(v));
    }
    let (lo, hi) = scale.range;
    let row = (top + 18) as f32;
    // The paper estimator's legend reads as it always has; another measure's names itself.
    let (low, high) = if scale == ColourScale::PAPER {
        (format!("empowerment {lo:.0} nats (boxed in)"), format!("{hi:.0}+ (free)"))
    } else {
        (format!("{} {lo:.1} nats (no options)", scale.name), format!("{hi:.2} (many)"))
    };
    canvas.text(&low, (20.0, row), 13.0, BLACK);
    canvas.text(&format!("{high}   t = {:.2} s", s.time), (w as f32 / 2.0 + 20.0, row), 13.0, BLACK);
    canvas
}
