//! The few ROS 2 message types tomslam reads and writes, with their CDR layouts (field by
//! field, in the order of their definitions in [`super::definitions`]).
//!
//! Planar poses become 3-D ones with `z = 0` and a rotation about z; a pose covariance
//! `P_rr` (x, y, heading) fills the rows and columns 0, 1 and 5 of the 6×6 row-major
//! covariance over (x, y, z, roll, pitch, yaw).

use super::cdr::{CdrError, CdrReader, CdrWriter};
use crate::geometry::Pose2;

/// `geometry_msgs/msg/PoseWithCovarianceStamped`.
pub const POSE_WITH_COVARIANCE_STAMPED: &str = "geometry_msgs/msg/PoseWithCovarianceStamped";
/// `nav_msgs/msg/Odometry`.
pub const ODOMETRY: &str = "nav_msgs/msg/Odometry";
/// `geometry_msgs/msg/Twist`.
pub const TWIST: &str = "geometry_msgs/msg/Twist";
/// `std_msgs/msg/String`.
pub const STRING: &str = "std_msgs/msg/String";
/// `nav_msgs/msg/Path`.
pub const PATH: &str = "nav_msgs/msg/Path";
/// `sensor_msgs/msg/PointCloud2`.
pub const POINT_CLOUD2: &str = "sensor_msgs/msg/PointCloud2";
/// `visualization_msgs/msg/MarkerArray`.
pub const MARKER_ARRAY: &str = "visualization_msgs/msg/MarkerArray";
/// `tf2_msgs/msg/TFMessage`.
pub const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";

/// The `ros2msg` definition of a type named in [`super::definitions::DEFINITIONS`].
pub fn definition(type_name: &str) -> Option<&'static str> {
    super::definitions::DEFINITIONS
        .iter()
        .find(|(name, _)| *name == type_name)
        .map(|(_, text)| *text)
}

/// Indices in the 6×6 covariance of `P_rr`'s entries `[xx, xy, xφ, yy, yφ, φφ]`.
const COV_INDEX: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 5), (1, 1), (1, 5), (5, 5)];

/// The 6×6 row-major covariance of a planar pose covariance `[xx, xy, xφ, yy, yφ, φφ]`.
pub fn covariance36(pose_cov: &[f64; 6]) -> [f64; 36] {
    let mut c = [0.0; 36];
    for (&(i, j), &v) in COV_INDEX.iter().zip(pose_cov) {
        if let Some(x) = c.get_mut(6 * i + j) {
            *x = v;
        }
        if let Some(x) = c.get_mut(6 * j + i) {
            *x = v;
        }
    }
    c
}

/// The planar pose covariance `[xx, xy, xφ, yy, yφ, φφ]` in a 6×6 row-major covariance.
pub fn pose_cov_of(c: &[f64; 36]) -> [f64; 6] {
    COV_INDEX.map(|(i, j)| c.get(6 * i + j).copied().unwrap_or(f64::NAN))
}

/// A pose with covariance as read from `PoseWithCovarianceStamped` or `Odometry`.
#[derive(Clone, Debug, PartialEq)]
pub struct StampedPose {
    /// `header.stamp` (ns).
    pub stamp_ns: i64,
    /// `header.frame_id`.
    pub frame_id: String,
    /// The pose, its heading the rotation about z.
    pub pose: Pose2,
    /// The 6×6 row-major covariance.
    pub covariance: [f64; 36],
}

fn time(w: &mut CdrWriter, stamp_ns: i64) {
    let sec = stamp_ns.div_euclid(1_000_000_000);
    w.i32(i32::try_from(sec).unwrap_or(i32::MAX));
    w.u32(stamp_ns.rem_euclid(1_000_000_000) as u32);
}

/// `std_msgs/Header`.
pub fn header(w: &mut CdrWriter, stamp_ns: i64, frame_id: &str) {
    time(w, stamp_ns);
    w.string(frame_id);
}

/// `geometry_msgs/Point` or `Vector3`.
fn vector3(w: &mut CdrWriter, [x, y, z]: [f64; 3]) {
    for v in [x, y, z] {
        w.f64(v);
    }
}

/// `geometry_msgs/Quaternion` of a rotation about z.
fn yaw_quaternion(w: &mut CdrWriter, yaw_rad: f64) {
    let (s, c) = (yaw_rad / 2.0).sin_cos();
    for v in [0.0, 0.0, s, c] {
        w.f64(v);
    }
}

/// `geometry_msgs/Pose` of a planar pose.
pub fn pose(w: &mut CdrWriter, p: &Pose2) {
    vector3(w, [p.x_m, p.y_m, 0.0]);
    yaw_quaternion(w, p.heading_rad);
}

