//! The viewpoint gate (`[filter] fuse_min_travel_m` and `fuse_min_turn_deg`): which
//! observations the filter fuses, the same in the closed loop and in the planner's prediction.

use tomslam::control::Script;
use tomslam::ekf::gate::{FusionGate, GateThreshold};
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::{PlanState, PriorMap, predict_sequence};
use tomslam::scenario::{FilterConfig, Scenario};
use tomslam::world::Observation;

fn gated(travel_m: f64) -> Scenario {
    let mut s = Scenario::corridor();
    s.filter.fuse_min_travel_m = travel_m;
    s
}

fn run(s: &Scenario, spec: &str, truth_noise_scale: f64) -> tomslam::mission::MissionLog {
    let options = RunOptions {
        seed: 4,
        truth_noise_scale,
        record_scans: true,
        record_returns: true,
        ..RunOptions::default()
    };
    run_mission(s, &mut Script::parse(spec, &s.actions).unwrap(), &options).unwrap()
}

/// The action indices of a script such as `fwd15*6,rotate`.
fn script_actions(s: &Scenario, spec: &str) -> Vec<usize> {
    spec.split(',')
        .flat_map(|item| {
            let (n, c) = item.split_once('*').unwrap_or((item, "1"));
            std::iter::repeat_n(s.action_index(n).unwrap(), c.parse().unwrap())
        })
        .collect()
}

fn obs(beacon: usize) -> Observation {
    Observation {
        beacon,
        range_m: 1.0,
        bearing_rad: 0.0,
    }
}

#[test]
fn gate_admits_a_beacon_again_after_the_travel() {
    let open = GateThreshold::of(&FilterConfig::default());
    assert!(open.is_open());
    let mut g = FusionGate::default();
    g.advance(&open, 1.0, 0.5, 1.0);
    assert_eq!(g.select(&open, &[obs(0), obs(0)]).len(), 2);
    assert_eq!(g, FusionGate::default(), "an open gate keeps no state");

    let t = GateThreshold::of(&FilterConfig {
        fuse_min_travel_m: 0.1,
        ..FilterConfig::default()
    });
    assert_eq!(t.travel_um, 100_000);
    let mut g = FusionGate::default();
    assert_eq!(
        g.select(&t, &[obs(2), obs(5)]).len(),
        2,
        "never fused: admitted"
    );
    assert_eq!(
        g.key(&t),
        vec![u64::MAX, u64::MAX, 0, u64::MAX, u64::MAX, 0]
    );
    // Backward driving counts too; 0.001 m a hundred times is exactly 0.1 m in whole
    // micrometres (not in floating point).
    for k in 1..=100 {
        assert!(
            g.select(&t, &[obs(2)]).is_empty(),
            "admitted after {} steps",
            k - 1
        );
        g.advance(&t, -0.01, 0.0, 0.1);
    }
    assert_eq!(g.key(&t)[2], 100_000);
    let scan = [obs(5), obs(7), obs(2)];
    let kept = g.select(&t, &scan);
    assert_eq!(
        kept.iter().map(|o| o.beacon).collect::<Vec<_>>(),
        vec![5, 7, 2]
    );
    assert_eq!(g.key(&t)[2], 0);
    // The key saturates at the threshold: further travel changes nothing the gate decides.
    let mut far = g.clone();
    g.advance(&t, 1.0, 0.0, 0.1);
    far.advance(&t, 1.0, 0.0, 0.5);
    assert_eq!(g.key(&t), far.key(&t));
}

