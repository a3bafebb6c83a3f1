//! A sampled continuation of a run: the closed loop of [`super::run_mission`] resumed from a
//! decision step's filter, with a fresh noise seed and a true world drawn from what the
//! filter knows, for planners that predict the filter along *noisy* futures.
//!
//! The noise-free prediction of [`crate::plan::PlanState::after`] runs the filter's equations
//! with zero innovations along the nominal path. In SLAM the realised trajectory's noise moves
//! the linearisation points, and on `paper` a turn back then earns about twice what the
//! noise-free prediction says (see [`crate::plan`]). A [`Continuation`] samples such a future
//! instead: the true beacons are the scenario's, the true robot is drawn from the filter's
//! belief given them, `N(x̂_r + P_rL P_LL⁻¹ (L − L̂), P_rr − P_rL P_LL⁻¹ P_Lr)`, and from there
//! the truth moves with the scenario's motion noise, the sensor draws its noise, and the
//! filter (a copy of the decision step's, same Jacobians, same
//! viewpoint gate) runs exactly as in the closed loop — the same `Loop` code. With the
//! smoother back end the decision step's filter is the EKF built from the smoother's estimate
//! and joint marginal covariance ([`crate::smoother::Smoother::to_ekf`]), and the
//! continuation runs that EKF.

use super::{Loop, MissionError, RunOptions, SlamBackend};
use crate::action::Heading;
use crate::control::Controller;
use crate::ekf::gate::FusionGate;
use crate::ekf::{EkfSlam, Jacobians};
use crate::geometry::{Pose2, wrap_angle};
use crate::scenario::Scenario;
use crate::sim::TrueRobot;
use nalgebra::{DVector, Matrix3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Where a [`Continuation`] starts: a decision step of a run, as a controller sees it.
#[derive(Clone, Debug)]
pub struct ResumePoint<'f> {
    /// The filter at the decision step (copied; its truth, if any, is not used).
    pub filter: &'f EkfSlam,
    /// The viewpoint gate's record.
    pub gate: &'f FusionGate,
    /// Ticks of `dt` since the mission start.
    pub tick: u64,
    /// Which way the robot faces.
    pub heading: Heading,
    /// Commanded distance to the destination (m).
    pub d_m: f64,
}

/// The true pose of a continuation: drawn from the filter's belief about the robot given the
/// true positions of the mapped beacons (the scenario's), `N(x̂_r + P_rL P_LL⁻¹ (L − L̂),
/// P_rr − P_rL P_LL⁻¹ P_Lr)`, with the draw's spread scaled by the truth's noise scale (0: the
/// conditional mean). Without mapped beacons, or where `P_LL` is not positive definite, the
/// estimate itself.
fn true_pose(scenario: &Scenario, ekf: &EkfSlam, options: &RunOptions) -> Pose2 {
    let est = ekf.pose();
    let labels = ekf.landmark_labels();
    let x = ekf.state();
    let p = ekf.covariance();
    let m = labels.len();
    if m == 0 {
        return est;
    }
    let mut err = DVector::zeros(2 * m);
    for (j, b) in labels.iter().enumerate() {
        let Some(b) = b.and_then(|b| scenario.world.beacons.get(b)) else {
            return est;
        };
        err[2 * j] = b.x - x[3 + 2 * j];
        err[2 * j + 1] = b.y - x[4 + 2 * j];
    }
    let p_ll = p.view((3, 3), (2 * m, 2 * m)).into_owned();
    let p_rl = p.view((0, 3), (3, 2 * m)).into_owned();
    let Some(chol) = p_ll.clone().cholesky() else {
        return est;
    };
    let mean = &p_rl * chol.solve(&err);
    let explained = &p_rl * chol.solve(&p_rl.transpose());
    let schur = Matrix3::from_fn(|i, j| {
        0.5 * (p[(i, j)] + p[(j, i)]) - 0.5 * (explained[(i, j)] + explained[(j, i)])
    });
    let mut offset = Vector3::new(mean[0], mean[1], mean[2]);
    let scale = options.truth_noise_scale.max(0.0).sqrt();
    if scale > 0.0
        && let Some(c) = schur.cholesky()
    {
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        rng.set_stream(3);
        let mut z = Vector3::zeros();
        for k in 0..3 {
            z[k] = rng.sample(StandardNormal);
        }
        offset += scale * (c.l() * z);
    }
    Pose2::new(
        est.x_m + offset[0],
        est.y_m + offset[1],
        wrap_angle(est.heading_rad + offset[2]),
    )
}

