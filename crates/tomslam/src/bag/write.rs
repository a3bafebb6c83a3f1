//! A mission as a ROS 2 bag: one MCAP file (profile `ros2`, CDR messages, `ros2msg`
//! schemas) with standard message types, so that `ros2 bag play` replays it into RViz and
//! [`super::transitions_from_bag`] reads its transitions back. Stamps and log times are the
//! simulated time (ns from the mission's start); frames: `map` (the world), `base_link` (the
//! estimate), `base_link_true` (the true pose).
//!
//! | topic | type | messages |
//! |---|---|---|
//! | `/pose` | `geometry_msgs/msg/PoseWithCovarianceStamped` | the estimate with `P_rr`, at every scan and at every decision step between scans |
//! | `/ground_truth` | `nav_msgs/msg/Odometry` | the true pose at every scan (zero covariance) |
//! | `/cmd_vel` | `geometry_msgs/msg/Twist` | the action's velocity at each decision step and each scan, a stop at the end |
//! | `/tomslam/action` | `std_msgs/msg/String` | the action's name at each decision step |
//! | `/path` | `nav_msgs/msg/Path` | the scenario's path, at t = 0 |
//! | `/returns` | `sensor_msgs/msg/PointCloud2` | the measured returns of every scan, in `base_link_true` |
//! | `/map/markers` | `visualization_msgs/msg/MarkerArray` | walls and beacons, at t = 0 |
//! | `/estimate/markers` | `visualization_msgs/msg/MarkerArray` | the 95 % pose ellipse, the mapped beacons and their 95 % ellipses, once a second and at the last scan |
//! | `/tf` | `tf2_msgs/msg/TFMessage` | `map → base_link` and `map → base_link_true` at every scan |
//!
//! The velocity commands are the actions' nominal `(v, ω)`: the path-following correction of
//! the turn rate during a drive is not in them.

use super::BagError;
use super::messages::{self as m, Marker, MarkerKind, Transform};
use crate::geometry::Pose2;
use crate::mission::{MissionLog, RunOptions, ScanRecord};
use crate::scenario::Scenario;
use std::collections::{BTreeMap, BTreeSet};
use std::io::{Seek, Write};

/// (topic, type) of every topic written.
pub const TOPICS: [(&str, &str); 9] = [
    ("/pose", m::POSE_WITH_COVARIANCE_STAMPED),
    ("/ground_truth", m::ODOMETRY),
    ("/cmd_vel", m::TWIST),
    ("/tomslam/action", m::STRING),
    ("/path", m::PATH),
    ("/returns", m::POINT_CLOUD2),
    ("/map/markers", m::MARKER_ARRAY),
    ("/estimate/markers", m::MARKER_ARRAY),
    ("/tf", m::TF_MESSAGE),
];

const POSE: usize = 0;
const TRUTH: usize = 1;
const CMD_VEL: usize = 2;
const ACTION: usize = 3;
const PATH: usize = 4;
const RETURNS: usize = 5;
const MAP: usize = 6;
const ESTIMATE: usize = 7;
const TF: usize = 8;

/// χ² quantile with 2 degrees of freedom at 95 %: the ellipses' scale.
const CHI2_2_95: f64 = 5.991;
/// Estimate markers are written at most once per this much simulated time (s).
const MARKER_PERIOD_S: f64 = 1.0;

/// Run options that record what [`write_bag`] needs: every scan, every beacon's estimate and
/// every return.
pub fn export_options(scenario: &Scenario, seed: u64) -> RunOptions {
    RunOptions::recording_everything(scenario, seed)
}

fn ns(time_s: f64) -> i64 {
    (time_s.max(0.0) * 1e9).round() as i64
}

/// The 95 % ellipse of `[[xx, xy], [xy, yy]]` around `(x, y)` as a flat sphere marker.
fn ellipse(
    id: i32,
    ns: &'static str,
    (x, y): (f64, f64),
    [xx, xy, yy]: [f64; 3],
    color: [f32; 4],
) -> Marker {
    let mean = 0.5 * (xx + yy);
    let radius = (0.25 * (xx - yy).powi(2) + xy * xy).sqrt();
    let (l1, l2) = ((mean + radius).max(0.0), (mean - radius).max(0.0));
    let angle = 0.5 * (2.0 * xy).atan2(xx - yy);
    Marker {
        ns,
        id,
        kind: MarkerKind::Sphere,
        pose: Pose2::new(x, y, angle),
        scale: [
            2.0 * (CHI2_2_95 * l1).sqrt(),
            2.0 * (CHI2_2_95 * l2).sqrt(),
            0.005,
        ],
        color,
        points: Vec::new(),
    }
}

