//! Ground truth for the simulation (Section IV-C): the true robot driven by the noisy unicycle
//! model and the noisy range-bearing beacon scan, both sampling the noise of the models in
//! [`crate::world`]. The filter in [`crate::ekf`] uses the same models and noise parameters, so
//! that a consistent filter is possible in principle; the consistency tests check that it is.

pub mod robot;
pub mod sensor;

pub use robot::TrueRobot;
pub use sensor::scan;
