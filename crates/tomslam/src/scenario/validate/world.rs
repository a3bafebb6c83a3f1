//! Validation of `[world]`: the walls, the beacons and the occupancy-grid map.

use super::checks::{count, finite_point, invalid};
use crate::geometry::Segment;
use crate::scenario::config::ScenarioConfig;
use crate::scenario::{ScenarioError, embedded};
use crate::world::World;

/// `[world]`: finite wall ends and beacons, at least one beacon.
pub(super) fn world(c: &ScenarioConfig) -> Result<World, ScenarioError> {
    count(
        "world.walls",
        c.world.walls.len(),
        crate::scenario::MAX_WALLS,
        "walls",
    )?;
    count(
        "world.beacons",
        c.world.beacons.len(),
        crate::scenario::MAX_BEACONS,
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
        Some(path) => Some(std::sync::Arc::new(embedded::load_map(path)?)),
    };
    Ok(World {
        walls,
        beacons,
        grid,
    })
}
