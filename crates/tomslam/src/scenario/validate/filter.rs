//! Validation of `[filter]`: the fusion gate and the back end.

use super::checks::invalid;
use crate::scenario::ScenarioError;
use crate::scenario::config::{AssociationConfig, Backend, FilterConfig, ScenarioConfig};
use crate::scenario::fields::check_number as check;

/// `[filter]`: the enum serde has checked, a fusion travel that is finite, not negative and
/// below a kilometre, and a fusion turn below a full turn, only beside a travel threshold.
pub(super) fn filter(c: &ScenarioConfig) -> Result<FilterConfig, ScenarioError> {
    let f = c.filter;
    check("filter.fuse_min_travel_m", f.fuse_min_travel_m)?;
    check("filter.fuse_min_turn_deg", f.fuse_min_turn_deg)?;
    if f.fuse_min_turn_deg > 0.0 && f.fuse_min_travel_m == 0.0 {
        return Err(invalid(
            "filter.fuse_min_turn_deg",
            f.fuse_min_turn_deg,
            "needs filter.fuse_min_travel_m > 0: with no travel threshold every observation \
             is fused anyway",
        ));
    }
    if f.backend == Backend::Smoother && c.sensor.association != AssociationConfig::KnownIdentity {
        return Err(invalid(
            "filter.backend",
            "smoother",
            "the smoother associates observations by beacon label: it needs \
             sensor.association = \"known_identity\"",
        ));
    }
    Ok(f)
}
