//! Edits of a scenario: the one place where a study or a sweep changes a scenario's walls,
//! beacons or noise, each edit defined once.
//!
//! A *fin* is a wall shorter than [`FIN_MAX_LENGTH_M`] ([`is_fin_length`]): the beacon-recess
//! fins of the corridor. Scaling the fins' depth keeps each fin's foot (its first point, on the
//! corridor wall) and moves its tip to `a + (b − a)·factor`; below a factor of
//! [`FIN_REMOVAL_FACTOR`] the fins are removed instead ([`without_fins`] is the scaling by 0).
//! A checked scenario's wall is measured by [`Segment::length`], a scenario file's wall
//! `[x1, y1, x2, y2]` by `hypot` as the calibration always measured it; the two agree exactly
//! on walls along an axis (every wall of the embedded scenarios) and can differ in the last
//! bit on others, so each keeps its own and no result moves.
//!
//! The variants scale by 0.9 and 1.1 and the robustness sweep by its geometry factors, which
//! a request checks to lie in `[0.1, 10]`, so there the fins are always scaled; the
//! calibration's fin-depth knob may go down to 0, where they are removed.
//!
//! Edits of a checked [`Scenario`] return an edited copy (the variants and the robustness
//! points); edits of a [`ScenarioConfig`](super::ScenarioConfig) change the file before it is
//! validated (the calibration's knobs, whose candidate is written back as TOML).

use super::{RobotConfig, Scenario, SensorConfig};
use crate::geometry::{Polyline, Segment};
use nalgebra::{Point2, Rotation2};

/// Walls shorter than this (m) are the recess fins of the corridor.
pub const FIN_MAX_LENGTH_M: f64 = 1.0;

/// Below this factor [`scale_fins`] and [`scale_fin_walls`] remove the fins instead of
/// scaling them.
pub const FIN_REMOVAL_FACTOR: f64 = 0.01;

/// Whether a wall of this length (m) is a fin: shorter than [`FIN_MAX_LENGTH_M`].
pub fn is_fin_length(length_m: f64) -> bool {
    length_m < FIN_MAX_LENGTH_M
}

/// Whether any of the walls is a fin ([`is_fin_length`] of its [`Segment::length`]).
pub fn has_fins(walls: &[Segment]) -> bool {
    walls.iter().any(|w| is_fin_length(w.length()))
}

/// A fin scaled in depth by `factor` about its foot `a`.
fn scaled_fin(fin: &Segment, factor: f64) -> Segment {
    Segment::new(fin.a, fin.a + (fin.b - fin.a) * factor)
}

/// The walls with every fin (by `length`) scaled in depth by `factor` ([`scaled_fin`] through
/// `scaled`), or with the fins removed below [`FIN_REMOVAL_FACTOR`]; the other walls as they
/// are, in order.
fn fins_scaled<W: Copy>(
    walls: &[W],
    factor: f64,
    length: impl Fn(&W) -> f64,
    scaled: impl Fn(&W, f64) -> W,
) -> Vec<W> {
    walls
        .iter()
        .filter_map(|w| {
            if !is_fin_length(length(w)) {
                Some(*w)
            } else if factor < FIN_REMOVAL_FACTOR {
                None
            } else {
                Some(scaled(w, factor))
            }
        })
        .collect()
}

/// The fins' depth scaled by `factor` (each fin keeps its foot on the wall); below
/// [`FIN_REMOVAL_FACTOR`] the fins are removed.
pub fn scale_fins(base: &Scenario, factor: f64) -> Scenario {
    let mut s = base.clone();
    s.world.walls = fins_scaled(&base.world.walls, factor, Segment::length, scaled_fin);
    s
}

/// The corridor without its fins.
pub fn without_fins(base: &Scenario) -> Scenario {
    scale_fins(base, 0.0)
}

/// Odometry noise standard deviations scaled by `factor`.
pub fn scale_noise(base: &Scenario, factor: f64) -> Scenario {
    let mut s = base.clone();
    s.robot.noise = s.robot.noise.scaled_variance(factor * factor);
    s
}

/// The corridor bent by `angle_rad` (counter-clockwise) at `x = at_m` on its axis: everything
/// beyond is rotated about `(at_m, 0)`, the long walls are split there, and the path follows.
pub fn bend(base: &Scenario, at_m: f64, angle_rad: f64) -> Scenario {
    let mut s = base.clone();
    let pivot = Point2::new(at_m, 0.0);
    let rot = Rotation2::new(angle_rad);
    let turn = |p: Point2<f64>| {
        if p.x > at_m {
            pivot + rot * (p - pivot)
        } else {
            p
        }
    };
    let mut walls = Vec::new();
    for w in &s.world.walls {
        let (lo, hi) = if w.a.x <= w.b.x {
            (w.a, w.b)
        } else {
            (w.b, w.a)
        };
        if lo.x < at_m && hi.x > at_m && (hi.y - lo.y).abs() < 1e-9 {
            let mid = Point2::new(at_m, lo.y);
            walls.push(Segment::new(lo, mid));
            walls.push(Segment::new(turn(Point2::new(at_m + 1e-9, lo.y)), turn(hi)));
        } else {
            walls.push(Segment::new(turn(w.a), turn(w.b)));
        }
    }
    s.world.walls = walls;
    s.world.beacons = s.world.beacons.iter().map(|&b| turn(b)).collect();
    let points = s.path.points().to_vec();
    let (start, end) = (points[0], points[points.len() - 1]);
    // Only a path that starts at the pivot and ends there once bent has no length; it is
    // left straight.
    if let Ok(path) = Polyline::new(vec![start, pivot, turn(end)]) {
        s.path = path;
    }
    s
}

