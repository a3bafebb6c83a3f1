//! The report's sections from the results to the scenario: results, planner, figures, fit
//! (with the new-ground and revisit models), dynamic programming, baseline sweep, scenario.

use super::Block;
use super::differences::bound_rule;
use super::tables::{INCREMENT_AT, fit_table, header, published_table, results_table, s0};
use crate::pipeline::{ControllerKey, ReproduceResults, Timings};
use crate::scenario::Scenario;

pub(super) fn results_section(b: &mut Vec<Block>, r: &ReproduceResults) {
    b.push(Block::Heading(2, "Results".to_owned()));
    b.push(results_table(r));
    let best = r
        .controller(r.best_dp)
        .map_or(String::new(), |c| c.description.clone());
    b.push(Block::Para(match r.ratio_dp_to_heuristic {
        Some(ratio) => format!(
            "Ratio of mean times, best DP law ({best}) / paper heuristic: **{ratio:.3}** here; {:.3} in the paper (1220 s / 1409 s).",
            r.paper_ratio_dp_to_heuristic
        ),
        None => format!(
            "The paper's heuristic did not run on this scenario, so there is no ratio to compare with the paper's {:.3} (1220 s / 1409 s).",
            r.paper_ratio_dp_to_heuristic
        ),
    }));
    for c in r.controllers.iter().filter(|c| c.recoveries.is_some()) {
        let what = if c.key == ControllerKey::Planner {
            "where the search found no plan within δ − margin and the fallback (the allowed action with the smallest predicted next p) acted"
        } else {
            "where SLAM's p_k left the law's admissible region and recovery (rotate, then back up) acted instead of the law"
        };
        b.push(Block::Para(format!(
            "{}: {} decision steps over {} runs {what}.",
            c.description,
            c.recoveries.unwrap_or(0),
            c.stats.runs
        )));
    }
    if !r.skipped.is_empty() {
        b.push(Block::Para(
            "Controllers this scenario cannot run:".to_owned(),
        ));
        b.push(Block::List(
            r.skipped
                .iter()
                .map(|s| format!("{}: {}", s.key, s.reason))
                .collect(),
        ));
    }
    b.push(Block::Heading(3, "Findings".to_owned()));
    b.push(Block::List(
        r.findings.iter().map(ToString::to_string).collect(),
    ));
}

pub(super) fn planner_section(b: &mut Vec<Block>, r: &ReproduceResults, timings: &Timings) {
    b.push(Block::Heading(2, "The covariance planner".to_owned()));
    let plan = match (&r.open_loop, &r.open_loop_infeasible) {
        (Some(p), _) if p.outcome == crate::plan::PlanOutcome::SAMPLED => format!(
            "Open-loop plan from the start by the sampled search (excursion rules in lockstep on sampled futures of the SLAM; margin {}): outcome `{}`, {} s, proved lower bound {:.0} s; actions {}.",
            p.margin,
            p.outcome,
            p.time_s.map_or("—".to_owned(), |t| format!("{t:.0}")),
            p.lower_bound_s,
            if p.actions.is_empty() {
                "—"
            } else {
                &p.actions
            }
        ),
        (Some(p), _) => format!(
            "Open-loop plan from the start on the filter's own predict/update ({}, margin {}): outcome `{}`, {} s, proved lower bound {:.0} s, {} labels expanded, {} covariances predicted; actions {}.",
            if p.prior_map {
                "the scenario's beacons as a prior map"
            } else {
                "only mapped beacons"
            },
            p.margin,
            p.outcome,
            p.time_s.map_or("—".to_owned(), |t| format!("{t:.0}")),
            p.lower_bound_s,
            p.expanded,
            p.generated,
            if p.actions.is_empty() {
                "—"
            } else {
                &p.actions
            }
        ),
        (None, Some(w)) => format!("No open-loop plan: {w}."),
        (None, None) => "No open-loop plan was computed.".to_owned(),
    };
    b.push(Block::Para(plan));
    let mut times = Vec::new();
    if let Some(t) = timings.open_loop_plan_s {
        times.push(format!("the open-loop plan took {t:.2} s"));
    }
    if let Some(d) = timings.planner_decisions {
        times.push(format!(
            "replanning took {:.3} s per decision on average and at most {:.3} s over {} decisions",
            d.mean_s(),
            d.max_s,
            d.decisions
        ));
    }
    if !times.is_empty() {
        b.push(Block::Para(format!(
            "Wall-clock planning time on this machine (varies from run to run; `timings.json`): {}.",
            times.join("; ")
        )));
    }
}

