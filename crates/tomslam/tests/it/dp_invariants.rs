//! Invariants of the certified solution (dynamic programming): the Bellman
//! operator applied once more in the test, monotonicity in `d` and `p`, and the control-law
//! CSV round trip.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tomslam::action::{Action, Heading};
use tomslam::dp::certified::{CertifiedSolution, NONE, solve_certified};
use tomslam::dp::oracle::exact_min_time;
use tomslam::dp::{ControlLaw, Lookup, Problem, SolveOptions, State};
use tomslam::model::{ActionModel, Model, PAPER_P_FLOOR, PMap, paper_model};

fn paper_solution(n_p: usize) -> (Problem, CertifiedSolution) {
    let pb = Problem::from_model(paper_model(), None, None, None).unwrap();
    let sol = solve_certified(&pb, &SolveOptions { n_p, n_d: None }).unwrap();
    (pb, sol)
}

/// `min_i T_i + max_{b ∈ succ_i} U(b)` recomputed from the public successor tables.
#[test]
fn bellman_operator_applied_once_more_is_identity() {
    let (pb, sol) = paper_solution(300);
    let g = &sol.grid;
    let mut finite = 0;
    for h in Heading::ALL {
        for i in 0..g.n_p() {
            for j in 1..g.n_d() {
                let mut best = f64::INFINITY;
                let mut best_a = None;
                for (a, am) in pb.model().actions.iter().enumerate() {
                    let (lo, hi, sd) = &sol.upper_edges[a];
                    if !am.action.allowed(h) || lo[i] == NONE || sd[j] == NONE {
                        continue;
                    }
                    let h2 = am.action.heading_after(h);
                    let worst = (lo[i]..=hi[i])
                        .map(|b| sol.upper[sol.index(h2, b as usize, sd[j] as usize)])
                        .fold(f64::NEG_INFINITY, f64::max);
                    let q = am.action.duration_s + worst;
                    if q < best {
                        best = q;
                        best_a = Some(a);
                    }
                }
                let u = sol.upper[sol.index(h, i, j)];
                assert_eq!(u.is_finite(), best.is_finite(), "({h:?}, {i}, {j})");
                if u.is_finite() {
                    finite += 1;
                    assert!((u - best).abs() <= 1e-9, "({h:?}, {i}, {j}): {u} vs {best}");
                    // The stored action attains the minimum.
                    let a = sol.policy[sol.index(h, i, j)] as usize;
                    let am = &pb.model().actions[a];
                    let (lo, hi, sd) = &sol.upper_edges[a];
                    let worst = (lo[i]..=hi[i])
                        .map(|b| {
                            sol.upper
                                [sol.index(am.action.heading_after(h), b as usize, sd[j] as usize)]
                        })
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!((am.action.duration_s + worst - u).abs() <= 1e-9);
                    assert!(best_a.is_some());
                }
            }
        }
    }
    assert!(finite > 1000, "{finite}");
    assert_eq!(sol.upper_report.residual, 0.0);
}

#[test]
fn control_law_csv_round_trip() {
    let (pb, sol) = paper_solution(120);
    let law = sol.control_law(&pb);
    let mut buf = Vec::new();
    law.write_csv(&mut buf).unwrap();
    let back =
        ControlLaw::read_csv(&buf[..], law.action_names().to_vec(), Lookup::RoundUp).unwrap();
    assert_eq!(back, law);
    let g = &sol.grid;
    for h in Heading::ALL {
        for i in 0..g.n_p() {
            for j in 0..g.n_d() {
                assert_eq!(back.node_action(h, i, j), law.node_action(h, i, j));
                let (a, b) = (back.node_value(h, i, j), law.node_value(h, i, j));
                assert!(a == b || (a.is_infinite() && b.is_infinite()));
            }
        }
    }
    // The same bytes again.
    let mut again = Vec::new();
    back.write_csv(&mut again).unwrap();
    assert_eq!(again, buf);
}

