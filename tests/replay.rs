//! Replays: every row of an `eval` and an `experiment` folder re-simulates to the row's outcome,
//! time and Mean Empowerment exactly; folders whose config, models or files do not fit are refused,
//! by the library and by `gui --replay` before any window.

use std::path::{Path, PathBuf};
use std::process::Command;

use empowernav::config::RobotPolicyKind;
use empowernav::live::LiveModels;
use empowernav::live::replay::{ReplayError, ResultsFolder};

fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models")
}

fn empowernav(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_empowernav")).args(args).output().expect("the binary runs")
}

fn eval_folder(dir: &Path, policy: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(format!("eval-{policy}"));
    let mut args =
        vec!["eval", "--policy", policy, "--episodes", "4", "--threads", "2", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = empowernav(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn replay_all(folder: &ResultsFolder) {
    let m = LiveModels::load(&models_dir());
    folder.check_models(&models_dir(), &[]).unwrap();
    for row in &folder.rows {
        let result = folder.replay(row, &m.models, m.estimator.clone()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(result.summary.outcome.name(), row.outcome);
    }
}

#[test]
fn every_eval_and_experiment_row_replays_exactly() {
    let dir = tempfile::tempdir().unwrap();
    for (policy, extra) in [
        ("sarl", &["--baseline"][..]),
        ("linear", &["--visible", "true"][..]),
        ("orca", &["--no-empowerment"][..]),
    ] {
        let folder = ResultsFolder::load(&eval_folder(dir.path(), policy, extra)).unwrap();
        assert_eq!(folder.rows.len(), 4);
        assert!(folder.rows.iter().all(|r| r.policy.name() == policy));
        if policy == "sarl" {
            assert!(folder.rows.iter().all(|r| r.empowerment_cost.is_some()), "the cost column is read");
            assert_eq!(folder.model_files.len(), 4, "estimator and SARL files are listed");
        }
        replay_all(&folder);
    }

    let m = models_dir();
    let config = dir.path().join("tiny.toml");
    std::fs::write(
        &config,
        format!(
            "policies = [\"orca\", \"sac\", \"linear\"]\nepisodes = 3\ncrowd_sizes = [3]\ncrowd_size_episodes = 1\n\
             example_policy = \"sac\"\nbootstrap_resamples = 100\nthreads = 2\n[models]\nempowerment = \"{}\"\n\
             sarl = \"{}\"\nsac = \"{}\"\n",
            m.join("empowerment").display(),
            m.join("sarl").display(),
            m.join("sac").display()
        ),
    )
    .unwrap();
    let out = dir.path().join("experiment");
    let o = empowernav(&["experiment", "--config", config.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let folder = ResultsFolder::load(&out).unwrap();
    assert_eq!(folder.rows.len(), 3 * 2 * 3, "every policy, setting and case");
    assert!(folder.rows.iter().any(|r| r.visible) && folder.rows.iter().any(|r| !r.visible));
    replay_all(&folder);
    let row = folder.find(Some(RobotPolicyKind::SAC), Some(2), Some(true)).unwrap();
    assert_eq!((row.policy, row.case, row.visible), (RobotPolicyKind::SAC, 2, true));
    assert!(matches!(folder.find(Some(RobotPolicyKind::SARL), None, None), Err(ReplayError::NoRow { .. })));
}

#[test]
fn folders_that_do_not_fit_are_refused_naming_why() {
    let dir = tempfile::tempdir().unwrap();
    let good = eval_folder(dir.path(), "orca", &[]);
    let copy = |name: &str| {
        let d = dir.path().join(name);
        std::fs::create_dir_all(&d).unwrap();
        for f in ["episodes.csv", "steps.csv", "summary.json"] {
            std::fs::copy(good.join(f), d.join(f)).unwrap();
        }
        d
    };
    let m = LiveModels::load(&models_dir());
    let message = |d: &Path| -> String {
        match ResultsFolder::load(d) {
            Err(e) => e.to_string(),
            Ok(f) => match f.check_models(&models_dir(), &[]) {
                Err(e) => e.to_string(),
                Ok(()) => f
                    .rows
                    .iter()
                    .find_map(|r| f.replay(r, &m.models, m.estimator.clone()).err())
                    .map(|e| e.to_string())
                    .unwrap_or_default(),
            },
        }
    };
    assert!(message(&dir.path().join("missing")).contains("no such folder"));
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert!(message(&empty).contains("no summary.json (eval) or run.json (experiment)"));
    // Another simulation config: the re-simulated episodes differ, and the folder does not open.
    let other = copy("other-config");
    let text = std::fs::read_to_string(other.join("summary.json")).unwrap();
    let edited = text.replacen("\"time_limit\": 25.0", "\"time_limit\": 3.0", 1);
    assert_ne!(text, edited, "the summary holds the config");
    std::fs::write(other.join("summary.json"), edited).unwrap();
    let e = message(&other);
    assert!(e.contains("re-simulating orca case") && e.contains("does not open"), "{e}");
    // Other model weights.
    let weights = copy("other-models");
    let text = std::fs::read_to_string(weights.join("summary.json")).unwrap();
    std::fs::write(weights.join("summary.json"), text.replacen("sha256 ", "sha256 0", 1)).unwrap();
    let e = message(&weights);
    assert!(e.contains("made with") && e.contains("model.bpk") && e.contains("--models"), "{e}");
    // A damaged table.
    let damaged = copy("damaged");
    std::fs::write(damaged.join("episodes.csv"), "case,seed\n0,x\n").unwrap();
    assert!(message(&damaged).contains("episodes.csv: no column outcome"));
    let damaged = copy("damaged-2");
    let text = std::fs::read_to_string(damaged.join("episodes.csv")).unwrap();
    std::fs::write(damaged.join("episodes.csv"), text.replacen(",1000,", ",one thousand,", 1)).unwrap();
    assert!(message(&damaged).contains("seed is not a 32-bit integer"), "{}", message(&damaged));

    // The command refuses them before opening a window (exit 2), in any build.
    for (args, needle) in [
        (vec!["gui", "--replay", "/nonexistent/results"], "--replay: /nonexistent/results: no such folder"),
        (vec!["gui", "--replay", other.to_str().unwrap()], "does not open"),
        (vec!["gui", "--replay", good.to_str().unwrap(), "--policy", "sac"], "no episode with policy sac"),
        (
            vec!["gui", "--policy", "teleport"],
            "`teleport` is not a policy: allowed orca, linear, sarl, sac, sarl-walls, sac-walls, sarl-e or onnx:NAME",
        ),
    ] {
        let o = empowernav(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
