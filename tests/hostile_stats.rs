//! `empowernav stats` under hostile CSVs (issue "Nothing silently wrong, again", items 7, 8, 11,
//! 17, 19, 20, 28): quoted fields read as RFC 4180 says, a duplicated column, a BOM, values that do
//! not parse or would overflow, files that are not files, two groups compared seed by seed, and
//! tests the data cannot give. Exit 2 naming the file and the line, or exit 0 with the reason.

use std::path::Path;
use std::process::{Command, Output};

fn empowernav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_empowernav")).args(args).output().expect("the binary should run")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// `stats FILE --group g --value v [extra]`, its JSON parsed where it succeeded.
fn stats(dir: &Path, file: &str, extra: &[&str]) -> (Output, Option<serde_json::Value>) {
    let json = dir.join("out.json");
    let _ = std::fs::remove_file(&json);
    let mut args = vec!["stats", file, "--group", "g", "--value", "v", "--json", json.to_str().unwrap()];
    args.extend(extra);
    let o = empowernav(&args);
    let parsed = std::fs::read_to_string(&json).ok().map(|t| serde_json::from_str(&t).unwrap());
    (o, parsed)
}

#[test]
fn quoted_fields_are_read_whole_and_a_value_that_does_not_parse_names_its_line() {
    let dir = tempfile::tempdir().unwrap();
    // "-1,178842" is one field (not -1), and "sac, 2" one group name (not "sac").
    let quoted = write(
        dir.path(),
        "q.csv",
        "g,v\nsac,1\nsac,2\nsac,3\n\"sac, 2\",4\n\"sac, 2\",5\n\"sac, 2\",\"-1,178842\"\n",
    );
    let (o, _) = stats(dir.path(), &quoted, &[]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("q.csv") && e.contains("line 7") && e.contains("`-1,178842`"), "{e}");
    // With a number there, the quoted group is its own group of three.
    let groups =
        write(dir.path(), "g.csv", "g,v\nsac,1\nsac,2\nsac,3\n\"sac, 2\",4\n\"sac, 2\",5\n\"sac, 2\",6\n");
    let (o, json) = stats(dir.path(), &groups, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(json.unwrap()["groups"], serde_json::json!(["sac", "sac, 2"]));
}

#[test]
fn a_duplicated_column_is_refused_and_a_bom_is_not_part_of_a_name() {
    let dir = tempfile::tempdir().unwrap();
    let twice = write(dir.path(), "twice.csv", "g,v,v\na,1,9\na,2,9\na,3,9\nb,4,9\nb,5,9\nb,6,9\n");
    let (o, _) = stats(dir.path(), &twice, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("twice.csv") && stderr(&o).contains("names column `v` twice"),
        "{}",
        stderr(&o)
    );
    let bom = write(dir.path(), "bom.csv", "\u{feff}g,v\na,1\na,2\na,3\nb,4\nb,5\nb,6\n");
    let (o, json) = stats(dir.path(), &bom, &[]);
    assert!(o.status.success(), "the first column is `g`, not `\\u{{feff}}g`: {}", stderr(&o));
    assert_eq!(json.unwrap()["groups"], serde_json::json!(["a", "b"]));
}

#[test]
fn values_whose_differences_would_overflow_are_refused_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let huge = write(dir.path(), "huge.csv", "g,v,b\na,1,1\nb,1e308,1\na,2,2\nb,-1e308,2\na,3,3\nb,3,3\n");
    for extra in [&[][..], &["--block", "b"][..]] {
        let (o, _) = stats(dir.path(), &huge, extra);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {e}");
        assert!(e.contains("line 3") && e.contains("1e308") && e.contains("±1e150"), "{e}");
    }
}

#[test]
fn what_is_not_a_regular_file_is_refused_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    for path in ["/dev/zero", dir.path().to_str().unwrap()] {
        let (o, _) = stats(dir.path(), path, &[]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{path}: {e}");
        assert!(e.contains(path) && e.contains("not a regular file"), "{path}: {e}");
    }
    // A FIFO would block a reader forever.
    let fifo = dir.path().join("fifo.csv");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let (o, _) = stats(dir.path(), fifo.to_str().unwrap(), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn two_groups_seed_by_seed_get_wilcoxon_its_effect_size_and_an_interval() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("g,v,b\n");
    for b in 0..30 {
        text += &format!("mine,{},{b}\nbaseline,{},{b}\n", 1.0 + b as f64 * 0.1, 0.5 + (b % 7) as f64 * 0.1);
    }
    let file = write(dir.path(), "two.csv", &text);
    let (o, json) = stats(dir.path(), &file, &["--block", "b"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    let json = json.unwrap();
    let w = &json["wilcoxon"];
    assert!(w["p"][0][1].as_f64().unwrap() < 0.01, "mine is higher on every seed: {w}");
    assert_eq!(w["rank_biserial"][0][1].as_f64(), Some(1.0));
    let (lo, m, hi) = (
        json["paired_differences"]["ci_low"][0][1].as_f64().unwrap(),
        json["paired_differences"]["median"][0][1].as_f64().unwrap(),
        json["paired_differences"]["ci_high"][0][1].as_f64().unwrap(),
    );
    assert!(lo <= m && m <= hi && lo > 0.0, "[{lo}, {hi}] around {m}");
    assert!(json["friedman"].is_null());
    assert!(out.contains("Friedman, Nemenyi and Conover: need at least 3 groups (2 here)"), "{out}");
}

#[test]
fn identical_samples_and_tests_the_data_cannot_give_end_with_exit_0_and_say_why() {
    let dir = tempfile::tempdir().unwrap();
    // Two identical policies beside a third: W = 0, p = 1, r = 0 for the identical pair.
    let mut text = String::from("g,v,b\n");
    for b in 0..6 {
        text += &format!("orca,{},{b}\nsame,{},{b}\nlinear,{},{b}\n", b as f64, b as f64, b as f64 + 0.5);
    }
    let file = write(dir.path(), "same.csv", &text);
    let (o, json) = stats(dir.path(), &file, &["--block", "b"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json = json.unwrap();
    let w = &json["wilcoxon"];
    assert_eq!(
        (w["statistic"][0][1].as_f64(), w["p"][0][1].as_f64(), w["rank_biserial"][0][1].as_f64()),
        (Some(0.0), Some(1.0), Some(0.0))
    );
    // Every block ranks the groups alike: Conover's variance is gone, the rest stand.
    let not = json["not_computable"].as_array().unwrap();
    assert!(not.iter().any(|n| n.as_str().unwrap().starts_with("Conover:")), "{json}");
    assert!(json["friedman"]["statistic"].as_f64().unwrap().is_finite());
    assert!(String::from_utf8_lossy(&o.stdout).contains("not computable: Conover"));
}
