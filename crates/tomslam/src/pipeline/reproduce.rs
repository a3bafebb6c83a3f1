//! [`reproduce`], stages 1–4 of the pipeline, and its helpers.

use super::evaluate::{self, ControllerKey, ControllerResult, SweepEntry};
use super::fit::{self, FittedModel};
use super::plan::{self, OpenLoopPlan};
use super::solve::{self, DpSummary, SolvedLaw, SolvedLaws};
use super::{LOW_FLOOR, PAPER_DP_TIME_S, PAPER_HEURISTIC_TIME_S, findings};
use super::{ReproduceArtefacts, ReproduceConfig, ReproduceError, ReproduceResults, Timings};
use crate::collect::{Transition, collect, run_count};
use crate::mission::{MissionError, MissionLog, RunOptions, run_mission};
use crate::model::fit::FitError;
use crate::progress::Progress;
use crate::scenario::Scenario;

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
    let solved = [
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
            laws: solved,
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
    Ok(solve::solve_law(&low, scenario, config).is_ok())
}

/// The Section V option's models and laws (see [`fit::fit_regimes`], [`solve::solve_regimes`]).
type Regimes = Result<(fit::RegimeModels, (SolvedLaw, Option<DpSummary>, SolvedLaw)), String>;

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
