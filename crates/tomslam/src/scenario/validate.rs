//! Validation of a parsed scenario, one function per TOML table, into the checked
//! [`Scenario`]: every number finite and in range, with errors naming the field, the value and
//! what would be valid. The ranges of the numeric fields are those of
//! [`super::fields::FIELDS`], the table the guide's field reference is generated from.

use super::config::{
    ActionConfig, ActionKind, AssociationConfig, Backend, FilterConfig, ScenarioConfig,
};
use super::fields::{check_number as check, count_bounds};
use super::{Robot, Scenario, ScenarioError, Steering, Task};
use crate::action::{Action, Motion};
use crate::geometry::{Polyline, Segment};
use crate::world::{Association, MotionNoise, PathError, SensorParams, World, plan_path};
use nalgebra::Point2;

fn invalid(
    field: impl Into<String>,
    value: impl ToString,
    reason: impl Into<String>,
) -> ScenarioError {
    let mut value = value.to_string();
    // `f64`'s `Display` writes 1e300 with 301 digits: say it in scientific notation instead.
    if value.len() > 24
        && let Ok(x) = value.parse::<f64>()
    {
        value = format!("{x:e}");
    }
    ScenarioError::Invalid {
        field: field.into(),
        value,
        reason: reason.into(),
    }
}

/// Checks that `x` is finite and strictly positive.
pub(super) fn positive(field: &str, x: f64) -> Result<f64, ScenarioError> {
    if !x.is_finite() {
        return Err(invalid(field, x, "must be a finite number"));
    }
    if x <= 0.0 {
        return Err(invalid(field, x, "must be greater than zero"));
    }
    Ok(x)
}

/// Checks that `x` is finite and not negative.
pub(super) fn non_negative(field: &str, x: f64) -> Result<f64, ScenarioError> {
    if !x.is_finite() {
        return Err(invalid(field, x, "must be a finite number"));
    }
    if x < 0.0 {
        return Err(invalid(field, x, "must not be negative"));
    }
    Ok(x)
}

fn finite_point(field: &str, p: [f64; 2]) -> Result<Point2<f64>, ScenarioError> {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return Err(invalid(
            field,
            format!("{p:?}"),
            "coordinates must be finite numbers",
        ));
    }
    Ok(Point2::new(p[0], p[1]))
}

/// Checks that `x ≤ max`, for values that are finite but absurd (a speed of 1e300 m/s).
pub(super) fn at_most(field: &str, x: f64, max: f64, what: &str) -> Result<f64, ScenarioError> {
    if x > max {
        let reason = if what.is_empty() {
            format!("must be at most {max}")
        } else {
            format!("must be at most {max} ({what})")
        };
        return Err(invalid(field, x, reason));
    }
    Ok(x)
}

/// Checks that a list has at most `max` entries.
fn count(field: &str, n: usize, max: usize, what: &str) -> Result<(), ScenarioError> {
    if n > max {
        return Err(invalid(
            field,
            format!("{n} entries"),
            format!("give at most {max} {what}"),
        ));
    }
    Ok(())
}

/// Whether `x` is a whole multiple of `unit` (up to rounding).
fn whole_multiple(x: f64, unit: f64) -> bool {
    let r = x / unit;
    r >= 1.0 - 1e-9 && (r - r.round()).abs() <= 1e-6 * r.max(1.0)
}

