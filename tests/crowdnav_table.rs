//! Acceptance: CrowdNav's results on its 500 test cases (the table in
//! tests/data/crowdnav/README.md), reproduced for the ORCA and Linear robots.

mod common;

use empowernav::config::{Config, RobotPolicyKind};
use empowernav::experiment::{EvalOptions, run_eval};
use empowernav::metrics::Outcome;
use empowernav::scenario::ScenarioKind;
use empowernav::scenario::SeedSpec;

/// One row of the README's results table.
struct Row {
    policy: RobotPolicyKind,
    visible: bool,
    kind: ScenarioKind,
    success: f64,
    collision: f64,
    timeout: f64,
    nav_time: f64,
    total_reward: f64,
    danger: f64,
}

fn rows() -> Vec<Row> {
    let readme = std::fs::read_to_string(common::reference_dir().join("crowdnav/README.md")).unwrap();
    readme
        .lines()
        .filter_map(|line| {
            let cells: Vec<&str> = line.trim().trim_matches('|').split('|').map(str::trim).collect();
            if cells.len() < 9 {
                return None;
            }
            let (name, kind) = match cells[0].split_once(',') {
                Some((name, rest)) if rest.contains("square") => (name.trim(), ScenarioKind::SquareCrossing),
                Some(_) => return None,
                None => (cells[0], ScenarioKind::CircleCrossing),
            };
            let policy = match name {
                "ORCA" => RobotPolicyKind::Orca,
                "Linear" => RobotPolicyKind::Linear,
                _ => return None, // learned policies are checked elsewhere
            };
            let num = |i: usize| cells[i].parse::<f64>().ok();
            Some(Row {
                policy,
                visible: cells[1] == "yes",
                kind,
                success: num(2)?,
                collision: num(3)?,
                timeout: num(4)?,
                nav_time: num(5)?,
                total_reward: num(6)?,
                danger: num(7)?,
            })
        })
        .collect()
}

#[test]
fn crowdnav_results_on_500_test_cases_are_reproduced() {
    let rows = rows();
    assert!(rows.len() >= 6, "expected the ORCA and Linear rows of the table");
    for row in rows {
        let mut config = Config::default();
        config.robot.policy = row.policy;
        config.robot.visible = row.visible;
        config.scenario.kind = row.kind;
        let options = EvalOptions {
            estimator: None,
            measures: empowernav::empowerment::Measures::NONE,
            models: Default::default(),
            config,
            episodes: 500,
            seeds: SeedSpec::CrowdNavTest,
            threads: 2,
            baseline: false,
            model_files: Vec::new(),
            scene: None,
        };
        let out = run_eval(&options, &|| {}).unwrap();
        let s = &out.summary;
        let label = format!("{} visible={} {}", row.policy.name(), row.visible, row.kind.name());
        let count = |o: Outcome| out.episodes.iter().filter(|e| e.summary.outcome == o).count();
        // CrowdNav's per-outcome counts follow from its rates (500 episodes).
        let theirs = |rate: f64| (rate * 500.0).round() as usize;
        let same = count(Outcome::Success).min(theirs(row.success))
            + count(Outcome::Collision).min(theirs(row.collision))
            + count(Outcome::Timeout).min(theirs(row.timeout));
        eprintln!(
            "{label:<40} success {:.3} ({}) collision {:.3} timeout {:.3} nav {:.2} ({:.2}) reward {:.4} ({:.4}) danger {:.2} ({:.2}); outcome counts agree on at least {same}/500",
            s.success_rate,
            row.success,
            s.collision_rate,
            s.timeout_rate,
            s.nav_time,
            row.nav_time,
            s.total_reward,
            row.total_reward,
            s.danger_frequency,
            row.danger
        );
        assert!((s.success_rate - row.success).abs() <= 0.01, "{label}: success");
        assert!((s.collision_rate - row.collision).abs() <= 0.01, "{label}: collision");
        assert!((s.timeout_rate - row.timeout).abs() <= 0.01, "{label}: timeout");
        assert!((s.nav_time - row.nav_time).abs() <= 0.1, "{label}: nav time");
        assert!((s.total_reward - row.total_reward).abs() <= 0.01, "{label}: total reward");
        assert!((s.danger_frequency - row.danger).abs() <= 0.01, "{label}: danger frequency");
    }
}
