//! `report.md`: per visibility setting, every table of the experiment (the paper's numbers beside
//! ours), the paired tests with effect sizes and intervals, plain sentences on what they say, the
//! figures, and what produced them (command, config, model files).

use std::fmt::Write as _;
use std::path::Path;

use super::statistics::{Statistics, ValueResult, ValueStatistics};
use crate::stats::ShapiroResult;

use super::super::error::ExperimentError;
use super::RunInfo;
use super::config::setting_name;
use super::figures::{FIGURES, figure_name};
use super::paper::{PAPER_KRUSKAL, paper_shapiro, paper_success};
use super::stage_files::{column, of_setting, read_csv, text_column};
use super::statistics::{value_label, values};
use crate::config::RobotPolicyKind;

/// The significance level of the plain sentences.
const ALPHA: f64 = 0.05;

use crate::policy::registry::label_of_name as label;

/// A number with `decimals` decimals, or a dash where it does not exist (an empty cell).
fn fixed(x: f64, decimals: usize) -> String {
    if x.is_finite() { format!("{x:.decimals$}") } else { "-".into() }
}

/// [`fixed`] with its sign.
fn signed(x: f64, decimals: usize) -> String {
    if x.is_finite() { format!("{x:+.decimals$}") } else { "-".into() }
}

/// A p-value as tables show it.
fn p_text(p: f64) -> String {
    if !p.is_finite() {
        "-".into()
    } else if p >= 0.001 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

/// A k x k matrix of p-values (`p(row, column)`) as a markdown table.
fn matrix(r: &mut String, groups: &[String], p: impl Fn(usize, usize) -> f64) {
    let names: Vec<String> = groups.iter().map(|g| label(g)).collect();
    writeln!(r, "| | {} |\n|---|{}", names.join(" | "), "---|".repeat(groups.len())).ok();
    for (i, g) in names.iter().enumerate() {
        let cells: Vec<String> = (0..groups.len()).map(|j| p_text(p(i, j))).collect();
        writeln!(r, "| {g} | {} |", cells.join(" | ")).ok();
    }
    r.push('\n');
}

/// How strongly the seeds agree on the policies' order (Kendall's W), in words.
fn agreement(w: f64) -> &'static str {
    match w {
        w if w < 0.1 => "very weak",
        w if w < 0.3 => "weak",
        w if w < 0.5 => "moderate",
        _ => "strong",
    }
}

/// The size of a rank-biserial correlation or Cliff's delta, in words (|r| < 0.1 negligible,
/// < 0.3 small, < 0.5 medium, else large).
fn size(r: f64) -> &'static str {
    match r.abs() {
        a if a < 0.1 => "negligible",
        a if a < 0.3 => "small",
        a if a < 0.5 => "medium",
        _ => "large",
    }
}

