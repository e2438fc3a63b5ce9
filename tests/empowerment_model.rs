//! The shipped estimator (assets/models/empowerment) on the paper's qualitative findings, and the
//! training and loading code on tiny runs.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use empowernav::config::Config;
use empowernav::empowerment::config::NetworkWidths;
use empowernav::empowerment::data::Triples;
use empowernav::empowerment::training::train;
use empowernav::empowerment::{Estimator, EstimatorConfig};
use empowernav::experiment::eval::run_cases;
use empowernav::rng::NoiseRng;
use empowernav::scenario::generate;

fn shipped() -> Arc<Estimator> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/empowerment");
    Arc::new(Estimator::load(&dir).expect("the shipped model should load"))
}

/// The first `n` seeds from `from` whose scene `config` can place (of the first 1000).
fn placeable_cases(config: &Config, from: u32, n: usize) -> Vec<(usize, u32)> {
    let spec = config.scenario_spec();
    let cases: Vec<(usize, u32)> =
        (from..from + 1000).filter(|&s| generate(&spec, s).is_ok()).take(n).enumerate().collect();
    assert_eq!(cases.len(), n, "too few placeable seeds");
    cases
}

fn config_with(humans: i64) -> Config {
    let mut config = Config::default();
    config.scenario.humans = humans;
    config
}

#[test]
fn the_shipped_model_gives_finite_values_for_0_1_and_30_humans() {
    let estimator = shipped();
    let mut rng = NoiseRng::new(3);
    let z_dim = estimator.config.map.len();
    assert!(estimator.estimate(&[], &[], &mut rng).is_empty());
    for humans in [1usize, 30] {
        let maps: Vec<f32> = (0..humans * z_dim).map(|i| ((i * 7) % 5) as f32 * 0.25).collect();
        let values = estimator.estimate(&maps, &vec![1.0; humans], &mut rng);
        assert_eq!(values.len(), humans);
        assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
    }
    // And inside whole episodes, 30 humans on a wider circle.
    let mut config = config_with(30);
    config.scenario.circle_radius = 8.0;
    let out = run_cases(
        &config,
        Some(estimator),
        &Default::default(),
        placeable_cases(&config, 1000, 2),
        2,
        &|| {},
    )
    .unwrap();
    assert!(out.episodes.iter().all(|e| e.summary.mean_empowerment.is_some_and(f64::is_finite)));
}

#[test]
fn per_step_empowerment_dips_mid_trip() {
    // 20 circle-crossing episodes, 5 humans: thirds of each human's trip to its goal.
    let config = config_with(5);
    let out = run_cases(
        &config,
        Some(shipped()),
        &Default::default(),
        placeable_cases(&config, 1000, 20),
        2,
        &|| {},
    )
    .unwrap();
    let mut thirds = [(0.0, 0usize); 3];
    for e in &out.episodes {
        let humans = e.metrics.humans;
        let steps = e.metrics.empowerment.len() / humans;
        for h in 0..humans {
            let trip = e.human_times[h].map(|t| (t / 0.25).round() as usize).unwrap_or(steps).clamp(1, steps);
            for k in 0..trip {
                let third = (3 * k / trip).min(2);
                thirds[third].0 += f64::from(e.metrics.empowerment[k * humans + h]);
                thirds[third].1 += 1;
            }
        }
    }
    let [first, middle, last] = thirds.map(|(sum, n)| sum / n as f64);
    eprintln!("mean per-step empowerment by third of the trip: {first:.3} / {middle:.3} / {last:.3} nats");
    assert!(middle < first && middle < last);
}

#[test]
fn mean_empowerment_falls_as_the_crowd_grows() {
    let mean = |humans: i64| {
        let config = config_with(humans);
        let out = run_cases(
            &config,
            Some(shipped()),
            &Default::default(),
            placeable_cases(&config, 1000, 50),
            2,
            &|| {},
        )
        .unwrap();
        out.summary.mean_empowerment.unwrap()
    };
    let (five, twenty) = (mean(5), mean(20));
    eprintln!("Mean Empowerment, ORCA robot, 50 episodes: 5 humans {five:.3}, 20 humans {twenty:.3} nats");
    assert!(twenty < five);
}

