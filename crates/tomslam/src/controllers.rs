//! Controllers by name: the one text syntax (a *controller spec*) that the command line, the
//! Python package and sweep files use to say which controller drives a mission.
//!
//! | spec | controller |
//! |---|---|
//! | `hysteresis` | the paper's heuristic: 15 cm/s, turn back at 0.015, forward again at 0.009 |
//! | `hysteresis:SPEED_M_PER_S,UPPER,LOWER` | another hysteresis setting |
//! | `script:NAME*COUNT,NAME,...` | a fixed action script, e.g. `script:fwd10*12,rotate,back10*6` |
//! | `law:CONTROL_LAW.csv` | a DP control law written by `tomslam solve` |
//! | `bank:BANK.toml` | a bank of models with their laws, the one that best explains the recent transitions deciding ([`crate::bank`]) |
//! | `planner[:MARGIN]` | the receding-horizon covariance planner, the scenario's beacons as a prior map; the predicted `p` kept `MARGIN` below `δ` (default [`crate::plan::DEFAULT_MARGIN`], 0.0003) |
//! | `planner-mapped[:MARGIN]` | the same planner, assuming only the beacons mapped so far |
//! | `excursion:NEW,REVISIT,BACK,LOWER[,MARGIN]` | the excursion rule ([`crate::plan::excursion`]): `NEW` on new ground, `REVISIT` on ground already driven, turn back when the predicted next `p` passes `δ − MARGIN`, back up with `BACK` until `p ≤ LOWER · δ` |
//! | `turn-back:PARTICLES:EXCURSION` | the turn-back planner ([`crate::plan::turn_back`]): the excursion rule `EXCURSION`, with every turn back chosen by rollouts in `PARTICLES` sampled futures |
//! | `turn-back-finish:PARTICLES:EXCURSION` | the same, also driving the fastest forward action that every sampled future shows finishing within `δ − margin` ([`TurnBackPlanner::with_finish`]) |
//! | `standing-start:N:SPEC` | `N` rotations on the spot at the start, then the controller `SPEC` ([`crate::control::StandingStart`]) |
//!
//! [`ControllerSpec::parse`] checks a spec against a scenario once (reading a law file, say)
//! and [`ControllerSpec::make`] then makes fresh controllers, one per Monte Carlo run, on any
//! thread.

use crate::bank::{BankController, BankFile, BankMember};
use crate::control::{ControlError, Controller, Hysteresis, LawController, Script, StandingStart};
use crate::dp::DpError;
use crate::dp::law::{ControlLaw, LawMismatch, Lookup};
use crate::plan::excursion::{Excursion, ExcursionSetting};
use crate::plan::turn_back::TurnBackPlanner;
use crate::plan::{PlanError, PlanOptions, Planner, PriorMap};
use crate::scenario::Scenario;
use std::path::Path;
use std::sync::Arc;

/// The spec forms, for messages.
pub const SPEC_FORMS: &str = "hysteresis, hysteresis:SPEED,UPPER,LOWER, script:ACTIONS, \
                              law:CONTROL_LAW.csv, bank:BANK.toml, planner[:MARGIN], \
                              planner-mapped[:MARGIN], \
                              excursion:NEW,REVISIT,BACK,LOWER[,MARGIN], \
                              turn-back:PARTICLES:EXCURSION, turn-back-finish:PARTICLES:EXCURSION \
                              or standing-start:N:SPEC";

/// The prefix of a standing start, `standing-start:`.
pub const STANDING_START: &str = "standing-start:";

/// Splits `standing-start:N:SPEC` into `N` as written and the inner `SPEC`; `None` for any
/// other spec (or one without the second colon).
pub fn split_standing_start(spec: &str) -> Option<(&str, &str)> {
    spec.strip_prefix(STANDING_START)?.split_once(':')
}