/// "Does the paper's estimator measure empowerment?": per setting, Spearman's rho over this run's
/// episodes of Mean Empowerment (and its cost) with each exact reference's mean (and cost).
fn estimator_validity(config: &super::ExperimentConfig, out: &Path) -> Result<String, ExperimentError> {
    let (h, rows) = read_csv(&out.join("episodes.csv"))?;
    let mut r = String::from(
        "## Does the paper's estimator measure empowerment?\n\nThe exact references are computed by the simulator \
         from each state (reach: ln of the distinct end cells of 33 held actions; map_exact: ln of the distinct next \
         occupancy maps; `docs/EMPOWERMENT.md`). Spearman's rho over this run's episodes:\n\n\
         | setting | pair | episodes | rho |\n|---|---|---|---|\n",
    );
    let mut sentences = Vec::new();
    for &visible in &config.visible {
        let keep = of_setting(&h, &rows, visible)?;
        for m in crate::empowerment::Measure::reported_all()
            .filter(|m| m.is_exact() && config.measures.contains(m))
        {
            for (a, b) in [("mean_empowerment", m.episode_column()), ("empowerment_cost", m.cost_column())] {
                let (x, y) = (column(&h, &keep, a)?, column(&h, &keep, b)?);
                let (x, y): (Vec<f64>, Vec<f64>) = x
                    .iter()
                    .zip(&y)
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .map(|(a, b)| (*a, *b))
                    .unzip();
                let rho = crate::stats::spearman(&x, &y);
                let shown = rho.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
                writeln!(r, "| {} | {a} ~ {b} | {} | {shown} |", setting_name(visible), x.len()).ok();
                if a == "mean_empowerment" {
                    let says = match rho {
                        Some(v) if v >= 0.8 => "ranks episodes as it does: it tracks it",
                        Some(v) if v >= 0.5 => "agrees with it only moderately",
                        Some(v) if v >= 0.2 => "agrees with it weakly",
                        Some(v) if v > -0.2 => "hardly agrees with it",
                        Some(v) if v > -0.5 => "weakly ranks episodes against it",
                        Some(_) => "ranks episodes against it",
                        None => "cannot be compared with it (a constant side)",
                    };
                    sentences.push(format!(
                        "- {} robot: Mean Empowerment {says} ({}, rho = {shown}).",
                        setting_name(visible),
                        m.name()
                    ));
                }
            }
        }
    }
    r += "\n";
    r += &sentences.join("\n");
    r += "\n\n`empowernav empowerment validate` judges the estimators on sanity scenes and per step.\n\n";
    Ok(r)
}

pub fn report(info: &RunInfo, out: &Path) -> Result<String, ExperimentError> {
    let config = &info.config;
    let mut r = intro(info);
    let stats = Statistics::read(out)?;
    let success = read_csv(&out.join("success.csv"))?;
    let crowd = read_csv(&out.join("crowd_sizes.csv"))?;
    let mut summary_lines = Vec::new();
    for &visible in &config.visible {
        let setting = setting_name(visible);
        if visible {
            r += "## Visible robot (`visible = true`)\n\nHumans see the robot and avoid it (ORCA): a policy changes \
                  what they can do, not only what their occupancy maps show.\n\n";
        } else {
            r += "## Invisible robot (`visible = false`, the paper's setting)\n\nHumans never react to the robot; a \
                  policy reaches a human's empowerment only through its footprint in that human's occupancy map.\n\n";
        }
        let (names, costs) = success_table(&mut r, &success, visible)?;
        let dunn_differ = unpaired_tests(&mut r, stats.computed(setting, "mean_empowerment")?, visible);
        for value in values(config) {
            let what = value_label(value);
            let v = match stats.of(setting, value)? {
                ValueResult::Computed(v) => v,
                ValueResult::NotComputable { not_computable: why } => {
                    writeln!(r, "\n### Paired tests on {what}\n\nNot computable on this run's data: {why}.")
                        .ok();
                    summary_lines.push(format!("- {setting} robot, {what}: not computable ({why})."));
                    continue;
                }
            };
            let (differ, same) = paired_tables(&mut r, v, value);
            summary_lines.push(paired_in_words(&mut r, v, value, setting, dunn_differ, &differ, &same));
        }
        cost_in_words(&mut r, &names, &costs);
        summary_lines.extend(designed_with_empowerment(&mut r, config, &stats, &success, visible)?);
        crowd_sizes(&mut r, config, &crowd, visible)?;
        figures(&mut r, visible);
    }

    if config.exact() {
        r += &estimator_validity(config, out)?;
    }
    r += "## Summary across settings\n\n";
    r += &summary_lines.join("\n");
    r += "\n\nThe paper's claim is that Mean Empowerment tells robot policies apart. The lines above are what this \
          run's data say about it, per setting; the unpaired tests are the paper's, the paired ones use the seeds \
          it shares between policies.\n";
    inputs(&mut r, info, &stats);
    Ok(r)
}

