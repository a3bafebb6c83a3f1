//! Stage 4 of the pipeline, evaluate (Section IV-C): every controller in the closed loop over the
//! same seeds, and a sweep of the fixed-speed hysteresis baseline.
//!
//! The controllers come from one data-driven list ([`controller_list`]): each entry has a key,
//! a description and a constructor, so adding a controller is one entry. A controller the
//! scenario cannot support (for example the paper's heuristic without a 15 cm/s drive) is
//! [`Skipped`] with the reason, never a failure of the whole run.

use super::ReproduceConfig;
use super::plan::{DecisionTiming, Timed, planner};
use super::solve::SolvedLaws;
use crate::action::{Action, Motion};
use crate::control::{
    Controller, Hysteresis, LawController, Lookahead, LookaheadRule, PAPER_HEURISTIC, Predictor,
    RECOVERY,
};
use crate::mission::MissionError;
use crate::mission::monte_carlo::{MonteCarloStats, monte_carlo};
use crate::plan::FALLBACK;
use crate::plan::excursion::{Excursion, ExcursionSetting};
use crate::plan::margin::{MeasuredMargin, measure_margin};
use crate::plan::turn_back::TurnBackPlanner;
use crate::progress::Progress;
use crate::scenario::Scenario;
use serde::Serialize;
use std::sync::{Arc, Mutex};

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

/// One controller's Monte Carlo results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerResult {
    /// Which controller.
    pub key: ControllerKey,
    /// What the controller is.
    pub description: String,
    /// The statistics.
    pub stats: MonteCarloStats,
    /// For the DP laws: decision steps (over all runs) where the law had no admissible action
    /// and recovery acted instead; for the planner, steps where no plan was found and its
    /// fallback acted.
    pub recoveries: Option<usize>,
    /// Mean time minus the open-loop plan's time from the start (s), when both exist.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap_to_plan_s: Option<f64>,
}

/// A controller left out of the evaluation, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Skipped {
    /// Which controller.
    pub key: ControllerKey,
    /// Why it was not run.
    pub reason: String,
}

/// One configuration of the hysteresis sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepEntry {
    /// Driving speed (m/s).
    pub speed_m_per_s: f64,
    /// Turn back above this `p`.
    pub upper: f64,
    /// Turn forward again at this `p`.
    pub lower: f64,
    /// Mean time over the runs that reached (s).
    pub time_mean_s: f64,
    /// Runs that did not reach.
    pub failures: usize,
    /// Share of decision steps with `p > δ`.
    pub share_steps_over_delta: f64,
}

/// One setting of the excursion-rule sweep and what it measured on the training seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExcursionEntry {
    /// The rule.
    pub setting: ExcursionSetting,
    /// Mean time over the runs that reached (s).
    pub time_mean_s: f64,
    /// Runs that did not reach.
    pub failures: usize,
    /// Share of decision steps with `p > δ`.
    pub share_steps_over_delta: f64,
}

/// A controller to evaluate: key, description and constructor.
pub struct ControllerEntry {
    /// Which controller.
    pub key: ControllerKey,
    /// What it is, for the report.
    pub description: String,
    /// Builds a fresh controller for one run.
    pub make: Box<dyn Fn() -> Box<dyn Controller> + Sync>,
    /// The step note ([`crate::mission::StepRecord::decided_by`]) whose count over the runs
    /// is reported as the controller's recoveries, if it has them: [`RECOVERY`] for a DP law,
    /// [`FALLBACK`] for the planner.
    pub recoveries: Option<&'static str>,
    /// Wall-clock timing of the decisions, for the controllers that are timed.
    pub timing: Option<Arc<Mutex<DecisionTiming>>>,
}

/// An entry of the controller list, or the reason it cannot run on this scenario.
pub type Candidate = Result<ControllerEntry, Skipped>;

/// What the evaluation produces.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Results in list order.
    pub controllers: Vec<ControllerResult>,
    /// Controllers that could not run.
    pub skipped: Vec<Skipped>,
}

