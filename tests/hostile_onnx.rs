//! Crafted ONNX policy graphs (issue "Nothing silently wrong, again", items 1-4, 10, 14, 16): each
//! is refused at load naming the file and the reason (exit 2, nothing written), or, where only a
//! run can show it, fails the run naming the policy, the case and the step (exit 1). Never a panic,
//! an abort or a quiet stop.

mod common;
use common::empowernav;

use std::path::Path;
use std::process::Output;

use empowernav::onnx::Runnable;
use empowernav::onnx::model::{Attribute, Dim, Model, Node, Tensor};
use empowernav::policy::onnx_policy::{contract_graph, model_of, node};

/// The contract's width with 5 humans observed.
const WIDTH: usize = 5 + 7 * 5;

fn tensor(name: &str, dims: &[i64], data: Vec<f32>) -> Tensor {
    Tensor { name: name.into(), dims: dims.to_vec(), data }
}

fn float(name: &str, f: f32) -> Attribute {
    Attribute { name: name.into(), f: Some(f), ..Default::default() }
}

/// observation -> Gemm(w, b) -> `then` nodes -> action: the shipped example's shape.
fn policy(w: f32, then: Vec<Node>) -> Model {
    let mut graph = contract_graph(5);
    graph.initializers.push(tensor("w", &[WIDTH as i64, 2], vec![w; WIDTH * 2]));
    graph.initializers.push(tensor("b", &[2], vec![0.0, 1.0]));
    let first = if then.is_empty() { "action" } else { "g" };
    graph.nodes.push(node("Gemm", vec!["observation".into(), "w".into(), "b".into()], first.into()));
    graph.nodes.extend(then);
    model_of(graph)
}

fn refused(model: &Model) -> String {
    match Runnable::from_bytes(&model.encode()) {
        Ok(_) => panic!("accepted: {model:?}"),
        Err(e) => e.to_string(),
    }
}

/// `eval --policy onnx:FILE` of `model` written as `name`: its output and whether it wrote.
fn eval_of(dir: &Path, name: &str, model: &Model) -> (Output, bool) {
    let file = dir.join(name);
    std::fs::write(&file, model.encode()).unwrap();
    let out = dir.join(format!("{name}.out"));
    let policy = format!("onnx:{}", file.display());
    let o = empowernav(&[
        "eval",
        "--policy",
        &policy,
        "--episodes",
        "2",
        "--no-empowerment",
        "--out",
        out.to_str().unwrap(),
    ]);
    (o, out.exists())
}

#[test]
fn sizes_that_overflow_or_ask_for_terabytes_are_refused_before_allocating() {
    // [2^62, 12] wraps to 0 values in a plain product, matching an empty data field.
    let mut m = policy(0.0, vec![]);
    m.graph.initializers.push(tensor("huge", &[1 << 62, 12], vec![]));
    let e = refused(&m);
    assert!(e.contains("\"huge\"") && e.contains("more than 16777216 values"), "{e}");
    // The same dims on a Constant node's tensor.
    let mut m = policy(0.0, vec![]);
    let mut constant = node("Constant", vec![], "k".into());
    constant.attributes.push(Attribute {
        name: "value".into(),
        t: Some(tensor("k", &[1 << 62, 4], vec![])),
        ..Default::default()
    });
    m.graph.nodes.insert(0, constant);
    assert!(refused(&m).contains("more than 16777216 values"));
    // A declared input width of 2^40: the trial run would allocate 4 TiB.
    let mut m = policy(0.0, vec![]);
    m.graph.inputs[0].dims[1] = Dim::Fixed(1 << 40);
    assert!(refused(&m).contains("width 1..=16777216"), "{}", refused(&m));
    // A broadcast of a row by a column: 8192 x 8192 values from 64 KiB of weights.
    let n = 8192;
    let mut m = policy(0.0, vec![node("Add", vec!["row".into(), "col".into()], "action".into())]);
    m.graph.initializers.push(tensor("row", &[1, n], vec![0.0; n as usize]));
    m.graph.initializers.push(tensor("col", &[n, 1], vec![0.0; n as usize]));
    let e = refused(&m);
    assert!(e.contains("8192 x 8192") && e.contains("at most 16777216"), "{e}");
}

