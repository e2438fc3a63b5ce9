//! `report.md`: every table of the experiment with the paper's numbers beside ours, the figures,
//! and what produced them (command, config, model files).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::figures::FIGURES;
use super::paper::{PAPER_KRUSKAL, paper_shapiro, paper_success};
use super::stage_files::{ExperimentError, column, read_csv, text_column};
use super::study_config::ExperimentConfig;
use crate::config::RobotPolicyKind;

/// A short, stable digest of a file (FNV-1a 64), so the report names the exact weights.
fn digest(path: &Path) -> String {
    match std::fs::read(path) {
        Ok(bytes) => {
            let mut h: u64 = 0xcbf2_9ce4_8422_2325;
            for b in &bytes {
                h = (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
            }
            format!("{} bytes, fnv1a64 {h:016x}", bytes.len())
        }
        Err(e) => format!("unreadable: {e}"),
    }
}

pub fn report(
    config: &ExperimentConfig,
    config_path: Option<&Path>,
    model_files: &[PathBuf],
    out: &Path,
) -> Result<String, ExperimentError> {
    let mut r = String::from("# Human empowerment across robot policies: the paper's experiment\n\n");
    let config_arg = config_path.map(|p| format!(" --config {}", p.display())).unwrap_or_default();
    writeln!(r, "Produced by:\n\n```\nempowernav experiment{config_arg} --out {}\n```\n", out.display()).ok();
    writeln!(
        r,
        "{} episodes per policy ({} humans, seeds `{}`), crowd sizes {:?} with {} episodes each. \
         \"paper\" columns quote the paper (its Tables II-III and Section VI); the paper's numbers come \
         from its own trained policies and estimator, so agreement is expected in shape, not digits.\n",
        config.episodes, config.humans, config.seeds, config.crowd_sizes, config.crowd_size_episodes
    )
    .ok();

    // Success.
    let (h, rows) = read_csv(&out.join("success.csv"))?;
    let names = text_column(&h, &rows, "policy")?;
    let cols =
        ["success_rate", "collision_rate", "timeout_rate", "nav_time", "mean_empowerment", "discomfort_rate"];
    let values: Vec<Vec<f64>> = cols.iter().map(|c| column(&h, &rows, c)).collect::<Result<_, _>>()?;
    r += "## Success and Mean Empowerment (Table II)\n\n";
    r += "| policy | success | paper success | collision | timeout | nav time (s) | Mean Empowerment (nats) | discomfort rate |\n";
    r += "|---|---|---|---|---|---|---|---|\n";
    for (i, name) in names.iter().enumerate() {
        let paper =
            RobotPolicyKind::parse(name).map(|p| format!("{:.3}", paper_success(p))).unwrap_or_default();
        writeln!(
            r,
            "| {name} | {:.3} | {paper} | {:.3} | {:.3} | {:.2} | {:.4} | {:.4} |",
            values[0][i], values[1][i], values[2][i], values[3][i], values[4][i], values[5][i]
        )
        .ok();
    }

    // Statistics.
    let path = out.join("statistics.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| ExperimentError::Io(format!("{}: {e}", path.display())))?;
    let stats: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| ExperimentError::Io(format!("{}: {e}", path.display())))?;
    r += "\n## Shapiro-Wilk per policy (Table III)\n\n| policy | W | p | paper W | paper p |\n|---|---|---|---|---|\n";
    let groups: Vec<String> = stats["groups"]
        .as_array()
        .map(|a| a.iter().filter_map(|g| g.as_str().map(str::to_string)).collect())
        .unwrap_or_default();
    for g in &groups {
        let s = &stats["shapiro"][g];
        let (pw, pp) = RobotPolicyKind::parse(g)
            .map(paper_shapiro)
            .map(|(w, p)| (format!("{w:.3}"), format!("{p:.1e}")))
            .unwrap_or_default();
        writeln!(
            r,
            "| {g} | {:.4} | {:.3e} | {pw} | {pp} |",
            s["w"].as_f64().unwrap_or(f64::NAN),
            s["p"].as_f64().unwrap_or(f64::NAN)
        )
        .ok();
    }
    let k = &stats["kruskal"];
    writeln!(
        r,
        "\n## Kruskal-Wallis across policies\n\nH = {:.1}, df = {}, p = {:.3e} (paper: H = {}, p = {:.1e})\n",
        k["h"].as_f64().unwrap_or(f64::NAN),
        k["df"],
        k["p"].as_f64().unwrap_or(f64::NAN),
        PAPER_KRUSKAL.0,
        PAPER_KRUSKAL.1
    )
    .ok();
    r += "## Dunn's post-hoc test, Bonferroni (Fig. 8)\n\n| | ";
    r += &groups.join(" | ");
    r += " |\n|---|";
    r += &"---|".repeat(groups.len());
    r.push('\n');
    if let Some(matrix) = stats["dunn"]["bonferroni"]["p"].as_array() {
        for (g, row) in groups.iter().zip(matrix) {
            let cells: Vec<String> = row
                .as_array()
                .into_iter()
                .flatten()
                .map(|p| format!("{:.3e}", p.as_f64().unwrap_or(f64::NAN)))
                .collect();
            writeln!(r, "| {g} | {} |", cells.join(" | ")).ok();
        }
    }
    r += "\nThe paper finds SAC and Linear different from every other policy (p < 0.05). Holm and unadjusted \
          matrices: `dunn_holm.csv`, `dunn_none.csv`.\n";

    // Crowd sizes.
    let (h, rows) = read_csv(&out.join("crowd_sizes.csv"))?;
    let (policy, humans, mean, sd, skipped) = (
        text_column(&h, &rows, "policy")?,
        column(&h, &rows, "humans")?,
        column(&h, &rows, "mean_empowerment")?,
        column(&h, &rows, "sd")?,
        column(&h, &rows, "skipped_seeds")?,
    );
    r += "\n## Average empowerment vs crowd size (Fig. 5)\n\n| policy |";
    for n in &config.crowd_sizes {
        write!(r, " {n} humans |").ok();
    }
    r += "\n|---|";
    r += &"---|".repeat(config.crowd_sizes.len());
    r.push('\n');
    for p in &config.policies {
        write!(r, "| {} |", p.name()).ok();
        for &n in &config.crowd_sizes {
            match (0..policy.len()).find(|&i| policy[i] == p.name() && humans[i] == n as f64) {
                Some(i) => write!(r, " {:.3} +- {:.3} |", mean[i], sd[i]).ok(),
                None => write!(r, " |").ok(),
            };
        }
        r.push('\n');
    }
    let skips: Vec<String> = config
        .crowd_sizes
        .iter()
        .filter_map(|&n| {
            (0..humans.len())
                .find(|&i| humans[i] == n as f64)
                .filter(|&i| skipped[i] > 0.0)
                .map(|i| format!("{n} humans: {}", skipped[i]))
        })
        .collect();
    if !skips.is_empty() {
        writeln!(
            r,
            "\nSeeds skipped because their crowd cannot be placed on the circle (the next seeds used instead): {}.",
            skips.join(", ")
        )
        .ok();
    }
    r += "\nThe paper: empowerment falls steadily as the crowd grows, for every policy.\n";

    // Figures.
    r += "\n## Figures\n\n";
    for (f, caption) in FIGURES.iter().zip([
        "Violin plots of Mean Empowerment per policy (Gaussian KDE, Scott's rule; quartiles marked) - the paper's Fig. 7",
        "Empowerment over time per policy, mean over episodes and humans with a 95% band - Fig. 3",
        "Average empowerment vs crowd size - Fig. 5",
        "Empowerment (top) and discomfort (bottom) over one episode - Fig. 6",
        "Dunn's test p-values (Bonferroni) as a heat map - Fig. 8",
    ]) {
        writeln!(r, "- {caption}: [PNG](figures/{f}.png), [SVG](figures/{f}.svg)\n\n  ![{f}](figures/{f}.png)").ok();
    }

    // Inputs.
    r += "\n## Inputs\n\nExperiment config:\n\n```toml\n";
    r += &toml::to_string(config).expect("config serializes");
    r += "```\n\nModel files:\n\n";
    for f in model_files {
        writeln!(r, "- `{}` ({})", f.display(), digest(f)).ok();
    }
    r += "\nData: `episodes.csv` (every episode of every policy), `success.csv`, `empowerment_time.csv`, \
          `crowd_sizes.csv`, `example_episode.csv`, `statistics.json`, `dunn_*.csv`. Rerun \
          `empowernav stats episodes.csv --group policy --value mean_empowerment` for the same tests.\n";
    Ok(r)
}
