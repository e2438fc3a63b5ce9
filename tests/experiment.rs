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
    assert_eq!(episodes.lines().count(), 1 + 2 * 4 * 6, "a row per setting, policy and episode");
    let header: Vec<&str> = episodes.lines().next().unwrap().split(',').collect();
    for column in
        ["policy", "case", "visible", "mean_empowerment", "baseline_mean_empowerment", "empowerment_cost"]
    {
        assert!(header.contains(&column), "episodes.csv has {column}");
    }
    // Every episode has its baseline and cost, and cost = baseline - Mean Empowerment.
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for line in episodes.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |name: &str| cells[col(name)].parse::<f64>().unwrap_or_else(|_| panic!("{name} in {line}"));
        let cost = num("baseline_mean_empowerment") - num("mean_empowerment");
        assert_eq!(num("empowerment_cost"), cost, "{line}");
    }
    assert_eq!(episodes.matches(",true,").count(), 4 * 6, "half the rows are visible");
    let crowd = std::fs::read_to_string(a.join("crowd_sizes.csv")).unwrap();
    assert_eq!(crowd.lines().count(), 1 + 2 * 4 * 2);
    let report = std::fs::read_to_string(a.join("report.md")).unwrap();
    for needle in [
        "0.456",
        "1233.4",
        "figures/violin_mean_empowerment_invisible.png",
        "figures/paired_differences_visible.png",
        "Shapiro-Wilk",
        "tiny.toml",
        "## Invisible robot",
        "## Visible robot",
        "Paired tests on the empowerment cost",
        "Kendall's W",
        "**In words.**",
        "seed 2024",
    ] {
        assert!(report.contains(needle), "report.md mentions {needle}");
    }

    // The same config again, from scratch: the same bytes, tables and figures alike; into another
    // folder too (the report quotes no output folder).
    let first: Vec<Vec<u8>> = all_files(&config).iter().map(|f| std::fs::read(a.join(f)).unwrap()).collect();
    run(&config_path, &a, &[]);
    run(&config_path, &b, &[]);
    for (f, bytes) in all_files(&config).iter().zip(&first) {
        assert!(std::fs::read(a.join(f)).unwrap() == *bytes, "{f} differs on rerun");
        assert!(std::fs::read(b.join(f)).unwrap() == *bytes, "{f} differs in another folder");
    }

    // --resume skips every finished stage; a missing figure reruns its stage and the report after it.
    let stdout = run(&config_path, &a, &["--resume"]);
    assert_eq!(stdout.matches("skipped").count(), STAGES.len(), "{stdout}");
    std::fs::remove_file(a.join("figures/violin_mean_empowerment_visible.png")).unwrap();
    let stdout = run(&config_path, &a, &["--resume"]);
    assert_eq!(stdout.matches("skipped").count(), STAGES.len() - 2, "{stdout}");
    assert!(stdout.contains("stage figures") && !stdout.contains("figures      skipped"), "{stdout}");
    assert!(a.join("figures/violin_mean_empowerment_visible.png").is_file());
    // No temporary files are left behind.
    for entry in std::fs::read_dir(a.join("figures")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "left behind: {name}");
    }

    // `stats` on the experiment's CSV (one setting's rows) gives the experiment's numbers, unpaired
    // and paired: the Friedman statistic of statistics.json is the command's on the same rows.
    let ours: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("statistics.json")).unwrap()).unwrap();
    let csv = a.join("episodes.csv");
    for (setting, visible) in [("invisible", "visible=false"), ("visible", "visible=true")] {
        for value in ["mean_empowerment", "empowerment_cost"] {
            let json = dir.path().join(format!("stats-{setting}-{value}.json"));
            let mut args = vec!["stats", csv.to_str().unwrap(), "--group", "policy", "--value", value];
            args.extend(["--where", visible, "--json", json.to_str().unwrap()]);
            let o = empowernav(&args);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let theirs: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
            assert_eq!(ours[setting][value]["unpaired"], theirs, "{setting} {value} unpaired");
            args.extend(["--block", "case"]);
            let o = empowernav(&args);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let theirs: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
            assert_eq!(ours[setting][value]["paired"], theirs, "{setting} {value} paired");
            let statistic = theirs["friedman"]["statistic"].as_f64().unwrap();
            assert!(statistic.is_finite() && statistic >= 0.0);
        }
    }
    assert!(ours["invisible"]["mean_empowerment"]["unpaired"]["kruskal"]["h"].as_f64().unwrap().is_finite());
    let ci = &ours["visible"]["empowerment_cost"]["paired_differences"];
    for i in 0..4 {
        for j in 0..4 {
            if i != j {
                let (lo, m, hi) = (
                    ci["ci_low"][i][j].as_f64().unwrap(),
                    ci["median"][i][j].as_f64().unwrap(),
                    ci["ci_high"][i][j].as_f64().unwrap(),
                );
                assert!(lo <= m && m <= hi, "the interval holds the median: {lo} {m} {hi}");
                assert_eq!(ci["median"][j][i].as_f64().unwrap(), -m, "antisymmetric");
            }
        }
    }
}

