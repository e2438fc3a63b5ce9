//! SARL's training code on tiny runs, and its model files.

mod common;

use empowernav::config::Config;
use empowernav::config::sarl::SarlTrainingConfig;
use empowernav::learn::sarl_training::{save_sarl, train_sarl};
use empowernav::policy::sarl::load_sarl;

fn tiny() -> SarlTrainingConfig {
    let mut config = SarlTrainingConfig::default();
    config.imitation.episodes = 8;
    config.imitation.epochs = 6;
    config.reinforcement.episodes = 3;
    config.reinforcement.batches_per_episode = 5;
    config.reinforcement.epsilon_decay = 2;
    config.reinforcement.validate_every = 3;
    config.reinforcement.validation_cases = 2;
    config
}

#[test]
fn a_tiny_walls_run_trains_on_walled_scenarios_with_rays_and_saves() {
    use empowernav::scenario::ScenarioKind;
    let mut config = tiny();
    config.network.sees_walls = true;
    config.scenarios = ["doorway", "circle"].map(|n| ScenarioKind::parse(n).unwrap()).to_vec();
    let out = tempfile::tempdir().unwrap();
    let mut losses = Vec::new();
    let (model, record) =
        train_sarl(&config, &Config::default(), out.path(), &mut |p| losses.push(p.loss)).unwrap();
    assert!(losses.iter().all(|l| l.is_finite()), "{losses:?}");
    // The joint state holds the 16 rays after the robot's own 6 numbers.
    assert_eq!((model.rays(), model.state_dim()), (16, 29));
    let dir = tempfile::tempdir().unwrap();
    save_sarl(&model, &config, &record, dir.path()).unwrap();
    let (loaded, loaded_config) = load_sarl(dir.path()).unwrap();
    assert_eq!(loaded_config, config);
    assert_eq!(loaded.state_dim(), 29);
    // The file says what it sees; a blind config of the same sizes does not fit the weights.
    let text = std::fs::read_to_string(dir.path().join("config.toml")).unwrap();
    assert!(text.contains("sees_walls = true") && text.contains("narrow_doorway"), "{text}");
    let mut blind = config.clone();
    blind.network.sees_walls = false;
    std::fs::write(dir.path().join("config.toml"), toml::to_string(&blind).unwrap()).unwrap();
    common::reseal(dir.path(), "model.bpk");
    assert!(load_sarl(dir.path()).is_err(), "29-wide weights refused by a 13-wide config");
}

#[test]
fn a_tiny_training_run_lowers_the_imitation_loss_and_runs_reinforcement() {
    let config = tiny();
    let mut imitation = Vec::new();
    let mut reinforcement = 0;
    let out = tempfile::tempdir().unwrap();
    let (model, record) = train_sarl(&config, &Config::default(), out.path(), &mut |p| match p.phase {
        "imitation" => imitation.push(p.loss),
        "reinforcement" => {
            reinforcement += 1;
            assert!(p.loss.is_finite() && p.success_rate.is_some());
            // Validated after the third episode.
            assert_eq!(p.validation_success.is_some(), p.done == 3);
        }
        _ => {}
    })
    .unwrap();
    eprintln!("imitation loss per epoch: {imitation:?}");
    assert_eq!(imitation.len(), 6);
    assert!(imitation.last() < imitation.first(), "the imitation loss should fall");
    assert_eq!(reinforcement, 3);

    let dir = tempfile::tempdir().unwrap();
    assert_eq!(record.imitation.len(), 6);
    assert_eq!(record.validation.len(), 1);
    save_sarl(&model, &config, &record, dir.path()).unwrap();
    let (_, loaded) = load_sarl(dir.path()).unwrap();
    assert_eq!(loaded, config);
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("record.json")).unwrap()).unwrap();
    assert_eq!(saved["imitation"].as_array().unwrap().len(), 6, "record.json beside the weights");

    // A config that does not fit the weights, and a truncated file, are refused.
    let mut other = config.clone();
    other.network.mlp3 = vec![64, 1];
    std::fs::write(dir.path().join("config.toml"), toml::to_string(&other).unwrap()).unwrap();
    common::reseal(dir.path(), "model.bpk");
    let err = load_sarl(dir.path()).unwrap_err();
    assert!(err.to_string().contains("does not match its config.toml"), "{err}");
    std::fs::write(dir.path().join("config.toml"), toml::to_string(&config).unwrap()).unwrap();
    let bytes = std::fs::read(dir.path().join("model.bpk")).unwrap();
    std::fs::write(dir.path().join("model.bpk"), &bytes[..bytes.len() / 3]).unwrap();
    assert!(load_sarl(dir.path()).is_err());
}

