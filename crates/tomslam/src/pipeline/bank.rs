//! A bank of models from several environments (the paper's Section V), built and measured:
//! in each environment its own data collection and fit, a DP law for the target mission on
//! each model, the same for one model fitted to the pooled data of every environment, and the
//! bank ([`crate::bank`]) against each law alone, the pooled law and the planner on the same
//! seeds of the target scenario.
//!
//! # The rules
//! - Each environment's data come from its own `[collect]` protocol with the study's seed,
//!   and its model from its own `[fit]` choices, as `reproduce` collects and fits there.
//! - The pooled model is fitted to every environment's transitions together with the target
//!   scenario's `[fit]` choices (the choices of the mission it is for).
//! - Every law, the pooled one included, is solved for the target's problem: its `δ`, its
//!   longest leg as `d0` and `p0 = 0`, on the study's DP grid.
//! - The bank's members are the environments whose law has a value from the start, in the
//!   order given; the first is active at the start. A member without a law is reported with
//!   the reason and left out.
//! - The bank matches each member on the same fit with every bound the median of the action's
//!   residuals ([`fit::fit_matching_model`]): the scale at which its likelihood reads a bound.
//!   A law solved with another bound rule (a high quantile, or `paper`'s forward margins,
//!   which leave no bound at all) would otherwise be matched on a wider scale, or not at all.
//! - Every controller runs on the seeds `seed, seed + 1, …` of the target scenario.

use super::{ReproduceConfig, ReproduceError, fit, solve};
use crate::bank::{DEFAULT_SWITCH_MARGIN, DEFAULT_WINDOW};
use crate::collect::{Transition, collect, run_count};
use crate::control::{Controller, LawController};
use crate::dp::law::ControlLaw;
use crate::mission::MissionError;
use crate::mission::monte_carlo::{MonteCarloStats, monte_carlo};
use crate::model::Model;
use crate::progress::Progress;
use crate::scenario::Scenario;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;

/// The name of the model fitted to every environment's data together.
pub const POOLED: &str = "pooled";

/// Why a bank study cannot start.
#[derive(Debug, thiserror::Error)]
pub enum BankStudyError {
    /// Fewer than two environments.
    #[error("a bank needs at least two environments, got {0}")]
    TooFew(usize),
    /// More environments than a bank holds.
    #[error("a bank holds at most {max} environments, got {got}")]
    TooMany {
        /// Environments given.
        got: usize,
        /// [`crate::bank::MAX_MEMBERS`].
        max: usize,
    },
    /// Two environments with one name (or names that make one folder name).
    #[error("environment `{0}` is given twice (scenario names must differ)")]
    Duplicate(String),
    /// The reserved name of the pooled model.
    #[error("environment `{POOLED}`: the name is the pooled model's; rename the scenario")]
    Reserved,
    /// An environment whose actions are not the target's.
    #[error(
        "environment `{env}`: its actions ({env_actions}) are not the target scenario's ({target_actions})"
    )]
    Actions {
        /// The environment.
        env: String,
        /// Its action names.
        env_actions: String,
        /// The target's action names.
        target_actions: String,
    },
    /// Collection, fit or a closed-loop run failed.
    #[error("{env}: {source}")]
    Stage {
        /// The environment (or the target scenario, for the closed loop).
        env: String,
        /// What failed.
        source: ReproduceError,
    },
}

/// One environment's model (or the pooled one) and its law for the target.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MemberFit {
    /// The environment's scenario name, or [`POOLED`].
    pub name: String,
    /// SLAM runs collected (for the pooled model, over every environment).
    pub collection_runs: usize,
    /// Transitions fitted.
    pub transitions: usize,
    /// The DP law's numbers from the target's start, if it has a value there.
    pub dp: Option<solve::DpSummary>,
    /// Why there is no law from the start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_infeasible: Option<String>,
}

/// One controller of the comparison over the target's seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BankRow {
    /// `bank`, `law: NAME` or `planner`.
    pub controller: String,
    /// What it is.
    pub description: String,
    /// Runs made.
    pub runs: usize,
    /// Runs that reached the destination.
    pub reached: usize,
    /// Mean time over the runs that reached (s).
    pub time_mean_s: f64,
    /// Sample standard deviation of that time (s).
    pub time_std_s: f64,
    /// Share of decision steps, over all runs, with `p_k > δ`.
    pub share_steps_over_delta: f64,
    /// Largest `p_k` at any decision step.
    pub max_p: f64,
    /// Decision steps over all runs by what decided them (the bank: the active member,
    /// `NAME: recovery` where its law had no action; a law: `recovery`).
    pub decided_by: BTreeMap<String, usize>,
    /// Decision steps over all runs.
    pub steps: usize,
}

