//! `empowernav bench`: speed of whole episodes, one ORCA step, scoring, a visualiser frame (no
//! rendering), the learned policies and the experiment's stages, printed as numbers.

use std::time::Instant;

use std::sync::Arc;

use crate::config::Config;
use crate::empowerment::model::EmpowermentModel;
use crate::empowerment::training::TrainingRecord;
use crate::empowerment::{Estimator, EstimatorConfig};
use crate::experiment::eval::run_cases;
use crate::orca::{Obstacles, OrcaAgent, Simulator, Vector2};
use crate::rng::NoiseRng;
use crate::scenario::SeedSpec;
use crate::scenario::generate;
use crate::sim::Env;

/// Runs `f` repeatedly for about `seconds`; returns (iterations, seconds taken).
fn time_for(seconds: f64, mut f: impl FnMut() -> usize) -> (usize, f64) {
    let start = Instant::now();
    let mut n = 0;
    while start.elapsed().as_secs_f64() < seconds {
        n += f();
    }
    (n, start.elapsed().as_secs_f64())
}

/// `n` agents on a circle of radius 4, each heading to the antipode, after 8 steps of walking
/// (so ORCA has constraints to solve).
fn circle_simulator(n: usize) -> Simulator {
    let agents = (0..n)
        .map(|i| {
            let angle = i as f32 / n as f32 * std::f32::consts::TAU;
            let radius = if n > 40 { 12.0 } else { 4.0 };
            let position = Vector2::new(radius * angle.cos(), radius * angle.sin());
            OrcaAgent {
                position,
                pref_velocity: -position * (1.0 / radius),
                radius: 0.3,
                max_speed: 1.0,
                neighbor_dist: 10.0,
                max_neighbors: 10,
                time_horizon: 5.0,
                time_horizon_obst: 5.0,
                ..Default::default()
            }
        })
        .collect();
    let mut sim = Simulator::new(0.25, agents, Obstacles::default());
    for _ in 0..8 {
        sim.do_step();
    }
    sim
}

/// The shipped estimator, or an untrained one of the default shape (the same arithmetic).
fn bench_estimator() -> (Estimator, &'static str) {
    match Estimator::load(std::path::Path::new("assets/models/empowerment")) {
        Ok(e) => (e, "shipped model"),
        Err(_) => {
            let config = EstimatorConfig::default();
            let model = EmpowermentModel::new(&config, &burn::prelude::Device::flex());
            (Estimator::new(config, model), "untrained default model")
        }
    }
}

/// One scoring step (maps and E_hat) for `humans` humans, in a crowd mid-episode.
fn bench_scoring(seconds: f64, humans: i64) {
    let (estimator, which) = bench_estimator();
    let samples = estimator.config.samples;
    let mut config = Config::default();
    config.scenario.humans = humans;
    let spec = config.scenario_spec();
    let seed = SeedSpec::CrowdNavTest.placeable(&spec, 1)[0];
    let scene = generate(&spec, seed).expect("placeable");
    let mut runner = Env::with_estimator(config.clone(), Some(Arc::new(estimator)));
    runner.reset(&scene, Box::new(crate::policy::OrcaRobot::from_config(&config)), false);
    for _ in 0..12 {
        runner.step();
    }
    let scoring = runner.scoring();
    let (maps, v_max) = (scoring.maps.clone(), scoring.v_max.clone());
    let estimator = scoring.estimator.clone().expect("an estimator");
    let mut rng = NoiseRng::new(1);
    let (n, t) = time_for(seconds, || {
        std::hint::black_box(estimator.estimate(&maps, &v_max, &mut rng));
        1
    });
    println!("scoring     {humans:>3} humans, M = {samples} ({which}):   {:>9.3} ms", t / n as f64 * 1e3);
    let (n, t) = time_for(seconds, || {
        runner.step();
        if runner.is_done() {
            runner.reset(&scene, Box::new(crate::policy::OrcaRobot::from_config(&config)), false);
        }
        1
    });
    println!("sim + scoring step, {humans:>2} humans (no rendering):   {:>9.3} ms", t / n as f64 * 1e3);
}