/// A threshold under one period's travel at the slowest speed (0.01 m < 0.015 m) leaves every
/// run that only drives exactly as it was; standing still, the filter fuses each beacon once,
/// and the standing start that rotated on the spot before driving no longer pays.
#[test]
fn standing_still_earns_nothing_once_gated() {
    // `paper` carries this gate; `ungated` is the same scenario with the gate open.
    let gated = Scenario::paper();
    assert_eq!(gated.filter.fuse_min_travel_m, 0.01);
    assert_eq!(gated.filter.fuse_min_turn_deg, 0.0);
    let mut ungated = Scenario::paper();
    ungated.filter.fuse_min_travel_m = 0.0;
    for spec in ["fwd5*6", "fwd15*4,rotate,back10*2"] {
        let (a, b) = (run(&ungated, spec, 1.0), run(&gated, spec, 1.0));
        let p = |l: &tomslam::mission::MissionLog| l.steps.iter().map(|s| s.p).collect::<Vec<_>>();
        if spec.contains("rotate") {
            assert_ne!(p(&a), p(&b), "{spec}: the rotation re-observes nothing");
        } else {
            assert_eq!(p(&a), p(&b), "{spec}");
        }
    }
    let stand = run(&gated, "rotate,rotate", 1.0);
    let open = run(&ungated, "rotate,rotate", 1.0);
    let fused =
        |l: &tomslam::mission::MissionLog| l.scans.iter().map(|r| r.observed).sum::<usize>();
    let seen: std::collections::BTreeSet<usize> = stand
        .scans
        .iter()
        .flat_map(|r| r.returns.iter().map(|o| o.beacon))
        .collect();
    assert_eq!(fused(&stand), seen.len(), "each beacon fused once");
    assert!(fused(&open) > 20 * fused(&stand));
    let start = |l: &tomslam::mission::MissionLog| l.summary.max_p;
    let (drive, rotated) = (
        run(&gated, "fwd15*12", 1.0),
        run(&gated, "rotate,rotate,fwd15*12", 1.0),
    );
    let open_rotated = run(&ungated, "rotate,rotate,fwd15*12", 1.0);
    assert!(
        start(&open_rotated) < 0.5 * start(&drive),
        "the open gate's standing start"
    );
    // Gated, the rotations map the beacons behind the start once each, worth a few percent.
    assert!(
        start(&rotated) >= 0.9 * start(&drive),
        "{} vs {}",
        start(&rotated),
        start(&drive)
    );
}

/// The planner predicts the gated filter exactly: noise-free, the predicted p at every
/// decision step of a turn-back script is the filter's.
#[test]
fn prediction_runs_the_same_gate() {
    let s = gated(0.1);
    let spec = "fwd15*6,rotate,back10*3,rotate,fwd10*4,fwd15*5";
    let log = run(&s, spec, 0.0);
    let actions = script_actions(&s, spec);
    let start = PlanState::start(&s).unwrap();
    let predicted = predict_sequence(&s, &start, &actions, PriorMap::Scenario).unwrap();
    assert_eq!(predicted.len(), log.steps.len());
    let open =
        predict_sequence(&Scenario::corridor(), &start, &actions, PriorMap::Scenario).unwrap();
    for (k, (pp, step)) in predicted.iter().zip(&log.steps).enumerate() {
        assert!(
            (pp - step.p).abs() <= 1e-6 * step.p,
            "step {k}: predicted {pp} vs filter {}",
            step.p
        );
    }
    assert!(predicted.last() > open.last(), "fewer scans, larger p");
}

#[test]
fn bad_thresholds_name_their_field() {
    for (field, value) in [
        ("fuse_min_travel_m", "-0.1"),
        ("fuse_min_travel_m", "2000.0"),
        ("fuse_min_travel_m", "nan"),
        ("fuse_min_turn_deg", "-5.0"),
        ("fuse_min_turn_deg", "400.0"),
        ("fuse_min_turn_deg", "inf"),
    ] {
        let travel = if field == "fuse_min_travel_m" {
            ""
        } else {
            "fuse_min_travel_m = 0.01\n"
        };
        let text = format!("[filter]\n{travel}{field} = {value}\n");
        let err = Scenario::from_toml_str(&text).unwrap_err().to_string();
        assert!(err.contains(&format!("filter.{field}")), "{err}");
    }
    // A turn threshold without a travel threshold would gate nothing.
    let err = Scenario::from_toml_str("[filter]\nfuse_min_turn_deg = 30.0\n")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("filter.fuse_min_turn_deg") && err.contains("fuse_min_travel_m"),
        "{err}"
    );
}

fn gate(travel_m: f64, turn_deg: f64) -> GateThreshold {
    GateThreshold::of(&FilterConfig {
        fuse_min_travel_m: travel_m,
        fuse_min_turn_deg: turn_deg,
        ..FilterConfig::default()
    })
}

