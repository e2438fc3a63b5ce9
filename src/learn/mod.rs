//! Learned robot policies in burn: SARL's value network and its imitation and reinforcement
//! learning; SAC's actor and twin critics, pre-trained on ORCA demonstrations; their checkpoints.

pub mod checkpoint;
pub mod collect;
pub mod empowerment_term;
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

/// `n` scenes from `seeds`: case i is seed i with [`crowd_size`]`(sizes, i)` humans in scenario
/// `scenarios[i mod len]`, and a case whose scene does not place is passed over (so a crowd too
/// large for a narrow scenario skips that case instead of holding up every case after it; each
/// seed is used at most once).
pub fn scenes(env: &Config, seeds: SeedSpec, drawn: &Drawn, n: usize) -> Vec<Scene> {
    let mut out = Vec::with_capacity(n);
    let mut case = 0;
    while out.len() < n && (case as u64) < seeds.capacity() {
        let mut config = env.clone();
        config.scenario.humans = crowd_size(&drawn.sizes, case);
        if !drawn.scenarios.is_empty() {
            config.scenario.kind = drawn.scenarios[case % drawn.scenarios.len()];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::ScenarioKind;

    /// On the open floor every case places, so case i is scene i: the shipped open-floor models'
    /// draws (SAC's 9,200 scenes, crowds of 0 to 10) are the ones they were trained on.
    #[test]
    fn open_floor_cases_all_place_and_a_walled_crowd_too_large_skips_only_its_own_cases() {
        let env = Config::default();
        let open = Drawn { sizes: 0..=10, scenarios: &[] };
        let drawn = scenes(&env, SeedSpec::CrowdNavTrain, &open, 9200);
        for (i, scene) in drawn.iter().enumerate() {
            assert_eq!(scene.seed, SeedSpec::CrowdNavTrain.seed(i), "case {i} placed on its own seed");
            assert_eq!(scene.humans.len() as i64, crowd_size(&open.sizes, i));
        }
        // A hallway too narrow for 10 humans passes over those cases; the validation set still
        // fills, and holds every scenario.
        let kinds = ["circle", "hallway"].map(|n| ScenarioKind::parse(n).unwrap());
        let walled = Drawn { sizes: 0..=10, scenarios: &kinds };
        let drawn = scenes(&env, SeedSpec::CrowdNavVal, &walled, 550);
        assert_eq!(drawn.len(), 550);
        assert!(
            drawn.iter().any(|s| !s.obstacles.is_empty()) && drawn.iter().any(|s| s.obstacles.is_empty())
        );
    }
}
