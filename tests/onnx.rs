//! ONNX policy graphs: a written model reads back equal and runs as the arithmetic it encodes,
//! row by row; what the runtime cannot run right (other operators, NaN weights, a damaged or
//! non-ONNX file, a graph with the wrong inputs) is refused up front with its reason.

use empowernav::onnx::model::{Attribute, Dim, FLOAT, Graph, Model, Node, Tensor, ValueInfo};
use empowernav::onnx::{OnnxError, Runnable};
use empowernav::policy::ModelDirs;

fn tensor(name: &str, dims: &[i64], data: Vec<f32>) -> Tensor {
    Tensor { name: name.into(), dims: dims.to_vec(), data }
}

fn node(op: &str, inputs: &[&str], output: &str) -> Node {
    Node {
        op_type: op.into(),
        inputs: inputs.iter().map(|s| s.to_string()).collect(),
        outputs: vec![output.into()],
        ..Default::default()
    }
}

fn info(name: &str, dims: Vec<Dim>) -> ValueInfo {
    ValueInfo { name: name.into(), elem_type: FLOAT, dims }
}

/// x [batch, 3] -> Gemm(4) -> Relu -> MatMul + Add (2) -> Clip(-0.5, 0.5 as inputs) -> Tanh.
fn mlp() -> Model {
    let w1: Vec<f32> = (0..12).map(|i| (i as f32 - 5.5) / 7.0).collect();
    let w2: Vec<f32> = (0..8).map(|i| (3.0 - i as f32) / 5.0).collect();
    let mut gemm = node("Gemm", &["x", "w1", "b1"], "h");
    gemm.attributes.push(Attribute { name: "alpha".into(), f: Some(0.5), ..Default::default() });
    Model {
        ir_version: 8,
        opset: 13,
        producer: "tests/onnx.rs".into(),
        graph: Graph {
            nodes: vec![
                gemm,
                node("Relu", &["h"], "r"),
                node("MatMul", &["r", "w2"], "m"),
                node("Add", &["m", "b2"], "a"),
                node("Clip", &["a", "lo", "hi"], "c"),
                node("Tanh", &["c"], "y"),
            ],
            initializers: vec![
                tensor("w1", &[3, 4], w1),
                tensor("b1", &[4], vec![0.1, -0.2, 0.3, -0.4]),
                tensor("w2", &[4, 2], w2),
                tensor("b2", &[2], vec![0.05, -0.05]),
                tensor("lo", &[], vec![-0.5]),
                tensor("hi", &[], vec![0.5]),
            ],
            inputs: vec![info("x", vec![Dim::Symbolic("batch".into()), Dim::Fixed(3)])],
            outputs: vec![info("y", vec![Dim::Symbolic("batch".into()), Dim::Fixed(2)])],
        },
    }
}

/// The same arithmetic, by hand.
fn by_hand(x: [f32; 3]) -> [f32; 2] {
    let w1: Vec<f32> = (0..12).map(|i| (i as f32 - 5.5) / 7.0).collect();
    let w2: Vec<f32> = (0..8).map(|i| (3.0 - i as f32) / 5.0).collect();
    let b1 = [0.1, -0.2, 0.3, -0.4];
    let h: Vec<f32> =
        (0..4).map(|j| (0.5 * (0..3).map(|k| x[k] * w1[k * 4 + j]).sum::<f32>() + b1[j]).max(0.0)).collect();
    let b2 = [0.05, -0.05];
    let y = |j: usize| ((0..4).map(|k| h[k] * w2[k * 2 + j]).sum::<f32>() + b2[j]).clamp(-0.5, 0.5).tanh();
    [y(0), y(1)]
}

#[test]
fn a_written_model_reads_back_equal_and_runs_its_arithmetic_row_by_row() {
    let model = mlp();
    let bytes = model.encode();
    assert_eq!(Model::decode(&bytes).unwrap(), model, "the file round-trips");
    let run = Runnable::from_bytes(&bytes).unwrap();
    assert_eq!((run.input_width, run.output_width), (3, 2));
    let rows = [[0.3f32, -1.2, 2.0], [0.0, 0.0, 0.0], [-4.0, 5.0, 0.5]];
    let input: Vec<f32> = rows.iter().flatten().copied().collect();
    let (out, width) = run.run(&input, 3).unwrap();
    assert_eq!(width, 2);
    for (i, row) in rows.iter().enumerate() {
        let want = by_hand(*row);
        assert!((out[2 * i] - want[0]).abs() < 1e-6 && (out[2 * i + 1] - want[1]).abs() < 1e-6, "row {i}");
        let (alone, _) = run.run(row, 1).unwrap();
        assert_eq!(alone, out[2 * i..2 * i + 2], "a row's result does not depend on its batch");
    }
}

