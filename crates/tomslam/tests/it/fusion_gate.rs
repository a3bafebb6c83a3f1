//! The motion gate (`[filter] fuse_min_travel_m`, `fuse_min_turn_deg`): which scans the filter
//! fuses, the same in the closed loop and in the planner's prediction.

use tomslam::control::Script;
use tomslam::ekf::gate::{FusionGate, GateThresholds};
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::{PlanState, PriorMap, predict_sequence};
use tomslam::scenario::{FilterConfig, Scenario};

fn gated(travel_m: f64, turn_deg: f64) -> Scenario {
    let mut s = Scenario::corridor();
    s.filter.fuse_min_travel_m = travel_m;
    s.filter.fuse_min_turn_deg = turn_deg;
    s
}

fn run(s: &Scenario, spec: &str, truth_noise_scale: f64) -> tomslam::mission::MissionLog {
    let options = RunOptions {
        seed: 4,
        truth_noise_scale,
        record_scans: true,
        ..RunOptions::default()
    };
    run_mission(s, &mut Script::parse(spec, &s.actions).unwrap(), &options).unwrap()
}

#[test]
fn gate_counts_whole_micrometres_and_resets() {
    let open = GateThresholds::of(&FilterConfig::default());
    assert!(open.is_open());
    let mut g = FusionGate::default();
    g.advance(&open, 1.0, 1.0, 1.0);
    assert_eq!(g, FusionGate::default(), "an open gate keeps no state");
    assert!(g.due(&open));

    let travel = GateThresholds::of(&FilterConfig {
        fuse_min_travel_m: 0.1,
        ..FilterConfig::default()
    });
    assert_eq!(travel.travel_um, 100_000);
    // 0.001 m a hundred times is exactly 0.1 m in whole micrometres (not in floating point).
    let mut g = FusionGate::default();
    for k in 1..=100 {
        assert!(!g.due(&travel), "due after {} steps", k - 1);
        g.advance(&travel, -0.01, 0.3, 0.1);
    }
    assert!(g.due(&travel));
    // Turning alone never makes a scan due when only travel is gated.
    let mut spin = FusionGate::default();
    spin.advance(&travel, 0.0, 100.0, 1.0);
    assert!(!spin.due(&travel));
    g.fused();
    assert_eq!(g, FusionGate::default());

    let turn = GateThresholds::of(&FilterConfig {
        fuse_min_turn_deg: 10.0,
        fuse_min_travel_m: 0.5,
        ..FilterConfig::default()
    });
    spin.advance(&turn, 0.0, 0.0, 1.0);
    assert!(spin.due(&turn), "10° turned on the spot");
}

/// Standing still (rotating on the spot) with only travel gated, the filter fuses the scan at
/// t = 0 and nothing more; with the gate open it fuses every period, and ends more certain.
#[test]
fn standing_still_fuses_nothing_once_gated() {
    let open = run(&Scenario::corridor(), "rotate,rotate", 1.0);
    let stand = run(&gated(0.1, 0.0), "rotate,rotate", 1.0);
    assert_eq!(open.scans.len(), 1 + 720 / 3);
    assert_eq!(stand.scans.len(), 1);
    let (p_open, p_stand) = (open.steps.last().unwrap().p, stand.steps.last().unwrap().p);
    assert!(p_stand > 2.0 * p_open, "{p_stand} vs {p_open}");
}

/// Gated by 0.1 m and 10°, fused scans fall every 3 periods (0.9 s, 0.135 m) at 15 cm/s and
/// every 7 periods (2.1 s, 10.5°) while rotating at 5°/s, counted from the last fused scan
/// whatever action it fell in.
#[test]
fn gated_scans_fall_at_the_threshold() {
    let log = run(&gated(0.1, 10.0), "fwd15,rotate", 1.0);
    let times: Vec<f64> = log.scans.iter().map(|r| r.time_s).collect();
    let drive: Vec<f64> = times.iter().copied().filter(|&t| t <= 15.0).collect();
    let spin: Vec<f64> = times.iter().copied().filter(|&t| t > 15.0).collect();
    let gaps = |ts: &[f64]| ts.windows(2).map(|w| w[1] - w[0]).collect::<Vec<f64>>();
    assert_eq!(drive.len(), 1 + 16, "{drive:?}");
    assert!(
        gaps(&drive).iter().all(|g| (g - 0.9).abs() < 1e-9),
        "{drive:?}"
    );
    assert_eq!(spin.len(), 17, "{spin:?}");
    // The drive's last fused scan is at 14.4 s; its 0.09 m since then do not make a scan due.
    assert!((spin[0] - 17.1).abs() < 1e-9, "{spin:?}");
    assert!(
        gaps(&spin).iter().all(|g| (g - 2.1).abs() < 1e-9),
        "{spin:?}"
    );
}

/// The planner predicts the gated filter exactly: noise-free, the predicted p at every
/// decision step of a turn-back script is the filter's.
#[test]
fn prediction_runs_the_same_gate() {
    let s = gated(0.1, 10.0);
    let spec = "fwd15*6,rotate,back10*3,rotate,fwd10*4,fwd15*5";
    let log = run(&s, spec, 0.0);
    let actions: Vec<usize> = spec
        .split(',')
        .flat_map(|item| {
            let (n, c) = item.split_once('*').unwrap_or((item, "1"));
            std::iter::repeat_n(s.action_index(n).unwrap(), c.parse().unwrap())
        })
        .collect();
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
        ("fuse_min_turn_deg", "400.0"),
        ("fuse_min_travel_m", "nan"),
    ] {
        let text = format!("[filter]\n{field} = {value}\n");
        let err = Scenario::from_toml_str(&text).unwrap_err().to_string();
        assert!(err.contains(&format!("filter.{field}")), "{err}");
    }
}
