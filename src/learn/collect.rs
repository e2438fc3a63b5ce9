//! `empowerment collect`: episodes with every robot policy (ORCA humans) on training seeds,
//! recorded as per-human triples (z_t, a_t, z_{t+1}).

use rayon::prelude::*;

use crate::config::{Config, HumanPolicyKind, RobotPolicyKind};
use crate::empowerment::EstimatorConfig;
use crate::empowerment::data::Triples;
use crate::policy::make_robot_policy;
use crate::scenario::{ScenarioKind, SeedSpec, generate};
use crate::sim::Env;
use crate::sim::TransitionLog;

/// The robot policies the data pools (all that exist; the learned ones join when trained).
pub const COLLECT_POLICIES: [RobotPolicyKind; 2] = RobotPolicyKind::HAND_WRITTEN;

/// One episode to collect: the robot's policy, the crowd size, the scenario and the seed.
pub type Planned = (RobotPolicyKind, i64, ScenarioKind, u32);

/// The episodes to run: `episodes_per_policy` per policy, split over the crowd sizes (and over
/// `collect.scenarios`, where it names some), on the first training seeds whose scenes can be
/// placed (never a test seed, nor one seed twice).
pub fn collect_plan(env: &Config, est: &EstimatorConfig) -> Vec<Planned> {
    let sizes = &est.collect.humans;
    let own = [env.scenario.kind];
    let kinds: &[ScenarioKind] = if est.collect.scenarios.is_empty() { &own } else { &est.collect.scenarios };
    let per_size = est.collect.episodes_per_policy.div_ceil(sizes.len());
    let per_kind = per_size.div_ceil(kinds.len());
    let mut plan = Vec::new();
    for &humans in sizes {
        // A scenario named k times gets k shares of seeds (never one seed twice).
        for (i, &kind) in kinds.iter().enumerate().filter(|&(i, k)| !kinds[..i].contains(k)) {
            let shares = kinds[i..].iter().filter(|&&k| k == kind).count();
            let mut config = env.clone();
            config.scenario.humans = humans;
            config.scenario.kind = kind;
            let spec = config.scenario_spec();
            let seeds = SeedSpec::CrowdNavTrain.placeable(&spec, per_kind * shares);
            for policy in COLLECT_POLICIES {
                plan.extend(seeds.iter().map(|&s| (policy, humans, kind, s)));
            }
        }
    }
    plan
}

/// Runs the plan on `threads` worlds and returns the pooled triples (in plan order).
pub fn collect(env: &Config, est: &EstimatorConfig, threads: usize, progress: &(dyn Fn() + Sync)) -> Triples {
    let mut env = env.clone();
    env.humans.policy = HumanPolicyKind::Orca;
    let plan = collect_plan(&env, est);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .expect("a thread pool should start");
    let parts: Vec<Triples> = pool.install(|| {
        plan.par_iter()
            .map(|&(policy, humans, kind, seed)| {
                let mut config = env.clone();
                config.scenario.humans = humans;
                config.scenario.kind = kind;
                config.robot.policy = policy;
                let mut env = Env::recording_transitions(config.clone(), est.map.clone());
                let scene = generate(&config.scenario_spec(), seed).expect("the plan holds placeable seeds");
                env.run(
                    &scene,
                    make_robot_policy(policy, &config, &Default::default())
                        .expect("COLLECT_POLICIES are hand-written: they need no model"),
                    config.robot.visible,
                );
                let log = env.take_transitions();
                progress();
                triples_of(&log, est.map.len())
            })
            .collect()
    });
    let mut all = Triples::new(est.map.len());
    for part in &parts {
        all.extend(part);
    }
    all
}

/// Consecutive steps make triples: (z_t, a_t, z_{t+1}) for every human.
fn triples_of(log: &TransitionLog, z_dim: usize) -> Triples {
    let mut triples = Triples::new(z_dim);
    for t in 0..log.maps.len().saturating_sub(1) {
        for (i, a) in log.actions[t].iter().enumerate() {
            let z = &log.maps[t][i * z_dim..(i + 1) * z_dim];
            let z_next = &log.maps[t + 1][i * z_dim..(i + 1) * z_dim];
            triples.push(z, *a, z_next, log.v_max[i]);
        }
    }
    triples
}
