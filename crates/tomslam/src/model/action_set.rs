//! The model itself (`Model`: the action set and its problem defaults) and queries on its actions.

use super::action_model::ActionModel;
use crate::action::Heading;
use serde::{Deserialize, Serialize};

/// Default problem parameters stored with a model (eq. 24 for the paper).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemDefaults {
    /// Error-bound limit `δ > 0` (units of `p`).
    pub delta: f64,
    /// Distance from the start to the destination `d0 > 0` (m).
    pub d0_m: f64,
    /// Initial error bound `0 ≤ p0 ≤ δ`.
    pub p0: f64,
}

/// An error-growth model: the action set `U` with `f_i`, `g_i`, `T`, `w_i0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// Free text: where the model came from.
    #[serde(default)]
    pub description: String,
    /// Default `δ`, `d0`, `p0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub problem: Option<ProblemDefaults>,
    /// The actions.
    pub actions: Vec<ActionModel>,
}

impl Model {
    /// The action names, in model order.
    pub fn action_names(&self) -> Vec<String> {
        self.actions.iter().map(|a| a.action.name.clone()).collect()
    }

    /// Index of the action named `name`.
    pub fn action_index(&self, name: &str) -> Option<usize> {
        self.actions.iter().position(|a| a.action.name == name)
    }

    /// Whether every `f_i` is nondecreasing on `[0, δ]`.
    pub fn is_monotone(&self, delta: f64) -> bool {
        self.actions
            .iter()
            .all(|a| a.p_map.is_nondecreasing_on(delta))
    }

    /// Whether any action has a model-error bound (`w_i0 > 0` or `w_i1 > 0`).
    pub fn has_noise(&self) -> bool {
        self.actions.iter().any(|a| a.w0 > 0.0 || a.w1 > 0.0)
    }

    /// Actions allowed (eqs. 22–23, heading part) with the given heading, by index.
    pub fn allowed(&self, heading: Heading) -> impl Iterator<Item = usize> + '_ {
        self.actions
            .iter()
            .enumerate()
            .filter(move |(_, a)| a.action.allowed(heading))
            .map(|(i, _)| i)
    }
}
