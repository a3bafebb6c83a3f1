//! # tomslam — time-optimal robot motion control in SLAM
//!
//! An implementation of Huang, Wang and Dissanayake, *Time Optimal Robot Motion Control in
//! Simultaneous Localization and Map Building (SLAM) Problem*. A robot must reach a destination
//! along a path as fast as possible while the EKF-SLAM error bound `p` (by default the largest
//! diagonal entry of the robot-pose covariance `P_rr`) stays below `δ`.
//!
//! The modules follow the paper's pipeline, each layer using only the ones above it in this
//! list (checked by `tests/it/layers.rs`):
//!
//! * [`geometry`], [`progress`] — planar geometry; progress reporting;
//! * [`action`], [`metric`] — the action set `U`, eqs. (8), (19)–(23); the error bound `p`
//!   (Remark 2.1);
//! * [`world`] — the map, the motion model and the sensor model shared by the simulator and the
//!   filter (Sections II-A, IV);
//! * [`scenario`] — scenario files: parsed, validated once into a checked [`scenario::Scenario`];
//! * [`sim`] — ground truth: true motion and noisy range-bearing scans (Section IV-C);
//! * [`ekf`] — EKF-SLAM, eqs. (1)–(7) of Section II-A, standard or first-estimates Jacobians;
//! * [`model`] — error-growth models `f_i`, `g_i`, `w_i0` and their fitting (Section III-A);
//! * [`dp`] — grids, certified and paper DP solvers, exact oracle, rollout, control laws
//!   (Section III-B/C, IV-B);
//! * [`control`] — controllers: scripts, the paper's heuristic, look-ahead, the DP control law;
//! * [`mission`] — the closed loop of Section IV-C and its Monte Carlo evaluation;
//! * [`input`] — reading input files with a bound on their size;
//! * [`output`] — the output policy: staged files and folders that never replace a device, a
//!   link, an input or a file tomslam did not write;
//! * [`collect`] — SLAM runs that log error-bound transitions for model fitting (Section III-A);
//! * [`plan`] — the covariance planner: the filter's own prediction along candidate actions and
//!   an optimal search over them, and the receding-horizon controller built on it;
//! * [`controllers`] — controller specs (`hysteresis`, `script:…`, `law:FILE`, `planner`): one
//!   syntax for the command line, the Python package and sweeps;
//! * [`pipeline`] — the paper end to end as stages: collect, fit, solve, evaluate;
//! * [`study`] — studies that run the pipeline or the simulator many times on edited
//!   scenarios: robustness, variants, calibration (simulator parameters fitted so that the
//!   pipeline's fitted error models match the paper's published ones, Section IV-A), filter
//!   consistency, the open-loop plan study;
//! * [`report`] — results, figures and exporters, including MCAP recordings of a mission;
//! * [`sweep`] — sweeps of controllers × scenario variants × seeds, keyed per run, sharded
//!   over any engine and merged into the same bytes however they were sharded;
//! * [`request`] — the options of each operation as a front end (the command line, the Python
//!   package) gives them, checked once into the configurations above.

#![warn(clippy::expect_used, clippy::too_many_lines)]

pub mod geometry;
pub mod input;
pub mod output;
pub mod progress;

pub mod action;
pub mod metric;

pub mod world;

pub mod scenario;

pub mod ekf;
pub mod sim;

pub mod model;

pub mod dp;
pub mod smoother;

pub mod control;

pub mod mission;

pub mod bank;
pub mod collect;
pub mod plan;

pub mod bag;
pub mod controllers;

pub mod pipeline;

pub mod study;

pub mod report;

pub mod sweep;

pub mod request;