/// The exact references (reach, options_free, map_exact) of every human of one step, in a crowd
/// mid-episode on CrowdNav's first placeable test case (one core).
fn bench_exact(seconds: f64, humans: i64) {
    use crate::empowerment::exact::{Crowd, Moves};
    use crate::sim::scoring::exact_agent;
    let mut config = Config::default();
    config.scenario.humans = humans;
    let spec = config.scenario_spec();
    let seed = SeedSpec::CrowdNavTest.placeable(&spec, 1)[0];
    let scene = generate(&spec, seed).expect("placeable");
    let mut env = Env::new(config.clone());
    env.reset(&scene, Box::new(crate::policy::OrcaRobot::from_config(&config)), false);
    for _ in 0..12 {
        env.step();
    }
    let snapshot = env.world().resource::<crate::sim::Snapshot>().clone();
    let agents: Vec<_> = snapshot.humans.iter().map(exact_agent).collect();
    let actions: Vec<[f64; 2]> = snapshot.humans.iter().map(|h| h.velocity.to_array()).collect();
    let moves = vec![Moves::Policy; agents.len()];
    let crowd = Crowd {
        humans: &agents,
        actions: &actions,
        moves: &moves,
        robot: Some((exact_agent(&snapshot.robot), false)),
        headings: &[],
        walls: &crate::walls::Walls::default(),
    };
    let mut scorer = crate::empowerment::ExactScorer::new(&config, Default::default());
    let mut out = Vec::new();
    let (n, t) = time_for(seconds, || {
        scorer.score(&crowd, &mut out);
        std::hint::black_box(&out);
        1
    });
    println!(
        "exact       {humans:>3} humans, {} actions x {} steps (reach + map_exact): {:>9.3} ms",
        scorer.actions(),
        config.exact.steps(config.env.time_step),
        t / n as f64 * 1e3
    );
}

/// SARL on CrowdNav's 500 test cases (the shipped model, or an untrained one of the same size).
fn bench_sarl() {
    use crate::policy::sarl::SarlModel;
    let (model, which) = match crate::policy::sarl::load_sarl(std::path::Path::new("assets/models/sarl")) {
        Ok((network, config)) => {
            let model =
                SarlModel { network: Arc::new(network), gamma: config.gamma, query_env: config.query_env };
            (model, "shipped model")
        }
        Err(_) => {
            let network = crate::policy::sarl_network::ValueNetwork::new(
                &Default::default(),
                &burn::prelude::Device::flex(),
            );
            (
                SarlModel { network: Arc::new(network), gamma: 0.9, query_env: true },
                "untrained default network",
            )
        }
    };
    let mut models = crate::policy::LearnedModels::default();
    models.insert(crate::config::RobotPolicyKind::SARL, Arc::new(model));
    bench_test_cases("SARL", crate::config::RobotPolicyKind::SARL, &models, which);
}

/// A learned policy on CrowdNav's 500 test cases, all threads.
fn bench_test_cases(
    label: &str,
    policy: crate::config::RobotPolicyKind,
    models: &crate::policy::LearnedModels,
    which: &str,
) {
    let mut config = Config::default();
    config.robot.policy = policy;
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let cases: Vec<(usize, u32)> = (0..500).map(|i| (i, SeedSpec::CrowdNavTest.seed(i))).collect();
    let start = Instant::now();
    let out = run_cases(&config, None, models, cases, threads, &|| {}).expect("the test cases place");
    let t = start.elapsed().as_secs_f64();
    println!(
        "{label:<4} eval   500 test cases, {threads} threads ({which}): {t:>9.2} s ({:.0} episodes/s, success {:.3})",
        500.0 / t,
        out.summary.success_rate
    );
}

/// One visualiser frame's simulation work (one step, scoring, the plots' series), no rendering.
fn bench_live_frame(seconds: f64) {
    use crate::live::{LiveCommand, LiveModels, apply, headless_live_app};
    let models = LiveModels::load(std::path::Path::new("assets/models"));
    for humans in [20, 30] {
        let mut app = headless_live_app(models.clone());
        let world = app.world_mut();
        if apply(world, LiveCommand::SetHumans(humans)).is_err() {
            continue;
        }
        world.resource_mut::<crate::live::Playback>().auto_next = false;
        let dt = world.resource::<crate::sim::SimConfig>().config.env.time_step;
        // Frames only: placing a new episode's crowd is timed on its own below.
        let (mut n, mut t, mut seed) = (0usize, 0.0f64, SeedSpec::CrowdNavTest.seed(0));
        let started = Instant::now();
        while started.elapsed().as_secs_f64() < seconds {
            if world.resource::<crate::sim::Episode>().is_done() {
                seed += 1;
                let _ = apply(world, LiveCommand::SetSeed(seed));
            }
            let frame = Instant::now();
            crate::live::advance(world, dt);
            t += frame.elapsed().as_secs_f64();
            n += 1;
        }
        let reset = Instant::now();
        let _ = apply(world, LiveCommand::SetSeed(seed + 1));
        println!(
            "GUI reset   {humans} humans (a new crowd placed):                {:>7.3} ms",
            reset.elapsed().as_secs_f64() * 1e3
        );
        println!(
            "GUI frame   {humans} humans, one step + scoring (no rendering): {:>7.3} ms (target 4 ms)",
            t / n as f64 * 1e3
        );
    }
}

