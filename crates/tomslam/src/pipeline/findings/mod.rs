//! Findings drawn from the numbers of a reproduction, as typed values: which controller did
//! what, with the numbers the run computed (nothing here states a number that was not
//! computed in the run). Each [`Finding`]'s plain-language text is its `Display`, which the
//! reports render and `results.json` holds.

mod text;

use super::evaluate::{ControllerKey, ControllerResult, SweepEntry};
use super::plan::OpenLoopPlan;
use super::solve::DpSummary;
use crate::mission::monte_carlo::MonteCarloStats;
use crate::plan::margin::MeasuredMargin;
use serde::{Serialize, Serializer};

/// How a controller's runs ended: the mean time over the runs that reached, of how many.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Runs {
    /// Runs that reached the destination.
    pub reached: usize,
    /// Runs made.
    pub runs: usize,
    /// Mean time over the runs that reached (s).
    pub time_mean_s: f64,
}

impl Runs {
    fn of(s: &MonteCarloStats) -> Self {
        Self {
            reached: s.reached,
            runs: s.runs,
            time_mean_s: s.time_mean_s,
        }
    }
}

/// How the fastest hysteresis of the sweep compares with the DP law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepVerdict {
    /// Faster than the DP law (or the DP law never reached).
    Faster,
    /// No faster on the runs it finished, but the DP law failed on some.
    NoFasterButDpFailed,
    /// No faster than the DP law.
    NoFaster,
}

/// The fastest δ-respecting setting of the sweep as it held on the evaluation seeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluated {
    /// Its mean time on the evaluation seeds (s).
    pub time_mean_s: f64,
    /// Runs that reached.
    pub reached: usize,
    /// Runs made.
    pub runs: usize,
    /// Decision steps over δ, over all runs.
    pub steps_over_delta: usize,
    /// The DP law's mean time over this one's, when the DP law reached on every seed.
    pub dp_ratio: Option<f64>,
}

/// A rule-like controller that a finding describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// The turn-back planner on the best excursion rule.
    TurnBack,
    /// The excursion rule picked on the training seeds.
    BestExcursion,
}

/// A rule-like controller's result and its ratios to other controllers.
#[derive(Clone, Debug, PartialEq)]
pub struct RuleResult {
    /// Which rule.
    pub rule: Rule,
    /// Its controller name.
    pub controller: String,
    /// Its runs.
    pub runs: Runs,
    /// Decision steps over δ, over all runs.
    pub steps_over_delta: usize,
    /// Mean rotations per run.
    pub rotations_mean: f64,
    /// Its mean time over that of each controller compared with (in [`Rule::against`]'s
    /// order), for those that reached on every seed.
    pub ratios: Vec<(ControllerKey, f64)>,
}

impl Rule {
    /// The controllers a rule is compared with, each with what its ratio is of.
    pub fn against(self) -> &'static [(ControllerKey, &'static str)] {
        match self {
            Rule::TurnBack => &[
                (ControllerKey::BestExcursion, "its base rule's time"),
                (ControllerKey::BestHysteresis, "the best hysteresis's"),
                (ControllerKey::Dp, "the DP law's"),
            ],
            Rule::BestExcursion => &[
                (ControllerKey::BestHysteresis, "the best hysteresis's time"),
                (ControllerKey::Dp, "the DP law's"),
            ],
        }
    }

    fn key(self) -> ControllerKey {
        match self {
            Rule::TurnBack => ControllerKey::TurnBack,
            Rule::BestExcursion => ControllerKey::BestExcursion,
        }
    }
}

/// The fastest other controller that never exceeded δ at a decision step.
#[derive(Clone, Debug, PartialEq)]
pub struct Rival {
    /// Its description.
    pub description: String,
    /// Its mean time (s).
    pub time_mean_s: f64,
}

