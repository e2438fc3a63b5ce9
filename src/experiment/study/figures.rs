//! The experiment's figures, drawn with plotters from the stage files, each as PNG and SVG:
//! violin plots of Mean Empowerment, empowerment over time, empowerment against crowd size, the
//! paper's Fig. 6 (one episode's empowerment above its discomfort) and Dunn's p-values.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::error::ExperimentError;
use super::super::progress::ExperimentProgress;
use super::config::{ExperimentConfig, setting_name};
use super::stage_files::{column, of_setting, read_csv, text_column};
use super::statistics::Statistics;
use crate::config::RobotPolicyKind;
use crate::stats::kde::{gaussian_kde, linspace, percentile};
use crate::store::write_atomic;

/// The figures' file stems, in drawing order.
pub const FIGURES: [&str; 7] = [
    "violin_mean_empowerment",
    "violin_empowerment_cost",
    "empowerment_vs_time",
    "empowerment_vs_crowd_size",
    "example_episode",
    "dunn_bonferroni",
    "paired_differences",
];

const SIZE: (u32, u32) = (900, 600);
pub(super) const FONT: &str = "sans-serif";

/// One colour per policy, whatever order the config lists them in.
fn colour(policy: &str) -> RGBColor {
    let [r, g, b] = crate::palette::policy_rgb8(policy);
    RGBColor(r, g, b)
}

use crate::policy::registry::label_of_name as label;

/// What plotters reported while drawing a figure.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(String);

/// Its message, not a Debug dump (a full disk reads "No space left on device").
fn err(e: impl std::fmt::Display) -> DrawError {
    DrawError(e.to_string())
}

/// The series' legend, boxed, in the figures' one style.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    size: u32,
) -> Result<(), DrawError> {
    chart
        .configure_series_labels()
        .label_font((FONT, size))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

/// A figure that can draw itself on any plotters backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>;
}

/// Bundled DejaVu Sans, so PNG text needs no system fonts and renders the same everywhere.
pub(super) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let font: &'static [u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
        if plotters::style::register_font(FONT, FontStyle::Normal, font).is_err() {
            eprintln!("warning: the bundled font did not load; PNG text may be missing");
        }
    });
}

