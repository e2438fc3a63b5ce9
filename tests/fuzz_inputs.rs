//! Hostile input, generated: every config loader meets values of the wrong kind, out of range and
//! non-finite in every one of its fields, and `stats` meets random CSV text. Never a panic; a
//! refused config names the field it refuses; a refused CSV exits 2.

use std::process::Command;

use empowernav::config::Config;
use empowernav::config::sac::SacTrainingConfig;
use empowernav::config::sarl::SarlTrainingConfig;
use empowernav::empowerment::EstimatorConfig;
use empowernav::experiment::ExperimentConfig;
use empowernav::stats::report::{GroupedData, StatsReport};
use proptest::prelude::*;

/// Every leaf of a config's TOML form, as (section path, key).
fn leaves(value: &toml::Value, path: &mut Vec<String>, out: &mut Vec<Field>) {
    if let toml::Value::Table(table) = value {
        for (key, v) in table {
            if v.is_table() {
                path.push(key.clone());
                leaves(v, path, out);
                path.pop();
            } else {
                out.push((path.clone(), key.clone()));
            }
        }
    }
}

fn fields_of<T: serde::Serialize>(config: &T) -> Vec<Field> {
    let mut out = Vec::new();
    leaves(&toml::Value::try_from(config).unwrap(), &mut Vec::new(), &mut out);
    out
}

/// A loader: the TOML text in, the refusal's message out.
type Loader = fn(&str) -> Result<(), String>;

/// A field: its section path and key.
type Field = (Vec<String>, String);

fn loaders() -> Vec<(&'static str, Loader, Vec<Field>)> {
    vec![
        (
            "env",
            |t| Config::from_toml(t).map(|_| ()).map_err(|e| e.to_string()),
            fields_of(&Config::default()),
        ),
        (
            "estimator",
            |t| EstimatorConfig::from_toml(t).map(|_| ()).map_err(|e| e.to_string()),
            fields_of(&EstimatorConfig::default()),
        ),
        (
            "sarl",
            |t| SarlTrainingConfig::from_toml(t).map(|_| ()).map_err(|e| e.to_string()),
            fields_of(&SarlTrainingConfig { humans_min: Some(0), ..Default::default() }),
        ),
        (
            "sac",
            |t| SacTrainingConfig::from_toml(t).map(|_| ()).map_err(|e| e.to_string()),
            fields_of(&SacTrainingConfig { humans_min: Some(0), ..Default::default() }),
        ),
        (
            "experiment",
            |t| {
                let config: ExperimentConfig =
                    empowernav::config::parse_toml(t).map_err(|e| e.to_string())?;
                config.validate().map(|_| ()).map_err(|e| e.to_string())
            },
            fields_of(&ExperimentConfig::default()),
        ),
    ]
}

/// Values of every kind, most of them wrong for most fields.
fn hostile_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("1e300".to_string()),
        Just("-1e300".to_string()),
        Just("9223372036854775807".to_string()),
        Just("\"teleport\"".to_string()),
        Just("true".to_string()),
        Just("[]".to_string()),
        Just("[1, -2, 1e9]".to_string()),
        Just("{ a = 1 }".to_string()),
        Just("\"\u{1F916}\"".to_string()),
        any::<f64>().prop_filter("finite", |x| x.is_finite()).prop_map(|x| format!("{x:e}")),
        any::<i64>().prop_map(|x| x.to_string()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn config_loaders_refuse_bad_fields_by_name(which in 0usize..5, pick in any::<prop::sample::Index>(), value in hostile_value()) {
        let (name, load, fields) = &loaders()[which];
        let (section, key) = &fields[pick.index(fields.len())];
        let text = if section.is_empty() {
            format!("{key} = {value}\n")
        } else {
            format!("[{}]\n{key} = {value}\n", section.join("."))
        };
        // A panic fails the test; a refusal must name the field it refuses.
        if let Err(message) = load(&text) {
            prop_assert!(
                message.contains(key.as_str()),
                "{name}: `{}` refused without naming `{key}`: {message}", text.trim()
            );
        }
    }

    #[test]
    fn the_stats_csv_reader_never_panics(
        rows in prop::collection::vec(
            (prop_oneof![Just("orca"), Just("sac"), Just(""), Just("\"x,y\"")],
             prop_oneof![Just("1.5".to_string()), Just("nan".to_string()), Just("".to_string()),
                         Just("inf".to_string()), Just("abc".to_string()), any::<f64>().prop_map(|x| x.to_string())],
             prop::bool::ANY),
            0..40),
        header in prop_oneof![Just("policy,mean_empowerment"), Just("mean_empowerment,policy"), Just("policy"), Just("")],
    ) {
        let mut text = format!("{header}\n");
        for (group, value, extra) in rows {
            text += &if extra { format!("{group},{value},extra\n") } else { format!("{group},{value}\n") };
        }
        if let Ok(data) = GroupedData::from_csv(&text, "policy", "mean_empowerment") {
            let report = StatsReport::compute(&data);
            prop_assert!(report.kruskal.h.is_finite(), "accepted data must give finite statistics: {text}");
        }
    }
}

#[test]
fn the_stats_command_exits_2_on_hostile_csv_files() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        "",
        "\n\n",
        "policy,mean_empowerment\n",
        "policy,mean_empowerment\norca,nan\norca,1\norca,2\nsac,1\nsac,2\nsac,3\n",
        "policy,mean_empowerment\norca,1e400\norca,1\norca,2\nsac,1\nsac,2\nsac,3\n",
        "policy,mean_empowerment\norca\norca\norca\nsac,1\nsac,2\nsac,3\n",
        "\u{feff}policy,mean_empowerment\norca,1\n",
        "policy;mean_empowerment\norca;1\n",
    ];
    for (i, text) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.csv"));
        std::fs::write(&path, text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_empowernav"))
            .args(["stats", path.to_str().unwrap(), "--group", "policy", "--value", "mean_empowerment"])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{text:?}: {stderr}");
    }
}

#[test]
fn the_generated_cases_reach_every_loader_and_are_mostly_refused() {
    // The property above is only as good as its reach: every loader has fields, and hostile
    // values in them are refused (by name), not silently taken.
    let mut refused = 0;
    let mut total = 0;
    for (name, load, fields) in loaders() {
        assert!(fields.len() >= 5, "{name}: {} fields", fields.len());
        for (section, key) in &fields {
            for value in ["nan", "\"teleport\"", "-1e300"] {
                let text = if section.is_empty() {
                    format!("{key} = {value}\n")
                } else {
                    format!("[{}]\n{key} = {value}\n", section.join("."))
                };
                total += 1;
                if let Err(message) = load(&text) {
                    refused += 1;
                    assert!(message.contains(key.as_str()), "{name}: {text}: {message}");
                }
            }
        }
    }
    assert!(refused * 10 >= total * 9, "only {refused} of {total} hostile values refused");
}
