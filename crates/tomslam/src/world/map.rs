//! The map: wall segments and an optional occupancy grid that block line of sight, and point
//! beacons the sensor detects.

use super::occupancy::OccupancyGrid;
use crate::geometry::Segment;
use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A planar world: walls and an optional occupancy grid (line-of-sight blockers) and beacons
/// (landmarks), all in metres in the world frame. A beacon's index in [`World::beacons`] is
/// its identity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// Wall segments.
    pub walls: Vec<Segment>,
    /// Beacon positions.
    pub beacons: Vec<Point2<f64>>,
    /// An occupancy grid ([`OccupancyGrid`]), read from the file `world.map` of a scenario.
    /// Shared, not copied, by the clones of a world; not serialised (a scenario names its map
    /// file), so a world read back from JSON has none.
    #[serde(skip)]
    pub grid: Option<Arc<OccupancyGrid>>,
}

impl World {
    /// The default corridor of the paper's example (Section IV-A): walls `y = ±1.5 m` from
    /// `x = −3 m` to `x = 29 m`, and 21 beacons uniformly spaced at `x = −2 + 1.5·k m`
    /// (`k = 0..20`), alternating `y = +1.2 m` (even `k`) and `y = −1.2 m` (odd `k`), each
    /// mounted in a recess between two short wall fins (door frames or pillars) on its side:
    /// a fin 0.75 m before the beacon (towards the start) reaching 0.55 m into the corridor,
    /// and a shallower one 0.75 m after it reaching 0.40 m.
    ///
    /// The fins are what make the corridor behave like the paper's: a robot facing the
    /// destination sees a beacon only from a few metres away, so every beacon is first mapped
    /// with the robot's error of the moment, and driving back over mapped beacons corrects
    /// those errors for good (through the filter's correlations) instead of leaving the map
    /// as it was. Without them every beacon is first seen 20 m away from the exactly known
    /// start, the error at a place is fixed by the geometry, and revisits barely help.
    /// The robot starts at `(0, 0)` facing `+x`; the destination is `(26, 0)`.
    pub fn corridor() -> Self {
        let mut walls = vec![
            Segment::new(Point2::new(-3.0, 1.5), Point2::new(29.0, 1.5)),
            Segment::new(Point2::new(-3.0, -1.5), Point2::new(29.0, -1.5)),
        ];
        let beacons: Vec<Point2<f64>> = (0..21)
            .map(|k| {
                let y = if k % 2 == 0 { 1.2 } else { -1.2 };
                Point2::new(-2.0 + 1.5 * k as f64, y)
            })
            .collect();
        for b in &beacons {
            let side = b.y.signum();
            walls.push(Segment::new(
                Point2::new(b.x - 0.75, 1.5 * side),
                Point2::new(b.x - 0.75, 0.95 * side),
            ));
            walls.push(Segment::new(
                Point2::new(b.x + 0.75, 1.5 * side),
                Point2::new(b.x + 0.75, 1.10 * side),
            ));
        }
        Self {
            walls,
            beacons,
            grid: None,
        }
    }

    /// Whether the straight line from `from` to `to` properly crosses no wall
    /// (see [`Segment::crosses`]: touching a wall's end point does not block) and, with a
    /// grid, passes through no occupied or unknown cell nor leaves the grid between the cells
    /// of its end points ([`OccupancyGrid::line_of_sight`]).
    pub fn visible(&self, from: Point2<f64>, to: Point2<f64>) -> bool {
        !self.walls.iter().any(|w| w.crosses(from, to))
            && self.grid.as_ref().is_none_or(|g| g.line_of_sight(from, to))
    }
}