/// Writes `figures/{name}.svg` and `.png`, each atomically. (`experiment` is native only: the
/// browser build does not compile this module.)
fn save(out: &Path, name: &str, figure: &impl Figure) -> Result<(), ExperimentError> {
    register_font();
    let failed = |e: DrawError| ExperimentError::Io(format!("figure {name}: {e}"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err).map_err(failed)?;
        figure.draw(&root).map_err(failed)?;
        root.present().map_err(err).map_err(failed)?;
    }
    let svg_path = out.join("figures").join(format!("{name}.svg"));
    write_atomic(&svg_path, svg.as_bytes())?;
    // The bitmap backend encodes only into a file: draw into a scratch file, then place its bytes
    // with the one atomic writer.
    let png_path = out.join("figures").join(format!("{name}.png"));
    // Named as write_atomic's temporaries, so a killed run's is cleared as theirs are.
    let scratch = out.join("figures").join(format!(".{name}.tmp-{}-draw.png", std::process::id()));
    let result = (|| {
        let root = BitMapBackend::new(&scratch, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        figure.draw(&root)?;
        root.present().map_err(err)
    })();
    let bytes = result.and_then(|()| std::fs::read(&scratch).map_err(err));
    let _ = std::fs::remove_file(&scratch);
    Ok(write_atomic(&png_path, &bytes.map_err(failed)?)?)
}

/// Every figure file of a config: each stem per visibility setting, PNG and SVG.
pub fn figure_files(config: &ExperimentConfig) -> Vec<String> {
    config
        .visible
        .iter()
        .flat_map(|&v| FIGURES.iter().map(move |f| figure_name(f, v)))
        .flat_map(|n| [format!("figures/{n}.png"), format!("figures/{n}.svg")])
        .collect()
}

/// `{stem}_{setting}`, e.g. `violin_mean_empowerment_invisible`.
pub fn figure_name(stem: &str, visible: bool) -> String {
    format!("{stem}_{}", setting_name(visible))
}

/// Draws every figure from the stage files in `out`.
pub fn draw_all(
    config: &ExperimentConfig,
    out: &Path,
    progress: &dyn ExperimentProgress,
) -> Result<(), ExperimentError> {
    progress.stage("figures", (FIGURES.len() * config.visible.len()) as u64);
    let names: Vec<String> = config.policies.iter().map(|p| p.kind.name().to_string()).collect();
    let stats = Statistics::read(out)?;
    let (episodes_h, episodes) = read_csv(&out.join("episodes.csv"))?;
    let (time_h, time_rows) = read_csv(&out.join("empowerment_time.csv"))?;
    let (crowd_h, crowd_rows) = read_csv(&out.join("crowd_sizes.csv"))?;
    let (example_h, example_rows) = read_csv(&out.join("example_episode.csv"))?;
    for &visible in &config.visible {
        let setting = setting_name(visible);
        let name = |stem: &str| figure_name(stem, visible);

        let rows = of_setting(&episodes_h, &episodes, visible)?;
        let policy = text_column(&episodes_h, &rows, "policy")?;
        for (stem, value, title, y_desc) in [
            (FIGURES[0], "mean_empowerment", "Mean Empowerment per policy", "Mean Empowerment (nats)"),
            (
                FIGURES[1],
                "empowerment_cost",
                "Empowerment cost per policy (no-robot baseline minus Mean Empowerment)",
                "empowerment cost (nats)",
            ),
        ] {
            let values = column(&episodes_h, &rows, value)?;
            let groups: Vec<(String, Vec<f64>)> = names
                .iter()
                .map(|n| {
                    let x =
                        policy.iter().zip(&values).filter(|(p, v)| *p == n && v.is_finite()).map(|(_, v)| *v);
                    (n.clone(), x.collect())
                })
                .collect();
            let title = format!("{title}, {setting} robot");
            save(
                out,
                &name(stem),
                &Violin { groups, title, y_desc, zero_line: value == "empowerment_cost" },
            )?;
            progress.tick();
        }

        let series = over_time_series(&names, &time_h, &time_rows, visible)?;
        save(out, &name(FIGURES[2]), &OverTime { series, setting })?;
        progress.tick();

        let series = crowd_series(&names, &crowd_h, &crowd_rows, visible)?;
        save(out, &name(FIGURES[3]), &CrowdSize { series, setting })?;
        progress.tick();

        let rows = of_setting(&example_h, &example_rows, visible)?;
        let (time, human, empowerment, discomfort) = (
            column(&example_h, &rows, "time")?,
            column(&example_h, &rows, "human")?,
            column(&example_h, &rows, "empowerment")?,
            column(&example_h, &rows, "discomfort")?,
        );
        let example = Example {
            policy: config.example_policy,
            case: config.example_case,
            setting,
            rows: (0..time.len())
                .map(|i| (time[i], human[i] as usize, empowerment[i], discomfort[i]))
                .collect(),
        };
        save(out, &name(FIGURES[4]), &example)?;
        progress.tick();

        let dunn = &stats.computed(setting, "mean_empowerment")?.unpaired.dunn.bonferroni;
        let (groups, p) = (dunn.groups.clone(), dunn.p.clone());
        save(out, &name(FIGURES[5]), &Heatmap { groups, p, setting })?;
        progress.tick();

        let panels = forest_panels(&stats, setting)?;
        save(out, &name(FIGURES[6]), &Forest { panels, setting, resamples: config.bootstrap_resamples })?;
        progress.tick();
    }
    Ok(())
}

/// One policy pair's label, median paired difference and its interval (low, high).
type PairInterval = (String, f64, f64, f64);

/// Per policy pair, the median paired difference over seeds with its bootstrap 95% interval: Mean
/// Empowerment (left) and the empowerment cost (right). An interval clear of 0 is a difference.
struct Forest {
    /// Per panel: (pair label, median, low, high).
    panels: [Vec<PairInterval>; 2],
    setting: &'static str,
    resamples: usize,
}

impl Figure for Forest {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (title, body) = root.split_vertically(40);
        title
            .titled(
                &format!(
                    "Paired differences, {} robot: median over seeds, bootstrap 95% CI ({} resamples)",
                    self.setting, self.resamples
                ),
                (FONT, 20),
            )
            .map_err(err)?;
        let areas = body.split_evenly((1, 2));
        for (area, (pairs, what)) in
            areas.iter().zip(self.panels.iter().zip(["Mean Empowerment", "empowerment cost"]))
        {
            let xs: Vec<f64> = pairs.iter().flat_map(|p| [p.2, p.3, 0.0]).collect();
            let (lo, hi) = bounds(&xs);
            let k = pairs.len();
            let names: Vec<String> = pairs.iter().map(|p| p.0.clone()).collect();
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(45)
                .y_label_area_size(120)
                .build_cartesian_2d(lo..hi, -0.5..k as f64 - 0.5)
                .map_err(err)?;
            let name_of = |y: &f64| {
                let i = y.round();
                if (y - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(k - 1 - i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            };
            chart
                .configure_mesh()
                .disable_y_mesh()
                .y_labels(k.max(1))
                .y_label_formatter(&name_of)
                .x_desc(format!("{what}: row - column (nats)"))
                .label_style((FONT, 14))
                .draw()
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, -0.5), (0.0, k as f64 - 0.5)],
                    BLACK.mix(0.5).stroke_width(1),
                )))
                .map_err(err)?;
            for (i, &(_, m, l, h)) in pairs.iter().enumerate() {
                if !(m.is_finite() && l.is_finite() && h.is_finite()) {
                    continue;
                }
                let y = (k - 1 - i) as f64;
                // Blue: the interval excludes 0; grey: it does not.
                let c = if l > 0.0 || h < 0.0 { RGBColor(31, 119, 180) } else { RGBColor(120, 120, 120) };
                chart
                    .draw_series(std::iter::once(ErrorBar::new_horizontal(y, l, m, h, c.stroke_width(2), 10)))
                    .map_err(err)?;
                chart.draw_series(std::iter::once(Circle::new((m, y), 5, c.filled()))).map_err(err)?;
            }
        }
        Ok(())
    }
}

