//! Qualitative behaviour of the default scenario through the real closed loop (Section IV-A):
//! the error bound `p = max diag P_rr` grows while driving forward, faster per 15 s action at
//! higher speed, reaches `δ = 0.015` before the 26 m destination at 15 cm/s (so the mission
//! cannot be driven straight at full speed), falls after rotating and driving back over the
//! mapped beacons, and — what makes the paper's p-only model meaningful — stays lower on the
//! next advance: revisits improve the map for good.

use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::scenario::Scenario;

fn trace(script: &str, seed: u64) -> Vec<f64> {
    let s = Scenario::corridor();
    let mut c = Script::parse(script, &s.actions).unwrap();
    let log = run_mission(
        &s,
        &mut c,
        &RunOptions {
            seed,
            record_scans: false,
            ..RunOptions::default()
        },
    )
    .unwrap();
    log.steps.iter().map(|r| r.p).collect()
}

#[test]
fn p_grows_steadily_and_faster_at_higher_speed() {
    for seed in 1..=3 {
        // 10 actions of fwd15 stay inside the corridor (22.5 m).
        let slow = trace("fwd5*10", seed);
        let fast = trace("fwd15*10", seed);
        eprintln!("seed {seed}: p at 5 cm/s {slow:.5?}\n         p at 15 cm/s {fast:.5?}");
        for t in [&slow, &fast] {
            // Near the start p is of order 1e-5 and wobbles as the first beacons come into
            // view; beyond that it never falls while driving forward.
            for w in t.windows(2) {
                assert!(
                    w[1] >= 0.95 * w[0] - 2e-5,
                    "p fell while driving forward: {t:?}"
                );
            }
            assert!(t[10] > 2.0 * t[1], "p does not grow: {t:?}");
        }
        for k in 2..=10 {
            assert!(
                fast[k] - fast[k - 1] > slow[k] - slow[k - 1],
                "seed {seed}, action {k}: growth at 15 cm/s not above 5 cm/s"
            );
        }
    }
}

#[test]
fn p_reaches_delta_before_the_destination_then_falls_after_turning_back() {
    const DELTA: f64 = 0.015;
    for seed in 1..=3 {
        let p = trace("fwd15*11,rotate,back15*6", seed);
        let first_over = p.iter().position(|&x| x > DELTA);
        eprintln!("seed {seed}: {p:.5?}");
        // Above δ within 11 actions (24.75 m of the 26 m).
        let k = first_over.unwrap_or_else(|| panic!("seed {seed}: p stayed below δ: {p:?}"));
        assert!(k <= 11, "seed {seed}: {p:?}");
        let at_turn = p[11];
        let after_turn = p[12];
        assert!(
            after_turn <= at_turn * 1.02,
            "seed {seed}: rotation raised p: {p:?}"
        );
        let back = &p[12..];
        for w in back.windows(2) {
            assert!(
                w[1] < w[0],
                "seed {seed}: p not falling on the way back: {back:?}"
            );
        }
        assert!(back[6] < 0.5 * at_turn, "seed {seed}: {back:?}");
    }
}

#[test]
fn revisits_lower_p_for_good() {
    // Out 8 actions, back 8, three times: p at the far point must fall clearly from pass to
    // pass, not return to the value it had there before.
    let script = "fwd15*8,rotate,back15*8,rotate,fwd15*8,rotate,back15*8,rotate,fwd15*8";
    for seed in 1..=3 {
        let p = trace(script, seed);
        // Far point: after 8, 8 + 1 + 8 + 1 + 8 and 2·(8 + 1 + 8 + 1) + 8 actions.
        let far = [p[8], p[26], p[44]];
        eprintln!("seed {seed}: p at the far point over three passes {far:.5?}");
        assert!(far[1] < 0.8 * far[0], "seed {seed}: second pass {far:?}");
        assert!(far[2] <= far[1] * 1.02, "seed {seed}: third pass {far:?}");
    }
}
