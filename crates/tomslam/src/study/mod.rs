//! Studies: a study runs the pipeline ([`crate::pipeline`]) or the simulator many times, on
//! scenarios edited by [`crate::scenario::edit`] or over many seeds, and reports how a result
//! moves — whether the paper's method holds around a scenario, how the planner fares on
//! variants of it, which simulator parameters match the paper's published models, whether the
//! filter is consistent, how SLAM runs of an open-loop plan follow its prediction. A study
//! computes; its Markdown, JSON and figures are in [`crate::report`], its command in the CLI.
//!
//! * [`robustness`] — the robustness sweep: the paper's method from scratch at points around a
//!   scenario (odometry noise, beacon spacing, corridor width, fin depth, beacon stretch),
//!   with bootstrap intervals on its time ratios;
//! * [`variants`] — the covariance planner against the best hysteresis setting within `δ` on
//!   scenario variants (deeper and shallower fins, noisier odometry, no fins, a bend);
//! * [`calibrate`] — simulator parameters fitted so that the pipeline's fitted error models
//!   match the paper's published ones (Section IV-A);
//! * [`consistency`] — filter consistency: the run-averaged NEES of the closed loop against its
//!   χ² band;
//! * [`plan`] — the open-loop plan study of `tomslam plan`: the covariance planner's plan from
//!   the start, checked against SLAM runs of the same plan.

pub mod calibrate;
pub mod consistency;
pub mod plan;
pub mod robustness;
pub mod variants;
