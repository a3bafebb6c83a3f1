//! A bag's commands cut into the scenario's actions, with `p` and `d` at each action's start
//! and end: the transitions of `tomslam collect`.
//!
//! With velocity commands, consecutive `Twist` messages of the same command form a run: a
//! drive (`linear.x` within the speed tolerance of the run's first message; `angular.z` is
//! the path-following correction and ignored), a turn on the spot (`linear.x` about 0,
//! `angular.z` about a rotation's rate, either sign) or a stop. A run lasts from its first
//! message to the first message of the next run (the last run ends at its last message). A
//! drive run matches the action of the heading's kind (forward facing the destination,
//! backward facing the start) whose speed is within the tolerance, and splits into as many
//! whole actions as fit its duration (up to the stamp tolerance); a rotation run likewise,
//! and each rotation flips the heading, which starts facing the destination. What matches
//! no action is skipped, and said so in [`BagTransitions::skipped`].
//!
//! With action labels, each `std_msgs/String` message starts the action it names, which lasts
//! its duration.
//!
//! `p` is the scenario's metric on the pose covariance of the pose message nearest in stamp
//! to the action's start and end (within the stamp tolerance; an action without one is
//! skipped). `d` is the distance to the destination: commanded (the scenario's `d0` less the
//! matched actions' travel, eq. 11), the estimated position projected onto the scenario's path,
//! or `d0` less the arc length of the recorded positions driven (signed by the heading).

use super::messages::{StampedPose, pose_cov_of};
use super::read::{BagLog, Commands};
use super::{BagError, read::CommandSource};
use crate::action::{Action, Heading, Motion};
use crate::collect::Transition;
use crate::metric::ErrorMetric;
use crate::scenario::{DistanceSource, Scenario};
use nalgebra::Matrix3;
use serde::Serialize;

/// Where `d_k` comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BagDistance {
    /// `d0` less the commanded travel of the matched actions (eq. 11).
    Commanded,
    /// The estimated position projected onto the scenario's path.
    Path,
    /// `d0` less the arc length of the recorded positions, counted forward facing the
    /// destination and backward facing the start.
    ArcLength,
}

impl std::str::FromStr for BagDistance {
    type Err = BagError;
    fn from_str(s: &str) -> Result<Self, BagError> {
        match s {
            "commanded" => Ok(Self::Commanded),
            "path" => Ok(Self::Path),
            "arc-length" => Ok(Self::ArcLength),
            _ => Err(BagError::Option(format!(
                "distance {s:?}: expected commanded, path or arc-length"
            ))),
        }
    }
}

/// How to read a bag and cut it into actions.
#[derive(Clone, Debug, PartialEq)]
pub struct BagOptions {
    /// The SLAM pose topic (default `/pose`).
    pub pose_topic: String,
    /// Its type, if it must be one (`geometry_msgs/msg/PoseWithCovarianceStamped` or
    /// `nav_msgs/msg/Odometry`); by default either.
    pub pose_type: Option<String>,
    /// The commands (default `Twist` on `/cmd_vel`).
    pub commands: CommandSource,
    /// Relative tolerance on a speed or turn rate (default 0.05).
    pub speed_tolerance: f64,
    /// Largest distance in time between an action's start or end and the pose used there,
    /// and the slack on a run's duration (s; default 0.05).
    pub stamp_tolerance_s: f64,
    /// Where `d` comes from; by default the scenario's `mission.distance` (commanded, or the
    /// estimate on the path).
    pub distance: Option<BagDistance>,
    /// The `run` column of the transitions.
    pub run: usize,
}

impl Default for BagOptions {
    fn default() -> Self {
        Self {
            pose_topic: "/pose".to_owned(),
            pose_type: None,
            commands: CommandSource::Twist("/cmd_vel".to_owned()),
            speed_tolerance: 0.05,
            stamp_tolerance_s: 0.05,
            distance: None,
            run: 0,
        }
    }
}

