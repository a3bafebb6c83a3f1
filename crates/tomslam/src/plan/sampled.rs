//! The sampled search: an open-loop plan of excursions, checked on sampled futures of the
//! SLAM itself ([`SearchMode::Sampled`](super::SearchMode::Sampled)).
//!
//! Where turning back is necessary (`paper`) the best-first search of [`super::plan`] finds no
//! plan: its noise-free prediction sees too little of what a turn back earns, and its bound
//! (forward-only time) cannot guide a search over plans of 60–150 decisions. This search plans
//! over macro-actions instead — the excursions of the [`super::excursion`] rule — and judges
//! them where a turn back shows its worth, in sampled futures:
//!
//! * `particles` sampled futures start from the planning state: from the mission start, the
//!   missions of `particles` seeds ([`Continuation::start`]); from a later state, continuations
//!   of its filter ([`Continuation::new`]). The seeds are SplitMix64 hashes of the particle
//!   index, so they differ from the small seeds the plan is checked on afterwards.
//! * For each excursion rule of the grid [`super::excursion::grid`] (with the search's margin)
//!   the rule is run *in lockstep* on all particles: every particle takes the same action, so
//!   the result is one action sequence — an open-loop plan. Facing the destination the action
//!   is the rule's drive (new-ground or revisit action, else a slower one) if the filter's own
//!   one-step prediction ([`PlanState::after`]) keeps `p ≤ δ − margin` on **every** particle,
//!   else a rotation; facing the start it backs up while `p > lower · δ` on **some** particle
//!   (at most [`MAX_BACK_STEPS`](super::excursion::MAX_BACK_STEPS) times, never past the start). The most cautious particle
//!   decides.
//! * A rule's plan counts if every particle reaches the destination with `p ≤ δ` at every
//!   decision step. The plan is that of the fastest rule that counts (the first in grid order
//!   on a tie); the planned `p` of a step is the largest over the particles.
//!
//! The result is labelled [`PlanOutcome::Sampled`]: its feasibility is shown on the particles,
//! not proved; its gap is to the proved lower bound of the search (forward-only time), which
//! holds for any plan. The rules are tried in grid order, each stopped once it is slower than
//! the best so far; the particles step and predict in parallel (rayon), and every step is
//! deterministic, so the plan is the same for any thread count.
//!
//! [`PlanOutcome::Sampled`]: crate::plan::PlanOutcome::Sampled

use super::excursion::{Excursion, ExcursionSetting, grid, speed};
use super::predict::{PlanState, PriorMap};
use crate::action::{Heading, Motion};
use crate::control::Controller;
use crate::mission::{Continuation, MissionError, ResumePoint, RunOptions};
use crate::scenario::Scenario;
use rayon::prelude::*;
use std::sync::Arc;

/// Sampled futures of the search by default.
pub const DEFAULT_PARTICLES: usize = 8;

/// Most particles.
pub const MAX_PARTICLES: usize = 256;

/// Most decision steps of one plan (a `paper` mission takes 40–160).
const MAX_DECISIONS: usize = 1000;

/// The noise seed of particle `k` of the search (SplitMix64 of `k + 1`): particle `k` from the
/// mission start is the run of [`crate::mission::run_mission`] with this seed.
pub fn particle_seed(k: u64) -> u64 {
    // The turn-back planner's seed of particle 0 at "tick" k + 1: the same hash.
    super::turn_back::particle_seed(k + 1, 0)
}

/// One rule's plan in lockstep: the actions and per decision step `(max p, d, heading, tick)`.
pub(super) struct Lockstep {
    pub(super) actions: Vec<usize>,
    pub(super) states: Vec<(f64, f64, Heading, u64)>,
}