/// A few hundred triples from real episodes, for tiny runs.
fn tiny_data(config: &EstimatorConfig) -> Triples {
    let mut config = config.clone();
    config.collect.episodes_per_policy = 4;
    config.collect.humans = vec![5];
    empowernav::learn::collect::collect(&Config::default(), &config, 2, &|| {})
}

fn tiny_config() -> EstimatorConfig {
    let mut config = EstimatorConfig {
        widths: NetworkWidths {
            source_hidden: vec![16],
            transition_action: 8,
            transition_state: 16,
            transition_hidden: vec![],
            planning_state: 16,
            planning_next: 16,
            planning_hidden: vec![16],
        },
        ..Default::default()
    };
    config.training.steps = 300;
    config.training.batch_size = 64;
    config.training.learning_rate = 3e-3;
    config.training.checkpoint_every = 100;
    config
}

#[test]
fn a_tiny_training_run_lowers_its_losses_and_resumes() {
    let config = tiny_config();
    let data = tiny_data(&config);
    assert!(data.len() > 200, "{} triples", data.len());
    let dir = tempfile::tempdir().unwrap();
    let record = train(&config, &data, dir.path(), &mut |_, _| {}).unwrap();
    let (first, last) = (record.history[0].1, record.history.last().unwrap().1);
    eprintln!("tiny run: first 100 steps {first:?}; last 100 steps {last:?}");
    assert!(last.transition < first.transition, "transition loss should fall");
    assert!(last.source < first.source, "source loss should fall");
    assert!(last.planning < first.planning, "planning loss should fall");
    assert!(Estimator::load(dir.path()).is_ok());

    // Interrupted after a checkpoint: a new run with the same config resumes from it.
    let mut longer = config.clone();
    longer.training.steps = 400;
    let resumed_dir = tempfile::tempdir().unwrap();
    // The interrupt: a 400-step run aborted at step 250, after its checkpoint at step 200.
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        train(&longer, &data, resumed_dir.path(), &mut |step, _| assert!(step < 250, "interrupt")).ok();
    }));
    assert!(result.is_err(), "the run was interrupted");
    assert!(resumed_dir.path().join("checkpoint.json").is_file());
    let record = train(&longer, &data, resumed_dir.path(), &mut |_, _| {}).unwrap();
    assert_eq!(record.resumed_from, Some(200));
    assert_eq!(record.steps, 400);
    assert!(!resumed_dir.path().join("checkpoint.json").exists(), "the checkpoint is cleaned up");
}

#[test]
fn a_walls_channel_is_collected_over_walled_scenarios_and_trains() {
    use empowernav::scenario::ScenarioKind;
    let mut config = tiny_config();
    config.map.walls = true;
    config.collect.scenarios =
        ["circle", "doorway", "hallway"].map(|n| ScenarioKind::parse(n).unwrap()).to_vec();
    let plan = empowernav::learn::collect::collect_plan(&Config::default(), &{
        let mut c = config.clone();
        c.collect.episodes_per_policy = 6;
        c.collect.humans = vec![5];
        c
    });
    // Each scenario gets its share of seeds, and no episode is planned twice.
    let kinds: std::collections::BTreeSet<String> = plan.iter().map(|p| p.2.name().to_string()).collect();
    assert_eq!(kinds.len(), 3, "{kinds:?}");
    let mut unique = plan.clone();
    unique.sort_by_key(|p| (p.0.name().to_string(), p.2.name().to_string(), p.3));
    unique.dedup();
    assert_eq!(unique.len(), plan.len());
    let data = tiny_data(&config);
    assert_eq!(data.z_dim, 64, "4 channels of 16 cells");
    // Some maps see walls (the walled scenes), and the open floor's see none.
    let walls_cells = |z: &[f32]| z[48..].iter().filter(|&&x| x == 1.0).count();
    let rows: Vec<&[f32]> = data.z.chunks(64).collect();
    assert!(rows.iter().any(|z| walls_cells(z) > 0), "walls in the maps");
    assert!(rows.iter().any(|z| walls_cells(z) == 0), "open floor too");
    let dir = tempfile::tempdir().unwrap();
    train(&config, &data, dir.path(), &mut |_, _| {}).unwrap();
    let estimator = Estimator::load(dir.path()).expect("a walls model loads");
    assert!(estimator.domain().sees_walls);
    // A stochastic transition has no walls channel to model: refused, naming the field.
    let text = "transition = \"stochastic\"\n[map]\nwalls = true\n";
    let err = EstimatorConfig::from_toml(text).unwrap_err().to_string();
    assert!(err.starts_with("map.walls = true is out of range"), "{err}");
}