#[test]
fn graphs_the_runtime_cannot_run_right_are_refused_with_the_reason() {
    let refused = |model: Model| Runnable::new(&model).unwrap_err().to_string();
    let mut m = mlp();
    m.graph.initializers[0].data[3] = f32::NAN;
    assert!(refused(m).contains("weight \"w1\" holds NaN"));
    let mut m = mlp();
    m.graph.nodes.push(node("Softmax", &["y"], "z"));
    let e = refused(m);
    assert!(e.contains("operator \"Softmax\"") && e.contains("supported: Gemm"), "{e}");
    let mut m = mlp();
    m.graph.inputs[0].dims.push(Dim::Fixed(7));
    assert!(refused(m).contains("[batch, width] expected"));
    let mut m = mlp();
    m.graph.inputs[0].dims[0] = Dim::Fixed(4);
    assert!(refused(m).contains("batch 1 or symbolic"));
    let mut m = mlp();
    m.graph.inputs.push(info("x2", vec![Dim::Fixed(1), Dim::Fixed(2)]));
    assert!(refused(m).contains("2 inputs"));
    let mut m = mlp();
    m.graph.inputs[0].dims[1] = Dim::Fixed(5);
    assert!(refused(m).contains("cannot multiply"), "the weights do not fit a wider input");
    let mut m = mlp();
    m.graph.nodes.swap(0, 1);
    assert!(refused(m).contains("reads \"h\" before anything writes it"));

    // Bytes that are no ONNX model, or one cut short.
    let bytes = mlp().encode();
    for (what, damaged) in [
        ("empty", Vec::new()),
        ("text", b"{\"not\": \"onnx\"}".to_vec()),
        ("truncated", bytes[..bytes.len() / 2].to_vec()),
        ("one byte short", bytes[..bytes.len() - 1].to_vec()),
    ] {
        match Runnable::from_bytes(&damaged) {
            Err(OnnxError::NotOnnx(_)) => {}
            other => panic!("{what}: {other:?}"),
        }
    }
    // A wrong number of input values at run time is an error, not a panic.
    let run = Runnable::from_bytes(&bytes).unwrap();
    assert!(run.run(&[1.0, 2.0], 1).unwrap_err().to_string().contains("2 input values for 1 rows of 3"));
}

#[test]
fn the_shipped_sac_actor_exports_and_gives_the_burn_actors_actions() {
    use burn::prelude::*;
    use empowernav::policy::make_robot_policy;
    use empowernav::policy::sac::{actor_onnx, load_sac, observation};
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/sac");
    let (actor, config) = load_sac(&dir).expect("the shipped SAC actor loads");
    let m = config.network.humans_observed;
    let bytes = actor_onnx(&actor, &config.network).encode();
    let run = Runnable::from_bytes(&bytes).expect("the exported actor checks");
    assert_eq!((run.input_width, run.output_width), (5 + 7 * m, 2));
    // Observations as the SAC robot records them, along CrowdNav test cases 0-4.
    let mut cfg = empowernav::Config::default();
    cfg.robot.policy = empowernav::config::RobotPolicyKind::SAC;
    let models = empowernav::policy::LearnedModels::load_for(
        &[cfg.robot.policy],
        &ModelDirs::under(dir.parent().unwrap()),
    )
    .expect("the models load");
    let mut observations = Vec::new();
    for case in 0..5 {
        let scene = empowernav::scenario::generate(&cfg.scenario_spec(), 1000 + case).unwrap();
        let mut env = empowernav::Env::new(cfg.clone());
        let mut o = env.reset(&scene, make_robot_policy(cfg.robot.policy, &cfg, &models).unwrap(), false);
        loop {
            observations.push(observation(&o.robot, &o.humans, m));
            let step = env.step();
            o = step.observation;
            if step.done {
                break;
            }
        }
    }
    assert!(observations.len() > 100, "{} observations", observations.len());
    let device = Device::flex();
    let rows = observations.len();
    let flat: Vec<f32> = observations.concat();
    let burn = actor
        .greedy(Tensor::<2>::from_data(TensorData::new(flat.clone(), [rows, 5 + 7 * m]), &device))
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    let (onnx, _) = run.run(&flat, rows).unwrap();
    let worst = burn.iter().zip(&onnx).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    eprintln!("{rows} observations, largest action difference {worst:e}");
    assert!(worst < 1e-5, "largest action difference {worst}");
}