pub(super) fn figures_section(b: &mut Vec<Block>, r: &ReproduceResults) {
    let fig = |stem: &str, caption: String| Block::Figure(stem.to_owned(), caption);
    b.push(Block::Heading(2, "Figures".to_owned()));
    b.push(fig("map", "Map built by EKF-SLAM under the best DP law (paper Fig. 1b): walls, true beacons (crosses), estimated beacons with 95 % ellipses, true (blue) and estimated (red) path.".into()));
    if r.dp.is_some() {
        b.push(fig("value", "Value function V(p, d) of the fitted model (paper Fig. 2, left): the minimal time to the destination; p < 0 means facing the start. It grows with |p| and with d.".into()));
        b.push(fig("policy", "Control law u*(p, d) of the fitted model (paper Fig. 2, right): the action chosen in each state; grey cells have no admissible action.".into()));
    }
    if r.dp_paper_model.is_some() {
        b.push(fig(
            "value_paper_model",
            "Value function of the paper's published model, for comparison.".into(),
        ));
        b.push(fig(
            "policy_paper_model",
            "Control law of the paper's published model, for comparison.".into(),
        ));
    }
    b.push(fig("pose_error", format!("Estimation error of the robot pose in x, y and φ under the best DP law ({}) with the filter's ±2σ (95 %) bounds (paper Fig. 3).", r.best_dp)));
    b.push(fig("trajectory", format!("p_k and d_k at the decision steps for the planner, the best DP law ({}) and the paper's heuristic on the same seed.", r.best_dp)));
    if r.controller(ControllerKey::Dp).is_some() {
        b.push(fig("prediction", "The fitted model against SLAM along the DP law's closed-loop run on the base seed: at each decision step the model's prediction f_i(p_k) with its bound ± w_0 (red, grey whisker) and the p_k+1 the filter realised (blue); below, the prediction error p_k+1 − f_i(p_k) against ± w_0, green inside the bound and red outside it (counts in the legend).".into()));
    }
    b.push(fig(
        "fit",
        "Collected transitions (p_k, p_k+1) per action and the fitted curves.".into(),
    ));
}

pub(super) fn fit_section(b: &mut Vec<Block>, scenario: &Scenario, r: &ReproduceResults) {
    let c = &r.config.collect;
    b.push(Block::Heading(2, "Fitted error-growth models".to_owned()));
    b.push(Block::Para(format!(
        "{} transitions from {} SLAM runs (protocol: every forward/backward speed pair, {} seed(s) each, {} decision steps per run, turning back above {}·δ and forward again below {}·δ). α is in magnitude form: negative where an action shrinks |p| — the paper's backward coefficients are shown negated for comparison. Rotations keep |p| (the paper's f_9(p) = −p). {} The coverage column is the share of the action's transitions that lie inside f(p_k) ± w_0 (for a bound w_1 p or a margin m p, one-sided: that end at or under f(p_k) + (w_1 + m) p_k), so the bound is exceeded by the rest. The LM intervals assume independent errors; the bootstrap intervals resample whole collection runs with replacement ({} replicates, refitting every action): where they are wider, consecutive transitions of a run are not independent (they share the run's map).",
        r.transitions, r.collection_runs, c.seeds_per_pair, c.steps_per_run, c.upper_factor, c.lower_factor,
        bound_rule(scenario, r),
        r.config.bootstrap
    )));
    b.push(fit_table(&r.fit));
    regime_section(b, r);
    if let Some(t) = published_table(&r.fit) {
        b.push(Block::Para(format!(
            "Fitted against published (Section IV-A), per action with the paper's coefficients: α (relative difference of the magnitudes) and β (difference), with their intervals in the table above, and the increment f_i(p) − p = α p^β at p = {} (fitted / published, relative difference of the magnitudes). α and β trade off against each other over the narrow range of p, so the increments are the comparable quantity.",
            INCREMENT_AT.map(|p| p.to_string()).join(", ")
        )));
        b.push(t);
    }
}

/// The Section V option's split fits, or why there are none.
fn regime_section(b: &mut Vec<Block>, r: &ReproduceResults) {
    if let Some(why) = &r.two_models_not_run {
        b.push(Block::Para(format!(
            "Models of new ground and of revisits (Section V): not fitted — {why}."
        )));
    }
    let Some(t) = &r.two_models else { return };
    b.push(Block::Para(format!(
        "Models of new ground and of revisits (the paper's Section V): each forward transition is new ground when the action ends beyond the furthest point reached before it, a revisit otherwise; each forward action is fitted on each share (fewer than {} transitions keep the pooled fit), backward actions and rotations are shared. The DP on the new-ground model {}; on the revisit model V(0, d0) ∈ [{:.0}, {:.0}] s. The controller using both (the revisit law, and the new-ground law when the next forward action would pass the furthest point reached and that law has an action) is a row of the results table.",
        crate::pipeline::fit::MIN_REGIME_ROWS,
        t.new_ground_dp.as_ref().map_or("has no value from the start — a corridor driven on new-ground growth alone, re-advancing as fast as on the first pass, cannot be crossed within δ — so its law is used only where it has an action".to_owned(), |d| format!("gives V(0, d0) ∈ [{:.0}, {:.0}] s with the plan {}", d.v_lower_s, d.v_upper_s, d.rollout_actions)),
        t.revisit_dp.v_lower_s,
        t.revisit_dp.v_upper_s
    )));
    let ab = |c: Option<[f64; 2]>| {
        c.map_or("pooled".to_owned(), |c| {
            format!("{:.5} / {:.3}", c[0], c[1])
        })
    };
    b.push(Block::Table(
        header(&[
            "action",
            "new-ground rows",
            "new ground α / β",
            "revisit rows",
            "revisit α / β",
        ]),
        t.fits
            .iter()
            .map(|f| {
                vec![
                    f.action.clone(),
                    f.new_ground_rows.to_string(),
                    ab(f.new_ground),
                    f.revisit_rows.to_string(),
                    ab(f.revisit),
                ]
            })
            .collect(),
    ));
}

