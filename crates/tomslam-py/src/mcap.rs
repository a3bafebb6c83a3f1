//! `simulate(..., mcap=FILE)`: the run as an MCAP recording, as `tomslam simulate --mcap FILE`
//! writes it.

use crate::errors::Failure;
use std::path::Path;
use tomslam::mission::{MissionLog, RunOptions};
use tomslam::report::mcap::{export_options, write_mcap};
use tomslam::scenario::Scenario;

/// The run options of `simulate`: the command line's, recording what the MCAP export needs
/// when `mcap` is set.
pub fn run_options(scenario: &Scenario, seed: u64, mcap: bool) -> RunOptions {
    if mcap {
        export_options(scenario, seed)
    } else {
        RunOptions {
            seed,
            ..RunOptions::default()
        }
    }
}

/// Checks, before the mission, that `path` may be written (see [`tomslam::output`]): new or a
/// regular file, not a device, FIFO, folder or symbolic link.
pub fn check(path: &Path) -> Result<(), Failure> {
    tomslam::output::check_file("mcap =", path, &tomslam::output::Inputs::new())
        .map_err(|e| Failure::other(e.to_string()))
}

/// Writes the MCAP recording to `path` through a staging file renamed into place.
pub fn write_file(path: &Path, scenario: &Scenario, log: &MissionLog) -> Result<(), Failure> {
    tomslam::output::write_file_with(path, |w| {
        write_mcap(w, scenario, log)
            .map(|_| ())
            .map_err(std::io::Error::other)
    })
    .map_err(|e| Failure::other(format!("mcap = {}: {e}", path.display())))
}