/// `base` with its beacons respaced by `factor` over the same stretch along `x`: the first
/// and the last beacon (in `x`) stay, and `round((n − 1) / factor) + 1` beacons stand evenly
/// between them (at least two), `n` being the base's count. Their offsets across the corridor
/// (`y`) repeat the base's in `x` order with its shortest period (alternately left and right
/// on `paper`). Walls stay where they are, so in a scenario whose beacons sit in recesses
/// they leave them. With fewer than two beacons nothing changes.
pub fn respace_beacons(base: &Scenario, factor: f64) -> Scenario {
    let mut s = base.clone();
    let mut row = base.world.beacons.clone();
    if row.len() < 2 || !(factor.is_finite() && factor > 0.0) {
        return s;
    }
    row.sort_by(|a, b| a.x.total_cmp(&b.x));
    let (first, last) = (row[0].x, row[row.len() - 1].x);
    let gaps = ((row.len() - 1) as f64 / factor).round().max(1.0) as usize;
    let period = (1..row.len())
        .find(|&p| row.iter().enumerate().all(|(i, b)| b.y == row[i % p].y))
        .unwrap_or(row.len());
    s.world.beacons = (0..=gaps)
        .map(|k| {
            let x = first + (last - first) * k as f64 / gaps as f64;
            Point2::new(x, row[k % period].y)
        })
        .collect();
    s
}

/// Every beacon's distance along `x` from the start of the path scaled by `factor`: the
/// spacing and the extent of the beacon row change together.
pub fn stretch_beacons(base: &Scenario, factor: f64) -> Scenario {
    let origin = base.path.points()[0];
    let mut s = base.clone();
    for b in &mut s.world.beacons {
        b.x = origin.x + (b.x - origin.x) * factor;
    }
    s
}

/// The corridor's width scaled by `factor`: every wall's and beacon's offset across the
/// corridor (along `y`) from the start of the path.
pub fn scale_width(base: &Scenario, factor: f64) -> Scenario {
    let origin = base.path.points()[0];
    let mut s = base.clone();
    let across = |y: f64| origin.y + (y - origin.y) * factor;
    for w in &mut s.world.walls {
        w.a.y = across(w.a.y);
        w.b.y = across(w.b.y);
    }
    for b in &mut s.world.beacons {
        b.y = across(b.y);
    }
    s
}

/// A scenario file's wall `[x1, y1, x2, y2]` as a segment.
fn segment(w: &[f64; 4]) -> Segment {
    Segment::new(Point2::new(w[0], w[1]), Point2::new(w[2], w[3]))
}

/// The length of a scenario file's wall `[x1, y1, x2, y2]` (m).
fn file_wall_length(w: &[f64; 4]) -> f64 {
    (w[2] - w[0]).hypot(w[3] - w[1])
}

/// Whether any of a scenario file's walls (`[x1, y1, x2, y2]`) is a fin ([`is_fin_length`]).
pub fn has_fin_walls(walls: &[[f64; 4]]) -> bool {
    walls.iter().any(|w| is_fin_length(file_wall_length(w)))
}

/// A scenario file's walls (`[x1, y1, x2, y2]`) with the fins scaled by `factor` as
/// [`scale_fins`] scales them (removed below [`FIN_REMOVAL_FACTOR`]).
pub fn scale_fin_walls(walls: &[[f64; 4]], factor: f64) -> Vec<[f64; 4]> {
    fins_scaled(walls, factor, file_wall_length, |w, f| {
        let fin = scaled_fin(&segment(w), f);
        [w[0], w[1], fin.b.x, fin.b.y]
    })
}

/// Sets `robot`'s noise that grows with speed (`sigma_v_per_speed`,
/// `sigma_w_per_speed_deg_per_m`) to `base`'s times `factor`.
pub fn scale_speed_noise(robot: &mut RobotConfig, base: &RobotConfig, factor: f64) {
    robot.sigma_v_per_speed = base.sigma_v_per_speed * factor;
    robot.sigma_w_per_speed_deg_per_m = base.sigma_w_per_speed_deg_per_m * factor;
}

/// Sets `robot`'s noise that grows with time (`sigma_v_floor_m_per_s`,
/// `sigma_w_floor_deg_per_s`) to `base`'s times `factor`.
pub fn scale_floor_noise(robot: &mut RobotConfig, base: &RobotConfig, factor: f64) {
    robot.sigma_v_floor_m_per_s = base.sigma_v_floor_m_per_s * factor;
    robot.sigma_w_floor_deg_per_s = base.sigma_w_floor_deg_per_s * factor;
}

/// Sets `sensor`'s noise (`sigma_range_m`, `sigma_bearing_deg`) to `base`'s times `factor`.
pub fn scale_sensor_noise(sensor: &mut SensorConfig, base: &SensorConfig, factor: f64) {
    sensor.sigma_range_m = base.sigma_range_m * factor;
    sensor.sigma_bearing_deg = base.sigma_bearing_deg * factor;
}