impl BankRow {
    fn of(controller: String, description: String, stats: &MonteCarloStats) -> Self {
        let mut decided_by = BTreeMap::new();
        for s in &stats.summaries {
            for (k, n) in &s.decided_by {
                *decided_by.entry(k.clone()).or_insert(0) += n;
            }
        }
        Self {
            controller,
            description,
            runs: stats.runs,
            reached: stats.reached,
            time_mean_s: stats.time_mean_s,
            time_std_s: stats.time_std_s,
            share_steps_over_delta: stats.share_steps_over_delta,
            max_p: stats.max_p,
            decided_by,
            steps: stats.summaries.iter().map(|s| s.steps).sum(),
        }
    }
}

/// What a bank study found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BankStudy {
    /// The scenario every law is solved for and every controller runs on.
    pub target: String,
    /// Seeds per controller.
    pub runs: usize,
    /// Base seed.
    pub seed: u64,
    /// The bank's matching window (transitions).
    pub window: usize,
    /// The bank's switch margin (log-likelihood).
    pub switch_margin: f64,
    /// Per environment, in the order given.
    pub members: Vec<MemberFit>,
    /// The model fitted to every environment's data together.
    pub pooled: MemberFit,
    /// The controllers, in table order: the bank, each law alone, the pooled law, the planner.
    pub controllers: Vec<BankRow>,
    /// Controllers that could not run, with the reason.
    pub skipped: Vec<(String, String)>,
}

/// An environment's data, model and law, to be written out.
#[derive(Clone, Debug)]
pub struct MemberArtefacts {
    /// As in [`MemberFit::name`].
    pub name: String,
    /// The transitions fitted.
    pub data: Vec<Transition>,
    /// The fitted model (the environment's own bound rule), which the law is solved on.
    pub model: Model,
    /// The same fit with every bound the median of its residuals, which the bank's matching
    /// reads ([`fit::fit_matching_model`]).
    pub matching: Model,
    /// Its law for the target, if it has a value from the start.
    pub law: Option<Arc<ControlLaw>>,
}

/// Everything a study built: each environment's and the pooled model's files.
#[derive(Clone, Debug)]
pub struct BankArtefacts {
    /// Per environment, in the order given.
    pub members: Vec<MemberArtefacts>,
    /// The pooled model.
    pub pooled: MemberArtefacts,
}

/// Checks the environments against the target (count, names, action sets).
fn check_environments(target: &Scenario, envs: &[Scenario]) -> Result<(), BankStudyError> {
    if envs.len() < 2 {
        return Err(BankStudyError::TooFew(envs.len()));
    }
    if envs.len() > crate::bank::MAX_MEMBERS {
        return Err(BankStudyError::TooMany {
            got: envs.len(),
            max: crate::bank::MAX_MEMBERS,
        });
    }
    let names = |s: &Scenario| {
        let mut v: Vec<&str> = s.actions.iter().map(|a| a.name.as_str()).collect();
        v.sort_unstable();
        v.join(", ")
    };
    let target_actions = names(target);
    for (k, env) in envs.iter().enumerate() {
        if member_dir(&env.name) == POOLED {
            return Err(BankStudyError::Reserved);
        }
        if envs[..k]
            .iter()
            .any(|e| member_dir(&e.name) == member_dir(&env.name))
        {
            return Err(BankStudyError::Duplicate(env.name.clone()));
        }
        let env_actions = names(env);
        if env_actions != target_actions {
            return Err(BankStudyError::Actions {
                env: env.name.clone(),
                env_actions,
                target_actions: target_actions.clone(),
            });
        }
    }
    Ok(())
}

/// The configuration an environment collects and fits with: the target's study settings with
/// the environment's own protocol and bound rule.
fn environment_config(env: &Scenario, config: &ReproduceConfig) -> ReproduceConfig {
    let own = if config.quick {
        ReproduceConfig::quick(env, config.seed)
    } else {
        ReproduceConfig::full(env, config.seed)
    };
    ReproduceConfig {
        collect: own.collect,
        w0_rule: own.w0_rule,
        ..config.clone()
    }
}

