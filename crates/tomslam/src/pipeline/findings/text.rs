//! The plain-language text of each [`Finding`]: one sentence or short paragraph with the
//! finding's numbers.

use super::{
    DpLaw, Evaluated, Finding, LawRuns, PlannerResult, Rule, RuleResult, Runs, SafeSetting,
    StandingStart, SweepVerdict,
};
use crate::pipeline::plan::OpenLoopPlan;
use crate::plan::margin::{MARGIN_QUANTUM, MeasuredMargin};
use std::fmt::{self, Display, Formatter};

/// "`T` s mean over the `n` of `N` runs that reached", or that none did.
impl Display for Runs {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        if self.reached == 0 {
            write!(f, "never reached the destination in {} runs", self.runs)
        } else {
            write!(
                f,
                "{:.0} s mean over the {} of {} runs that reached",
                self.time_mean_s, self.reached, self.runs
            )
        }
    }
}

const DP_WORSE: &str = "Why the DP law does worse than the heuristic here: the paper's model says p_k+1 depends on p_k alone, so backing up over mapped beacons lowers p and 'recharges' the error budget for the next advance. In this simulated corridor that is false. Driving back does lower p, but on the next advance p climbs back to almost the value it had at the same place (see the trajectory figure): the error at a place is set by how well the beacons ahead of it were mapped, and a revisit barely improves them. The law, optimal for its model, therefore turns back and forth where the model promises progress that SLAM does not deliver; the heuristic ignores the model, drives on past δ and gets through. The DP law on the paper's own published coefficients fails the same way, so this is a limit of the p-only model, not of our fit.";

impl Display for Finding {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        match self {
            Finding::Heuristic {
                runs,
                share_over_delta,
            } => write!(
                f,
                "The paper's heuristic: {runs} ({:.1} % of decision steps with p > δ — it checks p only when an action ends, so it turns back only after passing δ).",
                100.0 * share_over_delta
            ),
            Finding::DpNoLaw => f.write_str(
                "The DP on the fitted model has no law from the start: with the fitted growth and shrink rates no action sequence keeps p ≤ δ all the way.",
            ),
            Finding::DpLaw(d) => d.fmt(f),
            Finding::DpRecoveries { recoveries, steps } => write!(
                f,
                "{recoveries} of the DP law's {steps} decision steps ({:.0} %) were recovery: SLAM's p had left the region where the fitted model still sees a way to the destination within δ, and the controller backed up until the law had an action again.",
                100.0 * *recoveries as f64 / (*steps).max(1) as f64
            ),
            Finding::DpWorseThanHeuristic => f.write_str(DP_WORSE),
            Finding::StandingStart(s) => s.fmt(f),
            Finding::FastestHysteresis {
                runs,
                verdict,
                share_over_delta,
                max_p,
            } => write!(
                f,
                "The fastest fixed-speed hysteresis of the sweep: {runs} — {} — with {:.1} % of its decision steps over δ (largest p {max_p:.4}): a slow first pass maps the beacons ahead better, an effect of the speed history that a p-only model cannot represent, so the DP cannot plan for it.",
                verdict.text(),
                100.0 * share_over_delta,
            ),
            Finding::SafeSweepSetting(e) => e.fmt(f),
            Finding::NoSafeSweepSetting => f.write_str(
                "No setting of the hysteresis sweep reached the destination on every training seed without exceeding δ at some decision step.",
            ),
            Finding::Rule(r) => r.fmt(f),
            Finding::LookaheadMinError { reached, runs } => write!(
                f,
                "The one-step look-ahead that minimises the next error bound reached the destination in {reached} of {runs} runs: backing up or turning always lowers p more than driving on — the failure the paper's introduction predicts for local rules.",
            ),
            Finding::LookaheadProgress { reached, runs } => write!(
                f,
                "The greedy-progress look-ahead reached the destination in {reached} of {runs} runs: with no plan for when to slow down or turn back, it drives on until no forward action keeps p ≤ δ and then turns in place.",
            ),
            Finding::LawOnlyThroughFloor { low_floor } => write!(
                f,
                "The fitted model's law from the start exists only through the paper's floor rule: refitted with the floor at p = {low_floor} instead of 0.0005, the same data give no law from the start. Below the floor every action maps p to the floor itself, so in the model a drive that starts below 0.0005 costs almost nothing; the law's plan shuttles near the start to use that, and SLAM does not follow it."
            ),
            Finding::Margin(m) => margin(f, m),
            Finding::OpenLoop(plan) => open_loop(f, plan),
            Finding::Planner(p) => p.fmt(f),
            Finding::PlannerStopped {
                stopped,
                runs,
                first,
            } => write!(
                f,
                "{stopped} of the planner's {runs} runs ended with the planner stopping the run (the first: {first}).",
            ),
            Finding::PlannerFallbacks { steps } => write!(
                f,
                "{steps} of the planner's decision steps found no plan within δ − margin and took its fallback (the allowed action with the smallest predicted next p)."
            ),
            Finding::TwoModels { two, pooled } => write!(
                f,
                "Separate models for new ground and for revisits (the paper's Section V), their two DP laws switched by whether the next forward action passes the furthest point reached: {two}; the DP law on the pooled model, same seeds: {pooled}.",
            ),
        }
    }
}

