//! The reproduction's configuration ([`ReproduceConfig`]) and the paper's constants.

use crate::model::fit::W0Rule;
use crate::scenario::{CollectConfig, Scenario};
use serde::Serialize;

/// The paper's reported closed-loop time of its DP law (Section IV-C).
pub const PAPER_DP_TIME_S: f64 = 1220.0;
/// The paper's heuristic time (Section IV-C).
pub const PAPER_HEURISTIC_TIME_S: f64 = 1409.0;

/// The default floor of [`RobustnessConfig::floor_check`].
///
/// [`RobustnessConfig::floor_check`]: crate::study::robustness::RobustnessConfig::floor_check
pub const LOW_FLOOR: f64 = 1e-4;

/// Settings of a reproduction run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReproduceConfig {
    /// A small version for tests.
    pub quick: bool,
    /// Monte Carlo seeds per controller.
    pub runs: usize,
    /// Base seed of everything random.
    pub seed: u64,
    /// Data-collection protocol.
    pub collect: CollectConfig,
    /// DP grid nodes on `p`.
    pub n_p: usize,
    /// DP grid nodes on `d` (`None`: exact spacing chosen by the solver).
    pub n_d: Option<usize>,
    /// Upper thresholds of the hysteresis sweep (rotate back above), as fractions of `δ`.
    /// The heuristic looks at `p` only when an action has ended, so with its upper threshold
    /// at `δ` every turn back comes after a step that went over `δ`; lower ones can keep the
    /// closed loop within `δ`, which makes the sweep's best setting within `δ` a baseline.
    /// The full run steps by 0.025 δ near `δ`, where the best setting within `δ` lies.
    pub sweep_upper_fractions: Vec<f64>,
    /// Lower thresholds of the hysteresis sweep (forward again at), as fractions of `δ`; a
    /// setting is swept only where its lower threshold is under its upper one.
    pub sweep_lower_fractions: Vec<f64>,
    /// How `w_i0` is taken from the fit residuals.
    pub w0_rule: W0Rule,
    /// The planner's margin below `δ` (units of `p`).
    pub planner_margin: f64,
    /// Bootstrap replicates over collection runs for the α, β intervals (0: none).
    pub bootstrap: usize,
    /// Rotations on the spot of the standing start before the DP law on the fitted model, in
    /// its extra row ([`ControllerKey::DpStandingStart`]); 0 leaves the row out.
    ///
    /// [`ControllerKey::DpStandingStart`]: crate::pipeline::ControllerKey::DpStandingStart
    pub standing_start: usize,
    /// Also fit models of new ground and of revisits and run their two DP laws switched
    /// online (Section V; [`crate::control::RegimeLawController`]).
    pub two_models: bool,
    /// Sampled futures per candidate of the turn-back planner
    /// ([`crate::plan::turn_back`]) on the best excursion rule; 0 leaves its row out.
    pub turn_back_particles: usize,
    /// Sampled futures of the plan stage's sampled search, used where turning back is
    /// necessary ([`crate::plan::sampled::SearchChoice::Auto`]).
    pub plan_particles: usize,
    /// The excursion rules' margin; `None` (the default) measures it on the training seeds
    /// from the rules' one-step prediction errors ([`crate::plan::margin`]).
    pub excursion_margin: Option<f64>,
}

/// The hysteresis sweep picks its settings on seeds of its own: run `i` of a setting uses
/// seed `seed + SWEEP_TRAINING_SEED_OFFSET + i`, apart from the seeds `seed + i` on which every
/// controller of the results table, the settings picked included, is evaluated. A setting
/// picked and reported on the same seeds would be favoured by the draw.
pub const SWEEP_TRAINING_SEED_OFFSET: u64 = 1 << 32;

impl ReproduceConfig {
    /// Base seed of the hysteresis sweep's training runs ([`SWEEP_TRAINING_SEED_OFFSET`]).
    pub fn sweep_training_seed(&self) -> u64 {
        self.seed.wrapping_add(SWEEP_TRAINING_SEED_OFFSET)
    }

    /// The full default run for a scenario (20 seeds).
    pub fn full(scenario: &Scenario, seed: u64) -> Self {
        Self {
            quick: false,
            runs: 20,
            seed,
            collect: scenario.collect.clone(),
            n_p: 2000,
            n_d: None,
            sweep_upper_fractions: vec![1.0, 0.975, 0.95, 0.925, 0.9, 0.85, 0.8, 0.7],
            sweep_lower_fractions: vec![0.1, 0.2, 0.4, 0.6, 0.8],
            w0_rule: W0Rule::Quantile(scenario.fit.w0_quantile),
            planner_margin: crate::plan::DEFAULT_MARGIN,
            standing_start: 2,
            bootstrap: 200,
            two_models: true,
            turn_back_particles: crate::plan::turn_back::DEFAULT_PARTICLES,
            plan_particles: crate::plan::sampled::DEFAULT_PARTICLES,
            excursion_margin: None,
        }
    }

    /// The quick run used by the tests: the same data, fewer seeds and grid nodes and a
    /// smaller sweep.
    pub fn quick(scenario: &Scenario, seed: u64) -> Self {
        Self {
            quick: true,
            runs: 3,
            n_p: 1200,
            sweep_upper_fractions: vec![1.0, 0.8],
            sweep_lower_fractions: vec![0.3, 0.6],
            bootstrap: 20,
            turn_back_particles: 4,
            plan_particles: 4,
            ..Self::full(scenario, seed)
        }
    }
}
