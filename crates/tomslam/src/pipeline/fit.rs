//! Stage 2 of the pipeline, fit (Section III-A): the per-action error-growth models fitted to
//! the collected transitions, beside the paper's published coefficients.

use crate::action::Motion;
use crate::collect::Transition;
use crate::control::Predictor;
use crate::model::fit::{FitError, FitOptions, FitReport, FitRow, W0Rule, fit_model_with};
use crate::model::{ActionModel, Model, PAPER_P_FLOOR, PMap, ProblemDefaults, paper_model};
use crate::scenario::Scenario;
use serde::Serialize;
use std::sync::Arc;

/// The form of a fitted map `f_i`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MapKind {
    /// `p + α p^β` above the floor.
    PowerLaw,
    /// `f(p) = p` (rotations).
    Identity,
    /// Piecewise linear.
    Tabulated,
}

impl std::fmt::Display for MapKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            MapKind::PowerLaw => "power law",
            MapKind::Identity => "identity",
            MapKind::Tabulated => "tabulated",
        })
    }
}

/// One fitted action beside the paper's published coefficients.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FittedAction {
    /// Action name.
    pub action: String,
    /// The form of the map.
    pub kind: MapKind,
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
    /// `w_i1`, the bound's part proportional to `p` (0 for the paper's constant bound).
    pub w1: f64,
    /// `m_i`, the admissibility margin per unit `p` (0 without one).
    pub margin: f64,
    /// Share of the action's transitions inside its bound ([`crate::model::fit::coverage`]).
    pub coverage: Option<f64>,
    /// Percentile 95 % intervals of α and β from the bootstrap over collection runs.
    pub bootstrap: Option<BootstrapCi>,
    /// The paper's α for the action of the same name (magnitude form), if any.
    pub paper_alpha: Option<f64>,
    /// The paper's β.
    pub paper_beta: Option<f64>,
}

/// The percentile bootstrap over collection runs ([`bootstrap_runs`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct BootstrapConfig {
    /// Replicates `B` (0: none).
    pub replicates: usize,
    /// Seed of the resampling.
    pub seed: u64,
}

/// An action's bootstrap intervals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BootstrapCi {
    /// Percentile 95 % interval of α.
    pub alpha_ci95: [f64; 2],
    /// Percentile 95 % interval of β.
    pub beta_ci95: [f64; 2],
    /// Replicates whose refit gave the action a power law (of `B`).
    pub replicates: usize,
}

/// What the fit stage produces.
#[derive(Clone, Debug)]
pub struct FittedModel {
    /// The fitted model (paper form).
    pub model: Model,
    /// The fit report (data and residuals per action).
    pub report: FitReport,
    /// The per-action table beside the paper's coefficients.
    pub table: Vec<FittedAction>,
}

/// The base model of a scenario: its actions with identity maps, to be fitted.
pub fn base_model(scenario: &Scenario) -> Model {
    Model {
        description: format!("actions of scenario `{}`", scenario.name),
        problem: Some(ProblemDefaults {
            delta: scenario.task.delta,
            d0_m: scenario.longest_leg_m(),
            p0: 0.0,
        }),
        actions: scenario
            .actions
            .iter()
            .map(|a| ActionModel {
                action: a.clone(),
                p_map: PMap::Identity,
                w0: 0.0,
                w1: 0.0,
                margin: 0.0,
            })
            .collect(),
    }
}

/// The fit stage: fits the drive actions' power laws and models each rotation as the identity
/// (the paper's `f_9(p) = −p`, Section IV-A, keeps `|p|`, and a power law through increments
/// of both signs around zero is not identifiable), with `w_i0` taken from the observed changes
/// `|p_{k+1} − p_k|` of the rotations by the same rule as the drive actions' bounds.
pub fn fit_stage(
    scenario: &Scenario,
    data: &[Transition],
    w0_rule: W0Rule,
    bootstrap: BootstrapConfig,
) -> Result<FittedModel, FitError> {
    let (model, report) = fit_scenario_model(scenario, data, w0_rule)?;
    let mut table = fitted_actions(&report, &model);
    for (row, ci) in table
        .iter_mut()
        .zip(bootstrap_runs(scenario, data, w0_rule, bootstrap))
    {
        row.bootstrap = ci;
    }
    Ok(FittedModel {
        model,
        report,
        table,
    })
}

/// The scenario's `[fit]` choices with the given floor and bound rule.
pub fn fit_options(scenario: &Scenario, p_floor: f64, w0_rule: W0Rule) -> FitOptions {
    FitOptions {
        p_floor,
        w0_rule,
        weighting: scenario.fit.weighting,
        floor: scenario.fit.floor,
        bound: scenario.fit.bound,
    }
}

/// The fitted model and its report (see [`fit_stage`]).
pub fn fit_scenario_model(
    scenario: &Scenario,
    data: &[Transition],
    w0_rule: W0Rule,
) -> Result<(Model, FitReport), FitError> {
    fit_scenario_model_with_floor(scenario, data, w0_rule, PAPER_P_FLOOR)
}

