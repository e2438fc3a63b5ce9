//! The cases a hostile user found (issue "Nothing silently wrong"), each at the level it was found:
//! damaged model folders, unchecked training configs, work started before input was checked,
//! results files that could be mixed or hold non-finite numbers, panics on damaged stage files.
//! Exit codes as the README promises: 0 done, 1 a run failed, 2 bad input, nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn empowernav_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(args)
        .current_dir(dir)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the binary should run")
}

fn empowernav(args: &[&str]) -> Output {
    empowernav_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models")
}

/// A copy of a shipped model folder to damage.
fn copy_model(name: &str, to: &Path) -> PathBuf {
    let dir = to.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    for entry in std::fs::read_dir(models().join(name)).unwrap() {
        let path = entry.unwrap().path();
        if path.is_file() {
            std::fs::copy(&path, dir.join(path.file_name().unwrap())).unwrap();
        }
    }
    dir
}

/// (eval flag selecting the model, folder name, weights file, extra eval flags); `--model NAME=`
/// takes the folder after its `=`.
const MODELS: [(&str, &str, &str, &[&str]); 3] = [
    ("--model sac=", "sac", "actor.bpk", &["--policy", "sac", "--no-empowerment"]),
    ("--model sarl=", "sarl", "model.bpk", &["--policy", "sarl", "--no-empowerment"]),
    ("--empowerment-model", "empowerment", "model.bpk", &["--policy", "orca"]),
];

/// `flag` and `folder` as eval's arguments: `--model NAME=DIR` or `--empowerment-model DIR`.
fn model_args(flag: &str, folder: &Path) -> Vec<String> {
    match flag.strip_prefix("--model ") {
        Some(name) => vec!["--model".into(), format!("{name}{}", folder.display())],
        None => vec![flag.into(), folder.display().to_string()],
    }
}

#[test]
fn damaged_weights_are_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for (flag, name, weights, extra) in MODELS {
        for damage in ["0xFF block", "one bit"] {
            let folder = copy_model(name, &dir.path().join(damage.replace(' ', "_")));
            let path = folder.join(weights);
            let mut bytes = std::fs::read(&path).unwrap();
            let middle = bytes.len() / 2;
            match damage {
                "0xFF block" => bytes[middle..middle + 256].fill(0xFF),
                _ => bytes[middle] ^= 0x10,
            }
            std::fs::write(&path, &bytes).unwrap();
            let out = dir.path().join(format!("out-{name}"));
            let model = model_args(flag, &folder);
            let mut args = vec!["eval", "--episodes", "3"];
            args.extend(model.iter().map(String::as_str));
            args.extend_from_slice(extra);
            args.extend(["--out", out.to_str().unwrap()]);
            let o = empowernav(&args);
            assert_eq!(o.status.code(), Some(2), "{name} ({damage}): {}", stderr(&o));
            assert!(stderr(&o).contains(weights) && stderr(&o).contains("damaged"), "{name}: {}", stderr(&o));
            assert!(!out.exists(), "{name}: nothing is written");
        }
    }
}

#[test]
fn weights_with_a_nan_are_refused_even_with_matching_checksums() {
    let dir = tempfile::tempdir().unwrap();
    let folder = copy_model("sac", dir.path());
    let path = folder.join("actor.bpk");
    let mut bytes = std::fs::read(&path).unwrap();
    // The tensors' data is the file's tail: NaN over a stretch of it.
    let n = bytes.len();
    for chunk in bytes[n - 4096..n - 64].chunks_exact_mut(4) {
        chunk.copy_from_slice(&f32::NAN.to_le_bytes());
    }
    std::fs::write(&path, &bytes).unwrap();
    let config = std::fs::read(folder.join("config.toml")).unwrap();
    let sums = format!(
        "{}  actor.bpk\n{}  config.toml\n",
        empowernav::store::sha256_hex(&bytes),
        empowernav::store::sha256_hex(&config)
    );
    std::fs::write(folder.join("SHA256SUMS"), sums).unwrap();
    let err = empowernav::policy::sac::load_sac(&folder).unwrap_err().to_string();
    assert!(err.contains("NaN or infinite"), "{err}");
}

#[test]
fn a_model_folder_without_checksums_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let folder = copy_model("sac", dir.path());
    std::fs::remove_file(folder.join("SHA256SUMS")).unwrap();
    let err = empowernav::policy::sac::load_sac(&folder).unwrap_err().to_string();
    assert!(err.contains("SHA256SUMS"), "{err}");
}

