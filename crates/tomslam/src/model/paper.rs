//! The paper's published model, Section IV-A.

use super::action_model::ActionModel;
use super::action_set::{Model, ProblemDefaults};
use super::p_map::{FloorRule, PAPER_P_FLOOR, PMap};
use crate::action::paper_actions;

/// The paper's published model, Section IV-A: nine actions (eq. 19), the fitted power laws
/// with the floor 0.0005, `w_i0 = 0`, and `δ = 0.015`, `d0 = 26 m`, `p0 = 0` (eq. 24).
/// Backward coefficients are negated for the magnitude convention (module docs).
pub fn paper_model() -> Model {
    // (α, β) as printed in Section IV-A, in the order of eq. (19).
    let coeffs = [
        (0.0061, 0.47),
        (0.0098, 0.49),
        (0.013, 0.47),
        (0.0205, 0.47),
        (0.0092, 0.56),
        (0.0175, 0.6),
        (0.0187, 0.56),
        (0.03025, 0.58),
    ];
    let actions = paper_actions()
        .into_iter()
        .enumerate()
        .map(|(i, action)| {
            let p_map = if i < 8 {
                let (a, b) = coeffs[i];
                let alpha = if i < 4 { a } else { -a };
                PMap::PowerLaw {
                    alpha,
                    beta: b,
                    p_floor: PAPER_P_FLOOR,
                    floor: FloorRule::Paper,
                }
            } else {
                PMap::Identity
            };
            ActionModel {
                action,
                p_map,
                w0: 0.0,
                w1: 0.0,
                margin: 0.0,
            }
        })
        .collect();
    Model {
        description: "Huang, Wang & Dissanayake, Section IV-A: UTS corridor, 21 beacons".into(),
        problem: Some(ProblemDefaults {
            delta: 0.015,
            d0_m: 26.0,
            p0: 0.0,
        }),
        actions,
    }
}