/// Violin plots: each policy's KDE (Scott's rule) mirrored, quartiles marked.
struct Violin {
    groups: Vec<(String, Vec<f64>)>,
    title: String,
    y_desc: &'static str,
    /// Marks 0 (no effect), for differences.
    zero_line: bool,
}

impl Figure for Violin {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let mut all: Vec<f64> = self.groups.iter().flat_map(|g| g.1.iter().copied()).collect();
        if self.zero_line {
            all.push(0.0);
        }
        let (lo, hi) = bounds(&all);
        let k = self.groups.len();
        let names: Vec<String> = self.groups.iter().map(|g| label(&g.0)).collect();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..k as f64 - 0.5, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(k)
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc(self.y_desc)
            .label_style((FONT, 16))
            .draw()
            .map_err(err)?;
        if self.zero_line {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(-0.5, 0.0), (k as f64 - 0.5, 0.0)],
                    BLACK.mix(0.5).stroke_width(1),
                )))
                .map_err(err)?;
        }
        for (i, (name, x)) in self.groups.iter().enumerate() {
            if x.len() < 2 {
                continue;
            }
            let c = colour(name);
            let (min, max) =
                x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            let grid = if max > min { linspace(min, max, 100) } else { vec![min] };
            let density = gaussian_kde(x, &grid);
            let peak = density.iter().copied().fold(0.0, f64::max).max(1e-300);
            let centre = i as f64;
            let mut outline: Vec<(f64, f64)> =
                grid.iter().zip(&density).map(|(&y, &d)| (centre + 0.4 * d / peak, y)).collect();
            outline.extend(grid.iter().zip(&density).rev().map(|(&y, &d)| (centre - 0.4 * d / peak, y)));
            chart.draw_series(std::iter::once(Polygon::new(outline.clone(), c.mix(0.45)))).map_err(err)?;
            outline.push(outline[0]);
            chart.draw_series(std::iter::once(PathElement::new(outline, c.stroke_width(2)))).map_err(err)?;
            for (q, width) in [(25.0, 1), (50.0, 3), (75.0, 1)] {
                let y = percentile(x, q);
                let d = gaussian_kde(x, &[y])[0];
                let half = 0.4 * d / peak;
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(centre - half, y), (centre + half, y)],
                        BLACK.stroke_width(width),
                    )))
                    .map_err(err)?;
            }
        }
        Ok(())
    }
}