/// A `PoseWithCovarianceStamped`.
pub fn pose_with_covariance_stamped(
    stamp_ns: i64,
    frame_id: &str,
    p: &Pose2,
    cov: &[f64; 36],
) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp_ns, frame_id);
    pose(&mut w, p);
    cov.iter().for_each(|&v| w.f64(v));
    w.finish()
}

/// An `Odometry` in `frame_id` of `child_frame_id`, with the body-frame velocity `(v, ω)`
/// and a zero twist covariance.
pub fn odometry(
    (stamp_ns, frame_id, child_frame_id): (i64, &str, &str),
    p: &Pose2,
    cov: &[f64; 36],
    (v, omega): (f64, f64),
) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp_ns, frame_id);
    w.string(child_frame_id);
    pose(&mut w, p);
    cov.iter().for_each(|&c| w.f64(c));
    vector3(&mut w, [v, 0.0, 0.0]);
    vector3(&mut w, [0.0, 0.0, omega]);
    (0..36).for_each(|_| w.f64(0.0));
    w.finish()
}

/// A `Twist` commanding `v` ahead and `ω` about z.
pub fn twist(v: f64, omega: f64) -> Vec<u8> {
    let mut w = CdrWriter::new();
    vector3(&mut w, [v, 0.0, 0.0]);
    vector3(&mut w, [0.0, 0.0, omega]);
    w.finish()
}

/// A `std_msgs/String`.
pub fn string(text: &str) -> Vec<u8> {
    let mut w = CdrWriter::new();
    w.string(text);
    w.finish()
}

/// A `nav_msgs/Path` through `poses`, every pose stamped `stamp_ns`.
pub fn path(stamp_ns: i64, frame_id: &str, poses: &[Pose2]) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp_ns, frame_id);
    w.len(poses.len());
    for p in poses {
        header(&mut w, stamp_ns, frame_id);
        pose(&mut w, p);
    }
    w.finish()
}

/// A `PointCloud2` of planar points (fields x, y, z as `float32`, z = 0), unordered.
pub fn point_cloud2(stamp_ns: i64, frame_id: &str, points: &[(f64, f64)]) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp_ns, frame_id);
    w.u32(1);
    w.u32(u32::try_from(points.len()).unwrap_or(u32::MAX));
    w.len(3);
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        w.string(name);
        w.u32(4 * k as u32);
        // PointField.FLOAT32.
        w.u8(7);
        w.u32(1);
    }
    w.bool(false);
    w.u32(12);
    w.u32(u32::try_from(12 * points.len()).unwrap_or(u32::MAX));
    let mut data = Vec::with_capacity(12 * points.len());
    for &(x, y) in points {
        for v in [x as f32, y as f32, 0.0] {
            data.extend_from_slice(&v.to_le_bytes());
        }
    }
    w.bytes(&data);
    w.bool(true);
    w.finish()
}

/// One transform of a `TFMessage`: `child` placed at `pose` in `parent`.
#[derive(Clone, Debug, PartialEq)]
pub struct Transform<'a> {
    /// Parent frame.
    pub parent: &'a str,
    /// Child frame.
    pub child: &'a str,
    /// The child's pose in the parent.
    pub pose: Pose2,
}

/// A `TFMessage` of transforms stamped `stamp_ns`.
pub fn tf_message(stamp_ns: i64, transforms: &[Transform<'_>]) -> Vec<u8> {
    let mut w = CdrWriter::new();
    w.len(transforms.len());
    for t in transforms {
        header(&mut w, stamp_ns, t.parent);
        w.string(t.child);
        vector3(&mut w, [t.pose.x_m, t.pose.y_m, 0.0]);
        yaw_quaternion(&mut w, t.pose.heading_rad);
    }
    w.finish()
}

/// `visualization_msgs/Marker` types tomslam uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerKind {
    /// `SPHERE` (2): scaled to an ellipse's axes for covariance ellipses.
    Sphere = 2,
    /// `LINE_STRIP` (4).
    LineStrip = 4,
    /// `LINE_LIST` (5).
    LineList = 5,
    /// `SPHERE_LIST` (7).
    SphereList = 7,
}

/// One `visualization_msgs/Marker` (action `ADD`, lifetime 0: until replaced).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// Namespace.
    pub ns: &'static str,
    /// Id within the namespace.
    pub id: i32,
    /// Type.
    pub kind: MarkerKind,
    /// Pose in the frame.
    pub pose: Pose2,
    /// Scale (m).
    pub scale: [f64; 3],
    /// Colour (r, g, b, a in 0…1).
    pub color: [f32; 4],
    /// Points (line and list types), z = 0.
    pub points: Vec<(f64, f64)>,
}