fn map_markers(scenario: &Scenario) -> Vec<u8> {
    let walls = Marker {
        ns: "walls",
        id: 0,
        kind: MarkerKind::LineList,
        pose: Pose2::new(0.0, 0.0, 0.0),
        scale: [0.05, 0.0, 0.0],
        color: [0.5, 0.5, 0.5, 1.0],
        points: scenario
            .world
            .walls
            .iter()
            .flat_map(|w| [(w.a.x, w.a.y), (w.b.x, w.b.y)])
            .collect(),
    };
    let beacons = Marker {
        ns: "beacons",
        id: 0,
        kind: MarkerKind::SphereList,
        pose: Pose2::new(0.0, 0.0, 0.0),
        scale: [0.15, 0.15, 0.15],
        color: [0.1, 0.1, 0.1, 1.0],
        points: scenario.world.beacons.iter().map(|b| (b.x, b.y)).collect(),
    };
    let path = Marker {
        ns: "path",
        id: 0,
        kind: MarkerKind::LineStrip,
        pose: Pose2::new(0.0, 0.0, 0.0),
        scale: [0.03, 0.0, 0.0],
        color: [0.0, 0.6, 0.0, 1.0],
        points: scenario.path.points().iter().map(|p| (p.x, p.y)).collect(),
    };
    m::marker_array(0, "map", &[walls, beacons, path])
}

fn estimate_markers(s: &ScanRecord) -> Vec<u8> {
    let [xx, xy, _, yy, _, _] = s.pose_cov;
    let mut markers = vec![ellipse(
        0,
        "pose_ellipse",
        (s.estimate.x_m, s.estimate.y_m),
        [xx, xy, yy],
        [0.0, 0.3, 1.0, 0.5],
    )];
    markers.push(Marker {
        ns: "landmarks",
        id: 0,
        kind: MarkerKind::SphereList,
        pose: Pose2::new(0.0, 0.0, 0.0),
        scale: [0.1, 0.1, 0.1],
        color: [1.0, 0.2, 0.0, 1.0],
        points: s
            .landmarks
            .iter()
            .map(|l| (l.position.x, l.position.y))
            .collect(),
    });
    for (i, l) in s.landmarks.iter().enumerate() {
        let c = &l.covariance;
        markers.push(ellipse(
            i32::try_from(i).unwrap_or(i32::MAX),
            "landmark_ellipses",
            (l.position.x, l.position.y),
            [c[(0, 0)], c[(0, 1)], c[(1, 1)]],
            [1.0, 0.2, 0.0, 0.4],
        ));
    }
    m::marker_array(ns(s.time_s), "map", &markers)
}

/// Every message of the bag: (topic index, time in ns, CDR bytes), in time order.
fn messages(scenario: &Scenario, log: &MissionLog) -> Vec<(usize, i64, Vec<u8>)> {
    let path: Vec<Pose2> = scenario
        .path
        .points()
        .iter()
        .map(|p| {
            Pose2::new(
                p.x,
                p.y,
                scenario.path.heading_at(scenario.path.project(*p)),
            )
        })
        .collect();
    let mut out = vec![
        (PATH, 0, m::path(0, "map", &path)),
        (MAP, 0, map_markers(scenario)),
    ];
    let scan_times: BTreeSet<i64> = log.scans.iter().map(|s| ns(s.time_s)).collect();
    let mut next_markers_s = f64::NEG_INFINITY;
    for (i, s) in log.scans.iter().enumerate() {
        let t = ns(s.time_s);
        let cov = m::covariance36(&s.pose_cov);
        out.push((
            POSE,
            t,
            m::pose_with_covariance_stamped(t, "map", &s.estimate, &cov),
        ));
        out.push((
            TRUTH,
            t,
            m::odometry(
                (t, "map", "base_link_true"),
                &s.truth,
                &[0.0; 36],
                (0.0, 0.0),
            ),
        ));
        let points: Vec<(f64, f64)> = s
            .returns
            .iter()
            .map(|o| {
                (
                    o.range_m * o.bearing_rad.cos(),
                    o.range_m * o.bearing_rad.sin(),
                )
            })
            .collect();
        out.push((RETURNS, t, m::point_cloud2(t, "base_link_true", &points)));
        out.push((
            TF,
            t,
            m::tf_message(
                t,
                &[
                    Transform {
                        parent: "map",
                        child: "base_link",
                        pose: s.estimate,
                    },
                    Transform {
                        parent: "map",
                        child: "base_link_true",
                        pose: s.truth,
                    },
                ],
            ),
        ));
        if s.time_s >= next_markers_s || i + 1 == log.scans.len() {
            out.push((ESTIMATE, t, estimate_markers(s)));
            next_markers_s = s.time_s + MARKER_PERIOD_S - 1e-9;
        }
    }
    commands(scenario, log, &scan_times, &mut out);
    // Stable: at equal times the topics keep their order.
    out.sort_by_key(|&(_, t, _)| t);
    out
}

