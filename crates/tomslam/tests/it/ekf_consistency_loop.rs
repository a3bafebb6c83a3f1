//! Time-resolved consistency of the filter in the real closed loop (EKF-SLAM):
//! the run-averaged NEES after every scan over `N = 50` seeded runs of `run_mission`, against
//! the per-epoch 95 % χ² band, for the pose (3 dof), position (2), heading (1) and three
//! landmarks (2), on three mission shapes — the default mission (the paper's heuristic), a
//! long slow exploration and a mission with several turn-backs — and for both filter
//! linearisations, plus an open corridor with coarse bearings where heading uncertainty is large. Power checks in both directions: a filter with process noise or sensor noise
//! ×0.5 or ×2 (in the filter only) must fail.
//!
//! Measured (seeds 1..=50; share of epochs in band and time mean, pose / position / heading;
//! an epoch counts while at least half of the runs are going):
//!
//! | mission | standard | first estimates |
//! |---|---|---|
//! | default (heuristic) | 98 % 2.83 / 100 % 1.88 / 96 % 0.83 | 87 % 2.60 / 94 % 1.66 / 73 % 0.71 (1500 s limit; 2 runs reach) |
//! | several turn-backs | 98 % 2.97 / 100 % 2.00 / 96 % 0.89 | 97 % 2.94 / 99 % 1.98 / 91 % 0.85 |
//! | long slow exploration, 200 runs | 94 % 3.14 / 90 % 2.16 / 99 % 1.02 | 97 % 3.11 / 99 % 2.11 / 99 % 0.97 |
//! | long slow exploration, seeds 1..=50 | 68 % 3.56 / 39 % 2.63 / 75 % 1.30 | 72 % 3.54 / 39 % 2.61 / 71 % 1.32 |
//! | long slow exploration, seeds 101..=150 | 99 % 3.09 / 99 % 2.11 / 98 % 0.91 | 99 % 3.09 / 100 % 2.07 / 91 % 0.85 |
//! | open corridor, coarse bearings | 93 % 3.31 / 92 % 2.34 / 86 % 1.18 | 92 % 3.23 / 92 % 2.23 / 95 % 1.07 |
//!
//! On the long exploration the first-estimates filter meets the 90 % target over 200 runs
//! and the standard one does not (position). Over 50 runs the verdict there depends on the
//! seeds: a run's error is correlated over the whole 306 s, and seeds 1..=50 hold six runs
//! whose time-mean pose NEES is 6.5–9; on 11 other disjoint blocks of 50 seeds both filters
//! are in band on 93–99.6 % of epochs. (An earlier reading of the seeds 1..=50 result blamed
//! the 180° field of view: narrowing what the filter fuses by 0.5–3° changes nothing, and a
//! narrower true field of view only draws other noise.)

use tomslam::control::{Controller, Hysteresis, Script};
use tomslam::progress::Silent;
use tomslam::scenario::{Jacobians, Scenario};
use tomslam::study::consistency::{
    Band, EstimatorNees, NeesEpoch, NeesOptions, NeesSeries, Quantity, Side, nees_band,
    nees_monte_carlo,
};
use tomslam::world::MotionNoise;

const RUNS: usize = 50;
/// Beacons near the start (x = 1 m), in the middle (10 m) and far out (16 m).
const BEACONS: [usize; 3] = [2, 8, 12];
/// 18 m forward at 10 cm/s without a revisit, a rotation, 9 m back: 306 s.
const LONG_EXPLORATION: &str = "fwd10*12,rotate,back10*6";
/// Forward and back twice before going on: 399 s.
const TURN_BACKS: &str = "fwd15*5,rotate,back15*2,rotate,fwd15*4,rotate,back15*2,rotate,fwd15*4";

fn options(runs: usize) -> NeesOptions {
    NeesOptions {
        runs,
        base_seed: 1,
        beacons: BEACONS.to_vec(),
        ..NeesOptions::default()
    }
}