/// A stretch of the log that gave no transition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Skipped {
    /// Start (s of log time).
    pub start_s: f64,
    /// Length (s).
    pub duration_s: f64,
    /// Why.
    pub reason: String,
}

/// The transitions of a bag and what was skipped.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BagTransitions {
    /// The transitions, in time order.
    pub transitions: Vec<Transition>,
    /// The stretches that matched no action or had no pose.
    pub skipped: Vec<Skipped>,
}

/// One action found in the commands: scenario index, start (ns), heading at the start.
#[derive(Clone, Copy, Debug)]
struct Found {
    action: usize,
    start_ns: i64,
    heading: Heading,
}

fn s(ns: i64) -> f64 {
    ns as f64 * 1e-9
}

fn ns(seconds: f64) -> i64 {
    (seconds * 1e9).round() as i64
}

/// How a velocity command reads.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Class {
    Stop,
    Drive(f64),
    Turn(f64),
}

fn classify(actions: &[Action], v: f64, omega: f64) -> Class {
    let slowest = actions
        .iter()
        .filter_map(|a| match a.motion {
            Motion::Forward { speed_m_per_s } | Motion::Backward { speed_m_per_s } => {
                Some(speed_m_per_s)
            }
            Motion::Rotate { .. } => None,
        })
        .fold(f64::INFINITY, f64::min);
    let slowest_turn = actions
        .iter()
        .filter_map(|a| match a.motion {
            Motion::Rotate { rate_rad_per_s } => Some(rate_rad_per_s.abs()),
            _ => None,
        })
        .fold(f64::INFINITY, f64::min);
    if v.abs() >= 0.1 * slowest {
        Class::Drive(v)
    } else if omega.abs() >= 0.1 * slowest_turn {
        Class::Turn(omega.abs())
    } else {
        Class::Stop
    }
}

fn same(a: Class, b: Class, tol: f64) -> bool {
    match (a, b) {
        (Class::Stop, Class::Stop) => true,
        (Class::Drive(x), Class::Drive(y)) | (Class::Turn(x), Class::Turn(y)) => {
            (x - y).abs() <= tol * x.abs()
        }
        _ => false,
    }
}

/// The action a run of commands matches, facing `heading`.
fn match_action(actions: &[Action], class: Class, heading: Heading, tol: f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, a) in actions.iter().enumerate() {
        let err = match (a.motion, class) {
            (Motion::Forward { speed_m_per_s }, Class::Drive(v))
                if heading == Heading::TowardGoal =>
            {
                (speed_m_per_s - v).abs() / speed_m_per_s
            }
            (Motion::Backward { speed_m_per_s }, Class::Drive(v))
                if heading == Heading::TowardStart =>
            {
                (speed_m_per_s - v).abs() / speed_m_per_s
            }
            (Motion::Rotate { rate_rad_per_s }, Class::Turn(w)) => {
                (rate_rad_per_s.abs() - w).abs() / rate_rad_per_s.abs()
            }
            _ => f64::INFINITY,
        };
        if err <= tol && best.is_none_or(|(_, e)| err < e) {
            best = Some((i, err));
        }
    }
    best.map(|(i, _)| i)
}

fn describe(class: Class, heading: Heading) -> String {
    match class {
        Class::Stop => "a stop".to_owned(),
        Class::Drive(v) => format!("driving at {v:.4} m/s facing {heading}"),
        Class::Turn(w) => format!("turning at {w:.4} rad/s"),
    }
}

