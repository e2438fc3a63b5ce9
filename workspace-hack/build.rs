// Empty: Cargo resolves `[build-dependencies]` only for a package with a build script, and this
// crate's are there to unify the features of proc-macro dependencies (see Cargo.toml).
fn main() {}