/// [`fit_scenario_model`] with another floor than the paper's: rows with `p_k` below
/// `p_floor` are not fitted, and the fitted power laws map `p < p_floor` to `p_floor`.
pub fn fit_scenario_model_with_floor(
    scenario: &Scenario,
    data: &[Transition],
    w0_rule: W0Rule,
    p_floor: f64,
) -> Result<(Model, FitReport), FitError> {
    let base = base_model(scenario);
    let rows = fit_rows(data);
    let (mut model, report) =
        fit_model_with(&base, &rows, &fit_options(scenario, p_floor, w0_rule))?;
    model.description = format!(
        "fitted to {} transitions of scenario `{}`",
        data.len(),
        scenario.name
    );
    Ok((model, report))
}

/// The regression's rows of logged transitions.
fn fit_rows(data: &[Transition]) -> Vec<FitRow> {
    data.iter()
        .map(|t| FitRow {
            action: t.action.clone(),
            p_k: t.p_k,
            p_next: t.p_k1,
        })
        .collect()
}

/// The model the bank's matching reads ([`crate::bank`]): the same fit of `α` and `β` with
/// the scenario's floor and weighting, every bound the median of the action's `|residual|`
/// (a constant bound, [`BoundShape::Constant`](crate::model::fit::BoundShape::Constant)), the
/// scale at which the likelihood reads it, whatever bound rule the scenario's law uses.
pub fn fit_matching_model(scenario: &Scenario, data: &[Transition]) -> Result<Model, FitError> {
    let rows = fit_rows(data);
    let options = FitOptions {
        bound: crate::model::fit::BoundShape::Constant,
        ..fit_options(scenario, PAPER_P_FLOOR, W0Rule::Quantile(0.5))
    };
    let (mut model, _) = fit_model_with(&base_model(scenario), &rows, &options)?;
    model.description = format!(
        "fitted to {} transitions of scenario `{}`, every bound the median |residual| (for matching)",
        data.len(),
        scenario.name
    );
    Ok(model)
}

/// Percentile bootstrap over collection runs: `B` times, draw as many runs as were collected,
/// with replacement, keeping each drawn run whole (its transitions are serially correlated, so
/// resampling single transitions would understate the spread), refit the model, and take the
/// 2.5 % and 97.5 % percentiles of each action's α and β over the replicates that fitted it.
/// Replicate `b` draws from its own generator seeded by `(seed, b)`, and the replicates run
/// in parallel, so the result is the same for any number of threads. Per action in model
/// order; `None` for actions without a power law or with `B = 0`.
pub fn bootstrap_runs(
    scenario: &Scenario,
    data: &[Transition],
    w0_rule: W0Rule,
    config: BootstrapConfig,
) -> Vec<Option<BootstrapCi>> {
    use rand::{RngExt, SeedableRng};
    use rayon::prelude::*;
    let mut runs: std::collections::BTreeMap<usize, Vec<Transition>> = Default::default();
    for t in data {
        runs.entry(t.run).or_default().push(t.clone());
    }
    let runs: Vec<Vec<Transition>> = runs.into_values().collect();
    let n_actions = scenario.actions.len();
    if config.replicates == 0 || runs.is_empty() {
        return vec![None; n_actions];
    }
    let coefficients: Vec<Vec<Option<(f64, f64)>>> = (0..config.replicates)
        .into_par_iter()
        .map(|b| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
                config.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (b as u64 + 1),
            );
            let sample: Vec<Transition> = (0..runs.len())
                .flat_map(|_| runs[rng.random_range(0..runs.len())].iter().cloned())
                .collect();
            match fit_scenario_model(scenario, &sample, w0_rule) {
                Ok((_, report)) => report
                    .actions
                    .iter()
                    .map(|a| a.fit.as_ref().map(|f| (f.alpha, f.beta)))
                    .collect(),
                Err(_) => vec![None; n_actions],
            }
        })
        .collect();
    (0..n_actions)
        .map(|i| {
            let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) =
                coefficients.iter().filter_map(|c| c[i]).unzip();
            if alpha.len() < 2 {
                return None;
            }
            Some(BootstrapCi {
                alpha_ci95: percentile_interval(&mut alpha),
                beta_ci95: percentile_interval(&mut beta),
                replicates: alpha.len(),
            })
        })
        .collect()
}