/// Runs the NEES experiment with a script (`Some`) or the paper's heuristic (`None`) and
/// prints the verdicts.
fn measure(
    scenario: &Scenario,
    script: Option<&str>,
    jacobians: Jacobians,
    options: &NeesOptions,
) -> EstimatorNees {
    let make = || -> Box<dyn Controller> {
        match script {
            Some(spec) => Box::new(Script::parse(spec, &scenario.actions).unwrap()),
            None => Box::new(Hysteresis::paper(&scenario.actions).unwrap()),
        }
    };
    let t = std::time::Instant::now();
    let v = nees_monte_carlo(scenario, make, jacobians, options, &Silent).unwrap();
    eprintln!(
        "{} {jacobians}, Q x{}, R x{}: {} of {} runs reached ({:.1} s)",
        script.unwrap_or("heuristic"),
        options.filter_noise_scale,
        options.filter_sensor_noise_scale,
        v.reached,
        options.runs,
        t.elapsed().as_secs_f64()
    );
    for verdict in v.verdicts() {
        eprintln!(
            "  {:10} {:5} epochs, mean {:.3}, in band {:.1} % (above {:.1} %, below {:.1} %){}; longest out: {:?}",
            verdict.quantity.label(),
            verdict.epochs,
            verdict.time_mean,
            100.0 * verdict.share_in_band,
            100.0 * verdict.share_above,
            100.0 * verdict.share_below,
            if verdict.consistent {
                ""
            } else {
                " INCONSISTENT"
            },
            verdict
                .longest_excursions(2)
                .iter()
                .map(|e| format!("{:?} {:.0}–{:.0} s", e.side, e.from_s, e.to_s))
                .collect::<Vec<_>>()
        );
    }
    v
}

fn assert_consistent(v: &EstimatorNees, what: &str) {
    for verdict in v.verdicts() {
        assert!(
            verdict.consistent,
            "{what}: {} NEES inconsistent: mean {:.3} (band {:?}), {:.1} % of {} epochs in band, longest excursions {:?}",
            verdict.quantity.label(),
            verdict.time_mean,
            verdict.band,
            100.0 * verdict.share_in_band,
            verdict.epochs,
            verdict.longest_excursions(3)
        );
    }
}

fn pose(v: &EstimatorNees) -> tomslam::study::consistency::NeesVerdict {
    v.series_of(Quantity::Pose).unwrap().verdict()
}

#[test]
fn bands_match_the_chi2_quantiles() {
    for (runs, dof, low, high) in [
        (50, 3, 2.360, 3.716),
        (50, 2, 1.484, 2.591),
        (100, 3, 2.539, 3.499),
    ] {
        let b = nees_band(runs, dof).unwrap();
        assert!(
            (b.low - low).abs() < 1e-3 && (b.high - high).abs() < 1e-3,
            "N = {runs}, d = {dof}: {b:?}"
        );
    }
    assert!(nees_band(0, 3).is_none());
}

#[test]
fn verdicts_count_epochs_and_find_excursions() {
    let band = Band {
        low: 1.0,
        high: 2.0,
    };
    let means = [1.5, 2.5, 2.7, 1.5, 0.5, 1.2, 2.1, 1.4, 1.6, 1.9];
    let series = NeesSeries {
        quantity: Quantity::Position,
        dof: 2,
        runs: 10,
        band,
        epochs: means
            .iter()
            .enumerate()
            .map(|(k, &mean)| NeesEpoch {
                time_s: k as f64,
                runs: 10,
                mean,
                band,
            })
            .collect(),
    };
    let v = series.verdict();
    assert_eq!(v.epochs, 10);
    assert!((v.share_in_band - 0.6).abs() < 1e-12);
    assert!((v.share_above - 0.3).abs() < 1e-12);
    assert!((v.share_below - 0.1).abs() < 1e-12);
    assert!(!v.consistent, "60 % in band must fail");
    let sides: Vec<(Side, f64, f64, usize, f64)> = v
        .excursions
        .iter()
        .map(|e| (e.side, e.from_s, e.to_s, e.epochs, e.extreme))
        .collect();
    assert_eq!(
        sides,
        vec![
            (Side::Above, 1.0, 2.0, 2, 2.7),
            (Side::Below, 4.0, 4.0, 1, 0.5),
            (Side::Above, 6.0, 6.0, 1, 2.1)
        ]
    );
    assert_eq!(v.longest_excursions(1)[0].from_s, 1.0);
}

/// The paper's heuristic on the default corridor: consistent with the standard filter.
#[test]
fn default_mission_is_consistent_with_the_standard_filter() {
    let s = Scenario::corridor();
    let v = measure(&s, None, Jacobians::Standard, &options(RUNS));
    assert_eq!(v.reached, RUNS);
    assert_consistent(&v, "default mission, standard");
}

