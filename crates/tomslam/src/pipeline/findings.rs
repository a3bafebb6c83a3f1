//! Plain-language findings drawn from the numbers of a reproduction (nothing here states a
//! number that was not computed in the run).

use super::evaluate::{ControllerKey, ControllerResult, SweepEntry};
use super::plan::OpenLoopPlan;
use super::solve::Variant;
use crate::mission::monte_carlo::MonteCarloStats;

/// "`T` s mean over the `n` of `N` runs that reached", or that none did.
fn outcome(s: &MonteCarloStats) -> String {
    if s.reached == 0 {
        format!("never reached the destination in {} runs", s.runs)
    } else {
        format!(
            "{:.0} s mean over the {} of {} runs that reached",
            s.time_mean_s, s.reached, s.runs
        )
    }
}

fn stats(c: &[ControllerResult], key: ControllerKey) -> Option<&MonteCarloStats> {
    c.iter().find(|r| r.key == key).map(|r| &r.stats)
}

/// The findings, in report order.
pub fn findings(
    c: &[ControllerResult],
    sweep: &[SweepEntry],
    fitted: Option<&Variant>,
    delta: f64,
) -> Vec<String> {
    let mut out = Vec::new();
    let Some(h) = stats(c, ControllerKey::Heuristic) else {
        return out;
    };
    out.push(format!(
        "The paper's heuristic: {} ({:.1} % of decision steps with p > δ — it checks p only when an action ends, so it turns back only after passing δ).",
        outcome(h),
        100.0 * h.share_steps_over_delta
    ));
    dp_findings(&mut out, c, h, fitted, delta);
    standing_start_findings(&mut out, c, h);
    sweep_findings(&mut out, c, sweep);
    excursion_findings(&mut out, c);
    turn_back_findings(&mut out, c);
    lookahead_findings(&mut out, c);
    out
}

/// A rule-like controller's result, its ratios to the `against` controllers' mean times
/// (each `(key, what)`, shown when that controller reached on every seed), and `how` it works.
fn rule_finding(
    c: &[ControllerResult],
    key: ControllerKey,
    title: &str,
    against: &[(ControllerKey, &str)],
    how: &str,
) -> Option<String> {
    let s = &c.iter().find(|r| r.key == key)?.stats;
    let over: usize = s.summaries.iter().map(|r| r.steps_over_delta).sum();
    let ratios: String = against
        .iter()
        .filter_map(|&(k, what)| {
            stats(c, k)
                .filter(|o| o.reached == o.runs && s.reached > 0 && o.time_mean_s > 0.0)
                .map(|o| format!(", {:.2} of {what}", s.time_mean_s / o.time_mean_s))
        })
        .collect();
    Some(format!(
        "{title} ({}): {} ({} of {} reached, {over} decision steps over δ, {:.1} rotations per run){ratios}. {how}",
        s.controller,
        outcome(s),
        s.reached,
        s.runs,
        s.rotations_mean,
    ))
}

/// The turn-back planner against its base rule and the other δ-respecting baselines.
fn turn_back_findings(out: &mut Vec<String>, c: &[ControllerResult]) {
    out.extend(rule_finding(
        c,
        ControllerKey::TurnBack,
        "The turn-back planner",
        &[
            (ControllerKey::BestExcursion, "its base rule's time"),
            (ControllerKey::BestHysteresis, "the best hysteresis's"),
            (ControllerKey::Dp, "the DP law's"),
        ],
        "At each turn back it runs its base rule's excursion and excursions of other lengths in sampled SLAM futures, the base rule driving on to the destination after each, and takes the fastest on average.",
    ));
}

/// The best excursion rule against the best hysteresis within `δ` and the DP law, on the
/// evaluation seeds.
fn excursion_findings(out: &mut Vec<String>, c: &[ControllerResult]) {
    out.extend(rule_finding(
        c,
        ControllerKey::BestExcursion,
        "The excursion rule picked on the training seeds",
        &[
            (ControllerKey::BestHysteresis, "the best hysteresis's time"),
            (ControllerKey::Dp, "the DP law's"),
        ],
        "It drives slowly on new ground and fast over ground already driven, and turns back when the filter's own one-step prediction would pass δ − margin: it uses the furthest point reached and the filter's covariance, which a p-only model cannot represent.",
    ));
}