#[test]
fn non_finite_attributes_and_bad_arity_are_refused_at_load() {
    let clip = |lo: f32, hi: f32| {
        let mut c = node("Clip", vec!["g".into()], "action".into());
        c.attributes = vec![float("min", lo), float("max", hi)];
        c
    };
    assert!(refused(&policy(0.0, vec![clip(f32::NAN, 1.0)])).contains("Clip attribute \"min\" is NaN"));
    assert!(refused(&policy(0.0, vec![clip(-1.0, f32::NAN)])).contains("\"max\" is NaN or infinite"));
    for (op, attr) in [("Gemm", "alpha"), ("Gemm", "beta")] {
        let mut m = policy(0.0, vec![]);
        m.graph.nodes[0].attributes.push(float(attr, f32::INFINITY));
        assert!(refused(&m).contains(&format!("{op} attribute \"{attr}\"")), "{op} {attr}");
    }
    for op in ["LeakyRelu", "Elu"] {
        let mut n = node(op, vec!["g".into()], "action".into());
        n.attributes.push(float("alpha", f32::NAN));
        assert!(refused(&policy(0.0, vec![n])).contains(&format!("{op} attribute \"alpha\"")));
    }
    // Concat with no inputs; Add with one; a node with two outputs, or none.
    let e = refused(&policy(0.0, vec![node("Concat", vec![], "action".into())]));
    assert!(e.contains("a Concat node has 0 inputs; Concat takes 1..="), "{e}");
    assert!(
        refused(&policy(0.0, vec![node("Add", vec!["g".into()], "action".into())]))
            .contains("Add takes 2..=2")
    );
    let mut two = node("Relu", vec!["g".into()], "action".into());
    two.outputs.push("spare".into());
    assert!(refused(&policy(0.0, vec![two])).contains("2 outputs"));
    let mut none = node("Relu", vec!["g".into()], "action".into());
    none.outputs.clear();
    assert!(refused(&policy(0.0, vec![none])).contains("0 outputs"));
}

#[test]
fn duplicated_names_are_refused_and_clip_follows_the_onnx_definition() {
    let mut m = policy(0.0, vec![]);
    m.graph.initializers.push(tensor("b", &[2], vec![5.0, 5.0]));
    assert!(refused(&m).contains("two initializers are named \"b\""));
    // Two nodes writing the output: "the last one wins" would hide the first.
    let m = policy(
        0.0,
        vec![node("Relu", vec!["g".into()], "action".into()), node("Neg", vec!["g".into()], "action".into())],
    );
    assert!(refused(&m).contains("\"action\" is written twice"));
    // A node writing over a weight.
    let m = policy(0.0, vec![node("Relu", vec!["g".into()], "w".into())]);
    assert!(refused(&m).contains("\"w\" is written twice"));
    // Clip with min > max: ONNX gives max everywhere (min(max(x, lo), hi)).
    let mut clip = node("Clip", vec!["g".into()], "action".into());
    clip.attributes = vec![float("min", 0.5), float("max", -0.25)];
    let run = Runnable::from_bytes(&policy(0.0, vec![clip]).encode()).unwrap();
    let (out, _) = run.run(&[0.3; WIDTH], 1).unwrap();
    assert_eq!(out, vec![-0.25, -0.25]);
}

#[test]
fn crafted_graphs_through_eval_exit_2_naming_the_file_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut overflow = policy(0.0, vec![]);
    overflow.graph.initializers.push(tensor("huge", &[1 << 62, 12], vec![]));
    let mut nan_clip = node("Clip", vec!["g".into()], "action".into());
    nan_clip.attributes = vec![float("min", f32::NAN)];
    // NaN on the trial's all-zero observation: 0 / 0.
    let mut zero_div = policy(0.0, vec![node("Div", vec!["g".into(), "zero".into()], "d".into())]);
    zero_div.graph.initializers.push(tensor("zero", &[], vec![0.0]));
    zero_div.graph.nodes.push(node("Sub", vec!["d".into(), "d".into()], "action".into()));
    for (name, model, says) in [
        ("overflow.onnx", overflow, "more than 16777216 values"),
        ("nan-clip.onnx", policy(0.0, vec![nan_clip]), "Clip attribute \"min\""),
        ("concat.onnx", policy(0.0, vec![node("Concat", vec![], "action".into())]), "Concat takes"),
        ("nan-trial.onnx", zero_div, "NaN or infinite"),
    ] {
        let (o, wrote) = eval_of(dir.path(), name, &model);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name) && err.contains(says), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(!wrote, "{name}: nothing is written");
    }
}

#[test]
fn a_non_finite_action_at_run_time_fails_the_run_naming_policy_case_and_step() {
    // Finite on the all-zero trial row; 1e38 times any real observation overflows to infinity.
    let dir = tempfile::tempdir().unwrap();
    let (o, wrote) = eval_of(dir.path(), "overflows.onnx", &policy(1e38, vec![]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "a failed run, not bad input: {err}");
    assert!(
        err.contains("policy onnx:overflows, case 0 (seed")
            && err.contains("step 0")
            && err.contains("NaN or infinite"),
        "{err}"
    );
    assert!(!wrote, "no results of a run that failed");
    // A huge but finite action is scaled to v_pref, as the contract says: the run succeeds.
    let mut big = policy(0.0, vec![]);
    big.graph.initializers[1].data = vec![0.0, 3e38];
    let (o, _) = eval_of(dir.path(), "big.onnx", &big);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_config_naming_another_onnx_policy_than_its_file_is_refused() {
    let text = "[robot]\npolicy = \"onnx:other\"\nonnx_model = \"models/good.onnx\"\n";
    let e = empowernav::config::Config::from_toml(text).unwrap_err().to_string();
    assert!(e.contains("robot.policy") && e.contains("onnx:other") && e.contains("onnx:good"), "{e}");
    let same = "[robot]\npolicy = \"onnx:good\"\nonnx_model = \"models/good.onnx\"\n";
    assert!(empowernav::config::Config::from_toml(same).is_ok());
}