pub(super) fn dp_section(b: &mut Vec<Block>, r: &ReproduceResults) {
    b.push(Block::Heading(2, "Dynamic programming".to_owned()));
    for (name, dp, why) in [
        ("Fitted model", &r.dp, &r.dp_infeasible),
        (
            "The paper's published model (Section IV-A)",
            &r.dp_paper_model,
            &r.dp_paper_model_infeasible,
        ),
    ] {
        b.push(Block::Para(match (dp, why) {
            (Some(d), _) => format!(
                "{name}: certified label-setting solver on {} p-nodes per heading × {} d-nodes, min over admissible actions and max over the model error |w| ≤ w_0 (eq. 16). V(0, {} m) ∈ [{:.0}, {:.0}] s. On the model the law takes {:.0} s ({:.0} s with the model error at its worst every step): {}.",
                d.n_p, d.n_d, r.d0_shown_m(), d.v_lower_s, d.v_upper_s, d.rollout_time_s, d.rollout_worst_case_s, d.rollout_actions
            ),
            (None, Some(w)) => format!("{name}: no law from the start — {w}."),
            (None, None) => format!("{name}: not solved."),
        }));
    }
    if let Some(low) = r.dp_with_low_floor {
        b.push(Block::Para(format!(
            "Floor check: refitted from the same data with the power laws' floor at p = {} instead of the paper's 0.0005, the fitted model {} a law from the start{}.",
            crate::pipeline::LOW_FLOOR,
            if low { "still has" } else { "has no" },
            if low {
                ""
            } else {
                ": the law above owes its existence to the floor rule (below the floor every action maps p to the floor itself, so a drive that starts below it is almost free in the model)"
            }
        )));
    }
}

pub(super) fn sweep_section(b: &mut Vec<Block>, r: &ReproduceResults) {
    b.push(Block::Heading(
        2,
        "Baseline sweep: fixed-speed hysteresis".to_owned(),
    ));
    b.push(Block::Para(format!(
        "Every setting runs on {} training seeds of its own (from seed {}), apart from the evaluation seeds of the results table; the best setting within δ and the fastest one are picked here and then run again, with every other controller, on the evaluation seeds, so that the draw that picked them does not also report them. The upper thresholds step by 0.025 δ near δ, where the best setting within δ lies.",
        r.config.runs, r.sweep_training_seed
    )));
    b.push(Block::Table(
        header(&[
            "speed (cm/s)",
            "rotate back above",
            "forward again at",
            "mean time (s)",
            "failures",
            "steps with p > δ",
        ]),
        r.sweep
            .iter()
            .map(|e| {
                vec![
                    format!("{}", e.speed_m_per_s * 100.0),
                    format!("{:.4}", e.upper),
                    format!("{:.4}", e.lower),
                    s0(e.time_mean_s),
                    e.failures.to_string(),
                    format!("{:.1} %", 100.0 * e.share_steps_over_delta),
                ]
            })
            .collect(),
    ));
}

pub(super) fn scenario_section(b: &mut Vec<Block>, scenario: &Scenario) {
    let row = |k: &str, v: String| vec![k.to_owned(), v];
    let s = &scenario.sensor;
    let n = &scenario.robot.noise;
    b.push(Block::Heading(2, "Scenario".to_owned()));
    b.push(Block::Table(
        header(&["parameter", "value"]),
        vec![
            row(
                "walls / beacons",
                format!(
                    "{} / {}",
                    scenario.world.walls.len(),
                    scenario.world.beacons.len()
                ),
            ),
            row("path length d0", format!("{:.2} m", scenario.d0_m())),
            row(
                "sensor",
                format!(
                    "{} m range, {:.0}° field of view, scan every {} s, σ_r = {} m, σ_b = {:.2}°",
                    s.max_range_m,
                    s.fov_rad.to_degrees(),
                    s.period_s,
                    s.sigma_range_m,
                    s.sigma_bearing_rad.to_degrees()
                ),
            ),
            row(
                "odometry noise",
                format!(
                    "σ_v = {} m/s + {}·|v|; σ_ω = {:.2}°/s + {:.1}°/m·|v| + {}·|ω|",
                    n.v_floor_m_per_s,
                    n.v_per_speed,
                    n.w_floor_rad_per_s.to_degrees(),
                    n.w_per_speed_rad_per_m.to_degrees(),
                    n.w_per_rate
                ),
            ),
            row(
                "actions",
                scenario
                    .actions
                    .iter()
                    .map(|a| a.name.clone())
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            row(
                "error bound",
                format!("{}, δ = {}", scenario.task.metric, scenario.task.delta),
            ),
            row("time limit", format!("{} s", scenario.task.time_limit_s)),
        ],
    ));
}
