//! Every random stream in one home, each seeded explicitly (no global RNG): numpy's legacy
//! MT19937 stream for CrowdNav's scenes, and the noise for sampling (Monte Carlo estimates,
//! exploration, mini-batches). Plain Rust, no bevy, no burn.

pub mod noise;
pub mod numpy;

pub use noise::NoiseRng;
pub use numpy::NumpyRandomState;
