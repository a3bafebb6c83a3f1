//! Stage 4 of the pipeline, evaluate (Section IV-C): every controller in the closed loop over the
//! same seeds, and a sweep of the fixed-speed hysteresis baseline.
//!
//! The controllers come from one data-driven list ([`controller_list`]): each entry has a key,
//! a description and a constructor, so adding a controller is one entry. A controller the
//! scenario cannot support (for example the paper's heuristic without a 15 cm/s drive) is
//! [`Skipped`] with the reason, never a failure of the whole run.
//!
//! * `key`: [`ControllerKey`]; `evaluation`: [`evaluate`], [`ControllerResult`];
//! * `sweep`: the hysteresis sweep ([`sweep_stage`]); `excursion`: the excursion-rule sweep
//!   ([`excursion_sweep_stage`]);
//! * `entries`: each controller's [`ControllerEntry`], or why it is [`Skipped`]; `list`:
//!   [`controller_list`].

mod entries;
mod evaluation;
mod excursion;
mod key;
mod list;
mod sweep;

pub use entries::{
    BankMembers, Candidate, ControllerEntry, Skipped, bank_entry, heuristic_entry,
    hysteresis_entry, law_entry, planner_entry, regime_entry, standing_start_entry,
};
pub use evaluation::{ControllerResult, Evaluation, evaluate};
pub use excursion::{ExcursionEntry, best_of_excursions, excursion_sweep_stage};
pub use key::ControllerKey;
pub use list::{SweepChoice, controller_list};
pub use sweep::{SweepEntry, best_of_sweep, fastest_of_sweep, sweep_speeds, sweep_stage};

pub use crate::plan::excursion::{
    LOWER_FRACTIONS as EXCURSION_LOWER_FRACTIONS, grid as excursion_grid,
};
