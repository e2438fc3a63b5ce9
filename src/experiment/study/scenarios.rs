//! The experiment over scenarios (`scenarios = [...]` in its config, as
//! `assets/configs/scenarios.toml`): the whole study once per scenario, each into
//! `OUT/<scenario>/` with its own tables, paired tests, figures and report, and `OUT/report.md`
//! across them (a table per scenario and each value's Friedman test). `--shard I/N` writes each
//! scenario's slice beside the others in the slice folder, and `experiment merge` merges them
//! scenario by scenario. Each scenario's folder is exactly the single-scenario run of that
//! scenario (its config has `scenario = "..."`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::config::{ExperimentConfig, setting_name};
use super::plan::Shard;
use super::stage_files::read_csv;
use super::statistics::{Statistics, ValueResult, value_label, values};
use super::{StageTiming, run_experiment};
use crate::experiment::error::ExperimentError;
use crate::experiment::progress::ExperimentProgress;
use crate::scenario::ScenarioKind;

/// The list of scenarios a run over scenarios wrote (in its folder and in each slice folder).
pub const SCENARIOS_FILE: &str = "scenarios.json";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct ScenariosFile {
    scenarios: Vec<String>,
}

/// Each scenario's own experiment config: the same, with that one scenario.
pub fn per_scenario(config: &ExperimentConfig) -> Vec<(ScenarioKind, ExperimentConfig)> {
    config
        .scenarios
        .iter()
        .map(|&kind| {
            (kind, ExperimentConfig { scenarios: Vec::new(), scenario: Some(kind), ..config.clone() })
        })
        .collect()
}

/// Runs the experiment once per scenario into `out/<scenario>/` (or their slices, with `shard`),
/// then, unsharded, writes `out/report.md` across them. Every scenario's inputs are checked
/// before the first one runs.
pub fn run_scenarios(
    config: &ExperimentConfig,
    config_path: Option<&Path>,
    out: &Path,
    resume: bool,
    shard: Option<Shard>,
    progress: &dyn ExperimentProgress,
) -> Result<Vec<StageTiming>, ExperimentError> {
    let runs = per_scenario(config);
    for (_, sub) in &runs {
        super::load_inputs(sub, config_path)?;
    }
    check_top(out)?;
    let _lock = crate::store::lock_folder(out)?;
    let names: Vec<String> = runs.iter().map(|(k, _)| k.short_name().to_string()).collect();
    write_list(out, &names)?;
    let mut timings = Vec::new();
    for ((kind, sub), name) in runs.iter().zip(&names) {
        eprintln!("scenario {}: {}", kind.short_name(), kind.name());
        timings.extend(run_experiment(sub, config_path, &out.join(name), resume, shard, progress)?);
    }
    if shard.is_none() {
        write_report(config, &names, out)?;
    }
    Ok(timings)
}

/// Whether `dir` is a run (or slice) over scenarios.
pub fn is_over_scenarios(dir: &Path) -> bool {
    dir.join(SCENARIOS_FILE).is_file()
}

/// `experiment merge` of slices over scenarios: every slice lists the same scenarios; each is
/// merged from its folder in every slice into `out/<scenario>/`, then the report across them.
pub fn merge_scenarios(
    dirs: &[PathBuf],
    out: &Path,
    progress: &dyn ExperimentProgress,
) -> Result<Vec<StageTiming>, ExperimentError> {
    let lists: Vec<Vec<String>> = dirs.iter().map(|d| read_list(d)).collect::<Result<_, _>>()?;
    let names = lists[0].clone();
    if let Some((d, _)) = dirs.iter().zip(&lists).find(|(_, l)| **l != names) {
        return Err(ExperimentError::Input(format!(
            "merge: {} holds other scenarios than {} (slices of two runs?)",
            d.display(),
            dirs[0].display()
        )));
    }
    check_top(out)?;
    let _lock = crate::store::lock_folder(out)?;
    write_list(out, &names)?;
    let mut timings = Vec::new();
    for name in &names {
        let slices: Vec<PathBuf> = dirs.iter().map(|d| d.join(name)).collect();
        timings.extend(super::shards::merge_slices(&slices, &out.join(name), progress)?);
    }
    let config = super::read_info(&out.join(&names[0]))?.config;
    let config = ExperimentConfig {
        scenarios: names.iter().filter_map(|n| ScenarioKind::parse(n)).collect(),
        scenario: None,
        ..config
    };
    write_report(&config, &names, out)?;
    Ok(timings)
}