/// The receding-horizon planner's closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerResult {
    /// Its runs.
    pub runs: Runs,
    /// Share of decision steps over δ.
    pub share_over_delta: f64,
    /// Largest `p_k`.
    pub max_p: f64,
    /// Its mean time minus the open-loop plan's (s).
    pub gap_to_plan_s: Option<f64>,
    /// The fastest other controller within δ, if any.
    pub rival: Option<Rival>,
}

/// A DP law's runs, as the Section V finding compares them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawRuns {
    /// Its runs.
    pub runs: Runs,
    /// Share of decision steps over δ.
    pub share_over_delta: f64,
    /// Decision steps taken by recovery.
    pub recoveries: usize,
    /// Decision steps over all runs.
    pub steps: usize,
    /// Mean rotations per run.
    pub rotations_mean: f64,
}

/// The DP law after a standing start against the same law without it.
#[derive(Clone, Debug, PartialEq)]
pub struct StandingStart {
    /// The controller's description.
    pub description: String,
    /// Its runs.
    pub runs: Runs,
    /// Its share of decision steps over δ.
    pub share_over_delta: f64,
    /// Its backward drives per run.
    pub backward_per_run: f64,
    /// Its mean time over the heuristic's, when both reached.
    pub ratio_to_heuristic: Option<f64>,
    /// The law without the standing start: its runs.
    pub without: Runs,
    /// The law without the standing start: backward drives per run.
    pub without_backward_per_run: f64,
    /// Whether the standing start paid (no failures either way, and faster).
    pub pays: bool,
}

/// The DP law on the fitted model, and its certified bracket on its own model.
#[derive(Clone, Debug, PartialEq)]
pub struct DpLaw {
    /// Its runs.
    pub runs: Runs,
    /// Share of decision steps over δ.
    pub share_over_delta: f64,
    /// Largest `p_k`.
    pub max_p: f64,
    /// The bound δ.
    pub delta: f64,
    /// Lower end of `V(0, d0)` (s).
    pub v_lower_s: f64,
    /// Upper end of `V(0, d0)` (s).
    pub v_upper_s: f64,
    /// The law's plan on its model, run-length encoded.
    pub plan: String,
}

/// The fastest sweep setting that never exceeded δ on the training seeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafeSetting {
    /// Its speed (m/s).
    pub speed_m_per_s: f64,
    /// Its upper threshold.
    pub upper: f64,
    /// Its lower threshold.
    pub lower: f64,
    /// Its mean time on the training seeds (s).
    pub time_mean_s: f64,
    /// How it held on the evaluation seeds, if it was evaluated.
    pub evaluated: Option<Evaluated>,
}

