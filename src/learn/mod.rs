//! Learned robot policies in burn: SARL's value network and its imitation and reinforcement
//! learning; SAC's actor and twin critics, pre-trained on ORCA demonstrations; their checkpoints.

pub mod checkpoint;
pub mod collect;
pub mod sac_training;
pub mod sarl_training;

use crate::config::Config;
use crate::metrics::Outcome;
use crate::policy::RobotPolicy;
use crate::scenario::{SeedSpec, generate};
use crate::sim::Env;

/// The success rate of `policy` under CrowdNav's rules on CrowdNav's validation seeds (the first
/// `cases` placeable ones), as training's periodic validation reports it.
pub fn success_rate(
    runner: &mut Env,
    env: &Config,
    cases: usize,
    policy: &mut dyn FnMut() -> Box<dyn RobotPolicy>,
) -> f64 {
    let spec = env.scenario_spec();
    let cases = cases.max(1);
    let mut successes = 0;
    for seed in SeedSpec::CrowdNavVal.placeable(&spec, cases) {
        let scene = generate(&spec, seed).expect("placeable seeds");
        if runner.run(&scene, policy(), env.robot.visible).summary.outcome == Outcome::Success {
            successes += 1;
        }
    }
    successes as f64 / cases as f64
}