/// Fits `data` with `fit_rules`' `[fit]` choices and solves its law for `target`.
fn fit_and_solve(
    name: &str,
    fit_rules: &Scenario,
    data: Vec<Transition>,
    collection_runs: usize,
    target: &Scenario,
    config: &ReproduceConfig,
) -> Result<Member, BankStudyError> {
    let stage = |source: ReproduceError| BankStudyError::Stage {
        env: name.to_owned(),
        source,
    };
    let no_bootstrap = fit::BootstrapConfig {
        replicates: 0,
        seed: config.seed,
    };
    let fitted = fit::fit_stage(fit_rules, &data, config.w0_rule, no_bootstrap)
        .map_err(|e| stage(e.into()))?;
    let matching = fit::fit_matching_model(fit_rules, &data).map_err(|e| stage(e.into()))?;
    let law = solve::solve_law(&fitted.model, target, config);
    let fit = MemberFit {
        name: name.to_owned(),
        collection_runs,
        transitions: data.len(),
        dp: law.as_ref().ok().map(|v| v.summary.clone()),
        dp_infeasible: law
            .as_ref()
            .err()
            .map(|e| format!("dynamic programming: {e}")),
    };
    let artefacts = MemberArtefacts {
        name: name.to_owned(),
        data,
        model: fitted.model,
        matching,
        law: law.ok().map(|v| v.law),
    };
    Ok((fit, artefacts))
}

/// An environment's (or the pooled model's) numbers and files.
type Member = (MemberFit, MemberArtefacts);

/// Collects, fits and solves in every environment, then pools their data (module docs).
fn build(
    target: &Scenario,
    envs: &[Scenario],
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<(Vec<Member>, Member), BankStudyError> {
    let mut members = Vec::with_capacity(envs.len());
    let mut pooled = Vec::new();
    let mut pooled_runs = 0;
    for env in envs {
        let own = environment_config(env, config);
        let runs = run_count(env, &own.collect);
        progress.stage(&format!("collect in {}", env.name), runs as u64);
        let data = collect(env, &own.collect, config.seed, progress).map_err(|e| {
            BankStudyError::Stage {
                env: env.name.clone(),
                source: e.into(),
            }
        })?;
        pooled.extend(data.iter().cloned());
        pooled_runs += runs;
        members.push(fit_and_solve(&env.name, env, data, runs, target, &own)?);
    }
    let pooled = fit_and_solve(POOLED, target, pooled, pooled_runs, target, config)?;
    Ok((members, pooled))
}

/// A controller to compare: its name, description and constructor, or why it cannot run.
type Entry = Result<(String, String, Box<dyn Fn() -> Box<dyn Controller> + Sync>), String>;

/// The law of `m` alone, or why it has none.
fn law_entry(target: &Scenario, m: &MemberArtefacts, why: Option<&String>) -> Entry {
    let law = m
        .law
        .clone()
        .ok_or_else(|| why.cloned().unwrap_or_default())?;
    let predictor = fit::model_predictor(target, &m.model);
    let name = format!("law: {}", m.name);
    let c =
        LawController::new(law, &target.actions, predictor, &name).map_err(|e| e.to_string())?;
    let what = if m.name == POOLED {
        "the DP law on the model fitted to every environment's data together".to_owned()
    } else {
        format!("the DP law on the model fitted in `{}` alone", m.name)
    };
    Ok((name, what, Box::new(move || Box::new(c.clone()))))
}

/// The bank of the members that have a law, each matched on its median-bound fit.
fn bank_entry(target: &Scenario, members: &[MemberArtefacts]) -> Entry {
    let bank: super::evaluate::BankMembers<'_> = members
        .iter()
        .filter_map(|m| {
            let law = m.law.clone()?;
            let predictor = fit::model_predictor(target, &m.model);
            Some((m.name.as_str(), m.matching.clone(), law, predictor))
        })
        .collect();
    let names: Vec<String> = bank.iter().map(|m| format!("`{}`", m.0)).collect();
    if names.len() < 2 {
        return Err(format!(
            "fewer than two environments have a law from the start ({})",
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join(", ")
            }
        ));
    }
    let e = super::evaluate::bank_entry(Ok(bank), target).map_err(|s| s.reason)?;
    Ok((
        "bank".to_owned(),
        format!(
            "a bank of the {} models with their laws, the one that best explains the last {DEFAULT_WINDOW} transitions deciding",
            names.join(", ")
        ),
        e.make,
    ))
}

