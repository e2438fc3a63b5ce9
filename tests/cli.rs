//! The command line: bad input is refused with exit code 2 and no files; results are deterministic.

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn empowernav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_empowernav")).args(args).output().expect("the binary should run")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn bad_configs_exit_2_naming_the_field_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("[scenario]\nhumans = -1\n", "scenario.humans = -1 is out of range: allowed an integer in 0..=50"),
        ("[env]\ntime_step = 0\n", "env.time_step = 0 is out of range: allowed a number in (0, 1]"),
        ("[humans]\nradius = nan\n", "humans.radius = NaN is out of range: allowed a number in (0, 2]"),
        ("[robot]\nvisibel = true\n", "unknown field `visibel`"),
    ];
    for (i, (text, message)) in cases.iter().enumerate() {
        let config = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&config, text).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let o = empowernav(&[
            "eval",
            "--config",
            config.to_str().unwrap(),
            "--episodes",
            "3",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{text}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{text}: {}", stderr(&o));
        assert!(!out.exists(), "{text}: no output folder may be written");
    }
}

#[test]
fn a_bad_output_folder_or_thread_count_is_refused_before_any_episode_runs() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a_file");
    std::fs::write(&file, "x").unwrap();
    let under_file = file.join("sub");
    for (args, message) in [
        (vec!["--out", file.to_str().unwrap()], "exists and is not a folder"),
        (vec!["--out", under_file.to_str().unwrap()], "--out: "),
        (vec!["--out", "/proc/empowernav"], "--out: "),
        (vec!["--threads", "100000"], "--threads 100000 is out of range: allowed 1..=1024"),
        (vec!["--threads", "0"], "--threads 0 is out of range: allowed 1..=1024"),
    ] {
        // A refusal comes before the 1000 episodes (and the "N episodes in ..." line).
        let mut all = vec!["eval", "--episodes", "1000"];
        all.extend(&args);
        let o = empowernav(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("episodes in"), "{args:?}: no episode may run: {}", stderr(&o));
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x", "the file is left alone");
}

#[test]
fn no_results_file_holds_a_non_finite_number() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("alone");
    let o = empowernav(&["eval", "--humans", "0", "--episodes", "3", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let min_gap = header.iter().position(|c| *c == "min_gap").unwrap();
    for row in csv.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[min_gap], "", "no human, no gap: an empty cell, not inf: {row}");
        for cell in cells {
            assert!(!["inf", "-inf", "NaN"].contains(&cell), "{row}");
        }
    }
}

