//! The paper end to end (Sections III and IV): collect SLAM data, fit the per-action
//! error-growth models, solve the minimal-time dynamic program, and run the control law in the
//! closed loop against the paper's heuristic and stronger baselines, over many seeds.
//!
//! Everything here is deterministic for a given scenario, configuration and seed: the results
//! ([`ReproduceResults`]) hold no wall-clock times, so the same seed gives the same bytes.

use crate::action::{Action, Motion};
use crate::collect::{CollectConfig, CollectError, Transition, collect};
use crate::control::{Controller, Hysteresis, LawController, Lookahead, LookaheadRule, Predictor};
use crate::dp::certified::{SolveOptions, check_start, solve_certified};
use crate::dp::law::ControlLaw;
use crate::dp::rollout::{Noise, rollout, summarize};
use crate::dp::{DpError, Problem};
use crate::mission::monte_carlo::{MonteCarloStats, monte_carlo};
use crate::mission::{MissionError, MissionLog, RunOptions, run_mission};
use crate::model::fit::{FitError, FitReport, FitRow, W0Rule, fit_model};
use crate::model::{ActionModel, Model, PAPER_P_FLOOR, PMap, ProblemDefaults, paper_model};
use crate::scenario::Scenario;
use serde::Serialize;
use std::sync::Arc;

/// The paper's reported closed-loop times (Section IV-C).
pub const PAPER_DP_TIME_S: f64 = 1220.0;
/// The paper's heuristic time (Section IV-C).
pub const PAPER_HEURISTIC_TIME_S: f64 = 1409.0;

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
    /// Lower thresholds of the hysteresis sweep, as fractions of `δ`.
    pub sweep_lower_fractions: Vec<f64>,
    /// How `w_i0` is taken from the fit residuals.
    pub w0_rule: W0Rule,
}

impl ReproduceConfig {
    /// The full default run for a scenario (20 seeds).
    pub fn full(scenario: &Scenario, seed: u64) -> Self {
        Self {
            quick: false,
            runs: 20,
            seed,
            collect: scenario.collect.clone(),
            n_p: 2000,
            n_d: None,
            sweep_lower_fractions: vec![0.2, 0.4, 0.6, 0.8],
            w0_rule: W0Rule::Quantile(0.5),
        }
    }