/// The actions of velocity commands `(ns, v, ω)`; at most `limit` of them per run (each
/// action needs a pose message of its own, so a run never has more than the pose topic's).
fn from_twists(
    scenario: &Scenario,
    twists: &[(i64, f64, f64)],
    options: &BagOptions,
    limit: usize,
    skipped: &mut Vec<Skipped>,
) -> Vec<Found> {
    let actions = &scenario.actions;
    let tol = options.speed_tolerance;
    // Runs: (first message index, class).
    let mut runs: Vec<(usize, Class)> = Vec::new();
    for (i, &(_, v, w)) in twists.iter().enumerate() {
        let c = classify(actions, v, w);
        if runs.last().is_none_or(|&(_, last)| !same(last, c, tol)) {
            runs.push((i, c));
        }
    }
    let mut found = Vec::new();
    let mut heading = Heading::TowardGoal;
    for (k, &(first, class)) in runs.iter().enumerate() {
        let start = twists.get(first).map_or(0, |t| t.0);
        let end = match runs.get(k + 1) {
            Some(&(next, _)) => twists.get(next).map_or(start, |t| t.0),
            None => twists.last().map_or(start, |t| t.0),
        };
        let length_s = s(end.saturating_sub(start));
        if class == Class::Stop {
            continue;
        }
        let Some(index) = match_action(actions, class, heading, tol) else {
            skipped.push(Skipped {
                start_s: s(start),
                duration_s: length_s,
                reason: format!("{}: no action of the scenario", describe(class, heading)),
            });
            continue;
        };
        let Some(action) = actions.get(index) else {
            continue;
        };
        let whole = ((length_s + options.stamp_tolerance_s) / action.duration_s).floor();
        let n = (whole as usize).min(limit);
        for i in 0..n {
            found.push(Found {
                action: index,
                start_ns: start.saturating_add(ns(i as f64 * action.duration_s)),
                heading,
            });
            heading = action.heading_after(heading);
        }
        let rest = length_s - n as f64 * action.duration_s;
        if rest > options.stamp_tolerance_s {
            skipped.push(Skipped {
                start_s: s(start) + n as f64 * action.duration_s,
                duration_s: rest,
                reason: format!(
                    "{}: {rest:.3} s, less than {} of {:.3} s",
                    describe(class, heading),
                    action.name,
                    action.duration_s
                ),
            });
        }
    }
    found
}

