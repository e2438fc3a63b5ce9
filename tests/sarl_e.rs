//! The empowerment-aware SARL (issue 27) on tiny runs: its config is checked, its term changes
//! training in each form, its sweep's slices merge into the one run's curve, and a point another
//! config made is refused.

use std::path::Path;

mod common;

use common::empowernav;
use empowernav::config::Config;
use empowernav::config::sarl::{EmpowermentTerm, SarlTrainingConfig, TermForm};
use empowernav::empowerment::Measure;
use empowernav::learn::sarl_training::train_sarl;

fn tiny() -> SarlTrainingConfig {
    let mut config = SarlTrainingConfig { humans: 3, visible: true.into(), ..Default::default() };
    config.imitation.episodes = 4;
    config.imitation.epochs = 2;
    config.reinforcement.episodes = 3;
    config.reinforcement.batches_per_episode = 3;
    config.reinforcement.epsilon_decay = 2;
    config.reinforcement.validate_every = 0;
    config
}

fn with_term(form: TermForm, weight: f64) -> SarlTrainingConfig {
    let mut config = tiny();
    config.empowerment = Some(EmpowermentTerm { form, measure: Measure::Reach, weight, model: None });
    config
}

/// What a config's trained value network gives a fixed batch of joint states, bit for bit (the
/// saved file holds parameter ids drawn afresh by each run, so it is not compared).
fn trained_bytes(config: &SarlTrainingConfig) -> Vec<u32> {
    use burn::prelude::{Device, Tensor, TensorData};
    let out = tempfile::tempdir().unwrap();
    let (model, _) = train_sarl(config, &Config::default(), out.path(), &mut |_| {}).unwrap();
    let data: Vec<f32> = (0..2 * 5 * 13).map(|i| ((i * 31) % 17) as f32 / 4.0 - 2.0).collect();
    let input = Tensor::<3>::from_data(TensorData::new(data, [2, 5, 13]), &Device::flex());
    model.forward(input).into_data().try_to_vec::<f32>().unwrap().iter().map(|x| x.to_bits()).collect()
}

#[test]
fn each_form_of_the_term_changes_what_is_learned_and_a_zero_weight_does_not() {
    let plain = trained_bytes(&tiny());
    assert!(trained_bytes(&with_term(TermForm::Reward, 0.0)) == plain, "lambda = 0 is SARL");
    assert!(trained_bytes(&with_term(TermForm::Target, 0.0)) == plain, "beta = 0 is SARL");
    let target = trained_bytes(&with_term(TermForm::Target, 0.4));
    let reward = trained_bytes(&with_term(TermForm::Reward, 5.0));
    assert!(target != plain, "SCR's target moves the value network");
    assert!(reward != plain, "the reward term moves it");
    assert!(trained_bytes(&with_term(TermForm::Target, 0.4)) == target, "the same config, the same weights");
}

#[test]
fn bad_terms_and_sweeps_name_the_field() {
    let err = |text: &str| SarlTrainingConfig::from_toml(text).unwrap_err().to_string();
    let e = err("[empowerment]\nform = \"target\"\nmeasure = \"reach\"\nweight = 1.5\n");
    assert!(e.contains("empowerment.weight") && e.contains("1.5"), "{e}");
    let e = err("[empowerment]\nform = \"reward\"\nmeasure = \"reach\"\nweight = -1\n");
    assert!(e.contains("empowerment.weight"), "{e}");
    let e = err("[empowerment]\nform = \"push\"\nmeasure = \"reach\"\nweight = 0.1\n");
    assert!(e.contains("form") && e.contains("target") && e.contains("reward"), "{e}");
    let e = err("[empowerment]\nform = \"target\"\nmeasure = \"options\"\nweight = 0.1\n");
    assert!(e.contains("measure"), "{e}");
    let sweep =
        "[sweep]\nweights = [0.0, 0.1]\nimitation_episodes = 5\nepisodes = 5\nvalidation_episodes = 5\n";
    let e = err(sweep);
    assert!(e.contains("sweep") && e.contains("[empowerment]"), "{e}");
    let term = "[empowerment]\nform = \"target\"\nmeasure = \"reach\"\nweight = 0.1\n";
    let e = err(&format!("{term}{}", sweep.replace("[0.0, 0.1]", "[0.1, 0.1]")));
    assert!(e.contains("sweep.weights") && e.contains("distinct"), "{e}");
    let e = err(&format!("{term}{}", sweep.replace("[0.0, 0.1]", "[0.1, 2.0]")));
    assert!(e.contains("sweep.weights") && e.contains("0..=1"), "{e}");
    // A missing estimator folder is refused before any episode runs.
    let mut paper = with_term(TermForm::Target, 0.1);
    paper.empowerment.as_mut().unwrap().measure = Measure::Paper;
    paper.empowerment.as_mut().unwrap().model = Some("no/such/folder".into());
    let out = tempfile::tempdir().unwrap();
    let e = train_sarl(&paper, &Config::default(), out.path(), &mut |_| {}).map(|_| ()).expect_err("refused");
    assert!(e.to_string().contains("no/such/folder"), "{e}");
}