fn marker(w: &mut CdrWriter, stamp_ns: i64, frame_id: &str, m: &Marker) {
    header(w, stamp_ns, frame_id);
    w.string(m.ns);
    w.i32(m.id);
    w.i32(m.kind as i32);
    // ADD.
    w.i32(0);
    pose(w, &m.pose);
    vector3(w, m.scale);
    m.color.iter().for_each(|&c| w.f32(c));
    // lifetime, frame_locked
    w.i32(0);
    w.u32(0);
    w.bool(false);
    w.len(m.points.len());
    for &(x, y) in &m.points {
        vector3(w, [x, y, 0.0]);
    }
    // colors, texture_resource, texture (header, format, data), uv_coordinates, text,
    // mesh_resource, mesh_file (filename, data), mesh_use_embedded_materials.
    w.len(0);
    w.string("");
    header(w, 0, "");
    w.string("");
    w.len(0);
    w.len(0);
    w.string("");
    w.string("");
    w.string("");
    w.len(0);
    w.bool(false);
}

/// A `MarkerArray` of markers in `frame_id` stamped `stamp_ns`.
pub fn marker_array(stamp_ns: i64, frame_id: &str, markers: &[Marker]) -> Vec<u8> {
    let mut w = CdrWriter::new();
    w.len(markers.len());
    for m in markers {
        marker(&mut w, stamp_ns, frame_id, m);
    }
    w.finish()
}

fn read_time(r: &mut CdrReader<'_>) -> Result<i64, CdrError> {
    let sec = r.i32("header.stamp.sec")?;
    let nanosec = r.u32("header.stamp.nanosec")?;
    Ok(i64::from(sec) * 1_000_000_000 + i64::from(nanosec))
}

fn read_pose(r: &mut CdrReader<'_>) -> Result<Pose2, CdrError> {
    let x = r.f64("pose.position.x")?;
    let y = r.f64("pose.position.y")?;
    let _z = r.f64("pose.position.z")?;
    let qx = r.f64("pose.orientation.x")?;
    let qy = r.f64("pose.orientation.y")?;
    let qz = r.f64("pose.orientation.z")?;
    let qw = r.f64("pose.orientation.w")?;
    // The rotation's yaw (about z), whatever its roll and pitch.
    let yaw = (2.0 * (qw * qz + qx * qy)).atan2(1.0 - 2.0 * (qy * qy + qz * qz));
    Ok(Pose2::new(x, y, yaw))
}

fn read_covariance(r: &mut CdrReader<'_>) -> Result<[f64; 36], CdrError> {
    let mut c = [0.0; 36];
    for v in &mut c {
        *v = r.f64("pose.covariance")?;
    }
    Ok(c)
}

/// Reads a `PoseWithCovarianceStamped`.
pub fn read_pose_with_covariance_stamped(message: &[u8]) -> Result<StampedPose, CdrError> {
    let mut r = CdrReader::new(message)?;
    let stamp_ns = read_time(&mut r)?;
    let frame_id = r.string("header.frame_id")?;
    let pose = read_pose(&mut r)?;
    let covariance = read_covariance(&mut r)?;
    Ok(StampedPose {
        stamp_ns,
        frame_id,
        pose,
        covariance,
    })
}

/// Reads the pose part of an `Odometry` (its twist is not needed).
pub fn read_odometry(message: &[u8]) -> Result<StampedPose, CdrError> {
    let mut r = CdrReader::new(message)?;
    let stamp_ns = read_time(&mut r)?;
    let frame_id = r.string("header.frame_id")?;
    let _child = r.string("child_frame_id")?;
    let pose = read_pose(&mut r)?;
    let covariance = read_covariance(&mut r)?;
    Ok(StampedPose {
        stamp_ns,
        frame_id,
        pose,
        covariance,
    })
}

/// Reads a `Twist`: `(linear.x, angular.z)`.
pub fn read_twist(message: &[u8]) -> Result<(f64, f64), CdrError> {
    let mut r = CdrReader::new(message)?;
    let v = r.f64("linear.x")?;
    let _ = (r.f64("linear.y")?, r.f64("linear.z")?);
    let _ = (r.f64("angular.x")?, r.f64("angular.y")?);
    let omega = r.f64("angular.z")?;
    Ok((v, omega))
}

/// Reads a `std_msgs/String`.
pub fn read_string(message: &[u8]) -> Result<String, CdrError> {
    CdrReader::new(message)?.string("data")
}