/// Limits across tables: each action a whole number of integration steps no longer than the
/// mission, the sensor firing within the mission, and the mission a bounded amount of work.
fn limits(s: &Scenario) -> Result<(), ScenarioError> {
    let dt = s.robot.dt_s;
    let limit = s.task.time_limit_s;
    for (i, a) in s.actions.iter().enumerate() {
        let field = match a.motion {
            Motion::Rotate { .. } => format!("actions[{i}].rate_deg_per_s"),
            _ => format!("actions[{i}].duration_s"),
        };
        if !whole_multiple(a.duration_s, dt) {
            return Err(invalid(
                field,
                a.duration_s,
                format!(
                    "the action lasts {} s, which must be a whole multiple of robot.dt_s = {dt} (a rotation lasts 180 / rate s)",
                    a.duration_s
                ),
            ));
        }
        if a.duration_s > limit {
            return Err(invalid(
                field,
                a.duration_s,
                format!("the action lasts longer than mission.time_limit_s = {limit} s"),
            ));
        }
    }
    if s.sensor.period_s > limit {
        return Err(invalid(
            "sensor.period_s",
            s.sensor.period_s,
            format!("the sensor would never scan within mission.time_limit_s = {limit} s"),
        ));
    }
    let steps = limit / dt;
    if steps > super::MAX_INTEGRATION_STEPS as f64 {
        return Err(invalid(
            "mission.time_limit_s",
            limit,
            format!(
                "with robot.dt_s = {dt} a mission takes up to {steps:.3e} integration steps, more than the limit of {:.0e} (tomslam::scenario::MAX_INTEGRATION_STEPS); lower the time limit or raise dt_s",
                super::MAX_INTEGRATION_STEPS as f64
            ),
        ));
    }
    // The collection protocol: a run per forward × backward pair and seed, each logging
    // `steps_per_run` transitions, all kept in memory.
    let count = |f: fn(&Motion) -> bool| s.actions.iter().filter(|a| f(&a.motion)).count();
    let runs = count(|m| matches!(m, Motion::Forward { .. }))
        * count(|m| matches!(m, Motion::Backward { .. }))
        * s.collect.seeds_per_pair;
    let transitions = runs.saturating_mul(s.collect.steps_per_run);
    if transitions > super::MAX_COLLECT_TRANSITIONS {
        return Err(invalid(
            "collect.steps_per_run",
            s.collect.steps_per_run,
            format!(
                "{runs} collection runs (forward × backward actions × collect.seeds_per_pair) of {} steps log {transitions} transitions, more than the limit of {} (tomslam::scenario::MAX_COLLECT_TRANSITIONS); lower seeds_per_pair or steps_per_run",
                s.collect.steps_per_run,
                super::MAX_COLLECT_TRANSITIONS
            ),
        ));
    }
    Ok(())
}

impl ScenarioConfig {
    /// Validates every field into a checked [`Scenario`].
    pub fn validate(&self) -> Result<Scenario, ScenarioError> {
        if self.name.trim().is_empty() {
            return Err(invalid("name", "\"\"", "give the scenario a name"));
        }
        let (dt_s, noise) = robot_noise(self)?;
        let (sensor, association) = sensor(self, dt_s)?;
        let task = task(self)?;
        collect(self)?;
        if !(self.fit.w0_quantile.is_finite() && (0.0..=1.0).contains(&self.fit.w0_quantile)) {
            return Err(invalid(
                "fit.w0_quantile",
                self.fit.w0_quantile.to_string(),
                "must be a quantile between 0 and 1",
            ));
        }
        let world = world(self)?;
        let path = path(self, &world)?;
        let mut task = task;
        task.waypoints_s_m = waypoints(self, &path)?;
        let scenario = Scenario {
            name: self.name.clone(),
            path,
            world,
            robot: Robot {
                dt_s,
                noise,
                steering: steering(self)?,
            },
            sensor,
            association,
            actions: actions(self)?,
            task,
            collect: self.collect.clone(),
            filter: filter(self)?,
            fit: self.fit,
        };
        limits(&scenario)?;
        Ok(scenario)
    }
}

