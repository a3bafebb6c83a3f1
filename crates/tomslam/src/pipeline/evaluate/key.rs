//! Which controller a result belongs to: [`ControllerKey`].

use serde::Serialize;

/// Which controller a result belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKey {
    /// The DP law on the fitted model.
    Dp,
    /// The DP law on the paper's published model.
    DpPaperModel,
    /// The paper's heuristic.
    Heuristic,
    /// The fastest setting of the hysteresis sweep that reached the destination on every seed
    /// without exceeding `δ` at a decision step.
    BestHysteresis,
    /// The fastest setting of the sweep regardless of `δ` (fewest failures first), when it is
    /// not the best one.
    FastestHysteresis,
    /// One-step look-ahead, greedy progress.
    LookaheadProgress,
    /// One-step look-ahead, minimum error (Feder et al.).
    LookaheadMinError,
    /// The receding-horizon covariance planner ([`crate::plan`]).
    Planner,
    /// Two DP laws, on models of new ground and of revisits, chosen online (Section V;
    /// [`crate::control::RegimeLawController`]).
    DpTwoModels,
    /// A bank of the revisit and new-ground models with their laws, the model that best
    /// explains the last transitions deciding (Section V; [`crate::bank`]).
    DpBank,
    /// The DP law on the fitted model after a standing start: rotations on the spot before
    /// the first drive ([`crate::control::StandingStart`]).
    DpStandingStart,
    /// The fastest setting of the excursion-rule sweep ([`crate::plan::excursion`]) that
    /// reached on every training seed without exceeding `δ` at a decision step.
    BestExcursion,
    /// The turn-back planner ([`crate::plan::turn_back`]) on the best excursion rule.
    TurnBack,
}

impl ControllerKey {
    /// Whether the controller is a DP control law.
    pub fn is_dp_law(self) -> bool {
        matches!(self, ControllerKey::Dp | ControllerKey::DpPaperModel)
    }
}

impl std::fmt::Display for ControllerKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ControllerKey::Dp => "dp",
            ControllerKey::DpPaperModel => "dp_paper_model",
            ControllerKey::Heuristic => "heuristic",
            ControllerKey::BestHysteresis => "best_hysteresis",
            ControllerKey::FastestHysteresis => "fastest_hysteresis",
            ControllerKey::LookaheadProgress => "lookahead_progress",
            ControllerKey::LookaheadMinError => "lookahead_min_error",
            ControllerKey::Planner => "planner",
            ControllerKey::DpTwoModels => "dp_two_models",
            ControllerKey::DpBank => "dp_bank",
            ControllerKey::DpStandingStart => "dp_standing_start",
            ControllerKey::BestExcursion => "best_excursion",
            ControllerKey::TurnBack => "turn_back",
        })
    }
}
