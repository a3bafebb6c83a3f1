//! Covariance prediction along candidate actions with the filter's own
//! [`EkfSlam::predict`] / [`EkfSlam::update`] (no second copy of the equations).

use crate::action::Heading;
use crate::ekf::gate::{FusionGate, GateThreshold};
use crate::ekf::{CovarianceForm, EkfError, EkfSlam, Information};
use crate::geometry::Pose2;
use crate::mission::steer;
use crate::scenario::Scenario;
use crate::world::{Association, Observation, SensorParams, World};
use nalgebra::{Matrix3, Point2};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which beacons the prediction may assume it will observe.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PriorMap {
    /// Conservative (default): only the landmarks the filter has already mapped are predicted
    /// to be observed; a beacon the filter has not seen is never assumed. Fewer observations
    /// can only make the predicted covariance larger (in the Loewner order) than the one a
    /// filter that also maps new beacons would have.
    #[default]
    Mapped,
    /// Assume the scenario's beacons are known in position: a beacon not yet mapped is
    /// predicted to be observed (and initialised through the filter's normal update path) as
    /// soon as it is predicted visible. Results say when this is used.
    Scenario,
}

impl PriorMap {
    /// Short name for reports: `mapped` or `scenario`.
    pub fn as_str(self) -> &'static str {
        match self {
            PriorMap::Mapped => "mapped",
            PriorMap::Scenario => "scenario",
        }
    }
}

/// Which form of the filter's recursion [`PlanState::after_in`] evaluates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recursion {
    /// On the covariance `P`, as the filter runs.
    Covariance,
    /// On the information matrix `Y = P⁻¹`, where that applies.
    Information,
}

/// A [`PlanState`] with its information form computed once ([`PlanState::prepare`]).
#[derive(Clone, Debug)]
pub struct Prepared<'a> {
    state: &'a PlanState,
    information: Option<Information>,
}

impl Prepared<'_> {
    /// [`PlanState::after`] from the prepared state: the same prediction.
    pub fn after(
        &self,
        scenario: &Scenario,
        action: usize,
        prior: PriorMap,
    ) -> Result<PlanState, EkfError> {
        self.state
            .after_from(scenario, action, prior, self.information.clone())
    }
}

/// The form a prediction runs in, with the information matrix when it has one.
enum Form {
    Covariance,
    Information(Box<Information>),
}

/// The state at a decision node of the prediction: the filter (mean, covariance, map), the
/// distance to the destination, the heading and the absolute tick count (time `= tick · dt`;
/// the tick phase `tick mod scan_every` fixes when the next scans fall).
#[derive(Clone, Debug)]
pub struct PlanState {
    /// The (predicted) filter.
    pub filter: EkfSlam,
    /// Distance to the destination `d` (m, commanded, eq. 11).
    pub d_m: f64,
    /// Which way the robot faces.
    pub heading: Heading,
    /// Ticks of `dt` since the start of the mission.
    pub tick: u64,
    /// The viewpoint gate's odometry and per-beacon record ([`crate::ekf::gate`]; empty when
    /// the gate is open).
    pub gate: FusionGate,
}

/// Ticks between scans, `round(sensor.period_s / dt)` (at least 1), as in the closed loop.
pub fn scan_every(scenario: &Scenario) -> u64 {
    (scenario.sensor.period_s / scenario.robot.dt_s)
        .round()
        .max(1.0) as u64
}

/// Ticks an action lasts, `round(duration / dt)` (at least 1), as in the closed loop.
pub fn action_ticks(scenario: &Scenario, action: usize) -> u64 {
    (scenario.actions[action].duration_s / scenario.robot.dt_s)
        .round()
        .max(1.0) as u64
}

/// The pose on the path at distance `d_m` from the destination (arc length `d0 − d`, clamped
/// to the path), facing along the path or, facing the start, against it. This is where the
/// planner puts the robot mean after every predicted action (see the module doc).
pub fn nominal_pose(scenario: &Scenario, d_m: f64, heading: Heading) -> Pose2 {
    let s = (scenario.d0_m() - d_m).clamp(0.0, scenario.d0_m());
    let p = scenario.path.point_at(s);
    let dir = scenario.path.heading_at(s);
    let dir = match heading {
        Heading::TowardGoal => dir,
        Heading::TowardStart => dir + PI,
    };
    Pose2::new(p.x, p.y, dir)
}