/// The title, the command that made the report and what the experiment ran.
fn intro(info: &RunInfo) -> String {
    let config = &info.config;
    let mut r = String::from("# Human empowerment across robot policies: the paper's experiment\n\n");
    let config_arg =
        info.config_path.as_ref().map(|p| format!(" --config {}", p.display())).unwrap_or_default();
    writeln!(
        r,
        "Produced by:\n\n```\nempowernav experiment{config_arg} --out DIR\n```\n\n(or by `--shard I/N` runs \
     merged with `empowernav experiment merge`: the same files, byte for byte).\n"
    )
    .ok();
    let settings: Vec<&str> = config.visible.iter().map(|&v| setting_name(v)).collect();
    writeln!(
        r,
        "{} episodes per policy and setting ({} humans, seeds `{}`), settings: {}; crowd sizes {:?} with {} \
     episodes each. Every seed also runs once with **no robot** (absent, not only invisible): the \
     **empowerment cost** of an episode is that crowd's Mean Empowerment over the same steps minus the \
     episode's (nats; positive: the robot took options away from the humans). Every policy runs the \
     same seeds, so a seed is a block: the paired tests (Friedman, Wilcoxon) compare policies within \
     seeds. \"paper\" columns quote the paper (its Tables II-III and Section VI, invisible robot); its \
     numbers come from its own trained policies and estimator, so agreement is expected in shape, not \
     digits.\n",
        config.episodes,
        config.humans,
        config.seeds,
        settings.join(", "),
        config.crowd_sizes,
        config.crowd_size_episodes
    )
    .ok();

    r
}

type Csv = (Vec<String>, Vec<Vec<String>>);

/// Table II for one setting; returns the policies' names and their mean empowerment costs.
fn success_table(
    r: &mut String,
    (sh, success): &Csv,
    visible: bool,
) -> Result<(Vec<String>, Vec<f64>), ExperimentError> {
    let keep = of_setting(sh, success, visible)?;
    let names = text_column(sh, &keep, "policy")?;
    let cols = [
        "success_rate",
        "collision_rate",
        "timeout_rate",
        "nav_time",
        "mean_empowerment",
        "baseline_mean_empowerment",
        "empowerment_cost",
        "discomfort_rate",
    ];
    let v: Vec<Vec<f64>> = cols.iter().map(|c| column(sh, &keep, c)).collect::<Result<_, _>>()?;
    *r += "### Success, Mean Empowerment and its cost (Table II)\n\n";
    *r += "| policy | success | paper success | collision | timeout | nav time (s) | Mean Empowerment (nats) | \
          no-robot baseline (nats) | empowerment cost (nats) | discomfort rate |\n";
    *r += "|---|---|---|---|---|---|---|---|---|---|\n";
    for (i, name) in names.iter().enumerate() {
        let paper = RobotPolicyKind::parse(name)
            .filter(|_| !visible)
            .and_then(paper_success)
            .map_or_else(|| if visible { String::new() } else { "-¹".into() }, |p| format!("{p:.3}"));
        writeln!(
            r,
            "| {} | {} | {paper} | {} | {} | {} | {} | {} | {} | {} |",
            label(name),
            fixed(v[0][i], 3),
            fixed(v[1][i], 3),
            fixed(v[2][i], 3),
            fixed(v[3][i], 2),
            fixed(v[4][i], 4),
            fixed(v[5][i], 4),
            signed(v[6][i], 4),
            fixed(v[7][i], 4)
        )
        .ok();
    }

    if !visible && names.iter().any(|n| RobotPolicyKind::parse(n).and_then(paper_success).is_none()) {
        *r += "\n¹ Not in the paper, which ran ORCA, SAC, SARL and Linear.\n";
    }
    Ok((names, v[6].clone()))
}

