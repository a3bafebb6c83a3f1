//! A mission as an MCAP recording with Foxglove schemas, replayable in Foxglove or read by any
//! MCAP reader.
//!
//! Messages are JSON (`message_encoding = "json"`, schema encoding `jsonschema`), so reading
//! them needs no protobuf toolchain; log and publish times are the simulated time (ns from the
//! mission's start). All positions are in the frame `world` (metres; z = 0).
//!
//! | topic | schema | messages |
//! |---|---|---|
//! | `/map` | `foxglove.SceneUpdate` | one at t = 0: walls, the path, the true beacons |
//! | `/truth/pose` | `foxglove.PoseInFrame` | one per scan: the true pose |
//! | `/estimate/pose` | `foxglove.PoseInFrame` | one per scan: the filter's pose after the update |
//! | `/estimate/covariance` | `foxglove.SceneUpdate` | one per scan: the 95 % position ellipse of `P_rr` around the estimate, as a flat ellipsoid |
//! | `/estimate/landmarks` | `foxglove.SceneUpdate` | the mapped beacons' estimates and 95 % ellipses, at the first scan of each second of simulated time and at the last scan |
//! | `/laser/returns` | `foxglove.PointCloud` | one per scan: the measured returns, placed from the true pose |
//! | `/mission/state` | `tomslam.MissionState` | one per decision step: `p`, `d`, `δ`, heading, action |
//!
//! The log must have been recorded with scans, every beacon's estimates and the returns:
//! run the mission with [`export_options`].

use super::ReportError;
use crate::action::Heading;
use crate::mission::{MissionLog, RunOptions, ScanRecord};
use crate::scenario::Scenario;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// The topics written, in the order of the table above.
pub const TOPICS: [&str; 7] = [
    "/map",
    "/truth/pose",
    "/estimate/pose",
    "/estimate/covariance",
    "/estimate/landmarks",
    "/laser/returns",
    "/mission/state",
];

/// χ² quantile with 2 degrees of freedom at 95 %: the ellipses' scale.
const CHI2_2_95: f64 = 5.991;
/// Thickness of the flat ellipsoids that draw covariance ellipses (m).
const ELLIPSE_THICKNESS_M: f64 = 0.005;
/// Landmark estimates are written at most once per this much simulated time (s): with every
/// beacon mapped, a scan's landmarks are the largest message.
const LANDMARK_PERIOD_S: f64 = 1.0;

/// Run options that record what [`write_mcap`] needs: every scan, every beacon's estimate and
/// every return.
pub fn export_options(scenario: &Scenario, seed: u64) -> RunOptions {
    RunOptions::recording_everything(scenario, seed)
}

/// Writes the MCAP recording of `log` to the file `path`, through a staging file renamed into
/// place (see [`crate::output::write_file_with`]).
///
/// # Errors
/// [`crate::output::OutputError`]: the path cannot be written, or the recording failed.
pub fn write_mcap_file(
    path: &std::path::Path,
    scenario: &Scenario,
    log: &MissionLog,
) -> Result<(), crate::output::OutputError> {
    crate::output::write_file_with(path, |w| {
        write_mcap(w, scenario, log)
            .map(|_| ())
            .map_err(std::io::Error::other)
    })
}

/// Nanoseconds of simulated time.
fn ns(time_s: f64) -> u64 {
    (time_s.max(0.0) * 1e9).round() as u64
}

fn stamp(time_s: f64) -> Value {
    let t = ns(time_s);
    json!({ "sec": t / 1_000_000_000, "nsec": t % 1_000_000_000 })
}

fn pose(x: f64, y: f64, heading_rad: f64) -> Value {
    json!({
        "position": { "x": x, "y": y, "z": 0.0 },
        "orientation": { "x": 0.0, "y": 0.0, "z": (heading_rad / 2.0).sin(), "w": (heading_rad / 2.0).cos() },
    })
}

fn identity() -> Value {
    pose(0.0, 0.0, 0.0)
}

fn colour(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({ "r": r, "g": g, "b": b, "a": a })
}

fn point(x: f64, y: f64) -> Value {
    json!({ "x": round(x), "y": round(y), "z": 0.0 })
}

/// A line primitive: `kind` 0 strip, 1 loop, 2 list.
fn line(kind: u8, points: Vec<Value>, thickness: f64, colour: Value) -> Value {
    json!({
        "type": kind,
        "pose": identity(),
        "thickness": thickness,
        "scale_invariant": false,
        "points": points,
        "color": colour,
        "colors": [],
        "indices": [],
    })
}

