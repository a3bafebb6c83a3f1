//! Ground truth for the simulation (Section IV-C): the world (walls and beacons), the true
//! robot driven by the noisy unicycle model, and the noisy range-bearing beacon sensor.
//!
//! The filter in [`crate::ekf`] uses the same discrete motion model [`robot::unicycle`] and
//! the same noise parameters, so that a consistent filter is possible in principle; the
//! consistency tests (`tests/ekf_consistency.rs`) check that it is.

pub mod robot;
pub mod sensor;
pub mod world;

pub use robot::{MotionNoise, TrueRobot, unicycle};
pub use sensor::{Observation, SensorParams, scan};
pub use world::World;