/// The paper's unpaired tests on Mean Empowerment (Shapiro-Wilk, Kruskal-Wallis, Dunn) and
/// Cliff's delta; returns how many pairs Dunn's test separates.
fn unpaired_tests(r: &mut String, mean: &ValueStatistics, visible: bool) -> usize {
    let u = &mean.unpaired;
    let groups = &u.groups;
    *r += "\n### The paper's unpaired tests on Mean Empowerment\n\nShapiro-Wilk per policy (Table III):\n\n\
          | policy | W | p | paper W | paper p |\n|---|---|---|---|---|\n";
    for g in groups {
        let sw = u.shapiro.get(g).copied().unwrap_or(ShapiroResult { w: f64::NAN, p: f64::NAN });
        let (pw, pp) = RobotPolicyKind::parse(g)
            .filter(|_| !visible)
            .and_then(paper_shapiro)
            .map(|(w, p)| (format!("{w:.3}"), format!("{p:.1e}")))
            .unwrap_or_else(|| if visible { Default::default() } else { ("-¹".into(), "-¹".into()) });
        writeln!(r, "| {} | {:.4} | {:.3e} | {pw} | {pp} |", label(g), sw.w, sw.p).ok();
    }
    if !visible && groups.iter().any(|n| n.starts_with("onnx:")) {
        *r += "\n¹ Not in the paper, which ran the four built-in policies.\n";
    }
    let k = &u.kruskal;
    let paper_kw = if visible {
        String::new()
    } else {
        format!(" (paper: H = {}, p = {:.1e})", PAPER_KRUSKAL.0, PAPER_KRUSKAL.1)
    };
    writeln!(
        r,
        "\nKruskal-Wallis: H = {:.1}, df = {}, p = {:.3e}{paper_kw}.\n\nDunn's test, Bonferroni (Fig. 8):\n",
        k.h, k.df, k.p
    )
    .ok();
    let dunn = &u.dunn.bonferroni.p;
    matrix(r, groups, |i, j| dunn[i][j]);
    let n = groups.len();
    let dunn_differ =
        (0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))).filter(|&(i, j)| dunn[i][j] < ALPHA).count();
    *r += "Cliff's delta (row vs column: P(row > column) - P(row < column) over all pairs of episodes):\n\n";
    {
        let names: Vec<String> = groups.iter().map(|g| label(g)).collect();
        let d = &mean.cliffs_delta.values;
        writeln!(r, "| | {} |\n|---|{}", names.join(" | "), "---|".repeat(groups.len())).ok();
        for (i, g) in names.iter().enumerate() {
            let cells: Vec<String> = (0..groups.len())
                .map(|j| if i == j { "-".into() } else { format!("{:+.3}", d[i][j].unwrap_or(f64::NAN)) })
                .collect();
            writeln!(r, "| {g} | {} |", cells.join(" | ")).ok();
        }
    }
    dunn_differ
}

