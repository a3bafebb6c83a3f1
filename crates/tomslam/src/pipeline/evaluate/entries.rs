//! The candidate entries: each controller's key, description and constructor, or the reason
//! it cannot run on the scenario.

use super::excursion::ExcursionEntry;
use super::key::ControllerKey;
use crate::action::Action;
use crate::control::{
    Controller, Hysteresis, LawController, Lookahead, LookaheadRule, PAPER_HEURISTIC, Predictor,
    RECOVERY,
};
use crate::pipeline::ReproduceConfig;
use crate::pipeline::plan::{DecisionTiming, Timed, planner};
use crate::pipeline::solve;
use crate::plan::FALLBACK;
use crate::plan::excursion::Excursion;
use crate::plan::turn_back::TurnBackPlanner;
use crate::scenario::Scenario;
use serde::Serialize;
use std::sync::{Arc, Mutex};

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

/// A controller left out of the evaluation, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Skipped {
    /// Which controller.
    pub key: ControllerKey,
    /// Why it was not run.
    pub reason: String,
}

/// An entry of the controller list, or the reason it cannot run on this scenario.
pub type Candidate = Result<ControllerEntry, Skipped>;

/// A DP law's entry, or why it cannot run (no law, or a law that does not fit the scenario).
pub fn law_entry(
    key: ControllerKey,
    law: &Result<solve::SolvedLaw, String>,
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
    laws: &Result<(solve::SolvedLaw, solve::SolvedLaw), String>,
    scenario: &Scenario,
    predictor: &Predictor,
) -> Candidate {
    let key = ControllerKey::DpTwoModels;
    let skipped = |reason: String| Skipped { key, reason };
    let (new_ground, revisit) = laws.as_ref().map_err(|e| skipped(e.clone()))?;
    let law = |v: &solve::SolvedLaw, what: &str| {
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

pub(super) fn lookahead_entry(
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

/// The best excursion rule's entry, or why there is none.
pub(super) fn excursion_entry(scenario: &Scenario, best: Option<&ExcursionEntry>) -> Candidate {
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
pub(super) fn turn_back_entry(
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
