//! The paper end to end (Sections III and IV), as stages with typed inputs and outputs:
//!
//! 1. **collect** — SLAM runs logging error-bound transitions ([`crate::collect::collect`]);
//! 2. **fit** — the per-action error-growth models ([`fit::fit_stage`]);
//! 3. **solve** — the certified minimal-time DP on the fitted and on the published model
//!    ([`solve::solve_stage`]);
//! 4. **evaluate** — every controller of a data-driven list in the closed loop over the same
//!    seeds, and the hysteresis sweep ([`evaluate::evaluate`], [`evaluate::sweep_stage`]);
//! 5. **report** — [`crate::report::reproduction`] writes the results, figures and text.
//!
//! [`reproduce`] runs stages 1–4. Everything is deterministic for a given scenario,
//! configuration and seed: the results ([`ReproduceResults`]) hold no wall-clock times, so the
//! same seed gives the same bytes.

pub mod bank;
mod config;
mod error;
pub mod evaluate;
pub mod findings;
pub mod fit;
pub mod plan;
mod reproduce;
mod results;
pub mod solve;

pub use config::{
    LOW_FLOOR, PAPER_DP_TIME_S, PAPER_HEURISTIC_TIME_S, ReproduceConfig, SWEEP_TRAINING_SEED_OFFSET,
};
pub use error::ReproduceError;
pub use evaluate::{ControllerKey, ControllerResult, Skipped, SweepEntry};
pub use fit::{FittedAction, FittedModel, MapKind};
pub use plan::{DecisionTiming, OpenLoopPlan};
pub use reproduce::{has_law_with_floor, planner_skip_reason, planner_skipped, reproduce};
pub use results::{ReproduceArtefacts, ReproduceResults, Timings};
pub use solve::{DpSummary, SolvedLaw, SolvedLaws};
