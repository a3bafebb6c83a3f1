//! The integration tests of the `tomslam` library, in one test binary (one link instead of one
//! per file), grouped by pipeline step.

// Single modules.
mod unit;
// Simulation and EKF-SLAM.
mod ekf_consistency;
mod ekf_consistency_loop;
mod ekf_first_estimates;
mod ekf_ideal;
mod ekf_jacobians;
mod ekf_sim;
mod ekf_update;
mod smoother;
mod smoother_consistency;
// Closed loop and behaviour of the default scenario.
mod bank;
mod behaviour;
mod fusion_gate;
mod legs;
mod mission;
// Occupancy-grid maps and paths planned on them.
mod astar_reference;
mod occupancy_map;
mod occupancy_oracle;
mod occupancy_route;
mod occupancy_scenario;
mod occupancy_sight;
mod occupancy_support;
mod office;
// Data collection, error-growth models and their fit.
mod bounds;
mod collect;
mod fit_nist;
mod fit_synthetic;
mod model_errors;
// Dynamic programming and the control law.
mod control_law;
mod controllers;
mod dp_bytes;
mod dp_invariants;
mod dp_oracle;
mod dp_paper;
// The pipeline end to end and the report.
mod pipeline;
mod robustness;
// The covariance planner.
mod plan_controller;
mod plan_dominance;
mod plan_excursion;
mod plan_filter;
mod plan_predict;
mod plan_revisits;
mod plan_sampled;
mod plan_search;
mod plan_support;
// Calibration of the simulator to the published model.
mod calibrate;
mod paper_scenario;
mod scenario_reference;
mod snapshots;
// Bad input at the edges.
mod hardening;
mod parsers;
mod requests;
// The structure of the library.
mod file_cycles;
mod layers;
mod limits;
// Sweeps and exports.
mod bag;
mod export_mcap;
mod sweep;
