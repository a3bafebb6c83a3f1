//! Running a control law on the continuous model, eqs. (9)–(11).

use super::{ControlLaw, Problem, State};
use crate::action::Heading;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;

/// The model error `w` used at each step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Noise {
    /// `w = 0`.
    Zero,
    /// `w = +w_i0`, the worst case for a value nondecreasing in `p`.
    WorstCase,
    /// Uniform in `[−w_i0, w_i0]`, seeded.
    Random {
        /// Seed.
        seed: u64,
    },
}

/// Why a rollout stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RolloutTermination {
    /// Reached `d ≤ 0`.
    Reached,
    /// The law has no action at the current state.
    NoAction,
    /// The law chose an action the heading does not allow (eqs. 22–23).
    ActionNotAllowed,
    /// A deterministic rollout came back to a state it had visited: it would loop forever.
    Cycle,
    /// The step limit was hit.
    MaxSteps,
}

impl std::fmt::Display for RolloutTermination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RolloutTermination::Reached => "reached the destination",
            RolloutTermination::NoAction => "the law has no action here",
            RolloutTermination::ActionNotAllowed => {
                "the law chose an action the heading does not allow"
            }
            RolloutTermination::Cycle => "came back to a state it had visited (endless loop)",
            RolloutTermination::MaxSteps => "stopped at the step limit",
        })
    }
}

/// A constraint broken during a rollout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    /// Step (0-based) whose action caused it.
    pub step: usize,
    /// `p` after the step, above `δ`.
    pub p: f64,
}

/// Result of a rollout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rollout {
    /// Total time (s).
    pub time_s: f64,
    /// Action indices taken.
    pub actions: Vec<usize>,
    /// Final state.
    pub final_state: State,
    /// Largest `p` seen.
    pub max_p: f64,
    /// Steps where `p > δ`.
    pub violations: Vec<Violation>,
    /// Why it stopped.
    pub termination: RolloutTermination,
}

impl Rollout {
    /// Reached the destination without violating `p ≤ δ`.
    pub fn succeeded(&self) -> bool {
        self.termination == RolloutTermination::Reached && self.violations.is_empty()
    }
}

/// Runs `policy` from `start` for at most `max_steps` steps.
pub fn rollout_with(
    problem: &Problem,
    start: State,
    noise: Noise,
    max_steps: usize,
    mut policy: impl FnMut(State, usize) -> Option<usize>,
) -> Rollout {
    let model = problem.model();
    let tol = 1e-9;
    let mut rng = ChaCha8Rng::seed_from_u64(match noise {
        Noise::Random { seed } => seed,
        _ => 0,
    });
    let mut s = start;
    let mut out = Rollout {
        time_s: 0.0,
        actions: Vec::new(),
        final_state: s,
        max_p: s.p,
        violations: Vec::new(),
        termination: RolloutTermination::MaxSteps,
    };
    let mut seen: HashSet<(Heading, u64, u64)> = HashSet::new();
    for step in 0..max_steps {
        if s.d_m <= tol {
            out.termination = RolloutTermination::Reached;
            break;
        }
        if !matches!(noise, Noise::Random { .. })
            && !seen.insert((s.heading, s.p.to_bits(), s.d_m.to_bits()))
        {
            out.termination = RolloutTermination::Cycle;
            break;
        }
        let Some(a) = policy(s, step) else {
            out.termination = RolloutTermination::NoAction;
            break;
        };
        let am = &model.actions[a];
        if !am.action.allowed(s.heading) {
            out.termination = RolloutTermination::ActionNotAllowed;
            break;
        }
        let w = match noise {
            Noise::Zero => 0.0,
            Noise::WorstCase => am.w_at(s.p),
            Noise::Random { .. } => {
                let w = am.w_at(s.p);
                if w > 0.0 {
                    rng.random_range(-w..=w)
                } else {
                    0.0
                }
            }
        };
        let p = (am.p_map.eval(s.p) + w).max(0.0);
        s = State {
            heading: am.action.heading_after(s.heading),
            p,
            d_m: am.g(s.d_m),
        };
        out.actions.push(a);
        out.time_s += am.action.duration_s;
        out.max_p = out.max_p.max(p);
        if p > problem.delta() {
            out.violations.push(Violation { step, p });
        }
    }
    if s.d_m <= tol {
        out.termination = RolloutTermination::Reached;
    }
    out.final_state = s;
    out
}

/// Runs a control law from `start`.
pub fn rollout(
    problem: &Problem,
    law: &ControlLaw,
    start: State,
    noise: Noise,
    max_steps: usize,
) -> Rollout {
    rollout_with(problem, start, noise, max_steps, |s, _| {
        law.action(s.heading, s.p, s.d_m)
    })
}

/// Replays a fixed action sequence.
pub fn replay(problem: &Problem, start: State, actions: &[usize]) -> Rollout {
    rollout_with(problem, start, Noise::Zero, actions.len() + 1, |_, k| {
        actions.get(k).copied()
    })
}

/// Compresses an action sequence to `name×count` runs, for reports.
pub fn summarize(names: &[String], actions: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut k = 0;
    while k < actions.len() {
        let mut n = 1;
        while k + n < actions.len() && actions[k + n] == actions[k] {
            n += 1;
        }
        let name = &names[actions[k]];
        out.push(if n > 1 {
            format!("{name}×{n}")
        } else {
            name.clone()
        });
        k += n;
    }
    out.join(" ")
}