fn sweep_config(dir: &Path) -> String {
    let mut config = with_term(TermForm::Reward, 0.1);
    config.sweep = Some(empowernav::config::sarl::SweepConfig {
        weights: vec![0.0, 1.0],
        imitation_episodes: 3,
        episodes: 2,
        validation_episodes: 3,
    });
    let path = dir.join("sweep.toml");
    std::fs::write(&path, toml::to_string(&config).unwrap()).unwrap();
    path.display().to_string()
}

#[test]
fn a_sharded_sweep_merges_into_the_single_runs_curve_and_refuses_foreign_points() {
    let tmp = tempfile::tempdir().unwrap();
    let config = sweep_config(tmp.path());
    let (whole, sliced) = (tmp.path().join("whole"), tmp.path().join("sliced"));
    let run = |args: &[&str]| {
        let out = empowernav(args);
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    };
    let (whole_s, sliced_s) = (whole.display().to_string(), sliced.display().to_string());
    run(&["train", "sarl-e", "--config", &config, "--sweep", "--out", &whole_s]);
    for shard in ["1/2", "2/2"] {
        run(&["train", "sarl-e", "--config", &config, "--sweep", "--shard", shard, "--out", &sliced_s]);
    }
    assert!(!sliced.join("sweep.csv").exists(), "a slice draws no curve");
    run(&["train", "sarl-e-merge", "--config", &config, "--out", &sliced_s]);
    let csv = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    assert_eq!(std::fs::read_to_string(sliced.join("sweep.csv")).unwrap(), csv, "merge = one run");
    for value in ["success_rate", "discomfort_rate", "reach_cost", "map_exact_cost"] {
        assert!(
            csv.contains(&format!("0,true,{value},")) && csv.contains(&format!("1,false,{value},")),
            "{value}: {csv}"
        );
    }
    assert!(whole.join("figures/sweep.png").is_file() && whole.join("figures/sweep.svg").is_file());
    // A rerun finds every point done and trains nothing.
    let again = empowernav(&["train", "sarl-e", "--config", &config, "--sweep", "--out", &whole_s]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("done before"));
    // A point of another config, and a missing one, are named.
    let other = config.replace("sweep.toml", "other.toml");
    let text = std::fs::read_to_string(&config).unwrap().replace("weight = 0.1", "weight = 0.2");
    std::fs::write(&other, text.replace("seed = 0", "seed = 7")).unwrap();
    let out = empowernav(&["train", "sarl-e-merge", "--config", &other, "--out", &sliced_s]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("weight 0") && stderr.contains("another config"),
        "{stderr}"
    );
    std::fs::remove_dir_all(sliced.join("points/weight-1")).unwrap();
    let out = empowernav(&["train", "sarl-e-merge", "--config", &config, "--out", &sliced_s]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("weight 1"), "{stderr}");
}

#[test]
fn train_sarl_e_refuses_a_config_without_a_term() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("plain.toml");
    std::fs::write(&path, toml::to_string(&tiny()).unwrap()).unwrap();
    let out =
        empowernav(&["train", "sarl-e", "--config", &path.display().to_string(), "--out", "/tmp/unused"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("[empowerment] is missing"), "{stderr}");
}