#[test]
fn gate_admits_a_beacon_again_after_the_turn() {
    let t = gate(0.1, 30.0);
    assert_eq!(t.turn_urad, 523_599);
    let mut g = FusionGate::default();
    assert_eq!(g.select(&t, &[obs(1)]).len(), 1);
    // Both senses of turn count; 5 deg/s for 0.1 s at a time.
    let step = 5f64.to_radians();
    let mut ticks = 0;
    while g.select(&t, &[obs(1)]).is_empty() {
        g.advance(&t, 0.0, if ticks % 2 == 0 { step } else { -step }, 0.1);
        ticks += 1;
        assert!(ticks < 100, "never admitted");
    }
    // 30 degrees at 0.5 degrees a tick: 60 ticks (rounding may add one).
    assert!((60..=61).contains(&ticks), "admitted after {ticks} ticks");
    // The key has travel and turn per beacon, each saturated at its threshold.
    let key = g.key(&t);
    assert_eq!(key.len(), 4);
    assert_eq!(&key[..2], &[u64::MAX, u64::MAX]);
    assert_eq!(&key[2..], &[0, 0]);
    let (mut a, mut b) = (g.clone(), g.clone());
    a.advance(&t, 0.0, 1.0, 1.0);
    b.advance(&t, 0.0, 1.0, 5.0);
    assert_eq!(a.key(&t), b.key(&t));
    assert_eq!(a.key(&t)[3], t.turn_urad);
    // Without a turn threshold turning counts for nothing and the key stays one per beacon.
    let plain = gate(0.1, 0.0);
    let mut g = FusionGate::default();
    g.select(&plain, &[obs(0)]);
    g.advance(&plain, 0.0, 10.0, 10.0);
    assert!(g.select(&plain, &[obs(0)]).is_empty());
    assert_eq!(g.key(&plain), vec![0]);
}

/// Turning on the spot with a travel gate alone fuses nothing after the first look, so the
/// heading variance grows with every turn; with the turn rule the beacons in view are fused
/// again every 30 degrees and p stays bounded.
#[test]
fn turning_on_the_spot_stays_bounded_with_the_turn_rule() {
    let with = |turn_deg: f64| {
        let mut s = Scenario::paper();
        s.filter.fuse_min_travel_m = 0.01;
        s.filter.fuse_min_turn_deg = turn_deg;
        s
    };
    // The heading variance after the turns.
    let p_after = |s: &Scenario, turns: usize| {
        let spec = format!("fwd15*4,rotate*{turns}");
        run(s, &spec, 1.0).steps.last().unwrap().pose_cov[5]
    };
    let (travel_only, turn_rule) = (with(0.0), with(30.0));
    let (a2, a10) = (p_after(&travel_only, 2), p_after(&travel_only, 10));
    let (b2, b10) = (p_after(&turn_rule, 2), p_after(&turn_rule, 10));
    // Measured: 1.1e-4 then 3.5e-4 with the travel gate alone, 6.1e-5 then 5.9e-5 with the
    // turn rule.
    assert!(
        a10 > 2.0 * a2,
        "travel gate alone: {a2} after 2 turns, {a10} after 10"
    );
    assert!(
        b10 < 1.2 * b2,
        "turn rule: {b2} after 2 turns, {b10} after 10"
    );
    // Driving alone, the turn rule changes almost nothing: steering turns are small.
    let drive = |s: &Scenario| run(s, "fwd15*6", 1.0).summary.max_p;
    let (d0, d1) = (drive(&travel_only), drive(&turn_rule));
    assert!((d1 - d0).abs() <= 0.05 * d0, "driving: {d0} vs {d1}");
}

/// The planner's prediction runs the turn rule as the filter does.
#[test]
fn prediction_runs_the_same_turn_rule() {
    let mut s = gated(0.1);
    s.filter.fuse_min_turn_deg = 30.0;
    let spec = "fwd15*6,rotate,back10*3,rotate,fwd10*4";
    let log = run(&s, spec, 0.0);
    let actions = script_actions(&s, spec);
    let start = PlanState::start(&s).unwrap();
    let predicted = predict_sequence(&s, &start, &actions, PriorMap::Scenario).unwrap();
    let plain = predict_sequence(&gated(0.1), &start, &actions, PriorMap::Scenario).unwrap();
    for (k, (pp, step)) in predicted.iter().zip(&log.steps).enumerate() {
        assert!(
            (pp - step.p).abs() <= 1e-6 * step.p,
            "step {k}: predicted {pp} vs filter {}",
            step.p
        );
    }
    assert!(
        predicted.last() < plain.last(),
        "the turns fuse more: smaller p"
    );
}