impl Display for DpLaw {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let DpLaw {
            runs,
            share_over_delta,
            max_p,
            delta,
            v_lower_s,
            v_upper_s,
            plan,
        } = self;
        write!(
            f,
            "The DP law on the fitted model: {runs} ({:.1} % of steps over δ, largest p {max_p:.4} against δ = {delta}). On its own model it is certified at V(0, d0) ∈ [{v_lower_s:.0}, {v_upper_s:.0}] s with the plan {plan}.",
            100.0 * share_over_delta,
        )
    }
}

impl Display for SafeSetting {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let SafeSetting {
            speed_m_per_s,
            upper,
            lower,
            time_mean_s,
            evaluated,
        } = self;
        write!(
            f,
            "Among sweep settings that never exceeded δ at a decision step on the sweep's own training seeds, the fastest ({} cm/s, rotate back above {upper:.4}, forward again at {lower:.4}) took {time_mean_s:.0} s on average there{}.",
            speed_m_per_s * 100.0,
            evaluated.as_ref().map_or(String::new(), held),
        )
    }
}

impl SweepVerdict {
    fn text(self) -> &'static str {
        match self {
            SweepVerdict::Faster => "faster than the DP law",
            SweepVerdict::NoFasterButDpFailed => {
                "no faster than the DP law on the runs it finished, but the DP law failed on some"
            }
            SweepVerdict::NoFaster => "no faster than the DP law",
        }
    }
}

/// How the fastest δ-respecting sweep setting held on the evaluation seeds.
fn held(v: &Evaluated) -> String {
    let over = v.steps_over_delta;
    let kept = if v.reached == v.runs && over == 0 {
        "reaching on every seed within δ".to_owned()
    } else {
        format!(
            "{} of {} reached, {over} decision steps over δ",
            v.reached, v.runs
        )
    };
    let ratio = v.dp_ratio.map_or(String::new(), |r| {
        format!("; the DP law took {r:.2} times as long")
    });
    format!(
        "; on the evaluation seeds, with every other controller, it took {:.0} s, {kept}{ratio}",
        v.time_mean_s
    )
}

impl Display for StandingStart {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let ratio = self.ratio_to_heuristic.map_or(String::new(), |r| {
            format!(", {r:.2} of the heuristic's time")
        });
        let why = if self.pays {
            "Turning on the spot at the start, from a pose known exactly, the filter maps the first beacons from every scan, and p then grows more slowly; the law, feeding back on p, turns back less. A p-only model cannot plan the manoeuvre, since a rotation leaves p where it is."
        } else {
            "Here standing still does not pay: the filter gains too little from turning on the spot to repay it (with a viewpoint gate, `[filter] fuse_min_travel_m`, a turn on the spot fuses only the beacons it brings into view, and leaves its heading noise behind)."
        };
        write!(
            f,
            "The {}: {} ({:.1} % of decision steps over δ, {:.1} backward drives per run{ratio}); without the standing start, {} ({:.1} backward drives per run). {why}",
            self.description,
            self.runs,
            100.0 * self.share_over_delta,
            self.backward_per_run,
            self.without,
            self.without_backward_per_run,
        )
    }
}