/// Compare mode's work per step: 4 panes (ORCA, SARL, SAC, no robot) in lockstep, each one
/// simulation step with every measure the visualiser shows (the estimators and the exact
/// references; no rendering). At 1x a frame takes at most one such step.
fn bench_compare_frame(seconds: f64) {
    use crate::live::compare::{Compare, PaneRobot};
    let models = crate::live::LiveModels::load(std::path::Path::new("assets/models"));
    let robots = [
        PaneRobot::Policy(crate::config::RobotPolicyKind::Orca),
        PaneRobot::Policy(crate::config::RobotPolicyKind::SARL),
        PaneRobot::Policy(crate::config::RobotPolicyKind::SAC),
        PaneRobot::None,
    ];
    if robots.iter().any(|r| matches!(r, PaneRobot::Policy(p) if models.problem(*p).is_some())) {
        println!("compare     skipped: the shipped SARL and SAC models are needed");
        return;
    }
    for humans in [5, 20] {
        let mut config = Config::default();
        config.scenario.humans = humans;
        let spec = config.scenario_spec();
        let seeds = SeedSpec::CrowdNavTest.placeable(&spec, 50);
        let (mut n, mut t, mut next) = (0usize, 0.0f64, 0usize);
        let started = Instant::now();
        while started.elapsed().as_secs_f64() < seconds && next < seeds.len() {
            let scene = crate::scenario::generate(&spec, seeds[next]).expect("placeable");
            next += 1;
            let mut compare = Compare::new(&config, &robots, &scene, &models).expect("the panes open");
            loop {
                let frame = Instant::now();
                let stepped = compare.step_forward();
                t += frame.elapsed().as_secs_f64();
                if !stepped {
                    break;
                }
                n += 1;
            }
        }
        println!(
            "compare     4 panes x {humans:>2} humans, one lockstep step + every measure (no rendering): {:>7.3} ms (target 8 ms)",
            t / n.max(1) as f64 * 1e3
        );
    }
}

/// SAC on CrowdNav's 500 test cases (the shipped actor), then the same actor as an ONNX graph.
fn bench_sac() {
    let sac = crate::config::RobotPolicyKind::SAC;
    let models = match crate::policy::LearnedModels::load_for(&[sac], &crate::policy::ModelDirs::default()) {
        Ok(models) => models,
        Err(e) => {
            println!("SAC eval    skipped: {e}");
            return;
        }
    };
    bench_test_cases("SAC", crate::config::RobotPolicyKind::SAC, &models, "shipped model");
    // The same actor exported as ONNX and run by `onnx` (what `--policy onnx:sac.onnx` runs).
    let Some(sac) = models.model::<crate::policy::sac::SacModel>(sac) else { return };
    let graph = crate::onnx::Runnable::new(&crate::policy::sac::actor_onnx(&sac.actor, &sac.network))
        .expect("the exported actor checks");
    let onnx = crate::policy::onnx_policy::OnnxModel::new(graph).expect("it fits the contract");
    let name = crate::config::OnnxName::of_stem("sac").expect("a plain stem");
    let mut models = models;
    models.add_onnx(name, onnx);
    bench_test_cases(
        "ONNX",
        crate::config::RobotPolicyKind::Onnx(name),
        &models,
        "the shipped SAC, exported",
    );
}