/// The DP law after a standing start, against the same law without it and the heuristic.
fn standing_start_findings(out: &mut Vec<String>, c: &[ControllerResult], h: &MonteCarloStats) {
    let (Some(st), Some(d)) = (
        c.iter().find(|r| r.key == ControllerKey::DpStandingStart),
        stats(c, ControllerKey::Dp),
    ) else {
        return;
    };
    let s = &st.stats;
    let ratio = if s.reached > 0 && h.reached > 0 {
        format!(
            ", {:.2} of the heuristic's time",
            s.time_mean_s / h.time_mean_s
        )
    } else {
        String::new()
    };
    let (back_st, back_d) = (
        s.per_run(|m| m.backward_steps),
        d.per_run(|m| m.backward_steps),
    );
    let pays = s.failures == 0 && d.failures == 0 && s.time_mean_s < d.time_mean_s;
    let why = if pays {
        "Turning on the spot at the start, from a pose known exactly, the filter maps the first beacons from every scan, and p then grows more slowly; the law, feeding back on p, turns back less. A p-only model cannot plan the manoeuvre, since a rotation leaves p where it is."
    } else {
        "Here standing still does not pay: the filter gains too little from turning on the spot to repay it (with a viewpoint gate, `[filter] fuse_min_travel_m`, a turn on the spot fuses only the beacons it brings into view, and leaves its heading noise behind)."
    };
    out.push(format!(
        "The {}: {} ({:.1} % of decision steps over δ, {back_st:.1} backward drives per run{ratio}); without the standing start, {} ({back_d:.1} backward drives per run). {why}",
        st.description,
        outcome(s),
        100.0 * s.share_steps_over_delta,
        outcome(d),
    ));
}

fn dp_findings(
    out: &mut Vec<String>,
    c: &[ControllerResult],
    h: &MonteCarloStats,
    fitted: Option<&Variant>,
    delta: f64,
) {
    let d = stats(c, ControllerKey::Dp);
    let Some(v) = fitted else {
        out.push("The DP on the fitted model has no law from the start: with the fitted growth and shrink rates no action sequence keeps p ≤ δ all the way.".to_owned());
        return;
    };
    let Some(d) = d else { return };
    out.push(format!(
        "The DP law on the fitted model: {} ({:.1} % of steps over δ, largest p {:.4} against δ = {delta}). On its own model it is certified at V(0, d0) ∈ [{:.0}, {:.0}] s with the plan {}.",
        outcome(d),
        100.0 * d.share_steps_over_delta,
        d.max_p,
        v.summary.v_lower_s,
        v.summary.v_upper_s,
        v.summary.rollout_actions
    ));
    if let Some(n) = c
        .iter()
        .find(|r| r.key == ControllerKey::Dp)
        .and_then(|r| r.recoveries)
    {
        let steps: usize = d.summaries.iter().map(|s| s.steps).sum();
        out.push(format!(
            "{n} of the DP law's {steps} decision steps ({:.0} %) were recovery: SLAM's p had left the region where the fitted model still sees a way to the destination within δ, and the controller backed up until the law had an action again.",
            100.0 * n as f64 / steps.max(1) as f64
        ));
    }
    if d.failures > 0 || (h.reached > 0 && d.time_mean_s > h.time_mean_s) {
        out.push("Why the DP law does worse than the heuristic here: the paper's model says p_k+1 depends on p_k alone, so backing up over mapped beacons lowers p and 'recharges' the error budget for the next advance. In this simulated corridor that is false. Driving back does lower p, but on the next advance p climbs back to almost the value it had at the same place (see the trajectory figure): the error at a place is set by how well the beacons ahead of it were mapped, and a revisit barely improves them. The law, optimal for its model, therefore turns back and forth where the model promises progress that SLAM does not deliver; the heuristic ignores the model, drives on past δ and gets through. The DP law on the paper's own published coefficients fails the same way, so this is a limit of the p-only model, not of our fit.".to_owned());
    }
}

