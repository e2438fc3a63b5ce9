//! `empowernav orca-replay`: an RVO2 reference scene replayed by our ORCA, our trajectory written.

use std::path::{Path, PathBuf};

use super::{CliError, check_out_file, input};

/// `empowernav orca-replay`'s flags.
#[derive(clap::Args)]
pub struct OrcaReplayArgs {
    /// The scene, in the schema of tests/data/orca.
    scene: PathBuf,
    /// Where to write our trajectory (same schema).
    #[arg(long)]
    out: PathBuf,
}

impl OrcaReplayArgs {
    pub fn run(&self) -> Result<(), CliError> {
        orca_replay(&self.scene, &self.out)
    }
}

fn orca_replay(scene: &Path, out: &Path) -> Result<(), CliError> {
    check_out_file("--out", out)?;
    let text = empowernav::config::read_file(scene, empowernav::input::MAX_SCENE_BYTES, "scene file")
        .map_err(input)?;
    let reference: empowernav::orca::replay::Scene = serde_json::from_str(&text)
        .map_err(|e| input(format!("scene {}: not an orca_ref_v1 scene: {e}", scene.display())))?;
    let steps = reference.replay().map_err(input)?;
    let ours = reference.with_steps(steps);
    let json = serde_json::to_string_pretty(&ours).expect("the scene should serialize");
    empowernav::store::write_atomic(out, json.as_bytes())
        .map_err(|e| anyhow::anyhow!("cannot write: {e}"))?;
    eprintln!("wrote {} ({} steps, {} agents)", out.display(), ours.num_steps, ours.num_agents);
    Ok(())
}
