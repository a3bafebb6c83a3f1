//! # tomslam — time-optimal robot motion control in SLAM
//!
//! An implementation of Huang, Wang and Dissanayake, *Time Optimal Robot Motion Control in
//! Simultaneous Localization and Map Building (SLAM) Problem*. A robot must reach a destination
//! along a path as fast as possible while the EKF-SLAM error bound `p` (by default the largest
//! diagonal entry of the robot-pose covariance `P_rr`) stays below `δ`.
//!
//! The modules follow the paper's pipeline:
//!
//! * [`geometry`], [`scenario`] — the world, the path, the robot, the sensor (Section IV-A);
//! * [`sim`] — ground truth: true motion and noisy range-bearing scans;
//! * [`ekf`] — EKF-SLAM, eqs. (1)–(7) of Section II-A;
//! * [`metric`] — the error bound `p` (Remark 2.1);
//! * [`action`] — the action set `U`, eqs. (8), (19)–(23);
//! * [`model`] — error-growth models `f_i`, `g_i`, `w_i0` and their fitting (Section III-A);
//! * [`collect`] — SLAM runs that log error-bound transitions for model fitting (Section III-A);
//! * [`dp`] — grids, certified and paper DP solvers, exact oracle, rollout, control laws
//!   (Section III-B/C, IV-B);
//! * [`control`] — controllers: scripts, the paper's heuristic, look-ahead, the DP control law;
//! * [`mission`] — the closed loop of Section IV-C and its Monte Carlo evaluation;
//! * [`reproduce`] — the paper end to end: collect, fit, solve, closed loop, baselines;
//! * [`report`] — results, figures and exporters.

pub mod action;
pub mod collect;
pub mod control;
pub mod dp;
pub mod ekf;
pub mod geometry;
pub mod metric;
pub mod mission;
pub mod model;
pub mod plan;
pub mod report;
pub mod reproduce;
pub mod scenario;
pub mod sim;
