//! The world as both the simulator and the filter model it (Sections II-A and IV): the map of
//! walls, occupancy grid and beacons, the robot's motion model with its velocity noise (eq. 1), and the
//! range-bearing sensor model (eq. 3).
//!
//! These models sit below [`crate::sim`] (the ground truth, which samples their noise) and
//! [`crate::ekf`] (the filter, which linearises them): the filter never depends on the
//! simulator.

mod grid;
pub mod map;
pub mod map_server;
pub mod motion;
pub mod occupancy;
pub mod route;
pub mod sensor;

pub use map::World;
pub use motion::{MotionNoise, motion_jacobians, unicycle};
pub use occupancy::{Cell, MapError, MapFrame, OccupancyGrid};
pub use route::{Clearance, PathError, plan_path};
pub use sensor::{
    Association, Observation, SensorParams, detects, inverse_observation,
    inverse_observation_jacobians, observation, observation_jacobians,
};