#[test]
fn bad_flags_exit_2() {
    for (args, message) in [
        (&["eval", "--humans", "-1"][..], "--humans -1 is out of range: allowed 0..=50"),
        (&["eval", "--humans", "51"][..], "--humans 51 is out of range"),
        (&["eval", "--episodes", "0"][..], "--episodes 0 is out of range"),
        (&["eval", "--episodes", "1001"][..], "does not fit --seeds crowdnav-test"),
        (&["eval", "--seeds", "banana"][..], "--seeds banana"),
        (&["eval", "--policy", "teleport"][..], "invalid value 'teleport'"),
        (&["orca-replay", "/nonexistent.json", "--out", "/tmp/x.json"][..], "cannot read /nonexistent.json"),
        // The visualiser's link and scene file are checked before any window opens.
        (
            &["gui", "--link", "?humans=NaN&policy=sarl"][..],
            "--link: ignored humans=\"NaN\": allowed a whole number 0..=30",
        ),
        (&["gui", "--link", "?teleport=1"][..], "ignored unknown field \"teleport\""),
        (
            &["gui", "--policy", "onnx:/nonexistent/mine.onnx"][..],
            "the ONNX policy (--policy onnx:PATH): cannot read /nonexistent/mine.onnx",
        ),
        (&["gui", "--policy", "onnx:"][..], "needs the ONNX file's path"),
        (&["gui", "--scene", "/nonexistent/scene.json"][..], "--scene: cannot read /nonexistent/scene.json"),
    ] {
        let o = empowernav(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_crowd_that_cannot_be_placed_is_an_error_not_a_hang() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = empowernav(&["eval", "--humans", "50", "--episodes", "2", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("could not be placed in circle_crossing"), "{}", stderr(&o));
    assert!(stderr(&o).contains("seed 1000, case 0"), "{}", stderr(&o));
    assert!(!out.exists());
}

fn eval_files(dir: &Path, threads: &str) -> Vec<Vec<u8>> {
    let o = empowernav(&[
        "eval",
        "--policy",
        "orca",
        "--humans",
        "10",
        "--episodes",
        "30",
        "--seeds",
        "train",
        "--threads",
        threads,
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    ["episodes.csv", "steps.csv", "summary.json"]
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .collect()
}

#[test]
fn eval_writes_identical_files_for_1_and_2_threads() {
    let dir = tempfile::tempdir().unwrap();
    let one = eval_files(&dir.path().join("one"), "1");
    let two = eval_files(&dir.path().join("two"), "2");
    assert_eq!(one, two);
    let episodes = String::from_utf8(one[0].clone()).unwrap();
    let header: Vec<&str> = episodes.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[..3], ["case", "seed", "outcome"]);
    assert_eq!(episodes.lines().count(), 31);
    let summary: serde_json::Value = serde_json::from_slice(&one[2]).unwrap();
    for key in
        ["success_rate", "collision_rate", "timeout_rate", "nav_time", "total_reward", "danger_frequency"]
    {
        assert!(summary[key].is_number(), "summary.json lacks {key}");
    }
    let rates = ["success_rate", "collision_rate", "timeout_rate"].map(|k| summary[k].as_f64().unwrap());
    assert!((rates.iter().sum::<f64>() - 1.0).abs() < 1e-12);
}

#[test]
fn eval_prints_crowdnavs_summary_lines() {
    let o = empowernav(&["eval", "--policy", "linear", "--visible", "true", "--episodes", "500"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(
            "TEST  has success rate: 0.98, collision rate: 0.02, nav time: 7.75, total reward: 0.3630"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("Frequency of being in danger: 0.26"), "{stdout}");
}

#[test]
fn orca_replay_writes_our_trajectory_in_the_reference_schema() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::reference_dir().join("orca/08_obstacle_square.json");
    let out = dir.path().join("replay.json");
    let o = empowernav(&["orca-replay", scene.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ours: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    let reference: serde_json::Value = serde_json::from_slice(&std::fs::read(&scene).unwrap()).unwrap();
    assert_eq!(ours["format"], "orca_ref_v1");
    assert_eq!(ours["num_steps"], reference["num_steps"]);
    let steps = ours["steps"].as_array().unwrap();
    for (o, r) in steps.iter().zip(reference["steps"].as_array().unwrap()) {
        for (p, q) in o["positions"].as_array().unwrap().iter().zip(r["positions"].as_array().unwrap()) {
            for k in 0..2 {
                assert!((p[k].as_f64().unwrap() - q[k].as_f64().unwrap()).abs() < 1e-4);
            }
        }
    }
}

#[test]
fn stats_runs_the_three_tests_on_a_csv_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    // Written by eval, read back by stats: the same numbers as the library computes.
    let csv = dir.path().join("data.csv");
    let groups = [("orca", [1.0, 2.5, 3.1, 2.2, 1.9]), ("linear", [0.5, 0.7, 1.2, 0.3, 0.9])];
    let mut text = String::from("policy,mean_empowerment\n");
    for (g, values) in &groups {
        for v in values {
            text += &format!("{g},{v}\n");
        }
    }
    std::fs::write(&csv, &text).unwrap();
    let json = dir.path().join("out.json");
    let o = empowernav(&[
        "stats",
        csv.to_str().unwrap(),
        "--group",
        "policy",
        "--value",
        "mean_empowerment",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let values: Vec<Vec<f64>> = groups.iter().map(|(_, v)| v.to_vec()).collect();
    let kruskal = empowernav::stats::kruskal(&values);
    assert_eq!(out["kruskal"]["h"].as_f64().unwrap(), kruskal.h);
    assert_eq!(
        out["shapiro"]["orca"]["w"].as_f64().unwrap(),
        empowernav::stats::shapiro(&values[0]).unwrap().w
    );
    assert_eq!(out["dunn"]["holm"]["groups"], serde_json::json!(["orca", "linear"]));

    for (text, message) in [
        ("policy,x\norca,1\n", "column `mean_empowerment` is not in the CSV header"),
        (
            "policy,mean_empowerment\norca,1\norca,2\norca,abc\nlinear,1\n",
            "holds `abc`, which is not a number",
        ),
        (
            "policy,mean_empowerment\norca,1\norca,2\norca,3\nlinear,1\nlinear,2\n",
            "group `linear` has 2 values",
        ),
        (
            "policy,mean_empowerment\na,2\na,2\na,2\nb,2\nb,2\nb,2\nc,2\nc,2\nc,2\n",
            "every value of `mean_empowerment` is 2",
        ),
    ] {
        std::fs::write(&csv, text).unwrap();
        let o =
            empowernav(&["stats", csv.to_str().unwrap(), "--group", "policy", "--value", "mean_empowerment"]);
        assert_eq!(o.status.code(), Some(2), "{text}");
        assert!(stderr(&o).contains(message), "{text}: {}", stderr(&o));
    }
}

#[test]
fn stats_with_blocks_runs_the_paired_tests_and_refuses_broken_designs() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("paired.csv");
    // 12 seeds (blocks) x 3 policies, rows shuffled by policy: the blocks are matched by name.
    let value = |case: usize, p: usize| ((case * 7 + p * 3) % 11) as f64 / 10.0 + p as f64 * 0.2;
    let mut text = String::from("policy,case,mean_empowerment\n");
    for (p, name) in ["orca", "sac", "sarl"].iter().enumerate() {
        for case in 0..12 {
            text += &format!("{name},{case},{}\n", value(case, p));
        }
    }
    std::fs::write(&csv, &text).unwrap();
    let json = dir.path().join("paired.json");
    let args = |csv: &Path| {
        vec![
            "stats".to_string(),
            csv.display().to_string(),
            "--group".into(),
            "policy".into(),
            "--value".into(),
            "mean_empowerment".into(),
            "--block".into(),
            "case".into(),
        ]
    };
    let mut with_json = args(&csv);
    with_json.extend(["--json".into(), json.display().to_string(), "--zero-method".into(), "pratt".into()]);
    let o = empowernav(&with_json.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let out: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows: Vec<Vec<f64>> = (0..12).map(|case| (0..3).map(|p| value(case, p)).collect()).collect();
    let friedman = empowernav::stats::friedman(&rows).unwrap();
    assert_eq!(out["friedman"]["statistic"].as_f64().unwrap(), friedman.statistic);
    assert_eq!(out["friedman"]["kendall_w"].as_f64().unwrap(), friedman.kendall_w);
    assert_eq!(out["nemenyi"]["groups"], serde_json::json!(["orca", "sac", "sarl"]));
    let column = |p: usize| rows.iter().map(|r| r[p]).collect::<Vec<_>>();
    let w = empowernav::stats::wilcoxon(
        &column(0),
        &column(2),
        empowernav::stats::ZeroMethod::Pratt,
        empowernav::stats::WilcoxonMethod::Auto,
    )
    .unwrap();
    assert_eq!(out["wilcoxon"]["p"][0][2].as_f64().unwrap(), w.p);
    assert_eq!(out["wilcoxon"]["rank_biserial"][0][2].as_f64().unwrap(), w.rank_biserial);
    assert_eq!(out["wilcoxon"]["rank_biserial"][2][0].as_f64().unwrap(), -w.rank_biserial);
    assert!(out["wilcoxon"]["statistic"][1][1].is_null());

    let header = "policy,case,mean_empowerment\n";
    for (body, message) in [
        ("orca,0,1\norca,1,2\n", "1 group in column `policy`: the paired tests compare at least 2"),
        ("orca,0,1\nsac,0,2\nsarl,0,3\norca,1,1\nsac,1,2\n", "block `1` has no row of group `sarl`"),
        ("orca,0,1\nsac,0,2\nsarl,0,3\nsac,0,4\n", "block `0` has a second row of group `sac`"),
        ("", "no rows"),
        ("orca,0,1\nsac,0,1\nsarl,0,1\n", "every value of `mean_empowerment` is 1"),
    ] {
        std::fs::write(&csv, format!("{header}{body}")).unwrap();
        let o = empowernav(&args(&csv).iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(o.status.code(), Some(2), "{body}");
        assert!(stderr(&o).contains(message), "{body}: {}", stderr(&o));
    }
    // --where keeps one setting's rows: the paired tests of a two-setting file, and its errors.
    let header = "policy,case,visible,mean_empowerment\n";
    let mut body = String::new();
    for case in 0..12 {
        for (p, name) in ["orca", "sac", "sarl"].iter().enumerate() {
            body += &format!(
                "{name},{case},false,{}\n{name},{case},true,{}\n",
                value(case, p),
                10.0 - value(case, p)
            );
        }
    }
    std::fs::write(&csv, format!("{header}{body}")).unwrap();
    let run = |extra: &[&str]| {
        let mut a = args(&csv);
        a.extend(extra.iter().map(|s| s.to_string()));
        empowernav(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2), "both settings' rows in one block design");
    assert!(stderr(&o).contains("has a second row"), "{}", stderr(&o));
    let o = run(&["--where", "visible=false", "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let kept: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(
        kept["friedman"]["statistic"].as_f64().unwrap(),
        friedman.statistic,
        "the same rows as before"
    );
    for (filter, message) in [
        ("visible=maybe", "no row has visible = maybe"),
        ("colour=red", "column `colour` is not in the CSV header"),
        ("visible", "expected COLUMN=VALUE"),
    ] {
        let o = run(&["--where", filter]);
        assert_eq!(o.status.code(), Some(2), "{filter}");
        assert!(stderr(&o).contains(message), "{filter}: {}", stderr(&o));
    }
}

#[test]
fn the_baseline_is_the_same_crowd_without_the_robot() {
    // Invisible robot: the humans move as if it were not there, so a human's empowerment differs
    // from the no-robot world's only while the robot is inside its occupancy map.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = empowernav(&[
        "eval",
        "--policy",
        "linear",
        "--episodes",
        "6",
        "--baseline",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let steps = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    let mut lines = steps.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (e, b, gap) = (col("empowerment"), col("baseline_empowerment"), col("gap"));
    let (mut far, mut near_differ) = (0, 0);
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let (with, without): (f32, f32) = (cells[e].parse().unwrap(), cells[b].parse().unwrap());
        // 4 x 4 cells of 1 m: nothing farther than 2.9 m from the human's centre is in its map.
        if cells[gap].parse::<f64>().unwrap() > 3.0 {
            assert_eq!(with, without, "{line}: the robot is out of this human's map");
            far += 1;
        } else if with != without {
            near_differ += 1;
        }
    }
    assert!(far > 100 && near_differ > 0, "far {far}, near and different {near_differ}");

    let episodes = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let mut lines = episodes.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |name: &str| cells[col(name)].parse::<f64>().unwrap();
        assert_eq!(cells[col("visible")], "false");
        let cost = num("baseline_mean_empowerment") - num("mean_empowerment");
        assert!((num("empowerment_cost") - cost).abs() < 1e-12, "{line}");
    }

    let o = empowernav(&["eval", "--episodes", "2", "--baseline", "--no-empowerment"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--baseline"), "{}", stderr(&o));
}