#[test]
fn a_visibility_share_spreads_evenly_and_bad_ones_name_the_field() {
    use empowernav::config::sarl::TrainingVisibility;
    let half = SarlTrainingConfig::from_toml("visible = 0.5\n").unwrap().visible;
    assert_eq!(half, TrainingVisibility::Share(0.5));
    let shown: Vec<bool> = (0..6).map(|i| half.in_episode(i)).collect();
    assert_eq!(shown, [false, true, false, true, false, true], "every other episode");
    assert_eq!(half.settings(), [false, true]);
    // Exactly floor(n s) of the first n episodes see the robot, for any share.
    let third = TrainingVisibility::Share(1.0 / 3.0);
    for n in 1..50 {
        let seen = (0..n).filter(|&i| third.in_episode(i)).count();
        assert_eq!(seen, (n as f64 / 3.0).floor() as usize, "n = {n}");
    }
    let always = SarlTrainingConfig::from_toml("visible = true\n").unwrap().visible;
    assert!((0..10).all(|i| always.in_episode(i)) && always.settings() == [true]);
    assert_eq!(SarlTrainingConfig::from_toml("visible = 1\n").unwrap().visible.share(), 1.0);
    let err = |text: &str| SarlTrainingConfig::from_toml(text).unwrap_err().to_string();
    let e = err("visible = 1.5\n");
    assert!(e.contains("visible") && e.contains("1.5") && e.contains("[0, 1]"), "{e}");
    let e = err("visible = \"sometimes\"\n");
    assert!(e.contains("visible"), "{e}");
    // A written config keeps the share.
    let text = toml::to_string(&SarlTrainingConfig { visible: half, ..Default::default() }).unwrap();
    assert_eq!(SarlTrainingConfig::from_toml(&text).unwrap().visible, half);
}

#[test]
fn training_from_an_init_network_starts_from_it_and_refuses_another_network_or_init() {
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("base");
    let mut plain = tiny();
    plain.visible = false.into();
    let (model, record) = train_sarl(&plain, &Config::default(), &base, &mut |_| {}).unwrap();
    empowernav::learn::sarl_training::save_sarl(&model, &plain, &record, &base).unwrap();
    // No reinforcement at all: the network is the init's, bit for bit.
    let mut from_base = with_term(TermForm::Reward, 1.0);
    from_base.visible = empowernav::config::sarl::TrainingVisibility::Share(0.5);
    from_base.init = Some(base.clone());
    from_base.reinforcement.episodes = 0;
    let forward = |m: &empowernav::policy::sarl_network::ValueNetwork| {
        use burn::prelude::{Device, Tensor, TensorData};
        let data: Vec<f32> = (0..2 * 5 * 13).map(|i| ((i * 31) % 17) as f32 / 4.0 - 2.0).collect();
        let input = Tensor::<3>::from_data(TensorData::new(data, [2, 5, 13]), &Device::flex());
        m.forward(input)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap()
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    };
    let out = tmp.path().join("from-base");
    let (started, record) = train_sarl(&from_base, &Config::default(), &out, &mut |_| {}).unwrap();
    assert_eq!(forward(&started), forward(&model), "starts from the init network");
    let weights = std::fs::read(base.join("model.bpk")).unwrap();
    assert_eq!(record.init_sha256, Some(empowernav::store::sha256_hex(&weights)));
    assert_eq!(record.settings, [false, true]);
    assert!(record.imitation.is_empty(), "not refitted to the demonstrations");
    // With reinforcement it moves away from it.
    from_base.reinforcement.episodes = 3;
    let (trained, _) =
        train_sarl(&from_base, &Config::default(), &tmp.path().join("rl"), &mut |_| {}).unwrap();
    assert!(forward(&trained) != forward(&model));
    // Another network's sizes are refused before any episode, naming the field.
    let mut wider = from_base.clone();
    wider.network.mlp1 = vec![20, 10];
    let e =
        train_sarl(&wider, &Config::default(), &tmp.path().join("w"), &mut |_| {}).map(|_| ()).unwrap_err();
    assert!(e.to_string().contains("init") && e.to_string().contains("[network]"), "{e}");
    let mut missing = from_base.clone();
    missing.init = Some(tmp.path().join("no-such-model"));
    let e =
        train_sarl(&missing, &Config::default(), &tmp.path().join("m"), &mut |_| {}).map(|_| ()).unwrap_err();
    assert!(e.to_string().contains("no-such-model"), "{e}");
}
