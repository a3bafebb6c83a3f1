//! `tomslam scenario`: list, print or export the embedded scenarios, or check a file.

use anyhow::Result;
use clap::Subcommand;
use std::path::PathBuf;

/// Scenario subcommands.
#[derive(Subcommand)]
pub enum ScenarioCommand {
    /// Print an embedded scenario as an editable TOML file (`tomslam scenario show paper >
    /// my.toml`, edit, then pass `--scenario my.toml`): `corridor` (default; its values are
    /// the defaults of omitted fields), `paper` (calibrated towards the paper's published
    /// model; every speed driven all the way forward passes δ) or `office` (an office floor
    /// on an embedded occupancy-grid map, a path planned through two destinations to a third).
    Show {
        /// The embedded scenario: `corridor`, `paper` or `office`.
        #[arg(default_value = "corridor")]
        name: String,
    },
    /// Write an embedded scenario as files into a folder: `NAME.toml` and, for a scenario on
    /// an embedded map, the map's YAML file and image beside it, named by the TOML's
    /// `world.map`; `--scenario DIR/NAME.toml` then runs the same scenario from the files.
    Export {
        /// The embedded scenario: `corridor`, `paper` or `office`.
        name: String,
        /// The folder to write (new, empty, or one tomslam wrote).
        dir: PathBuf,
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
        ScenarioCommand::Export { name, dir } => {
            let files = tomslam::scenario::export_files(name)?;
            let out = tomslam::output::OutDir::new("DIR", dir, &crate::common::Inputs::new())?;
            for (file, bytes) in &files {
                tomslam::output::write_file(&out.path().join(file), bytes)?;
            }
            let target = out.commit()?;
            for (file, _) in &files {
                say!("wrote {}", target.join(file).display());
            }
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