fn copy_model(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for f in ["config.toml", "model.bpk"] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
}

#[test]
fn truncated_or_mismatched_weights_are_refused() {
    let shipped_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/empowerment");
    let dir = tempfile::tempdir().unwrap();

    let truncated = dir.path().join("truncated");
    copy_model(&shipped_dir, &truncated);
    let bytes = std::fs::read(truncated.join("model.bpk")).unwrap();
    std::fs::write(truncated.join("model.bpk"), &bytes[..bytes.len() / 2]).unwrap();
    let err = Estimator::load(&truncated).unwrap_err().to_string();
    assert!(err.contains("model.bpk"), "{err}");

    let mismatched = dir.path().join("mismatched");
    copy_model(&shipped_dir, &mismatched);
    let mut config = EstimatorConfig::load(&mismatched.join("config.toml")).unwrap();
    config.widths.planning_hidden = vec![64];
    std::fs::write(mismatched.join("config.toml"), toml::to_string(&config).unwrap()).unwrap();
    common::reseal(&mismatched, "model.bpk");
    let err = Estimator::load(&mismatched).unwrap_err().to_string();
    assert!(err.contains("does not match its config.toml"), "{err}");

    let missing = dir.path().join("missing");
    std::fs::create_dir_all(&missing).unwrap();
    assert!(Estimator::load(&missing).is_err());
}

#[test]
fn the_max_source_mode_trains_and_raises_the_bound() {
    let mut config = tiny_config();
    config.source = empowernav::empowerment::SourceMode::Max;
    config.training.steps = 200;
    let data = tiny_data(&config);
    let dir = tempfile::tempdir().unwrap();
    let record = train(&config, &data, dir.path(), &mut |_, _| {}).unwrap();
    let (first, last) = (record.history[0].1, record.history.last().unwrap().1);
    eprintln!("max mode: bound {:.3} -> {:.3} nats", first.bound, last.bound);
    assert!(last.bound.is_finite() && last.bound > first.bound, "w maximises the bound");
}

#[test]
fn a_humans_options_are_bounded_actions_with_plausible_next_maps() {
    use empowernav::rng::NoiseRng;
    let estimator = shipped();
    let cells = estimator.config.map.cells();
    let mut map = vec![0.0f32; estimator.config.map.len()];
    // Someone just ahead, walking towards the human.
    map[2 * 4 + 2] = 1.0;
    map[cells + 2 * 4 + 2] = -1.0;
    let mut rng = NoiseRng::new(7);
    let options = estimator.options(&map, 1.0, 6, &mut rng);
    assert_eq!(options.len(), 6);
    for (a, next) in &options {
        assert!(a.iter().all(|x| x.abs() <= 1.0 + 1e-6), "squashed into [-v_max, v_max]: {a:?}");
        assert_eq!(next.len(), map.len());
        assert!(next[..cells].iter().all(|p| (0.0..=1.0).contains(p)), "occupancies are probabilities");
    }
    let distinct = options.windows(2).any(|w| w[0].0 != w[1].0);
    assert!(distinct, "different draws give different actions");
}