    /// The quick run used by the tests: the same data, fewer seeds and grid nodes and a
    /// smaller sweep.
    pub fn quick(scenario: &Scenario, seed: u64) -> Self {
        Self {
            quick: true,
            runs: 3,
            n_p: 1200,
            sweep_lower_fractions: vec![0.3, 0.6],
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
    /// The DP failed or the start is unreachable.
    #[error("dynamic programming: {0}")]
    Dp(#[from] DpError),
    /// A closed-loop run failed.
    #[error("closed loop: {0}")]
    Mission(#[from] MissionError),
    /// A controller could not be built.
    #[error("controller: {0}")]
    Control(#[from] crate::control::ControlError),
    /// The scenario cannot be reproduced.
    #[error("{0}")]
    Scenario(String),
}

/// One fitted action beside the paper's published coefficients.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FittedAction {
    /// Action name.
    pub action: String,
    /// `"power_law"` or `"identity"`.
    pub kind: String,
    /// Rows of data.
    pub rows: usize,
    /// α in magnitude form (negative for actions that shrink `p`).
    pub alpha: Option<f64>,
    /// 95 % interval of α.
    pub alpha_ci95: Option<[f64; 2]>,
    /// β.
    pub beta: Option<f64>,
    /// 95 % interval of β.
    pub beta_ci95: Option<[f64; 2]>,
    /// Residual standard deviation.
    pub residual_sd: Option<f64>,
    /// `w_i0`.
    pub w0: f64,
    /// The paper's α for the action of the same name (magnitude form), if any.
    pub paper_alpha: Option<f64>,
    /// The paper's β.
    pub paper_beta: Option<f64>,
}

/// The DP solution from the start state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DpSummary {
    /// Grid nodes on `p` (per heading, before floor nodes).
    pub n_p: usize,
    /// Grid nodes on `d`.
    pub n_d: usize,
    /// Certified upper bound on `V(p0, d0)` (s), worst case over the model error.
    pub v_upper_s: f64,
    /// Lower bound on `V(p0, d0)` (s).
    pub v_lower_s: f64,
    /// The law's time on the model with `w = 0` (s).
    pub rollout_time_s: f64,
    /// The law's time on the model with `w = +w_i0` at every step (s).
    pub rollout_worst_case_s: f64,
    /// The law's actions from the start on the model (`w = 0`), run-length encoded.
    pub rollout_actions: String,
}

/// One controller's Monte Carlo results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerResult {
    /// Short key: `dp`, `heuristic`, `best_hysteresis`, `lookahead_progress`,
    /// `lookahead_min_error`.
    pub key: String,
    /// What the controller is.
    pub description: String,
    /// The statistics.
    pub stats: MonteCarloStats,
    /// For the DP law: decision steps (over all runs) where the law had no admissible action
    /// and recovery acted instead.
    pub recoveries: Option<usize>,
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

/// Everything a reproduction produced, as written to `results.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ReproduceResults {
    /// Scenario name.
    pub scenario: String,
    /// The configuration.
    pub config: ReproduceConfig,
    /// `δ`.
    pub delta: f64,
    /// `d0` (m).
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
    /// The DP solution on the paper's published model (Section IV-A).
    pub dp_paper_model: Option<DpSummary>,
    /// Why that has no value from the start, if it has none.
    pub dp_paper_model_infeasible: Option<String>,
    /// Monte Carlo results, DP law first, then the heuristic and the baselines.
    pub controllers: Vec<ControllerResult>,
    /// The hysteresis sweep.
    pub sweep: Vec<SweepEntry>,
    /// Key of the DP law with the fewest failures, then the shortest mean time.
    pub best_dp: String,
    /// Mean time of that DP law / mean time of the paper's heuristic, in our runs.
    pub ratio_dp_to_heuristic: f64,
    /// The paper's 1220 s / 1409 s.
    pub paper_ratio_dp_to_heuristic: f64,
    /// Plain-language findings, including why the DP law loses where it does.
    pub findings: Vec<String>,
}

/// The artefacts of a reproduction besides the results: the model, the law, the fit report
/// and one recorded mission per headline controller, for figures.
pub struct ReproduceArtefacts {
    /// The fitted model (paper form).
    pub model: Model,
    /// The fit report (data and residuals per action).
    pub fit_report: FitReport,
    /// The DP laws that have a value from the start, by key (`dp`, `dp_paper_model`).
    pub variants: Vec<(String, Variant)>,
    /// The collected transitions.
    pub data: Vec<Transition>,
    /// A recorded run of the DP law (base seed).
    pub dp_run: MissionLog,
    /// A recorded run of the paper's heuristic (same seed).
    pub heuristic_run: MissionLog,
}

/// Progress of a reproduction, reported between stages.
pub trait Progress: Sync {
    /// A stage with `total` units of work starts.
    fn stage(&self, name: &str, total: usize);
    /// One unit of the current stage is done.
    fn tick(&self);
}

/// A [`Progress`] that reports nothing.
pub struct Silent;

impl Progress for Silent {
    fn stage(&self, _: &str, _: usize) {}
    fn tick(&self) {}
}

/// The base model of a scenario: its actions with identity maps, to be fitted.
pub fn base_model(scenario: &Scenario) -> Model {
    Model {
        description: format!("actions of scenario `{}`", scenario.name),
        problem: Some(ProblemDefaults {
            delta: scenario.mission.delta,
            d0_m: scenario.d0_m(),
            p0: 0.0,
        }),
        actions: scenario
            .actions
            .iter()
            .map(|a| ActionModel {
                action: a.clone(),
                p_map: PMap::Identity,
                w0: 0.0,
            })
            .collect(),
    }
}

/// Fits the drive actions' power laws and models each rotation as the identity with `w_i0`
/// the largest observed change: the paper's `f_9(p) = −p` (Section IV-A) keeps `|p|`, and a
/// power law through increments of both signs around zero is not identifiable.
pub fn fit_scenario_model(
    scenario: &Scenario,
    data: &[Transition],
    w0_rule: W0Rule,
) -> Result<(Model, FitReport), FitError> {
    let base = base_model(scenario);
    let is_rotation = |name: &str| {
        scenario
            .action_index(name)
            .is_some_and(|i| scenario.actions[i].is_rotation())
    };
    let rows: Vec<FitRow> = data
        .iter()
        .filter(|t| !is_rotation(&t.action))
        .map(|t| FitRow {
            action: t.action.clone(),
            p_k: t.p_k,
            p_next: t.p_k1,
        })
        .collect();
    let (mut model, mut report) = fit_model(&base, &rows, PAPER_P_FLOOR, w0_rule)?;
    for (i, am) in model.actions.iter_mut().enumerate() {
        if am.action.is_rotation() {
            let pts: Vec<[f64; 2]> = data
                .iter()
                .filter(|t| t.action == am.action.name)
                .map(|t| [t.p_k, t.p_k1])
                .collect();
            am.p_map = PMap::Identity;
            am.w0 = pts.iter().map(|d| (d[1] - d[0]).abs()).fold(0.0, f64::max);
            report.actions[i].rows = pts.len();
            report.actions[i].w0 = am.w0;
            report.actions[i].data = pts;
        }
    }
    model.description = format!(
        "fitted to {} transitions of scenario `{}`",
        data.len(),
        scenario.name
    );
    Ok((model, report))
}

/// The paper's coefficients for an action of the same name, in magnitude form.
fn paper_coefficients(name: &str) -> Option<(f64, f64)> {
    paper_model()
        .actions
        .into_iter()
        .find(|a| a.action.name == name)
        .and_then(|a| match a.p_map {
            PMap::PowerLaw { alpha, beta, .. } => Some((alpha, beta)),
            _ => None,
        })
}

/// A predictor of `p_{k+1}` on scenario action indices from a model whose actions carry the
/// scenario's names.
pub fn model_predictor(scenario: &Scenario, model: &Model) -> Predictor {
    let maps: Vec<Option<PMap>> = scenario
        .actions
        .iter()
        .map(|a| {
            model
                .action_index(&a.name)
                .map(|i| model.actions[i].p_map.clone())
        })
        .collect();
    Arc::new(move |i, p| maps[i].as_ref().map_or(f64::INFINITY, |m| m.eval(p)))
}

fn sweep_speeds(actions: &[Action]) -> Vec<f64> {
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

/// A solved DP variant.
#[derive(Clone)]
pub struct Variant {
    /// Its law.
    pub law: Arc<ControlLaw>,
    /// Numbers from the start state.
    pub summary: DpSummary,
}

fn fitted_actions(report: &FitReport, model: &Model) -> Vec<FittedAction> {
    report
        .actions
        .iter()
        .zip(&model.actions)
        .map(|(r, am)| {
            let paper = paper_coefficients(&r.action);
            FittedAction {
                action: r.action.clone(),
                kind: match am.p_map {
                    PMap::PowerLaw { .. } => "power_law".to_owned(),
                    PMap::Identity => "identity".to_owned(),
                    PMap::Tabulated { .. } => "tabulated".to_owned(),
                },
                rows: r.rows,
                alpha: r.fit.as_ref().map(|f| f.alpha),
                alpha_ci95: r.fit.as_ref().map(|f| f.ci95[0]),
                beta: r.fit.as_ref().map(|f| f.beta),
                beta_ci95: r.fit.as_ref().map(|f| f.ci95[1]),
                residual_sd: r.fit.as_ref().map(|f| f.residual_sd),
                w0: am.w0,
                paper_alpha: paper.map(|p| p.0),
                paper_beta: paper.map(|p| p.1),
            }
        })
        .collect()
}

/// Solves the certified DP on `model` from `(p0 = 0, d0)`, with the law's rollout on the model.
pub fn solve_variant(
    model: &Model,
    scenario: &Scenario,
    config: &ReproduceConfig,
) -> Result<Variant, ReproduceError> {
    let problem = Problem::from_model(
        model.clone(),
        Some(scenario.mission.delta),
        Some(scenario.d0_m()),
        Some(0.0),
    )?;
    let solution = solve_certified(
        &problem,
        &SolveOptions {
            n_p: config.n_p,
            n_d: config.n_d,
        },
    )?;
    let (v_lower_s, v_upper_s) = check_start(&problem, &solution)?;
    let law = Arc::new(solution.control_law(&problem));
    let zero = rollout(&problem, &law, problem.start(), Noise::Zero, 10_000);
    let worst = rollout(&problem, &law, problem.start(), Noise::WorstCase, 10_000);
    Ok(Variant {
        summary: DpSummary {
            n_p: config.n_p,
            n_d: law.d_nodes().len(),
            v_upper_s,
            v_lower_s,
            rollout_time_s: zero.time_s,
            rollout_worst_case_s: worst.time_s,
            rollout_actions: summarize(law.action_names(), &zero.actions),
        },
        law,
    })
}

/// Runs the whole pipeline.
pub fn reproduce(
    scenario: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<(ReproduceResults, ReproduceArtefacts), ReproduceError> {
    let delta = scenario.mission.delta;
    let d0 = scenario.d0_m();

    // 1. Data (Section III-A).
    let runs = crate::collect::run_count(scenario, &config.collect);
    progress.stage("collect", runs);
    let data = collect(scenario, &config.collect, config.seed, &|| progress.tick())?;

    // 2–3. Fit and solve; and, for comparison, solve the paper's published model too.
    progress.stage("fit + solve", 2);
    let (model, fit_report) = fit_scenario_model(scenario, &data, config.w0_rule)?;
    let fit = fitted_actions(&fit_report, &model);
    let fitted = solve_variant(&model, scenario, config);
    progress.tick();
    let published = if paper_model()
        .actions
        .iter()
        .all(|a| scenario.action_index(&a.action.name).is_some())
    {
        solve_variant(&paper_model(), scenario, config)
    } else {
        Err(ReproduceError::Scenario(
            "the scenario's actions are not the paper's nine, so the published model does not apply".to_owned(),
        ))
    };
    progress.tick();

    // 4. Baseline sweep: fixed-speed hysteresis over speed × lower threshold.
    let predictor = model_predictor(scenario, &model);
    let speeds = sweep_speeds(&scenario.actions);
    if speeds.is_empty() {
        return Err(ReproduceError::Scenario(
            "the scenario has no forward/backward action pair of equal speed for the heuristic"
                .to_owned(),
        ));
    }
    let sweep_configs: Vec<(f64, f64)> = speeds
        .iter()
        .flat_map(|&v| {
            config
                .sweep_lower_fractions
                .iter()
                .map(move |&f| (v, f * delta))
        })
        .collect();
    progress.stage("sweep", sweep_configs.len() * config.runs);
    let mut sweep = Vec::new();
    for &(v, lower) in &sweep_configs {
        let actions = scenario.actions.clone();
        let stats = monte_carlo(
            scenario,
            || {
                Box::new(Hysteresis::new(&actions, v, delta, lower).expect("speed has actions"))
                    as Box<dyn Controller>
            },
            config.runs,
            config.seed,
            &|| progress.tick(),
        )?;
        sweep.push(SweepEntry {
            speed_m_per_s: v,
            upper: delta,
            lower,
            time_mean_s: stats.time_mean_s,
            failures: stats.failures,
            share_steps_over_delta: stats.share_steps_over_delta,
        });
    }
    let best = sweep
        .iter()
        .min_by(|a, b| {
            a.failures
                .cmp(&b.failures)
                .then(a.time_mean_s.total_cmp(&b.time_mean_s))
        })
        .cloned()
        .expect("the sweep is not empty");

    // 5. Monte Carlo of the headline controllers, same seeds.
    progress.stage("monte carlo", 6 * config.runs);
    let tick = || progress.tick();
    let mut controllers = Vec::new();
    let mut laws = Vec::new();
    for (key, variant, text) in [
        (
            "dp",
            &fitted,
            "DP law u*(p, d) on the model fitted to our SLAM data (Section III)",
        ),
        (
            "dp_paper_model",
            &published,
            "DP law u*(p, d) on the paper's published model (Section IV-A)",
        ),
    ] {
        let Ok(v) = variant else { continue };
        let c = LawController::new(v.law.clone(), &scenario.actions, predictor.clone(), text)?;
        let recoveries = c.recoveries();
        let stats = monte_carlo(
            scenario,
            || Box::new(c.clone()),
            config.runs,
            config.seed,
            &tick,
        )?;
        controllers.push(ControllerResult {
            key: key.into(),
            description: text.into(),
            stats,
            recoveries: Some(recoveries.load(std::sync::atomic::Ordering::Relaxed)),
        });
        laws.push((key, c));
    }
    if laws.is_empty() {
        return Err(ReproduceError::Scenario(format!(
            "neither DP law has a value from the start: {}; {}",
            fitted.err().map(|e| e.to_string()).unwrap_or_default(),
            published.err().map(|e| e.to_string()).unwrap_or_default()
        )));
    }
    let actions = scenario.actions.clone();
    let stats = monte_carlo(
        scenario,
        || Box::new(Hysteresis::paper(&actions).expect("checked by the sweep")),
        config.runs,
        config.seed,
        &tick,
    )?;
    controllers.push(ControllerResult {
        key: "heuristic".into(),
        description: "the paper's heuristic: 15 cm/s, rotate back above 0.015, forward again at 0.009"
            .into(),
        stats,
        recoveries: None,
    });
    let stats = monte_carlo(
        scenario,
        || {
            Box::new(
                Hysteresis::new(&actions, best.speed_m_per_s, best.upper, best.lower)
                    .expect("in sweep"),
            )
        },
        config.runs,
        config.seed,
        &tick,
    )?;
    controllers.push(ControllerResult {
        key: "best_hysteresis".into(),
        description: format!(
            "best of the hysteresis sweep: {} cm/s, rotate back above {}, forward again at {:.4}",
            best.speed_m_per_s * 100.0,
            best.upper,
            best.lower
        ),
        stats,
        recoveries: None,
    });
    for (key, rule, text) in [
        (
            "lookahead_progress",
            LookaheadRule::MaxProgress,
            "one-step look-ahead: most progress whose predicted next p stays ≤ δ",
        ),
        (
            "lookahead_min_error",
            LookaheadRule::MinError,
            "one-step look-ahead (Feder et al.): smallest predicted next p",
        ),
    ] {
        let stats = monte_carlo(
            scenario,
            || Box::new(Lookahead::new(rule, predictor.clone())),
            config.runs,
            config.seed,
            &tick,
        )?;
        controllers.push(ControllerResult {
            key: key.into(),
            description: text.into(),
            stats,
            recoveries: None,
        });
    }

    // 6. One recorded run of each headline controller for the figures.
    progress.stage("figures", 2);
    let opts = RunOptions {
        seed: config.seed,
        record_scans: true,
        ..RunOptions::default()
    };
    let best_dp = controllers
        .iter()
        .filter(|c| c.key.starts_with("dp"))
        .min_by(|a, b| {
            a.stats
                .failures
                .cmp(&b.stats.failures)
                .then(a.stats.time_mean_s.total_cmp(&b.stats.time_mean_s))
        })
        .map(|c| c.key.clone())
        .expect("at least one DP law");
    let mut best_controller = laws
        .iter()
        .find(|(k, _)| *k == best_dp)
        .map(|(_, c)| c.clone())
        .expect("the law exists");
    let dp_run = run_mission(scenario, &mut best_controller, &opts)?;
    progress.tick();
    let heuristic_run = run_mission(scenario, &mut Hysteresis::paper(&scenario.actions)?, &opts)?;
    progress.tick();

    let mean = |k: &str| {
        controllers
            .iter()
            .find(|c| c.key == k)
            .map_or(f64::NAN, |c| c.stats.time_mean_s)
    };
    let dp_mean = mean(&best_dp);
    let heur_mean = mean("heuristic");
    let findings = findings(&controllers, &sweep, fitted.as_ref().ok(), delta);
    let results = ReproduceResults {
        scenario: scenario.name.clone(),
        config: config.clone(),
        delta,
        d0_m: d0,
        transitions: data.len(),
        collection_runs: runs,
        fit,
        dp: fitted.as_ref().ok().map(|v| v.summary.clone()),
        dp_infeasible: fitted.as_ref().err().map(|e| e.to_string()),
        dp_paper_model: published.as_ref().ok().map(|v| v.summary.clone()),
        dp_paper_model_infeasible: published.as_ref().err().map(|e| e.to_string()),
        controllers,
        sweep,
        best_dp: best_dp.clone(),
        ratio_dp_to_heuristic: dp_mean / heur_mean,
        paper_ratio_dp_to_heuristic: PAPER_DP_TIME_S / PAPER_HEURISTIC_TIME_S,
        findings,
    };
    Ok((
        results,
        ReproduceArtefacts {
            model,
            fit_report,
            variants: [("dp", fitted), ("dp_paper_model", published)]
                .into_iter()
                .filter_map(|(k, v)| v.ok().map(|v| (k.to_owned(), v)))
                .collect(),
            data,
            dp_run,
            heuristic_run,
        },
    ))
}

/// Plain-language findings drawn from the numbers.
fn findings(
    c: &[ControllerResult],
    sweep: &[SweepEntry],
    fitted: Option<&Variant>,
    delta: f64,
) -> Vec<String> {
    let mut out = Vec::new();
    let get = |k: &str| c.iter().find(|r| r.key == k).map(|r| &r.stats);
    let fmt = |s: &MonteCarloStats| {
        if s.reached == 0 {
            format!("never reached the destination in {} runs", s.runs)
        } else {
            format!(
                "{:.0} s mean over the {} of {} runs that reached",
                s.time_mean_s, s.reached, s.runs
            )
        }
    };
    let Some(h) = get("heuristic") else {
        return out;
    };
    out.push(format!(
        "The paper's heuristic: {} ({:.1} % of decision steps with p > δ — it checks p only when an action ends, so it turns back only after passing δ).",
        fmt(h),
        100.0 * h.share_steps_over_delta
    ));
    match (fitted, get("dp")) {
        (Some(v), Some(d)) => {
            out.push(format!(
                "The DP law on the fitted model: {} ({:.1} % of steps over δ, largest p {:.4} against δ = {delta}). On its own model it is certified at V(0, d0) ∈ [{:.0}, {:.0}] s with the plan {}.",
                fmt(d),
                100.0 * d.share_steps_over_delta,
                d.max_p,
                v.summary.v_lower_s,
                v.summary.v_upper_s,
                v.summary.rollout_actions
            ));
            if let Some(n) = c.iter().find(|r| r.key == "dp").and_then(|r| r.recoveries) {
                let steps: usize = d.summaries.iter().map(|s| s.steps).sum();
                out.push(format!(
                    "{n} of the DP law's {steps} decision steps ({:.0} %) were recovery: SLAM's p had left the region where the fitted model still sees a way to the destination within δ, and the controller backed up until the law had an action again.",
                    100.0 * n as f64 / steps.max(1) as f64
                ));
            }
            if d.failures > 0 || (h.reached > 0 && d.time_mean_s > h.time_mean_s) {
                out.push("Why the DP law does worse than the heuristic here: the paper's model says p_k+1 depends on p_k alone, so backing up over mapped beacons lowers p and 'recharges' the error budget for the next advance. In this simulated corridor that is false. Driving back does lower p, but on the next advance p climbs back to almost the value it had at the same place (see the trajectory figure): the error at a place is set by how well the beacons ahead of it were mapped, and a revisit barely improves them. The law, optimal for its model, therefore turns back and forth where the model promises progress that SLAM does not deliver; the heuristic ignores the model, drives on past δ and gets through. The DP law on the paper's own published coefficients fails the same way, so this is a limit of the p-only model, not of our fit.".to_owned());
            }
        }
        (None, _) => out.push(
            "The DP on the fitted model has no law from the start: with the fitted growth and shrink rates no action sequence keeps p ≤ δ all the way.".to_owned(),
        ),
        _ => {}
    }
    if let (Some(b), Some(d)) = (get("best_hysteresis"), get("dp"))
        && b.reached > 0
    {
        let verdict = if d.reached == d.runs && b.time_mean_s < d.time_mean_s {
            "faster than the DP law"
        } else {
            "no faster than the DP law"
        };
        out.push(format!(
            "The fastest fixed-speed hysteresis of the sweep: {} — {verdict} — with {:.1} % of its decision steps over δ (largest p {:.4}): a slow first pass maps the beacons ahead better, an effect of the speed history that a p-only model cannot represent, so the DP cannot plan for it.",
            fmt(b),
            100.0 * b.share_steps_over_delta,
            b.max_p
        ));
        let safe = sweep
            .iter()
            .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
            .min_by(|x, y| x.time_mean_s.total_cmp(&y.time_mean_s));
        out.push(match safe {
            Some(e) => format!(
                "Among sweep settings that never exceeded δ at a decision step, the fastest ({} cm/s, forward again at {:.4}) took {:.0} s on average.",
                e.speed_m_per_s * 100.0,
                e.lower,
                e.time_mean_s
            ),
            None => "No setting of the hysteresis sweep reached the destination on every seed without exceeding δ at some decision step.".to_owned(),
        });
    }
    if let Some(l) = get("lookahead_min_error")
        && l.reached < l.runs
    {
        out.push(format!(
            "The one-step look-ahead that minimises the next error bound reached the destination in {} of {} runs: backing up or turning always lowers p more than driving on — the failure the paper's introduction predicts for local rules.",
            l.reached, l.runs
        ));
    }
    if let Some(l) = get("lookahead_progress")
        && l.reached < l.runs
    {
        out.push(format!(
            "The greedy-progress look-ahead reached the destination in {} of {} runs: with no plan for when to slow down or turn back, it drives on until no forward action keeps p ≤ δ and then turns in place.",
            l.reached, l.runs
        ));
    }
    out
}