/// The file a `law:FILE` or `bank:FILE` spec reads (also inside `standing-start:N:`), if
/// any: an input of the command, which its outputs may not replace.
pub fn law_file(spec: &str) -> Option<&Path> {
    let inner = split_standing_start(spec).map_or(spec, |(_, s)| s);
    inner
        .strip_prefix("law:")
        .or_else(|| inner.strip_prefix("bank:"))
        .map(Path::new)
}

/// Why a controller spec cannot be used with a scenario.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The spec does not parse.
    #[error("controller `{spec}`: {reason}")]
    Syntax {
        /// The spec as given.
        spec: String,
        /// What is wrong and what would be valid.
        reason: String,
    },
    /// The spec names no controller.
    #[error("unknown controller `{spec}`; use {SPEC_FORMS}")]
    Unknown {
        /// The spec as given.
        spec: String,
    },
    /// The controller does not fit the scenario's actions.
    #[error("controller `{spec}`: {error}")]
    Control {
        /// The spec as given.
        spec: String,
        /// The controller's own error.
        error: ControlError,
    },
    /// The planner cannot be set up.
    #[error("controller `{spec}`: {error}")]
    Plan {
        /// The spec as given.
        spec: String,
        /// The planner's error.
        error: PlanError,
    },
    /// The law file cannot be read.
    #[error("control law: {error}")]
    LawFile {
        /// Why it cannot be read, naming the file.
        error: crate::input::InputError,
    },
    /// The law file is not a control-law table.
    #[error("control law {path}: {error}")]
    LawTable {
        /// The file.
        path: String,
        /// What is wrong, naming the line.
        error: DpError,
    },
    /// The law was solved for another problem than the scenario's (forcing it uses it
    /// anyway).
    #[error("control law {path} does not fit the scenario (forced, it is used anyway): {error}")]
    LawMismatch {
        /// The file.
        path: String,
        /// How it differs.
        error: LawMismatch,
    },
}

/// A parsed controller spec, from which fresh controllers are made without parsing or reading
/// files again.
#[derive(Clone)]
pub enum ControllerSpec {
    /// The paper's heuristic or another hysteresis setting.
    Hysteresis(Hysteresis),
    /// A fixed action script.
    Script(Script),
    /// A DP control law.
    Law(LawController),
    /// A bank of models with their laws.
    Bank(BankController),
    /// The receding-horizon covariance planner.
    Planner(Planner),
    /// The excursion rule.
    Excursion(Excursion),
    /// The turn-back planner.
    TurnBack(TurnBackPlanner),
    /// Rotations on the spot at the start, then another controller.
    StandingStart {
        /// Rotations before the inner controller takes over.
        rotations: usize,
        /// The controller after them.
        inner: Box<ControllerSpec>,
        /// The scenario's action index of the rotation.
        rotate: usize,
    },
}

impl ControllerSpec {
    /// The controller of a control law `law` (from `source`, a file or another description
    /// used in messages and in the controller's name `DP law {source}`): checked against the
    /// scenario's actions, δ and d0 (the longest leg's length, [`Scenario::longest_leg_m`])
    /// unless `force`; its recovery backs up fastest first.
    ///
    /// # Errors
    /// [`SpecError::LawMismatch`] for a law of another problem, [`SpecError::Control`] for a
    /// law whose actions the scenario's headings do not allow.
    pub fn of_law(
        law: Arc<ControlLaw>,
        scenario: &Scenario,
        force: bool,
        source: &str,
    ) -> Result<Self, SpecError> {
        checked_law(law, scenario, force, source).map(Self::Law)
    }

