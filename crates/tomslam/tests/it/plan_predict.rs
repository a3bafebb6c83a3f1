//! The planner's fast prediction is the filter's own recursion: `EkfSlam::predict_steps`
//! against per-tick `EkfSlam::predict` (standard, first-estimates and ideal Jacobians),
//! `PlanState::after` in covariance and in information form against the plain per-tick
//! `PlanState::after_per_tick` (standard and first-estimates Jacobians, with and without the
//! viewpoint gate, with landmarks initialised part way through an action), where the
//! information form declines, and the predicted scan against the sensor's predicate applied
//! to every candidate.

use nalgebra::{DMatrix, Matrix3, Point2};
use tomslam::ekf::EkfSlam;
use tomslam::geometry::Pose2;
use tomslam::plan::{PlanState, PriorMap, Recursion, detect, predicted_scan};
use tomslam::scenario::{Jacobians, Scenario};
use tomslam::world::{Observation, observation};

/// `max |a − b| / max |b|`.
fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).amax() / b.amax()
}

fn names(s: &Scenario, spec: &str) -> Vec<usize> {
    spec.split(',')
        .flat_map(|item| {
            let (n, c) = item.split_once('*').unwrap_or((item, "1"));
            std::iter::repeat_n(s.action_index(n).unwrap(), c.parse().unwrap())
        })
        .collect()
}

/// A filter with a few landmarks mapped and correlated with the robot.
fn mapped_filter(jacobians: Jacobians) -> EkfSlam {
    let s = Scenario::paper();
    let cov = Matrix3::new(1e-4, 2e-5, 0.0, 2e-5, 3e-4, 1e-5, 0.0, 1e-5, 2e-4);
    let mut f = EkfSlam::with_jacobians(Pose2::new(0.5, 0.1, 0.2), cov, jacobians);
    for k in 0..4 {
        f.predict(0.1, 0.02, 0.1, &s.robot.noise);
        let pose = f.pose();
        let obs: Vec<Observation> = (0..3 + k)
            .map(|b| {
                let z = observation(&pose, &s.world.beacons[b + 1]);
                Observation {
                    beacon: b + 1,
                    range_m: z[0] + 0.01,
                    bearing_rad: z[1] - 0.004,
                }
            })
            .collect();
        f.update(&obs, &s.sensor, s.association).unwrap();
    }
    assert!(f.landmark_count() >= 5);
    f
}

#[test]
fn predict_steps_is_the_per_tick_prediction() {
    let noise = Scenario::paper().robot.noise;
    let steps: Vec<(f64, f64, f64)> = (0..12)
        .map(|k| (0.15 - 0.01 * k as f64, 0.05 * (k as f64 - 5.0), 0.1))
        .collect();
    for jacobians in [
        Jacobians::Standard,
        Jacobians::FirstEstimates,
        Jacobians::Ideal,
    ] {
        let mut start = mapped_filter(jacobians);
        // The ideal EKF linearises the motion at a true pose it is given (kept for every step).
        start.set_true_pose(Pose2::new(0.9, 0.05, 0.25));
        for count in [1, 3, steps.len()] {
            let mut per_tick = start.clone();
            for &(v, w, dt) in &steps[..count] {
                per_tick.predict(v, w, dt, &noise);
            }
            let mut composed = start.clone();
            composed.predict_steps(&steps[..count], &noise);
            // The mean and the robot block are evaluated exactly as per tick.
            assert_eq!(composed.state(), per_tick.state(), "{jacobians:?}");
            assert_eq!(composed.pose_covariance(), per_tick.pose_covariance());
            let (p, q) = (composed.covariance(), per_tick.covariance());
            assert_eq!(p, &p.transpose(), "symmetric");
            let d = rel_diff(p, q);
            assert!(d <= 1e-12, "{jacobians:?}, {count} steps: {d:e}");
            // The prediction did move the robot-map block (the check is not vacuous).
            assert!(rel_diff(start.covariance(), q) > 1e-3);
            // Then an update sees the same filter.
            let pose = per_tick.pose();
            let s = Scenario::paper();
            let z = observation(&pose, &Point2::new(4.0, 1.2));
            let obs = [Observation {
                beacon: 4,
                range_m: z[0],
                bearing_rad: z[1],
            }];
            per_tick.update(&obs, &s.sensor, s.association).unwrap();
            composed.update(&obs, &s.sensor, s.association).unwrap();
            assert!(rel_diff(composed.covariance(), per_tick.covariance()) <= 1e-12);
        }
    }
}

