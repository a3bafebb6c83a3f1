//! `tomslam scenario`: print the embedded scenario, or check a file.

use anyhow::Result;
use clap::Subcommand;
use std::path::PathBuf;

/// Scenario subcommands.
#[derive(Subcommand)]
pub enum ScenarioCommand {
    /// Print an embedded scenario as an editable TOML file (`tomslam scenario show paper >
    /// my.toml`, edit, then pass `--scenario my.toml`): `corridor` (default; its values are
    /// the defaults of omitted fields) or `paper` (calibrated towards the paper's published
    /// model; every speed driven all the way forward passes δ).
    Show {
        /// The embedded scenario: `corridor` or `paper`.
        #[arg(default_value = "corridor")]
        name: String,
    },
    /// List the embedded scenarios.
    List,
    /// Parse and validate a scenario file; prints the checked values or the first error.
    Check {
        /// The TOML file.
        file: PathBuf,
    },
}

/// Runs a scenario subcommand.
pub fn run(cmd: &ScenarioCommand) -> Result<()> {
    match cmd {
        ScenarioCommand::Show { name } => {
            let Some(text) = tomslam::scenario::embedded_toml(name) else {
                // The library's error lists the names there are.
                tomslam::scenario::Scenario::embedded(name)?;
                anyhow::bail!("no embedded scenario `{name}`");
            };
            say_raw!("{text}");
            Ok(())
        }
        ScenarioCommand::List => {
            for (name, text) in tomslam::scenario::EMBEDDED {
                let s = tomslam::scenario::Scenario::from_toml_str(text)?;
                say!(
                    "{name}: {} beacons, path {:.2} m, δ = {}",
                    s.world.beacons.len(),
                    s.d0_m(),
                    s.task.delta
                );
            }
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
