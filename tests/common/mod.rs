//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The reference data copied into the repository (`tests/data/README.md` names its provenance).
pub fn reference_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    assert!(dir.is_dir(), "reference data not found at {}", dir.display());
    dir
}

/// The JSON files of one reference folder, sorted, `index.json` left out.
pub fn reference_files(folder: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(reference_dir().join(folder))
        .expect("reference folder should be readable")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .filter(|p| p.file_name().is_some_and(|n| n != "index.json"))
        .collect();
    files.sort();
    files
}

/// Rewrites a model folder's `SHA256SUMS` after a test edited it on purpose, so the check under
/// test (a config that does not fit its weights) is reached rather than the checksum's.
pub fn reseal(dir: &std::path::Path, weights: &str) {
    let sum = |name: &str| empowernav::store::sha256_hex(&std::fs::read(dir.join(name)).unwrap());
    let text = format!("{}  {weights}\n{}  config.toml\n", sum(weights), sum("config.toml"));
    std::fs::write(dir.join("SHA256SUMS"), text).unwrap();
}

/// Runs the binary with `args` from the repository's folder, with no display (so `gui` and the
/// default job take their headless paths).
pub fn empowernav(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the binary should run")
}