/// Range and bearing of `point` from `pose` if the sensor detects it there: the predicate of
/// [`crate::sim::sensor::scan`], [`crate::world::detects`] (range ≤ max, |bearing| ≤ fov/2,
/// line of sight).
pub fn detect(
    world: &World,
    sensor: &SensorParams,
    pose: &Pose2,
    point: Point2<f64>,
) -> Option<(f64, f64)> {
    crate::world::detects(world, sensor, pose, point)
}

/// The noise-free scan the planner predicts from the filter's mean pose: every landmark the
/// filter has mapped whose mean the sensor would detect (and, with [`PriorMap::Scenario`],
/// every beacon not yet mapped, at its scenario position), in increasing beacon order like
/// [`crate::sim::sensor::scan`], each with `z = h(mean pose, landmark mean)` — zero
/// innovation, so the update leaves the mean where it is and changes only the covariance.
pub fn predicted_scan(scenario: &Scenario, filter: &EkfSlam, prior: PriorMap) -> Vec<Observation> {
    let mut out = Vec::new();
    ScanPredictor::new(scenario, prior).scan(scenario, filter, &mut out);
    out
}

/// [`predicted_scan`] with its buffers kept between scans: the candidates in beacon order
/// (rebuilt only when the filter maps a landmark) and a cheap conservative test that drops
/// the candidates plainly out of range or out of the field of view before [`detect`] is
/// asked (it only ever drops points `detect` would refuse, so the scan is the same).
struct ScanPredictor {
    prior: PriorMap,
    /// `(beacon, state index or none)`, sorted by beacon then state order.
    order: Vec<(usize, Option<usize>)>,
    /// The landmark count `order` was built for (`None`: not built yet).
    built_for: Option<usize>,
    /// Squared range beyond which a point is plainly out of range.
    far2: f64,
    /// `cos(fov/2)` less a margin: a point whose bearing cosine is below it is plainly
    /// outside the field of view (`None` when the field of view is the full circle).
    cos_half_fov: Option<f64>,
}

impl ScanPredictor {
    fn new(scenario: &Scenario, prior: PriorMap) -> Self {
        let sensor = &scenario.sensor;
        // Margins far above the rounding of `detect`'s norm and atan2 (about 1e-15).
        let far = sensor.max_range_m * (1.0 + 1e-9) + 1e-9;
        let half = 0.5 * sensor.fov_rad;
        Self {
            prior,
            order: Vec::new(),
            built_for: None,
            far2: far * far,
            cos_half_fov: (half < PI - 1e-6).then(|| half.cos() - 1e-9),
        }
    }

    fn rebuild(&mut self, scenario: &Scenario, labels: &[Option<usize>]) {
        self.order.clear();
        self.order.extend(
            labels
                .iter()
                .enumerate()
                .filter_map(|(j, b)| b.map(|b| (b, Some(j)))),
        );
        if self.prior == PriorMap::Scenario {
            for b in 0..scenario.world.beacons.len() {
                if !labels.contains(&Some(b)) {
                    self.order.push((b, None));
                }
            }
        }
        self.order.sort_unstable();
        self.built_for = Some(labels.len());
    }

    /// The predicted scan of `filter` into `out` (cleared first).
    fn scan(&mut self, scenario: &Scenario, filter: &EkfSlam, out: &mut Vec<Observation>) {
        out.clear();
        let labels = filter.landmark_labels();
        if self.built_for != Some(labels.len()) {
            self.rebuild(scenario, labels);
        }
        let pose = filter.pose();
        let x = filter.state();
        let (sin, cos) = pose.heading_rad.sin_cos();
        for &(beacon, j) in &self.order {
            let point = match j {
                Some(j) => Point2::new(x[3 + 2 * j], x[4 + 2 * j]),
                None => scenario.world.beacons[beacon],
            };
            let (dx, dy) = (point.x - pose.x_m, point.y - pose.y_m);
            let q = dx * dx + dy * dy;
            if q > self.far2 {
                continue;
            }
            if let Some(c) = self.cos_half_fov
                && dx * cos + dy * sin < c * q.sqrt()
            {
                continue;
            }
            if let Some((_, bearing_rad)) = detect(&scenario.world, &scenario.sensor, &pose, point)
            {
                // `z = h(pose, point)`: `detect`'s bearing is `h`'s, the same expression on the
                // same numbers; `h`'s range is the `hypot` of the same difference.
                out.push(Observation {
                    beacon,
                    range_m: dx.hypot(dy),
                    bearing_rad,
                });
            }
        }
    }
}

