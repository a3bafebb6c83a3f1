//! Validation of a model and of its error maps, naming the action and the field.

use super::action_set::Model;
use super::error::ModelError;
use super::p_map::PMap;
use crate::action::Motion;

impl PMap {
    fn validate(&self, action: &str) -> Result<(), ModelError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| ModelError::BadValue {
            action: action.to_owned(),
            field,
            value,
            reason,
        };
        match self {
            PMap::Identity => Ok(()),
            PMap::PowerLaw {
                alpha,
                beta,
                p_floor,
                ..
            } => {
                if !alpha.is_finite() {
                    return Err(bad("alpha", *alpha, "must be finite"));
                }
                if !beta.is_finite() {
                    return Err(bad("beta", *beta, "must be finite"));
                }
                if !(p_floor.is_finite() && *p_floor >= 0.0) {
                    return Err(bad("p_floor", *p_floor, "must be finite and >= 0"));
                }
                // The smooth part is evaluated at p >= p_floor only: at p = 0 a power of
                // exponent <= 0 is not defined.
                if *beta <= 0.0 && *p_floor <= 0.0 {
                    return Err(bad(
                        "beta",
                        *beta,
                        "must be > 0 where p_floor is 0 (p^beta at p = 0)",
                    ));
                }
                Ok(())
            }
            PMap::Tabulated { points } => {
                if points.len() < 2 {
                    return Err(ModelError::BadTable {
                        action: action.to_owned(),
                        reason: format!("needs at least 2 points, got {}", points.len()),
                    });
                }
                for (k, q) in points.iter().enumerate() {
                    if !(q[0].is_finite() && q[1].is_finite()) {
                        return Err(ModelError::BadTable {
                            action: action.to_owned(),
                            reason: format!("point {k} = {q:?} is not finite"),
                        });
                    }
                    if k > 0 && q[0] <= points[k - 1][0] {
                        return Err(ModelError::BadTable {
                            action: action.to_owned(),
                            reason: format!("p must increase strictly; point {k} has p = {}", q[0]),
                        });
                    }
                }
                if points[0][0] != 0.0 {
                    return Err(ModelError::BadTable {
                        action: action.to_owned(),
                        reason: format!("first point must have p = 0, got {}", points[0][0]),
                    });
                }
                Ok(())
            }
        }
    }
}

impl Model {
    /// Checks every field; see the module docs for the rules.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.actions.is_empty() {
            return Err(ModelError::EmptyActionSet);
        }
        if self.actions.len() > 250 {
            return Err(ModelError::TooManyActions(self.actions.len()));
        }
        let mut names = std::collections::BTreeSet::new();
        for (index, am) in self.actions.iter().enumerate() {
            let name = am.action.name.as_str();
            if name.is_empty() {
                return Err(ModelError::EmptyName { index });
            }
            if !names.insert(name) {
                return Err(ModelError::DuplicateName(name.to_owned()));
            }
            let bad = |field: &'static str, value: f64, reason: &'static str| {
                Err(ModelError::BadValue {
                    action: name.to_owned(),
                    field,
                    value,
                    reason,
                })
            };
            let dur = am.action.duration_s;
            if !(dur.is_finite() && dur > 0.0) {
                return bad("duration_s", dur, "must be finite and > 0");
            }
            match am.action.motion {
                Motion::Forward { speed_m_per_s } | Motion::Backward { speed_m_per_s } => {
                    if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
                        return bad("speed_m_per_s", speed_m_per_s, "must be finite and > 0");
                    }
                    if speed_m_per_s > crate::action::MAX_SPEED_M_PER_S {
                        return bad(
                            "speed_m_per_s",
                            speed_m_per_s,
                            "must be at most 10 m/s (a speed in m/s)",
                        );
                    }
                }
                Motion::Rotate { rate_rad_per_s } => {
                    if !(rate_rad_per_s.is_finite() && rate_rad_per_s != 0.0) {
                        return bad(
                            "rate_rad_per_s",
                            rate_rad_per_s,
                            "must be finite and non-zero",
                        );
                    }
                }
            }
            if !(am.w0.is_finite() && am.w0 >= 0.0) {
                return bad("w0", am.w0, "must be finite and >= 0");
            }
            if !(am.w1.is_finite() && am.w1 >= 0.0) {
                return bad("w1", am.w1, "must be finite and >= 0");
            }
            if !(am.margin.is_finite() && am.margin >= 0.0) {
                return bad("margin", am.margin, "must be finite and >= 0");
            }
            am.p_map.validate(name)?;
        }
        Ok(())
    }
}
