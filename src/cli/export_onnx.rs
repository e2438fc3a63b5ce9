//! `empowernav export-onnx`: the shipped SAC actor (or a tiny example) as an ONNX graph of the
//! policy contract, run once before it is written.

use std::path::{Path, PathBuf};

use super::{CliError, check_out_file, input};

/// `empowernav export-onnx`'s flags.
#[derive(clap::Args)]
pub struct ExportOnnxArgs {
    /// The policy to export: sac (the shipped actor; only SAC among ours is one network from
    /// observation to action), or example (a tiny graph: always straight along +y).
    #[arg(long, value_parser = ["sac", "example"])]
    policy: String,
    /// The SAC model folder.
    #[arg(long, default_value = "assets/models/sac")]
    model: PathBuf,
    /// The ONNX file to write.
    #[arg(long)]
    out: PathBuf,
}

impl ExportOnnxArgs {
    pub fn run(&self) -> Result<(), CliError> {
        export_onnx(&self.policy, &self.model, &self.out)
    }
}

/// `empowernav export-onnx --policy sac --out sac.onnx`.
fn export_onnx(policy: &str, model: &Path, out: &Path) -> Result<(), CliError> {
    check_out_file("--out", out)?;
    let (m, bytes) = if policy == "example" {
        let m = empowernav::config::sac::SacNetworkConfig::default().humans_observed;
        (m, empowernav::policy::onnx_policy::straight_example(m).encode())
    } else {
        let (actor, config) =
            empowernav::policy::sac::load_sac(model).map_err(|e| input(format!("--model: {e}")))?;
        let m = config.network.humans_observed;
        (m, empowernav::policy::sac::actor_onnx(&actor, &config.network).encode())
    };
    // The file is run once before it is written: what is written is a graph that runs.
    let run =
        empowernav::onnx::Runnable::from_bytes(&bytes).map_err(|e| CliError::Run(anyhow::anyhow!(e)))?;
    // A write that fails (a full disk) is a failure of the machine: exit 1, as everywhere.
    empowernav::store::write_atomic(out, &bytes)
        .map_err(|e| CliError::Run(anyhow::anyhow!("cannot write: {e}")))?;
    eprintln!(
        "{policy} ({m} humans observed) -> {}: {} bytes, input observation [batch, {}], output action [batch, {}]",
        out.display(),
        bytes.len(),
        run.input_width,
        run.output_width
    );
    Ok(())
}
