//! SAC's training code on tiny runs (loss, checkpoint and resume), its model files, and the
//! shipped weights.

mod common;

use empowernav::config::Config;
use empowernav::config::sac::SacTrainingConfig;
use empowernav::learn::sac_training::{save_sac, train_sac};
use empowernav::policy::sac::load_sac;
use empowernav::policy::sac_network::Actor;

fn tiny() -> SacTrainingConfig {
    let mut config =
        SacTrainingConfig { batch_size: 16, episodes: 4, checkpoint_every: 2, ..Default::default() };
    config.network.actor = vec![16, 16];
    config.network.critic = vec![16, 16];
    config.demonstrations.episodes = 3;
    config.demonstrations.pretrain_steps = 60;
    config.validate_every = 4;
    config.validation_cases = 2;
    config
}

/// The actor's greedy actions on a few fixed observations, as bits.
fn fingerprint(actor: &Actor, config: &SacTrainingConfig) -> Vec<u32> {
    use burn::prelude::*;
    let dim = config.network.observation_dim();
    let data: Vec<f32> = (0..3 * dim).map(|i| ((i * 7919) % 97) as f32 / 10.0 - 4.0).collect();
    let obs = Tensor::<2>::from_data(TensorData::new(data, [3, dim]), &Device::flex());
    actor.greedy(obs).into_data().try_to_vec::<f32>().unwrap().iter().map(|x| x.to_bits()).collect()
}

#[test]
fn a_tiny_run_lowers_its_pretraining_loss_validates_and_saves() {
    let config = tiny();
    let out = tempfile::tempdir().unwrap();
    let mut pretraining = Vec::new();
    let mut sac_episodes = 0;
    let (actor, record) = train_sac(&config, &Config::default(), out.path(), &mut |p| match p.phase {
        "pre-training" => pretraining.push(p.actor_loss + p.critic_loss),
        "soft actor-critic" => {
            sac_episodes += 1;
            assert!(p.critic_loss.is_finite() && p.actor_loss.is_finite() && p.alpha > 0.0);
            assert_eq!(p.validation_success.is_some(), p.done == 4, "validated after episode 4");
        }
        _ => {}
    })
    .unwrap();
    let first: f64 = pretraining[..10].iter().sum::<f64>() / 10.0;
    let last: f64 = pretraining[pretraining.len() - 10..].iter().sum::<f64>() / 10.0;
    eprintln!("pre-training loss {first:.4} -> {last:.4}");
    assert!(last < first, "pre-training should lower the loss ({first} -> {last})");
    assert_eq!(sac_episodes, 4);
    assert!(record.demonstration_transitions > 0 && record.validation.len() == 1);

    save_sac(&actor, &config, &record, out.path()).unwrap();
    assert!(!out.path().join("checkpoint").exists(), "the final save drops the checkpoint");
    let (loaded, loaded_config) = load_sac(out.path()).unwrap();
    assert_eq!(loaded_config, config);
    assert_eq!(fingerprint(&loaded, &config), fingerprint(&actor, &config));

    // Weights that do not fit the config, and a truncated file, are refused.
    let mut other = config.clone();
    other.network.actor = vec![32];
    std::fs::write(out.path().join("config.toml"), toml::to_string(&other).unwrap()).unwrap();
    common::reseal(out.path(), "actor.bpk");
    let err = load_sac(out.path()).unwrap_err();
    assert!(err.to_string().contains("does not match its config.toml"), "{err}");
    std::fs::write(out.path().join("config.toml"), toml::to_string(&config).unwrap()).unwrap();
    let bytes = std::fs::read(out.path().join("actor.bpk")).unwrap();
    std::fs::write(out.path().join("actor.bpk"), &bytes[..bytes.len() / 2]).unwrap();
    assert!(load_sac(out.path()).is_err());
}

