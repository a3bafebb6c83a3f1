//! The scans of the closed loop: the filter fuses a scan of the true world, its health is
//! checked and the scan recorded.

use super::{Loop, MAX_LANDMARKS, MissionError, ScanRecord, backend_error, pose_cov_entries};
use crate::ekf::LandmarkEstimate;
use crate::sim::scan;

impl<'a> Loop<'a> {
    /// One scan of the true world, fused by the filter (the observations the gate admits).
    pub(super) fn scan(&mut self) -> Result<(), MissionError> {
        let s = self.scenario;
        let time_s = self.time_s();
        let obs = scan(
            &s.world,
            &self.robot.pose,
            &self.truth_sensor,
            &mut self.sensor_rng,
        );
        let fused = self.gate.select(&self.gate_threshold, &obs);
        // For the ideal EKF (a simulation-only reference): the true pose at the scan.
        if self.slam.wants_truth() {
            self.slam.set_true_pose(self.robot.pose);
        }
        let report = self
            .slam
            .update(&fused, &self.filter_sensor, s.association)
            .map_err(|e| backend_error(time_s, e))?;
        if self.slam.landmark_count() > MAX_LANDMARKS {
            return Err(MissionError::TooManyLandmarks {
                time_s,
                count: self.slam.landmark_count(),
                limit: MAX_LANDMARKS,
            });
        }
        self.check_health()?;
        self.max_p_scan = self.max_p_scan.max(self.slam.error_bound(s.task.metric));
        if self.options.record_scans {
            self.scans.push(ScanRecord {
                time_s,
                truth: self.robot.pose,
                estimate: self.slam.pose(),
                pose_cov: pose_cov_entries(&self.slam.pose_covariance()),
                observed: report.observed,
                mean_nis: report.mean_nis,
                landmarks: self.recorded_landmarks(),
                returns: if self.options.record_returns {
                    obs
                } else {
                    Vec::new()
                },
            });
        }
        Ok(())
    }

    /// Fails if the covariance has a non-finite entry on its diagonal or in `P_rr`, or a negative
    /// variance: from then on nothing the filter reports would mean anything.
    pub(super) fn check_health(&self) -> Result<(), MissionError> {
        let p = self.slam.variances();
        let bad = |what: String| MissionError::FilterDiverged {
            time_s: self.time_s(),
            what,
        };
        if let Some((i, v)) = p
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(bad(format!("variance P[{i},{i}] = {v}")));
        }
        if self.slam.pose_covariance().iter().any(|x| !x.is_finite()) {
            return Err(bad(
                "the pose covariance P_rr has a non-finite entry".to_owned()
            ));
        }
        if !self.slam.pose().to_vector().iter().all(|x| x.is_finite()) {
            return Err(bad("the pose estimate is not finite".to_owned()));
        }
        Ok(())
    }

    /// The landmarks [`RunOptions::record_beacons`] asks for.
    ///
    /// [`RunOptions::record_beacons`]: crate::mission::RunOptions::record_beacons
    fn recorded_landmarks(&self) -> Vec<LandmarkEstimate> {
        let wanted = &self.options.record_beacons;
        if wanted.is_empty() {
            return Vec::new();
        }
        self.slam
            .landmarks()
            .into_iter()
            .filter(|l| l.beacon.is_some_and(|b| wanted.contains(&b)))
            .collect()
    }
}