impl PlanState {
    /// The state at the start of a mission, as the closed loop has it before the first
    /// decision: the start pose known exactly (`P = 0`) and the scan at `t = 0` fused
    /// (predicted noise-free, so the beacons visible from the start are mapped at their
    /// scenario positions whatever `prior` says — the filter maps them at `t = 0` anyway).
    pub fn start(scenario: &Scenario) -> Result<Self, EkfError> {
        let pose = nominal_pose(scenario, scenario.d0_m(), Heading::TowardGoal);
        let mut filter = EkfSlam::with_jacobians(pose, Matrix3::zeros(), scenario.filter.jacobians);
        let mut gate = FusionGate::default();
        let scan = predicted_scan(scenario, &filter, PriorMap::Scenario);
        let obs = gate.select(&GateThreshold::of(&scenario.filter), &scan);
        filter.update(&obs, &scenario.sensor, scenario.association)?;
        Ok(Self {
            filter,
            d_m: scenario.d0_m(),
            heading: Heading::TowardGoal,
            tick: 0,
            gate,
        })
    }

    /// The state a controller sees at a decision step: the filter (its truth, if any,
    /// cleared — the prediction knows no truth, so an ideal EKF predicts at its estimate),
    /// `d`, the heading, the tick from the time and the viewpoint gate.
    pub fn at_decision(scenario: &Scenario, ctx: &crate::control::DecisionContext<'_>) -> Self {
        let mut filter = ctx.filter.clone();
        filter.clear_truth();
        Self {
            filter,
            d_m: ctx.d_m,
            heading: ctx.heading,
            tick: (ctx.time_s / scenario.robot.dt_s).round().max(0.0) as u64,
            gate: ctx.gate.clone(),
        }
    }

    /// The state of a sampled future ([`crate::mission::Continuation`]) as a prediction root:
    /// its filter (truth cleared, as in [`PlanState::at_decision`]), `d`, heading, tick and gate.
    pub fn of_continuation(c: &crate::mission::Continuation<'_>) -> Self {
        let mut filter = c.filter().clone();
        filter.clear_truth();
        Self {
            filter,
            d_m: c.d_m(),
            heading: c.heading(),
            tick: c.tick(),
            gate: c.gate().clone(),
        }
    }

    /// The error bound `p` of this state (the scenario's metric).
    pub fn p(&self, scenario: &Scenario) -> f64 {
        scenario.task.metric.eval(self.filter.covariance())
    }

    /// Time of this state (s).
    pub fn time_s(&self, scenario: &Scenario) -> f64 {
        self.tick as f64 * scenario.robot.dt_s
    }

    /// The state after `action` (an index into `scenario.actions`), predicted as the closed
    /// loop runs it with noise-free motion: per `dt` tick the filter predicts with the
    /// steering rate of [`steer`] on the mean while driving (the nominal rate while rotating),
    /// and every `scan_every` ticks (counting from the mission start, so the phase carries
    /// over) it fuses the observations of the [`predicted_scan`] that the scenario's
    /// viewpoint gate admits ([`crate::ekf::gate`], the same gate on the same velocities).
    /// At the end the robot mean is put on the path at the new `d` ([`nominal_pose`]), so
    /// that it depends on the decision node only.
    ///
    /// The action is not checked against the heading; the search and the controller only
    /// predict allowed actions.
    ///
    /// This is [`PlanState::after_per_tick`]'s recursion evaluated with fewer passes over
    /// the covariance, in information form ([`Recursion::Information`]) where that applies
    /// and in covariance form ([`Recursion::Covariance`]) otherwise; see
    /// [`PlanState::after_in`]. The mean, the steering, the gate and every observation are
    /// the same; the covariance equals the per-tick one up to rounding
    /// (`tests/it/plan_predict.rs`).
    pub fn after(
        &self,
        scenario: &Scenario,
        action: usize,
        prior: PriorMap,
    ) -> Result<PlanState, EkfError> {
        self.after_from(scenario, action, prior, self.information(scenario, false))
    }