    /// Parses `spec` for `scenario`. With `force`, a control law is used even if it does not
    /// fit the scenario (another δ or d0, actions its headings do not allow).
    ///
    /// # Errors
    /// [`SpecError`], naming the spec or the law file and what would be valid.
    pub fn parse(spec: &str, scenario: &Scenario, force: bool) -> Result<Self, SpecError> {
        let (kind, rest) = spec.split_once(':').unwrap_or((spec, ""));
        let control = |error| SpecError::Control {
            spec: spec.to_owned(),
            error,
        };
        if spec.starts_with(STANDING_START) {
            return standing_start(spec, scenario, force);
        }
        Ok(match kind {
            "hysteresis" if !spec.contains(':') => {
                ControllerSpec::Hysteresis(Hysteresis::paper(&scenario.actions).map_err(control)?)
            }
            "hysteresis" => ControllerSpec::Hysteresis(hysteresis(spec, rest, scenario)?),
            "script" => {
                ControllerSpec::Script(Script::parse(rest, &scenario.actions).map_err(control)?)
            }
            "planner" | "planner-mapped" => {
                ControllerSpec::Planner(planner(spec, kind, rest, scenario)?)
            }
            "excursion" => ControllerSpec::Excursion(excursion(spec, rest, scenario)?),
            "turn-back" => ControllerSpec::TurnBack(turn_back(spec, rest, scenario)?),
            "turn-back-finish" => {
                ControllerSpec::TurnBack(turn_back(spec, rest, scenario)?.with_finish(true))
            }
            "law" if !rest.is_empty() => {
                ControllerSpec::Law(law_controller(spec, Path::new(rest), scenario, force)?)
            }
            "bank" if !rest.is_empty() => bank(spec, Path::new(rest), scenario, force)?,
            _ => {
                return Err(SpecError::Unknown {
                    spec: spec.to_owned(),
                });
            }
        })
    }

    /// A fresh controller.
    pub fn make(&self) -> Box<dyn Controller> {
        match self {
            ControllerSpec::Hysteresis(h) => Box::new(h.clone()),
            ControllerSpec::Script(s) => Box::new(s.clone()),
            ControllerSpec::Law(l) => Box::new(l.clone()),
            ControllerSpec::Bank(b) => Box::new(b.clone()),
            ControllerSpec::Planner(p) => Box::new(p.clone()),
            ControllerSpec::Excursion(e) => Box::new(e.clone()),
            ControllerSpec::TurnBack(t) => Box::new(t.clone()),
            ControllerSpec::StandingStart {
                rotations,
                inner,
                rotate,
            } => Box::new(StandingStart::with_rotation(
                inner.make(),
                *rotate,
                *rotations,
            )),
        }
    }
}

/// Most rotations of a standing start.
pub const MAX_STANDING_ROTATIONS: usize = 100;

/// `standing-start:N:SPEC`.
fn standing_start(
    spec: &str,
    scenario: &Scenario,
    force: bool,
) -> Result<ControllerSpec, SpecError> {
    let syntax = |reason: String| SpecError::Syntax {
        spec: spec.to_owned(),
        reason,
    };
    let Some((n, inner)) = split_standing_start(spec) else {
        return Err(syntax(
            "expected standing-start:N:SPEC, e.g. standing-start:2:hysteresis".to_owned(),
        ));
    };
    let rotations = n
        .trim()
        .parse::<usize>()
        .ok()
        .filter(|r| (1..=MAX_STANDING_ROTATIONS).contains(r))
        .ok_or_else(|| {
            syntax(format!(
                "N = `{n}`: give a whole number of rotations from 1 to {MAX_STANDING_ROTATIONS}"
            ))
        })?;
    if inner.starts_with(STANDING_START) {
        return Err(syntax(
            "one standing start is enough: SPEC cannot be another".to_owned(),
        ));
    }
    let inner = ControllerSpec::parse(inner, scenario, force)?;
    let rotate =
        StandingStart::rotation_of(&scenario.actions).map_err(|error| SpecError::Control {
            spec: spec.to_owned(),
            error,
        })?;
    Ok(ControllerSpec::StandingStart {
        rotations,
        inner: Box::new(inner),
        rotate,
    })
}

