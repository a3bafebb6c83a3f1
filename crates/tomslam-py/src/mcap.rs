//! `simulate(..., mcap=FILE)`: the run as an MCAP recording, as `tomslam simulate --mcap FILE`
//! writes it.

use crate::errors::Failure;
use std::path::{Path, PathBuf};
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

/// Writes the MCAP recording to `path` through a temporary file renamed into place.
pub fn write_file(path: &Path, scenario: &Scenario, log: &MissionLog) -> Result<(), Failure> {
    let what =
        |e: &dyn std::fmt::Display| Failure::other(format!("mcap = {}: {e}", path.display()));
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    let tmp = PathBuf::from(tmp);
    let written = std::fs::File::create(&tmp)
        .map_err(|e| what(&format!("cannot create the file: {e}")))
        .and_then(|file| {
            write_mcap(std::io::BufWriter::new(file), scenario, log).map_err(|e| what(&e))
        })
        .and_then(|w| w.into_inner().map_err(|e| what(e.error())))
        .and_then(|f| f.sync_all().map_err(|e| what(&e)));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|e| what(&e))
}