/// The receding-horizon planner on the target, or why it cannot run.
fn planner_entry(target: &Scenario, config: &ReproduceConfig) -> Entry {
    let e = super::evaluate::planner_entry(target, config).map_err(|s| s.reason)?;
    Ok(("planner".to_owned(), e.description, e.make))
}

/// Builds the bank from `envs` and compares it on `target` (module docs); `planner` adds the
/// receding-horizon planner's row. Uses `config`'s seed, runs and DP grid; each environment
/// collects and fits by its own rules.
///
/// # Errors
/// [`BankStudyError`] for fewer than two environments, duplicate names, action sets that
/// differ from the target's, or a stage that fails (naming the environment).
pub fn bank_study(
    target: &Scenario,
    envs: &[Scenario],
    config: &ReproduceConfig,
    planner: bool,
    progress: &dyn Progress,
) -> Result<(BankStudy, BankArtefacts), BankStudyError> {
    check_environments(target, envs)?;
    let (members, (pooled_fit, pooled)) = build(target, envs, config, progress)?;
    let (fits, members): (Vec<MemberFit>, Vec<MemberArtefacts>) = members.into_iter().unzip();
    let mut entries = vec![bank_entry(target, &members)];
    for (m, f) in members.iter().zip(&fits) {
        entries.push(law_entry(target, m, f.dp_infeasible.as_ref()));
    }
    entries.push(law_entry(
        target,
        &pooled,
        pooled_fit.dp_infeasible.as_ref(),
    ));
    if planner {
        entries.push(planner_entry(target, config));
    }
    let names = ["bank".to_owned()]
        .into_iter()
        .chain(fits.iter().map(|f| format!("law: {}", f.name)))
        .chain([format!("law: {POOLED}"), "planner".to_owned()]);
    let (controllers, skipped) = compare(target, entries, names, config, progress)?;
    Ok((
        BankStudy {
            target: target.name.clone(),
            runs: config.runs,
            seed: config.seed,
            window: DEFAULT_WINDOW,
            switch_margin: DEFAULT_SWITCH_MARGIN,
            members: fits,
            pooled: pooled_fit,
            controllers,
            skipped,
        },
        BankArtefacts { members, pooled },
    ))
}

/// The table's rows and the skipped controllers.
type Compared = (Vec<BankRow>, Vec<(String, String)>);

/// Runs every entry on the same seeds of `target`; `names` names the entries in order.
fn compare(
    target: &Scenario,
    entries: Vec<Entry>,
    names: impl Iterator<Item = String>,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<Compared, BankStudyError> {
    let runnable = entries.iter().filter(|e| e.is_ok()).count();
    progress.stage("monte carlo", (runnable * config.runs) as u64);
    let (mut rows, mut skipped) = (Vec::new(), Vec::new());
    for (entry, name) in entries.into_iter().zip(names) {
        match entry {
            Err(why) => skipped.push((name, why)),
            Ok((name, description, make)) => {
                let stats = monte_carlo(target, &make, config.runs, config.seed, progress)
                    .map_err(|e: MissionError| BankStudyError::Stage {
                        env: target.name.clone(),
                        source: e.into(),
                    })?;
                rows.push(BankRow::of(name, description, &stats));
            }
        }
    }
    Ok((rows, skipped))
}

/// The bank file of a study's members that have a law ([`crate::bank`]'s format), with the
/// matching model at `NAME/matching_model.json` and the law at `NAME/control_law.csv`
/// relative to it.
pub fn bank_toml(study: &BankStudy) -> String {
    let mut s = format!(
        "# A bank of the models fitted in each environment, their laws solved for `{}`.\n\
         window = {}\nswitch_margin = {:?}\n",
        study.target, study.window, study.switch_margin
    );
    for m in study.members.iter().filter(|m| m.dp.is_some()) {
        let name = toml::Value::String(m.name.clone());
        let path = |file: &str| toml::Value::String(format!("{}/{file}", member_dir(&m.name)));
        s.push_str(&format!(
            "\n[[member]]\nname = {name}\nmodel = {}\nlaw = {}\n",
            path("matching_model.json"),
            path("control_law.csv")
        ));
    }
    s
}

/// The folder of a member's files: its name with every character other than a letter, a
/// digit, `-`, `_` or `.` replaced by `_` (a leading `.` too).
pub fn member_dir(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if out.starts_with('.') || out.is_empty() {
        out.insert(0, '_');
    }
    out
}