#[test]
fn export_onnx_writes_a_graph_that_runs_and_refuses_a_missing_model() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sac.onnx");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap()
    };
    let o = run(&["export-onnx", "--policy", "sac", "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("input observation [batch, 40], output action [batch, 2]"), "{stderr}");
    let graph = Runnable::from_bytes(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!((graph.input_width, graph.output_width), (40, 2));
    let missing = dir.path().join("no-model");
    let o = run(&["export-onnx", "--policy", "sac", "--model", missing.to_str().unwrap(), "--out", "x.onnx"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--model"));
    assert_eq!(run(&["export-onnx", "--policy", "sarl", "--out", "x.onnx"]).status.code(), Some(2));
}

#[test]
fn the_exported_sac_drives_the_robot_as_sac_does_on_crowdnav_cases() {
    use empowernav::policy::onnx_policy::{OnnxModel, OnnxPolicy};
    use empowernav::policy::sac::{actor_onnx, load_sac};
    use empowernav::policy::{LearnedModels, make_robot_policy};
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models/sac");
    let (actor, config) = load_sac(&dir).unwrap();
    let graph = Runnable::new(&actor_onnx(&actor, &config.network)).unwrap();
    let model = OnnxModel::new(graph).unwrap();
    assert_eq!(model.humans_observed, config.network.humans_observed);
    let mut cfg = empowernav::Config::default();
    cfg.robot.policy = empowernav::config::RobotPolicyKind::SAC;
    let models =
        LearnedModels::load_for(&[cfg.robot.policy], &ModelDirs::under(dir.parent().unwrap())).unwrap();
    let mut worst = 0.0f64;
    for case in 0..30 {
        let scene = empowernav::scenario::generate(&cfg.scenario_spec(), 1000 + case).unwrap();
        let mut sac = empowernav::Env::new(cfg.clone());
        let mut onnx = empowernav::Env::new(cfg.clone());
        sac.reset(&scene, make_robot_policy(cfg.robot.policy, &cfg, &models).unwrap(), false);
        onnx.reset(
            &scene,
            Box::new(OnnxPolicy::new(empowernav::config::OnnxName::of_stem("sac").unwrap(), model.clone())),
            false,
        );
        loop {
            let (a, b) = (sac.step(), onnx.step());
            let (ra, rb) = (a.observation.robot, b.observation.robot);
            worst = worst.max((ra.velocity - rb.velocity).length());
            assert!((ra.position - rb.position).length() < 1e-4, "case {case}: the robots part");
            assert_eq!(a.done, b.done, "case {case}");
            if a.done {
                break;
            }
        }
        assert_eq!(sac.outcome(), onnx.outcome(), "case {case}");
    }
    eprintln!("30 cases, largest velocity difference {worst:e} m/s");
    assert!(worst < 1e-5);

    // Graphs that do not fit the contract are refused naming the shapes.
    let m = actor_onnx(&actor, &config.network);
    // The mean head widened to an extra output column: [batch, 3].
    let mut wide = m;
    let last = wide.graph.initializers.len() - 2;
    let (inputs, outputs) = (wide.graph.initializers[last].dims[0], 3);
    wide.graph.initializers[last].dims = vec![inputs, outputs];
    wide.graph.initializers[last].data = vec![0.1; (inputs * outputs) as usize];
    wide.graph.initializers[last + 1].dims = vec![outputs];
    wide.graph.initializers[last + 1].data = vec![0.0; outputs as usize];
    let e = OnnxModel::new(Runnable::new(&wide).unwrap()).unwrap_err();
    assert!(e.contains("[batch, 3]") && e.contains("[batch, 2]"), "{e}");
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.onnx");
    std::fs::write(&bad, b"not onnx at all").unwrap();
    let e = OnnxModel::load(&bad).unwrap_err();
    assert!(e.contains("bad.onnx") && e.contains("not an ONNX model"), "{e}");
}

fn empowernav(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn eval_of_the_exported_sac_gives_sacs_outcomes_on_crowdnavs_500_cases() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    assert!(empowernav(&["export-onnx", "--policy", "sac", "--out", &path("sac.onnx")]).status.success());
    let policy = format!("onnx:{}", path("sac.onnx"));
    let eval = |policy: &str, threads: &str, out: &str| {
        let o = empowernav(&[
            "eval",
            "--policy",
            policy,
            "--episodes",
            "500",
            "--no-empowerment",
            "--threads",
            threads,
            "--out",
            out,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(dir.path().join(out).join("episodes.csv")).unwrap()
    };
    let sac = eval("sac", "2", &path("sac"));
    let onnx = eval(&policy, "2", &path("onnx"));
    assert_eq!(eval(&policy, "1", &path("onnx1")), onnx, "results do not depend on --threads");
    let rows = |text: &str| -> Vec<Vec<String>> {
        text.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
    };
    let header: Vec<&str> = sac.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (a, b) = (rows(&sac), rows(&onnx));
    assert_eq!(a.len(), 500);
    for (x, y) in a.iter().zip(&b) {
        for c in ["case", "outcome", "steps", "time"] {
            assert_eq!(x[col(c)], y[col(c)], "case {}: {c}", x[0]);
        }
        let (p, q): (f64, f64) =
            (x[col("path_length")].parse().unwrap(), y[col("path_length")].parse().unwrap());
        assert!((p - q).abs() < 1e-3, "case {}: path {p} vs {q}", x[0]);
    }
}

#[test]
fn eval_refuses_an_onnx_policy_it_cannot_run_before_any_episode() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        format!("onnx:{}", p.display())
    };
    // The hand-made MLP above: input [batch, 3], not 5 + 7 m.
    let narrow = write("narrow.onnx", &mlp().encode());
    let mut nan = mlp();
    nan.graph.initializers[2].data[0] = f32::NAN;
    let nan = write("nan.onnx", &nan.encode());
    let text = write("text.onnx", b"definitely not protobuf");
    let truncated = write("cut.onnx", &mlp().encode()[..40]);
    for (policy, says) in [
        ("onnx:", "needs the ONNX file's path"),
        ("onnx:/nonexistent/mine.onnx", "cannot read /nonexistent/mine.onnx"),
        (narrow.as_str(), "the input is [batch, 3]; a policy's is [batch, 5 + 7 m]"),
        (nan.as_str(), "holds NaN"),
        (text.as_str(), "not an ONNX model"),
        (truncated.as_str(), "not an ONNX model"),
        (
            "teleport",
            "is not a policy: allowed orca, linear, sarl, sac, sarl-walls, sac-walls, sarl-e or onnx:NAME",
        ),
    ] {
        let o = empowernav(&[
            "eval",
            "--policy",
            policy,
            "--episodes",
            "2",
            "--out",
            dir.path().join("out").to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{policy}: {stderr}");
        assert!(stderr.contains(says), "{policy}: {stderr}");
        assert!(!dir.path().join("out").exists(), "{policy}: nothing is written");
    }
    // A folder an ONNX policy made replays with its file (checked by digest, re-simulated to the
    // same row), and is refused, naming the file, without it (before any window opens).
    use empowernav::live::replay::ResultsFolder;
    let onnx = dir.path().join("mine.onnx");
    assert!(
        empowernav(&["export-onnx", "--policy", "sac", "--out", onnx.to_str().unwrap()]).status.success()
    );
    let made = dir.path().join("made");
    let policy = format!("onnx:{}", onnx.display());
    let args =
        ["eval", "--policy", &policy, "--episodes", "2", "--no-empowerment", "--out", made.to_str().unwrap()];
    let o = empowernav(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let models_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models");
    let folder = ResultsFolder::load(&made).unwrap();
    folder.check_models(&models_dir, &[]).expect("the file the folder's config names counts");
    let mut models = empowernav::policy::LearnedModels::default();
    let name = empowernav::config::OnnxName::of_stem("mine").unwrap();
    models.add_onnx(name, empowernav::policy::onnx_policy::OnnxModel::load(&onnx).unwrap());
    for row in &folder.rows {
        assert_eq!(row.policy.name(), "onnx:mine");
        folder.replay(row, &models, None).expect("the row re-simulates to itself");
    }
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    std::fs::rename(&onnx, elsewhere.join("mine.onnx")).unwrap();
    let o = empowernav(&["gui", "--replay", made.to_str().unwrap()]);
    let refused = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        refused.contains("was made with")
            && refused.contains("mine.onnx")
            && refused.contains("--policy onnx:PATH"),
        "{refused}"
    );
    assert!(
        folder.check_models(&models_dir, &[&elsewhere.join("mine.onnx")]).is_ok(),
        "named again where it is now"
    );
    // A config that names the policy but not its file.
    let config = dir.path().join("onnx.toml");
    std::fs::write(&config, "[robot]\npolicy = \"onnx\"\n").unwrap();
    let o = empowernav(&["eval", "--config", config.to_str().unwrap(), "--episodes", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("robot.onnx_model"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn an_experiment_compares_onnx_policies_named_by_their_files() {
    let dir = tempfile::tempdir().unwrap();
    let onnx = dir.path().join("sac.onnx");
    assert!(
        empowernav(&["export-onnx", "--policy", "sac", "--out", onnx.to_str().unwrap()]).status.success()
    );
    let m = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models");
    let config = |policies: &str| {
        let text = format!(
            "policies = {policies}\nepisodes = 4\ncrowd_sizes = [5]\ncrowd_size_episodes = 3\nvisible = [false]\n\
             bootstrap_resamples = 200\nthreads = 2\n[models]\nempowerment = \"{}\"\nsac = \"{}\"\n",
            m.join("empowerment").display(),
            m.join("sac").display()
        );
        let path = dir.path().join("experiment.toml");
        std::fs::write(&path, text).unwrap();
        path
    };
    let path = config(&format!("[\"orca\", \"sac\", \"onnx:{}\"]", onnx.display()));
    let out = dir.path().join("out");
    let o = empowernav(&["experiment", "--config", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let episodes = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let header: Vec<&str> = episodes.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = episodes.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let of =
        |policy: &str| -> Vec<&Vec<&str>> { rows.iter().filter(|r| r[col("policy")] == policy).collect() };
    let (sac, mine) = (of("sac"), of("onnx:sac"));
    assert_eq!(
        (sac.len(), mine.len(), rows.len()),
        (4, 4, 12),
        "the ONNX file is named onnx:sac in episodes.csv"
    );
    // The same actor as a file: the same episodes, and (to the estimator's float32) the same scores.
    for (a, b) in sac.iter().zip(&mine) {
        for c in ["case", "outcome", "steps"] {
            assert_eq!(a[col(c)], b[col(c)], "case {}: {c}", a[col("case")]);
        }
        let (x, y): (f64, f64) =
            (a[col("mean_empowerment")].parse().unwrap(), b[col("mean_empowerment")].parse().unwrap());
        assert!((x - y).abs() < 1e-3, "case {}: Mean Empowerment {x} vs {y}", a[col("case")]);
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("onnx:sac"), "the report names it");
    // Refused before any episode: two files with one name, a missing file, a name that cannot be one.
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::copy(&onnx, other.join("sac.onnx")).unwrap();
    for (policies, says) in [
        (
            format!("[\"orca\", \"onnx:{}\", \"onnx:{}\"]", onnx.display(), other.join("sac.onnx").display()),
            "policies = onnx:sac is out of range: allowed each name at most once",
        ),
        (format!("[\"orca\", \"sac\", \"onnx:{}\"]", dir.path().join("gone.onnx").display()), "gone.onnx"),
        ("[\"orca\", \"sac\", \"onnx:my policy.onnx\"]".to_string(), "rename the file"),
        ("[\"orca\", \"sac\", \"onnx\"]".to_string(), "onnx:PATH"),
    ] {
        let path = config(&policies);
        let out = dir.path().join("refused");
        let o =
            empowernav(&["experiment", "--config", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{policies}: {stderr}");
        assert!(stderr.contains(says), "{policies}: {stderr}");
        assert!(!out.join("episodes.csv").exists(), "{policies}: no episode ran");
    }
}

#[test]
fn the_visualiser_loads_an_onnx_file_chooses_it_and_compares_it_with_sac() {
    use empowernav::config::{OnnxName, RobotPolicyKind};
    use empowernav::live::compare::{CompareMode, PaneRobot};
    use empowernav::live::link::{Link, open_link, parse_query};
    use empowernav::live::{LiveCommand, LiveModels, LiveSettings, apply, headless_live_app};
    let models = LiveModels::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models"));
    let sac = models.models.model::<empowernav::policy::sac::SacModel>(RobotPolicyKind::SAC).unwrap();
    let bytes = empowernav::policy::sac::actor_onnx(&sac.actor, &sac.network).encode();
    let mut app = headless_live_app(models.clone());
    let world = app.world_mut();
    let before = world.resource::<LiveSettings>().clone();
    // Refused, changing nothing: damaged bytes, a wrong shape, a name that cannot be one.
    for (file_name, bytes, says) in [
        ("cut.onnx", bytes[..100].to_vec(), "cut.onnx: "),
        ("narrow.onnx", mlp().encode(), "the input is [batch, 3]"),
        ("my policy.onnx", bytes.clone(), "rename the file"),
        ("huge.onnx", vec![0; empowernav::policy::onnx_policy::MAX_FILE_BYTES + 1], "allowed at most"),
    ] {
        let e = apply(world, LiveCommand::LoadOnnx { file_name: file_name.into(), bytes }).unwrap_err();
        assert!(e.to_string().contains(says), "{file_name}: {e}");
        assert_eq!(world.resource::<LiveSettings>().clone(), before, "{file_name} changed nothing");
        assert!(world.resource::<LiveModels>().onnx_policies().is_empty());
    }
    apply(world, LiveCommand::LoadOnnx { file_name: "mine.onnx".into(), bytes: bytes.clone() }).unwrap();
    let mine = RobotPolicyKind::Onnx(OnnxName::of_stem("mine").unwrap());
    assert_eq!(world.resource::<LiveSettings>().policy, mine, "loading chooses it");
    assert_eq!(
        world.resource::<LiveModels>().onnx_policies(),
        vec![mine],
        "and lists it beside the built-ins"
    );
    let query = Link::of_world(world).query();
    assert!(query.starts_with("?policy=onnx%3Amine&"), "links name it: {query}");
    // In compare mode beside SAC, whose actor it is: the same robot path step for step.
    apply(
        world,
        LiveCommand::Compare(vec![PaneRobot::Policy(RobotPolicyKind::SAC), PaneRobot::Policy(mine)]),
    )
    .unwrap();
    let mut mode = world.resource_mut::<CompareMode>();
    let compare = mode.0.as_mut().unwrap();
    while compare.step_forward() {}
    let (sac, onnx) = (&compare.panes[0], &compare.panes[1]);
    assert!(sac.frames.len() > 10);
    assert_eq!(sac.frames.len(), onnx.frames.len());
    for (a, b) in sac.frames.iter().zip(&onnx.frames) {
        let (p, q) = (a.robot.as_ref().unwrap().position, b.robot.as_ref().unwrap().position);
        assert!((p[0] - q[0]).abs() < 1e-4 && (p[1] - q[1]).abs() < 1e-4, "{p:?} vs {q:?}");
        assert_eq!(a.outcome, b.outcome);
    }
    // A link that names an ONNX policy opens it where it is loaded, and says so where it is not.
    let (link, notices) = parse_query("?policy=onnx:mine&case=2");
    assert!(notices.is_empty(), "{notices:?}");
    let mut fresh = headless_live_app(models);
    let notices = open_link(fresh.world_mut(), &link);
    assert!(notices.iter().any(|n| n.contains("onnx:mine") && n.contains("not loaded")), "{notices:?}");
    let w = app.world_mut();
    apply(w, LiveCommand::CloseCompare).unwrap();
    assert!(open_link(w, &link).is_empty());
    assert_eq!(w.resource::<LiveSettings>().policy, mine);
}

#[test]
fn the_shipped_example_is_what_export_onnx_writes_and_drives_as_linear_does() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("straight-up.onnx");
    let o = empowernav(&["export-onnx", "--policy", "example", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shipped =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(empowernav::policy::onnx_policy::EXAMPLE_FILE);
    assert_eq!(
        std::fs::read(&out).unwrap(),
        std::fs::read(&shipped).unwrap(),
        "the shipped example is the command's"
    );
    let eval = |policy: &str, name: &str| {
        let out = dir.path().join(name);
        let o = empowernav(&[
            "eval",
            "--policy",
            policy,
            "--episodes",
            "100",
            "--no-empowerment",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
        let header: Vec<String> = text.lines().next().unwrap().split(',').map(str::to_string).collect();
        let keep = ["case", "outcome", "steps", "time", "path_length", "total_reward"]
            .map(|c| header.iter().position(|h| h == c).unwrap());
        text.lines()
            .skip(1)
            .map(|l| {
                let cells: Vec<&str> = l.split(',').collect();
                keep.map(|k| cells[k].to_string())
            })
            .collect::<Vec<_>>()
    };
    let (linear, example) =
        (eval("linear", "linear"), eval(&format!("onnx:{}", shipped.display()), "example"));
    assert_eq!(linear.len(), 100);
    for (a, b) in linear.iter().zip(&example) {
        assert_eq!(a[..4], b[..4], "case {}: outcome, steps, time", a[0]);
        let (p, q): (f64, f64) = (a[4].parse().unwrap(), b[4].parse().unwrap());
        assert!((p - q).abs() < 1e-6, "case {}: path {p} vs {q}", a[0]);
    }
    // The Python package's test data (python/tests/data) is what eval gives the Linear robot.
    let data =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("python/tests/data/linear-test-0-99.csv");
    let text = std::fs::read_to_string(data).unwrap();
    assert_eq!(text.lines().next(), Some("case,outcome,steps,time,total_reward"));
    assert_eq!(text.lines().count(), 101);
    for (line, a) in text.lines().skip(1).zip(&linear) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[..4], [&a[0], &a[1], &a[2], &a[3]].map(String::as_str), "case {}", a[0]);
        let (p, q): (f64, f64) = (cells[4].parse().unwrap(), a[5].parse().unwrap());
        assert!((p - q).abs() < 1e-12, "case {}: total reward {p} vs {q}", a[0]);
    }
}

/// Contract 2: a graph whose input is `[batch, 5 + 7 m + 16]` sees walls and drives walled
/// scenes; a contract 1 graph is refused there before anything runs, and still runs on open floor.
#[test]
fn contract_2_sees_walls_and_contract_1_is_refused_on_walled_scenes() {
    use empowernav::policy::onnx_policy::{OnnxModel, RAYS, straight_example_of};
    let v2 = OnnxModel::from_bytes(&straight_example_of(5, true).encode()).unwrap();
    assert!(v2.sees_walls && v2.humans_observed == 5);
    assert_eq!(v2.graph.input_width, 5 + 7 * 5 + RAYS);
    let v1 = OnnxModel::from_bytes(&straight_example_of(5, false).encode()).unwrap();
    assert!(!v1.sees_walls && v1.problem_with_walls("x").unwrap().contains("contract 1"));
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("one.onnx"), dir.path().join("two.onnx"));
    std::fs::write(&one, straight_example_of(5, false).encode()).unwrap();
    std::fs::write(&two, straight_example_of(5, true).encode()).unwrap();
    let eval = |file: &std::path::Path, scenario: &str| {
        let policy = format!("onnx:{}", file.display());
        let out = dir.path().join(format!("out-{scenario}-{}", file.file_stem().unwrap().to_str().unwrap()));
        std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
            .args([
                "eval",
                "--policy",
                &policy,
                "--scenario",
                scenario,
                "--episodes",
                "3",
                "--no-empowerment",
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = eval(&one, "doorway");
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("onnx:one observes no walls") && e.contains("5 + 7 m + 16"), "{e}");
    for (file, scenario) in [(&one, "circle"), (&two, "doorway"), (&two, "circle")] {
        let o = eval(file, scenario);
        assert!(o.status.success(), "{scenario}: {}", String::from_utf8_lossy(&o.stderr));
    }
}