#[test]
fn a_tiny_walls_run_observes_contract_2_on_walled_scenarios_and_saves() {
    use empowernav::scenario::ScenarioKind;
    let mut config = tiny();
    config.network.sees_walls = true;
    config.scenarios = ["hallway", "circle"].map(|n| ScenarioKind::parse(n).unwrap()).to_vec();
    // Contract 2: 5 + 7 m + 16 numbers.
    assert_eq!(config.network.observation_dim(), 5 + 7 * 5 + 16);
    let out = tempfile::tempdir().unwrap();
    let (actor, record) = train_sac(&config, &Config::default(), out.path(), &mut |p| {
        assert!(p.actor_loss.is_finite() && p.critic_loss.is_finite());
    })
    .unwrap();
    assert_eq!(record.validation.len(), 1);
    save_sac(&actor, &config, &record, out.path()).unwrap();
    let (loaded, loaded_config) = load_sac(out.path()).unwrap();
    assert_eq!(loaded_config, config);
    assert_eq!(fingerprint(&loaded, &config), fingerprint(&actor, &config));
}

#[test]
fn an_interrupted_run_resumes_to_the_same_weights() {
    let config = tiny();
    let env = Config::default();
    let straight = tempfile::tempdir().unwrap();
    let (a, _) = train_sac(&config, &env, straight.path(), &mut |_| {}).unwrap();
    // The run above left its checkpoint at episode 2 (as an interrupt after it would); a rerun
    // picks it up and does only episodes 3 and 4.
    let mut episodes = Vec::new();
    let (b, record) = train_sac(&config, &env, straight.path(), &mut |p| {
        if p.phase != "soft actor-critic" {
            episodes.push(p.phase);
        } else {
            episodes.push(if p.done > 2 { "later" } else { "early" });
        }
    })
    .unwrap();
    assert_eq!(record.resumed_from, Some(2));
    assert_eq!(episodes, ["later", "later"], "only the episodes after the checkpoint run");
    assert_eq!(fingerprint(&a, &config), fingerprint(&b, &config), "bit-identical to the straight run");

    // A different config does not resume from it.
    let other = SacTrainingConfig { seed: 1, ..config.clone() };
    let (_, record) = train_sac(&other, &env, straight.path(), &mut |_| {}).unwrap();
    assert_eq!(record.resumed_from, None);
}

#[test]
fn bad_training_configs_name_the_field() {
    let config = SacTrainingConfig { tau: 0.0, ..Default::default() };
    assert_eq!(
        config.validate().unwrap_err().to_string(),
        "tau = 0 is out of range: allowed a number in (0, 1]"
    );
    let mut config = SacTrainingConfig::default();
    config.network.humans_observed = 0;
    assert!(config.validate().unwrap_err().to_string().starts_with("network.humans_observed = 0"));
    assert!(SacTrainingConfig::default().validate().is_ok());
}

#[test]
fn the_shipped_sac_weights_load_and_navigate() {
    use empowernav::config::RobotPolicyKind;
    use empowernav::experiment::{EvalOptions, run_eval};
    use empowernav::policy::LearnedModels;
    use empowernav::scenario::SeedSpec;
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/sac");
    let models = LearnedModels::load_for(
        &[RobotPolicyKind::SAC],
        &empowernav::policy::ModelDirs::under(dir.parent().unwrap()),
    )
    .expect("the shipped SAC model should load");
    let mut config = Config::default();
    config.robot.policy = RobotPolicyKind::SAC;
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
    eprintln!("shipped SAC, 50 test cases: success {}", out.summary.success_rate);
    assert!(out.summary.success_rate >= 0.9, "success {}", out.summary.success_rate);
    // Small crowds too (the slider offers 0-30): an empty scene, a lone human, three.
    for humans in [0, 1, 3] {
        let mut options = options.clone();
        options.config.scenario.humans = humans;
        options.episodes = 40;
        let out = run_eval(&options, &|| {}).unwrap();
        eprintln!("shipped SAC, {humans} humans, 40 test cases: success {}", out.summary.success_rate);
        assert!(out.summary.success_rate >= 0.9, "{humans} humans: success {}", out.summary.success_rate);
    }
}