fn sphere(x: f64, y: f64, size_m: f64, colour: Value) -> Value {
    json!({ "pose": pose(round(x), round(y), 0.0), "size": { "x": size_m, "y": size_m, "z": size_m }, "color": colour })
}

fn entity(time_s: f64, id: &str, lines: Vec<Value>, spheres: Vec<Value>) -> Value {
    json!({
        "timestamp": stamp(time_s),
        "frame_id": "world",
        "id": id,
        "lifetime": { "sec": 0, "nsec": 0 },
        "frame_locked": false,
        "metadata": [],
        "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [], "lines": lines,
        "triangles": [], "texts": [], "models": [],
    })
}

fn scene(entities: Vec<Value>) -> Value {
    json!({ "deletions": [], "entities": entities })
}

/// The 95 % ellipse of a 2-D covariance `[[xx, xy], [xy, yy]]` around `(cx, cy)`, as a flat
/// ellipsoid (a sphere primitive scaled to the ellipse's axes and turned to its major axis).
fn ellipse(cx: f64, cy: f64, cov: [f64; 3], colour: Value) -> Value {
    let [xx, xy, yy] = cov;
    let mean = 0.5 * (xx + yy);
    let radius = (0.25 * (xx - yy).powi(2) + xy * xy).sqrt();
    let (l1, l2) = ((mean + radius).max(0.0), (mean - radius).max(0.0));
    let angle = 0.5 * (2.0 * xy).atan2(xx - yy);
    let (a, b) = ((CHI2_2_95 * l1).sqrt(), (CHI2_2_95 * l2).sqrt());
    json!({
        "pose": pose(cx, cy, angle),
        "size": { "x": round(2.0 * a), "y": round(2.0 * b), "z": ELLIPSE_THICKNESS_M },
        "color": colour,
    })
}