fn try_run(args: &[&str]) -> (Option<i32>, String) {
    let o = empowernav(args);
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn three_shards_merged_equal_one_run_byte_for_byte_and_bad_slices_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let config_path = tiny_config(dir.path());
    let config: ExperimentConfig = toml::from_str(&std::fs::read_to_string(&config_path).unwrap()).unwrap();
    let whole = dir.path().join("whole");
    run(&config_path, &whole, &[]);
    let shards: Vec<PathBuf> = (1..=3).map(|i| dir.path().join(format!("shard{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        // Slices on machines of other sizes merge: the threads are not part of the fingerprint.
        let threads = (i + 1).to_string();
        let stdout = run(&config_path, d, &["--shard", &format!("{}/3", i + 1), "--threads", &threads]);
        assert!(stdout.contains(&format!("shard {}/3 done", i + 1)), "{stdout}");
        assert!(!d.join("episodes.csv").exists(), "a shard writes only its slice");
    }
    let merged = dir.path().join("merged");
    let s: Vec<&str> = shards.iter().map(|p| p.to_str().unwrap()).collect();
    // Any order of the slices.
    let o = empowernav(&["experiment", "merge", s[2], s[0], s[1], "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut files = all_files(&config);
    files.push("stages.json".into());
    for f in &files {
        let (a, b) = (std::fs::read(whole.join(f)).unwrap(), std::fs::read(merged.join(f)).unwrap());
        assert!(a == b, "{f}: the merged folder differs from the single run");
    }
    // The merged folder is whole: --resume there skips every stage.
    let stdout = run(&config_path, &merged, &["--resume"]);
    assert_eq!(stdout.matches("skipped").count(), STAGES.len(), "{stdout}");

    let out = dir.path().join("bad-merge");
    let o = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec![s[0], s[2]], "shard 2/3 missing"),
        (vec![s[0], s[1], s[1], s[2]], "are both shard 2/3"),
        (vec![s[0], "/nonexistent/slice", s[2]], "/nonexistent/slice: no such folder"),
    ];
    for (slices, message) in cases {
        let mut args = vec!["experiment", "merge"];
        args.extend(slices);
        args.extend(["--out", o]);
        let (code, stderr) = try_run(&args);
        assert_eq!(code, Some(2), "{message}: {stderr}");
        assert!(stderr.contains(message), "{message}: {stderr}");
        assert!(!out.join("report.md").exists(), "{message}: nothing is written");
    }
    // A slice of another config (one more episode) is foreign.
    let other = dir.path().join("other.toml");
    std::fs::write(
        &other,
        std::fs::read_to_string(&config_path).unwrap().replace("episodes = 6", "episodes = 7"),
    )
    .unwrap();
    let foreign = dir.path().join("foreign");
    run(&other, &foreign, &["--shard", "2/3"]);
    let (code, stderr) = try_run(&["experiment", "merge", s[0], foreign.to_str().unwrap(), s[2], "--out", o]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("foreign") && stderr.contains("another experiment"), "{stderr}");
    // A damaged slice: its checksums no longer match.
    let records = shards[1].join("records.jsonl");
    let text = std::fs::read_to_string(&records).unwrap();
    std::fs::write(&records, text.replacen("\"case\":", "\"case\": ", 1)).unwrap();
    let (code, stderr) = try_run(&["experiment", "merge", s[0], s[1], s[2], "--out", o]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("shard2: not a whole slice"), "{stderr}");

    // A Slurm task's core count that is not one is named, before any work.
    let o = Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(["experiment", "--config", config_path.to_str().unwrap(), "--out", s[0], "--shard", "1/3"])
        .env("SLURM_CPUS_PER_TASK", "four")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && stderr.contains("SLURM_CPUS_PER_TASK=\"four\""), "{stderr}");
    // Bad --shard values, before any work.
    for (shard, message) in [("0/3", "1 <= I <= N"), ("4/3", "1 <= I <= N"), ("13/13", "at most 12 shards")] {
        let d = dir.path().join("never");
        let (code, stderr) = try_run(&[
            "experiment",
            "--config",
            config_path.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "--shard",
            shard,
        ]);
        assert_eq!(code, Some(2), "{shard}: {stderr}");
        assert!(stderr.contains(message), "{shard}: {stderr}");
        assert!(!d.join("slice.json").exists());
    }
    // A slice is written whole at its end: there is nothing to resume.
    let (code, stderr) = try_run(&["experiment", "--out", s[0], "--shard", "1/3", "--resume"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("cannot be used with"), "{stderr}");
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
        (
            "policies = [\"teleport\"]\n",
            "`teleport` is not a policy: allowed orca, linear, sarl, sac, sarl-walls, sac-walls, sarl-e or onnx:NAME",
        ),
        ("policies = []\n", "policies = [] is out of range"),
        (
            "example_policy = \"sac\"\npolicies = [\"orca\", \"linear\", \"sarl\"]\n",
            "example_policy = sac is out of range",
        ),
        // One policy: nothing to compare (it used to run every episode, then fail in statistics).
        (
            "policies = [\"orca\"]\nexample_policy = \"orca\"\n",
            "at least 3 of orca, linear, sarl, sac, sarl-walls, sac-walls",
        ),
        // Two: Friedman's test needs three.
        ("policies = [\"orca\", \"sarl\"]\nexample_policy = \"orca\"\n", "at least 3 of orca"),
        ("visible = []\n", "visible = [] is out of range"),
        ("visible = [true, true]\n", "each setting once"),
        ("bootstrap_resamples = 5\n", "bootstrap_resamples = 5 is out of range"),
        ("zero_method = \"drop\"\n", "unknown variant `drop`"),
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

/// `scenarios = [...]`: the whole study per scenario (each folder the single-scenario run of it),
/// a report across them, and two shards merged equal to one run.
#[test]
fn an_experiment_over_scenarios_runs_each_and_its_shards_merge_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let m = assets();
    let text = format!(
        "scenarios = [\"doorway\", \"hallway\"]\npolicies = [\"orca\", \"sarl\", \"linear\"]\nepisodes = 4\n\
         crowd_sizes = [5]\ncrowd_size_episodes = 3\nthreads = 2\nbootstrap_resamples = 200\n\
         [models]\nempowerment = \"{}\"\nsarl = \"{}\"\n",
        m.join("empowerment").display(),
        m.join("sarl").display(),
    );
    let config = dir.path().join("scenarios.toml");
    std::fs::write(&config, text).unwrap();
    let whole = dir.path().join("whole");
    run(&config, &whole, &[]);
    let report = std::fs::read_to_string(whole.join("report.md")).unwrap();
    for (name, full) in [("doorway", "narrow_doorway"), ("hallway", "narrow_hallway")] {
        assert!(report.contains(&format!("## {full} ([report]({name}/report.md))")), "{report}");
        assert!(
            whole.join(name).join("report.md").is_file()
                && whole.join(name).join("statistics.json").is_file()
        );
        let run_json = std::fs::read_to_string(whole.join(name).join("run.json")).unwrap();
        assert!(run_json.contains(&format!("\"scenario\": \"{full}\"")), "{name}: its own scenario");
    }
    assert!(
        report.contains("invisible robot, the empowerment cost: Friedman across policies, p = "),
        "{report}"
    );
    assert!(report.contains("| sarl | false |"), "{report}");
    // Two shards and a merge give the same files.
    let shards: Vec<PathBuf> = (1..=2).map(|i| dir.path().join(format!("shard{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        run(&config, d, &["--shard", &format!("{}/2", i + 1)]);
    }
    let merged = dir.path().join("merged");
    let o = empowernav(&[
        "experiment",
        "merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let parsed: ExperimentConfig = toml::from_str(&std::fs::read_to_string(&config).unwrap()).unwrap();
    for name in ["doorway", "hallway"] {
        let sub = empowernav::experiment::study::scenarios::per_scenario(&parsed)
            .into_iter()
            .find(|(k, _)| k.short_name() == name)
            .unwrap()
            .1;
        for f in all_files(&sub) {
            let (a, b) = (
                std::fs::read(whole.join(name).join(&f)).unwrap(),
                std::fs::read(merged.join(name).join(&f)).unwrap(),
            );
            assert!(a == b, "{name}/{f}: the merge differs from the single run");
        }
    }
    assert_eq!(
        std::fs::read(whole.join("report.md")).unwrap(),
        std::fs::read(merged.join("report.md")).unwrap()
    );
    // A single run's folder is not a run over scenarios' (and the other way round).
    let o = empowernav(&[
        "experiment",
        "--config",
        config.to_str().unwrap(),
        "--out",
        whole.join("doorway").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("holds experiment results"), "{e}");
    let o = empowernav(&[
        "experiment",
        "--out",
        whole.to_str().unwrap(),
        "--config",
        tiny_config(dir.path()).to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && e.contains("holds scenarios results"), "{e}");
}