/// `after` in both forms against `after_per_tick` from the same state at every step of
/// `spec`: the same mean (bit for bit), map, gate and tick; the whole covariance to 1e-12
/// relative in covariance form and to 1e-9 in information form (two inversions of `P` on the
/// way, whose rounding the condition number amplifies); `after` is one of the two. Returns
/// how many landmarks were initialised inside the actions and how many actions the
/// information form predicted.
fn check_after(s: &Scenario, spec: &str, prior: PriorMap) -> (usize, usize) {
    let mut state = PlanState::start(s).unwrap();
    let (mut initialised, mut informed) = (0, 0);
    for a in names(s, spec) {
        let plain = state.after_per_tick(s, a, prior).unwrap();
        let what = format!(
            "{} {:?} {prior:?} {}",
            s.name, s.filter.jacobians, s.actions[a].name
        );
        let covariance = state.after_in(s, a, prior, Recursion::Covariance).unwrap();
        let information = state.after_in(s, a, prior, Recursion::Information).unwrap();
        let after = state.after(s, a, prior).unwrap();
        let covariance = covariance.expect("the covariance form always predicts");
        for (fast, tol) in [(Some(&covariance), 1e-12), (information.as_ref(), 1e-9)] {
            let Some(fast) = fast else { continue };
            assert_eq!(fast.filter.state(), plain.filter.state(), "{what}");
            assert_eq!(
                fast.filter.landmark_labels(),
                plain.filter.landmark_labels(),
                "{what}"
            );
            assert_eq!(fast.gate, plain.gate, "{what}");
            assert_eq!((fast.tick, fast.d_m), (plain.tick, plain.d_m), "{what}");
            assert_eq!(fast.heading, plain.heading, "{what}");
            let (p, q) = (fast.filter.covariance(), plain.filter.covariance());
            assert_eq!(p, &p.transpose(), "{what}: symmetric");
            let d = rel_diff(p, q);
            assert!(d <= tol, "{what}: {d:e} > {tol:e}");
        }
        let chosen = information.as_ref().unwrap_or(&covariance);
        assert_eq!(
            after.filter.covariance(),
            chosen.filter.covariance(),
            "{what}"
        );
        informed += usize::from(information.is_some());
        initialised += plain.filter.landmark_count() - state.filter.landmark_count();
        state = plain;
    }
    (initialised, informed)
}

#[test]
fn after_is_the_per_tick_recursion() {
    // A rotation, driving back and forth, speeds that do not divide the scan period.
    let spec = "fwd15*2,fwd7.5,fwd5,rotate,back10,back15,rotate,fwd10*2";
    for jacobians in [Jacobians::Standard, Jacobians::FirstEstimates] {
        for mut s in [Scenario::paper(), Scenario::corridor()] {
            s.filter.jacobians = jacobians;
            let actions = names(&s, spec).len();
            let (new, informed) = check_after(&s, spec, PriorMap::Scenario);
            // The prior map initialises beacons mid-action through the update.
            assert!(new >= 3, "{} {jacobians:?}: {new}", s.name);
            // The information form predicted every action but the first (from the start,
            // where the pose is known exactly and the covariance is singular).
            assert_eq!(informed, actions - 1, "{} {jacobians:?}", s.name);
            let (_, informed) = check_after(&s, spec, PriorMap::Mapped);
            assert_eq!(informed, actions - 1, "{} {jacobians:?}", s.name);
        }
    }
    // The paper scenario's viewpoint gate is on: it recorded fused beacons.
    let s = Scenario::paper();
    assert!(s.filter.fuse_min_travel_m > 0.0);
    let st = PlanState::start(&s).unwrap();
    let st = st
        .after(&s, names(&s, "fwd5")[0], PriorMap::Scenario)
        .unwrap();
    assert!(st.gate.last_fused.iter().flatten().count() >= 3);
}