/// The paper's whole experiment (assets/configs/paper.toml), stage by stage, into a scratch folder.
fn bench_experiment() {
    struct Quiet;
    impl crate::experiment::ExperimentProgress for Quiet {
        fn stage(&self, _: &str, _: u64) {}
        fn tick(&self) {}
    }
    let path = std::path::Path::new("assets/configs/paper.toml");
    let config: crate::experiment::ExperimentConfig =
        match crate::config::load_toml(path, crate::config::parse_toml) {
            Ok(c) => c,
            Err(e) => {
                println!("experiment  skipped: {e}");
                return;
            }
        };
    let out = std::env::temp_dir().join(format!("empowernav-bench-{}", std::process::id()));
    let start = Instant::now();
    match crate::experiment::run_experiment(&config, Some(path), &out, false, None, &Quiet) {
        Ok(timings) => {
            for t in timings {
                println!("experiment  stage {:<12}                      {:>9.2} s", t.name, t.seconds);
                for (part, seconds) in &t.parts {
                    println!("experiment    {part:<16}                    {seconds:>9.2} s");
                }
            }
            println!(
                "experiment  whole (paper.toml, target 180 s):     {:>9.2} s",
                start.elapsed().as_secs_f64()
            );
        }
        Err(e) => println!("experiment  failed: {e}"),
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The groups of lines, as `bench --only` names them.
pub const GROUPS: [&str; 10] =
    ["episodes", "orca", "scoring", "exact", "gui", "compare", "sarl", "sac", "stats", "experiment"];

/// Prints the benchmark lines (of one group with `only`).
/// `stats --block` on 10^6 rows, as the command runs it (read, paired tests, and with two groups
/// the bootstrap interval of their median difference too): 4 groups x 250,000 blocks and 2 groups
/// x 500,000.
fn bench_paired_stats() {
    use crate::stats::report::{BlockedData, PairedDifferences, PairedReport};
    for groups in [4usize, 2] {
        let blocks = 1_000_000 / groups;
        let mut csv = String::from("policy,case,value\n");
        let mut rng = crate::rng::NoiseRng::new(3);
        for b in 0..blocks {
            for g in 0..groups {
                let v = g as f64 * 0.01 + rng.normal();
                csv += &format!("\"p, {g}\",{b},{v}\n");
            }
        }
        let start = std::time::Instant::now();
        let data = BlockedData::from_csv(&csv, "policy", "value", "case").expect("a well-formed table");
        let read = start.elapsed().as_secs_f64();
        let report = PairedReport::compute(&data, crate::stats::ZeroMethod::Wilcox);
        let tests = start.elapsed().as_secs_f64() - read;
        // The command bootstraps the paired difference of two groups only.
        let differences = (groups == 2).then(|| PairedDifferences::compute(&data, 1000, 7, 0.95));
        let total = start.elapsed().as_secs_f64();
        std::hint::black_box((&report, &differences));
        println!(
            "stats       --block, 10^6 rows ({groups} groups x {blocks} blocks): {total:>6.2} s \
             (read {read:.2} s, tests {tests:.2} s, bootstrap {:.2} s)",
            total - read - tests
        );
    }
}

pub fn run(seconds: f64, only: Option<&str>) {
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!("empowernav bench ({threads} threads, {seconds} s per line)");
    let on = |group: &str| only.is_none_or(|o| o == group);
    let open = [5, 10, 20].map(|humans| (crate::scenario::ScenarioKind::CircleCrossing, humans));
    let doorway = [(crate::scenario::ScenarioKind::NarrowDoorway, 5)];
    for (kind, humans) in open.into_iter().chain(doorway).filter(|_| on("episodes")) {
        let mut config = Config::default();
        config.scenario.humans = humans;
        config.scenario.kind = kind;
        // Training seeds whose scene can be placed (a crowded circle sometimes jams).
        let spec = config.scenario_spec();
        let cases: Vec<(usize, u32)> =
            SeedSpec::CrowdNavTrain.placeable(&spec, 2000).into_iter().enumerate().collect();
        for threads in [1, threads] {
            let (n, t) = time_for(seconds, || {
                run_cases(&config, None, &Default::default(), cases.clone(), threads, &|| {})
                    .expect("these scenes place");
                cases.len()
            });
            // The open floor's lines read as they always have; a walled scenario names itself.
            let place = if kind.has_walls() { format!(" {}", kind.short_name()) } else { String::new() };
            println!(
                "episodes/s  ORCA robot, {humans:>2} humans{place}, {threads} thread(s): {:>9.0}",
                n as f64 / t
            );
        }
    }
    for agents in [5, 20, 100].into_iter().filter(|_| on("orca")) {
        let template = circle_simulator(agents);
        let mut sim = template.clone();
        let mut steps = 0;
        let (n, t) = time_for(seconds, || {
            // Re-start from the same state so every step solves the same problem size.
            if steps % 8 == 0 {
                sim = template.clone();
            }
            sim.do_step();
            steps += 1;
            1
        });
        println!("ORCA step   {agents:>3} agents (RVO2 reciprocal):        {:>9.2} us", t / n as f64 * 1e6);
    }
    if on("scoring") {
        bench_scoring(seconds, 20);
    }
    for humans in [5, 20].into_iter().filter(|_| on("exact")) {
        bench_exact(seconds, humans);
    }
    if on("gui") {
        bench_live_frame(seconds);
    }
    if on("compare") {
        bench_compare_frame(seconds);
    }
    if on("sarl") {
        bench_sarl();
    }
    if on("sac") {
        bench_sac();
    }
    if on("stats") {
        bench_paired_stats();
    }
    if !on("experiment") {
        return;
    }
    match std::fs::read_to_string("assets/models/empowerment/record.json")
        .ok()
        .and_then(|s| serde_json::from_str::<TrainingRecord>(&s).ok())
    {
        Some(r) => println!(
            "training    shipped estimator: {} steps on {} triples in {:.1} s (record.json)",
            r.steps, r.triples, r.seconds
        ),
        None => println!("training    no record.json beside the shipped estimator"),
    }
    bench_experiment();
}
