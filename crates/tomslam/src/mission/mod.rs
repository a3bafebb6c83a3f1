//! The closed loop (Sections II-C and IV-C): at each decision step a controller picks an
//! action from `p_k`, `d_k` and the heading; the action runs for its duration while the true
//! robot moves, the filter predicts every `dt` and fuses a scan every sensor period (the
//! observations the scenario's viewpoint gate lets through, [`crate::ekf::gate`]; by default
//! all); the loop
//! stops when the destination is reached (`d ≤ 0`) or at the time limit, which is a failure.
//!
//! A mission with waypoints ([`crate::scenario::Leg`]) runs its legs in sequence with one
//! filter: in leg `k`, `d` is the distance left to the leg's stop and the controller is told
//! the leg's `d0`; reaching the stop (`d ≤ 0` at a decision step) ends the leg and the same
//! decision step is the next leg's first, with `d` its length less any overshoot of the
//! last drive. A backward drive cannot back up past the leg's start: its commanded travel
//! stops at the last tick that stays within the leg and the robot stands still for the rest
//! of the action (so the action lasts its duration). Without waypoints a backward drive is
//! not stopped at the path's start, as before.

mod decision;
mod drive;
mod error;
mod legs;
mod options;
mod records;
mod run;
mod run_loop;
mod sensing;
mod summary;

pub use backend::{BackendError, SlamBackend};
pub use drive::steer;
use error::backend_error;
pub use error::{MAX_LANDMARKS, MissionError};
pub use options::RunOptions;
pub use records::{
    LegSummary, MissionLog, MissionSummary, Outcome, ScanRecord, StepRecord, pose_cov_entries,
};
pub use run::{run_mission, run_mission_with_progress};
use run_loop::Loop;

mod backend;
pub mod continuation;
pub use continuation::{Continuation, ResumePoint};
pub mod monte_carlo;