/// The paired tests on one value (Friedman, Nemenyi, Conover, Wilcoxon per pair); returns the
/// pairs that differ (in words) and those that do not.
fn paired_tables(r: &mut String, v: &ValueStatistics, value: &str) -> (Vec<String>, Vec<String>) {
    let what = value_label(value);
    let p = &v.paired;
    let d = &v.paired_differences;
    let groups = &p.groups;
    writeln!(r, "\n### Paired tests on {what} ({} seeds as blocks)\n", p.blocks).ok();
    if let Some(fr) = &p.friedman {
        writeln!(
            r,
            "Friedman: chi2 = {:.2}, df = {}, p = {}; Kendall's W = {:.4}.\n",
            fr.statistic,
            fr.df,
            p_text(fr.p),
            fr.kendall_w
        )
        .ok();
    }
    // A test the data cannot give is named with why; the others stand.
    for why in &p.not_computable {
        writeln!(r, "Not computable on this run's data: {why}.\n").ok();
    }
    for (title, test) in [("Nemenyi", &p.nemenyi), ("Conover (Holm)", &p.conover_holm)] {
        if let Some(m) = test {
            writeln!(r, "{title}:\n").ok();
            matrix(r, groups, |i, j| m.p[i][j]);
        }
    }
    writeln!(
        r,
        "Wilcoxon signed-rank per pair (two-sided, zero_method = {}, Holm over the pairs), the \
         matched-pairs rank-biserial correlation r (positive: the first policy higher on more seeds), \
         and the median paired difference with its bootstrap 95% interval:\n\n\
         | pair | median difference (nats) | 95% CI | W | p | p (Holm) | r |\n|---|---|---|---|---|---|---|",
        p.wilcoxon.zero_method.name()
    )
    .ok();
    let w = &p.wilcoxon;
    let at = |m: &[Vec<Option<f64>>], i: usize, j: usize| m[i][j].unwrap_or(f64::NAN);
    let n = groups.len();
    let mut differ = Vec::new();
    let mut same = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let (m, lo, hi) = (at(&d.median, i, j), at(&d.ci_low, i, j), at(&d.ci_high, i, j));
            let (stat, pv, ph, rb) =
                (at(&w.statistic, i, j), at(&w.p, i, j), at(&w.p_holm, i, j), at(&w.rank_biserial, i, j));
            let pair = format!("{} - {}", label(&groups[i]), label(&groups[j]));
            writeln!(
                r,
                "| {pair} | {m:+.4} | [{lo:+.4}, {hi:+.4}] | {stat:.1} | {} | {} | {rb:+.3} |",
                p_text(pv),
                p_text(ph)
            )
            .ok();
            if ph < ALPHA {
                // Name the pair in the direction of the test (its rank-biserial sign).
                let (a, b, m, lo, hi, rb) =
                    if rb > 0.0 { (i, j, m, lo, hi, rb) } else { (j, i, -m, -hi, -lo, -rb) };
                differ.push(format!(
                    "{} {} {} (median difference {m:+.4} nats, 95% CI [{lo:+.4}, {hi:+.4}]; r = {rb:+.2}, {})",
                    label(&groups[a]),
                    if value == "mean_empowerment" { "leaves the humans more empowerment than" } else { "costs the humans more than" },
                    label(&groups[b]),
                    size(rb)
                ));
            } else {
                same.push(format!(
                    "{} and {} (p Holm = {})",
                    label(&groups[i]),
                    label(&groups[j]),
                    p_text(ph)
                ));
            }
        }
    }
    (differ, same)
}

/// The paired tests in plain sentences, whatever they say; returns the summary's line.
fn paired_in_words(
    r: &mut String,
    v: &ValueStatistics,
    value: &str,
    setting: &str,
    dunn_differ: usize,
    differ: &[String],
    same: &[String],
) -> String {
    let what = value_label(value);
    let fr = v.paired.friedman;
    let (fp, fw) = fr.map_or((f64::NAN, f64::NAN), |fr| (fr.p, fr.kendall_w));
    *r += "\n**In words.** ";
    if fr.is_none() {
        *r += "Friedman's test is not computable here (above). ";
    } else {
        write!(
            r,
            "{} Kendall's W = {fw:.3}: {} agreement between seeds on the policies' order. ",
            if fp < ALPHA {
                format!("Friedman's test finds the policies differ in {what} (p = {}).", p_text(fp))
            } else {
                format!(
                    "Friedman's test finds no difference between the policies in {what} (p = {}).",
                    p_text(fp)
                )
            },
            agreement(fw)
        )
        .ok();
    }
    if !differ.is_empty() {
        write!(r, "Pairs that differ (Wilcoxon, Holm, p < {ALPHA}): {}. ", differ.join("; ")).ok();
    }
    if !same.is_empty() {
        write!(r, "No detectable difference: {}.", same.join("; ")).ok();
    }
    *r += "\n";
    let unpaired = if value == "mean_empowerment" {
        format!(" (the paper's unpaired Dunn test, Bonferroni: {dunn_differ})")
    } else {
        String::new()
    };
    let friedman = if fr.is_none() {
        "Friedman not computable".to_string()
    } else {
        format!("Friedman p = {}, Kendall's W = {fw:.3}", p_text(fp))
    };
    format!(
        "- {setting} robot, {what}: {friedman}; the paired Wilcoxon tests \
         (Holm) separate {} of {} policy pairs{unpaired}.",
        differ.len(),
        differ.len() + same.len()
    )
}

