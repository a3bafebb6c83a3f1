//! End-to-end tests of the `tomslam` binary, in one test binary.

mod common;

mod cli_bag;
mod cli_bank;
mod cli_calibrate;
mod cli_consistency;
mod cli_fit;
mod cli_limits;
mod cli_map;
mod cli_mcap;
mod cli_office;
mod cli_outputs;
mod cli_plan;
mod cli_policy;
mod cli_reproduce;
mod cli_robustness;
mod cli_simulate;
mod cli_solve;
mod cli_sweep;
mod docs;
