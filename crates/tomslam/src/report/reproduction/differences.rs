//! The section on where the reproduction differs from the paper, and why, with its items.

use super::Block;
use crate::model::fit::BoundShape;
use crate::pipeline::evaluate::ControllerResult;
use crate::pipeline::{
    ControllerKey, FittedAction, PAPER_DP_TIME_S, PAPER_HEURISTIC_TIME_S, ReproduceResults,
};
use crate::scenario::Scenario;

/// The largest relative difference, over `p ∈ [0.003, 0.015]`, between a fitted increment and
/// the published one, and its action.
fn worst_increment_error(fit: &[FittedAction]) -> Option<(String, f64)> {
    let grid: Vec<f64> = (0..=60)
        .map(|i| 0.003 * 5f64.powf(f64::from(i) / 60.0))
        .collect();
    fit.iter()
        .filter_map(|f| {
            let (a, b, pa, pb) = (f.alpha?, f.beta?, f.paper_alpha?, f.paper_beta?);
            let err = grid
                .iter()
                .map(|&p| ((a * p.powf(b)).abs() / (pa * p.powf(pb)).abs() - 1.0).abs())
                .fold(0.0, f64::max);
            Some((f.action.clone(), err))
        })
        .max_by(|x, y| x.1.total_cmp(&y.1))
}