/// One finding of a reproduction, in report order within [`ReproduceResults::findings`]
/// (`crate::pipeline::ReproduceResults`); its text is its `Display`, and it is written to
/// `results.json` as that text.
///
/// [`ReproduceResults::findings`]: crate::pipeline::ReproduceResults::findings
#[derive(Clone, Debug, PartialEq)]
pub enum Finding {
    /// The paper's heuristic: its runs and share of decision steps over δ.
    Heuristic {
        /// Its runs.
        runs: Runs,
        /// Share of decision steps over δ.
        share_over_delta: f64,
    },
    /// The DP on the fitted model has no law from the start.
    DpNoLaw,
    /// The DP law on the fitted model, and its certified bracket on its own model.
    DpLaw(DpLaw),
    /// The DP law's decision steps taken by recovery.
    DpRecoveries {
        /// Recovery steps.
        recoveries: usize,
        /// Decision steps over all runs.
        steps: usize,
    },
    /// The DP law fails or is slower than the heuristic: why, in the p-only model's terms.
    DpWorseThanHeuristic,
    /// The DP law after a standing start.
    StandingStart(StandingStart),
    /// The fastest hysteresis of the sweep against the DP law.
    FastestHysteresis {
        /// Its runs.
        runs: Runs,
        /// How it compares with the DP law.
        verdict: SweepVerdict,
        /// Share of decision steps over δ.
        share_over_delta: f64,
        /// Largest `p_k`.
        max_p: f64,
    },
    /// The fastest sweep setting that never exceeded δ on the training seeds.
    SafeSweepSetting(SafeSetting),
    /// No sweep setting reached on every training seed within δ.
    NoSafeSweepSetting,
    /// A rule-like controller: the turn-back planner or the best excursion rule.
    Rule(RuleResult),
    /// The look-ahead that minimises the next `p` missed the destination on some seeds.
    LookaheadMinError {
        /// Runs that reached.
        reached: usize,
        /// Runs made.
        runs: usize,
    },
    /// The greedy-progress look-ahead missed the destination on some seeds.
    LookaheadProgress {
        /// Runs that reached.
        reached: usize,
        /// Runs made.
        runs: usize,
    },
    /// The fitted law exists only through the paper's floor rule.
    LawOnlyThroughFloor {
        /// The lowered floor with which the same data give no law.
        low_floor: f64,
    },
    /// How the excursion rules' margin was measured.
    Margin(MeasuredMargin),
    /// The open-loop plan from the start (or its absence).
    OpenLoop(OpenLoopPlan),
    /// The receding-horizon planner's closed loop.
    Planner(PlannerResult),
    /// Runs that the planner stopped.
    PlannerStopped {
        /// Runs stopped.
        stopped: usize,
        /// Runs made.
        runs: usize,
        /// The first stop's reason.
        first: String,
    },
    /// Decision steps that took the planner's fallback.
    PlannerFallbacks {
        /// Those steps.
        steps: usize,
    },
    /// The two-model controller (Section V) against the DP law on the pooled model.
    TwoModels {
        /// The two-model controller.
        two: LawRuns,
        /// The DP law on the pooled model.
        pooled: LawRuns,
    },
}

impl Serialize for Finding {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

fn stats(c: &[ControllerResult], key: ControllerKey) -> Option<&MonteCarloStats> {
    c.iter().find(|r| r.key == key).map(|r| &r.stats)
}

/// Decision steps over δ, over all of a controller's runs.
fn steps_over(s: &MonteCarloStats) -> usize {
    s.summaries.iter().map(|r| r.steps_over_delta).sum()
}

/// What the findings are drawn from: the numbers of a reproduction's results.
#[derive(Clone, Copy)]
pub struct Sources<'a> {
    /// Every controller's result.
    pub controllers: &'a [ControllerResult],
    /// The hysteresis sweep on its training seeds.
    pub sweep: &'a [SweepEntry],
    /// The DP on the fitted model, if it has a law from the start.
    pub dp: Option<&'a DpSummary>,
    /// The bound δ.
    pub delta: f64,
    /// The open-loop plan from the start, if there is one.
    pub open_loop: Option<&'a OpenLoopPlan>,
    /// The excursion rules' measured margin, if measured.
    pub excursion_margin: Option<&'a MeasuredMargin>,
    /// The lowered floor with which the same data give no law, when the fitted law exists
    /// only through the paper's floor rule.
    pub law_only_through_floor: Option<f64>,
}

/// Every finding, in report order: the planner's, the heuristic's and the DP law's, the
/// baselines', the excursion rules' margin, the Section V option's, and the floor check's.
pub fn of(r: Sources<'_>) -> Vec<Finding> {
    let mut out = planner_findings(r.controllers, r.open_loop);
    out.extend(findings(r.controllers, r.sweep, r.dp, r.delta));
    out.extend(r.excursion_margin.cloned().map(Finding::Margin));
    out.extend(two_model_finding(r.controllers));
    out.extend(
        r.law_only_through_floor
            .map(|low_floor| Finding::LawOnlyThroughFloor { low_floor }),
    );
    out
}

/// The findings of the heuristic, the DP law and the baselines, in report order.
fn findings(
    c: &[ControllerResult],
    sweep: &[SweepEntry],
    fitted: Option<&DpSummary>,
    delta: f64,
) -> Vec<Finding> {
    let mut out = Vec::new();
    let Some(h) = stats(c, ControllerKey::Heuristic) else {
        return out;
    };
    out.push(Finding::Heuristic {
        runs: Runs::of(h),
        share_over_delta: h.share_steps_over_delta,
    });
    dp_findings(&mut out, c, h, fitted, delta);
    out.extend(standing_start_finding(c, h));
    sweep_findings(&mut out, c, sweep);
    out.extend(rule_finding(c, Rule::BestExcursion));
    out.extend(rule_finding(c, Rule::TurnBack));
    lookahead_findings(&mut out, c);
    out
}

