//! Helpers shared by the CLI tests.

use assert_cmd::Command;

/// The `tomslam` binary built for this test run.
pub fn tomslam() -> Command {
    Command::cargo_bin("tomslam").unwrap()
}
