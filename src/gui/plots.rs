//! Live plots: each human's empowerment over the episode and their mean, and the discomfort
//! events beneath on the same time axis.

use bevy::prelude::*;
use bevy_egui::egui;
use egui_plot::{Legend, Line, MarkerShape, Plot, PlotPoints, Points};

use super::palette;
use crate::live::LiveSeries;

pub struct PlotsPlugin;

impl Plugin for PlotsPlugin {
    fn build(&self, _app: &mut App) {
        // Drawn inside the shared layout (see `panels`); nothing to schedule on its own.
    }
}

/// Draws the plots into `ui`; the selected human's line is drawn thicker, `hovered`'s highlighted.
/// Returns the human whose line is under the pointer.
pub fn draw(
    ui: &mut egui::Ui,
    series: &LiveSeries,
    measure: crate::empowerment::Measure,
    time_step: f64,
    selected: Option<usize>,
    hovered: Option<usize>,
    cursor: Option<f64>,
) -> Option<usize> {
    let mean_colour = ui.visuals().strong_text_color();
    ui.horizontal_wrapped(|ui| {
        ui.label(egui::RichText::new(format!("Empowerment over time: {}", measure.info().menu)).strong());
        // A phone-wide plot keeps its height for the lines; the legend names them.
        if ui.available_width() > 420.0 {
            ui.label("(thin: each human; thick: their mean; red dots below: discomfort events)");
        }
    });
    let height = (ui.available_height() - 4.0).max(120.0);
    let mean: Vec<[f64; 2]> =
        series.times.iter().zip(series.mean()).filter(|(_, m)| m.is_finite()).map(|(&t, m)| [t, m]).collect();
    let humans = series.empowerment.len();
    // On a phone-wide plot the legend would cover the lines; the colours match the humans.
    let plot = Plot::new("empowerment");
    let plot = if ui.available_width() > 420.0 { plot.legend(Legend::default()) } else { plot };
    let response = plot
        .height(height)
        .x_axis_label("time (s)")
        .y_axis_label("nats")
        .y_axis_formatter(|mark, _| format!("{:.1}", mark.value))
        // As many decimals as the tick spacing needs (0.25 s apart: "0.25 s", not "0 s" twice).
        .x_axis_formatter(|mark, _| {
            let decimals = if mark.step_size >= 1.0 {
                0
            } else if mark.step_size >= 0.1 {
                1
            } else {
                2
            };
            format!("{:.*} s", decimals, mark.value)
        })
        .include_y(0.0)
        .include_y(f64::from(measure.scale().range.1))
        .allow_scroll(false)
        .show(ui, |plot| {
            for (i, values) in series.empowerment.iter().enumerate() {
                let points: Vec<[f64; 2]> =
                    series.times.iter().zip(values).map(|(&t, &v)| [t, f64::from(v)]).collect();
                let width = if selected == Some(i) { 3.0 } else { 1.0 };
                // Past a dozen humans the legend would crowd the plot; they stay unnamed.
                let name =
                    if humans <= 12 || selected == Some(i) { format!("human {i}") } else { String::new() };
                let line = Line::new(name, PlotPoints::from(points)).color(palette::human_colour(i));
                plot.line(line.width(width).highlight(hovered == Some(i)).id(egui::Id::new(("human", i))));
            }
            if !mean.is_empty() {
                plot.line(Line::new("mean", PlotPoints::from(mean.clone())).color(mean_colour).width(3.0));
            }
            if let Some(t) = cursor {
                plot.vline(egui_plot::VLine::new("shown", t).color(egui::Color32::GRAY));
            }
            let events: Vec<[f64; 2]> =
                series.discomfort.iter().map(|&(t, _)| [t + time_step / 2.0, -0.15]).collect();
            if !events.is_empty() {
                plot.points(
                    Points::new("discomfort", PlotPoints::from(events))
                        .color(super::palette::discomfort_colour())
                        .shape(MarkerShape::Circle)
                        .radius(3.0),
                );
            }
        });
    let item = response.hovered_plot_item?;
    (0..humans).find(|&i| egui::Id::new(("human", i)) == item)
}