/// The information form declines where it does not apply, and `after` then predicts in
/// covariance form: from the start (the pose known exactly, a singular covariance), with
/// nearest-neighbour association (which reads the covariance to associate) and from a
/// covariance past its condition limit.
#[test]
fn the_information_form_declines_where_it_does_not_apply() {
    let s = Scenario::paper();
    let fwd = names(&s, "fwd15")[0];
    let start = PlanState::start(&s).unwrap();
    let informed = |s: &Scenario, st: &PlanState| {
        st.after_in(s, fwd, PriorMap::Scenario, Recursion::Information)
            .unwrap()
            .is_some()
    };
    assert!(!informed(&s, &start));
    let next = start.after(&s, fwd, PriorMap::Scenario).unwrap();
    assert!(informed(&s, &next));
    let mut nn = s.clone();
    nn.association = tomslam::world::Association::NearestNeighbour { gate_chi2: 13.8 };
    assert!(!informed(&nn, &next));
    let after = next.after(&nn, fwd, PriorMap::Scenario).unwrap();
    let covariance = next
        .after_in(&nn, fwd, PriorMap::Scenario, Recursion::Covariance)
        .unwrap()
        .unwrap();
    assert_eq!(after.filter.covariance(), covariance.filter.covariance());
    // Past its condition limit the information form declines too: a heading variance 1e-10
    // against position variances 1e-2 (condition 1e8), where 1e-3 (condition 10) is used.
    let with_pose_cov = |heading_var: f64| {
        let mut st = next.clone();
        let cov = Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-2, 1e-2, heading_var));
        st.filter = EkfSlam::with_jacobians(next.filter.pose(), cov, s.filter.jacobians);
        st
    };
    assert!(informed(&s, &with_pose_cov(1e-3)));
    assert!(!informed(&s, &with_pose_cov(1e-10)));
}

/// The predicted scan is `detect` applied to every mapped landmark and (prior map) every
/// unmapped beacon, in beacon order, with `z = h(pose, point)`; its quick pre-test drops
/// nothing `detect` keeps, also with beacons right on the edge of the field of view.
#[test]
fn predicted_scan_is_detect_in_beacon_order() {
    for s in [Scenario::paper(), Scenario::corridor()] {
        let start = PlanState::start(&s).unwrap();
        let mut mid = start.clone();
        for a in names(&s, "fwd15*3") {
            mid = mid.after(&s, a, PriorMap::Scenario).unwrap();
        }
        let mut seen = 0;
        for filter in [start.filter, mid.filter] {
            for prior in [PriorMap::Mapped, PriorMap::Scenario] {
                // Beacon x positions put beacons exactly abeam (bearing ±90°).
                let xs = (0..60)
                    .map(|k| -1.0 + 0.47 * k as f64)
                    .chain([1.0, 2.5, 4.0]);
                for x in xs {
                    for (y, h) in [(0.0, 0.0), (0.3, 0.4), (-0.2, -2.9), (0.0, 3.0), (0.1, 1.5)] {
                        let mut f = filter.clone();
                        f.set_pose(Pose2::new(x, y, h));
                        let got = predicted_scan(&s, &f, prior);
                        let want = reference_scan(&s, &f, prior);
                        assert_eq!(got, want, "{} at ({x}, {y}, {h})", s.name);
                        seen += got.len();
                    }
                }
            }
        }
        assert!(seen > 500, "{}: {seen}", s.name);
    }
}

fn reference_scan(s: &Scenario, f: &EkfSlam, prior: PriorMap) -> Vec<Observation> {
    let pose = f.pose();
    let x = f.state();
    let labels = f.landmark_labels();
    let mut cands: Vec<(usize, Option<usize>, Point2<f64>)> = labels
        .iter()
        .enumerate()
        .filter_map(|(j, b)| b.map(|b| (b, Some(j), Point2::new(x[3 + 2 * j], x[4 + 2 * j]))))
        .collect();
    if prior == PriorMap::Scenario {
        for (b, &p) in s.world.beacons.iter().enumerate() {
            if !labels.contains(&Some(b)) {
                cands.push((b, None, p));
            }
        }
    }
    cands.sort_by_key(|c| (c.0, c.1));
    cands
        .into_iter()
        .filter(|c| detect(&s.world, &s.sensor, &pose, c.2).is_some())
        .map(|(beacon, _, p)| {
            let z = observation(&pose, &p);
            Observation {
                beacon,
                range_m: z[0],
                bearing_rad: z[1],
            }
        })
        .collect()
}
