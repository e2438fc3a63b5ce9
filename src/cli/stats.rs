//! `empowernav stats`: the paper's tests on any CSV column grouped by another (and, with
//! `--block`, the paired tests).

use std::path::{Path, PathBuf};

use super::{CliError, check_out_file, input};

/// `empowernav stats`'s flags.
#[derive(clap::Args)]
pub struct StatsArgs {
    /// A CSV with a header line.
    file: PathBuf,
    /// The column naming each row's group.
    #[arg(long)]
    group: String,
    /// The numeric column to compare.
    #[arg(long)]
    value: String,
    /// Also write the results as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// The column naming each row's block (e.g. `case`: every policy ran the same seeds):
    /// runs the paired tests instead (Friedman, Nemenyi, Conover with 3 or more groups;
    /// Wilcoxon signed-rank for every pair, and with 2 groups the median paired difference with
    /// a bootstrap 95% interval of 1000 resamples).
    #[arg(long)]
    block: Option<String>,
    /// How the Wilcoxon test treats zero differences (with --block).
    #[arg(long, default_value = "wilcox", value_parser = clap::builder::PossibleValuesParser::new(empowernav::stats::ZeroMethod::NAMES))]
    zero_method: String,
    /// Only the rows whose COLUMN holds VALUE (e.g. `visible=false`); repeat to require several.
    #[arg(long = "where", value_name = "COLUMN=VALUE", value_parser = parse_where)]
    filter: Vec<(String, String)>,
}

impl StatsArgs {
    pub fn run(&self) -> Result<(), CliError> {
        let Self { file, group, value, json, block, zero_method, filter } = self;
        let zero_method = empowernav::stats::ZeroMethod::parse(zero_method).ok_or_else(|| {
            input(format!(
                "--zero-method {zero_method}: allowed {}",
                empowernav::stats::ZeroMethod::NAMES.join(", ")
            ))
        })?;
        if let Some(path) = json {
            check_out_file("--json", path)?;
        }
        let text = read_csv(file)?;
        let bad = |e: &dyn std::fmt::Display| input(format!("{}: {e}", file.display()));
        match block {
            Some(block) => {
                paired_stats(&text, group, value, block, zero_method, filter, json.as_deref(), &bad)
            }
            None => stats(&text, group, value, filter, json.as_deref(), &bad),
        }
    }
}

/// `--where COLUMN=VALUE`.
fn parse_where(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((c, v)) if !c.trim().is_empty() => Ok((c.trim().to_string(), v.trim().to_string())),
        _ => Err(format!("{s}: expected COLUMN=VALUE (e.g. visible=false)")),
    }
}

/// How a CSV's problem is told: naming the file.
type Bad<'a> = &'a dyn Fn(&dyn std::fmt::Display) -> CliError;

fn stats(
    text: &str,
    group: &str,
    value: &str,
    filter: &[(String, String)],
    json: Option<&Path>,
    bad: Bad,
) -> Result<(), CliError> {
    use empowernav::stats::report::{GroupedData, StatsReport};
    let data = GroupedData::from_csv_where(text, group, value, filter).map_err(|e| bad(&e))?;
    let report = StatsReport::compute(&data);
    print!("{}", report.table());
    write_json(json, &report)
}

/// A CSV to read (a regular file, at most 1 GiB).
fn read_csv(file: &Path) -> Result<String, CliError> {
    empowernav::input::read_input_text(file, empowernav::input::MAX_CSV_BYTES, "CSV file").map_err(input)
}

/// Writes a report as JSON (atomically) when `--json` named a file.
fn write_json(json: Option<&Path>, report: &impl serde::Serialize) -> Result<(), CliError> {
    if let Some(path) = json {
        let text = serde_json::to_string_pretty(report).expect("the report serializes") + "\n";
        empowernav::store::write_atomic(path, text.as_bytes())
            .map_err(|e| anyhow::anyhow!("cannot write: {e}"))?;
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn paired_stats(
    text: &str,
    group: &str,
    value: &str,
    block: &str,
    zero_method: empowernav::stats::ZeroMethod,
    filter: &[(String, String)],
    json: Option<&Path>,
    bad: Bad,
) -> Result<(), CliError> {
    use empowernav::stats::report::{BlockedData, PairedReport};
    let data = BlockedData::from_csv_where(text, group, value, block, filter).map_err(|e| bad(&e))?;
    let report = PairedReport::compute(&data, zero_method);
    // Two groups (a policy against a baseline, seed by seed): the median paired difference with
    // its bootstrap interval too (1000 resamples: 10^6 rows in seconds, `bench --only stats`).
    // With more groups the intervals are the experiment's: every pair's resamples take minutes.
    if data.groups.len() != 2 {
        print!("{}", report.table());
        return write_json(json, &report);
    }
    let (resamples, seed, level) = (1000, 7, 0.95);
    let differences = empowernav::stats::report::PairedDifferences::compute(&data, resamples, seed, level);
    print!("{}{}", report.table(), differences.table());
    #[derive(serde::Serialize)]
    struct Paired<'a> {
        #[serde(flatten)]
        report: &'a PairedReport,
        paired_differences: &'a empowernav::stats::report::PairedDifferences,
        bootstrap: serde_json::Value,
    }
    let bootstrap = serde_json::json!({"resamples": resamples, "seed": seed, "level": level});
    write_json(json, &Paired { report: &report, paired_differences: &differences, bootstrap })
}
