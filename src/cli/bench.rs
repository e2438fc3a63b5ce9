//! `empowernav bench`: speed, measured (episodes/s, one ORCA step, scoring, stats).

use super::{CliError, input};

/// `empowernav bench`'s flags.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Seconds spent on each measurement, 0.01..=3600.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    seconds: f64,
    /// Only this group of lines.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(empowernav::bench::GROUPS))]
    only: Option<String>,
}

impl BenchArgs {
    pub fn run(&self) -> Result<(), CliError> {
        let seconds = self.seconds;
        if !(seconds.is_finite() && (0.01..=3600.0).contains(&seconds)) {
            return Err(input(format!("--seconds {seconds} is out of range: allowed 0.01..=3600")));
        }
        empowernav::bench::run(seconds, self.only.as_deref());
        Ok(())
    }
}
