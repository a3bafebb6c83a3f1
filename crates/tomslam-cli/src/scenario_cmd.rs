//! `tomslam scenario`: print the embedded scenario, or check a file.

use anyhow::Result;
use clap::Subcommand;
use std::path::PathBuf;

/// Scenario subcommands.
#[derive(Subcommand)]
pub enum ScenarioCommand {
    /// Print the embedded corridor scenario as an editable TOML file
    /// (`tomslam scenario show > my.toml`, edit, then pass `--scenario my.toml`).
    Show,
    /// Parse and validate a scenario file; prints the checked values or the first error.
    Check {
        /// The TOML file.
        file: PathBuf,
    },
}

/// Runs a scenario subcommand.
pub fn run(cmd: &ScenarioCommand) -> Result<()> {
    match cmd {
        ScenarioCommand::Show => {
            say_raw!("{}", tomslam::scenario::CORRIDOR_TOML);
            Ok(())
        }
        ScenarioCommand::Check { file } => {
            let s = crate::common::load_scenario(Some(file))?;
            say!(
                "{}: valid — {} walls, {} beacons, path {:.2} m, {} actions, δ = {}",
                file.display(),
                s.world.walls.len(),
                s.world.beacons.len(),
                s.d0_m(),
                s.actions.len(),
                s.task.delta
            );
            Ok(())
        }
    }
}