/// The robots designed with the metric, each beside the policy it was made from (issue 27).
const DESIGNED: &[(&str, &str)] = &[("sarl-e", "sarl")];

/// For each designed robot the config runs beside its base: whether it takes fewer options (each
/// measure's cost, paired over the seeds), and at what price in success and navigation time;
/// returns the summary's lines.
fn designed_with_empowerment(
    r: &mut String,
    config: &super::ExperimentConfig,
    stats: &Statistics,
    (sh, success): &Csv,
    visible: bool,
) -> Result<Vec<String>, ExperimentError> {
    let setting = setting_name(visible);
    let keep = of_setting(sh, success, visible)?;
    let names = text_column(sh, &keep, "policy")?;
    let (rates, times) = (column(sh, &keep, "success_rate")?, column(sh, &keep, "nav_time")?);
    let mut lines = Vec::new();
    for &(designed, base) in DESIGNED {
        let (Some(a), Some(b)) =
            (names.iter().position(|n| n == designed), names.iter().position(|n| n == base))
        else {
            continue;
        };
        let (la, lb) = (label(designed), label(base));
        writeln!(r, "\n### {la} against {lb}\n").ok();
        writeln!(
            r,
            "Success {} against {} ({:+.3}); navigation time {} s against {} s ({:+.2} s).\n",
            fixed(rates[a], 3),
            fixed(rates[b], 3),
            rates[a] - rates[b],
            fixed(times[a], 2),
            fixed(times[b], 2),
            times[a] - times[b]
        )
        .ok();
        let mut verdicts = Vec::new();
        for value in values(config).into_iter().filter(|v| v.ends_with("_cost")) {
            let ValueResult::Computed(v) = stats.of(setting, value)? else { continue };
            let g = &v.paired.groups;
            let (Some(i), Some(j)) = (g.iter().position(|n| n == designed), g.iter().position(|n| n == base))
            else {
                continue;
            };
            let at = |m: &[Vec<Option<f64>>]| m[i][j].unwrap_or(f64::NAN);
            let d = &v.paired_differences;
            let w = &v.paired.wilcoxon;
            let (m, lo, hi, ph, rb) =
                (at(&d.median), at(&d.ci_low), at(&d.ci_high), at(&w.p_holm), at(&w.rank_biserial));
            let verdict = if ph < ALPHA && rb < 0.0 {
                "takes fewer options than"
            } else if ph < ALPHA {
                "takes more options than"
            } else {
                "shows no detectable difference from"
            };
            writeln!(
                r,
                "- {}: {la} {verdict} {lb} (median paired difference {m:+.4} nats, 95% CI [{lo:+.4}, {hi:+.4}]; \
                 Wilcoxon p (Holm) = {}, rank-biserial r = {rb:+.3}, {}).",
                value_label(value),
                p_text(ph),
                size(rb)
            )
            .ok();
            verdicts.push(format!("by {}, it {verdict} {lb} (r = {rb:+.2})", value_label(value)));
        }
        lines.push(format!(
            "- {setting} robot, {la} against {lb}: {}; success {:+.3}, navigation time {:+.2} s.",
            verdicts.join("; "),
            rates[a] - rates[b],
            times[a] - times[b]
        ));
    }
    Ok(lines)
}

/// The mean empowerment cost per policy, in words.
fn cost_in_words(r: &mut String, names: &[String], cost: &[f64]) {
    let costs: Vec<String> =
        names.iter().enumerate().map(|(i, n)| format!("{} {:+.4}", label(n), cost[i])).collect();
    let positive = cost.iter().filter(|c| **c > 0.0).count();
    writeln!(
        r,
        "\nMean empowerment cost per policy (nats): {}. {} of {} policies take options away from the humans on \
         average (positive cost){}.",
        costs.join(", "),
        positive,
        names.len(),
        if positive < names.len() { "; a negative cost means the humans had more options with that robot than without any" } else { "" }
    )
    .ok();
}