fn bounds(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-3);
    (lo - pad, hi + pad)
}

/// A policy's points: (time, mean, band low, band high).
type Band = (String, Vec<(f64, f64, f64, f64)>);

/// Mean empowerment at each time step per policy, with its 95% confidence band.
struct OverTime {
    series: Vec<Band>,
    setting: &'static str,
}

impl Figure for OverTime {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let ys: Vec<f64> = self.series.iter().flat_map(|s| s.1.iter().flat_map(|p| [p.2, p.3])).collect();
        let (lo, hi) = bounds(&ys);
        let t_max = self.series.iter().flat_map(|s| s.1.iter().map(|p| p.0)).fold(1.0, f64::max);
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "Empowerment over time, {} robot (mean over episodes and humans, 95% band)",
                    self.setting
                ),
                (FONT, 18),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_max, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("empowerment (nats)")
            .label_style((FONT, 16))
            .draw()
            .map_err(err)?;
        for (name, points) in &self.series {
            if points.is_empty() {
                continue;
            }
            let c = colour(name);
            let mut band: Vec<(f64, f64)> = points.iter().map(|p| (p.0, p.3)).collect();
            band.extend(points.iter().rev().map(|p| (p.0, p.2)));
            chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.2)))).map_err(err)?;
            chart
                .draw_series(LineSeries::new(points.iter().map(|p| (p.0, p.1)), c.stroke_width(2)))
                .map_err(err)?
                .label(label(name))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        legend(&mut chart, 16)
    }
}

/// Average Mean Empowerment per crowd size and policy, with one standard deviation.
struct CrowdSize {
    /// Per policy: (humans, mean, sd).
    series: Vec<(String, Vec<Point3>)>,
    setting: &'static str,
}

type Point3 = (f64, f64, f64);

impl Figure for CrowdSize {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let ys: Vec<f64> =
            self.series.iter().flat_map(|s| s.1.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2])).collect();
        let (lo, hi) = bounds(&ys);
        let xs: Vec<f64> = self.series.iter().flat_map(|s| s.1.iter().map(|p| p.0)).collect();
        let (x_lo, x_hi) = bounds(&xs);
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "Average empowerment vs crowd size, {} robot (mean +- sd over episodes)",
                    self.setting
                ),
                (FONT, 18),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x_lo - 1.0..x_hi + 1.0, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("humans")
            .y_desc("Mean Empowerment (nats)")
            .label_style((FONT, 16))
            .draw()
            .map_err(err)?;
        let k = self.series.len().max(1) as f64;
        for (j, (name, points)) in self.series.iter().enumerate() {
            let c = colour(name);
            // Spread the policies a little so their error bars do not overlap.
            let dx = (j as f64 - (k - 1.0) / 2.0) * 0.15;
            chart
                .draw_series(LineSeries::new(points.iter().map(|p| (p.0 + dx, p.1)), c.stroke_width(2)))
                .map_err(err)?
                .label(label(name))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|p| ErrorBar::new_vertical(p.0 + dx, p.1 - p.2, p.1, p.1 + p.2, c.filled(), 8)),
                )
                .map_err(err)?;
            chart
                .draw_series(points.iter().map(|p| Circle::new((p.0 + dx, p.1), 4, c.filled())))
                .map_err(err)?;
        }
        legend(&mut chart, 16)
    }
}