/// A run over scenarios writes into a folder of its own kind: refused where `out` holds a single
/// run's results (or an eval's), whose files would sit among the scenarios' folders.
fn check_top(out: &Path) -> Result<(), ExperimentError> {
    crate::store::check_folder_kind(out, "scenarios").map_err(Into::into)
}

fn write_list(out: &Path, names: &[String]) -> Result<(), ExperimentError> {
    let text = serde_json::to_string_pretty(&ScenariosFile { scenarios: names.to_vec() })
        .expect("serializes")
        + "\n";
    crate::store::write_atomic(&out.join(SCENARIOS_FILE), text.as_bytes()).map_err(Into::into)
}

fn read_list(dir: &Path) -> Result<Vec<String>, ExperimentError> {
    let path = dir.join(SCENARIOS_FILE);
    let text = crate::input::read_input_text(&path, 1 << 16, "scenario list")
        .map_err(|e| ExperimentError::Input(format!("merge: {e}")))?;
    let list: ScenariosFile = serde_json::from_str(&text)
        .map_err(|e| ExperimentError::Input(format!("merge: {}: {e}", path.display())))?;
    if list.scenarios.is_empty() || list.scenarios.iter().any(|n| ScenarioKind::parse(n).is_none()) {
        return Err(ExperimentError::Input(format!(
            "merge: {} lists {:?}: allowed a list of scenarios ({})",
            path.display(),
            list.scenarios,
            ScenarioKind::allowed()
        )));
    }
    Ok(list.scenarios)
}

/// `out/report.md`: per scenario, each policy's outcomes and costs per setting and each value's
/// Friedman test across the policies; the scenario's own report has the rest.
fn write_report(config: &ExperimentConfig, names: &[String], out: &Path) -> Result<(), ExperimentError> {
    let mut r = String::from("# Human empowerment across robot policies, scenario by scenario\n\n");
    writeln!(
        r,
        "Each scenario ran the whole experiment ({} episodes per policy and setting, {} humans, seeds `{}`, \
         with the no-robot baseline on every seed); its folder holds its tables, paired tests, figures and \
         report. Empowerment cost: the no-robot crowd's Mean Empowerment minus the episode's (nats; \
         positive: the robot took options away).\n",
        config.episodes, config.humans, config.seeds
    )
    .ok();
    for name in names {
        let dir = out.join(name);
        let kind = ScenarioKind::parse(name).map_or(name.as_str(), |k| k.name());
        writeln!(r, "## {kind} ([report]({name}/report.md))\n").ok();
        scenario_table(&mut r, &dir)?;
        let stats = Statistics::read(&dir)?;
        for &visible in &config.visible {
            let setting = setting_name(visible);
            for value in values(config) {
                let line = match stats.of(setting, value)? {
                    ValueResult::Computed(v) => match &v.paired.friedman {
                        Some(f) => format!(
                            "Friedman across policies, p = {:.3} (chi2 = {:.2}, df {})",
                            f.p, f.statistic, f.df
                        ),
                        None => format!("not computable: {}", v.paired.not_computable.join("; ")),
                    },
                    ValueResult::NotComputable { not_computable } => {
                        format!("not computable: {not_computable}")
                    }
                };
                writeln!(r, "- {setting} robot, {}: {line}", value_label(value)).ok();
            }
        }
        r.push('\n');
    }
    crate::store::write_atomic(&out.join("report.md"), r.as_bytes()).map_err(Into::into)
}

/// One scenario's outcomes and empowerment cost per policy and setting (its `success.csv`).
fn scenario_table(r: &mut String, dir: &Path) -> Result<(), ExperimentError> {
    let (header, rows) = read_csv(&dir.join("success.csv"))?;
    let at = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            ExperimentError::Stage(format!("{}: no column {name}", dir.join("success.csv").display()))
        })
    };
    let columns = [
        "policy",
        "visible",
        "success_rate",
        "collision_rate",
        "timeout_rate",
        "nav_time",
        "empowerment_cost",
    ];
    let index: Vec<usize> = columns.iter().map(|c| at(c)).collect::<Result<_, _>>()?;
    *r += "| policy | visible | success | collision | timeout | nav. time (s) | empowerment cost |\n|---|---|---|---|---|---|---|\n";
    for row in &rows {
        let cell = |i: usize| row.get(index[i]).map_or("", String::as_str);
        let number = |i: usize| cell(i).parse::<f64>().map_or(cell(i).to_string(), |v| format!("{v:.3}"));
        writeln!(
            r,
            "| {} | {} | {} | {} | {} | {} | {} |",
            cell(0),
            cell(1),
            number(2),
            number(3),
            number(4),
            number(5),
            number(6)
        )
        .ok();
    }
    r.push('\n');
    Ok(())
}