/// `hysteresis:SPEED,UPPER,LOWER`.
fn hysteresis(spec: &str, rest: &str, scenario: &Scenario) -> Result<Hysteresis, SpecError> {
    let syntax = || SpecError::Syntax {
        spec: spec.to_owned(),
        reason: "expected hysteresis:SPEED,UPPER,LOWER with positive numbers and LOWER ≤ UPPER"
            .to_owned(),
    };
    let nums: Vec<f64> = rest
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| syntax())?;
    if nums.len() != 3 || nums.iter().any(|x| !x.is_finite() || *x <= 0.0) || nums[2] > nums[1] {
        return Err(syntax());
    }
    Hysteresis::new(&scenario.actions, nums[0], nums[1], nums[2]).map_err(|error| {
        SpecError::Control {
            spec: spec.to_owned(),
            error,
        }
    })
}

/// `excursion:NEW,REVISIT,BACK,LOWER[,MARGIN]`.
fn excursion(spec: &str, rest: &str, scenario: &Scenario) -> Result<Excursion, SpecError> {
    let syntax = |reason: &str| SpecError::Syntax {
        spec: spec.to_owned(),
        reason: format!(
            "{reason}; expected excursion:NEW,REVISIT,BACK,LOWER[,MARGIN], e.g. excursion:fwd5,fwd15,back10,0.5"
        ),
    };
    let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
    if !(4..=5).contains(&parts.len()) {
        return Err(syntax("four or five fields"));
    }
    let number = |s: &str, what: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| syntax(&format!("{what} = `{s}` is not a number")))
    };
    let setting = ExcursionSetting {
        new_ground: parts[0].to_owned(),
        revisit: parts[1].to_owned(),
        back: parts[2].to_owned(),
        lower: number(parts[3], "LOWER")?,
        margin: match parts.get(4) {
            Some(m) => number(m, "MARGIN")?,
            None => crate::plan::DEFAULT_MARGIN,
        },
    };
    Excursion::new(Arc::new(scenario.clone()), setting).map_err(|error| SpecError::Control {
        spec: spec.to_owned(),
        error,
    })
}

/// `turn-back:PARTICLES:excursion:...`.
fn turn_back(spec: &str, rest: &str, scenario: &Scenario) -> Result<TurnBackPlanner, SpecError> {
    let syntax = |reason: String| SpecError::Syntax {
        spec: spec.to_owned(),
        reason: format!(
            "{reason}; expected turn-back:PARTICLES:EXCURSION, e.g. turn-back:16:excursion:fwd5,fwd15,back10,0.5"
        ),
    };
    let (n, inner) = rest
        .split_once(':')
        .ok_or_else(|| syntax("no base rule".to_owned()))?;
    let particles = n
        .trim()
        .parse::<usize>()
        .map_err(|_| syntax(format!("PARTICLES = `{n}` is not a whole number")))?;
    let base = match inner.split_once(':') {
        Some(("excursion", fields)) => excursion(inner, fields, scenario)?,
        _ => {
            return Err(syntax(format!(
                "the base rule `{inner}` is not an excursion rule"
            )));
        }
    };
    TurnBackPlanner::new(Arc::new(scenario.clone()), base, particles).map_err(|error| {
        SpecError::Control {
            spec: spec.to_owned(),
            error,
        }
    })
}

/// `planner[:MARGIN]` or `planner-mapped[:MARGIN]`.
fn planner(spec: &str, kind: &str, rest: &str, scenario: &Scenario) -> Result<Planner, SpecError> {
    let margin = if rest.is_empty() {
        crate::plan::DEFAULT_MARGIN
    } else {
        rest.trim().parse::<f64>().map_err(|_| SpecError::Syntax {
            spec: spec.to_owned(),
            reason: format!("expected {kind}:MARGIN, e.g. {kind}:0.0003"),
        })?
    };
    // `planner` plans with the scenario's beacons as a prior map: with only the beacons
    // mapped so far, the corridor has no feasible plan to the destination.
    let prior_map = if kind == "planner" {
        PriorMap::Scenario
    } else {
        PriorMap::Mapped
    };
    let options = PlanOptions {
        margin,
        prior_map,
        ..PlanOptions::default()
    };
    Planner::new(Arc::new(scenario.clone()), options).map_err(|error| SpecError::Plan {
        spec: spec.to_owned(),
        error,
    })
}