    /// This state with its information form computed once (where it applies), for
    /// predicting several actions from it: [`Prepared::after`] is [`PlanState::after`]
    /// without the inversion of `P` that each call would repeat.
    pub fn prepare(&self, scenario: &Scenario) -> Prepared<'_> {
        Prepared {
            state: self,
            information: self.information(scenario, true),
        }
    }

    /// [`PlanState::after`] from the information form `information` of this state, if any.
    fn after_from(
        &self,
        scenario: &Scenario,
        action: usize,
        prior: PriorMap,
        information: Option<Information>,
    ) -> Result<PlanState, EkfError> {
        let mut form =
            information.map_or(Form::Covariance, |info| Form::Information(Box::new(info)));
        loop {
            // Only the information form gives up (`None`), and then the covariance form,
            // which always ends, predicts the action from the start.
            match self.run(scenario, action, prior, form)? {
                Some(next) => return Ok(next),
                None => form = Form::Covariance,
            }
        }
    }

    /// The information form of this state's filter where it applies (see
    /// [`PlanState::after_in`]): inverted now with `now`, else when first needed (one
    /// action: a rotation that fuses nothing needs no inversion).
    fn information(&self, scenario: &Scenario, now: bool) -> Option<Information> {
        if scenario.association != Association::KnownIdentity {
            return None;
        }
        if now {
            self.filter.information()
        } else {
            Some(self.filter.information_when_needed())
        }
    }

    /// [`PlanState::after`] in the form `recursion` says; `Ok(None)` if the information form
    /// does not apply: with nearest-neighbour association (which reads the covariance to
    /// associate), from a covariance that is not positive definite (the mission's start,
    /// where the pose is known exactly) or is badly conditioned (condition number past
    /// 1e7), or if an inversion on the way fails.
    ///
    /// * [`Recursion::Covariance`]: the predictions between two scans are composed
    ///   ([`EkfSlam::predict_steps`]: the robot block per tick as always, the robot–map block
    ///   once per scan), the lower triangle of `P` is mirrored once per action instead of once
    ///   per scan and per tick, each observation's covariance update is written in the
    ///   optimal-gain form `P − a·S⁻¹·aᵀ` (to which the filter's Joseph form reduces with the
    ///   gain it uses, in half the arithmetic). Equal to the per-tick recursion to about 1e-12
    ///   relative.
    /// * [`Recursion::Information`]: the same recursion on `Y = P⁻¹` (see
    ///   `crate::ekf`'s information form): an observation adds to a few entries of `Y`
    ///   instead of updating all of `P`, the prediction of a scan period is one rank-3
    ///   correction, and `P` is inverted once at each end of the action. Equal to the
    ///   per-tick recursion up to rounding amplified by the covariance's condition number
    ///   (held to 1e-9 relative).
    ///
    /// Both reuse the predicted scans' buffers.
    pub fn after_in(
        &self,
        scenario: &Scenario,
        action: usize,
        prior: PriorMap,
        recursion: Recursion,
    ) -> Result<Option<PlanState>, EkfError> {
        let form = match recursion {
            Recursion::Covariance => Form::Covariance,
            Recursion::Information => match self.information(scenario, false) {
                Some(info) => Form::Information(Box::new(info)),
                None => return Ok(None),
            },
        };
        self.run(scenario, action, prior, form)
    }

    /// The loop of [`PlanState::after_in`] in `form`.
    fn run(
        &self,
        scenario: &Scenario,
        action: usize,
        prior: PriorMap,
        mut form: Form,
    ) -> Result<Option<PlanState>, EkfError> {
        let a = &scenario.actions[action];
        let dt = scenario.robot.dt_s;
        let every = scan_every(scenario);
        let threshold = GateThreshold::of(&scenario.filter);
        let mut filter = self.filter.clone();
        let (v, w_nominal) = a.velocity();
        let rotation = a.is_rotation();
        let heading = self.heading;
        let mut tick = self.tick;
        let mut gate = self.gate.clone();
        let mut predictor = ScanPredictor::new(scenario, prior);
        let mut scan = Vec::new();
        let mut left = action_ticks(scenario, action);
        let noise = &scenario.robot.noise;
        let result = loop {
            if left == 0 {
                break Ok(());
            }
            // Ticks up to the next scan (or the end of the action).
            let k = (every - tick % every).min(left);
            let control = |pose: &Pose2| {
                let w = if rotation {
                    w_nominal
                } else {
                    steer(scenario, pose, heading)
                };
                gate.advance(&threshold, v, w, dt);
                (v, w, dt)
            };
            match &mut form {
                Form::Covariance => filter.predict_steps_with(k as usize, noise, control, false),
                Form::Information(info) => {
                    filter.predict_information(info, k as usize, noise, control);
                }
            }
            tick += k;
            left -= k;
            if tick.is_multiple_of(every) {
                predictor.scan(scenario, &filter, &mut scan);
                gate.retain_fused(&threshold, &mut scan);
                let fused = match &mut form {
                    Form::Covariance => filter
                        .update_upper(
                            &scan,
                            &scenario.sensor,
                            scenario.association,
                            CovarianceForm::OptimalGain,
                        )
                        .map(|_| true),
                    Form::Information(info) => {
                        filter.update_information(info, &scan, &scenario.sensor)
                    }
                };
                match fused {
                    Ok(true) => {}
                    Ok(false) => return Ok(None),
                    Err(e) => break Err(e),
                }
            }
        };
        // On an error the predicted filter is dropped, in either form.
        result?;
        match form {
            Form::Covariance => filter.mirror_covariance(),
            Form::Information(info) => {
                if !filter.set_information(*info) {
                    return Ok(None);
                }
            }
        }
        Ok(Some(self.arrived(scenario, a, filter, tick, gate)))
    }

    /// The state at the end of `a` from this one: `d` and the heading moved on, and the mean
    /// put on the path there ([`nominal_pose`]).
    fn arrived(
        &self,
        scenario: &Scenario,
        a: &crate::action::Action,
        mut filter: EkfSlam,
        tick: u64,
        gate: FusionGate,
    ) -> PlanState {
        let d_m = self.d_m + a.delta_d_m();
        let heading = a.heading_after(self.heading);
        filter.set_pose(nominal_pose(scenario, d_m, heading));
        PlanState {
            filter,
            d_m,
            heading,
            tick,
            gate,
        }
    }

    /// [`PlanState::after`] as the plain per-tick recursion: per tick one
    /// [`EkfSlam::predict`], per scan one [`predicted_scan`], [`FusionGate::select`] and
    /// [`EkfSlam::update`]. [`PlanState::after`] computes the same; this is its reference in
    /// the tests and the benchmarks.
    pub fn after_per_tick(
        &self,
        scenario: &Scenario,
        action: usize,
        prior: PriorMap,
    ) -> Result<PlanState, EkfError> {
        let a = &scenario.actions[action];
        let dt = scenario.robot.dt_s;
        let every = scan_every(scenario);
        let threshold = GateThreshold::of(&scenario.filter);
        let mut filter = self.filter.clone();
        let (v, w_nominal) = a.velocity();
        let mut tick = self.tick;
        let mut gate = self.gate.clone();
        for _ in 0..action_ticks(scenario, action) {
            let w = if a.is_rotation() {
                w_nominal
            } else {
                steer(scenario, &filter.pose(), self.heading)
            };
            filter.predict(v, w, dt, &scenario.robot.noise);
            gate.advance(&threshold, v, w, dt);
            tick += 1;
            if tick.is_multiple_of(every) {
                let scan = predicted_scan(scenario, &filter, prior);
                let obs = gate.select(&threshold, &scan);
                filter.update(&obs, &scenario.sensor, scenario.association)?;
            }
        }
        Ok(self.arrived(scenario, a, filter, tick, gate))
    }
}

/// The predicted error bound `p` at every decision step of an action sequence from `state`,
/// the first entry being `state`'s own `p` (so `actions.len() + 1` entries).
pub fn predict_sequence(
    scenario: &Scenario,
    state: &PlanState,
    actions: &[usize],
    prior: PriorMap,
) -> Result<Vec<f64>, EkfError> {
    let mut out = Vec::with_capacity(actions.len() + 1);
    out.push(state.p(scenario));
    let mut s = state.clone();
    for &a in actions {
        s = s.after(scenario, a, prior)?;
        out.push(s.p(scenario));
    }
    Ok(out)
}