/// The 2.5 % and 97.5 % percentiles (linear interpolation between order statistics).
fn percentile_interval(v: &mut [f64]) -> [f64; 2] {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| {
        let x = q * (v.len() - 1) as f64;
        let (k, t) = (x.floor() as usize, x - x.floor());
        let next = v[(k + 1).min(v.len() - 1)];
        v[k] + t * (next - v[k])
    };
    [at(0.025), at(0.975)]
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
/// scenario's names (`∞` for an action the model lacks).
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
                    PMap::PowerLaw { .. } => MapKind::PowerLaw,
                    PMap::Identity => MapKind::Identity,
                    PMap::Tabulated { .. } => MapKind::Tabulated,
                },
                rows: r.rows,
                alpha: r.fit.as_ref().map(|f| f.alpha),
                alpha_ci95: r.fit.as_ref().map(|f| f.ci95[0]),
                beta: r.fit.as_ref().map(|f| f.beta),
                beta_ci95: r.fit.as_ref().map(|f| f.ci95[1]),
                residual_sd: r.fit.as_ref().map(|f| f.residual_sd),
                w0: am.w0,
                w1: am.w1,
                margin: am.margin,
                coverage: r.coverage,
                bootstrap: None,
                paper_alpha: paper.map(|p| p.0),
                paper_beta: paper.map(|p| p.1),
            }
        })
        .collect()
}

/// Fewest transitions of a forward action in one regime for its own fit; below it the action
/// keeps the pooled map in that regime's model.
pub const MIN_REGIME_ROWS: usize = 10;

/// One forward action fitted separately on new ground and on revisits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegimeFit {
    /// Action name.
    pub action: String,
    /// Transitions onto new ground.
    pub new_ground_rows: usize,
    /// α, β fitted to them (`None`: too few rows, the pooled map is kept).
    pub new_ground: Option<[f64; 2]>,
    /// Transitions over ground already driven.
    pub revisit_rows: usize,
    /// α, β fitted to them.
    pub revisit: Option<[f64; 2]>,
}

/// The Section V option: a model fitted to the transitions onto new ground and one fitted to
/// revisits ([`crate::control::RegimeLawController`] explains how they are used).
#[derive(Clone, Debug)]
pub struct RegimeModels {
    /// Forward actions from new-ground transitions; backward actions and rotations pooled.
    pub new_ground: Model,
    /// Forward actions from revisit transitions; backward actions and rotations pooled.
    pub revisit: Model,
    /// Per forward action.
    pub table: Vec<RegimeFit>,
}

/// Splits the forward transitions by [`Transition::new_ground`] and fits each regime's forward
/// actions, starting from `pooled` (the model fitted to everything), so that backward actions,
/// rotations and forward actions with fewer than [`MIN_REGIME_ROWS`] transitions in a regime
/// keep their pooled maps. Backward actions and rotations never drive onto new ground, so both
/// models share them.
pub fn fit_regimes(
    scenario: &Scenario,
    data: &[Transition],
    pooled: &Model,
    w0_rule: W0Rule,
) -> Result<RegimeModels, String> {
    let is_forward = |name: &str| {
        scenario
            .action_index(name)
            .is_some_and(|i| matches!(scenario.actions[i].motion, Motion::Forward { .. }))
    };
    let mut split: [Vec<&Transition>; 2] = [Vec::new(), Vec::new()];
    for t in data.iter().filter(|t| is_forward(&t.action)) {
        let new = t.new_ground(&scenario.actions).ok_or_else(|| {
            format!(
                "transition at step {} of run {} has no furthest-point column (d_min_m)",
                t.step, t.run
            )
        })?;
        split[usize::from(!new)].push(t);
    }
    let fit_one = |rows: &[&Transition]| -> Result<(Model, FitReport), String> {
        let counts = |name: &str| rows.iter().filter(|t| t.action == name).count();
        let rows: Vec<FitRow> = rows
            .iter()
            .filter(|t| counts(&t.action) >= MIN_REGIME_ROWS)
            .map(|t| FitRow {
                action: t.action.clone(),
                p_k: t.p_k,
                p_next: t.p_k1,
            })
            .collect();
        if rows.is_empty() {
            return Ok((pooled.clone(), FitReport { actions: vec![] }));
        }
        fit_model_with(
            pooled,
            &rows,
            &fit_options(scenario, PAPER_P_FLOOR, w0_rule),
        )
        .map_err(|e| e.to_string())
    };
    let (new_ground, new_report) = fit_one(&split[0])?;
    let (revisit, revisit_report) = fit_one(&split[1])?;
    let coefficients = |r: &FitReport, name: &str| {
        r.actions
            .iter()
            .find(|a| a.action == name)
            .and_then(|a| a.fit.as_ref())
            .map(|f| [f.alpha, f.beta])
    };
    let table = scenario
        .actions
        .iter()
        .filter(|a| is_forward(&a.name))
        .map(|a| RegimeFit {
            action: a.name.clone(),
            new_ground_rows: split[0].iter().filter(|t| t.action == a.name).count(),
            new_ground: coefficients(&new_report, &a.name),
            revisit_rows: split[1].iter().filter(|t| t.action == a.name).count(),
            revisit: coefficients(&revisit_report, &a.name),
        })
        .collect();
    Ok(RegimeModels {
        new_ground,
        revisit,
        table,
    })
}