fn sweep_findings(out: &mut Vec<String>, c: &[ControllerResult], sweep: &[SweepEntry]) {
    let (Some(b), Some(d)) = (
        stats(c, ControllerKey::FastestHysteresis).or(stats(c, ControllerKey::BestHysteresis)),
        stats(c, ControllerKey::Dp),
    ) else {
        return;
    };
    if b.reached == 0 {
        return;
    }
    // Mean times compare only the runs that reached: a DP law that fails on some seeds is
    // slower still than its mean says.
    let verdict = if d.reached == 0 || b.time_mean_s < d.time_mean_s {
        "faster than the DP law"
    } else if d.reached < d.runs {
        "no faster than the DP law on the runs it finished, but the DP law failed on some"
    } else {
        "no faster than the DP law"
    };
    out.push(format!(
        "The fastest fixed-speed hysteresis of the sweep: {} — {verdict} — with {:.1} % of its decision steps over δ (largest p {:.4}): a slow first pass maps the beacons ahead better, an effect of the speed history that a p-only model cannot represent, so the DP cannot plan for it.",
        outcome(b),
        100.0 * b.share_steps_over_delta,
        b.max_p
    ));
    let safe = sweep
        .iter()
        .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
        .min_by(|x, y| x.time_mean_s.total_cmp(&y.time_mean_s));
    out.push(match (safe, stats(c, ControllerKey::BestHysteresis)) {
        (Some(e), evaluated) => {
            let held = evaluated.map_or(String::new(), |v| {
                let over: usize = v.summaries.iter().map(|r| r.steps_over_delta).sum();
                let kept = if v.reached == v.runs && over == 0 {
                    "reaching on every seed within δ".to_owned()
                } else {
                    format!(
                        "{} of {} reached, {over} decision steps over δ",
                        v.reached, v.runs
                    )
                };
                let ratio = if d.reached == d.runs && v.reached > 0 && v.time_mean_s > 0.0 {
                    format!(
                        "; the DP law took {:.2} times as long",
                        d.time_mean_s / v.time_mean_s
                    )
                } else {
                    String::new()
                };
                format!(
                    "; on the evaluation seeds, with every other controller, it took {:.0} s, {kept}{ratio}",
                    v.time_mean_s
                )
            });
            format!(
                "Among sweep settings that never exceeded δ at a decision step on the sweep's own training seeds, the fastest ({} cm/s, rotate back above {:.4}, forward again at {:.4}) took {:.0} s on average there{held}.",
                e.speed_m_per_s * 100.0,
                e.upper,
                e.lower,
                e.time_mean_s,
            )
        }
        (None, _) => "No setting of the hysteresis sweep reached the destination on every training seed without exceeding δ at some decision step.".to_owned(),
    });
}

fn lookahead_findings(out: &mut Vec<String>, c: &[ControllerResult]) {
    if let Some(l) = stats(c, ControllerKey::LookaheadMinError)
        && l.reached < l.runs
    {
        out.push(format!(
            "The one-step look-ahead that minimises the next error bound reached the destination in {} of {} runs: backing up or turning always lowers p more than driving on — the failure the paper's introduction predicts for local rules.",
            l.reached, l.runs
        ));
    }
    if let Some(l) = stats(c, ControllerKey::LookaheadProgress)
        && l.reached < l.runs
    {
        out.push(format!(
            "The greedy-progress look-ahead reached the destination in {} of {} runs: with no plan for when to slow down or turn back, it drives on until no forward action keeps p ≤ δ and then turns in place.",
            l.reached, l.runs
        ));
    }
}

/// How the excursion rules' margin was measured, in one sentence.
pub fn margin_finding(m: &crate::plan::margin::MeasuredMargin) -> String {
    format!(
        "The excursion rules' margin is measured, not guessed: run with no margin on the training seeds ({} runs, {} forward steps), the realised p exceeded the filter's noise-free one-step prediction by at most {:.2e}, so the rules turn back when the predicted next p passes δ − {} (that excess rounded up to a multiple of {:.0e}).",
        m.runs,
        m.steps,
        m.max_excess,
        m.margin,
        crate::plan::margin::MARGIN_QUANTUM
    )
}

