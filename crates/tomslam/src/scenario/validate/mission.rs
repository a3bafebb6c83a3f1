//! Validation of `[mission]`: the bound, the time limit and the waypoints along the path.

use super::checks::{count, finite_point, invalid};
use crate::geometry::Polyline;
use crate::scenario::config::ScenarioConfig;
use crate::scenario::fields::check_number as check;
use crate::scenario::{ScenarioError, Task};

/// `[mission]`: positive `δ` and time limit.
pub(super) fn task(c: &ScenarioConfig) -> Result<Task, ScenarioError> {
    let m = &c.mission;
    Ok(Task {
        metric: m.metric,
        delta: check("mission.delta", m.delta)?,
        time_limit_s: check("mission.time_limit_s", m.time_limit_s)?,
        distance: m.distance,
        waypoints_s_m: Vec::new(),
    })
}

/// `[mission] waypoints`: each finite, within [`super::WAYPOINT_TOLERANCE_M`] of the path,
/// past the start, before the path's end and past the waypoint before it along the path;
/// their arc lengths along the path.
///
/// [`super::WAYPOINT_TOLERANCE_M`]: crate::scenario::WAYPOINT_TOLERANCE_M
pub(super) fn waypoints(c: &ScenarioConfig, path: &Polyline) -> Result<Vec<f64>, ScenarioError> {
    let list = &c.mission.waypoints;
    count(
        "mission.waypoints",
        list.len(),
        crate::scenario::MAX_WAYPOINTS,
        "waypoints",
    )?;
    let tol = crate::scenario::WAYPOINT_TOLERANCE_M;
    let end = path.length();
    let mut out: Vec<f64> = Vec::with_capacity(list.len());
    for (i, w) in list.iter().enumerate() {
        let field = format!("mission.waypoints[{i}]");
        let point = finite_point(&field, *w)?;
        let value = format!("[{}, {}]", w[0], w[1]);
        let (s, offset) = path.locate(point);
        let bad = |reason: String| invalid(field.as_str(), value.as_str(), reason);
        if offset.abs() > tol {
            return Err(bad(format!(
                "lies {:.3} m from the path; a waypoint must lie on the path (within {tol} m)",
                offset.abs()
            )));
        }
        if s <= tol {
            return Err(bad(format!(
                "lies at the path's start (arc length {s:.3} m); a waypoint must lie more than {tol} m along the path"
            )));
        }
        if s >= end - tol {
            return Err(bad(format!(
                "lies at the path's end (arc length {s:.3} m of {end:.3} m), which is always the last stop; list only the stops before it"
            )));
        }
        if let Some(&before) = out.last()
            && s <= before + tol
        {
            return Err(bad(format!(
                "lies at arc length {s:.3} m, not past mission.waypoints[{}] at {before:.3} m; list the waypoints in the order the path passes them, more than {tol} m apart",
                i - 1
            )));
        }
        out.push(s);
    }
    Ok(out)
}