/// The actions of labels `(ns, name)`.
fn from_labels(
    scenario: &Scenario,
    topic: &str,
    labels: &[(i64, String)],
) -> Result<Vec<Found>, BagError> {
    let mut heading = Heading::TowardGoal;
    let mut found = Vec::with_capacity(labels.len());
    for (record, (t, name)) in labels.iter().enumerate() {
        let Some(index) = scenario.action_index(name) else {
            return Err(BagError::UnknownAction {
                topic: topic.to_owned(),
                record,
                name: name.clone(),
                known: scenario
                    .actions
                    .iter()
                    .map(|a| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        };
        found.push(Found {
            action: index,
            start_ns: *t,
            heading,
        });
        if let Some(a) = scenario.actions.get(index) {
            heading = a.heading_after(heading);
        }
    }
    Ok(found)
}

/// The pose nearest in stamp to `t` within `tol` ns.
fn nearest(poses: &[StampedPose], t: i64, tol: i64) -> Option<&StampedPose> {
    let i = poses.partition_point(|p| p.stamp_ns < t);
    let after = poses.get(i);
    let before = i.checked_sub(1).and_then(|j| poses.get(j));
    let best = match (before, after) {
        (Some(b), Some(a)) if a.stamp_ns.abs_diff(t) <= b.stamp_ns.abs_diff(t) => Some(a),
        (Some(b), _) => Some(b),
        (None, a) => a,
    }?;
    (best.stamp_ns.abs_diff(t) <= tol.unsigned_abs()).then_some(best)
}

fn p_of(metric: ErrorMetric, pose: &StampedPose) -> f64 {
    let [xx, xy, xp, yy, yp, pp] = pose_cov_of(&pose.covariance);
    metric.eval_pose(&Matrix3::new(xx, xy, xp, xy, yy, yp, xp, yp, pp))
}

/// Arc length of the recorded positions from the first pose to each pose (m).
fn arc_lengths(poses: &[StampedPose]) -> Vec<f64> {
    let mut total = 0.0;
    let mut out = Vec::with_capacity(poses.len());
    let mut last: Option<&StampedPose> = None;
    for p in poses {
        if let Some(l) = last {
            total += (p.pose.position() - l.pose.position()).norm();
        }
        out.push(total);
        last = Some(p);
    }
    out
}

/// The transitions of a bag read by [`super::read_bag`], cut into `scenario`'s actions.
///
/// # Errors
/// [`BagError::Metric`] if the scenario's metric needs the landmarks' covariance;
/// [`BagError::UnknownAction`] for a label that names no action.
pub fn transitions_of_log(
    scenario: &Scenario,
    log: &BagLog,
    options: &BagOptions,
) -> Result<BagTransitions, BagError> {
    let metric = scenario.task.metric;
    if metric == ErrorMetric::MaxDiagFullCov {
        return Err(BagError::Metric(metric));
    }
    let mut skipped = Vec::new();
    let found = match &log.commands {
        Commands::Twist(t) => from_twists(scenario, t, options, log.poses.len(), &mut skipped),
        Commands::Labels(l) => from_labels(scenario, &log.command_topic, l)?,
    };
    let distance = options.distance.unwrap_or(match scenario.task.distance {
        DistanceSource::Commanded => BagDistance::Commanded,
        DistanceSource::Estimated => BagDistance::Path,
    });
    let arcs = arc_lengths(&log.poses);
    let arc_at = |p: &StampedPose| {
        let i = log.poses.partition_point(|q| q.stamp_ns < p.stamp_ns);
        arcs.get(i).copied().unwrap_or(0.0)
    };
    let tol = ns(options.stamp_tolerance_s);
    let d0 = scenario.d0_m();
    let (mut commanded, mut progress) = (d0, 0.0);
    let mut d_min = f64::INFINITY;
    let mut transitions = Vec::with_capacity(found.len());
    for f in found {
        let Some(action) = scenario.actions.get(f.action) else {
            continue;
        };
        let end_ns = f.start_ns.saturating_add(ns(action.duration_s));
        let (Some(a), Some(b)) = (
            nearest(&log.poses, f.start_ns, tol),
            nearest(&log.poses, end_ns, tol),
        ) else {
            skipped.push(Skipped {
                start_s: s(f.start_ns),
                duration_s: action.duration_s,
                reason: format!(
                    "{}: no message on {} within {} s of its start or end",
                    action.name, log.pose_topic, options.stamp_tolerance_s
                ),
            });
            continue;
        };
        let d_k = match distance {
            BagDistance::Commanded => commanded,
            BagDistance::Path => d0 - scenario.path.project(a.pose.position()),
            BagDistance::ArcLength => d0 - progress,
        };
        d_min = d_min.min(d_k);
        transitions.push(Transition {
            action: action.name.clone(),
            p_k: p_of(scenario.task.metric, a),
            p_k1: p_of(scenario.task.metric, b),
            d_k,
            heading: f.heading,
            run: options.run,
            seed: 0,
            step: transitions.len(),
            d_min_m: Some(d_min),
        });
        commanded += action.delta_d_m();
        if !action.is_rotation() {
            progress += f.heading.sign() * (arc_at(b) - arc_at(a));
        }
    }
    Ok(BagTransitions {
        transitions,
        skipped,
    })
}

/// Reads the MCAP bytes of a ROS 2 bag ([`super::read_bag`]) and cuts it into the actions of
/// `scenario` ([`transitions_of_log`]).
///
/// # Errors
/// Those of both, and [`BagError::Option`] for a tolerance that is not positive and finite.
pub fn transitions_from_bag(
    bytes: &[u8],
    scenario: &Scenario,
    options: &BagOptions,
) -> Result<BagTransitions, BagError> {
    for (name, v) in [
        ("speed tolerance", options.speed_tolerance),
        ("stamp tolerance", options.stamp_tolerance_s),
    ] {
        if !(v.is_finite() && v > 0.0 && v < 1e6) {
            return Err(BagError::Option(format!(
                "the {name} must be positive and finite, not {v}"
            )));
        }
    }
    let log = super::read_bag(
        bytes,
        &options.pose_topic,
        options.pose_type.as_deref(),
        &options.commands,
    )?;
    transitions_of_log(scenario, &log, options)
}
