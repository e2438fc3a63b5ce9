//! `empowernav`: the evaluation CLI (and, with the `gui` feature, the visualiser); the commands
//! are in `cli/`, one file each.
//!
//! Exit codes: 0 success, 1 a run failed, 2 bad input (flags, config, scene files).

mod cli;

use std::process::ExitCode;

use clap::Parser;

/// The networks allocate a fresh buffer for each layer's output at every step; mimalloc reuses
/// freed ones where glibc's malloc returns the large ones to the OS and zeroes new pages again.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let result = match &cli.command {
        None => cli::default_job(),
        Some(command) => command.run(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:#}");
            match e {
                cli::CliError::Input(_) => ExitCode::from(2),
                cli::CliError::Run(_) => ExitCode::from(1),
            }
        }
    }
}