/// A rule-like controller's result and its ratios to the controllers of [`Rule::against`]
/// that reached on every seed.
fn rule_finding(c: &[ControllerResult], rule: Rule) -> Option<Finding> {
    let r = c.iter().find(|r| r.key == rule.key())?;
    let s = &r.stats;
    let ratios = rule
        .against()
        .iter()
        .filter_map(|&(k, _)| {
            stats(c, k)
                .filter(|o| o.reached == o.runs && s.reached > 0 && o.time_mean_s > 0.0)
                .map(|o| (k, s.time_mean_s / o.time_mean_s))
        })
        .collect();
    Some(Finding::Rule(RuleResult {
        rule,
        controller: s.controller.clone(),
        runs: Runs::of(s),
        steps_over_delta: steps_over(s),
        rotations_mean: s.rotations_mean,
        ratios,
    }))
}

/// The DP law after a standing start, against the same law without it and the heuristic.
fn standing_start_finding(c: &[ControllerResult], h: &MonteCarloStats) -> Option<Finding> {
    let st = c.iter().find(|r| r.key == ControllerKey::DpStandingStart)?;
    let d = stats(c, ControllerKey::Dp)?;
    let s = &st.stats;
    Some(Finding::StandingStart(StandingStart {
        description: st.description.clone(),
        runs: Runs::of(s),
        share_over_delta: s.share_steps_over_delta,
        backward_per_run: s.per_run(|m| m.backward_steps),
        ratio_to_heuristic: (s.reached > 0 && h.reached > 0).then(|| s.time_mean_s / h.time_mean_s),
        without: Runs::of(d),
        without_backward_per_run: d.per_run(|m| m.backward_steps),
        pays: s.failures == 0 && d.failures == 0 && s.time_mean_s < d.time_mean_s,
    }))
}

fn dp_findings(
    out: &mut Vec<Finding>,
    c: &[ControllerResult],
    h: &MonteCarloStats,
    fitted: Option<&DpSummary>,
    delta: f64,
) {
    let d = stats(c, ControllerKey::Dp);
    let Some(v) = fitted else {
        out.push(Finding::DpNoLaw);
        return;
    };
    let Some(d) = d else { return };
    out.push(Finding::DpLaw(DpLaw {
        runs: Runs::of(d),
        share_over_delta: d.share_steps_over_delta,
        max_p: d.max_p,
        delta,
        v_lower_s: v.v_lower_s,
        v_upper_s: v.v_upper_s,
        plan: v.rollout_actions.clone(),
    }));
    if let Some(n) = c
        .iter()
        .find(|r| r.key == ControllerKey::Dp)
        .and_then(|r| r.recoveries)
    {
        out.push(Finding::DpRecoveries {
            recoveries: n,
            steps: d.summaries.iter().map(|s| s.steps).sum(),
        });
    }
    if d.failures > 0 || (h.reached > 0 && d.time_mean_s > h.time_mean_s) {
        out.push(Finding::DpWorseThanHeuristic);
    }
}

