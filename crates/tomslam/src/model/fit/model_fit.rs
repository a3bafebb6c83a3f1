//! Fitting every action of a model: the options, the per-action report and the fit.

use super::{
    BoundShape, FitError, FitRow, MAX_P, PowerFit, W0Rule, Weighting, choose_w0, coverage,
    fit_power_law_weighted,
};
use crate::action::Motion;
use crate::model::{ActionModel, FloorRule, Model, PMap};
use serde::{Deserialize, Serialize};

/// The fit of one action of a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionFit {
    /// Action name.
    pub action: String,
    /// Rows given for the action.
    pub rows: usize,
    /// Rows below the floor, not fitted.
    pub rows_below_floor: usize,
    /// The power-law fit, or `None` when the map was kept (identity for zero increments,
    /// or the base model's map when there were no rows).
    pub fit: Option<PowerFit>,
    /// `w_i0` chosen from the residuals.
    pub w0: f64,
    /// `w_i1` chosen from the upward errors relative to `p_k`
    /// ([`BoundShape::ForwardProportional`]).
    #[serde(default)]
    pub w1: f64,
    /// The admissibility margin `m_i` ([`BoundShape::ForwardMargin`]).
    #[serde(default)]
    pub margin: f64,
    /// Share of the action's rows (all of them, below the floor too) inside its bound
    /// ([`coverage`]); `None` without rows.
    #[serde(default)]
    pub coverage: Option<f64>,
    /// The data `(p_k, p_{k+1})` used, for figures.
    pub data: Vec<[f64; 2]>,
}

/// Report of [`fit_model`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// Per action, in model order.
    pub actions: Vec<ActionFit>,
}

/// Fits every action of `base` that has rows, keeping its kinematics. Actions without rows keep
/// `base`'s map; rotations, and actions whose increments are all exactly zero, get
/// [`PMap::Identity`] — a rotation with `w_i0` from its observed changes `p_{k+1} − p_k` by
/// `w0_rule`, like the drive actions' residuals.
pub fn fit_model(
    base: &Model,
    rows: &[FitRow],
    p_floor: f64,
    w0_rule: W0Rule,
) -> Result<(Model, FitReport), FitError> {
    let options = FitOptions {
        p_floor,
        w0_rule,
        ..FitOptions::default()
    };
    fit_model_with(base, rows, &options)
}

/// The choices of [`fit_model_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// Rows with `p_k` below it are not fitted; the fitted power laws have it as their floor.
    pub p_floor: f64,
    /// How `w_i0` is taken from the residuals.
    pub w0_rule: W0Rule,
    /// How the regression weighs its rows.
    pub weighting: Weighting,
    /// The fitted power laws' rule at the floor.
    pub floor: FloorRule,
    /// The shape of each action's model-error bound.
    pub bound: BoundShape,
}

impl Default for FitOptions {
    /// The paper's: floor 0.0005 with its rule, ordinary least squares, `w_i0` the largest
    /// `|residual|`.
    fn default() -> Self {
        Self {
            p_floor: crate::model::PAPER_P_FLOOR,
            w0_rule: W0Rule::MaxAbs,
            weighting: Weighting::Uniform,
            floor: FloorRule::Paper,
            bound: BoundShape::Constant,
        }
    }
}

