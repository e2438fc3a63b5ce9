//! The empowerment colour scale, shared by the scene and the legend.

use bevy::prelude::*;

pub use crate::palette::scale;

/// Materials in the scale (one handle per step avoids a material per human per frame).
pub const STEPS: usize = 32;

/// The scale step of `value` on the scale `range` (a measure's own, `Measure::scale`).
pub fn step_in(value: f32, range: (f32, f32)) -> usize {
    let t = ((value - range.0) / (range.1 - range.0)).clamp(0.0, 1.0);
    ((t * (STEPS - 1) as f32).round() as usize).min(STEPS - 1)
}

pub fn bevy_colour(rgb: [f32; 3]) -> Color {
    Color::srgb(rgb[0], rgb[1], rgb[2])
}

pub fn egui_colour(rgb: [f32; 3]) -> bevy_egui::egui::Color32 {
    bevy_egui::egui::Color32::from_rgb((rgb[0] * 255.0) as u8, (rgb[1] * 255.0) as u8, (rgb[2] * 255.0) as u8)
}

/// An 8-bit colour of `crate::palette` as egui's.
pub fn rgb8([r, g, b]: [u8; 3]) -> bevy_egui::egui::Color32 {
    bevy_egui::egui::Color32::from_rgb(r, g, b)
}

/// The discomfort red of every view (the scene's rings, the plot's dots, the GIFs).
pub fn discomfort_colour() -> bevy_egui::egui::Color32 {
    rgb8(crate::palette::DISCOMFORT_RGB8)
}

/// A distinct colour per human for the plots (the rendered GIFs' too).
pub fn human_colour(i: usize) -> bevy_egui::egui::Color32 {
    rgb8(crate::palette::human_rgb8(i))
}

/// An 8-bit colour of `crate::palette` as bevy's.
pub fn bevy_rgb8([r, g, b]: [u8; 3]) -> Color {
    Color::srgb_u8(r, g, b)
}

/// The robot's blue (the scene, compare panes, the GIFs).
pub fn robot_colour() -> bevy_egui::egui::Color32 {
    rgb8(crate::palette::ROBOT_RGB8)
}