/// One sampled future of a run from a [`ResumePoint`]: step it action by action. A clone
/// continues with the same noise streams from where the original stands.
#[derive(Clone)]
pub struct Continuation<'a> {
    run: Loop<'a>,
}

impl<'a> Continuation<'a> {
    /// A continuation from `at` with the noise of `options.seed` (and its scales); the true
    /// beacons are the scenario's, the true robot is drawn from the filter's belief given them.
    pub fn new(scenario: &'a Scenario, options: &'a RunOptions, at: &ResumePoint<'_>) -> Self {
        let mut run = Loop::new(scenario, options);
        let mut ekf = at.filter.clone();
        ekf.clear_truth();
        if ekf.jacobians() == Jacobians::Ideal {
            ekf.set_true_beacons(scenario.world.beacons.clone().into());
        }
        let truth = true_pose(scenario, &ekf, options);
        run.robot = TrueRobot { pose: truth };
        run.slam = SlamBackend::Ekf(ekf);
        run.gate = at.gate.clone();
        run.tick = at.tick;
        run.heading = at.heading;
        run.d_commanded = at.d_m;
        Self { run }
    }

    /// A sampled future from the mission's start with the noise of `options.seed`: the run
    /// [`crate::mission::run_mission`] makes with these options, at its first decision step
    /// (the true robot at the start, the scan at `t = 0` fused).
    ///
    /// # Errors
    /// The filter's, if the first scan fails.
    pub fn start(scenario: &'a Scenario, options: &'a RunOptions) -> Result<Self, MissionError> {
        let mut run = Loop::new(scenario, options);
        run.scan()?;
        Ok(Self { run })
    }

    /// Runs `action` (an index into the scenario's actions; not checked against the heading)
    /// to its end; `Ok(false)` if the mission's time limit passed part way through it.
    pub fn step(&mut self, action: usize) -> Result<bool, MissionError> {
        self.run.execute(action)
    }

    /// The error bound `p` now (the scenario's metric).
    pub fn p(&self) -> f64 {
        self.run
            .scenario
            .task
            .metric
            .eval(&self.run.slam.covariance())
    }

    /// Commanded distance to the destination now (m).
    pub fn d_m(&self) -> f64 {
        self.run.d_commanded
    }

    /// Where the current leg's stop is reached (`d ≤ 0`) and another leg follows (a mission
    /// with waypoints), starts it as the closed loop does: `d` becomes its length less the
    /// overshoot of the drive that reached the stop. Returns the new leg, or `None` (and
    /// changes nothing) otherwise.
    pub fn next_leg(&mut self) -> Option<crate::scenario::Leg> {
        if self.run.d_commanded <= 1e-9 && self.run.leg_follows() {
            self.run.next_leg();
            Some(self.run.current_leg())
        } else {
            None
        }
    }

    /// The heading now.
    pub fn heading(&self) -> Heading {
        self.run.heading
    }

    /// Ticks of `dt` since the mission start.
    pub fn tick(&self) -> u64 {
        self.run.tick
    }

    /// The filter now: a continuation always runs an EKF (for a smoother back end, the EKF
    /// built from the smoother's estimate at the resume point).
    pub fn filter(&self) -> &EkfSlam {
        match &self.run.slam {
            SlamBackend::Ekf(e) => e,
            // Not reached: `new` puts an EKF in place.
            SlamBackend::Smoother(_) => {
                static NONE: std::sync::OnceLock<EkfSlam> = std::sync::OnceLock::new();
                NONE.get_or_init(|| EkfSlam::new(Pose2::new(0.0, 0.0, 0.0), Matrix3::zeros()))
            }
        }
    }

    /// The viewpoint gate now.
    pub fn gate(&self) -> &FusionGate {
        &self.run.gate
    }

    /// Simulated time now (s).
    pub fn time_s(&self) -> f64 {
        self.run.time_s()
    }

    /// Asks `controller` for the next action at this point with the closed loop's own
    /// decision step (the same context and checks): `Ok(Ok(action))`, `Ok(Err(reason))` if the
    /// controller stopped, an error if it answered an action that does not exist or that the
    /// heading does not allow.
    pub fn decide(
        &self,
        controller: &mut dyn Controller,
    ) -> Result<Result<usize, String>, MissionError> {
        self.run.decide(controller, &self.run.record())
    }
}
