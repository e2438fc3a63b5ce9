//! Results folders under hostile use (issue "Nothing silently wrong, again", items 5, 8, 9, 12,
//! 13, 18, 24-27): `--resume` over files that are not its stages', merges of edited slices (with
//! their checksums recomputed), output paths that are not regular files, two writers at once,
//! folders of another kind of results, stale temporaries of killed runs.

mod common;
use common::empowernav;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Three fast policies (the shipped ONNX example among them), three seeds, one crowd size, the
/// paper's estimator only.
fn tiny(dir: &Path) -> PathBuf {
    let m = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/empowerment");
    let text = format!(
        "policies = [\"orca\", \"linear\", \"onnx:assets/models/onnx/straight-up.onnx\"]\nepisodes = 3\ncrowd_sizes = [5]\ncrowd_size_episodes = 1\n\
         example_case = 0\nthreads = 2\nmeasures = [\"paper\"]\n[models]\nempowerment = \"{}\"\n",
        m.display()
    );
    let path = dir.join("tiny.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `stats CSV --group g --value v --json OUT`.
fn stats_json<'a>(csv: &'a Path, out: &'a Path) -> Vec<&'a str> {
    vec!["stats", csv.to_str().unwrap(), "--group", "g", "--value", "v", "--json", out.to_str().unwrap()]
}

fn experiment(config: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["experiment", "--config", config.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend(extra);
    empowernav(&args)
}

/// Rewrites `SHA256SUMS` of a slice folder for its files as they are now (a careful forger).
fn reseal(dir: &Path) {
    let mut sums = String::new();
    for name in ["slice.json", "records.jsonl"] {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        sums += &format!("{}  {name}\n", empowernav::store::sha256_hex(&bytes));
    }
    std::fs::write(dir.join("SHA256SUMS"), sums).unwrap();
}

/// A copy of slice folder `from` as `to`, with `edit` applied to (slice.json, records.jsonl).
fn forged(from: &Path, to: &Path, edit: impl Fn(&mut serde_json::Value, &mut String)) -> PathBuf {
    std::fs::create_dir_all(to).unwrap();
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(from.join("slice.json")).unwrap()).unwrap();
    let mut records = std::fs::read_to_string(from.join("records.jsonl")).unwrap();
    edit(&mut meta, &mut records);
    std::fs::write(to.join("slice.json"), serde_json::to_string_pretty(&meta).unwrap()).unwrap();
    std::fs::write(to.join("records.jsonl"), records).unwrap();
    reseal(to);
    to.to_path_buf()
}

#[test]
fn resume_trusts_a_stage_only_while_its_files_are_the_ones_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let config = tiny(dir.path());
    let out = dir.path().join("run");
    assert!(experiment(&config, &out, &[]).status.success());
    let episodes = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    // An eval into the finished experiment folder is refused: it would mix two result sets.
    let o = empowernav(&["eval", "--policy", "orca", "--episodes", "3", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds experiment results"), "{}", stderr(&o));
    // A stage file replaced by hand: --resume reruns that stage (and those after), saying why.
    std::fs::write(out.join("episodes.csv"), "policy,case\norca,0\n").unwrap();
    // A killed run's temporaries (a process id that cannot be alive).
    for t in [out.join(".report.md.tmp-4000000000-3"), out.join("figures/.x.png.tmp-4000000000")] {
        std::fs::write(t, b"half").unwrap();
    }
    let o = experiment(&config, &out, &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("stage episodes runs again: episodes.csv is not the file"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(out.join("episodes.csv")).unwrap(), episodes, "rerun, whole again");
    for d in [out.clone(), out.join("figures")] {
        for e in std::fs::read_dir(d).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!name.contains(".tmp-"), "left behind: {name}");
        }
    }
    // Untouched, everything is skipped.
    let o = experiment(&config, &out, &["--resume"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.matches("skipped").count(), empowernav::experiment::study::STAGES.len(), "{stdout}");
}

#[test]
fn merge_rechecks_what_a_slice_claims_even_with_recomputed_checksums() {
    let dir = tempfile::tempdir().unwrap();
    let config = tiny(dir.path());
    let shards: Vec<PathBuf> = (1..=2).map(|i| dir.path().join(format!("s{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let o = experiment(&config, d, &["--shard", &format!("{}/2", i + 1)]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let merge = |first: &Path, out: &Path| {
        empowernav(&[
            "experiment",
            "merge",
            first.to_str().unwrap(),
            shards[1].to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let good = dir.path().join("merged");
    assert!(merge(&shards[0], &good).status.success());
    let f = dir.path();
    let cases: Vec<(PathBuf, &str)> = vec![
        (forged(&shards[0], &f.join("zero"), |m, _| m["shard"]["count"] = 0.into()), "is impossible"),
        (
            forged(&shards[0], &f.join("huge"), |m, _| m["shard"]["count"] = 1_000_000_000_000u64.into()),
            "is impossible",
        ),
        (
            forged(&shards[0], &f.join("zm"), |m, _| m["info"]["config"]["zero_method"] = "pratt".into()),
            "records fingerprint",
        ),
        (
            forged(&shards[0], &f.join("dd"), |m, _| {
                m["info"]["base"]["env"]["discomfort_dist"] = 0.5.into()
            }),
            "simulation config is not the one",
        ),
        (
            forged(&shards[0], &f.join("big"), |_, r| {
                *r = r.replacen("\"time\":", "\"time\":1e308,\"was\":", 1);
            }),
            "time = 100000000",
        ),
        (
            forged(&shards[0], &f.join("two"), |_, r| {
                let example = r.lines().find(|l| l.contains("\"kind\":\"example\"")).unwrap().to_string();
                r.push_str(&example);
                r.push('\n');
            }),
            "example episodes of the settings",
        ),
    ];
    for (slice, says) in &cases {
        let out = f.join(format!("{}-out", slice.file_name().unwrap().to_string_lossy()));
        let o = merge(slice, &out);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {e}", slice.display());
        assert!(e.contains(says), "{}: wanted {says:?}: {e}", slice.display());
        assert!(!e.contains("panicked"), "{e}");
        assert!(!out.join("report.md").exists(), "nothing merged");
    }
    // A merge into a slice folder, or into an eval's, is refused.
    let evaled = f.join("evaled");
    assert!(
        empowernav(&[
            "eval",
            "--policy",
            "linear",
            "--episodes",
            "3",
            "--no-empowerment",
            "--out",
            evaled.to_str().unwrap()
        ])
        .status
        .success()
    );
    for into in [shards[1].clone(), evaled] {
        let o = merge(&shards[0], &into);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("results; this experiment run would mix"), "{}", stderr(&o));
    }
}

#[test]
fn output_paths_that_are_not_regular_files_are_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let csv = dir.path().join("d.csv");
    std::fs::write(&csv, "g,v\na,1\na,2\na,3\nb,4\nb,5\nb,7\n").unwrap();
    let fifo = dir.path().join("fifo.json");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    for out in [&link, &fifo] {
        let o = empowernav(&stats_json(&csv, out));
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("is not a regular file"), "{}", stderr(&o));
    }
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays a link");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    // The library refuses too, for every writer.
    let e = empowernav::store::write_atomic(&link, b"x").unwrap_err().to_string();
    assert!(e.contains("not a regular file"), "{e}");
}

#[test]
fn two_threads_and_two_runs_writing_at_once_leave_whole_files() {
    // Threads of one process: each write's temporary is its own.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("shared.txt");
    std::thread::scope(|s| {
        for t in 0..8 {
            let path = &path;
            s.spawn(move || {
                for k in 0..40 {
                    empowernav::store::write_atomic(
                        path,
                        format!("thread {t} write {k}\n").repeat(500).as_bytes(),
                    )
                    .unwrap();
                }
            });
        }
    });
    let text = std::fs::read_to_string(&path).unwrap();
    let first = text.lines().next().unwrap();
    assert!(text.lines().all(|l| l == first), "one write, whole");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporaries left");
    // Two evals into one folder: each waits for the other's set, so the folder checks whole.
    let out = dir.path().join("evals");
    for _ in 0..3 {
        let args = [
            "eval",
            "--policy",
            "linear",
            "--episodes",
            "20",
            "--no-empowerment",
            "--out",
            out.to_str().unwrap(),
        ];
        let spawn = || {
            Command::new(env!("CARGO_BIN_EXE_empowernav"))
                .args(args)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .stderr(std::process::Stdio::null())
                .stdout(std::process::Stdio::null())
                .spawn()
                .unwrap()
        };
        let (mut a, mut b) = (spawn(), spawn());
        assert!(a.wait().unwrap().success() && b.wait().unwrap().success());
        empowernav::store::verify_set(&out, &["episodes.csv", "steps.csv", "summary.json"])
            .expect("a whole set");
    }
}

#[test]
fn absurd_cases_and_files_that_are_not_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("x.gif");
    let o = empowernav(&["render", "--case", "18446744073709551615", "--out", gif.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--case 18446744073709551615 is out of range"), "{}", stderr(&o));
    for args in [
        vec!["eval", "--scene", "/dev/zero", "--episodes", "1"],
        vec!["render", "--scene", "/dev/zero", "--out", gif.to_str().unwrap()],
        vec!["eval", "--config", "/dev/zero"],
    ] {
        let o = empowernav(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("/dev/zero: is not a regular file"), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("config /dev/zero"), "a scene is not called a config");
    }
    assert!(!gif.exists());
}

#[test]
fn scenes_outside_the_estimator_s_training_domain_are_named_once() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("slow.json");
    std::fs::write(
        &scene,
        r#"{ "format": "empowernav-scene/1", "seed": 0,
  "robot": { "position": [0, -20], "goal": [0, -8], "radius": 0.3, "v_pref": 1.0 },
  "humans": [ { "position": [-4, 0], "goal": [4, 0], "radius": 0.3, "v_pref": 0.5 } ] }"#,
    )
    .unwrap();
    let out = dir.path().join("slow");
    let o = empowernav(&[
        "eval",
        "--policy",
        "linear",
        "--scene",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert_eq!(e.matches("outside the estimator's training domain").count(), 1, "{e}");
    assert!(e.contains("the scene's humans have v_pref 0.5; the estimator was trained on 1"), "{e}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["estimator_domain"]["in_domain"], false);
    assert!(summary["estimator_domain"]["why"].as_str().unwrap().contains("v_pref 0.5"));
    // CrowdNav's own humans: in the domain, no warning.
    let out = dir.path().join("crowdnav");
    let o = empowernav(&["eval", "--policy", "linear", "--episodes", "3", "--out", out.to_str().unwrap()]);
    assert!(o.status.success() && !stderr(&o).contains("training domain"), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["estimator_domain"], serde_json::json!({"in_domain": true}));
}

#[test]
fn a_bom_before_a_scene_is_no_error_and_user_files_never_point_at_shared() {
    let dir = tempfile::tempdir().unwrap();
    let lone = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/validity/lone-walker.json"),
    )
    .unwrap();
    let scene = dir.path().join("bom.json");
    std::fs::write(&scene, format!("\u{feff}{lone}")).unwrap();
    let o =
        empowernav(&["eval", "--policy", "linear", "--scene", scene.to_str().unwrap(), "--no-empowerment"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A user's clone has no ../shared: nothing they read may send them there.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    for folder in ["assets/configs", "docs"] {
        for e in std::fs::read_dir(root.join(folder)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml" || x == "md") {
                files.push(p);
            }
        }
    }
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(!text.contains("../shared"), "{} points at ../shared", f.display());
    }
}

#[test]
fn an_output_folder_that_cannot_take_files_says_so_once() {
    let o = empowernav(&["eval", "--policy", "linear", "--episodes", "3", "--out", "/proc/xyz"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("/proc: files cannot be created here"), "{e}");
    assert_eq!(e.matches("No such file or directory").count(), 1, "the cause once: {e}");
}

#[test]
fn a_folder_commit_killed_between_its_renames_leaves_the_old_folder_whole() {
    use empowernav::store::{begin_folder, commit_folder, recover_folder};
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    let write = |d: &Path, text: &str| {
        for f in ["a", "b"] {
            std::fs::write(d.join(f), text).unwrap();
        }
    };
    let read = |d: &Path| ["a", "b"].map(|f| std::fs::read_to_string(d.join(f)).unwrap());
    write(&begin_folder(&ckpt).unwrap(), "old");
    commit_folder(&ckpt).unwrap();
    assert_eq!(read(&ckpt), ["old", "old"]);
    // The next commit is killed after setting the old folder aside, before the new one is in place.
    write(&begin_folder(&ckpt).unwrap(), "new");
    std::fs::rename(&ckpt, dir.path().join("checkpoint.old")).unwrap();
    recover_folder(&ckpt);
    assert_eq!(read(&ckpt), ["old", "old"], "the old folder, whole");
    // A whole commit: the new folder, nothing left aside.
    write(&begin_folder(&ckpt).unwrap(), "new");
    commit_folder(&ckpt).unwrap();
    assert_eq!(read(&ckpt), ["new", "new"]);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no .tmp or .old left");
}

#[test]
fn a_write_the_machine_refuses_is_exit_1_for_every_command() {
    // A name of 250 bytes passes every input check, but its temporary (`.NAME.tmp-PID-N`) is longer
    // than a file name may be: the write itself fails, as on a full disk.
    let dir = tempfile::tempdir().unwrap();
    let long = |ext: &str| dir.path().join(format!("{}.{ext}", "x".repeat(250 - ext.len() - 1)));
    let csv = dir.path().join("d.csv");
    std::fs::write(&csv, "g,v\na,1\na,2\na,3\nb,4\nb,5\nb,7\n").unwrap();
    let (onnx, json, gif) = (long("onnx"), long("json"), long("gif"));
    for args in [
        vec!["export-onnx", "--policy", "example", "--out", onnx.to_str().unwrap()],
        stats_json(&csv, &json),
        vec!["render", "--policy", "linear", "--out", gif.to_str().unwrap()],
    ] {
        let o = empowernav(&args);
        assert_eq!(o.status.code(), Some(1), "{}: {}", args[0], stderr(&o));
        assert!(stderr(&o).contains("File name too long"), "{}: {}", args[0], stderr(&o));
    }
}