/// The decision steps' poses (between scans), velocity commands and action names.
fn commands(
    scenario: &Scenario,
    log: &MissionLog,
    scan_times: &BTreeSet<i64>,
    out: &mut Vec<(usize, i64, Vec<u8>)>,
) {
    let velocity = |name: &str| {
        scenario
            .action_index(name)
            .and_then(|i| scenario.actions.get(i))
            .map_or((0.0, 0.0), crate::action::Action::velocity)
    };
    for (k, r) in log.steps.iter().enumerate() {
        let t = ns(r.time_s);
        if !scan_times.contains(&t) {
            let cov = m::covariance36(&r.pose_cov);
            out.push((
                POSE,
                t,
                m::pose_with_covariance_stamped(t, "map", &r.estimate, &cov),
            ));
        }
        let (v, w) = velocity(&r.action);
        out.push((CMD_VEL, t, m::twist(v, w)));
        if r.action.is_empty() {
            continue;
        }
        out.push((ACTION, t, m::string(&r.action)));
        let end = log.steps.get(k + 1).map_or(t, |n| ns(n.time_s));
        for &st in scan_times.range(t + 1..end) {
            out.push((CMD_VEL, st, m::twist(v, w)));
        }
    }
}

/// Writes the ROS 2 bag of `log` to the file `path`, through a staging file renamed into place
/// (see [`crate::output::write_file_with`]).
///
/// # Errors
/// [`crate::output::OutputError`]: the path cannot be written, or the bag failed.
pub fn write_bag_file(
    path: &std::path::Path,
    scenario: &Scenario,
    log: &MissionLog,
) -> Result<(), crate::output::OutputError> {
    crate::output::write_file_with(path, |w| {
        write_bag(w, scenario, log)
            .map(|_| ())
            .map_err(std::io::Error::other)
    })
}

/// Writes `log` (a mission of `scenario`, recorded with [`export_options`]) as a ROS 2 bag
/// to `writer`; returns the writer.
///
/// # Errors
/// [`BagError::Write`] if the log has no scans (it was run without `record_scans`) or the
/// MCAP writer fails (for example on an I/O error of `writer`).
pub fn write_bag<W: Write + Seek>(
    writer: W,
    scenario: &Scenario,
    log: &MissionLog,
) -> Result<W, BagError> {
    if log.scans.is_empty() {
        return Err(BagError::Write(
            "the mission log has no scans: run the mission with record_scans (see bag::export_options)"
                .to_owned(),
        ));
    }
    let fail = |e: mcap::McapError| BagError::Write(format!("MCAP: {e}"));
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .profile("ros2")
        .library(concat!("tomslam ", env!("CARGO_PKG_VERSION")))
        .create(writer)
        .map_err(fail)?;
    let mut schemas = BTreeMap::new();
    let mut channels = Vec::with_capacity(TOPICS.len());
    for (topic, type_name) in TOPICS {
        let schema = match schemas.get(type_name) {
            Some(&id) => id,
            None => {
                let text = m::definition(type_name)
                    .ok_or_else(|| BagError::Write(format!("no definition of {type_name}")))?;
                let id = w
                    .add_schema(type_name, "ros2msg", text.as_bytes())
                    .map_err(fail)?;
                schemas.insert(type_name, id);
                id
            }
        };
        channels.push(
            w.add_channel(schema, topic, "cdr", &BTreeMap::new())
                .map_err(fail)?,
        );
    }
    let mut sequence = [0u32; TOPICS.len()];
    for (topic, t, data) in messages(scenario, log) {
        let (Some(&channel_id), Some(seq)) = (channels.get(topic), sequence.get_mut(topic)) else {
            continue;
        };
        *seq += 1;
        let time = u64::try_from(t).unwrap_or(0);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: *seq,
            log_time: time,
            publish_time: time,
        };
        w.write_to_known_channel(&header, &data).map_err(fail)?;
    }
    w.finish().map_err(fail)?;
    Ok(w.into_inner())
}