/// Several turn-backs: consistent with both linearisations.
#[test]
fn turn_backs_are_consistent_with_both_filters() {
    let s = Scenario::corridor();
    for jacobians in Jacobians::ALL {
        let v = measure(&s, Some(TURN_BACKS), jacobians, &options(RUNS));
        assert_consistent(&v, &format!("turn-backs, {jacobians}"));
    }
}

/// The ideal EKF, the reference of consistency: consistent on the turn-backs, and a filter
/// with its process noise halved or doubled is not.
#[test]
fn the_ideal_filter_is_consistent_on_the_turn_backs_and_fails_its_power_checks() {
    let s = Scenario::corridor();
    let v = measure(&s, Some(TURN_BACKS), Jacobians::Ideal, &options(RUNS));
    assert_consistent(&v, "turn-backs, ideal");
    for q in [0.5, 2.0] {
        let o = NeesOptions {
            filter_noise_scale: q,
            ..options(RUNS)
        };
        let p = pose(&measure(&s, Some(TURN_BACKS), Jacobians::Ideal, &o));
        assert!(
            !p.consistent,
            "power check: ideal with Q x{q} passed: {p:?}"
        );
    }
}

/// The four mis-tuned filters of the power checks: process noise ×0.5, ×2; sensor noise
/// ×0.5, ×2 (variances, filter only).
const MISTUNED: [(f64, f64); 4] = [(0.5, 1.0), (2.0, 1.0), (1.0, 0.5), (1.0, 2.0)];

/// Power check on the turn-backs mission, both linearisations: every mis-tuned filter fails the
/// pose test that the matched one passes.
#[test]
fn power_checks_fail_in_both_directions_on_the_turn_backs() {
    let s = Scenario::corridor();
    for jacobians in Jacobians::ALL {
        for (q, r) in MISTUNED {
            let o = NeesOptions {
                filter_noise_scale: q,
                filter_sensor_noise_scale: r,
                ..options(RUNS)
            };
            let v = measure(&s, Some(TURN_BACKS), jacobians, &o);
            let p = pose(&v);
            assert!(
                !p.consistent,
                "power check: {jacobians} with Q x{q}, R x{r} passed: {p:?}"
            );
        }
    }
}

/// Power check on the default mission with the standard filter, 25 runs and a 1500 s time
/// limit (with `R ×2` the heuristic rarely reaches the destination, and the runs would
/// otherwise go on to 6000 s).
#[test]
fn power_checks_fail_in_both_directions_on_the_default_mission() {
    let mut s = Scenario::corridor();
    s.task.time_limit_s = 1500.0;
    for (q, r) in MISTUNED {
        let o = NeesOptions {
            filter_noise_scale: q,
            filter_sensor_noise_scale: r,
            ..options(RUNS)
        };
        let v = measure(&s, None, Jacobians::Standard, &o);
        let p = pose(&v);
        assert!(
            !p.consistent,
            "power check: Q x{q}, R x{r} passed on the default mission: {p:?}"
        );
    }
}

/// Runs on the long exploration: more than elsewhere, because one block of 50 seeds is not
/// enough there (see the module docs).
const LONG_RUNS: usize = 200;

/// The target: on the long slow exploration the first-estimates filter is in band on
/// at least 90 % of epochs for the pose, position, heading and the three landmarks, over
/// 200 runs (seeds 1..=200, a band four times narrower than for 50 runs). Measured: pose
/// 97.4 % (mean 3.11), position 98.5 % (2.11), heading 99.2 % (0.97).
#[test]
fn long_exploration_is_consistent_with_first_estimates() {
    let s = Scenario::corridor();
    let v = measure(
        &s,
        Some(LONG_EXPLORATION),
        Jacobians::FirstEstimates,
        &options(LONG_RUNS),
    );
    assert_consistent(&v, "long exploration, first estimates");
}

