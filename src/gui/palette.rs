//! The empowerment colour scale, shared by the scene and the legend.

use bevy::prelude::*;

/// Empowerment values (nats) mapped onto the scale; outside values take its ends.
pub const EMPOWERMENT_RANGE: (f32, f32) = (0.0, 4.0);
/// Materials in the scale (one handle per step avoids a material per human per frame).
pub const STEPS: usize = 32;

/// Viridis-like stops: low empowerment dark purple, high bright yellow.
const STOPS: [[f32; 3]; 5] = [
    [0.267, 0.005, 0.329],
    [0.231, 0.322, 0.545],
    [0.129, 0.569, 0.549],
    [0.369, 0.788, 0.384],
    [0.992, 0.906, 0.145],
];

/// The colour of `t` in [0, 1].
pub fn scale(t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f32;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f]
}

/// Where `value` sits on the scale, in [0, 1].
pub fn position(value: f32) -> f32 {
    ((value - EMPOWERMENT_RANGE.0) / (EMPOWERMENT_RANGE.1 - EMPOWERMENT_RANGE.0)).clamp(0.0, 1.0)
}

/// The scale step of `value`.
pub fn step_of(value: f32) -> usize {
    ((position(value) * (STEPS - 1) as f32).round() as usize).min(STEPS - 1)
}

pub fn bevy_colour(rgb: [f32; 3]) -> Color {
    Color::srgb(rgb[0], rgb[1], rgb[2])
}

pub fn egui_colour(rgb: [f32; 3]) -> bevy_egui::egui::Color32 {
    bevy_egui::egui::Color32::from_rgb((rgb[0] * 255.0) as u8, (rgb[1] * 255.0) as u8, (rgb[2] * 255.0) as u8)
}

/// A distinct colour per human for the plots (golden-angle hues).
pub fn human_colour(i: usize) -> bevy_egui::egui::Color32 {
    let hue = (i as f32 * 137.508) % 360.0;
    let c = Color::hsl(hue, 0.65, 0.5).to_srgba();
    bevy_egui::egui::Color32::from_rgb((c.red * 255.0) as u8, (c.green * 255.0) as u8, (c.blue * 255.0) as u8)
}