/// Facing the destination: the rule's first drive whose one-step prediction keeps every
/// particle within `limit` ([`Excursion::drive_order`]), else the rotation.
fn drive(
    s: &Scenario,
    rule: &Excursion,
    parts: &[Continuation<'_>],
    frontier: f64,
    limit: f64,
) -> usize {
    let roots: Vec<PlanState> = parts.iter().map(PlanState::of_continuation).collect();
    let d = roots.first().map_or(0.0, |r| r.d_m);
    for a in rule.drive_order(d, frontier) {
        let within = roots.par_iter().all(|r| {
            r.after(s, a, PriorMap::Scenario)
                .is_ok_and(|n| n.p(s) <= limit)
        });
        if within {
            return a;
        }
    }
    rule.rotate()
}

/// The leg the lockstep is in, for a mission with waypoints: its scenario (the leg's piece of
/// the path, on which the predictions and the rule work) and the rule started on it.
struct LegRule {
    scenario: Arc<Scenario>,
    rule: Excursion,
}

impl LegRule {
    /// `rule` on `leg` of `s`; `None` if the leg's piece of the path cannot be made.
    fn new(s: &Scenario, rule: &Excursion, leg: crate::scenario::Leg) -> Option<Self> {
        let scenario = Arc::new(s.leg_scenario(&leg).ok()?);
        let mut rule = rule.clone();
        rule.start_leg(&crate::control::LegStart {
            leg,
            legs: s.legs().len(),
            scenario: scenario.clone(),
        });
        Some(Self { scenario, rule })
    }
}

/// Runs `rule` in lockstep on clones of `start`; `None` if a particle passes `δ` at a decision
/// step, fails, does not reach, or is still short of the destination after tick `bound`.
/// With waypoints the particles run the legs in sequence as the closed loop does (a stop
/// reached at a decision step makes it the next leg's first), the rule and the predictions on
/// each leg's own piece of the path; `start` must then be at the mission's start.
fn lockstep(
    s: &Scenario,
    rule: &Excursion,
    start: &[Continuation<'_>],
    bound: u64,
) -> Option<Lockstep> {
    let delta = s.task.delta;
    let limit = delta - rule.setting().margin;
    let mut parts: Vec<Continuation<'_>> = start.to_vec();
    // Without waypoints the rule and the predictions work on `s` itself.
    let mut on = match s.legs().first() {
        Some(&leg) if s.has_waypoints() => Some(LegRule::new(s, rule, leg)?),
        _ => None,
    };
    let mut frontier = f64::INFINITY;
    let mut backed = 0usize;
    let mut out = Lockstep {
        actions: Vec::new(),
        states: Vec::new(),
    };
    for _ in 0..MAX_DECISIONS {
        // Every particle is commanded the same distance, so they change legs together.
        while let Some(leg) = parts
            .iter_mut()
            .map(Continuation::next_leg)
            .last()
            .flatten()
        {
            on = Some(LegRule::new(s, rule, leg)?);
            frontier = f64::INFINITY;
            backed = 0;
        }
        let first = parts.first()?;
        let (d, heading) = (first.d_m(), first.heading());
        let p_max = parts.iter().map(Continuation::p).fold(0.0, f64::max);
        out.states.push((p_max, d, heading, first.tick()));
        if p_max.is_nan() || p_max > delta {
            return None;
        }
        if d <= 1e-9 {
            return Some(out);
        }
        if first.tick() > bound {
            return None;
        }
        frontier = frontier.min(d);
        let (leg_s, r) = on.as_ref().map_or((s, rule), |l| (&*l.scenario, &l.rule));
        let a = match heading {
            Heading::TowardGoal => {
                let a = drive(leg_s, r, &parts, frontier, limit);
                if a == r.rotate() {
                    backed = 0;
                }
                a
            }
            Heading::TowardStart if r.backs_up(d, p_max, delta, backed) => {
                backed += 1;
                r.back()
            }
            Heading::TowardStart => r.rotate(),
        };
        if !s.actions[a].allowed(heading) {
            return None;
        }
        let stepped: Vec<bool> = parts
            .par_iter_mut()
            .map(|c| c.step(a).unwrap_or(false))
            .collect();
        if stepped.contains(&false) {
            return None;
        }
        out.actions.push(a);
    }
    None
}

/// The sampled futures from `root`: missions from the start when `root` is the start, else
/// continuations of its filter.
fn particles<'a>(
    s: &'a Scenario,
    root: &PlanState,
    runs: &'a [RunOptions],
) -> Result<Vec<Continuation<'a>>, MissionError> {
    let at_start = root.tick == 0 && root.d_m >= s.d0_m() - 1e-9;
    let at = ResumePoint {
        filter: &root.filter,
        gate: &root.gate,
        tick: root.tick,
        heading: root.heading,
        d_m: root.d_m,
    };
    runs.iter()
        .map(|o| {
            if at_start {
                Continuation::start(s, o)
            } else {
                Ok(Continuation::new(s, o, &at))
            }
        })
        .collect()
}

