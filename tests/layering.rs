//! The house stays as built (docs/ARCHITECTURE.md): every top-level module of `src/` imports only
//! from modules in tiers below its own, so no module reaches up and no circle can form; the ground
//! tier is plain Rust (no bevy, no burn). Reads the source text; `main.rs` and its `cli/`,
//! `lib.rs` and `bin/` sit on top and may use anything.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The tiers, bottom up. A module may import only from a lower tier, never from its own.
const TIERS: &[&[&str]] = &[
    &["rng", "input", "palette"],
    &["orca", "metrics", "stats", "onnx"],
    &["walls"],
    &["scenario"],
    &["config"],
    &["store"],
    &["empowerment"],
    &["policy"],
    &["sim", "picture"],
    &["learn", "experiment", "live"],
    &["gui", "bench"],
];

/// Ground modules: plain Rust.
const PLAIN: &[&str] = &["rng", "input", "palette", "orca", "walls", "scenario", "metrics", "stats", "onnx"];

fn tier_of(module: &str) -> Option<usize> {
    TIERS.iter().position(|tier| tier.contains(&module))
}

/// Code lines of a Rust file, comments dropped (a doc link is not a dependency).
fn code(text: &str) -> String {
    text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// The top-level modules a file's code names through `crate::` (and `use crate::{a, b}`), and
/// through `super::` where that climbs to the crate root. `depth` is how deep the file sits
/// below its top-level module's folder (0 for `src/m.rs` and `src/m/mod.rs`).
fn imported_modules(code: &str, depth: usize) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let ident = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    let mut prefixes = vec!["crate::".to_string()];
    prefixes.push(format!("{}super::", "super::".repeat(depth)));
    for prefix in &prefixes {
        for (at, _) in code.match_indices(prefix.as_str()) {
            // `super::super::` also contains `super::`: only whole prefixes count.
            if prefix.starts_with("super") && code[..at].ends_with("super::") {
                continue;
            }
            let rest = &code[at + prefix.len()..];
            if let Some(group) = rest.strip_prefix('{') {
                // Top-level names of the group: each item's text at brace depth 0, up to the
                // group's own closing brace.
                let mut depth = 0;
                let mut item = String::new();
                for c in group.chars() {
                    match c {
                        '{' => depth += 1,
                        '}' if depth == 0 => break,
                        '}' => depth -= 1,
                        ',' if depth == 0 => {
                            found.insert(ident(item.trim()));
                            item.clear();
                        }
                        _ if depth == 0 => item.push(c),
                        _ => {}
                    }
                }
                found.insert(ident(item.trim()));
            } else {
                found.insert(ident(rest));
            }
        }
    }
    found.retain(|m| !m.is_empty() && m != "self");
    found
}

/// Every `.rs` file under `dir`, with its depth below `dir`.
fn rust_files(dir: &Path, depth: usize, out: &mut Vec<(PathBuf, usize)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, depth + 1, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let is_mod = path.file_name().is_some_and(|n| n == "mod.rs");
            out.push((path, if is_mod { depth } else { depth + 1 }));
        }
    }
}

/// The top-level modules of `src/` and what each imports from the others.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut graph = BTreeMap::new();
    for entry in std::fs::read_dir(src).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if ["main", "cli", "lib", "bin"].contains(&name.as_str()) {
            continue;
        }
        let mut files = Vec::new();
        if path.is_dir() {
            rust_files(&path, 0, &mut files);
        } else {
            files.push((path.clone(), 0));
        }
        let mut imports = BTreeSet::new();
        for (file, depth) in files {
            imports.extend(imported_modules(&code(&std::fs::read_to_string(&file).unwrap()), depth));
        }
        imports.remove(&name);
        graph.insert(name, imports);
    }
    graph
}

/// What breaks the layering: a module missing from the tiers, or an import that does not point
/// to a lower tier.
fn violations(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let mut bad = Vec::new();
    for (module, imports) in graph {
        let Some(tier) = tier_of(module) else {
            bad.push(format!("src/{module} is in no tier: place it in TIERS and docs/ARCHITECTURE.md"));
            continue;
        };
        for import in imports.iter().filter(|i| graph.contains_key(*i)) {
            match tier_of(import) {
                Some(t) if t < tier => {}
                _ => bad.push(format!("{module} imports {import}, which is not below it")),
            }
        }
    }
    bad
}