/// The standard filter on the same 200 runs, reported as it is: pose in band on 93.5 % of
/// epochs (mean 3.14) but position only on 89.9 % (mean 2.16, above the band in the second
/// half of the forward drive). If a change moves these numbers, update them here and in the
/// module docs.
#[test]
fn long_exploration_standard_characterisation() {
    let s = Scenario::corridor();
    let v = measure(
        &s,
        Some(LONG_EXPLORATION),
        Jacobians::Standard,
        &options(LONG_RUNS),
    );
    let p = pose(&v);
    assert!(
        p.consistent && (3.0..3.3).contains(&p.time_mean),
        "standard long-exploration pose moved: {p:?}"
    );
    let position = v.series_of(Quantity::Position).unwrap().verdict();
    assert!(
        (0.8..0.9).contains(&position.share_in_band) && position.share_above > 0.05,
        "standard long-exploration position moved: {position:?}"
    );
}

/// Why 200 runs: the share of epochs in band over 50 runs depends strongly on which 50 seeds
/// they are, because a run's error is correlated over the whole mission. Seeds 1..=50 hold
/// several runs whose time-mean pose NEES is 6.5–9 (over-confident throughout), and neither
/// filter reaches 90 % on them; seeds 101..=150 are in band on 98–99 % with both.
#[test]
fn long_exploration_first_block_of_50_seeds_is_an_outlier() {
    let s = Scenario::corridor();
    let first = pose(&measure(
        &s,
        Some(LONG_EXPLORATION),
        Jacobians::FirstEstimates,
        &options(RUNS),
    ));
    assert!(!first.consistent && first.share_above > 0.2, "{first:?}");
    let later = NeesOptions {
        base_seed: 101,
        ..options(RUNS)
    };
    let v = measure(
        &s,
        Some(LONG_EXPLORATION),
        Jacobians::FirstEstimates,
        &later,
    );
    assert_consistent(&v, "long exploration, first estimates, seeds 101..=150");
}

/// Where the first-estimates Jacobians help: large heading uncertainty. In an open corridor
/// (no fins: every beacon is seen from up to 20 m), with 2° bearing noise, 10 cm range noise
/// and 5°/s per m/s of heading-rate noise, driving out 24.75 m and back and forth, the
/// standard EKF is over-confident in heading and the FEJ-EKF is consistent. Measured: standard
/// pose 92.8 % in band (mean 3.31), heading 86.2 % (1.18); first estimates pose 92.1 %
/// (3.23), position 91.8 % (2.23), heading 94.6 % (1.07).
#[test]
fn first_estimates_fix_the_heading_in_an_open_corridor_with_coarse_bearings() {
    let mut s = Scenario::corridor();
    s.world.walls.truncate(2);
    s.sensor.sigma_range_m = 0.1;
    s.sensor.sigma_bearing_rad = 2f64.to_radians();
    s.robot.noise = MotionNoise {
        v_floor_m_per_s: 0.005,
        v_per_speed: 0.1,
        w_floor_rad_per_s: 0.1f64.to_radians(),
        w_per_speed_rad_per_m: 5f64.to_radians(),
        w_per_rate: 0.05,
        ..MotionNoise::default()
    };
    let script = Some("fwd15*11,rotate,back15*4,rotate,fwd15*4,rotate,back15*4");
    let o = NeesOptions {
        beacons: Vec::new(),
        ..options(RUNS)
    };
    let standard = measure(&s, script, Jacobians::Standard, &o);
    let heading = standard.series_of(Quantity::Heading).unwrap().verdict();
    assert!(
        !heading.consistent && heading.share_above > 0.1,
        "standard heading: {heading:?}"
    );
    let fej = measure(&s, script, Jacobians::FirstEstimates, &o);
    assert_consistent(&fej, "open corridor, first estimates");
}

/// Characterisation: with the first-estimates Jacobians on the default mission the heading
/// is under-confident and the paper's heuristic, tuned on the standard filter, often settles
/// into a cycle of turn-backs short of the destination (1500 s time limit here, to bound the
/// run time).
#[test]
fn default_mission_first_estimates_characterisation() {
    let mut s = Scenario::corridor();
    s.task.time_limit_s = 1500.0;
    let v = measure(&s, None, Jacobians::FirstEstimates, &options(RUNS));
    let heading = v.series_of(Quantity::Heading).unwrap().verdict();
    assert!(
        heading.time_mean < 1.0 && heading.share_below > 0.1,
        "{heading:?}"
    );
    assert!(v.reached < RUNS, "every run reached the destination");
}