/// Speeds with both a forward and a backward action, in increasing order.
pub fn sweep_speeds(actions: &[Action]) -> Vec<f64> {
    let mut v: Vec<f64> = actions
        .iter()
        .filter_map(|a| match a.motion {
            Motion::Forward { speed_m_per_s } => Some(speed_m_per_s),
            _ => None,
        })
        .filter(|s| {
            actions.iter().any(|b| {
                matches!(b.motion, Motion::Backward { speed_m_per_s } if (speed_m_per_s - s).abs() < 1e-9)
            })
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// `controller`'s Monte Carlo on the sweeps' training seeds
/// ([`ReproduceConfig::sweep_training_seed`], `config.runs` of them).
fn on_training_seeds<C: Controller + Clone + Sync + 'static>(
    scenario: &Scenario,
    config: &ReproduceConfig,
    controller: &C,
    progress: &dyn Progress,
) -> Result<MonteCarloStats, MissionError> {
    let make = || -> Box<dyn Controller> { Box::new(controller.clone()) };
    monte_carlo(
        scenario,
        make,
        config.runs,
        config.sweep_training_seed(),
        progress,
    )
}

/// The hysteresis sweep over speed × upper threshold × lower threshold (each lower one under
/// its upper one), `config.runs` seeds each from [`ReproduceConfig::sweep_training_seed`]
/// (training seeds, apart from the evaluation seeds); empty when the scenario has no
/// forward/backward pair of equal speed or no rotation.
pub fn sweep_stage(
    scenario: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<Vec<SweepEntry>, MissionError> {
    let delta = scenario.task.delta;
    // To 1e-9, so that 0.9 δ prints as 0.0135, not 0.013499999999999998.
    let at = |fraction: f64| (fraction * delta * 1e9).round() / 1e9;
    let thresholds: Vec<(f64, f64)> = config
        .sweep_upper_fractions
        .iter()
        .flat_map(|&u| {
            config
                .sweep_lower_fractions
                .iter()
                .filter(move |&&l| l < u)
                .map(move |&l| (at(u), at(l)))
        })
        .collect();
    let settings: Vec<Hysteresis> = sweep_speeds(&scenario.actions)
        .into_iter()
        .flat_map(|v| {
            thresholds
                .iter()
                .map(move |&(upper, lower)| (v, upper, lower))
        })
        .filter_map(|(v, upper, lower)| Hysteresis::new(&scenario.actions, v, upper, lower).ok())
        .collect();
    progress.stage("sweep", (settings.len() * config.runs) as u64);
    let mut sweep = Vec::with_capacity(settings.len());
    for h in settings {
        let stats = on_training_seeds(scenario, config, &h, progress)?;
        sweep.push(SweepEntry {
            speed_m_per_s: h.speed_m_per_s,
            upper: h.upper,
            lower: h.lower,
            time_mean_s: stats.time_mean_s,
            failures: stats.failures,
            share_steps_over_delta: stats.share_steps_over_delta,
        });
    }
    Ok(sweep)
}

pub use crate::plan::excursion::{
    LOWER_FRACTIONS as EXCURSION_LOWER_FRACTIONS, grid as excursion_grid,
};

/// The excursion-rule sweep over [`excursion_grid`], `config.runs` seeds each from the
/// training seeds [`ReproduceConfig::sweep_training_seed`], like the hysteresis sweep, with
/// the margin [`ReproduceConfig::excursion_margin`] or, by default, the margin measured on the
/// same training seeds ([`measure_margin`], returned with the sweep).
pub fn excursion_sweep_stage(
    scenario: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<(Option<MeasuredMargin>, Vec<ExcursionEntry>), MissionError> {
    let shared = Arc::new(scenario.clone());
    let grid = excursion_grid(&scenario.actions);
    let measured = match config.excursion_margin {
        None if !grid.is_empty() => Some(measure_margin(
            scenario,
            &grid,
            config.sweep_training_seed(),
            config.runs,
        )?),
        _ => None,
    };
    let margin = config
        .excursion_margin
        .or(measured.as_ref().map(|m| m.margin))
        .unwrap_or(crate::plan::DEFAULT_MARGIN);
    let rules: Vec<Excursion> = grid
        .into_iter()
        .filter_map(|s| Excursion::new(shared.clone(), ExcursionSetting { margin, ..s }).ok())
        .collect();
    progress.stage("excursion sweep", (rules.len() * config.runs) as u64);
    let mut out = Vec::with_capacity(rules.len());
    for rule in rules {
        let stats = on_training_seeds(scenario, config, &rule, progress)?;
        out.push(ExcursionEntry {
            setting: rule.setting().clone(),
            time_mean_s: stats.time_mean_s,
            failures: stats.failures,
            share_steps_over_delta: stats.share_steps_over_delta,
        });
    }
    Ok((measured, out))
}

/// The fastest excursion rule that reached on every training seed with no decision step over
/// `δ`.
pub fn best_of_excursions(sweep: &[ExcursionEntry]) -> Option<&ExcursionEntry> {
    sweep
        .iter()
        .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
        .min_by(|a, b| a.time_mean_s.total_cmp(&b.time_mean_s))
}

/// The best excursion rule's entry, or why there is none.
fn excursion_entry(scenario: &Scenario, best: Option<&ExcursionEntry>) -> Candidate {
    let key = ControllerKey::BestExcursion;
    let Some(best) = best else {
        return Err(Skipped {
            key,
            reason: "no excursion rule of the sweep reached the destination on every training seed without exceeding δ at a decision step".to_owned(),
        });
    };
    let rule =
        Excursion::new(Arc::new(scenario.clone()), best.setting.clone()).map_err(|e| Skipped {
            key,
            reason: e.to_string(),
        })?;
    let s = &best.setting;
    Ok(ControllerEntry {
        key,
        description: format!(
            "best excursion rule within δ (picked on the training seeds): {} on new ground, {} on ground driven, turn back when the predicted next p passes δ − {}, back up with {} to {} δ",
            s.new_ground, s.revisit, s.margin, s.back, s.lower
        ),
        recoveries: None,
        timing: None,
        make: Box::new(move || Box::new(rule.clone())),
    })
}

/// The turn-back planner on the best excursion rule, or why there is none.
fn turn_back_entry(
    scenario: &Scenario,
    best: Option<&ExcursionEntry>,
    particles: usize,
) -> Candidate {
    let key = ControllerKey::TurnBack;
    let skipped = |reason: String| Skipped { key, reason };
    let best = best.ok_or_else(|| {
        skipped(
            "no excursion rule of the sweep kept within δ on every training seed to plan on"
                .to_owned(),
        )
    })?;
    let shared = Arc::new(scenario.clone());
    let base =
        Excursion::new(shared.clone(), best.setting.clone()).map_err(|e| skipped(e.to_string()))?;
    let planner =
        TurnBackPlanner::new(shared, base, particles).map_err(|e| skipped(e.to_string()))?;
    Ok(ControllerEntry {
        key,
        description: format!(
            "turn-back planner: the best excursion rule, every turn back chosen by rollouts in {particles} sampled SLAM futures"
        ),
        recoveries: None,
        timing: None,
        make: Box::new(move || Box::new(planner.clone())),
    })
}

/// The fastest sweep setting that reached on every seed with no decision step over `δ`.
pub fn best_of_sweep(sweep: &[SweepEntry]) -> Option<&SweepEntry> {
    sweep
        .iter()
        .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
        .min_by(|a, b| a.time_mean_s.total_cmp(&b.time_mean_s))
}

/// The fastest sweep setting regardless of `δ`, fewest failures first.
pub fn fastest_of_sweep(sweep: &[SweepEntry]) -> Option<&SweepEntry> {
    sweep.iter().min_by(|a, b| {
        a.failures
            .cmp(&b.failures)
            .then(a.time_mean_s.total_cmp(&b.time_mean_s))
    })
}

/// A DP law's entry, or why it cannot run (no law, or a law that does not fit the scenario).
pub fn law_entry(
    key: ControllerKey,
    law: &Result<super::solve::Variant, String>,
    scenario: &Scenario,
    predictor: &Predictor,
    description: &str,
) -> Candidate {
    let skipped = |reason: String| Skipped { key, reason };
    let variant = law.as_ref().map_err(|e| skipped(e.clone()))?;
    let c = LawController::new(
        variant.law.clone(),
        &scenario.actions,
        predictor.clone(),
        description,
    )
    .map_err(|e| skipped(e.to_string()))?;
    Ok(ControllerEntry {
        key,
        description: description.to_owned(),
        recoveries: Some(RECOVERY),
        timing: None,
        make: Box::new(move || Box::new(c.clone())),
    })
}

/// The two-model controller on the laws solved on the new-ground and the revisit model.
pub fn regime_entry(
    laws: &Result<(super::solve::Variant, super::solve::Variant), String>,
    scenario: &Scenario,
    predictor: &Predictor,
) -> Candidate {
    let key = ControllerKey::DpTwoModels;
    let skipped = |reason: String| Skipped { key, reason };
    let (new_ground, revisit) = laws.as_ref().map_err(|e| skipped(e.clone()))?;
    let law = |v: &super::solve::Variant, what: &str| {
        LawController::new(v.law.clone(), &scenario.actions, predictor.clone(), what)
            .map_err(|e| skipped(e.to_string()))
    };
    let c = crate::control::RegimeLawController::new(
        law(new_ground, "new-ground law")?,
        law(revisit, "revisit law")?,
    );
    Ok(ControllerEntry {
        key,
        description: "two DP laws, on models fitted to new ground and to revisits, switched online by the furthest point reached (Section V)".to_owned(),
        recoveries: Some(RECOVERY),
        timing: None,
        make: Box::new(move || Box::new(c.clone())),
    })
}

/// The members of a bank: name, the model it is matched on, its law and the predictor its
/// law's recovery ranks backward actions with, the first active at the start.
pub type BankMembers<'a> = Vec<(
    &'a str,
    crate::model::Model,
    Arc<crate::dp::law::ControlLaw>,
    Predictor,
)>;

/// The bank of `members`, or why it has none.
pub fn bank_entry(members: Result<BankMembers<'_>, String>, scenario: &Scenario) -> Candidate {
    let key = ControllerKey::DpBank;
    let skipped = |reason: String| Skipped { key, reason };
    let members = members
        .map_err(skipped)?
        .into_iter()
        .map(|(name, model, law, predictor)| {
            let law = LawController::new(law, &scenario.actions, predictor, name)
                .map_err(|e| skipped(e.to_string()))?;
            Ok(crate::bank::BankMember {
                name: name.to_owned(),
                model: Arc::new(model),
                law,
            })
        })
        .collect::<Result<Vec<_>, Skipped>>()?;
    let names: Vec<String> = members.iter().map(|m| m.name.clone()).collect();
    let c = crate::bank::BankController::new(
        members,
        &scenario.actions,
        crate::bank::DEFAULT_WINDOW,
        crate::bank::DEFAULT_SWITCH_MARGIN,
    )
    .ok_or_else(|| skipped("the bank has no members".to_owned()))?;
    Ok(ControllerEntry {
        key,
        description: format!(
            "a bank of the {} models with their DP laws, the one that best explains the last {} transitions deciding (Section V)",
            names.join(", "),
            crate::bank::DEFAULT_WINDOW
        ),
        recoveries: Some(RECOVERY),
        timing: None,
        make: Box::new(move || Box::new(c.clone())),
    })
}

/// The paper's heuristic ([`PAPER_HEURISTIC`]), or why the scenario cannot run it.
pub fn heuristic_entry(scenario: &Scenario) -> Candidate {
    let h = PAPER_HEURISTIC;
    hysteresis_entry(
        ControllerKey::Heuristic,
        &scenario.actions,
        (h.speed_m_per_s, h.upper, h.lower),
        format!("the paper's heuristic: {h}"),
    )
}

/// `entry` after a standing start of `rotations` turns on the spot
/// ([`crate::control::StandingStart`]), under `key`; the reason, when the scenario has no
/// rotation or `entry` itself cannot run.
pub fn standing_start_entry(
    key: ControllerKey,
    entry: Candidate,
    scenario: &Scenario,
    rotations: usize,
) -> Candidate {
    let skipped = |reason: String| Skipped { key, reason };
    let inner = entry.map_err(|s| skipped(s.reason))?;
    let rotate = crate::control::StandingStart::rotation_of(&scenario.actions)
        .map_err(|e| skipped(e.to_string()))?;
    let make = inner.make;
    Ok(ControllerEntry {
        key,
        description: format!(
            "{}, after a standing start ({rotations} rotations on the spot)",
            inner.description
        ),
        recoveries: inner.recoveries,
        timing: None,
        make: Box::new(move || {
            Box::new(crate::control::StandingStart::with_rotation(
                make(),
                rotate,
                rotations,
            ))
        }),
    })
}

/// A hysteresis setting's entry (the heuristic's rule at another speed and thresholds), or
/// why it cannot run on these actions.
pub fn hysteresis_entry(
    key: ControllerKey,
    actions: &[Action],
    (speed, upper, lower): (f64, f64, f64),
    description: String,
) -> Candidate {
    let h = Hysteresis::new(actions, speed, upper, lower).map_err(|e| Skipped {
        key,
        reason: e.to_string(),
    })?;
    Ok(ControllerEntry {
        key,
        description,
        recoveries: None,
        timing: None,
        make: Box::new(move || Box::new(h.clone())),
    })
}

fn lookahead_entry(
    key: ControllerKey,
    rule: LookaheadRule,
    predictor: &Predictor,
    description: &str,
) -> Candidate {
    let predictor = predictor.clone();
    Ok(ControllerEntry {
        key,
        description: description.to_owned(),
        recoveries: None,
        timing: None,
        make: Box::new(move || Box::new(Lookahead::new(rule, predictor.clone()))),
    })
}

/// The receding-horizon covariance planner's entry (margin `config.planner_margin`, the
/// scenario's beacons as a prior map), or why it cannot run.
pub fn planner_entry(scenario: &Scenario, config: &ReproduceConfig) -> Candidate {
    let key = ControllerKey::Planner;
    let p = planner(scenario, config).map_err(|reason| Skipped { key, reason })?;
    let timing = Arc::new(Mutex::new(DecisionTiming::default()));
    let t = timing.clone();
    Ok(ControllerEntry {
        key,
        description: if p.in_turn_back_regime() {
            format!(
                "receding-horizon planner, turn-back regime (margin {}): the sampled search's excursion rule, every drive and turn back chosen in sampled SLAM futures",
                config.planner_margin
            )
        } else {
            format!(
                "receding-horizon planner on the filter's covariance (margin {}, prior map)",
                config.planner_margin
            )
        },
        recoveries: Some(FALLBACK),
        timing: Some(timing),
        make: Box::new(move || Box::new(Timed::new(p.clone(), t.clone()))),
    })
}

/// The sweep settings that become controllers.
#[derive(Clone, Copy, Debug)]
pub struct SweepChoice<'a> {
    /// [`best_of_sweep`].
    pub best: Option<&'a SweepEntry>,
    /// [`fastest_of_sweep`].
    pub fastest: Option<&'a SweepEntry>,
    /// [`best_of_excursions`].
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

/// Runs every controller of `candidates` over the same `config.runs` seeds; skipped ones are
/// listed with their reasons.
pub fn evaluate(
    scenario: &Scenario,
    candidates: &[Candidate],
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<Evaluation, MissionError> {
    let runnable = candidates.iter().filter(|c| c.is_ok()).count();
    progress.stage("monte carlo", (runnable * config.runs) as u64);
    let mut out = Evaluation {
        controllers: Vec::new(),
        skipped: Vec::new(),
    };
    for candidate in candidates {
        match candidate {
            Err(s) => out.skipped.push(s.clone()),
            Ok(entry) => {
                let stats = monte_carlo(scenario, &entry.make, config.runs, config.seed, progress)?;
                let recoveries = entry.recoveries.map(|note| count_notes(&stats, note));
                out.controllers.push(ControllerResult {
                    key: entry.key,
                    description: entry.description.clone(),
                    stats,
                    recoveries,
                    gap_to_plan_s: None,
                });
            }
        }
    }
    Ok(out)
}

/// Decision steps over all runs whose note is `note`, or ends in `: note` (a bank member's
/// law's note, [`crate::bank`]).
fn count_notes(stats: &MonteCarloStats, note: &str) -> usize {
    let suffix = format!(": {note}");
    stats
        .summaries
        .iter()
        .flat_map(|m| m.decided_by.iter())
        .filter(|(k, _)| k.as_str() == note || k.ends_with(&suffix))
        .map(|(_, n)| n)
        .sum()
}