#[test]
fn bad_training_configs_name_the_field() {
    let config = SarlTrainingConfig { gamma: 1.5, ..Default::default() };
    assert_eq!(
        config.validate().unwrap_err().to_string(),
        "gamma = 1.5 is out of range: allowed a number in (0, 1]"
    );
    let mut config = SarlTrainingConfig::default();
    config.network.mlp3 = vec![150, 2];
    assert!(
        config.validate().unwrap_err().to_string().starts_with("network.mlp3 = [150, 2] is out of range")
    );
    assert!(SarlTrainingConfig::default().validate().is_ok());
}

#[test]
fn the_shipped_sarl_weights_load_and_navigate() {
    use empowernav::config::RobotPolicyKind;
    use empowernav::experiment::{EvalOptions, run_eval};
    use empowernav::scenario::SeedSpec;
    use std::sync::Arc;
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/sarl");
    let (model, sarl) = load_sarl(&dir).expect("the shipped SARL model should load");
    let mut config = Config::default();
    config.robot.policy = RobotPolicyKind::SARL;
    let mut models = empowernav::policy::LearnedModels::default();
    let sarl = empowernav::policy::sarl::SarlModel {
        network: Arc::new(model),
        gamma: sarl.gamma,
        query_env: sarl.query_env,
    };
    models.insert(RobotPolicyKind::SARL, Arc::new(sarl));
    let options = EvalOptions {
        config,
        episodes: 50,
        seeds: SeedSpec::CrowdNavTest,
        threads: 2,
        estimator: None,
        measures: empowernav::empowerment::Measures::NONE,
        models,
        baseline: false,
        model_files: Vec::new(),
        scene: None,
    };
    let out = run_eval(&options, &|| {}).unwrap();
    eprintln!("shipped SARL, 50 test cases: success {:.2}", out.summary.success_rate);
    assert!(out.summary.success_rate >= 0.9);
    // Small crowds too (the slider offers 0-30): an empty scene, a lone human, three. A lone human
    // is SARL's known weak spot (0.86 on 100 cases, README): it may time out, never collide.
    for (humans, floor) in [(0, 0.95), (1, 0.8), (3, 0.95)] {
        let mut options = options.clone();
        options.config.scenario.humans = humans;
        options.episodes = 20;
        let out = run_eval(&options, &|| {}).unwrap();
        eprintln!("shipped SARL, {humans} humans, 20 test cases: success {:.2}", out.summary.success_rate);
        assert!(out.summary.success_rate >= floor, "{humans} humans: success {}", out.summary.success_rate);
        assert_eq!(out.summary.collision_rate, 0.0, "{humans} humans");
    }
}

#[test]
fn an_interrupted_sarl_run_resumes_to_the_same_weights() {
    use burn::prelude::{Device, Tensor, TensorData};
    let mut config = tiny();
    config.reinforcement.episodes = 4;
    config.reinforcement.checkpoint_every = 2;
    let env = Config::default();
    let out = tempfile::tempdir().unwrap();
    let fingerprint = |model: &empowernav::policy::sarl_network::ValueNetwork| -> Vec<u32> {
        let data: Vec<f32> = (0..2 * 5 * 13).map(|i| ((i * 31) % 17) as f32 / 4.0 - 2.0).collect();
        let input = Tensor::<3>::from_data(TensorData::new(data, [2, 5, 13]), &Device::flex());
        model.forward(input).into_data().try_to_vec::<f32>().unwrap().iter().map(|x| x.to_bits()).collect()
    };
    let (straight, _) = train_sarl(&config, &env, out.path(), &mut |_| {}).unwrap();
    assert!(out.path().join("checkpoint/state.json").is_file(), "a checkpoint after episode 2");
    let mut phases = Vec::new();
    let (resumed, record) =
        train_sarl(&config, &env, out.path(), &mut |p| phases.push((p.phase, p.done))).unwrap();
    assert_eq!(record.resumed_from, Some(2));
    assert_eq!(phases, [("reinforcement", 3), ("reinforcement", 4)], "only the later episodes run");
    assert_eq!(fingerprint(&straight), fingerprint(&resumed), "bit-identical to the straight run");
}
