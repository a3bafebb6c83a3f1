//! The controller list of the reproduction, in report order, and the sweep picks it uses.

use super::entries::{
    Candidate, Skipped, excursion_entry, heuristic_entry, hysteresis_entry, law_entry,
    lookahead_entry, planner_entry, standing_start_entry, turn_back_entry,
};
use super::excursion::ExcursionEntry;
use super::key::ControllerKey;
use super::sweep::SweepEntry;
use crate::control::{LookaheadRule, Predictor};
use crate::pipeline::ReproduceConfig;
use crate::pipeline::solve::SolvedLaws;
use crate::scenario::Scenario;

/// The sweep settings that become controllers.
#[derive(Clone, Copy, Debug)]
pub struct SweepChoice<'a> {
    /// [`best_of_sweep`].
    ///
    /// [`best_of_sweep`]: crate::pipeline::evaluate::best_of_sweep
    pub best: Option<&'a SweepEntry>,
    /// [`fastest_of_sweep`].
    ///
    /// [`fastest_of_sweep`]: crate::pipeline::evaluate::fastest_of_sweep
    pub fastest: Option<&'a SweepEntry>,
    /// [`best_of_excursions`].
    ///
    /// [`best_of_excursions`]: crate::pipeline::evaluate::best_of_excursions
    pub excursion: Option<&'a ExcursionEntry>,
}

/// The best hysteresis of the sweep within `δ` and the fastest regardless of `δ` (when it is
/// not the best), or why there is none.
fn hysteresis_entries(scenario: &Scenario, sweep: &SweepChoice<'_>) -> [Candidate; 2] {
    let sweep_entry = |key, e: Option<&SweepEntry>, what: &str, none: &str| match e {
        Some(b) => hysteresis_entry(
            key,
            &scenario.actions,
            (b.speed_m_per_s, b.upper, b.lower),
            format!(
                "{what}: {} cm/s, rotate back above {:.4}, forward again at {:.4}",
                b.speed_m_per_s * 100.0,
                b.upper,
                b.lower
            ),
        ),
        None => Err(Skipped {
            key,
            reason: none.to_owned(),
        }),
    };
    let best_entry = sweep_entry(
        ControllerKey::BestHysteresis,
        sweep.best,
        "best of the hysteresis sweep within δ (picked on the training seeds)",
        "no setting of the hysteresis sweep reached the destination on every training seed without exceeding δ at a decision step",
    );
    let fastest = sweep.fastest.filter(|f| Some(*f) != sweep.best);
    let fastest_entry = sweep_entry(
        ControllerKey::FastestHysteresis,
        fastest,
        "fastest of the hysteresis sweep, ignoring δ (picked on the training seeds)",
        "the fastest setting of the sweep is the best one within δ",
    );
    [best_entry, fastest_entry]
}

/// The controllers of the reproduction, in report order: the receding-horizon planner, the DP
/// law on the fitted model (and, with [`ReproduceConfig::standing_start`], the same law after a
/// standing start), the DP law on the published model, the paper's heuristic, the best of the
/// hysteresis sweep within `δ` and the fastest regardless of `δ`, the best excursion rule and
/// the turn-back planner on it, and the two one-step look-ahead rules (which predict with the
/// fitted model).
pub fn controller_list(
    scenario: &Scenario,
    config: &ReproduceConfig,
    laws: &SolvedLaws,
    predictor: &Predictor,
    sweep: SweepChoice<'_>,
) -> Vec<Candidate> {
    let [best_entry, fastest_entry] = hysteresis_entries(scenario, &sweep);
    let mut list = vec![
        planner_entry(scenario, config),
        law_entry(
            ControllerKey::Dp,
            &laws.fitted,
            scenario,
            predictor,
            "DP law u*(p, d) on the model fitted to our SLAM data (Section III)",
        ),
        law_entry(
            ControllerKey::DpPaperModel,
            &laws.published,
            scenario,
            predictor,
            "DP law u*(p, d) on the paper's published model (Section IV-A)",
        ),
        heuristic_entry(scenario),
        best_entry,
        fastest_entry,
        excursion_entry(scenario, sweep.excursion),
    ];
    if config.turn_back_particles > 0 {
        list.push(turn_back_entry(
            scenario,
            sweep.excursion,
            config.turn_back_particles,
        ));
    }
    list.extend([
        lookahead_entry(
            ControllerKey::LookaheadProgress,
            LookaheadRule::MaxProgress,
            predictor,
            "one-step look-ahead: most progress whose predicted next p stays ≤ δ",
        ),
        lookahead_entry(
            ControllerKey::LookaheadMinError,
            LookaheadRule::MinError,
            predictor,
            "one-step look-ahead (Feder et al.): smallest predicted next p",
        ),
    ]);
    if config.standing_start > 0 {
        let law = law_entry(
            ControllerKey::DpStandingStart,
            &laws.fitted,
            scenario,
            predictor,
            "DP law u*(p, d) on the fitted model",
        );
        let entry = standing_start_entry(
            ControllerKey::DpStandingStart,
            law,
            scenario,
            config.standing_start,
        );
        // Beside the law it starts.
        list.insert(2, entry);
    }
    list
}
