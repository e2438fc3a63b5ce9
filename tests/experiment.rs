//! `empowernav experiment` on a tiny config: every output file, valid figures, byte-identical
//! reruns, `--resume`, `stats` agreeing with the experiment's statistics, and bad configs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use empowernav::experiment::ExperimentConfig;
use empowernav::experiment::study::{STAGES, stage_files};

fn empowernav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_empowernav")).args(args).output().expect("the binary should run")
}

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models")
}

fn tiny_config(dir: &Path) -> PathBuf {
    let m = assets();
    let text = format!(
        "policies = [\"orca\", \"sac\", \"sarl\", \"linear\"]\nepisodes = 6\ncrowd_sizes = [5, 20]\n\
         crowd_size_episodes = 3\nexample_case = 1\nthreads = 2\n[models]\nempowerment = \"{}\"\n\
         sarl = \"{}\"\nsac = \"{}\"\n",
        m.join("empowerment").display(),
        m.join("sarl").display(),
        m.join("sac").display()
    );
    let path = dir.join("tiny.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn all_files(config: &ExperimentConfig) -> Vec<String> {
    STAGES.iter().flat_map(|s| stage_files(s, config)).collect()
}

fn run(config: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["experiment", "--config", config.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = empowernav(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_tiny_experiment_writes_every_file_identically_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let config_path = tiny_config(dir.path());
    let config: ExperimentConfig = toml::from_str(&std::fs::read_to_string(&config_path).unwrap()).unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let stdout = run(&config_path, &a, &[]);
    assert!(stdout.contains("experiment done in"), "{stdout}");
    for f in all_files(&config) {
        let bytes = std::fs::read(a.join(&f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(bytes.len() > 100, "{f} is nearly empty");
        if f.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f} is a PNG");
            assert!(bytes.windows(4).any(|w| w == b"IEND"), "{f} is a whole PNG");
        }
        if f.ends_with(".svg") {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains("<svg") && text.trim_end().ends_with("</svg>"), "{f} is an SVG");
            assert!(
                text.contains("<polygon") || text.contains("<polyline") || text.contains("<rect"),
                "{f} draws"
            );
        }
    }
    let episodes = std::fs::read_to_string(a.join("episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 1 + 4 * 6, "a row per policy and episode");
    let crowd = std::fs::read_to_string(a.join("crowd_sizes.csv")).unwrap();
    assert_eq!(crowd.lines().count(), 1 + 4 * 2);
    let report = std::fs::read_to_string(a.join("report.md")).unwrap();
    for needle in ["0.456", "1233.4", "figures/violin_mean_empowerment.png", "Shapiro-Wilk", "tiny.toml"] {
        assert!(report.contains(needle), "report.md mentions {needle}");
    }

    // The same config again, from scratch: the same bytes, tables and figures alike; into another
    // folder too (only report.md, which quotes --out, may differ there).
    let first: Vec<Vec<u8>> = all_files(&config).iter().map(|f| std::fs::read(a.join(f)).unwrap()).collect();
    run(&config_path, &a, &[]);
    run(&config_path, &b, &[]);
    for (f, bytes) in all_files(&config).iter().zip(&first) {
        assert!(std::fs::read(a.join(f)).unwrap() == *bytes, "{f} differs on rerun");
        if f != "report.md" {
            assert!(std::fs::read(b.join(f)).unwrap() == *bytes, "{f} differs in another folder");
        }
    }

    // --resume skips every finished stage; a missing figure reruns only its stage.
    let stdout = run(&config_path, &a, &["--resume"]);
    assert_eq!(stdout.matches("skipped").count(), STAGES.len(), "{stdout}");
    std::fs::remove_file(a.join("figures/violin_mean_empowerment.png")).unwrap();
    let stdout = run(&config_path, &a, &["--resume"]);
    assert_eq!(stdout.matches("skipped").count(), STAGES.len() - 1, "{stdout}");
    assert!(stdout.contains("stage figures") && !stdout.contains("figures      skipped"), "{stdout}");
    assert!(a.join("figures/violin_mean_empowerment.png").is_file());
    // No temporary files are left behind.
    for entry in std::fs::read_dir(a.join("figures")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "left behind: {name}");
    }

    // `stats` on the experiment's CSV gives the experiment's numbers.
    let json = dir.path().join("stats.json");
    let o = empowernav(&[
        "stats",
        a.join("episodes.csv").to_str().unwrap(),
        "--group",
        "policy",
        "--value",
        "mean_empowerment",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("statistics.json")).unwrap()).unwrap();
    let theirs: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in ["shapiro", "kruskal", "dunn"] {
        assert_eq!(ours[key], theirs[key], "{key}");
    }
    assert!(ours["kruskal"]["h"].as_f64().unwrap().is_finite());
}

#[test]
fn bad_experiment_configs_exit_2_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    for (i, (text, message)) in [
        ("episodes = 2\n", "episodes = 2 is out of range"),
        // A config field's message names the field, not a command-line flag.
        (
            "episodes = 1001\n",
            "episodes = 1001 is out of range: allowed 1..=1000 for seeds = \"crowdnav-test\"",
        ),
        ("policies = [\"teleport\"]\n", "unknown variant `teleport`"),
        ("policies = []\n", "policies = [] is out of range"),
        (
            "example_policy = \"sac\"\npolicies = [\"orca\", \"linear\"]\n",
            "example_policy = sac is out of range",
        ),
        // One policy: nothing to compare (it used to run every episode, then fail in statistics).
        ("policies = [\"orca\"]\nexample_policy = \"orca\"\n", "at least 2 of orca, linear, sarl, sac"),
        // A crowd the circle cannot hold (it used to search seeds for minutes).
        ("crowd_sizes = [50]\n", "crowd_sizes = 50 is out of range: allowed at most 20 humans"),
        ("episodes = 10\nexample_case = 10\n", "example_case = 10 is out of range"),
        ("crowd_sizes = [0]\n", "crowd_sizes = 0 is out of range"),
        ("[models]\nsac = \"/nonexistent/sac\"\n", "/nonexistent/sac"),
    ]
    .iter()
    .enumerate()
    {
        let config = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&config, text).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let o =
            empowernav(&["experiment", "--config", config.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text}: {stderr}");
        assert!(stderr.contains(message), "{text}: {stderr}");
        assert!(!out.exists(), "{text}: nothing is written");
    }
}
