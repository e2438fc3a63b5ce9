//! EmpowerNav: CrowdNav-exact crowd simulation, robot navigation policies, and human empowerment.
//!
//! The modules, bottom up; each imports only from the ones above it in this list
//! (`docs/ARCHITECTURE.md`, checked by `tests/layering.rs`):
//!
//! - [`rng`]: every random stream: numpy's MT19937 (CrowdNav's scenes) and the sampling noise;
//! - [`input`]: a user's input files read safely (regular files, capped) and the one CSV reader;
//! - [`orca`]: RVO2's ORCA in `f32`, line for line (plain Rust);
//! - [`walls`]: a scene's static obstacles: RVO2's polygons, parry2d's contacts, sweeps and rays
//!   (plain Rust);
//! - [`scenario`]: CrowdNav's scene generators, the walled scenarios, the seed sets (plain Rust);
//! - [`metrics`]: per-episode metrics, CrowdNav's summary, Mean Empowerment's rule (plain Rust);
//! - [`stats`]: Shapiro-Wilk, Kruskal-Wallis, Dunn, Mann-Whitney, KDE (plain Rust);
//! - [`onnx`]: ONNX policy graphs read, written and run (plain Rust);
//! - [`config`]: every TOML configuration and its validation;
//! - [`store`]: atomic file writes and model folders (weights + the config they fit);
//! - [`empowerment`]: occupancy maps, the source / transition / planning networks, E_hat;
//! - [`policy`]: the robot's policies (ORCA, Linear, SARL, SAC) with their networks and loaders;
//! - [`sim`]: the ECS world, its step schedule, scoring, and the environment API ([`sim::Env`]);
//! - [`picture`]: an episode as a GIF, the empowerment plot as PNG / SVG (drawn by hand, the same
//!   bytes natively and in the browser);
//! - [`learn`]: training SARL and SAC, collecting the estimator's data (native only, as are
//!   `experiment` and `bench`: the browser build is inference and rendering);
//! - [`experiment`]: parallel evaluation, results files, the paper's experiment, figures, report;
//! - [`live`]: the visualiser's session without rendering (settings, commands, plotted series);
//! - [`gui`]: (feature `gui`) rendering, panels, plots, teaching view, capture;
//! - [`bench`]: `empowernav bench`, speed printed as numbers.

pub mod input;
pub mod rng;

pub mod metrics;
pub mod onnx;
pub mod orca;
pub mod palette;
pub mod stats;
pub mod walls;

pub mod scenario;

pub mod config;
pub mod store;

pub mod empowerment;
pub mod picture;
pub mod policy;
pub mod sim;

// Native only: training, the experiment and the benchmark (the browser build runs inference).
#[cfg(not(target_arch = "wasm32"))]
pub mod experiment;
#[cfg(not(target_arch = "wasm32"))]
pub mod learn;
pub mod live;

#[cfg(not(target_arch = "wasm32"))]
pub mod bench;
#[cfg(feature = "gui")]
pub mod gui;

pub use config::Config;
pub use sim::{Env, SimStep};