/// The controller of `law` for [`ControllerSpec::of_law`].
fn checked_law(
    law: Arc<ControlLaw>,
    scenario: &Scenario,
    force: bool,
    source: &str,
) -> Result<LawController, SpecError> {
    if !force {
        law.check_against(
            &scenario.actions,
            scenario.task.delta,
            scenario.longest_leg_m(),
        )
        .map_err(|error| SpecError::LawMismatch {
            path: source.to_owned(),
            error,
        })?;
    }
    // Recovery ranks backward actions by speed: faster backing up lowers p faster.
    let speeds: Vec<f64> = scenario.actions.iter().map(|a| a.delta_d_m()).collect();
    let rank = Arc::new(move |i: usize, _p: f64| -speeds[i]);
    let controller = LawController::new(law, &scenario.actions, rank, &format!("DP law {source}"))
        .map_err(|error| SpecError::Control {
            spec: source.to_owned(),
            error,
        })?;
    Ok(controller)
}

/// The `law:FILE` controller: a table written by `tomslam solve`, checked against the scenario
/// unless `force`.
fn law_controller(
    spec: &str,
    path: &Path,
    scenario: &Scenario,
    force: bool,
) -> Result<LawController, SpecError> {
    let shown = path.display().to_string();
    let names: Vec<String> = scenario.actions.iter().map(|a| a.name.clone()).collect();
    let file = crate::input::open_bounded(path, crate::input::MAX_TABLE_BYTES)
        .map_err(|error| SpecError::LawFile { error })?;
    let law = ControlLaw::read_csv(std::io::BufReader::new(file), names, Lookup::RoundUp).map_err(
        |error| SpecError::LawTable {
            path: shown.clone(),
            error,
        },
    )?;
    checked_law(Arc::new(law), scenario, force, &shown).map_err(|e| match e {
        SpecError::Control { error, .. } => SpecError::Control {
            spec: spec.to_owned(),
            error,
        },
        other => other,
    })
}

/// `bank:FILE.toml`: the bank file, each member's model and law (paths relative to the
/// file's folder), each law checked against the scenario as `law:` checks one.
fn bank(
    spec: &str,
    path: &Path,
    scenario: &Scenario,
    force: bool,
) -> Result<ControllerSpec, SpecError> {
    let shown = path.display().to_string();
    let bad = |reason: String| SpecError::Syntax {
        spec: spec.to_owned(),
        reason: format!("bank file {shown}: {reason}"),
    };
    let text = crate::input::read_text_bounded(path, crate::input::MAX_DOCUMENT_BYTES)
        .map_err(|error| SpecError::LawFile { error })?;
    let file = BankFile::parse(&text).map_err(bad)?;
    let dir = path.parent().unwrap_or_else(|| Path::new(""));
    let mut members = Vec::new();
    for (i, entry) in file.member.iter().enumerate() {
        let model_path = dir.join(&entry.model);
        let model = crate::model::Model::from_file(&model_path)
            .map_err(|e| bad(format!("member[{i}].model ({}): {e}", model_path.display())))?;
        let law = law_controller(spec, &dir.join(&entry.law), scenario, force)?;
        members.push(BankMember {
            name: entry.name.clone(),
            model: Arc::new(model),
            law,
        });
    }
    BankController::new(members, &scenario.actions, file.window, file.switch_margin)
        .map(ControllerSpec::Bank)
        .ok_or_else(|| bad("no members".to_owned()))
}