/// [`fit_model`] with every choice of [`FitOptions`].
pub fn fit_model_with(
    base: &Model,
    rows: &[FitRow],
    options: &FitOptions,
) -> Result<(Model, FitReport), FitError> {
    let FitOptions {
        p_floor,
        w0_rule,
        weighting,
        floor,
        ..
    } = *options;
    if let W0Rule::Quantile(q) = w0_rule
        && !(0.0..=1.0).contains(&q)
    {
        return Err(FitError::BadQuantile(q));
    }
    if rows.is_empty() {
        return Err(FitError::NoRows);
    }
    if !(p_floor.is_finite() && p_floor > 0.0) {
        return Err(FitError::BadFloor(p_floor));
    }
    let per = rows_per_action(base, rows)?;
    let mut model = base.clone();
    let mut report = FitReport {
        actions: Vec::new(),
    };
    for (i, data) in per.into_iter().enumerate() {
        let name = base.actions[i].action.name.clone();
        let used: Vec<[f64; 2]> = data.iter().copied().filter(|d| d[0] >= p_floor).collect();
        let rows_below_floor = data.len() - used.len();
        let x: Vec<f64> = used.iter().map(|d| d[0]).collect();
        let y: Vec<f64> = used.iter().map(|d| d[1] - d[0]).collect();
        let forward = matches!(base.actions[i].action.motion, Motion::Forward { .. });
        let bound_of = |errors: &[(f64, f64)]| bound_from_errors(errors, options, forward);
        let (fit, (w0, w1, margin), map) = if data.is_empty() {
            let b = &base.actions[i];
            (None, (b.w0, b.w1, b.margin), b.p_map.clone())
        } else if base.actions[i].action.is_rotation() {
            // A rotation keeps |p| (the paper's f_9(p) = −p, Section IV-A); a power law through
            // changes of both signs around zero is not identifiable. Its model errors are the
            // observed changes, every row's (no floor), bounded by the same rule.
            let changes: Vec<(f64, f64)> = data.iter().map(|d| (d[0], d[0] - d[1])).collect();
            (None, bound_of(&changes), PMap::Identity)
        } else if !y.is_empty() && y.iter().all(|v| *v == 0.0) && x.len() >= 3 {
            (None, (0.0, 0.0, 0.0), PMap::Identity)
        } else {
            let f = fit_power_law_weighted(&name, &x, &y, None, weighting)?;
            let errors: Vec<(f64, f64)> =
                x.iter().copied().zip(f.residuals.iter().copied()).collect();
            let map = PMap::PowerLaw {
                alpha: f.alpha,
                beta: f.beta,
                p_floor,
                floor,
            };
            (Some(f), bound_of(&errors), map)
        };
        let action = ActionModel {
            action: base.actions[i].action.clone(),
            p_map: map,
            w0,
            w1,
            margin,
        };
        report.actions.push(ActionFit {
            action: name,
            rows: data.len(),
            rows_below_floor,
            fit,
            w0,
            w1,
            margin,
            coverage: coverage(&action, &data),
            data,
        });
        model.actions[i] = action;
    }
    model.description = format!(
        "fitted from {} rows; base: {}",
        rows.len(),
        base.description
    );
    Ok((model, report))
}

/// The rows `(p_k, p_{k+1})` of each action of `base`, in model order; an unknown action or
/// a value that is not an error bound is an error naming the 1-based row.
fn rows_per_action(base: &Model, rows: &[FitRow]) -> Result<Vec<Vec<[f64; 2]>>, FitError> {
    let mut per: Vec<Vec<[f64; 2]>> = vec![Vec::new(); base.actions.len()];
    for (k, r) in rows.iter().enumerate() {
        let row = k + 1;
        let Some(i) = base.action_index(&r.action) else {
            return Err(FitError::UnknownAction {
                row,
                action: r.action.clone(),
            });
        };
        for (field, value) in [("p_k", r.p_k), ("p_next", r.p_next)] {
            if !(value.is_finite() && (0.0..=MAX_P).contains(&value)) {
                return Err(FitError::BadRow {
                    row,
                    action: r.action.clone(),
                    field,
                    value,
                });
            }
        }
        per[i].push([r.p_k, r.p_next]);
    }
    Ok(per)
}

/// The bound `(w_i0, w_i1, m_i)` from model errors `(p_k, r)`, `r = f(p_k) − p_{k+1}` (as the fit's
/// residuals), by the options' rule and shape.
fn bound_from_errors(
    errors: &[(f64, f64)],
    options: &FitOptions,
    forward: bool,
) -> (f64, f64, f64) {
    let upward = || {
        let up: Vec<f64> = errors
            .iter()
            .filter(|e| e.0 >= options.p_floor)
            .map(|e| (-e.1).max(0.0) / e.0)
            .collect();
        choose_w0(&up, options.w0_rule)
    };
    match options.bound {
        BoundShape::Constant => {
            let r: Vec<f64> = errors.iter().map(|e| e.1).collect();
            (choose_w0(&r, options.w0_rule), 0.0, 0.0)
        }
        BoundShape::ForwardProportional if forward => (0.0, upward(), 0.0),
        BoundShape::ForwardMargin if forward => (0.0, 0.0, upward()),
        BoundShape::ForwardProportional | BoundShape::ForwardMargin => (0.0, 0.0, 0.0),
    }
}