/// Scene geometry to 0.1 mm: it is for the eye, and halves the file.
fn round(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

fn map_message(scenario: &Scenario) -> Value {
    let walls: Vec<Value> = scenario
        .world
        .walls
        .iter()
        .flat_map(|w| [point(w.a.x, w.a.y), point(w.b.x, w.b.y)])
        .collect();
    let path: Vec<Value> = scenario
        .path
        .points()
        .iter()
        .map(|p| point(p.x, p.y))
        .collect();
    let beacons: Vec<Value> = scenario
        .world
        .beacons
        .iter()
        .map(|b| sphere(b.x, b.y, 0.15, colour(0.1, 0.1, 0.1, 1.0)))
        .collect();
    scene(vec![
        entity(
            0.0,
            "walls",
            vec![line(2, walls, 0.05, colour(0.5, 0.5, 0.5, 1.0))],
            vec![],
        ),
        entity(
            0.0,
            "path",
            vec![line(0, path, 0.03, colour(0.0, 0.6, 0.0, 1.0))],
            vec![],
        ),
        entity(0.0, "beacons", vec![], beacons),
    ])
}

fn pose_message(time_s: f64, p: &crate::geometry::Pose2) -> Value {
    json!({ "timestamp": stamp(time_s), "frame_id": "world", "pose": pose(p.x_m, p.y_m, p.heading_rad) })
}

fn covariance_message(s: &ScanRecord) -> Value {
    let [xx, xy, _, yy, _, _] = s.pose_cov;
    let e = ellipse(
        s.estimate.x_m,
        s.estimate.y_m,
        [xx, xy, yy],
        colour(0.0, 0.3, 1.0, 0.5),
    );
    scene(vec![entity(s.time_s, "pose_ellipse", vec![], vec![e])])
}

fn landmarks_message(s: &ScanRecord) -> Value {
    let mut spheres = Vec::with_capacity(2 * s.landmarks.len());
    for l in &s.landmarks {
        let c = &l.covariance;
        spheres.push(sphere(
            l.position.x,
            l.position.y,
            0.1,
            colour(1.0, 0.2, 0.0, 1.0),
        ));
        spheres.push(ellipse(
            l.position.x,
            l.position.y,
            [c[(0, 0)], c[(0, 1)], c[(1, 1)]],
            colour(1.0, 0.2, 0.0, 0.4),
        ));
    }
    scene(vec![entity(s.time_s, "landmarks", vec![], spheres)])
}

/// Standard base64 (RFC 4648, with padding): how JSON carries Foxglove `bytes` fields.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let n = (u32::from(chunk[0]) << 16)
            | (u32::from(*chunk.get(1).unwrap_or(&0)) << 8)
            | u32::from(*chunk.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[(n >> (18 - 6 * k)) as usize & 63]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The returns in the laser's frame (x ahead), the cloud placed at the true pose.
fn returns_message(s: &ScanRecord) -> Value {
    let mut data = Vec::with_capacity(8 * s.returns.len());
    for o in &s.returns {
        let (sin, cos) = o.bearing_rad.sin_cos();
        data.extend_from_slice(&((o.range_m * cos) as f32).to_le_bytes());
        data.extend_from_slice(&((o.range_m * sin) as f32).to_le_bytes());
    }
    json!({
        "timestamp": stamp(s.time_s),
        "frame_id": "world",
        "pose": pose(s.truth.x_m, s.truth.y_m, s.truth.heading_rad),
        "point_stride": 8,
        // NumericType FLOAT32 = 7.
        "fields": [
            { "name": "x", "offset": 0, "type": 7 },
            { "name": "y", "offset": 4, "type": 7 },
        ],
        "data": base64(&data),
    })
}

fn state_message(r: &crate::mission::StepRecord, delta: f64) -> Value {
    json!({
        "timestamp": stamp(r.time_s),
        "step": r.step,
        "time_s": r.time_s,
        "p": r.p,
        "d_m": r.d_m,
        "delta": delta,
        "heading": match r.heading {
            Heading::TowardGoal => "toward_goal",
            Heading::TowardStart => "toward_start",
        },
        "action": r.action,
    })
}

/// Writes `log` (a mission of `scenario`, recorded with [`export_options`]) as MCAP to
/// `writer`; returns the writer.
///
/// # Errors
/// [`ReportError::Format`] if the log has no scans (it was run without `record_scans`) or the
/// MCAP writer fails (for example on an I/O error of `writer`).
pub fn write_mcap<W: Write + Seek>(
    writer: W,
    scenario: &Scenario,
    log: &MissionLog,
) -> Result<W, ReportError> {
    if log.scans.is_empty() {
        return Err(ReportError::Format(
            "the mission log has no scans: run the mission with record_scans (see report::mcap::export_options)"
                .to_owned(),
        ));
    }
    // (topic index, time, message), sorted by time below (stable: topic order at equal times).
    let mut messages: Vec<(usize, f64, Value)> = vec![(0, 0.0, map_message(scenario))];
    let mut next_landmarks_s = f64::NEG_INFINITY;
    for (i, s) in log.scans.iter().enumerate() {
        messages.push((1, s.time_s, pose_message(s.time_s, &s.truth)));
        messages.push((2, s.time_s, pose_message(s.time_s, &s.estimate)));
        messages.push((3, s.time_s, covariance_message(s)));
        if s.time_s >= next_landmarks_s || i + 1 == log.scans.len() {
            messages.push((4, s.time_s, landmarks_message(s)));
            next_landmarks_s = s.time_s + LANDMARK_PERIOD_S - 1e-9;
        }
        messages.push((5, s.time_s, returns_message(s)));
    }
    for r in &log.steps {
        messages.push((6, r.time_s, state_message(r, log.summary.delta)));
    }
    messages.sort_by(|a, b| a.1.total_cmp(&b.1));
    let fail = |e: ::mcap::McapError| ReportError::Format(format!("MCAP: {e}"));
    let mut w = ::mcap::WriteOptions::new()
        .compression(None)
        .profile("")
        .library(concat!("tomslam ", env!("CARGO_PKG_VERSION")))
        .create(writer)
        .map_err(fail)?;
    let mut channels = Vec::with_capacity(TOPICS.len());
    for (topic, (name, schema)) in TOPICS.iter().zip(schemas()) {
        let data = serde_json::to_vec(&schema).map_err(|e| ReportError::Format(e.to_string()))?;
        let schema_id = w.add_schema(name, "jsonschema", &data).map_err(fail)?;
        channels.push(
            w.add_channel(schema_id, topic, "json", &BTreeMap::new())
                .map_err(fail)?,
        );
    }
    let mut sequence = vec![0u32; TOPICS.len()];
    for (topic, time_s, message) in messages {
        let data = serde_json::to_vec(&message).map_err(|e| ReportError::Format(e.to_string()))?;
        sequence[topic] += 1;
        let header = ::mcap::records::MessageHeader {
            channel_id: channels[topic],
            sequence: sequence[topic],
            log_time: ns(time_s),
            publish_time: ns(time_s),
        };
        w.write_to_known_channel(&header, &data).map_err(fail)?;
    }
    w.finish().map_err(fail)?;
    Ok(w.into_inner())
}

// JSON schemas of the messages written, in JSON Schema form, from the Foxglove message
// definitions (docs.foxglove.dev, "Message schemas"); only the fields tomslam writes.

fn object(title: &str, properties: Value) -> Value {
    json!({ "title": title, "type": "object", "properties": properties })
}

fn number() -> Value {
    json!({ "type": "number" })
}

fn time_schema() -> Value {
    object(
        "time",
        json!({ "sec": { "type": "integer", "minimum": 0 }, "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 } }),
    )
}

fn vector3_schema(title: &str) -> Value {
    object(
        title,
        json!({ "x": number(), "y": number(), "z": number() }),
    )
}

fn pose_schema() -> Value {
    object(
        "foxglove.Pose",
        json!({
            "position": vector3_schema("foxglove.Vector3"),
            "orientation": object("foxglove.Quaternion", json!({ "x": number(), "y": number(), "z": number(), "w": number() })),
        }),
    )
}

fn colour_schema() -> Value {
    object(
        "foxglove.Color",
        json!({ "r": number(), "g": number(), "b": number(), "a": number() }),
    )
}

fn array(items: Value) -> Value {
    json!({ "type": "array", "items": items })
}

fn scene_update_schema() -> Value {
    let line = object(
        "foxglove.LinePrimitive",
        json!({
            "type": { "title": "foxglove.LineType", "type": "integer", "enum": [0, 1, 2], "description": "0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST" },
            "pose": pose_schema(),
            "thickness": number(),
            "scale_invariant": { "type": "boolean" },
            "points": array(vector3_schema("foxglove.Point3")),
            "color": colour_schema(),
            "colors": array(colour_schema()),
            "indices": array(json!({ "type": "integer", "minimum": 0 })),
        }),
    );
    let sphere = object(
        "foxglove.SpherePrimitive",
        json!({ "pose": pose_schema(), "size": vector3_schema("foxglove.Vector3"), "color": colour_schema() }),
    );
    let entity = object(
        "foxglove.SceneEntity",
        json!({
            "timestamp": time_schema(),
            "frame_id": { "type": "string" },
            "id": { "type": "string" },
            "lifetime": object("duration", json!({ "sec": { "type": "integer" }, "nsec": { "type": "integer" } })),
            "frame_locked": { "type": "boolean" },
            "metadata": array(object("foxglove.KeyValuePair", json!({ "key": { "type": "string" }, "value": { "type": "string" } }))),
            "arrows": array(json!({})), "cubes": array(json!({})), "cylinders": array(json!({})),
            "triangles": array(json!({})), "texts": array(json!({})), "models": array(json!({})),
            "spheres": array(sphere),
            "lines": array(line),
        }),
    );
    object(
        "foxglove.SceneUpdate",
        json!({
            "deletions": array(json!({})),
            "entities": array(entity),
        }),
    )
}

fn pose_in_frame_schema() -> Value {
    object(
        "foxglove.PoseInFrame",
        json!({ "timestamp": time_schema(), "frame_id": { "type": "string" }, "pose": pose_schema() }),
    )
}

fn point_cloud_schema() -> Value {
    object(
        "foxglove.PointCloud",
        json!({
            "timestamp": time_schema(),
            "frame_id": { "type": "string" },
            "pose": pose_schema(),
            "point_stride": { "type": "integer", "minimum": 0 },
            "fields": array(object("foxglove.PackedElementField", json!({
                "name": { "type": "string" },
                "offset": { "type": "integer", "minimum": 0 },
                "type": { "title": "foxglove.NumericType", "type": "integer", "description": "7 FLOAT32" },
            }))),
            "data": { "type": "string", "contentEncoding": "base64" },
        }),
    )
}

fn state_schema() -> Value {
    object(
        "tomslam.MissionState",
        json!({
            "timestamp": time_schema(),
            "step": { "type": "integer", "description": "decision step k" },
            "time_s": { "type": "number", "description": "simulated time (s)" },
            "p": { "type": "number", "description": "error bound p_k" },
            "d_m": { "type": "number", "description": "distance to the destination d_k (m)" },
            "delta": { "type": "number", "description": "the bound δ" },
            "heading": { "type": "string", "enum": ["toward_goal", "toward_start"] },
            "action": { "type": "string", "description": "action chosen (empty on the final record)" },
        }),
    )
}

/// (schema name, JSON schema) per topic, in [`TOPICS`] order.
fn schemas() -> [(&'static str, Value); 7] {
    [
        ("foxglove.SceneUpdate", scene_update_schema()),
        ("foxglove.PoseInFrame", pose_in_frame_schema()),
        ("foxglove.PoseInFrame", pose_in_frame_schema()),
        ("foxglove.SceneUpdate", scene_update_schema()),
        ("foxglove.SceneUpdate", scene_update_schema()),
        ("foxglove.PointCloud", point_cloud_schema()),
        ("tomslam.MissionState", state_schema()),
    ]
}
