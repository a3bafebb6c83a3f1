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
pub mod evaluate;
pub mod findings;
pub mod fit;
pub mod plan;
pub mod solve;

pub use evaluate::{ControllerKey, ControllerResult, Skipped, SweepEntry};
pub use fit::{FittedAction, FittedModel, MapKind};
pub use plan::{DecisionTiming, OpenLoopPlan};
pub use solve::{DpSummary, SolvedLaws, Variant};

use crate::collect::{CollectError, Transition, collect, run_count};
use crate::mission::{MissionError, MissionLog, RunOptions, run_mission};
use crate::model::fit::{FitError, W0Rule};
use crate::progress::Progress;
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

/// What can stop a reproduction.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// Data collection failed.
    #[error("data collection: {0}")]
    Collect(#[from] CollectError),
    /// Fitting failed.
    #[error("model fitting: {0}")]
    Fit(#[from] FitError),
    /// A closed-loop run failed.
    #[error("closed loop: {0}")]
    Mission(#[from] MissionError),
    /// Neither DP law has a value from the start, so there is nothing to reproduce.
    #[error("neither DP law has a value from the start: {fitted}; {published}")]
    NoDpLaw {
        /// Why the fitted model's DP has none.
        fitted: String,
        /// Why the published model's DP has none.
        published: String,
    },
}

/// Everything a reproduction produced, as written to `results.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ReproduceResults {
    /// Scenario name.
    pub scenario: String,
    /// The configuration.
    pub config: ReproduceConfig,
    /// `δ`.
    pub delta: f64,
    /// `d0` of the DP (m): the longest leg's length, the path's without waypoints (the laws
    /// are solved for it, [`solve::solve_variant`]).
    pub d0_m: f64,
    /// Transitions collected.
    pub transitions: usize,
    /// Collection runs.
    pub collection_runs: usize,
    /// The fitted model per action.
    pub fit: Vec<FittedAction>,
    /// The DP solution on the fitted model.
    pub dp: Option<DpSummary>,
    /// Why the fitted model's DP has no value from the start, if it has none.
    pub dp_infeasible: Option<String>,
    /// When the fitted model has a law from the start: whether the same data, refitted with
    /// the power laws' floor lowered from the paper's 0.0005 to [`LOW_FLOOR`], still gives one.
    /// `false` means the law owes its existence to the floor rule (below the floor every action
    /// maps `p` to the floor, so drives that start below it are almost free in the model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_with_low_floor: Option<bool>,
    /// The fitted model's progress ratio at `δ` ([`crate::model::reach::progress_ratio`]):
    /// above 1, backing up lowers `p` per metre faster than driving on raises it, worst case.
    pub progress_ratio: Option<f64>,
    /// The same for the paper's published model (1.125), when its actions are the scenario's.
    pub paper_progress_ratio: Option<f64>,
    /// The DP solution on the paper's published model (Section IV-A).
    pub dp_paper_model: Option<DpSummary>,
    /// Why that has no value from the start, if it has none.
    pub dp_paper_model_infeasible: Option<String>,
    /// The paper's own solver (Section III-C) on its published model.
    pub paper_solver: Option<solve::PaperSolverSummary>,
    /// Why it did not run, if it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper_solver_not_run: Option<String>,
    /// The Section V option: models of new ground and of revisits, and their DP laws.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub two_models: Option<solve::RegimeSummary>,
    /// Why the option has no result, when it was asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub two_models_not_run: Option<String>,
    /// The open-loop plan from the start on the filter's covariance recursion.
    pub open_loop: Option<OpenLoopPlan>,
    /// Why there is none, if there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_loop_infeasible: Option<String>,
    /// Monte Carlo results: the planner, the DP laws, the heuristic and the baselines.
    pub controllers: Vec<ControllerResult>,
    /// Controllers the scenario could not support, with the reason (omitted when empty).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<Skipped>,
    /// The hysteresis sweep, on its training seeds.
    pub sweep: Vec<SweepEntry>,
    /// The excursion-rule sweep ([`evaluate::excursion_grid`]), on the same training seeds.
    pub excursion_sweep: Vec<evaluate::ExcursionEntry>,
    /// The excursion rules' margin as measured on the training seeds
    /// ([`crate::plan::margin::measure_margin`]); `None` where the configuration fixes it
    /// ([`ReproduceConfig::excursion_margin`]) or there is no excursion rule.
    pub excursion_margin: Option<crate::plan::margin::MeasuredMargin>,
    /// First seed of the sweep's training runs ([`ReproduceConfig::sweep_training_seed`];
    /// `runs` seeds from there).
    pub sweep_training_seed: u64,
    /// The DP law with the fewest failures, then the shortest mean time.
    pub best_dp: ControllerKey,
    /// Mean time of that DP law / mean time of the paper's heuristic, in our runs (`None`
    /// when the heuristic was skipped).
    pub ratio_dp_to_heuristic: Option<f64>,
    /// The paper's 1220 s / 1409 s.
    pub paper_ratio_dp_to_heuristic: f64,
    /// The findings, including why the DP law loses where it does: typed values, written
    /// to `results.json` as their plain-language text.
    pub findings: Vec<findings::Finding>,
}

impl ReproduceResults {
    /// [`ReproduceResults::d0_m`] to the centimetre, as the report and the command line show
    /// it (a leg's length has many digits).
    pub fn d0_shown_m(&self) -> f64 {
        (self.d0_m * 100.0).round() / 100.0
    }

    /// The result of a controller, if it ran.
    pub fn controller(&self, key: ControllerKey) -> Option<&ControllerResult> {
        self.controllers.iter().find(|c| c.key == key)
    }
}

/// The artefacts of a reproduction besides the results: the model, the laws, the data and one
/// recorded mission per headline controller, for figures.
pub struct ReproduceArtefacts {
    /// The fitted model, its fit report and table.
    pub fitted: FittedModel,
    /// The DP laws that have a value from the start.
    pub variants: Vec<(ControllerKey, Variant)>,
    /// The collected transitions.
    pub data: Vec<Transition>,
    /// A recorded run (base seed) of the planner, the best DP law, the paper's heuristic and
    /// the DP law on the fitted model (those that ran).
    pub runs: Vec<(ControllerKey, MissionLog)>,
    /// Wall-clock planning times: the open-loop plan (s) and the planner's decisions in the
    /// Monte Carlo runs (not deterministic, so not in the results).
    pub timings: Timings,
}

/// Wall-clock times of the planner (vary from run to run; written to `timings.json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    /// The open-loop plan from the start (s).
    pub open_loop_plan_s: Option<f64>,
    /// The receding-horizon planner's decisions over all Monte Carlo runs.
    pub planner_decisions: Option<DecisionTiming>,
}