/// The paper's Fig. 6: one episode's empowerment per human (and their mean) above the share of
/// humans in discomfort.
struct Example {
    policy: RobotPolicyKind,
    case: usize,
    setting: &'static str,
    /// (time, human, empowerment, discomfort 0/1)
    rows: Vec<(f64, usize, f64, f64)>,
}

impl Figure for Example {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let areas = root.split_evenly((2, 1));
        let humans = self.rows.iter().map(|r| r.1 + 1).max().unwrap_or(0);
        let times: Vec<f64> = {
            let mut t: Vec<f64> = self.rows.iter().map(|r| r.0).collect();
            t.dedup();
            t
        };
        let t_max = times.last().copied().unwrap_or(1.0).max(0.25);
        let values: Vec<f64> = self.rows.iter().map(|r| r.2).collect();
        let (lo, hi) = bounds(&values);
        let mut top = ChartBuilder::on(&areas[0])
            .caption(
                format!(
                    "{} episode {}, {} robot: empowerment",
                    label(self.policy.name()),
                    self.case,
                    self.setting
                ),
                (FONT, 20),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_max, lo..hi)
            .map_err(err)?;
        top.configure_mesh().y_desc("empowerment (nats)").label_style((FONT, 14)).draw().map_err(err)?;
        for i in 0..humans {
            let points = self.rows.iter().filter(|r| r.1 == i && r.2.is_finite()).map(|r| (r.0, r.2));
            top.draw_series(LineSeries::new(points, Palette99::pick(i).mix(0.6).stroke_width(1)))
                .map_err(err)?;
        }
        let mean: Vec<(f64, f64)> = times
            .iter()
            .map(|&t| {
                let v: Vec<f64> =
                    self.rows.iter().filter(|r| r.0 == t && r.2.is_finite()).map(|r| r.2).collect();
                (t, v.iter().sum::<f64>() / v.len().max(1) as f64)
            })
            .collect();
        top.draw_series(LineSeries::new(mean, BLACK.stroke_width(3)))
            .map_err(err)?
            .label("mean over humans")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
        top.configure_series_labels()
            .label_font((FONT, 14))
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(err)?;

        let mut bottom = ChartBuilder::on(&areas[1])
            .caption("discomfort (share of humans closer than discomfort_dist)", (FONT, 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_max, 0.0..1.05)
            .map_err(err)?;
        bottom
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("discomfort rate")
            .label_style((FONT, 14))
            .draw()
            .map_err(err)?;
        let share: Vec<(f64, f64)> = times
            .iter()
            .map(|&t| {
                let v: Vec<f64> = self.rows.iter().filter(|r| r.0 == t).map(|r| r.3).collect();
                (t, v.iter().sum::<f64>() / v.len().max(1) as f64)
            })
            .collect();
        bottom.draw_series(LineSeries::new(share, RGBColor(214, 39, 40).stroke_width(2))).map_err(err)?;
        Ok(())
    }
}

/// Dunn's Bonferroni-adjusted p-values as a heat map (darker: smaller p), each cell labelled.
struct Heatmap {
    groups: Vec<String>,
    p: Vec<Vec<f64>>,
    setting: &'static str,
}

