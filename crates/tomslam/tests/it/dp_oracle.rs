//! Certified bracket vs the exact oracle on random small deterministic models, plus the
//! robust max vs brute force and the solution's invariants.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tomslam::action::{Action, Heading};
use tomslam::dp::certified::solve_certified;
use tomslam::dp::oracle::exact_min_time;
use tomslam::dp::rollout::{Noise, rollout};
use tomslam::dp::{Problem, SolveOptions};
use tomslam::model::{ActionModel, Model, PMap};

fn random_model(rng: &mut ChaCha8Rng, w0: f64) -> Model {
    let mut actions = Vec::new();
    for k in 0..rng.random_range(1..=3usize) {
        let speed = [0.5, 0.75, 1.0][k];
        actions.push(ActionModel {
            action: Action::forward(&format!("f{k}"), speed, 1.0),
            p_map: PMap::PowerLaw {
                alpha: rng.random_range(0.02..0.2),
                beta: rng.random_range(0.4..1.2),
                p_floor: 0.01,
                floor: Default::default(),
            },
            w0,
            w1: 0.0,
            margin: 0.0,
        });
    }
    actions.push(ActionModel {
        action: Action::backward("b", 0.5, 1.0),
        p_map: PMap::PowerLaw {
            alpha: -rng.random_range(0.05..0.3),
            beta: rng.random_range(0.4..0.9),
            p_floor: 0.01,
            floor: Default::default(),
        },
        w0,
        w1: 0.0,
        margin: 0.0,
    });
    actions.push(ActionModel {
        action: Action::rotate("rot", 1.0),
        p_map: PMap::Identity,
        w0: 0.0,
        w1: 0.0,
        margin: 0.0,
    });
    Model {
        description: "random".into(),
        problem: None,
        actions,
    }
}

#[test]
fn bracket_contains_exact_and_rollout_lies_between() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for _ in 0..40 {
        let m = random_model(&mut rng, 0.0);
        let d0 = rng.random_range(2.0..6.0);
        let pb = Problem::new(m, 0.5, d0, 0.0).unwrap();
        let sol = solve_certified(
            &pb,
            &SolveOptions {
                n_p: 300,
                n_d: Some(97),
            },
        )
        .unwrap();
        let (lo, up) = sol.bracket(Heading::TowardGoal, 0.0, d0);
        let ex = exact_min_time(&pb, pb.start(), 5_000_000).unwrap();
        let Some(ex) = ex else {
            assert!(up.is_infinite());
            continue;
        };
        assert!(lo <= ex.time_s + 1e-9, "lower {lo} > exact {}", ex.time_s);
        assert!(ex.time_s <= up + 1e-9, "exact {} > upper {up}", ex.time_s);
        if up.is_finite() {
            let r = rollout(&pb, &sol.control_law(&pb), pb.start(), Noise::Zero, 10_000);
            assert!(r.succeeded(), "{r:?}");
            assert!(r.time_s >= ex.time_s - 1e-9 && r.time_s <= up + 1e-9);
            checked += 1;
        }
        assert_eq!(sol.upper_report.residual, 0.0);
        assert_eq!(sol.lower_report.residual, 0.0);
    }
    assert!(checked >= 20, "only {checked} certified cases");
}

#[test]
fn noisy_models_worst_and_random_rollouts_stay_within_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut proportional_checked = 0;
    for case in 0..24 {
        let mut m = random_model(&mut rng, 0.01);
        if case % 3 == 1 {
            // A bound proportional to p on the drive actions, as `[fit] bound =
            // "forward_proportional"` gives (there on the forward actions only).
            for am in &mut m.actions {
                if matches!(am.p_map, PMap::PowerLaw { .. }) {
                    am.w0 = 0.0;
                    am.w1 = rng.random_range(0.01..0.08);
                }
            }
        } else if case % 3 == 2 {
            // An admissibility margin on the drive actions, as `[fit] bound =
            // "forward_margin"` gives.
            for am in &mut m.actions {
                if matches!(am.p_map, PMap::PowerLaw { .. }) {
                    am.margin = rng.random_range(0.05..0.3);
                }
            }
        }
        let pb = Problem::new(m, 0.5, 4.0, 0.0).unwrap();
        let sol = solve_certified(
            &pb,
            &SolveOptions {
                n_p: 300,
                n_d: Some(81),
            },
        )
        .unwrap();
        let law = sol.control_law(&pb);
        let up = law.value(Heading::TowardGoal, 0.0, 4.0);
        if !up.is_finite() {
            continue;
        }
        proportional_checked += usize::from(case % 3 != 0);
        for noise in [Noise::WorstCase, Noise::Zero, Noise::Random { seed: case }] {
            let r = rollout(&pb, &law, pb.start(), noise, 10_000);
            assert!(
                r.succeeded() && r.time_s <= up + 1e-9,
                "{noise:?} {r:?} up {up}"
            );
        }
        // Brute-force robust max: every sampled outcome lands on a node whose value is at most
        // U − T at the chosen action.
        let g = &sol.grid;
        for h in Heading::ALL {
            for i in (0..g.n_p()).step_by(17) {
                for j in (1..g.n_d()).step_by(7) {
                    let v = law.node_value(h, i, j);
                    let Some(a) = law.node_action(h, i, j) else {
                        continue;
                    };
                    let am = &pb.model().actions[a];
                    // The chosen action keeps the margin everywhere in the node's cell.
                    assert!(am.admissible_at(g.p_nodes[i], pb.delta()), "{am:?}");
                    for k in 0..=20 {
                        let w = am.w_at(g.p_nodes[i]) * (2.0 * k as f64 / 20.0 - 1.0);
                        let p = (am.p_map.eval(g.p_nodes[i]) + w).max(0.0);
                        let d = am.g(g.d_nodes[j]);
                        let nv = law.value(am.action.heading_after(h), p, d);
                        assert!(am.action.duration_s + nv <= v + 1e-9);
                    }
                }
            }
        }
    }
    assert!(
        proportional_checked >= 5,
        "{proportional_checked} proportional cases"
    );
}

#[test]
fn monotone_in_d_and_delta() {
    let pb = Problem::from_model(tomslam::model::paper_model(), None, None, None).unwrap();
    let sol = solve_certified(
        &pb,
        &SolveOptions {
            n_p: 400,
            n_d: None,
        },
    )
    .unwrap();
    let g = &sol.grid;
    for h in Heading::ALL {
        for i in 0..g.n_p() {
            for j in 1..g.n_d() {
                let k = sol.index(h, i, j);
                assert!(sol.upper[k] >= sol.upper[k - 1] - 1e-9);
                assert!(sol.lower[k] >= sol.lower[k - 1] - 1e-9);
                assert!(sol.lower[k] <= sol.upper[k] + 1e-9);
            }
        }
    }
    let mut last = f64::INFINITY;
    for delta in [0.01, 0.015, 0.02, 0.03] {
        let pb =
            Problem::from_model(tomslam::model::paper_model(), Some(delta), None, None).unwrap();
        let ex = exact_min_time(&pb, pb.start(), 50_000_000)
            .unwrap()
            .unwrap();
        assert!(ex.time_s <= last + 1e-9);
        last = ex.time_s;
    }
}