/// What the planner found: its closed-loop result against the open-loop plan and against the
/// fastest other controller that never exceeded `δ` at a decision step.
pub fn planner_findings(c: &[ControllerResult], open_loop: Option<&OpenLoopPlan>) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(plan) = open_loop {
        out.push(match plan.time_s {
            Some(t) if plan.outcome == crate::plan::PlanOutcome::SAMPLED => format!(
                "Turning back is necessary here, so the open-loop plan comes from the sampled search: excursion rules in lockstep on sampled futures of the SLAM ({}); {t:.0} s, {}; proved lower bound {:.0} s; largest p over the particles {:.4} within δ (shown on the particles, not proved).",
                if plan.prior_map { "predicting with the scenario's beacons as a prior map" } else { "predicting with only mapped beacons" },
                plan.actions,
                plan.lower_bound_s,
                plan.max_p.unwrap_or(f64::NAN),
            ),
            None if plan.outcome == crate::plan::PlanOutcome::SAMPLED => "Turning back is necessary here, and the sampled search found no excursion rule with which every particle reaches within δ.".to_owned(),
            Some(t) => format!(
                "The open-loop plan from the start on the filter's own covariance recursion ({}, {}): {t:.0} s, {}; proved lower bound {:.0} s; predicted largest p {:.4} under δ − margin (margin {}).",
                plan.outcome,
                if plan.prior_map { "the scenario's beacons as a prior map" } else { "only mapped beacons" },
                plan.actions,
                plan.lower_bound_s,
                plan.max_p.unwrap_or(f64::NAN),
                plan.margin
            ),
            None if plan.outcome == "infeasible" => "The covariance planner found no plan from the start (infeasible): no action sequence keeps the predicted p within δ − margin.".to_owned(),
            None => format!(
                "The covariance planner found no plan from the start ({}): none within its budget of {} expansions, with a proved lower bound of {:.0} s.",
                plan.outcome, plan.expanded, plan.lower_bound_s
            ),
        });
    }
    let Some(p) = c.iter().find(|r| r.key == ControllerKey::Planner) else {
        return out;
    };
    let s = &p.stats;
    let mut line = format!(
        "The receding-horizon planner: {} ({:.1} % of decision steps over δ, largest p {:.4})",
        outcome(s),
        100.0 * s.share_steps_over_delta,
        s.max_p
    );
    if let Some(g) = p.gap_to_plan_s {
        line.push_str(&format!(", {g:+.1} s from the open-loop plan"));
    }
    let safe_rival = c
        .iter()
        .filter(|r| r.key != ControllerKey::Planner)
        .filter(|r| r.stats.failures == 0 && r.stats.share_steps_over_delta == 0.0)
        .min_by(|a, b| a.stats.time_mean_s.total_cmp(&b.stats.time_mean_s));
    match safe_rival {
        Some(r) if s.reached == 0 => line.push_str(&format!(
            "; the fastest other controller that never exceeded δ, {}, took {:.0} s.",
            r.description, r.stats.time_mean_s
        )),
        Some(r) => line.push_str(&format!(
            "; the fastest other controller that never exceeded δ, {}, took {:.0} s (planner / it = {:.2}).",
            r.description,
            r.stats.time_mean_s,
            s.time_mean_s / r.stats.time_mean_s
        )),
        None => line.push_str("; no other controller reached the destination on every seed without exceeding δ at a decision step."),
    }
    out.push(line);
    let stopped: Vec<&str> = s
        .summaries
        .iter()
        .filter_map(|m| match &m.outcome {
            crate::mission::Outcome::ControllerStopped { reason } => Some(reason.as_str()),
            _ => None,
        })
        .collect();
    if let Some(first) = stopped.first() {
        out.push(format!(
            "{} of the planner's {} runs ended with the planner stopping the run (the first: {first}).",
            stopped.len(),
            s.runs
        ));
    }
    if let Some(n) = p.recoveries.filter(|&n| n > 0) {
        out.push(format!(
            "{n} of the planner's decision steps found no plan within δ − margin and took its fallback (the allowed action with the smallest predicted next p)."
        ));
    }
    out
}

/// The two-model controller (Section V) against the DP law on the pooled model, same seeds.
pub fn two_model_findings(c: &[ControllerResult]) -> Vec<String> {
    let get = |k| c.iter().find(|r| r.key == k);
    let (Some(two), Some(pooled)) = (get(ControllerKey::DpTwoModels), get(ControllerKey::Dp))
    else {
        return Vec::new();
    };
    let steps = |r: &ControllerResult| r.stats.summaries.iter().map(|s| s.steps).sum::<usize>();
    let line = |r: &ControllerResult| {
        format!(
            "{} ({:.1} % of decision steps over δ, {} of {} decision steps recovery, {:.1} rotations per run)",
            outcome(&r.stats),
            100.0 * r.stats.share_steps_over_delta,
            r.recoveries.unwrap_or(0),
            steps(r),
            r.stats.rotations_mean
        )
    };
    vec![format!(
        "Separate models for new ground and for revisits (the paper's Section V), their two DP laws switched by whether the next forward action passes the furthest point reached: {}; the DP law on the pooled model, same seeds: {}.",
        line(two),
        line(pooled)
    )]
}