impl Figure for Heatmap {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let k = self.groups.len();
        let names: Vec<String> = self.groups.iter().map(|g| label(g)).collect();
        let mut chart = ChartBuilder::on(root)
            .caption(format!("Dunn's test, Bonferroni-adjusted p-values, {} robot", self.setting), (FONT, 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5..k as f64 - 0.5, -0.5..k as f64 - 0.5)
            .map_err(err)?;
        let name_of = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                names.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let flipped = |y: &f64| name_of(&(k as f64 - 1.0 - y));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(k)
            .y_labels(k)
            .x_label_formatter(&name_of)
            .y_label_formatter(&flipped)
            .label_style((FONT, 16))
            .draw()
            .map_err(err)?;
        for (i, row) in self.p.iter().enumerate() {
            for (j, &p) in row.iter().enumerate() {
                // Shade by -log10 p, saturating at 1e-10; rows top to bottom in group order.
                let strength = (-p.max(1e-300).log10() / 10.0).clamp(0.0, 1.0);
                let shade = |full: u8| (255.0 - (255.0 - f64::from(full)) * strength) as u8;
                let fill = RGBColor(shade(8), shade(48), shade(107));
                let (x, y) = (j as f64, (k - 1 - i) as f64);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                        fill.filled(),
                    )))
                    .map_err(err)?;
                let text_colour = if strength > 0.5 { WHITE } else { BLACK };
                let text = if p >= 0.01 { format!("{p:.3}") } else { format!("{p:.1e}") };
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (x - 0.2, y + 0.05),
                        (FONT, 18).into_font().color(&text_colour),
                    )))
                    .map_err(err)?;
            }
        }
        Ok(())
    }
}

/// Curves with intervals, one panel per value: the trade-off sweep's (`experiment::tradeoff`).
pub struct Curves {
    pub title: String,
    pub x_desc: String,
    pub panels: Vec<Panel>,
}

/// A curve's point: x, the mean, and its interval's low and high ends.
pub type CurvePoint = (f64, f64, f64, f64);

/// One panel: its y axis and its lines, each named by its visibility setting.
pub struct Panel {
    pub y_desc: String,
    pub series: Vec<(String, Vec<CurvePoint>)>,
}

impl Figure for Curves {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let root = root.titled(&self.title, (FONT, 18)).map_err(err)?;
        let cols = self.panels.len().clamp(1, 3);
        let rows = self.panels.len().div_ceil(cols).max(1);
        for (k, (panel, area)) in self.panels.iter().zip(root.split_evenly((rows, cols))).enumerate() {
            let points = || panel.series.iter().flat_map(|s| s.1.iter());
            let xs: Vec<f64> = points().map(|p| p.0).collect();
            let ys: Vec<f64> = points().flat_map(|p| [p.2, p.3]).collect();
            let ((x0, x1), (y0, y1)) = (bounds(&xs), bounds(&ys));
            let pad = (x1 - x0).max(1e-9) * 0.05;
            let mut chart = ChartBuilder::on(&area)
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(55)
                .build_cartesian_2d(x0 - pad..x1 + pad, y0..y1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(&self.x_desc)
                .y_desc(&panel.y_desc)
                .label_style((FONT, 13))
                .draw()
                .map_err(err)?;
            for (name, line) in &panel.series {
                let [r, g, b] = crate::palette::setting_rgb8(name == setting_name(true));
                let c = RGBColor(r, g, b);
                chart
                    .draw_series(
                        line.iter().map(|&(x, _, lo, hi)| {
                            PathElement::new(vec![(x, lo), (x, hi)], c.stroke_width(1))
                        }),
                    )
                    .map_err(err)?;
                chart
                    .draw_series(LineSeries::new(line.iter().map(|p| (p.0, p.1)), c.stroke_width(2)))
                    .map_err(err)?
                    .label(name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
                chart
                    .draw_series(line.iter().map(|p| Circle::new((p.0, p.1), 3, c.filled())))
                    .map_err(err)?;
            }
            // One legend: the settings are the same lines in every panel.
            if k == 0 {
                legend(&mut chart, 12)?;
            }
        }
        Ok(())
    }
}

/// Writes `figures/{name}.svg` and `.png` of curves under `out`.
pub fn save_curves(out: &Path, name: &str, curves: &Curves) -> Result<(), ExperimentError> {
    save(out, name, curves)
}

/// Points (x, y) with their axes named: the validity report's estimator-against-reference plots.
/// Many points share a value on a discrete axis, so each is drawn small and translucent.
pub struct Scatter {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub points: Vec<(f64, f64)>,
}

impl Figure for Scatter {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (xs, ys): (Vec<f64>, Vec<f64>) = self.points.iter().copied().unzip();
        let ((x0, x1), (y0, y1)) = (bounds(&xs), bounds(&ys));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_desc)
            .y_desc(&self.y_desc)
            .label_style((FONT, 16))
            .draw()
            .map_err(err)?;
        let c = RGBColor(31, 119, 180).mix(0.25);
        chart
            .draw_series(self.points.iter().map(|&(x, y)| Circle::new((x, y), 2, c.filled())))
            .map_err(err)?;
        Ok(())
    }
}