fn src() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn every_module_imports_only_from_below_it() {
    let graph = module_graph(&src());
    for (module, imports) in &graph {
        eprintln!("{module:<12} -> {}", imports.iter().cloned().collect::<Vec<_>>().join(", "));
    }
    let bad = violations(&graph);
    assert!(bad.is_empty(), "layering broken:\n{}", bad.join("\n"));
    // The rules the issue names, spelled out (they follow from the tiers).
    for (module, imports) in &graph {
        if module != "bench" && module != "gui" {
            assert!(!imports.contains("live"), "{module} imports live");
        }
        assert!(!imports.contains("learn"), "{module} imports learn: only the CLI may");
    }
}

#[test]
fn the_ground_tier_uses_neither_bevy_nor_burn() {
    for module in PLAIN {
        let dir = src().join(module);
        let mut files = Vec::new();
        if dir.is_dir() {
            rust_files(&dir, 0, &mut files);
        } else {
            files.push((src().join(format!("{module}.rs")), 0));
        }
        for (file, _) in files {
            let text = code(&std::fs::read_to_string(&file).unwrap());
            for word in ["bevy", "burn"] {
                assert!(!text.contains(word), "{} uses {word}", file.display());
            }
        }
    }
}

#[test]
fn the_checker_catches_an_upward_import_and_a_circle() {
    // A file of `policy` reaching up into `learn`, as the old loaders did.
    let imports = imported_modules(&code("use crate::learn::ValueNetwork;\nfn f() { crate::sim::x(); }"), 0);
    assert_eq!(imports, BTreeSet::from(["learn".to_string(), "sim".to_string()]));
    let graph = BTreeMap::from([
        ("policy".to_string(), imports),
        ("learn".to_string(), BTreeSet::from(["policy".to_string()])),
        ("sim".to_string(), BTreeSet::from(["policy".to_string()])),
    ]);
    let bad = violations(&graph);
    assert!(bad.iter().any(|b| b == "policy imports learn, which is not below it"), "{bad:?}");
    assert!(bad.iter().any(|b| b == "policy imports sim, which is not below it"), "{bad:?}");
    // Peers may not import each other (that is how a circle starts).
    let peers = BTreeMap::from([
        ("live".to_string(), BTreeSet::from(["experiment".to_string()])),
        ("experiment".to_string(), BTreeSet::new()),
    ]);
    assert_eq!(violations(&peers), vec!["live imports experiment, which is not below it".to_string()]);
    // Grouped imports, `super::` to the crate root, and comments.
    let grouped = imported_modules(&code("use crate::{sim::{Env, Step}, store};\n// crate::gui"), 0);
    assert_eq!(grouped, BTreeSet::from(["sim".to_string(), "store".to_string()]));
    assert_eq!(imported_modules("use super::super::live::x;", 1), BTreeSet::from(["live".to_string()]));
    assert!(imported_modules("use super::env::x;", 1).is_empty(), "super:: within the module");
    // A module nobody placed.
    let unplaced = BTreeMap::from([("newthing".to_string(), BTreeSet::new())]);
    assert_eq!(violations(&unplaced).len(), 1);
}

#[test]
fn main_only_parses_and_dispatches() {
    let main = std::fs::read_to_string(src().join("main.rs")).unwrap();
    let lines = main.lines().count();
    assert!(lines < 100, "main.rs has {lines} lines: each command belongs in src/cli/");
    assert!(src().join("cli/eval.rs").is_file() && src().join("cli/experiment.rs").is_file());
}

/// The functions of `src/` longer than `limit` lines, as `file: name (lines)`: a `fn` line and the
/// first line after it that closes it at its own indentation (rustfmt's layout).
fn long_functions(dir: &Path, limit: usize) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(dir, 0, &mut files);
    let mut long = Vec::new();
    for (file, _) in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let body = line.trim_start();
            let indent = &line[..line.len() - body.len()];
            let signature = body.trim_start_matches("pub ").trim_start_matches("pub(crate) ");
            let Some(rest) = signature.strip_prefix("fn ") else { continue };
            let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            let close = format!("{indent}}}");
            if let Some(end) = lines[i + 1..].iter().position(|l| *l == close)
                && end + 2 > limit
            {
                long.push(format!("{}: {name} ({} lines)", file.display(), end + 2));
            }
        }
    }
    long
}

#[test]
fn no_function_is_longer_than_120_lines_but_rvo2s_own() {
    let long: Vec<String> =
        long_functions(&src(), 120).into_iter().filter(|f| !f.contains(": add_obstacle_lines (")).collect();
    assert!(long.is_empty(), "split these by what they do:\n{}", long.join("\n"));
    assert!(!long_functions(&src(), 20).is_empty(), "the scanner finds functions");
}
