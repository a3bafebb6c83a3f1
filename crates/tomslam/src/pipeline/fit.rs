//! Stage 2 of the pipeline, fit (Section III-A): the per-action error-growth models fitted to
//! the collected transitions, beside the paper's published coefficients.

use crate::collect::Transition;
use crate::control::Predictor;
use crate::model::fit::{FitError, FitReport, FitRow, W0Rule, fit_model};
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
    /// The paper's α for the action of the same name (magnitude form), if any.
    pub paper_alpha: Option<f64>,
    /// The paper's β.
    pub paper_beta: Option<f64>,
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

/// The fit stage: fits the drive actions' power laws and models each rotation as the identity
/// with `w_i0` the largest observed change (the paper's `f_9(p) = −p`, Section IV-A, keeps
/// `|p|`, and a power law through increments of both signs around zero is not identifiable).
pub fn fit_stage(
    scenario: &Scenario,
    data: &[Transition],
    w0_rule: W0Rule,
) -> Result<FittedModel, FitError> {
    let (model, report) = fit_scenario_model(scenario, data, w0_rule)?;
    let table = fitted_actions(&report, &model);
    Ok(FittedModel {
        model,
        report,
        table,
    })
}

/// The fitted model and its report (see [`fit_stage`]).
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
                paper_alpha: paper.map(|p| p.0),
                paper_beta: paper.map(|p| p.1),
            }
        })
        .collect()
}
