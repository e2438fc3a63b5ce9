//! The tables derived from the episode records (sorted by [`Records::sort`]): the same records
//! give the same bytes, whether one run made them or `experiment merge` gathered them from shards.

use std::fmt::Write as _;

use super::super::cells::opt;
use super::super::eval::{EPISODE_COLUMNS, episode_row, summarize};
use super::config::ExperimentConfig;
use super::episodes::{CrowdRecord, MainRecord, Records};
use super::paper::paper_success;
use super::plan::SeedPlan;
use crate::config::Config;
use crate::metrics::EpisodeSummary;

/// Episodes per setting and policy in `worst_episodes.csv`.
pub const WORST_EPISODES: usize = 10;

/// The files of the `episodes` stage, name and text.
pub fn main_tables(
    config: &ExperimentConfig,
    base: &Config,
    records: &Records,
) -> Vec<(&'static str, String)> {
    let dt = base.env.time_step;
    let mut episodes = format!("policy,{EPISODE_COLUMNS}\n");
    for r in &records.main {
        episodes += r.policy.name();
        episodes.push(',');
        episodes += &episode_row(r.case, r.seed, &r.summary, r.visible, &r.baseline);
    }
    let mut success = String::from(
        "policy,visible,episodes,success_rate,collision_rate,timeout_rate,nav_time,total_reward,\
         danger_frequency,discomfort_rate,mean_empowerment,baseline_mean_empowerment,empowerment_cost,\
         paper_success_rate\n",
    );
    let mut time = String::from("policy,visible,step,time,n,mean,sd,ci95_low,ci95_high\n");
    for &visible in &config.visible {
        for policy in config.policy_kinds() {
            let group: Vec<&MainRecord> =
                records.main.iter().filter(|r| r.visible == visible && r.policy == policy).collect();
            let summaries: Vec<EpisodeSummary> = group.iter().map(|r| r.summary.clone()).collect();
            let s = summarize(base, &summaries);
            let baselines: Vec<f64> = group.iter().filter_map(|r| r.baseline.empowerment).collect();
            let costs: Vec<f64> =
                group.iter().filter_map(|r| cost(&r.summary, r.baseline.empowerment)).collect();
            writeln!(
                success,
                "{},{visible},{},{},{},{},{},{},{},{},{},{},{},{}",
                policy.name(),
                s.episodes,
                s.success_rate,
                s.collision_rate,
                s.timeout_rate,
                s.nav_time,
                s.total_reward,
                s.danger_frequency,
                s.discomfort_rate,
                opt(s.mean_empowerment),
                opt(mean(&baselines)),
                opt(mean(&costs)),
                opt(paper_success(policy))
            )
            .expect("String");
            for (k, values) in time_series(&group, dt).iter().enumerate() {
                let (mean, sd) = mean_sd(values);
                let half = 1.96 * sd / (values.len() as f64).sqrt();
                writeln!(
                    time,
                    "{},{visible},{k},{},{},{mean},{sd},{},{}",
                    policy.name(),
                    k as f64 * dt,
                    values.len(),
                    mean - half,
                    mean + half
                )
                .expect("String");
            }
        }
    }
    let mut example = String::new();
    for e in &records.examples {
        let mut lines = e.steps_csv.lines();
        if example.is_empty() {
            writeln!(example, "visible,{}", lines.next().unwrap_or_default()).expect("String");
        } else {
            lines.next();
        }
        for line in lines {
            writeln!(example, "{},{line}", e.visible).expect("String");
        }
    }
    // Per setting and policy, the episodes whose humans lost most to the robot (the browser build
    // ships this small table to replay from).
    let mut worst = format!("policy,{EPISODE_COLUMNS}\n");
    for &visible in &config.visible {
        for policy in config.policy_kinds() {
            let mut group: Vec<&MainRecord> =
                records.main.iter().filter(|r| r.visible == visible && r.policy == policy).collect();
            let key = |r: &MainRecord| cost(&r.summary, r.baseline.empowerment).unwrap_or(f64::NEG_INFINITY);
            group.sort_by(|a, b| key(b).total_cmp(&key(a)).then(a.case.cmp(&b.case)));
            for r in group.into_iter().take(WORST_EPISODES) {
                worst += r.policy.name();
                worst.push(',');
                worst += &episode_row(r.case, r.seed, &r.summary, r.visible, &r.baseline);
            }
        }
    }
    vec![
        ("episodes.csv", episodes),
        ("worst_episodes.csv", worst),
        ("success.csv", success),
        ("empowerment_time.csv", time),
        ("example_episode.csv", example),
    ]
}

/// `crowd_sizes.csv`: per setting, policy and crowd size, Mean Empowerment, the empowerment cost
/// and the success rate over that size's seeds.
pub fn crowd_table(
    config: &ExperimentConfig,
    base: &Config,
    plan: &SeedPlan,
    records: &[CrowdRecord],
) -> String {
    let mut csv = String::from(
        "policy,visible,humans,episodes,skipped_seeds,mean_empowerment,sd,empowerment_cost,cost_sd,success_rate\n",
    );
    for &visible in &config.visible {
        for policy in config.policy_kinds() {
            for size in &plan.crowd {
                let group: Vec<&CrowdRecord> = records
                    .iter()
                    .filter(|r| r.visible == visible && r.policy == policy && r.humans == size.humans)
                    .collect();
                let values: Vec<f64> = group.iter().filter_map(|r| r.summary.mean_empowerment).collect();
                let costs: Vec<f64> =
                    group.iter().filter_map(|r| cost(&r.summary, r.baseline.empowerment)).collect();
                let summaries: Vec<EpisodeSummary> = group.iter().map(|r| r.summary.clone()).collect();
                let (m, sd) = mean_sd(&values);
                let (c, c_sd) = mean_sd(&costs);
                writeln!(
                    csv,
                    "{},{visible},{},{},{},{m},{sd},{c},{c_sd},{}",
                    policy.name(),
                    size.humans,
                    group.len(),
                    size.skipped,
                    summarize(base, &summaries).success_rate
                )
                .expect("String");
            }
        }
    }
    csv
}

/// The empowerment cost of one episode (nats; positive: the robot took options away).
fn cost(s: &EpisodeSummary, baseline: Option<f64>) -> Option<f64> {
    baseline.zip(s.mean_empowerment).map(|(b, m)| b - m)
}

fn mean(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

/// Mean and sample standard deviation (NaN for no values; sd 0 for one).
fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 { x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var.sqrt())
}

/// Per time step, the empowerment of every human still on its way, over all `episodes`.
fn time_series(episodes: &[&MainRecord], time_step: f64) -> Vec<Vec<f64>> {
    let mut per_step: Vec<Vec<f64>> = Vec::new();
    for e in episodes {
        let humans = e.humans;
        if humans == 0 {
            continue;
        }
        let steps = e.empowerment.len() / humans;
        for i in 0..humans {
            // The same rule as Mean Empowerment: scored until the human reaches its goal.
            let until = crate::metrics::scored_steps(e.human_times[i], time_step, steps);
            for k in 0..until {
                if per_step.len() <= k {
                    per_step.resize(k + 1, Vec::new());
                }
                per_step[k].push(f64::from(e.empowerment[k * humans + i]));
            }
        }
    }
    per_step
}