fn sweep_findings(out: &mut Vec<Finding>, c: &[ControllerResult], sweep: &[SweepEntry]) {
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
        SweepVerdict::Faster
    } else if d.reached < d.runs {
        SweepVerdict::NoFasterButDpFailed
    } else {
        SweepVerdict::NoFaster
    };
    out.push(Finding::FastestHysteresis {
        runs: Runs::of(b),
        verdict,
        share_over_delta: b.share_steps_over_delta,
        max_p: b.max_p,
    });
    let safe = sweep
        .iter()
        .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
        .min_by(|x, y| x.time_mean_s.total_cmp(&y.time_mean_s));
    out.push(match safe {
        Some(e) => Finding::SafeSweepSetting(SafeSetting {
            speed_m_per_s: e.speed_m_per_s,
            upper: e.upper,
            lower: e.lower,
            time_mean_s: e.time_mean_s,
            evaluated: stats(c, ControllerKey::BestHysteresis).map(|v| Evaluated {
                time_mean_s: v.time_mean_s,
                reached: v.reached,
                runs: v.runs,
                steps_over_delta: steps_over(v),
                dp_ratio: (d.reached == d.runs && v.reached > 0 && v.time_mean_s > 0.0)
                    .then(|| d.time_mean_s / v.time_mean_s),
            }),
        }),
        None => Finding::NoSafeSweepSetting,
    });
}

fn lookahead_findings(out: &mut Vec<Finding>, c: &[ControllerResult]) {
    if let Some(l) = stats(c, ControllerKey::LookaheadMinError)
        && l.reached < l.runs
    {
        out.push(Finding::LookaheadMinError {
            reached: l.reached,
            runs: l.runs,
        });
    }
    if let Some(l) = stats(c, ControllerKey::LookaheadProgress)
        && l.reached < l.runs
    {
        out.push(Finding::LookaheadProgress {
            reached: l.reached,
            runs: l.runs,
        });
    }
}

/// What the planner found: its closed-loop result against the open-loop plan and against the
/// fastest other controller that never exceeded `δ` at a decision step.
fn planner_findings(c: &[ControllerResult], open_loop: Option<&OpenLoopPlan>) -> Vec<Finding> {
    let mut out: Vec<Finding> = open_loop
        .cloned()
        .map(Finding::OpenLoop)
        .into_iter()
        .collect();
    let Some(p) = c.iter().find(|r| r.key == ControllerKey::Planner) else {
        return out;
    };
    let s = &p.stats;
    let rival = c
        .iter()
        .filter(|r| r.key != ControllerKey::Planner)
        .filter(|r| r.stats.failures == 0 && r.stats.share_steps_over_delta == 0.0)
        .min_by(|a, b| a.stats.time_mean_s.total_cmp(&b.stats.time_mean_s))
        .map(|r| Rival {
            description: r.description.clone(),
            time_mean_s: r.stats.time_mean_s,
        });
    out.push(Finding::Planner(PlannerResult {
        runs: Runs::of(s),
        share_over_delta: s.share_steps_over_delta,
        max_p: s.max_p,
        gap_to_plan_s: p.gap_to_plan_s,
        rival,
    }));
    let stopped: Vec<&str> = s
        .summaries
        .iter()
        .filter_map(|m| match &m.outcome {
            crate::mission::Outcome::ControllerStopped { reason } => Some(reason.as_str()),
            _ => None,
        })
        .collect();
    if let Some(first) = stopped.first() {
        out.push(Finding::PlannerStopped {
            stopped: stopped.len(),
            runs: s.runs,
            first: (*first).to_owned(),
        });
    }
    if let Some(n) = p.recoveries.filter(|&n| n > 0) {
        out.push(Finding::PlannerFallbacks { steps: n });
    }
    out
}

/// The two-model controller (Section V) against the DP law on the pooled model, same seeds.
fn two_model_finding(c: &[ControllerResult]) -> Option<Finding> {
    let get = |k| c.iter().find(|r| r.key == k);
    let (two, pooled) = (get(ControllerKey::DpTwoModels)?, get(ControllerKey::Dp)?);
    let law = |r: &ControllerResult| LawRuns {
        runs: Runs::of(&r.stats),
        share_over_delta: r.stats.share_steps_over_delta,
        recoveries: r.recoveries.unwrap_or(0),
        steps: r.stats.summaries.iter().map(|s| s.steps).sum(),
        rotations_mean: r.stats.rotations_mean,
    };
    Some(Finding::TwoModels {
        two: law(two),
        pooled: law(pooled),
    })
}