/// Monotone in `d` (both bounds, everywhere) and in `p`: the lower bound everywhere; the upper
/// bound everywhere except on the first p nodes at and just above the floor. There the
/// paper's floor makes the backward maps jump (`f_i(p) = p_floor` below it, `f_i(p_floor) <
/// p_floor` for the backward laws) and a rounded-up cell `(p_{a−1}, p_a]` touching the floor
/// inherits the worst successor of both sides, so `U` can exceed `U` one node higher (by up
/// to 60 s on the paper preset at 400 nodes). The true value is bracketed regardless.
#[test]
fn monotone_in_d_and_p_where_it_holds() {
    let (pb, sol) = paper_solution(400);
    let g = &sol.grid;
    let cell = pb.delta() / 399.0;
    let mut upper_exceptions = 0;
    for h in Heading::ALL {
        for i in 0..g.n_p() {
            for j in 1..g.n_d() {
                let k = sol.index(h, i, j);
                let kd = sol.index(h, i, j - 1);
                assert!(sol.upper[k] >= sol.upper[kd] - 1e-9);
                assert!(sol.lower[k] >= sol.lower[kd] - 1e-9);
                if i + 1 < g.n_p() {
                    let kp = sol.index(h, i + 1, j);
                    assert!(
                        sol.lower[kp] >= sol.lower[k] - 1e-9,
                        "lower ({h:?},{i},{j})"
                    );
                    if sol.upper[kp] < sol.upper[k] - 1e-9 {
                        upper_exceptions += 1;
                        let p = g.p_nodes[i];
                        assert!(
                            p >= PAPER_P_FLOOR.next_down() && p <= PAPER_P_FLOOR + 2.0 * cell,
                            "upper not monotone at p = {p} ({h:?}, d = {})",
                            g.d_nodes[j]
                        );
                    }
                }
            }
        }
    }
    // The exception is real (documented above), and rare.
    assert!(
        upper_exceptions > 0 && upper_exceptions < 100,
        "{upper_exceptions}"
    );
}

/// The exact oracle on random deterministic models without a floor effect in range
/// (`p_floor = 0`): the minimum time never decreases as `p0` or `d0` grows.
#[test]
fn exact_value_monotone_in_p_and_d_on_random_models() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut compared = 0;
    for _ in 0..12 {
        let m = Model {
            description: "random".into(),
            problem: None,
            actions: vec![
                ActionModel {
                    action: Action::forward("f", 1.0, 1.0),
                    p_map: PMap::PowerLaw {
                        alpha: rng.random_range(0.02..0.2),
                        beta: rng.random_range(0.5..1.2),
                        p_floor: 0.0,
                        floor: Default::default(),
                    },
                    w0: 0.0,
                    w1: 0.0,
                    margin: 0.0,
                },
                ActionModel {
                    action: Action::backward("b", 0.5, 1.0),
                    p_map: PMap::PowerLaw {
                        alpha: -rng.random_range(0.05..0.3),
                        beta: 1.0,
                        p_floor: 0.0,
                        floor: Default::default(),
                    },
                    w0: 0.0,
                    w1: 0.0,
                    margin: 0.0,
                },
                ActionModel {
                    action: Action::rotate("rot", 1.0),
                    p_map: PMap::Identity,
                    w0: 0.0,
                    w1: 0.0,
                    margin: 0.0,
                },
            ],
        };
        let pb = Problem::new(m, 0.5, 4.0, 0.0).unwrap();
        let mut last = [0.0f64; 5];
        for (kp, p) in [0.0, 0.1, 0.2, 0.3].into_iter().enumerate() {
            for (kd, d) in [1.0, 2.0, 3.0, 4.0, 5.0].into_iter().enumerate() {
                let s = State {
                    heading: Heading::TowardGoal,
                    p,
                    d_m: d,
                };
                let t = exact_min_time(&pb, s, 2_000_000)
                    .unwrap()
                    .map_or(f64::INFINITY, |e| e.time_s);
                if kd > 0 {
                    assert!(
                        t >= last[kd - 1] - 1e-9 || last[kd - 1].is_infinite() && t.is_infinite()
                    );
                }
                if kp > 0 {
                    assert!(t >= last[kd] - 1e-9, "p {p} d {d}: {t} < {}", last[kd]);
                }
                last[kd] = t;
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 240);
}
