//! No code: this crate exists for its Cargo.toml (one set of features for every native build).
