//! The SLAM back end of the closed loop: the EKF ([`crate::ekf`]) or the smoother
//! ([`crate::smoother`]), chosen by a scenario's `[filter] backend`, read the same way by the
//! loop, the controllers and the recordings.
//!
//! Both give the current pose estimate, the marginal covariance of the current pose (from
//! which the error bound `p` is computed) and the map. Controllers see an [`EkfSlam`]
//! ([`crate::control::DecisionContext::filter`]): the EKF itself, or for the smoother an EKF
//! built from the smoother's current estimate and joint (pose and landmarks) marginal
//! covariance ([`Smoother::to_ekf`]), so that the covariance planner predicts from the
//! smoother's belief with the EKF's own recursion.

use crate::ekf::{EkfSlam, Jacobians, LandmarkEstimate, ScanReport};
use crate::geometry::Pose2;
use crate::metric::ErrorMetric;
use crate::scenario::{Backend, Scenario};
use crate::smoother::{Smoother, SmootherConfig, SmootherError};
use crate::world::{Association, MotionNoise, Observation, SensorParams};
use nalgebra::{DMatrix, Matrix3};
use std::borrow::Cow;

/// A SLAM back end the closed loop drives scan by scan.
// One value per run, never stored in bulk: boxing either variant would only add an
// allocation to every clone of a running loop.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum SlamBackend {
    /// The EKF.
    Ekf(EkfSlam),
    /// The smoother.
    Smoother(Smoother),
}

/// An error of either back end.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BackendError {
    /// The EKF failed.
    #[error(transparent)]
    Ekf(#[from] crate::ekf::EkfError),
    /// The smoother failed.
    #[error(transparent)]
    Smoother(#[from] SmootherError),
}

impl SlamBackend {
    /// The back end `scenario` asks for, at the known pose `start` (covariance zero).
    pub fn for_scenario(scenario: &Scenario, start: Pose2) -> Self {
        match scenario.filter.backend {
            Backend::Ekf => {
                let mut ekf =
                    EkfSlam::with_jacobians(start, Matrix3::zeros(), scenario.filter.jacobians);
                if scenario.filter.jacobians == Jacobians::Ideal {
                    ekf.set_true_beacons(scenario.world.beacons.clone().into());
                }
                SlamBackend::Ekf(ekf)
            }
            Backend::Smoother => {
                SlamBackend::Smoother(Smoother::at_known_pose(start, SmootherConfig::default()))
            }
        }
    }

    /// Which back end this is.
    pub fn backend(&self) -> Backend {
        match self {
            SlamBackend::Ekf(_) => Backend::Ekf,
            SlamBackend::Smoother(_) => Backend::Smoother,
        }
    }

    /// Whether the back end linearises at the truth and needs it handed in (the ideal EKF).
    pub fn wants_truth(&self) -> bool {
        matches!(self, SlamBackend::Ekf(e) if e.jacobians() == Jacobians::Ideal)
    }

    /// Hands the true pose to the ideal EKF (ignored by every other back end).
    pub fn set_true_pose(&mut self, pose: Pose2) {
        if let SlamBackend::Ekf(e) = self {
            e.set_true_pose(pose);
        }
    }

    /// One prediction step of the commands `(v, ω)` held for `dt_s`.
    pub fn predict(&mut self, v_m_per_s: f64, w_rad_per_s: f64, dt_s: f64, noise: &MotionNoise) {
        match self {
            SlamBackend::Ekf(e) => e.predict(v_m_per_s, w_rad_per_s, dt_s, noise),
            SlamBackend::Smoother(s) => s.predict(v_m_per_s, w_rad_per_s, dt_s, noise),
        }
    }

    /// Fuses one scan's observations.
    ///
    /// # Errors
    /// The back end's error.
    pub fn update(
        &mut self,
        obs: &[Observation],
        sensor: &SensorParams,
        association: Association,
    ) -> Result<ScanReport, BackendError> {
        Ok(match self {
            SlamBackend::Ekf(e) => e.update(obs, sensor, association)?,
            SlamBackend::Smoother(s) => s.update(obs, sensor, association)?,
        })
    }

    /// The current pose estimate.
    pub fn pose(&self) -> Pose2 {
        match self {
            SlamBackend::Ekf(e) => e.pose(),
            SlamBackend::Smoother(s) => s.pose(),
        }
    }

    /// The marginal covariance of the current pose.
    pub fn pose_covariance(&self) -> Matrix3<f64> {
        match self {
            SlamBackend::Ekf(e) => e.pose_covariance(),
            SlamBackend::Smoother(s) => s.pose_covariance(),
        }
    }

    /// The error bound `p` under `metric`: of the EKF's `P`, or of the smoother's current
    /// pose marginal (its joint covariance only for [`ErrorMetric::MaxDiagFullCov`]).
    pub fn error_bound(&self, metric: ErrorMetric) -> f64 {
        match self {
            SlamBackend::Ekf(e) => metric.eval(e.covariance()),
            SlamBackend::Smoother(s) => match metric {
                ErrorMetric::MaxDiagFullCov => metric.eval(&s.covariance()),
                _ => metric.eval_pose(&s.pose_covariance()),
            },
        }
    }

    /// The variances to check for divergence: the diagonal of the EKF's `P`, or of the
    /// smoother's pose marginal.
    pub fn variances(&self) -> Vec<f64> {
        match self {
            SlamBackend::Ekf(e) => e.covariance().diagonal().iter().copied().collect(),
            SlamBackend::Smoother(s) => s.pose_covariance().diagonal().iter().copied().collect(),
        }
    }

    /// Number of mapped landmarks.
    pub fn landmark_count(&self) -> usize {
        match self {
            SlamBackend::Ekf(e) => e.landmark_count(),
            SlamBackend::Smoother(s) => s.landmark_count(),
        }
    }

    /// The mapped landmarks with their marginal covariances.
    pub fn landmarks(&self) -> Vec<LandmarkEstimate> {
        match self {
            SlamBackend::Ekf(e) => e.landmarks(),
            SlamBackend::Smoother(s) => s.landmarks(),
        }
    }

    /// The joint covariance of the current pose and the landmarks.
    pub fn covariance(&self) -> Cow<'_, DMatrix<f64>> {
        match self {
            SlamBackend::Ekf(e) => Cow::Borrowed(e.covariance()),
            SlamBackend::Smoother(s) => Cow::Owned(s.covariance()),
        }
    }

    /// The filter controllers read: the EKF itself, or an EKF with the smoother's estimate
    /// and joint marginal covariance and the Jacobians `jacobians`.
    ///
    /// # Errors
    /// [`BackendError::Smoother`] if the smoother's estimate cannot be handed over.
    pub fn filter(&self, jacobians: Jacobians) -> Result<Cow<'_, EkfSlam>, BackendError> {
        Ok(match self {
            SlamBackend::Ekf(e) => Cow::Borrowed(e),
            SlamBackend::Smoother(s) => Cow::Owned(s.to_ekf(jacobians)?),
        })
    }
}
