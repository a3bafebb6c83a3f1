//! Validation of `[path]`: a listed path, or one planned on the map from a start through the
//! mission's waypoints to a goal.

use super::checks::{at_most, count, finite_point, invalid};
use crate::geometry::Polyline;
use crate::scenario::ScenarioError;
use crate::scenario::config::ScenarioConfig;
use crate::scenario::fields::check_number as check;
use crate::world::{PathError, World, plan_path};
use nalgebra::Point2;

/// `[path]`: at least two finite points and a positive length, or a start and a goal
/// planned on the map; with a map, neither end in a blocked cell.
pub(super) fn path(c: &ScenarioConfig, world: &World) -> Result<Polyline, ScenarioError> {
    let p = &c.path;
    let radius = p
        .robot_radius_m
        .map(|r| check("path.robot_radius_m", r))
        .transpose()?;
    let path = if p.start.is_some() || p.goal.is_some() {
        planned(c, world, radius)?
    } else {
        if let Some(r) = radius {
            return Err(invalid(
                "path.robot_radius_m",
                r,
                "is used only to plan a path: give path.start and path.goal (and world.map)",
            ));
        }
        listed(c)?
    };
    at_most(
        "path.points",
        path.length(),
        crate::scenario::MAX_PATH_LENGTH_M,
        "the length of the path in metres",
    )?;
    if let Some(grid) = &world.grid {
        let points = path.points();
        let ends = [(0, points.first()), (points.len() - 1, points.last())];
        for (k, (i, point)) in ends.into_iter().enumerate() {
            let Some(point) = point.copied() else {
                continue;
            };
            if grid.is_blocked(point) {
                let field = if p.start.is_some() {
                    if k == 0 {
                        "path.start".to_owned()
                    } else {
                        "path.goal".to_owned()
                    }
                } else {
                    format!("path.points[{i}]")
                };
                return Err(invalid(
                    field,
                    format!("[{}, {}]", point.x, point.y),
                    format!(
                        "the robot would {} in an occupied or unknown cell of world.map, or outside it",
                        if k == 0 { "start" } else { "end" }
                    ),
                ));
            }
        }
    }
    Ok(path)
}

/// `[path] points`.
fn listed(c: &ScenarioConfig) -> Result<Polyline, ScenarioError> {
    count(
        "path.points",
        c.path.points.len(),
        crate::scenario::MAX_PATH_POINTS,
        "points",
    )?;
    if c.path.points.len() < 2 {
        return Err(invalid(
            "path.points",
            format!("{:?}", c.path.points),
            "a path needs at least two points, start and destination",
        ));
    }
    let mut points = Vec::with_capacity(c.path.points.len());
    for (i, p) in c.path.points.iter().enumerate() {
        points.push(finite_point(&format!("path.points[{i}]"), *p)?);
    }
    Polyline::new(points)
        .map_err(|e| invalid("path.points", format!("{:?}", c.path.points), e.to_string()))
}

/// `[path] start`, `goal` and `robot_radius_m`: the path planned on the map.
fn planned(
    c: &ScenarioConfig,
    world: &World,
    radius: Option<f64>,
) -> Result<Polyline, ScenarioError> {
    let p = &c.path;
    if !p.points.is_empty() {
        return Err(invalid(
            "path.points",
            format!("{} points", p.points.len()),
            "give either path.points or path.start and path.goal, not both",
        ));
    }
    let end = |field: &str, v: Option<[f64; 2]>| {
        let v = v.ok_or_else(|| {
            invalid(
                field,
                "missing",
                "a planned path needs both path.start and path.goal",
            )
        })?;
        finite_point(field, v)
    };
    let start = end("path.start", p.start)?;
    let goal = end("path.goal", p.goal)?;
    let radius = radius.ok_or_else(|| {
        invalid(
            "path.robot_radius_m",
            "missing",
            "a planned path needs the robot's radius (m), the clearance it keeps",
        )
    })?;
    let Some(grid) = &world.grid else {
        return Err(invalid(
            "path.start",
            format!("[{}, {}]", start.x, start.y),
            "a path is planned only on a map: give world.map (or give path.points)",
        ));
    };
    let shown = |q: Point2<f64>| format!("[{}, {}]", q.x, q.y);
    // With waypoints, one A* path per leg (start → waypoint 0 → … → goal), joined: each
    // waypoint is a vertex of the path, so the legs' stops lie on it.
    let mut stops = vec![("path.start".to_owned(), start)];
    for (i, w) in c.mission.waypoints.iter().enumerate() {
        let field = format!("mission.waypoints[{i}]");
        let w = finite_point(&field, *w)?;
        stops.push((field, w));
    }
    stops.push(("path.goal".to_owned(), goal));
    let mut points: Vec<Point2<f64>> = Vec::new();
    for pair in stops.windows(2) {
        let ((from_field, from), (to_field, to)) = (&pair[0], &pair[1]);
        let piece = plan_path(grid, *from, *to, radius).map_err(|e| match &e {
            PathError::Blocked { end: "start", .. } | PathError::NonFinite { end: "start", .. } => {
                invalid(from_field, shown(*from), e.to_string())
            }
            PathError::Radius(r) => invalid("path.robot_radius_m", r, e.to_string()),
            _ => invalid(to_field, shown(*to), e.to_string()),
        })?;
        let skip = usize::from(!points.is_empty());
        points.extend(piece.points().iter().skip(skip));
    }
    Polyline::new(points).map_err(|e| invalid("path.goal", shown(goal), e.to_string()))
}