/// Triples of a human alone: its map is empty before and after, whatever it does (actions drawn
/// across the whole box).
fn alone_data(config: &EstimatorConfig, n: usize) -> Triples {
    let z_dim = config.map.len();
    let mut rng = NoiseRng::new(11);
    let mut data = Triples::new(z_dim);
    let empty = vec![0.0f32; z_dim];
    for _ in 0..n {
        let a = [(rng.uniform() * 2.0 - 1.0) as f32, (rng.uniform() * 2.0 - 1.0) as f32];
        data.push(&empty, a, &empty, 1.0);
    }
    data
}

#[test]
fn a_stochastic_transition_gives_a_lone_human_no_empowerment_where_the_point_estimate_gives_some() {
    use empowernav::empowerment::TransitionKind;
    let mut values = Vec::new();
    for kind in [TransitionKind::Deterministic, TransitionKind::Stochastic] {
        let mut config = tiny_config();
        config.transition = kind;
        config.training.steps = 600;
        let data = alone_data(&config, 2000);
        let dir = tempfile::tempdir().unwrap();
        let record = train(&config, &data, dir.path(), &mut |_, _| {}).unwrap();
        let estimator = Estimator::load(dir.path()).expect("it loads back, transition kind and all");
        assert_eq!(estimator.config.transition, kind);
        let z = vec![0.0f32; config.map.len() * 8];
        let e = estimator.estimate(&z, &[1.0; 8], &mut NoiseRng::new(5));
        let mean = e.iter().map(|&v| f64::from(v)).sum::<f64>() / e.len() as f64;
        eprintln!("{kind:?}: lone human E_hat {mean:.3} nats (last losses {:?})", record.history.last());
        assert!(e.iter().all(|v| v.is_finite()));
        values.push(mean);
    }
    // The map never changes, so I(a; z' | z) = 0: the stochastic bound must find (about) nothing.
    assert!(values[1].abs() <= 0.1, "stochastic: {}", values[1]);
    // The point estimate's tiny dependence on a is decoded by the planning network.
    assert!(values[0] > values[1] + 0.5, "deterministic {} vs stochastic {}", values[0], values[1]);
}

#[test]
fn worlds_estimated_in_one_batch_get_exactly_what_each_gets_alone() {
    // A vector env scores all its worlds in one forward pass (`estimate_batches`); each world must
    // get the bits `estimate` gives it alone, its noise from its own stream (the deterministic
    // shipped model, and the stochastic one, whose next maps draw noise too).
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models");
    for folder in ["empowerment", "empowerment-stochastic"] {
        let estimator = Estimator::load(&root.join(folder)).expect("a shipped model loads");
        let z_dim = estimator.config.map.len();
        let worlds: Vec<(Vec<f32>, Vec<f32>)> = [5usize, 0, 1, 12]
            .iter()
            .enumerate()
            .map(|(w, &n)| {
                let maps = (0..n * z_dim).map(|i| ((i * 7 + w * 3) % 5) as f32 * 0.25).collect();
                (maps, (0..n).map(|i| 0.8 + 0.1 * (i % 4) as f32).collect())
            })
            .collect();
        let alone: Vec<Vec<f32>> = worlds
            .iter()
            .enumerate()
            .map(|(w, (maps, v))| estimator.estimate(maps, v, &mut NoiseRng::new(w as u64)))
            .collect();
        let mut rngs: Vec<NoiseRng> = (0..worlds.len() as u64).map(NoiseRng::new).collect();
        let mut batches: Vec<_> =
            worlds.iter().zip(&mut rngs).map(|((maps, v), rng)| (&maps[..], &v[..], rng)).collect();
        let together = estimator.estimate_batches(&mut batches);
        assert_eq!(together.len(), worlds.len());
        for (w, (a, b)) in alone.iter().zip(&together).enumerate() {
            assert_eq!(a.len(), worlds[w].1.len());
            let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a), bits(b), "{folder}: world {w}");
        }
        // And each stream is left where `estimate` leaves it.
        for (w, rng) in rngs.iter_mut().enumerate() {
            let mut own = NoiseRng::new(w as u64);
            estimator.estimate(&worlds[w].0, &worlds[w].1, &mut own);
            assert_eq!(rng.uniform().to_bits(), own.uniform().to_bits(), "{folder}: world {w}'s stream");
        }
    }
}
