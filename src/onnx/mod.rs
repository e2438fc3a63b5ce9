//! ONNX policy graphs (plain Rust, no bevy, no burn): reading and writing the file format
//! ([`model`], on the protobuf wire format of [`proto`]) and running the operators an exported
//! MLP policy uses ([`run`]). Small enough to compile in seconds and to ship in the browser build;
//! a graph outside its operator set is refused by name.

pub mod model;
pub mod proto;
pub mod run;

pub use model::Model;
pub use run::{OnnxError, Runnable};