/// `[filter]`: the enum serde has checked, a fusion travel that is finite, not negative and
/// below a kilometre, and a fusion turn below a full turn, only beside a travel threshold.
fn filter(c: &ScenarioConfig) -> Result<FilterConfig, ScenarioError> {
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

/// `[world]`: finite wall ends and beacons, at least one beacon.
fn world(c: &ScenarioConfig) -> Result<World, ScenarioError> {
    count(
        "world.walls",
        c.world.walls.len(),
        super::MAX_WALLS,
        "walls",
    )?;
    count(
        "world.beacons",
        c.world.beacons.len(),
        super::MAX_BEACONS,
        "beacons (tomslam::scenario::MAX_BEACONS: the filter's update grows with the square of the map)",
    )?;
    let mut walls = Vec::with_capacity(c.world.walls.len());
    for (i, w) in c.world.walls.iter().enumerate() {
        let f = format!("world.walls[{i}]");
        let a = finite_point(&f, [w[0], w[1]])?;
        let b = finite_point(&f, [w[2], w[3]])?;
        walls.push(Segment::new(a, b));
    }
    let mut beacons = Vec::with_capacity(c.world.beacons.len());
    for (i, b) in c.world.beacons.iter().enumerate() {
        beacons.push(finite_point(&format!("world.beacons[{i}]"), *b)?);
    }
    if beacons.is_empty() {
        return Err(invalid(
            "world.beacons",
            "[]",
            "SLAM needs at least one beacon",
        ));
    }
    let grid = match &c.world.map {
        None => None,
        Some(path) => Some(std::sync::Arc::new(super::embedded::load_map(path)?)),
    };
    Ok(World {
        walls,
        beacons,
        grid,
    })
}

/// `[path]`: at least two finite points and a positive length, or a start and a goal
/// planned on the map; with a map, neither end in a blocked cell.
fn path(c: &ScenarioConfig, world: &World) -> Result<Polyline, ScenarioError> {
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
        super::MAX_PATH_LENGTH_M,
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
        super::MAX_PATH_POINTS,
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

/// `[robot]`: the integration period and the process noise.
fn robot_noise(c: &ScenarioConfig) -> Result<(f64, MotionNoise), ScenarioError> {
    let r = &c.robot;
    let dt_s = check("robot.dt_s", r.dt_s)?;
    let noise = MotionNoise {
        v_floor_m_per_s: check("robot.sigma_v_floor_m_per_s", r.sigma_v_floor_m_per_s)?,
        v_per_speed: check("robot.sigma_v_per_speed", r.sigma_v_per_speed)?,
        w_floor_rad_per_s: check("robot.sigma_w_floor_deg_per_s", r.sigma_w_floor_deg_per_s)?
            .to_radians(),
        w_per_speed_rad_per_m: check(
            "robot.sigma_w_per_speed_deg_per_m",
            r.sigma_w_per_speed_deg_per_m,
        )?
        .to_radians(),
        w_per_rate: check("robot.sigma_w_per_rate", r.sigma_w_per_rate)?,
        // Variances: the squares of the standard-deviation limits above, per m/s.
        v_var_per_speed_m_per_s: check(
            "robot.sigma_v_var_per_speed_m_per_s",
            r.sigma_v_var_per_speed_m_per_s,
        )?,
        w_var_per_speed_rad2_per_s_m: check(
            "robot.sigma_w_var_per_speed_deg2_per_s_m",
            r.sigma_w_var_per_speed_deg2_per_s_m,
        )?
        .to_radians()
        .to_radians(),
    };
    Ok((dt_s, noise))
}

/// `[robot]`: the path-following gains.
fn steering(c: &ScenarioConfig) -> Result<Steering, ScenarioError> {
    let r = &c.robot;
    Ok(Steering {
        gain_per_s: check("robot.steering_gain_per_s", r.steering_gain_per_s)?,
        lookahead_m: check("robot.steering_lookahead_m", r.steering_lookahead_m)?,
        max_rate_rad_per_s: check("robot.max_steering_deg_per_s", r.max_steering_deg_per_s)?
            .to_radians(),
    })
}

/// `[sensor]`: range, field of view, a period that is a whole multiple of `robot.dt_s`, noise
/// and association.
fn sensor(c: &ScenarioConfig, dt_s: f64) -> Result<(SensorParams, Association), ScenarioError> {
    let s = &c.sensor;
    let max_range_m = check("sensor.max_range_m", s.max_range_m)?;
    let fov_deg = check("sensor.fov_deg", s.fov_deg)?;
    let period_s = check("sensor.period_s", s.period_s)?;
    let ratio = period_s / dt_s;
    if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 {
        return Err(invalid(
            "sensor.period_s",
            period_s,
            format!("must be a whole multiple of robot.dt_s = {dt_s}"),
        ));
    }
    let sigma_range_m = check("sensor.sigma_range_m", s.sigma_range_m)?;
    let sigma_bearing_rad = check("sensor.sigma_bearing_deg", s.sigma_bearing_deg)?.to_radians();
    // Checked whatever the association: a scenario switched to nearest neighbour later (a
    // sweep axis) must not meet a bad gate then.
    let gate_chi2 = check("sensor.gate_chi2", s.gate_chi2)?;
    let association = match s.association {
        AssociationConfig::KnownIdentity => Association::KnownIdentity,
        AssociationConfig::NearestNeighbour => Association::NearestNeighbour { gate_chi2 },
    };
    let sensor = SensorParams {
        max_range_m,
        fov_rad: fov_deg.to_radians(),
        period_s,
        sigma_range_m,
        sigma_bearing_rad,
    };
    Ok((sensor, association))
}

/// `[[actions]]`: each valid, names unique, at least one forward action.
fn actions(c: &ScenarioConfig) -> Result<Vec<Action>, ScenarioError> {
    if c.actions.is_empty() {
        return Err(invalid(
            "actions",
            "[]",
            "the action set U must not be empty",
        ));
    }
    count(
        "actions",
        c.actions.len(),
        super::MAX_ACTIONS,
        "actions (tomslam::scenario::MAX_ACTIONS)",
    )?;
    let mut actions = Vec::with_capacity(c.actions.len());
    for (i, a) in c.actions.iter().enumerate() {
        let action = action(a, i)?;
        if actions.iter().any(|b: &Action| b.name == action.name) {
            return Err(invalid(
                format!("actions[{i}].name"),
                format!("{:?}", action.name),
                "action names must be unique",
            ));
        }
        actions.push(action);
    }
    if !actions
        .iter()
        .any(|a| matches!(a.motion, Motion::Forward { .. }))
    {
        return Err(invalid(
            "actions",
            format!("{} actions", actions.len()),
            "needs at least one forward action, or the destination can never be reached",
        ));
    }
    Ok(actions)
}

/// `[mission]`: positive `δ` and time limit.
fn task(c: &ScenarioConfig) -> Result<Task, ScenarioError> {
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
fn waypoints(c: &ScenarioConfig, path: &Polyline) -> Result<Vec<f64>, ScenarioError> {
    let list = &c.mission.waypoints;
    count(
        "mission.waypoints",
        list.len(),
        super::MAX_WAYPOINTS,
        "waypoints",
    )?;
    let tol = super::WAYPOINT_TOLERANCE_M;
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

/// `[collect]`: counts and factors in range.
fn collect(config: &ScenarioConfig) -> Result<(), ScenarioError> {
    let c = &config.collect;
    for (field, n) in [
        ("collect.seeds_per_pair", c.seeds_per_pair),
        ("collect.steps_per_run", c.steps_per_run),
    ] {
        let (min, max) = count_bounds(field)?;
        if n < min || n > max {
            return Err(invalid(
                field,
                n,
                format!("must be between {min} and {max}"),
            ));
        }
    }
    for (i, f) in c.boost_fractions.iter().enumerate() {
        if !(f.is_finite() && (0.0..1.0).contains(f)) {
            return Err(invalid(
                format!("collect.boost_fractions[{i}]"),
                f,
                "must be in [0, 1)",
            ));
        }
    }
    let upper = check("collect.upper_factor", c.upper_factor)?;
    let lower = check("collect.lower_factor", c.lower_factor)?;
    if lower >= upper {
        return Err(invalid(
            "collect.lower_factor",
            lower,
            format!("must be below collect.upper_factor = {upper}"),
        ));
    }
    Ok(())
}

fn action(a: &ActionConfig, i: usize) -> Result<Action, ScenarioError> {
    let field = |f: &str| format!("actions[{i}].{f}");
    if a.name.trim().is_empty() {
        return Err(invalid(field("name"), "\"\"", "every action needs a name"));
    }
    match a.kind {
        ActionKind::Forward | ActionKind::Backward => {
            if a.rate_deg_per_s.is_some() {
                return Err(invalid(
                    field("rate_deg_per_s"),
                    a.rate_deg_per_s.unwrap_or_default(),
                    "only rotations have a turn rate; use speed_m_per_s and duration_s",
                ));
            }
            let speed = a.speed_m_per_s.ok_or_else(|| {
                invalid(
                    field("speed_m_per_s"),
                    "missing",
                    "forward/backward actions need a speed",
                )
            })?;
            let duration = a.duration_s.ok_or_else(|| {
                invalid(
                    field("duration_s"),
                    "missing",
                    "forward/backward actions need a duration",
                )
            })?;
            let speed = check(&field("speed_m_per_s"), speed)?;
            let duration = check(&field("duration_s"), duration)?;
            Ok(if a.kind == ActionKind::Forward {
                Action::forward(&a.name, speed, duration)
            } else {
                Action::backward(&a.name, speed, duration)
            })
        }
        ActionKind::Rotate => {
            if a.speed_m_per_s.is_some() || a.duration_s.is_some() {
                return Err(invalid(
                    field("kind"),
                    "\"rotate\"",
                    "a rotation takes only rate_deg_per_s (its duration is 180 / rate)",
                ));
            }
            let rate = a.rate_deg_per_s.ok_or_else(|| {
                invalid(
                    field("rate_deg_per_s"),
                    "missing",
                    "a rotation needs a turn rate",
                )
            })?;
            let rate = check(&field("rate_deg_per_s"), rate)?;
            Ok(Action::rotate(&a.name, rate.to_radians()))
        }
    }
}
