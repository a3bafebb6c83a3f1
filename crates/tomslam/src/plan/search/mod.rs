//! Best-first (A*) search over action sequences on the predicted covariance, with Loewner
//! dominance, an incumbent bound and a deterministic expansion budget.
//!
//! * `options`: the lattice quantum, [`PlanOptions`] and [`PlanError`];
//! * `outcome`: [`Plan`], [`PlanOutcome`], [`SearchCounters`] and [`PlanReport`];
//! * `bound`: the lower bound `h` on the remaining time;
//! * `incumbents`: the first incumbent (warm start, speed mix, turn back);
//! * `context`: the labels and the shared context of a search (used by the searches);
//! * `exact`: the best-first search with dominance; `beam`: the beam search.

mod beam;
mod bound;
mod context;
mod exact;
mod incumbents;
mod options;
mod outcome;

pub use crate::plan::settings::{D_REACHED_M, DEFAULT_MARGIN, SearchMode};
pub use options::{D_QUANTUM_M, PlanError, PlanOptions};
pub use outcome::{IncumbentSource, Plan, PlanOutcome, PlanReport, PlannedStep, SearchCounters};

use super::predict::PlanState;
use super::sampled::best_rule;
use crate::scenario::Scenario;
use beam::beam;
use bound::LowerBound;
use context::{context, plan_of};
use exact::exact;
use incumbents::first_incumbent;

/// Plans a minimum-time action sequence from `root` to the destination with the predicted
/// `p ≤ δ − margin` at every decision step (see the module doc for the method and its
/// guarantees). `warm` is an optional action sequence (e.g. the previous plan's remaining
/// actions) re-predicted as the first incumbent.
///
/// Deterministic: the same inputs give the same report for any rayon thread count (children
/// are predicted in parallel and merged in action order).
pub fn plan(
    scenario: &Scenario,
    root: &PlanState,
    options: &PlanOptions,
    warm: Option<&[usize]>,
) -> Result<PlanReport, PlanError> {
    options.validate(scenario)?;
    let dt = scenario.robot.dt_s;
    let ctx = context(scenario, root, options);
    let mut counters = SearchCounters::default();
    let mut bound = LowerBound::new(root.d_m, &ctx.info);
    let root_h = bound.h(0, root.heading);
    // The trivial case: already there.
    if ctx.reached(root) {
        let plan = ctx.build_plan(
            &[],
            &[(root.p(scenario), root.d_m, root.heading, root.tick)],
        );
        return Ok(PlanReport {
            outcome: PlanOutcome::Optimal { plan },
            lower_bound_s: 0.0,
            incumbent_s: Some(0.0),
            incumbent_source: IncumbentSource::None,
            counters,
            options: options.clone(),
        });
    }
    let (best, source) = match options.mode {
        // The sampled search judges plans on its particles, not on the prediction.
        SearchMode::Sampled { .. } => (None, IncumbentSource::None),
        _ => first_incumbent(&ctx, options, warm, &mut counters),
    };
    let incumbent_s = best.as_ref().map(|p| p.duration_s);
    let (outcome, lower) = match options.mode {
        SearchMode::Exact => exact(&ctx, options, &mut bound, &mut counters, best),
        SearchMode::Sampled { particles } => {
            return Ok(plan_sampled(
                scenario,
                root,
                options,
                particles,
                root_h as f64 * dt,
            ));
        }
        SearchMode::Beam { width } => {
            let plan = beam(&ctx, options, width, &mut bound, &mut counters, best);
            (
                PlanOutcome::Heuristic {
                    plan,
                    beam_width: width,
                },
                root_h,
            )
        }
    };
    Ok(PlanReport {
        outcome,
        lower_bound_s: lower as f64 * dt,
        incumbent_s,
        incumbent_source: source,
        counters,
        options: options.clone(),
    })
}

/// The sampled search from `root` (see the module doc of [`super::sampled`]), with
/// `lower_bound_s` the proved lower bound of the search.
fn plan_sampled(
    s: &Scenario,
    root: &PlanState,
    options: &PlanOptions,
    particles_n: usize,
    lower_bound_s: f64,
) -> PlanReport {
    let found = best_rule(s, root, options.margin, particles_n);
    let rule = found.as_ref().map(|(r, _)| r.setting().to_string());
    let plan = found.map(|(_, l)| plan_of(s, root.tick, &l.actions, &l.states));
    let gap_s = plan.as_ref().map(|p| p.duration_s - lower_bound_s);
    PlanReport {
        outcome: PlanOutcome::Sampled {
            plan,
            particles: particles_n,
            rule,
            gap_s,
        },
        lower_bound_s,
        incumbent_s: None,
        incumbent_source: IncumbentSource::None,
        counters: SearchCounters::default(),
        options: options.clone(),
    }
}