/// Writes `figures/{name}.svg` and `.png` of a scatter under `out`.
pub fn save_scatter(out: &Path, name: &str, scatter: &Scatter) -> Result<(), ExperimentError> {
    save(out, name, scatter)
}

/// Fig. 3's series: per policy, (time, mean, CI low, CI high) at steps with 30 or more
/// human-states (late steps hold only a few slow episodes).
fn over_time_series(
    names: &[String],
    time_h: &[String],
    time_rows: &[Vec<String>],
    visible: bool,
) -> Result<Vec<Band>, ExperimentError> {
    let rows = of_setting(time_h, time_rows, visible)?;
    let (policy, time, n, mean, lo, hi) = (
        text_column(time_h, &rows, "policy")?,
        column(time_h, &rows, "time")?,
        column(time_h, &rows, "n")?,
        column(time_h, &rows, "mean")?,
        column(time_h, &rows, "ci95_low")?,
        column(time_h, &rows, "ci95_high")?,
    );
    // Late steps hold only a few slow episodes; show steps with at least 30 human-states.
    let point = |i: usize| (n[i] >= 30.0).then(|| (time[i], mean[i], lo[i], hi[i]));
    Ok(by_policy(names, &policy, point))
}

/// Fig. 5's series: per policy, (humans, mean, sd).
/// One series per policy in `names`: the points `point` makes of that policy's rows (a row it
/// gives none for is left out), in row order.
fn by_policy<P>(
    names: &[String],
    policy: &[String],
    point: impl Fn(usize) -> Option<P>,
) -> Vec<(String, Vec<P>)> {
    let points =
        |name: &String| (0..policy.len()).filter(|&i| &policy[i] == name).filter_map(&point).collect();
    names.iter().map(|name| (name.clone(), points(name))).collect()
}

fn crowd_series(
    names: &[String],
    crowd_h: &[String],
    crowd_rows: &[Vec<String>],
    visible: bool,
) -> Result<Vec<(String, Vec<Point3>)>, ExperimentError> {
    let rows = of_setting(crowd_h, crowd_rows, visible)?;
    let (policy, humans, mean, sd) = (
        text_column(crowd_h, &rows, "policy")?,
        column(crowd_h, &rows, "humans")?,
        column(crowd_h, &rows, "mean_empowerment")?,
        column(crowd_h, &rows, "sd")?,
    );
    Ok(by_policy(names, &policy, |i| Some((humans[i], mean[i], sd[i]))))
}

/// The forest plot's two panels: per policy pair, the median paired difference and its interval.
fn forest_panels(stats: &Statistics, setting: &str) -> Result<[Vec<PairInterval>; 2], ExperimentError> {
    let panel = |value: &str| -> Result<Vec<PairInterval>, ExperimentError> {
        let d = &stats.computed(setting, value)?.paired_differences;
        let at = |m: &[Vec<Option<f64>>], i: usize, j: usize| m[i][j].unwrap_or(f64::NAN);
        let k = d.groups.len();
        Ok((0..k)
            .flat_map(|i| (i + 1..k).map(move |j| (i, j)))
            .map(|(i, j)| {
                let pair = format!("{} - {}", label(&d.groups[i]), label(&d.groups[j]));
                (pair, at(&d.median, i, j), at(&d.ci_low, i, j), at(&d.ci_high, i, j))
            })
            .collect())
    };
    Ok([panel("mean_empowerment")?, panel("empowerment_cost")?])
}