impl ReproduceArtefacts {
    /// The recorded run of a controller, if any.
    pub fn run(&self, key: ControllerKey) -> Option<&MissionLog> {
        self.runs.iter().find(|(k, _)| *k == key).map(|(_, l)| l)
    }
}

/// The DP law with the fewest failures, then the shortest mean time.
fn best_dp(controllers: &[ControllerResult]) -> Option<ControllerKey> {
    controllers
        .iter()
        .filter(|c| c.key.is_dp_law())
        .min_by(|a, b| {
            a.stats
                .failures
                .cmp(&b.stats.failures)
                .then(a.stats.time_mean_s.total_cmp(&b.stats.time_mean_s))
        })
        .map(|c| c.key)
}

/// Runs stages 1–4 of the pipeline.
pub fn reproduce(
    scenario: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<(ReproduceResults, ReproduceArtefacts), ReproduceError> {
    let runs = run_count(scenario, &config.collect);
    progress.stage("collect", runs as u64);
    let data = collect(scenario, &config.collect, config.seed, progress)?;
    progress.stage("fit + solve + plan", 3);
    let boot = fit::BootstrapConfig {
        replicates: config.bootstrap,
        seed: config.seed,
    };
    let fitted = fit::fit_stage(scenario, &data, config.w0_rule, boot)?;
    progress.tick();
    let laws = solve::solve_stage(scenario, &fitted.model, config);
    progress.tick();
    if let (Err(f), Err(p)) = (&laws.fitted, &laws.published) {
        return Err(ReproduceError::NoDpLaw {
            fitted: f.clone(),
            published: p.clone(),
        });
    }
    let with_low_floor = laws
        .fitted
        .is_ok()
        .then(|| has_law_with_floor(scenario, &data, config, LOW_FLOOR));
    let open_loop = plan::plan_stage(scenario, config);
    progress.tick();
    let (sweep, (excursion_margin, excursions)) = baseline_sweeps(scenario, config, progress)?;
    let predictor = fit::model_predictor(scenario, &fitted.model);
    let best_sweep = evaluate::SweepChoice {
        best: evaluate::best_of_sweep(&sweep),
        fastest: evaluate::fastest_of_sweep(&sweep),
        excursion: evaluate::best_of_excursions(&excursions),
    };
    let regimes = config.two_models.then(|| {
        fit::fit_regimes(scenario, &data, &fitted.model, config.w0_rule)
            .and_then(|m| solve::solve_regimes(scenario, &m, config).map(|l| (m, l)))
    });
    let mut candidates = evaluate::controller_list(scenario, config, &laws, &predictor, best_sweep);
    if let Some(r) = &regimes {
        insert_regime_entry(&mut candidates, r, scenario, &predictor);
    }
    skip_planner_without_plan(&mut candidates, &open_loop);
    let mut evaluation = evaluate::evaluate(scenario, &candidates, config, progress)?;
    let timings = timings(open_loop.as_ref().ok().map(|o| o.1), &candidates);
    let open_loop = open_loop.map(|o| o.0);
    if let Ok(plan) = &open_loop {
        gaps_to_plan(&mut evaluation.controllers, plan);
    }
    let best = best_dp(&evaluation.controllers).unwrap_or(ControllerKey::Dp);
    let keys = recorded_keys(best);
    let recorded = record_runs(scenario, &candidates, &keys, config.seed, progress)?;
    let mut results = assemble(
        scenario, config, &data, runs, &fitted, &laws, evaluation, sweep, best,
    );
    results.excursion_sweep = excursions;
    results.excursion_margin = excursion_margin;
    if let Some(r) = regimes {
        record_regimes(&mut results, r);
    }
    results.dp_with_low_floor = with_low_floor.transpose()?;
    results.open_loop_infeasible = open_loop.as_ref().err().cloned();
    results.open_loop = open_loop.ok();
    results.findings = findings_of(&results);
    let variants = [
        (ControllerKey::Dp, laws.fitted),
        (ControllerKey::DpPaperModel, laws.published),
    ]
    .into_iter()
    .filter_map(|(k, v)| v.ok().map(|v| (k, v)))
    .collect();
    Ok((
        results,
        ReproduceArtefacts {
            fitted,
            variants,
            data,
            runs: recorded,
            timings,
        },
    ))
}

/// The controllers whose runs are recorded for the figures: the planner, the best DP law, the
/// heuristic, and the DP law on the fitted model when it is not the best.
fn recorded_keys(best: ControllerKey) -> Vec<ControllerKey> {
    let mut keys = vec![ControllerKey::Planner, best, ControllerKey::Heuristic];
    if best != ControllerKey::Dp {
        keys.push(ControllerKey::Dp);
    }
    keys
}

/// The excursion sweep's result: the measured margin, if measured, and the entries.
type ExcursionSweep = (
    Option<crate::plan::margin::MeasuredMargin>,
    Vec<evaluate::ExcursionEntry>,
);

/// The hysteresis sweep and the excursion-rule sweep, on the training seeds.
fn baseline_sweeps(
    scenario: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<(Vec<SweepEntry>, ExcursionSweep), MissionError> {
    Ok((
        evaluate::sweep_stage(scenario, config, progress)?,
        evaluate::excursion_sweep_stage(scenario, config, progress)?,
    ))
}

/// The planner's wall-clock times: the open-loop plan's, and its decisions' in the Monte Carlo.
fn timings(open_loop_plan_s: Option<f64>, candidates: &[evaluate::Candidate]) -> Timings {
    Timings {
        open_loop_plan_s,
        planner_decisions: candidates
            .iter()
            .flatten()
            .find_map(|e| e.timing.as_ref())
            .and_then(|t| t.lock().ok().map(|t| *t)),
    }
}

/// The findings of `results`, from its numbers ([`findings::of`]).
fn findings_of(results: &ReproduceResults) -> Vec<findings::Finding> {
    findings::of(findings::Sources {
        controllers: &results.controllers,
        sweep: &results.sweep,
        dp: results.dp.as_ref(),
        delta: results.delta,
        open_loop: results.open_loop.as_ref(),
        excursion_margin: results.excursion_margin.as_ref(),
        law_only_through_floor: (results.dp_with_low_floor == Some(false)).then_some(LOW_FLOOR),
    })
}

/// Whether the model refitted from `data` with the power laws' floor at `p_floor` has a DP law
/// from the start.
pub fn has_law_with_floor(
    scenario: &Scenario,
    data: &[Transition],
    config: &ReproduceConfig,
    p_floor: f64,
) -> Result<bool, FitError> {
    let (low, _) = fit::fit_scenario_model_with_floor(scenario, data, config.w0_rule, p_floor)?;
    Ok(solve::solve_variant(&low, scenario, config).is_ok())
}

/// The Section V option's models and laws (see [`fit::fit_regimes`], [`solve::solve_regimes`]).
type Regimes = Result<(fit::RegimeModels, (Variant, Option<DpSummary>, Variant)), String>;

/// The two-model controller, right after the DP law on the pooled model.
fn insert_regime_entry(
    candidates: &mut Vec<evaluate::Candidate>,
    regimes: &Regimes,
    scenario: &Scenario,
    predictor: &crate::control::Predictor,
) {
    let laws = regimes
        .as_ref()
        .map(|(_, (n, _, v))| (n.clone(), v.clone()))
        .map_err(Clone::clone);
    let entry = evaluate::regime_entry(&laws, scenario, predictor);
    insert_after(candidates, ControllerKey::Dp, entry);
    insert_bank_entry(candidates, regimes, scenario, predictor);
}

/// Inserts `entry` right after the entry of `key` (at the end without one).
fn insert_after(
    candidates: &mut Vec<evaluate::Candidate>,
    key: ControllerKey,
    entry: evaluate::Candidate,
) {
    let at = candidates
        .iter()
        .position(|c| matches!(c, Ok(e) if e.key == key))
        .map_or(candidates.len(), |i| i + 1);
    candidates.insert(at, entry);
}

/// The bank of the revisit and new-ground models, right after the two-model controller: the
/// revisit law (a value wherever the pooled one has, as a rule) first.
fn insert_bank_entry(
    candidates: &mut Vec<evaluate::Candidate>,
    regimes: &Regimes,
    scenario: &Scenario,
    predictor: &crate::control::Predictor,
) {
    let members = regimes
        .as_ref()
        .map_err(Clone::clone)
        .map(|(m, (n, _, v))| {
            vec![
                (
                    "revisit",
                    m.revisit.clone(),
                    v.law.clone(),
                    predictor.clone(),
                ),
                (
                    "new ground",
                    m.new_ground.clone(),
                    n.law.clone(),
                    predictor.clone(),
                ),
            ]
        });
    let entry = evaluate::bank_entry(members, scenario);
    insert_after(candidates, ControllerKey::DpTwoModels, entry);
}

/// Why the receding-horizon planner's closed loop is not worth running, if it is not: where
/// the search found no plan from the start, the planner would begin every run with its
/// fallback and give up after `max_fallback_streak` decisions, each a whole failed search.
///
/// Where turning back is necessary the plan stage plans with the sampled search
/// ([`crate::plan::sampled`]) and the planner runs in its turn-back regime (see
/// [`crate::plan::Planner`]): it is skipped only if the sampled search found no plan either.
pub fn planner_skip_reason(plan: &OpenLoopPlan) -> Option<String> {
    if plan.outcome == crate::plan::PlanOutcome::SAMPLED {
        return plan.time_s.is_none().then(|| {
            "turning back is necessary (the slowest forward action driven all the way is predicted to pass δ − margin), and the sampled search found no excursion rule that reaches within δ on every sampled future, so the planner has no rule to plan on".to_owned()
        });
    }
    plan.time_s.is_none().then(|| {
        format!(
            "the search found no plan from the start ({}, {} expansions, proved lower bound {:.0} s), so every closed-loop run would start with the fallback",
            plan.outcome, plan.expanded, plan.lower_bound_s
        )
    })
}

/// The planner's entry left out, with [`planner_skip_reason`], given the plan stage's result
/// (and its wall time); `None` where it should run.
pub fn planner_skipped(
    open_loop: &Result<(OpenLoopPlan, f64), String>,
) -> Option<evaluate::Skipped> {
    let (plan, _) = open_loop.as_ref().ok()?;
    planner_skip_reason(plan).map(|reason| evaluate::Skipped {
        key: ControllerKey::Planner,
        reason,
    })
}

/// [`planner_skipped`] applied to the planner's entry among `candidates`.
fn skip_planner_without_plan(
    candidates: &mut [evaluate::Candidate],
    open_loop: &Result<(OpenLoopPlan, f64), String>,
) {
    let Some(skipped) = planner_skipped(open_loop) else {
        return;
    };
    for c in candidates.iter_mut() {
        if matches!(c, Ok(e) if e.key == skipped.key) {
            *c = Err(skipped.clone());
        }
    }
}

/// The Section V option's fits and DP summaries, and its finding, into the results.
fn record_regimes(results: &mut ReproduceResults, regimes: Regimes) {
    match regimes {
        Ok((m, (_, new_ground, revisit))) => {
            results.two_models = Some(solve::RegimeSummary {
                fits: m.table,
                new_ground_dp: new_ground,
                revisit_dp: revisit.summary,
            });
        }
        Err(e) => results.two_models_not_run = Some(e),
    }
}

/// Each controller's mean time minus the open-loop plan's time.
fn gaps_to_plan(controllers: &mut [ControllerResult], plan: &OpenLoopPlan) {
    for c in controllers {
        c.gap_to_plan_s = plan
            .time_s
            .filter(|_| c.stats.reached > 0)
            .map(|t| c.stats.time_mean_s - t);
    }
}

/// One recorded mission (every scan kept, base seed) for each of `keys` that ran.
fn record_runs(
    scenario: &Scenario,
    candidates: &[evaluate::Candidate],
    keys: &[ControllerKey],
    seed: u64,
    progress: &dyn Progress,
) -> Result<Vec<(ControllerKey, MissionLog)>, MissionError> {
    let opts = RunOptions {
        seed,
        record_scans: true,
        ..RunOptions::default()
    };
    let entries: Vec<_> = keys
        .iter()
        .filter_map(|k| candidates.iter().flatten().find(|e| e.key == *k))
        .collect();
    progress.stage("figures", entries.len() as u64);
    entries
        .into_iter()
        .map(|e| {
            let log = run_mission(scenario, (e.make)().as_mut(), &opts)?;
            progress.tick();
            Ok((e.key, log))
        })
        .collect()
}

/// The results from the stages' outputs.
#[allow(clippy::too_many_arguments)] // one argument per stage output
fn assemble(
    scenario: &Scenario,
    config: &ReproduceConfig,
    data: &[Transition],
    collection_runs: usize,
    fitted: &FittedModel,
    laws: &SolvedLaws,
    evaluation: evaluate::Evaluation,
    sweep: Vec<SweepEntry>,
    best: ControllerKey,
) -> ReproduceResults {
    let delta = scenario.task.delta;
    let mean = |k| {
        evaluation
            .controllers
            .iter()
            .find(|c| c.key == k)
            .map(|c| c.stats.time_mean_s)
    };
    let ratio = mean(best)
        .zip(mean(ControllerKey::Heuristic))
        .map(|(d, h)| d / h);
    ReproduceResults {
        scenario: scenario.name.clone(),
        config: config.clone(),
        delta,
        d0_m: scenario.longest_leg_m(),
        transitions: data.len(),
        collection_runs,
        fit: fitted.table.clone(),
        dp: laws.fitted.as_ref().ok().map(|v| v.summary.clone()),
        dp_infeasible: laws.fitted.as_ref().err().cloned(),
        dp_with_low_floor: None,
        progress_ratio: crate::model::reach::progress_ratio(&fitted.model, delta),
        paper_progress_ratio: laws
            .published
            .is_ok()
            .then(|| crate::model::reach::progress_ratio(&crate::model::paper_model(), delta))
            .flatten(),
        dp_paper_model: laws.published.as_ref().ok().map(|v| v.summary.clone()),
        dp_paper_model_infeasible: laws.published.as_ref().err().cloned(),
        paper_solver: laws.paper_solver.as_ref().ok().cloned(),
        paper_solver_not_run: laws.paper_solver.as_ref().err().cloned(),
        two_models: None,
        two_models_not_run: None,
        open_loop: None,
        open_loop_infeasible: None,
        controllers: evaluation.controllers,
        skipped: evaluation.skipped,
        sweep,
        excursion_sweep: Vec::new(),
        excursion_margin: None,
        sweep_training_seed: config.sweep_training_seed(),
        best_dp: best,
        ratio_dp_to_heuristic: ratio,
        paper_ratio_dp_to_heuristic: PAPER_DP_TIME_S / PAPER_HEURISTIC_TIME_S,
        findings: Vec::new(),
    }
}