/// The fitted exponents beside the paper's, for the actions that have both.
fn exponents(r: &ReproduceResults) -> String {
    r.fit
        .iter()
        .filter_map(|f| {
            Some(format!(
                "{} {:.2} (paper {:.2})",
                f.action, f.beta?, f.paper_beta?
            ))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// What the paper's own solver does on its model, with the boundary convention it needs.
fn paper_solver_item(r: &ReproduceResults) -> String {
    let lead = "The paper solves the dynamic program by value iteration from V_0 = 0 on a 100 × 100 signed-p grid with interpolation (`tomslam solve --solver paper` runs it as written).";
    let tail = "tomslam's default solver is certified: its V is an upper bound that the law achieves on the model, with a lower bound beside it.";
    match (&r.paper_solver, &r.paper_solver_not_run) {
        (Some(p), _) => format!(
            "{lead} The paper gives only the range of computation 0 ≤ d ≤ d0; successors of backward actions beyond the start reuse the value at d0 here (`--beyond-start clamp`), and with that reading the iteration on the published model {} (the paper reports {} sweeps), V(0, d0) ≈ {:.0} s. Forbidding those actions instead (`--beyond-start forbid`) leaves nodes near the start with a high p only the rotation, whose values then grow by the rotation's duration every sweep, so that iteration never stops. Its law {} on the coarse grid: interpolation averages the values of better and worse nodes. {tail}",
            match p.termination {
                crate::dp::Termination::Converged =>
                    format!("converges in {} sweeps", p.iterations),
                crate::dp::Termination::MaxIterations => format!(
                    "stops at its limit of {} sweeps without converging",
                    p.iterations
                ),
            },
            p.paper_iterations,
            p.v_start_s,
            p.rollout_time_s.map_or(
                "does not reach the destination on its own model".to_owned(),
                |t| format!("takes {t:.0} s on its own model")
            )
        ),
        (None, Some(e)) => format!("{lead} It was not run here: {e}. {tail}"),
        (None, None) => format!("{lead} {tail}"),
    }
}

/// How the fit chose the model-error bounds (the scenario's `[fit] bound`), in words.
pub(super) fn bound_rule(scenario: &Scenario, r: &ReproduceResults) -> String {
    let of = match r.config.w0_rule {
        crate::model::fit::W0Rule::MaxAbs => "the largest".to_owned(),
        crate::model::fit::W0Rule::Quantile(q) => format!("the {q} quantile"),
    };
    match scenario.fit.bound {
        BoundShape::ForwardMargin => format!(
            "There is no model-error bound (w = 0, the paper's w_i0 = 0); each forward action is admissible at p only if f(p) + m p ≤ δ, with m {of} of its upward errors (p_k+1 − f(p_k)) / p_k; backing up and rotating, which lowered p in every collected transition, get no margin."
        ),
        BoundShape::ForwardProportional => format!(
            "Each forward action's bound is w ≤ w_1 p with w_1 {of} of its upward errors (p_k+1 − f(p_k)) / p_k, and w_0 = 0 as in the paper; backing up and rotating, which lowered p in every collected transition, get no bound."
        ),
        BoundShape::Constant => format!(
            "Each w_0 is {of} of the action's absolute model errors (for rotations, of the observed changes |p_k+1 − p_k|)."
        ),
    }
}

/// The model-error bounds against the paper's `w_i0 = 0`, what they do to the progress ratio,
/// and how far the DP law in SLAM is from its value on the model.
fn bounds_items(scenario: &Scenario, r: &ReproduceResults) -> Vec<String> {
    let mut items = Vec::new();
    let rule = match r.config.w0_rule {
        _ if scenario.fit.bound != BoundShape::Constant => {
            bound_rule(scenario, r).trim_end_matches('.').to_owned()
        }
        crate::model::fit::W0Rule::Quantile(0.0) => {
            "w_i0 = 0, the paper's own assumption (Section IV-A)".to_owned()
        }
        crate::model::fit::W0Rule::Quantile(q) => format!(
            "w_i0 = the {q} quantile of each action's |residual| (the paper assumes w_i0 = 0)"
        ),
        crate::model::fit::W0Rule::MaxAbs => {
            "w_i0 = each action's largest |residual| (the paper assumes w_i0 = 0)".to_owned()
        }
    };
    let ratio = match (r.progress_ratio, r.paper_progress_ratio) {
        (Some(ours), Some(paper)) => format!(
            " With them, backing up lowers p per metre at δ, worst case, {ours:.3} times as fast as driving on raises it (the published model: {paper:.3}); below 1 no cycle of backing up and driving on makes progress at δ."
        ),
        (Some(ours), None) => format!(
            " With them, backing up lowers p per metre at δ, worst case, {ours:.3} times as fast as driving on raises it; below 1 no cycle of backing up and driving on makes progress at δ."
        ),
        _ => String::new(),
    };
    items.push(format!("Model-error bounds: {rule}.{ratio}"));
    if let (Some(dp), Some(c)) = (&r.dp, r.controller(ControllerKey::Dp))
        && c.stats.reached > 0
    {
        let times = c.stats.time_mean_s / dp.v_upper_s;
        let why = if c.stats.time_mean_s < 0.67 * dp.v_lower_s {
            " SLAM is faster than the model's worst case: the law is certified against every step's model error at its bound, and SLAM's errors are mostly smaller.".to_owned()
        } else if c.stats.time_mean_s < dp.v_lower_s {
            format!(
                " SLAM is faster than the certified time on average: the model gives every run the same p, while SLAM's p grows differently from seed to seed (its runs took {:.0}–{:.0} s), and the law, feeding back on p, drives on further where it grows slowly.",
                c.stats.time_min_s, c.stats.time_max_s
            )
        } else if times > 1.5 {
            " The model says p_k+1 depends on p_k alone, so a lower p now means a lower p later; in SLAM, p after backing up climbs back on the next advance to about what it was at the same place, so the law's turns back buy less than it plans for.".to_owned()
        } else {
            " SLAM keeps to the model's time: the turns back buy what the law plans for.".to_owned()
        };
        let over = 100.0 * c.stats.share_steps_over_delta;
        let bound = if over > 0.0 {
            format!(
                " It passes δ on {over:.1} % of its decision steps (largest p {:.4}): SLAM's one-step errors exceed the model-error bound the law was solved with.",
                c.stats.max_p
            )
        } else {
            String::new()
        };
        items.push(format!(
            "The DP law takes {:.0} s in SLAM against its certified {:.0}–{:.0} s on the fitted model ({times:.2} times the upper bound).{why}{bound}",
            c.stats.time_mean_s, dp.v_lower_s, dp.v_upper_s,
        ));
    }
    if let Some(ratio) = r.ratio_dp_to_heuristic {
        let over = r
            .controller(ControllerKey::Heuristic)
            .map_or(0.0, |h| 100.0 * h.stats.share_steps_over_delta);
        items.push(format!(
            "DP law / heuristic mean time: {ratio:.3} here, {:.3} in the paper. The paper does not report how often its heuristic passed δ; here {over:.1} % of its decision steps are over δ.",
            r.paper_ratio_dp_to_heuristic
        ));
    }
    items
}

pub(super) fn differences_section(b: &mut Vec<Block>, scenario: &Scenario, r: &ReproduceResults) {
    b.push(Block::Heading(
        2,
        "Where this differs from the paper, and why".to_owned(),
    ));
    let mut items = vec![format!(
        "The paper's SLAM ran in player/stage on a real building's corridor with unpublished noise levels. Ours is the simulated scenario `{}`: {} wall segments, {} beacons, a {:.1} m path, and the noise of the scenario table above.",
        scenario.name,
        scenario.world.walls.len(),
        scenario.world.beacons.len(),
        scenario.d0_m()
    )];
    if let Some((action, err)) = worst_increment_error(&r.fit) {
        items.push(format!(
            "The fitted increments α|p|^β differ from the published ones by up to {:.0} % over p ∈ [0.003, 0.015] (largest for {action}; per action in the table of the fit section).",
            100.0 * err
        ));
    }
    if scenario.fit.weighting == crate::model::fit::Weighting::Relative {
        items.push(
            "The regression is weighted least squares with each residual divided by p_k (`[fit] weighting = \"relative\"`); the paper's is ordinary nonlinear least squares. SLAM's one-step errors spread more at high p, so ordinary least squares lets the transitions near δ set the curve; the relative weighting fits every part of the range to the same relative accuracy.".to_owned(),
        );
    }
    if scenario.fit.floor == crate::model::FloorRule::Continuous {
        items.push(
            "Below the floor 0.0005 the fitted power laws act as from the floor, and no action takes p under it (`[fit] floor = \"continuous\"`). The paper's rule maps p below the floor to the floor itself, so in its model a forward drive that starts just under 0.0005 costs nothing, and a DP law can plan back-and-forth moves near the start that SLAM does not repay.".to_owned(),
        );
    }
    let exps = exponents(r);
    if !exps.is_empty() {
        items.push(format!(
            "Fitted exponents β beside the paper's: {exps}. The coefficients depend on the simulated noise and geometry, so they agree with the paper's in kind (forward growth, backward shrinking), not digit for digit."
        ));
    }
    if let Some(h) = r.controller(ControllerKey::Heuristic) {
        items.push(format!(
            "Absolute times differ from the paper's {PAPER_DP_TIME_S:.0} s and {PAPER_HEURISTIC_TIME_S:.0} s because they depend on the noise: here the heuristic turns {:.1} times per run on average and takes {:.0} s. The ratio of the two controllers is the comparable quantity.",
            h.stats.rotations_mean, h.stats.time_mean_s
        ));
    }
    items.extend(bounds_items(scenario, r));
    items.extend(turn_back_item(scenario, &r.controllers));
    items.extend([
        paper_solver_item(r),
        "The paper's heuristic checks p only when an action ends, so it passes δ before turning back; its share of steps with p > δ is in the table. The DP law keeps p ≤ δ on the model, and in SLAM up to the model's error.".to_owned(),
        "The figures are drawn from one seed (the base seed); the table is over all seeds.".to_owned(),
    ]);
    b.push(Block::List(items));
}

/// Whether the fastest of `controllers` that kept within `δ` (reached on every seed, no
/// decision step over `δ`) turned back, as the paper's premise says it must, and if not,
/// whether it turned on the spot at the start instead (the report's differences from the
/// paper); `None` when no controller kept within `δ`.
pub fn turn_back_item(scenario: &Scenario, controllers: &[ControllerResult]) -> Option<String> {
    let within: Vec<_> = controllers
        .iter()
        .filter(|c| {
            c.stats.runs > 0
                && c.stats.reached == c.stats.runs
                && c.stats.share_steps_over_delta == 0.0
        })
        .collect();
    let fastest = within
        .iter()
        .min_by(|a, b| a.stats.time_mean_s.total_cmp(&b.stats.time_mean_s))?;
    let backward = fastest.stats.per_run(|m| m.backward_steps);
    let turning = within
        .iter()
        .filter(|c| c.stats.per_run(|m| m.backward_steps) > 0.0)
        .count();
    let lead = format!(
        "The paper's premise is that the robot must turn back from time to time to keep p ≤ δ. Of the {} controllers here that reached on every seed with no decision step over δ, {turning} drove backward. The fastest of them — {} — took {:.0} s and",
        within.len(),
        fastest.description,
        fastest.stats.time_mean_s
    );
    if backward > 0.0 {
        return Some(format!(
            "{lead} turned back too ({backward:.1} backward drives per run), as the premise says."
        ));
    }
    let at_start = fastest.stats.per_run(|m| m.rotations_at_start);
    if at_start == 0.0 {
        return Some(format!(
            "{lead} never drove backward: in this scenario the fastest way within δ does not turn back."
        ));
    }
    let rotation_s = scenario
        .actions
        .iter()
        .find(|a| a.is_rotation())
        .map_or(0.0, |a| a.duration_s);
    let dp = controllers
        .iter()
        .find(|c| c.key == ControllerKey::Dp)
        .map(|c| c.stats.per_run(|m| m.backward_steps))
        .filter(|&b| b > 0.0)
        .map_or(String::new(), |b| {
            format!(" The DP law on it turns back instead ({b:.1} backward drives per run).")
        });
    Some(format!(
        "{lead} never drove backward. {at_start:.1} of its {:.1} rotations per run were on the spot at the start, before its first drive: about {:.0} scans of the first beacons from a pose known almost exactly, which map them well enough that p then grows slowly all the way. A p-only model cannot represent that, since a rotation leaves p where it is.{dp}",
        fastest.stats.rotations_mean,
        at_start * rotation_s / scenario.sensor.period_s
    ))
}
