//! The options of one closed-loop run beyond the scenario: noise seed and scales, records kept.

use crate::scenario::Scenario;
use serde::Serialize;

/// Options of one closed-loop run beyond the scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunOptions {
    /// Seed of the motion and sensor noise.
    pub seed: u64,
    /// Factor on the process-noise variance the *filter* assumes (1 = matched to the truth).
    pub filter_noise_scale: f64,
    /// Factor on the sensor-noise variance `R` the *filter* assumes (1 = matched to the
    /// truth). With the power checks of the consistency tests, a filter with `R` too small
    /// or too large must be caught.
    pub filter_sensor_noise_scale: f64,
    /// Factor on the variance of the *true* motion and sensor noise (1 = the scenario's noise,
    /// 0 = a noise-free world in which the filter still assumes the scenario's noise). With 0
    /// the estimate follows the truth exactly and the filter's covariance is the one a planner
    /// predicts for the same actions.
    pub truth_noise_scale: f64,
    /// Keep a record of every scan (needed for the pose-error figure; costs memory).
    pub record_scans: bool,
    /// Beacons whose landmark estimates every scan record carries (in
    /// [`ScanRecord::landmarks`]; only with `record_scans`). Default none.
    ///
    /// [`ScanRecord::landmarks`]: crate::mission::ScanRecord::landmarks
    pub record_beacons: Vec<usize>,
    /// Keep every scan's observations (range and bearing to each beacon seen) in
    /// [`ScanRecord::returns`] (only with `record_scans`; for recordings such as MCAP).
    /// Default off.
    ///
    /// [`ScanRecord::returns`]: crate::mission::ScanRecord::returns
    pub record_returns: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            filter_noise_scale: 1.0,
            filter_sensor_noise_scale: 1.0,
            truth_noise_scale: 1.0,
            record_scans: true,
            record_beacons: Vec::new(),
            record_returns: false,
        }
    }
}

impl RunOptions {
    /// The options of one simulated run with the noise of `seed`: the defaults or, when the
    /// run is `exported` (as an MCAP recording or a ROS 2 bag), recording everything
    /// ([`Self::recording_everything`]).
    pub fn simulate(scenario: &Scenario, seed: u64, exported: bool) -> Self {
        if exported {
            Self::recording_everything(scenario, seed)
        } else {
            Self {
                seed,
                ..Self::default()
            }
        }
    }

    /// The options of a run recorded for export (the MCAP recording and the ROS 2 bag): every
    /// scan, every beacon's estimate and every return, with the noise of `seed`.
    pub fn recording_everything(scenario: &Scenario, seed: u64) -> Self {
        Self {
            seed,
            record_scans: true,
            record_beacons: (0..scenario.world.beacons.len()).collect(),
            record_returns: true,
            ..Self::default()
        }
    }
}
