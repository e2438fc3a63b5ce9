//! Learned robot policies in burn: SARL's value network and its imitation and reinforcement
//! learning; SAC's actor and twin critics, pre-trained on ORCA demonstrations; their checkpoints.

pub mod checkpoint;
pub mod collect;
pub mod sac_training;
pub mod sarl_training;

use crate::config::Config;
use crate::metrics::Outcome;
use crate::policy::RobotPolicy;
use crate::scenario::{Scene, SeedSpec, generate};
use crate::sim::Env;

/// The crowd size of training episode (or validation case) `i`: the sizes cycle, so each is
/// trained and validated on equally.
pub fn crowd_size(sizes: &std::ops::RangeInclusive<i64>, i: usize) -> i64 {
    let span = (sizes.end() - sizes.start() + 1).max(1) as usize;
    sizes.start() + (i % span) as i64
}

/// What training episodes (or validation cases) are drawn from: the crowd sizes cycled through,
/// and the scenarios (none: the environment's own; else scene i is of `scenarios[i mod len]`).
pub struct Drawn<'a> {
    pub sizes: std::ops::RangeInclusive<i64>,
    pub scenarios: &'a [crate::scenario::ScenarioKind],
}

/// `n` scenes from `seeds`, scene i with [`crowd_size`]`(sizes, i)` humans in its scenario, each
/// on the next seed of the set whose scene places (a seed is used at most once).
pub fn scenes(env: &Config, seeds: SeedSpec, drawn: &Drawn, n: usize) -> Vec<Scene> {
    let mut out = Vec::with_capacity(n);
    let mut case = 0;
    while out.len() < n && (case as u64) < seeds.capacity() {
        let mut config = env.clone();
        config.scenario.humans = crowd_size(&drawn.sizes, out.len());
        if !drawn.scenarios.is_empty() {
            config.scenario.kind = drawn.scenarios[out.len() % drawn.scenarios.len()];
        }
        if let Ok(scene) = generate(&config.scenario_spec(), seeds.seed(case)) {
            out.push(scene);
        }
        case += 1;
    }
    out
}

/// The success rate of `policy` under CrowdNav's rules on CrowdNav's validation seeds (the first
/// `cases` that place, drawn as training's), as training's periodic validation reports it.
pub fn success_rate(
    runner: &mut Env,
    env: &Config,
    cases: usize,
    drawn: &Drawn,
    policy: &mut dyn FnMut() -> Box<dyn RobotPolicy>,
) -> f64 {
    let scenes = scenes(env, SeedSpec::CrowdNavVal, drawn, cases.max(1));
    let successes = scenes
        .iter()
        .filter(|scene| runner.run(scene, policy(), env.robot.visible).summary.outcome == Outcome::Success)
        .count();
    successes as f64 / scenes.len().max(1) as f64
}
