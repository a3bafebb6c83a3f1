//! `simulate(..., mcap=FILE)` and `simulate(..., bag=FILE)`: the run as an MCAP recording or
//! a ROS 2 bag, as `tomslam simulate --mcap FILE` and `--bag FILE` write them.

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

/// Writes the MCAP recording to `path` through a staging file renamed into place.
pub fn write_file(path: &Path, scenario: &Scenario, log: &MissionLog) -> Result<(), Failure> {
    tomslam::output::write_file_with(path, |w| {
        write_mcap(w, scenario, log)
            .map(|_| ())
            .map_err(std::io::Error::other)
    })
    .map_err(|e| Failure::other(format!("mcap = {}: {e}", path.display())))
}

/// Writes the ROS 2 bag to `path` through a staging file renamed into place.
pub fn write_bag_file(path: &Path, scenario: &Scenario, log: &MissionLog) -> Result<(), Failure> {
    tomslam::output::write_file_with(path, |w| {
        tomslam::bag::write_bag(w, scenario, log)
            .map(|_| ())
            .map_err(std::io::Error::other)
    })
    .map_err(|e| Failure::other(format!("bag = {}: {e}", path.display())))
}
