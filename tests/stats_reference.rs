//! Our statistics against scipy / scikit-posthocs (tests/data/stats, copied from the reference libraries).

mod common;

use empowernav::stats::*;
use serde_json::Value;

fn cases(name: &str) -> Vec<Value> {
    let path = common::reference_dir().join(format!("stats/{name}.json"));
    let file: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    file["cases"].as_array().unwrap().clone()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn groups(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(floats).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { (a - b).abs() / b.abs().max(f64::MIN_POSITIVE) }
}

#[test]
fn shapiro_wilk_matches_scipy() {
    let (mut worst_w, mut worst_p) = (0.0f64, 0.0f64);
    for c in cases("shapiro") {
        let id = c["id"].as_str().unwrap();
        let r = shapiro(&floats(&c["x"])).unwrap();
        let (w, p) = (c["w"].as_f64().unwrap(), c["p_value"].as_f64().unwrap());
        if c["n"].as_u64() == Some(3) && (w - 0.75).abs() < 1e-12 {
            // At W's minimum for n = 3 scipy's p is rounding noise: compare absolutely.
            assert!((r.w - w).abs() < 1e-15 && (r.p - p).abs() < 1e-15, "{id}: {r:?}");
            continue;
        }
        assert!(rel(r.w, w) < 1e-8, "{id}: W {} vs {w}", r.w);
        assert!(rel(r.p, p) < 1e-5 || (r.p - p).abs() < 1e-12, "{id}: p {} vs {p}", r.p);
        worst_w = worst_w.max(rel(r.w, w));
        worst_p = worst_p.max(rel(r.p, p));
    }
    eprintln!("Shapiro-Wilk: worst relative error W {worst_w:e}, p {worst_p:e}");
}

#[test]
fn kruskal_wallis_matches_scipy() {
    for c in cases("kruskal") {
        let id = c["id"].as_str().unwrap();
        let r = kruskal(&groups(&c["groups"]));
        match (c["h"].as_f64(), c["p_value"].as_f64()) {
            (Some(h), Some(p)) => {
                assert!(rel(r.h, h) < 1e-12, "{id}: H {} vs {h}", r.h);
                assert!(rel(r.p, p) < 1e-9, "{id}: p {} vs {p}", r.p);
            }
            _ => assert!(r.h.is_nan() && r.p.is_nan(), "{id}: all identical gives NaN, as scipy"),
        }
    }
}

#[test]
fn dunn_matches_scikit_posthocs() {
    for c in cases("dunn") {
        let id = c["id"].as_str().unwrap();
        let g = groups(&c["groups"]);
        for (key, adjustment) in [
            ("p_unadjusted", Adjustment::None),
            ("p_bonferroni", Adjustment::Bonferroni),
            ("p_holm", Adjustment::Holm),
        ] {
            let ours = dunn(&g, adjustment);
            for (i, row) in c[key].as_array().unwrap().iter().enumerate() {
                for (j, p) in floats(row).into_iter().enumerate() {
                    assert!(rel(ours[i][j], p) < 1e-9, "{id} {key}[{i}][{j}]: {} vs {p}", ours[i][j]);
                }
            }
        }
    }
}

#[test]
fn mann_whitney_matches_scipy() {
    for c in cases("mannwhitney") {
        let id = c["id"].as_str().unwrap();
        let r = mann_whitney(&floats(&c["x"]), &floats(&c["y"]));
        assert_eq!(r.u1, c["u1"].as_f64().unwrap(), "{id}");
        assert_eq!(r.exact, c["method_resolved"] == "exact", "{id}");
        let p = c["p_value"].as_f64().unwrap();
        assert!(rel(r.p, p) < 1e-9, "{id}: p {} vs {p}", r.p);
    }
}

#[test]
fn violin_kde_and_percentiles_match_scipy_and_numpy() {
    for c in cases("violin") {
        let id = c["id"].as_str().unwrap();
        let x = floats(&c["x"]);
        let grid = floats(&c["grid"]);
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(linspace(lo, hi, grid.len()), grid, "{id}: grid");
        assert!(rel(scott_bandwidth(&x), c["kernel_bandwidth"].as_f64().unwrap()) < 1e-12, "{id}");
        for (ours, theirs) in gaussian_kde(&x, &grid).iter().zip(floats(&c["density"])) {
            assert!(rel(*ours, theirs) < 1e-10, "{id}: density {ours} vs {theirs}");
        }
        for (q, key) in [(25.0, "q25"), (50.0, "q50"), (75.0, "q75")] {
            assert_eq!(percentile(&x, q), c["percentiles"][key].as_f64().unwrap(), "{id}: {key}");
        }
    }
}

#[test]
fn edge_cases_behave_as_scipy() {
    // n = 3 equally spaced: W = 1, p = 1; constant data: W = 1, p = 1; fewer than 3: an error.
    let r = shapiro(&[1.0, 2.0, 3.0]).unwrap();
    assert!((r.w - 1.0).abs() < 1e-15 && (r.p - 1.0).abs() < 1e-12, "{r:?}");
    assert_eq!(shapiro(&[2.0; 10]).unwrap(), ShapiroResult { w: 1.0, p: 1.0 });
    assert!(shapiro(&[1.0, 2.0]).is_err());
    // All groups identical: H is NaN (scipy); identical distributions: p near 1.
    assert!(kruskal(&[vec![1.0; 5], vec![1.0; 4]]).h.is_nan());
}

#[test]
fn friedman_and_its_post_hoc_tests_match_scipy_and_scikit_posthocs() {
    let (mut worst_nemenyi, mut worst_conover) = (0.0f64, 0.0f64);
    for c in cases("friedman") {
        let id = c["id"].as_str().unwrap();
        let rows = groups(&c["rows"]);
        if c["statistic"].is_null() {
            // k = 2: scipy refuses; so do we, with a message naming the treatments.
            let err = friedman(&rows).unwrap_err().to_string();
            assert!(err.contains("treatments"), "{id}: {err}");
            continue;
        }
        let f = friedman(&rows).unwrap();
        let want = c["statistic"].as_f64().unwrap();
        assert!(rel(f.statistic, want) < 1e-9, "{id} statistic: {} vs {want}", f.statistic);
        let want = c["p_value"].as_f64().unwrap();
        assert!(rel(f.p, want) < 1e-9, "{id} p: {} vs {want}", f.p);
        let want = c["kendall_w"].as_f64().unwrap();
        assert!(rel(f.kendall_w, want) < 1e-9, "{id} W: {} vs {want}", f.kendall_w);
        let nemenyi = nemenyi_friedman(&rows).unwrap();
        let conover = conover_friedman(&rows, Adjustment::Holm).unwrap();
        for (i, row) in c["nemenyi"].as_array().unwrap().iter().enumerate() {
            for (j, p) in floats(row).into_iter().enumerate() {
                let err = (nemenyi[i][j] - p).abs();
                worst_nemenyi = worst_nemenyi.max(err);
                assert!(err < 1e-6, "{id} nemenyi[{i}][{j}]: {} vs {p}", nemenyi[i][j]);
            }
        }
        for (i, row) in c["conover_holm"].as_array().unwrap().iter().enumerate() {
            for (j, p) in floats(row).into_iter().enumerate() {
                let err = rel(conover[i][j], p);
                worst_conover = worst_conover.max(err);
                assert!(err < 1e-9, "{id} conover_holm[{i}][{j}]: {} vs {p}", conover[i][j]);
            }
        }
    }
    eprintln!("worst Nemenyi |error| {worst_nemenyi:.1e}, worst Conover relative error {worst_conover:.1e}");
}

#[test]
fn wilcoxon_signed_rank_matches_scipy() {
    for c in cases("wilcoxon") {
        let id = c["id"].as_str().unwrap();
        let (x, y) = (floats(&c["x"]), floats(&c["y"]));
        let zero_method = ZeroMethod::parse(c["zero_method"].as_str().unwrap()).unwrap();
        for (key, method) in [("auto", WilcoxonMethod::Auto), ("approx", WilcoxonMethod::Approx)] {
            let r = wilcoxon(&x, &y, zero_method, method).unwrap();
            let want = &c["results"][key];
            let (s, p) = (want["statistic"].as_f64().unwrap(), want["p_value"].as_f64().unwrap());
            assert!(rel(r.statistic, s) < 1e-9, "{id} {key} statistic: {} vs {s}", r.statistic);
            assert!(rel(r.p, p) < 1e-9, "{id} {key} p: {} vs {p}", r.p);
            assert_eq!(r.zeros, c["zeros"].as_u64().unwrap() as usize, "{id}");
            let rb = c["rank_biserial"].as_f64().unwrap();
            assert!((r.rank_biserial - rb).abs() < 1e-12, "{id} rank-biserial: {} vs {rb}", r.rank_biserial);
        }
    }
}