/// The sampled search's choice from `root` (see the module doc): the fastest excursion rule of
/// the grid, with `margin`, with which every one of `particles_n` sampled futures reaches
/// within `δ`, and its plan in lockstep; `None` if no rule does.
pub(super) fn best_rule(
    s: &Scenario,
    root: &PlanState,
    margin: f64,
    particles_n: usize,
) -> Option<(Excursion, Lockstep)> {
    let runs: Vec<RunOptions> = (0..particles_n as u64)
        .map(|k| RunOptions {
            seed: particle_seed(k),
            record_scans: false,
            ..RunOptions::default()
        })
        .collect();
    let shared = Arc::new(s.clone());
    let rules: Vec<Excursion> = grid(&s.actions)
        .into_iter()
        .filter_map(|r| {
            let setting = ExcursionSetting { margin, ..r };
            Excursion::new(shared.clone(), setting).ok()
        })
        .collect();
    // In grid order, each rule bounded by the best so far: the first fastest wins, and a
    // rule still short of the destination when the best has arrived is dropped.
    let start = particles(s, root, &runs).ok()?;
    let mut found: Option<(usize, Lockstep)> = None;
    for (i, r) in rules.iter().enumerate() {
        let bound = found
            .as_ref()
            .and_then(|(_, l)| l.states.last())
            .map_or(u64::MAX, |st| st.3);
        if let Some(l) = lockstep(s, r, &start, bound)
            && l.states.last().is_some_and(|st| st.3 < bound)
        {
            found = Some((i, l));
        }
    }
    found.map(|(i, l)| (rules[i].clone(), l))
}

/// The excursion rule the sampled search picks from `root` with `margin` on `particles_n`
/// sampled futures ([`SearchMode::Sampled`](super::SearchMode::Sampled)), without its plan;
/// `None` if no rule of the grid reaches within `δ` on every particle.
pub fn sampled_rule(
    s: &Scenario,
    root: &PlanState,
    margin: f64,
    particles_n: usize,
) -> Option<Excursion> {
    best_rule(s, root, margin, particles_n).map(|(r, _)| r)
}

/// Whether turning back is necessary by the prediction: the slowest forward action, driven
/// from the start of `scenario` all the way to the destination, passes `δ − margin` at some
/// decision step (noise-free, the scenario's beacons as a prior map). Where it does, a
/// forward-only plan is not expected and the best-first search's bound cannot guide it.
///
/// # Errors
/// The filter's, if the start state or a prediction fails.
pub fn turning_back_needed(s: &Scenario, margin: f64) -> Result<bool, crate::ekf::EkfError> {
    let slowest = (0..s.actions.len())
        .filter(|&i| matches!(s.actions[i].motion, Motion::Forward { .. }))
        .min_by(|&a, &b| speed(&s.actions[a]).total_cmp(&speed(&s.actions[b])));
    let Some(a) = slowest.filter(|&a| s.actions[a].delta_d_m() < 0.0) else {
        return Ok(true);
    };
    let limit = s.task.delta - margin;
    let mut state = PlanState::start(s)?;
    while state.d_m > super::D_REACHED_M {
        state = state.after(s, a, PriorMap::Scenario)?;
        let p = state.p(s);
        if p.is_nan() || p > limit {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Which search plans from the start: the choice `tomslam plan` and the Python `plan` offer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SearchChoice {
    /// [`SearchChoice::Sampled`] where [`turning_back_needed`], else [`SearchChoice::Exact`].
    Auto,
    /// [`SearchMode::Exact`](super::SearchMode::Exact), the best-first search.
    Exact,
    /// [`SearchMode::Sampled`](super::SearchMode::Sampled), the sampled search.
    Sampled,
}

impl SearchChoice {
    /// The choices by name: `auto`, `exact`, `sampled`.
    pub const NAMES: [(&'static str, SearchChoice); 3] = [
        ("auto", SearchChoice::Auto),
        ("exact", SearchChoice::Exact),
        ("sampled", SearchChoice::Sampled),
    ];

    /// The search mode for a plan from the start of `s` with `margin` and, for the sampled
    /// search, `particles`.
    ///
    /// # Errors
    /// [`turning_back_needed`]'s, for [`SearchChoice::Auto`].
    pub fn mode(
        self,
        s: &Scenario,
        margin: f64,
        particles: usize,
    ) -> Result<super::SearchMode, crate::ekf::EkfError> {
        let sampled = match self {
            SearchChoice::Auto => turning_back_needed(s, margin)?,
            SearchChoice::Exact => false,
            SearchChoice::Sampled => true,
        };
        Ok(if sampled {
            super::SearchMode::Sampled { particles }
        } else {
            super::SearchMode::Exact
        })
    }
}