/// Average empowerment (and cost) vs crowd size (Fig. 5).
fn crowd_sizes(
    r: &mut String,
    config: &super::ExperimentConfig,
    (ch, crowd): &Csv,
    visible: bool,
) -> Result<(), ExperimentError> {
    let keep = of_setting(ch, crowd, visible)?;
    let (policy, humans, mean, sd, cost, skipped) = (
        text_column(ch, &keep, "policy")?,
        column(ch, &keep, "humans")?,
        column(ch, &keep, "mean_empowerment")?,
        column(ch, &keep, "sd")?,
        column(ch, &keep, "empowerment_cost")?,
        column(ch, &keep, "skipped_seeds")?,
    );
    *r += "\n### Average empowerment (and cost) vs crowd size (Fig. 5)\n\n| policy |";
    for n in &config.crowd_sizes {
        write!(r, " {n} humans |").ok();
    }
    *r += "\n|---|";
    *r += &"---|".repeat(config.crowd_sizes.len());
    r.push('\n');
    for p in config.policy_kinds() {
        write!(r, "| {} |", label(p.name())).ok();
        for &n in &config.crowd_sizes {
            match (0..policy.len()).find(|&i| policy[i] == p.name() && humans[i] == n as f64) {
                Some(i) => write!(r, " {:.3} +- {:.3} (cost {:+.3}) |", mean[i], sd[i], cost[i]).ok(),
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
    Ok(())
}

/// The setting's figures, linked and shown.
fn figures(r: &mut String, visible: bool) {
    *r += "\n### Figures\n\n";
    for (stem, caption) in FIGURES.iter().zip([
        "Violin plots of Mean Empowerment per policy (Gaussian KDE, Scott's rule; quartiles marked) - the paper's Fig. 7",
        "Violin plots of the empowerment cost per policy (0 marked: no effect)",
        "Empowerment over time per policy, mean over episodes and humans with a 95% band - Fig. 3",
        "Average empowerment vs crowd size - Fig. 5",
        "Empowerment (top) and discomfort (bottom) over one episode - Fig. 6",
        "Dunn's test p-values (Bonferroni) as a heat map - Fig. 8",
        "Median paired difference per policy pair with its bootstrap 95% interval (forest plot)",
    ]) {
        let name = figure_name(stem, visible);
        writeln!(r, "- {caption}: [PNG](figures/{name}.png), [SVG](figures/{name}.svg)\n\n  ![{name}](figures/{name}.png)")
            .ok();
    }
    r.push('\n');
}

/// The bootstrap's settings, the config and the model files the run used, and the data files.
fn inputs(r: &mut String, info: &RunInfo, stats: &Statistics) {
    let config = &info.config;
    let b = &stats.bootstrap;
    writeln!(
        r,
        "\n## Inputs\n\nBootstrap: {} resamples of the seeds, seed {}, percentile {:.0}% intervals; every pair uses the \
         same resamples.\n\nExperiment config:\n\n```toml",
        b.resamples,
        b.seed,
        100.0 * b.level
    )
    .ok();
    *r += &toml::to_string(config).expect("config serializes");
    *r += "```\n\nModel files:\n\n";
    for m in &info.model_files {
        writeln!(r, "- `{}` ({})", m.path.display(), m.digest).ok();
    }
    *r += "\nData: `episodes.csv` (every episode of every policy and setting, with `visible`, \
          `baseline_mean_empowerment` and `empowerment_cost`), `success.csv`, `empowerment_time.csv`, \
          `crowd_sizes.csv`, `example_episode.csv`, `statistics.json` (every test above, keyed by setting and \
          value). The same tests from the command line, e.g.:\n\n```\n\
          empowernav stats episodes.csv --group policy --value mean_empowerment --where visible=false\n\
          empowernav stats episodes.csv --group policy --value empowerment_cost --block case --where visible=false\n```\n";
}