#[test]
fn training_configs_are_checked_in_full_before_training() {
    let dir = tempfile::tempdir().unwrap();
    for (what, text, message) in [
        ("sarl", "[reinforcement]\nepsilon_start = 5.0\n", "reinforcement.epsilon_start = 5 is out of range"),
        (
            "sarl",
            "humans = 3\nhumans_min = 4\n",
            "humans_min = 4 is out of range: allowed an integer in 0..=3",
        ),
        ("sac", "[rewards]\nsuccess = nan\n", "rewards.success = NaN is out of range"),
        ("sac", "[rewards]\ngoal_distance = -inf\n", "rewards.goal_distance = -inf is out of range"),
    ] {
        let config = dir.path().join(format!("{what}.toml"));
        std::fs::write(&config, text).unwrap();
        let out = dir.path().join(format!("model-{what}"));
        let o = empowernav(&[
            "train",
            what,
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{text}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{text}: {}", stderr(&o));
        assert!(!out.exists(), "{text}: nothing is written");
    }
}

#[test]
fn outside_the_repository_the_default_job_says_what_it_needs() {
    let dir = tempfile::tempdir().unwrap();
    let o = empowernav_in(dir.path(), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("no assets/configs/paper.toml under"), "{err}");
    assert!(err.contains("run `empowernav` from the EmpowerNav repository's folder"), "{err}");
}

#[test]
fn a_run_writes_its_files_as_one_set_and_clears_stale_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    std::fs::create_dir_all(&out).unwrap();
    // What a run killed in its final writes left: a temporary of a process that is gone.
    let stale = out.join(".steps.csv.tmp-4194000");
    std::fs::write(&stale, "half").unwrap();
    let o = empowernav(&["eval", "--episodes", "3", "--no-empowerment", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stale.exists(), "the stale temporary is removed");
    let names = ["episodes.csv", "steps.csv", "summary.json"];
    empowernav::store::verify_set(&out, &names).expect("the set and its checksums agree");
    // A file from another run in the folder is told apart.
    let other = dir.path().join("other");
    let o = empowernav(&["eval", "--episodes", "4", "--no-empowerment", "--out", other.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::copy(other.join("episodes.csv"), out.join("episodes.csv")).unwrap();
    let err = empowernav::store::verify_set(&out, &names).unwrap_err().to_string();
    assert!(err.contains("episodes.csv"), "{err}");
}

#[test]
fn resume_over_a_damaged_stage_file_is_refused_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let m = models();
    let config = dir.path().join("tiny.toml");
    std::fs::write(
        &config,
        format!(
            "policies = [\"orca\", \"linear\", \"sac\"]\nepisodes = 4\ncrowd_sizes = [3]\ncrowd_size_episodes = 3\n\
             threads = 2\n[models]\nempowerment = \"{}\"\nsarl = \"{}\"\nsac = \"{}\"\n",
            m.join("empowerment").display(),
            m.join("sarl").display(),
            m.join("sac").display()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let args = ["experiment", "--config", config.to_str().unwrap(), "--out", out.to_str().unwrap()];
    let o = empowernav(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A foreign example_episode.csv, and a figure missing: --resume once redid only the figures
    // stage, which read the damaged file (this panicked). Now the file's SHA-256 is not the one its
    // stage recorded, so that stage and every later one run again, and the file is whole again.
    let example = std::fs::read(out.join("example_episode.csv")).unwrap();
    std::fs::write(out.join("example_episode.csv"), "a,b\n").unwrap();
    std::fs::remove_file(out.join("figures/example_episode_invisible.png")).unwrap();
    let mut resume = args.to_vec();
    resume.push("--resume");
    let o = empowernav(&resume);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("stage episodes runs again: example_episode.csv is not the file"), "{err}");
    assert_eq!(std::fs::read(out.join("example_episode.csv")).unwrap(), example);
    assert!(out.join("figures/example_episode_invisible.png").is_file());
    // Rerun without --resume: everything is redone, and the run ends well.
    let o = empowernav(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn empty_or_non_finite_triples_are_refused_naming_the_data() {
    use empowernav::empowerment::data::Triples;
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    std::fs::create_dir_all(&data).unwrap();
    Triples::new(48).save(&data.join("triples.bin")).unwrap();
    let out = dir.path().join("model");
    let o = empowernav(&[
        "empowerment",
        "train",
        "--data",
        data.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--data") && stderr(&o).contains("no triples"), "{}", stderr(&o));
    assert!(!out.exists());

    let mut triples = Triples::new(48);
    triples.push(&[f32::NAN; 48], [0.0, 0.0], &[0.0; 48], 1.0);
    triples.save(&data.join("triples.bin")).unwrap();
    let err = Triples::load(&data.join("triples.bin")).unwrap_err().to_string();
    assert!(err.contains("NaN"), "{err}");
}

#[test]
fn absurd_scenes_and_bench_durations_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scene: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/orca/02_circle_5.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let mut far = scene.clone();
    far["agents"][0]["position"] = serde_json::json!([1e300, 1e300]);
    let path = dir.path().join("far.json");
    std::fs::write(&path, far.to_string()).unwrap();
    let out = dir.path().join("ours.json");
    let o = empowernav(&["orca-replay", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("agents[0].position = 1e300 is out of range"), "{}", stderr(&o));
    assert!(!out.exists());

    for (seconds, shown) in [("0", "0"), ("nan", "NaN"), ("-1", "-1"), ("1e9", "1000000000")] {
        let o = empowernav(&["bench", "--seconds", seconds]);
        assert_eq!(o.status.code(), Some(2), "--seconds {seconds}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("--seconds {shown} is out of range")), "{}", stderr(&o));
    }
}