impl Display for RuleResult {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let (title, how) = match self.rule {
            Rule::TurnBack => (
                "The turn-back planner",
                "At each turn back it runs its base rule's excursion and excursions of other lengths in sampled SLAM futures, the base rule driving on to the destination after each, and takes the fastest on average.",
            ),
            Rule::BestExcursion => (
                "The excursion rule picked on the training seeds",
                "It drives slowly on new ground and fast over ground already driven, and turns back when the filter's own one-step prediction would pass δ − margin: it uses the furthest point reached and the filter's covariance, which a p-only model cannot represent.",
            ),
        };
        let against = self.rule.against();
        let ratios: String = self
            .ratios
            .iter()
            .filter_map(|(k, r)| {
                let (_, what) = against.iter().find(|(a, _)| a == k)?;
                Some(format!(", {r:.2} of {what}"))
            })
            .collect();
        write!(
            f,
            "{title} ({}): {} ({} of {} reached, {} decision steps over δ, {:.1} rotations per run){ratios}. {how}",
            self.controller,
            self.runs,
            self.runs.reached,
            self.runs.runs,
            self.steps_over_delta,
            self.rotations_mean,
        )
    }
}

/// How the excursion rules' margin was measured, in one sentence.
fn margin(f: &mut Formatter<'_>, m: &MeasuredMargin) -> fmt::Result {
    write!(
        f,
        "The excursion rules' margin is measured, not guessed: run with no margin on the training seeds ({} runs, {} forward steps), the realised p exceeded the filter's noise-free one-step prediction by at most {:.2e}, so the rules turn back when the predicted next p passes δ − {} (that excess rounded up to a multiple of {:.0e}).",
        m.runs, m.steps, m.max_excess, m.margin, MARGIN_QUANTUM
    )
}

/// The open-loop plan from the start, or why there is none.
fn open_loop(f: &mut Formatter<'_>, plan: &OpenLoopPlan) -> fmt::Result {
    let sampled = plan.outcome == crate::plan::PlanOutcome::SAMPLED;
    match plan.time_s {
        Some(t) if sampled => write!(
            f,
            "Turning back is necessary here, so the open-loop plan comes from the sampled search: excursion rules in lockstep on sampled futures of the SLAM ({}); {t:.0} s, {}; proved lower bound {:.0} s; largest p over the particles {:.4} within δ (shown on the particles, not proved).",
            if plan.prior_map {
                "predicting with the scenario's beacons as a prior map"
            } else {
                "predicting with only mapped beacons"
            },
            plan.actions,
            plan.lower_bound_s,
            plan.max_p.unwrap_or(f64::NAN),
        ),
        None if sampled => f.write_str(
            "Turning back is necessary here, and the sampled search found no excursion rule with which every particle reaches within δ.",
        ),
        Some(t) => write!(
            f,
            "The open-loop plan from the start on the filter's own covariance recursion ({}, {}): {t:.0} s, {}; proved lower bound {:.0} s; predicted largest p {:.4} under δ − margin (margin {}).",
            plan.outcome,
            if plan.prior_map {
                "the scenario's beacons as a prior map"
            } else {
                "only mapped beacons"
            },
            plan.actions,
            plan.lower_bound_s,
            plan.max_p.unwrap_or(f64::NAN),
            plan.margin
        ),
        None if plan.outcome == "infeasible" => f.write_str(
            "The covariance planner found no plan from the start (infeasible): no action sequence keeps the predicted p within δ − margin.",
        ),
        None => write!(
            f,
            "The covariance planner found no plan from the start ({}): none within its budget of {} expansions, with a proved lower bound of {:.0} s.",
            plan.outcome, plan.expanded, plan.lower_bound_s
        ),
    }
}

impl Display for PlannerResult {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "The receding-horizon planner: {} ({:.1} % of decision steps over δ, largest p {:.4})",
            self.runs,
            100.0 * self.share_over_delta,
            self.max_p
        )?;
        if let Some(g) = self.gap_to_plan_s {
            write!(f, ", {g:+.1} s from the open-loop plan")?;
        }
        match &self.rival {
            Some(r) if self.runs.reached == 0 => write!(
                f,
                "; the fastest other controller that never exceeded δ, {}, took {:.0} s.",
                r.description, r.time_mean_s
            ),
            Some(r) => write!(
                f,
                "; the fastest other controller that never exceeded δ, {}, took {:.0} s (planner / it = {:.2}).",
                r.description,
                r.time_mean_s,
                self.runs.time_mean_s / r.time_mean_s
            ),
            None => f.write_str(
                "; no other controller reached the destination on every seed without exceeding δ at a decision step.",
            ),
        }
    }
}

impl Display for LawRuns {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({:.1} % of decision steps over δ, {} of {} decision steps recovery, {:.1} rotations per run)",
            self.runs,
            100.0 * self.share_over_delta,
            self.recoveries,
            self.steps,
            self.rotations_mean
        )
    }
}
