//! Learned robot policies in burn: SARL's value network and its imitation and reinforcement
//! learning; SAC's actor and twin critics, pre-trained on ORCA demonstrations; their checkpoints.

pub mod checkpoint;
pub mod sac_network;
pub mod sac_training;
pub mod sarl_training;
pub mod value_network;

pub use value_network::{ValueNetwork, ValueNetworkConfig};

use crate::config::Config;
use crate::metrics::Outcome;
use crate::policy::RobotPolicy;
use crate::scenario::generate;
use crate::sim::{Episode, EpisodeRunner, spawn_scene};

/// The success rate of `policy` under CrowdNav's rules on CrowdNav's validation seeds (the first
/// `cases` placeable ones from 0), as training's periodic validation reports it.
pub fn success_rate(
    runner: &mut EpisodeRunner,
    env: &Config,
    cases: usize,
    policy: &mut dyn FnMut() -> Box<dyn RobotPolicy>,
) -> f64 {
    let spec = env.scenario_spec();
    let cases = cases.max(1);
    let mut successes = 0;
    for seed in (0..).filter(|&s| generate(&spec, s).is_ok()).take(cases) {
        let scene = generate(&spec, seed).expect("filtered to placeable seeds");
        spawn_scene(runner.world(), &scene, policy(), env.robot.visible);
        while !runner.world().resource::<Episode>().is_done() {
            runner.step();
        }
        if runner.world().resource::<Episode>().outcome == Some(Outcome::Success) {
            successes += 1;
        }
    }
    successes as f64 / cases as f64
}
