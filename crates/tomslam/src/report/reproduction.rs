//! The reproduction report: `results.json`, `report.md`, a self-contained `report.html`
//! (figures inlined, no network) and the figures as PNG and SVG.
//!
//! `report.html` inlines each figure as SVG, except those whose SVG is larger than
//! [`INLINE_SVG_MAX_BYTES`] and than their PNG in base64 — the Fig. 2 heatmaps, one
//! rectangle per grid cell — which it inlines as that PNG in a data URI, so the page stays
//! small and opens fast.
//!
//! Both text reports are rendered from one [`Block`] list, so they say the same thing; every
//! number in the prose comes from the results of the run.

use super::mission::{map_figure, pose_error_figure};
use super::plot::heatmap::{law_heatmaps, write_heatmap};
use super::plot::timeseries::{Panel, Series, TimeSeriesFigure};
use super::{ReportError, write_atomic};
use crate::mission::MissionLog;
use crate::model::fit::BoundShape;
use crate::pipeline::evaluate::ControllerResult;
use crate::pipeline::{
    ControllerKey, FittedAction, PAPER_DP_TIME_S, PAPER_HEURISTIC_TIME_S, ReproduceArtefacts,
    ReproduceResults, Timings,
};
use crate::scenario::Scenario;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A piece of a report.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    /// A heading of level 1–3.
    Heading(u8, String),
    /// A paragraph.
    Para(String),
    /// A bulleted list.
    List(Vec<String>),
    /// A table: header and rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure: file stem (PNG/SVG beside the report) and caption.
    Figure(String, String),
}

fn header(cols: &[&str]) -> Vec<String> {
    cols.iter().map(|c| (*c).to_owned()).collect()
}

/// `p_k` and `d_k` over time at the decision steps for each labelled run (same seed).
pub fn trajectory_figure(runs: &[(&str, &MissionLog)], delta: f64) -> TimeSeriesFigure {
    let series = |f: fn(&crate::mission::StepRecord) -> f64| -> Vec<Series> {
        runs.iter()
            .map(|(label, log)| Series {
                label: format!("{label} ({:.0} s)", log.summary.time_s),
                points: log.steps.iter().map(|s| (s.time_s, f(s))).collect(),
            })
            .collect()
    };
    let seed = runs.first().map_or(0, |(_, l)| l.summary.seed);
    TimeSeriesFigure {
        title: format!("Error bound p_k and distance d_k at the decision steps (seed {seed})"),
        x_label: "time (s)".to_owned(),
        panels: vec![
            Panel {
                y_label: "p_k".to_owned(),
                series: series(|s| s.p),
                hlines: vec![(format!("δ = {delta}"), delta)],
            },
            Panel {
                y_label: "d_k (m)".to_owned(),
                series: series(|s| s.d_m),
                hlines: vec![],
            },
        ],
    }
}

fn s0(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.0}")
    } else {
        "—".to_owned()
    }
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("—".to_owned(), |v| format!("{v:.digits$}"))
}

fn fit_table(fit: &[FittedAction]) -> Block {
    let ci = |v: Option<f64>, c: Option<[f64; 2]>, d: usize| match (v, c) {
        (Some(a), Some(c)) => format!("{a:.d$} [{:.d$}, {:.d$}]", c[0], c[1]),
        _ => "—".into(),
    };
    Block::Table(
        header(&[
            "action",
            "rows",
            "α (95 % CI, LM)",
            "α bootstrap 95 %",
            "β (95 % CI, LM)",
            "β bootstrap 95 %",
            "bound w_0 + w_1 p",
            "margin m (f + m p ≤ δ)",
            "coverage of the bound",
            "paper α",
            "paper β",
        ]),
        fit.iter()
            .map(|f| {
                let boot = f.bootstrap.as_ref();
                vec![
                    f.action.clone(),
                    f.rows.to_string(),
                    match (f.alpha, f.alpha_ci95) {
                        (Some(_), Some(_)) => ci(f.alpha, f.alpha_ci95, 5),
                        _ => f.kind.to_string(),
                    },
                    boot.map_or("—".into(), |b| {
                        format!("[{:.5}, {:.5}]", b.alpha_ci95[0], b.alpha_ci95[1])
                    }),
                    ci(f.beta, f.beta_ci95, 3),
                    boot.map_or("—".into(), |b| {
                        format!("[{:.3}, {:.3}]", b.beta_ci95[0], b.beta_ci95[1])
                    }),
                    if f.w1 > 0.0 {
                        format!("{:.2e} + {:.4} p", f.w0, f.w1)
                    } else {
                        format!("{:.2e}", f.w0)
                    },
                    if f.margin > 0.0 {
                        format!("{:.4}", f.margin)
                    } else {
                        "—".into()
                    },
                    f.coverage
                        .map_or("—".into(), |c| format!("{:.1} %", 100.0 * c)),
                    opt(f.paper_alpha, 5),
                    opt(f.paper_beta, 2),
                ]
            })
            .collect(),
    )
}

/// The report's content; `timings` are the planner's wall-clock times of this run.
pub fn blocks(scenario: &Scenario, r: &ReproduceResults, timings: &Timings) -> Vec<Block> {
    let mut b = vec![
        Block::Heading(
            1,
            format!(
                "tomslam: time-optimal motion control in SLAM — scenario `{}`",
                r.scenario
            ),
        ),
        Block::Para(format!(
            "Huang, Wang & Dissanayake's method end to end: EKF-SLAM data → per-action error-growth models p_k+1 = p_k + α|p_k|^β → minimal-time dynamic program → the control law u*(p, d) inside SLAM, against the paper's heuristic and stronger baselines, over {} noise seeds (base seed {}){}.",
            r.config.runs,
            r.config.seed,
            if r.config.quick {
                ", quick mode (small data, grid and seed count)"
            } else {
                ""
            }
        )),
    ];
    results_section(&mut b, r);
    planner_section(&mut b, r, timings);
    figures_section(&mut b, r);
    fit_section(&mut b, scenario, r);
    dp_section(&mut b, r);
    sweep_section(&mut b, r);
    scenario_section(&mut b, scenario);
    differences_section(&mut b, scenario, r);
    b
}

fn results_table(r: &ReproduceResults) -> Block {
    let mut rows: Vec<Vec<String>> = r
        .controllers
        .iter()
        .map(|c| {
            let s = &c.stats;
            vec![
                c.description.clone(),
                format!("{}/{}", s.reached, s.runs),
                if s.reached > 0 {
                    format!("{:.0} ± {:.0}", s.time_mean_s, s.time_std_s)
                } else {
                    "—".into()
                },
                s0(s.time_min_s),
                s0(s.time_max_s),
                format!("{:.1} %", 100.0 * s.share_steps_over_delta),
                format!("{:.4}", s.max_p),
                format!("{:.1}", s.rotations_mean),
                c.gap_to_plan_s
                    .map_or("—".to_owned(), |g| format!("{g:+.0}")),
            ]
        })
        .collect();
    let mut paper = vec![
        "paper (Section IV-C): DP law / heuristic".to_owned(),
        "1/1".to_owned(),
        format!("{PAPER_DP_TIME_S:.0} / {PAPER_HEURISTIC_TIME_S:.0}"),
    ];
    paper.resize(9, "—".to_owned());
    rows.push(paper);
    Block::Table(
        header(&[
            "controller",
            "reached",
            "time mean ± sd (s)",
            "min (s)",
            "max (s)",
            "steps with p > δ",
            "largest p_k",
            "rotations / run",
            "mean − open-loop plan (s)",
        ]),
        rows,
    )
}

fn results_section(b: &mut Vec<Block>, r: &ReproduceResults) {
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
    b.push(Block::List(r.findings.clone()));
}

fn planner_section(b: &mut Vec<Block>, r: &ReproduceResults, timings: &Timings) {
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

fn figures_section(b: &mut Vec<Block>, r: &ReproduceResults) {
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

fn fit_section(b: &mut Vec<Block>, scenario: &Scenario, r: &ReproduceResults) {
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

/// The error bounds at which the report compares fitted and published increments.
const INCREMENT_AT: [f64; 3] = [0.002, 0.005, 0.01];

/// The fitted coefficients and increments beside the paper's, for actions that have both.
fn published_table(fit: &[FittedAction]) -> Option<Block> {
    // Magnitudes: backward actions have negative α and increments in magnitude form.
    let rel = |a: f64, b: f64| format!("{:+.0} %", 100.0 * (a.abs() - b.abs()) / b.abs());
    let rows: Vec<Vec<String>> = fit
        .iter()
        .filter_map(|f| {
            let (a, b, pa, pb) = (f.alpha?, f.beta?, f.paper_alpha?, f.paper_beta?);
            let mut row = vec![
                f.action.clone(),
                format!("{a:.5} / {pa:.5} ({})", rel(a, pa)),
                format!("{b:.3} / {pb:.2} ({:+.2})", b - pb),
            ];
            row.extend(INCREMENT_AT.iter().map(|&p| {
                let (ours, paper) = (a * p.powf(b), pa * p.powf(pb));
                format!("{ours:.2e} / {paper:.2e} ({})", rel(ours, paper))
            }));
            Some(row)
        })
        .collect();
    if rows.is_empty() {
        return None;
    }
    let mut h = vec![
        "action".to_owned(),
        "α fitted / paper".to_owned(),
        "β fitted / paper".to_owned(),
    ];
    h.extend(INCREMENT_AT.iter().map(|p| format!("increment at p = {p}")));
    Some(Block::Table(h, rows))
}

fn dp_section(b: &mut Vec<Block>, r: &ReproduceResults) {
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

fn sweep_section(b: &mut Vec<Block>, r: &ReproduceResults) {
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

fn scenario_section(b: &mut Vec<Block>, scenario: &Scenario) {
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
fn bound_rule(scenario: &Scenario, r: &ReproduceResults) -> String {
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

fn differences_section(b: &mut Vec<Block>, scenario: &Scenario, r: &ReproduceResults) {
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

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn md_inline_to_html(s: &str) -> String {
    // Only **bold** is used in the blocks.
    let e = escape(s);
    let mut out = String::new();
    for (i, part) in e.split("**").enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<strong>{part}</strong>");
        } else {
            out.push_str(part);
        }
    }
    out
}

/// Renders the blocks as Markdown; figures link to `<stem>.png`.
pub fn to_markdown(blocks: &[Block]) -> String {
    let mut s = String::new();
    for b in blocks {
        match b {
            Block::Heading(l, t) => {
                let _ = writeln!(s, "{} {t}\n", "#".repeat(*l as usize));
            }
            Block::Para(t) => {
                let _ = writeln!(s, "{t}\n");
            }
            Block::List(items) => {
                for i in items {
                    let _ = writeln!(s, "- {i}");
                }
                s.push('\n');
            }
            Block::Table(h, rows) => {
                let _ = writeln!(s, "| {} |", h.join(" | "));
                let _ = writeln!(s, "|{}|", vec!["---"; h.len()].join("|"));
                for r in rows {
                    let _ = writeln!(s, "| {} |", r.join(" | ").replace('\n', " "));
                }
                s.push('\n');
            }
            Block::Figure(stem, caption) => {
                let _ = writeln!(s, "![{stem}]({stem}.png)\n\n*{caption}*\n");
            }
        }
    }
    s
}

/// Renders the blocks as one self-contained HTML page; `svg(stem)` gives each figure's inline
/// HTML (its SVG text, or an `<img>` with a data URI: see [`figure_html`]), so the page needs
/// no other file and no network.
pub fn to_html(blocks: &[Block], title: &str, svg: &dyn Fn(&str) -> Option<String>) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>\nbody{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}}\ntable{{border-collapse:collapse;margin:1em 0;font-size:0.9em}}\nth,td{{border:1px solid #bbb;padding:4px 8px;text-align:left}}\nth{{background:#eee}}\nfigure{{margin:1.5em 0}} figure svg,figure img{{max-width:100%;height:auto}}\nfigcaption{{font-style:italic;color:#444}}\n</style></head><body>\n",
        escape(title)
    );
    for b in blocks {
        match b {
            Block::Heading(l, t) => {
                let _ = writeln!(s, "<h{l}>{}</h{l}>", md_inline_to_html(t));
            }
            Block::Para(t) => {
                let _ = writeln!(s, "<p>{}</p>", md_inline_to_html(t));
            }
            Block::List(items) => {
                s.push_str("<ul>\n");
                for i in items {
                    let _ = writeln!(s, "<li>{}</li>", md_inline_to_html(i));
                }
                s.push_str("</ul>\n");
            }
            Block::Table(h, rows) => {
                s.push_str("<table><thead><tr>");
                for c in h {
                    let _ = write!(s, "<th>{}</th>", md_inline_to_html(c));
                }
                s.push_str("</tr></thead><tbody>\n");
                for r in rows {
                    s.push_str("<tr>");
                    for c in r {
                        let _ = write!(s, "<td>{}</td>", md_inline_to_html(c));
                    }
                    s.push_str("</tr>\n");
                }
                s.push_str("</tbody></table>\n");
            }
            Block::Figure(stem, caption) => {
                let body = svg(stem).unwrap_or_else(|| format!("<p>(figure {stem} missing)</p>"));
                let _ = writeln!(
                    s,
                    "<figure>{body}<figcaption>{}</figcaption></figure>",
                    md_inline_to_html(caption)
                );
            }
        }
    }
    s.push_str("</body></html>\n");
    s
}

/// SVG figures up to this size (256 KiB) are inlined in `report.html` as SVG, sharp at any
/// zoom; a larger one is inlined as its PNG if that is smaller in base64. A value-function
/// heatmap on the default 1000 × 1000 grid is about 3 MB of SVG against about 0.1 MB of PNG.
pub const INLINE_SVG_MAX_BYTES: u64 = 256 * 1024;

/// The HTML that inlines the figure `stem` of `dir` in `report.html`: its SVG text, or, if
/// that is over [`INLINE_SVG_MAX_BYTES`] (or missing) and the PNG in base64 is smaller, an
/// `<img>` with the PNG as a base64 data URI. `None` if the figure is missing.
pub fn figure_html(dir: &Path, stem: &str) -> Option<String> {
    let svg = dir.join(format!("{stem}.svg"));
    let svg_len = std::fs::metadata(&svg).map(|m| m.len()).ok();
    if svg_len.is_none_or(|n| n > INLINE_SVG_MAX_BYTES)
        && let Ok(png) = std::fs::read(dir.join(format!("{stem}.png")))
    {
        let encoded = base64(&png);
        if svg_len.is_none_or(|n| (encoded.len() as u64) < n) {
            return Some(format!(
                "<img alt=\"{}\" src=\"data:image/png;base64,{encoded}\">",
                escape(stem)
            ));
        }
    }
    std::fs::read_to_string(svg).ok()
}

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> shift) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Writes every figure and report into `dir` (which must exist). Returns the files written.
pub fn write_report(
    scenario: &Scenario,
    results: &ReproduceResults,
    artefacts: &ReproduceArtefacts,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = write_data(results, artefacts, dir)?;
    files.extend(write_figures(scenario, results, artefacts, dir)?);
    let blocks = blocks(scenario, results, &artefacts.timings);
    let md_path = dir.join("report.md");
    write_atomic(&md_path, to_markdown(&blocks).as_bytes())?;
    files.push(md_path);
    let html = to_html(
        &blocks,
        &format!("tomslam reproduction — {}", results.scenario),
        &|stem| figure_html(dir, stem),
    );
    let html_path = dir.join("report.html");
    write_atomic(&html_path, html.as_bytes())?;
    files.push(html_path);
    Ok(files)
}

/// `results.json`, `model.json`, `data.csv` and the recorded runs' step logs.
fn write_data(
    results: &ReproduceResults,
    artefacts: &ReproduceArtefacts,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let json =
        serde_json::to_vec_pretty(results).map_err(|e| ReportError::Format(e.to_string()))?;
    let data = crate::collect::transitions_csv(&artefacts.data)
        .map_err(|e| ReportError::Format(e.to_string()))?;
    let mut outputs = vec![
        ("results.json".to_owned(), json),
        (
            "model.json".to_owned(),
            artefacts.fitted.model.to_json().into_bytes(),
        ),
        ("data.csv".to_owned(), data),
        (
            "timings.json".to_owned(),
            serde_json::to_vec_pretty(&artefacts.timings)
                .map_err(|e| ReportError::Format(e.to_string()))?,
        ),
    ];
    for (key, log) in &artefacts.runs {
        let name = key.to_string();
        outputs.push((
            format!("{name}_steps.csv"),
            super::mission::steps_csv(&log.steps)?,
        ));
    }
    let mut files = Vec::with_capacity(outputs.len());
    for (name, bytes) in outputs {
        let path = dir.join(name);
        write_atomic(&path, &bytes)?;
        files.push(path);
    }
    Ok(files)
}

/// The model's prediction `f_i(p_k) ± w_i0` against the `p_{k+1}` SLAM realised, at each
/// decision step of a recorded run.
pub fn prediction_figure(
    log: &MissionLog,
    model: &crate::model::Model,
    delta: f64,
) -> super::plot::prediction::PredictionFigure {
    let steps = log
        .steps
        .windows(2)
        .filter_map(|w| {
            let a = &model.actions[model.action_index(&w[0].action)?];
            Some(super::plot::prediction::PredictedStep {
                time_s: w[1].time_s,
                predicted: a.p_map.eval(w[0].p),
                w0: a.w0,
                realised: w[1].p,
            })
        })
        .collect();
    super::plot::prediction::PredictionFigure {
        title: format!(
            "Fitted model against SLAM along the DP law's run (seed {}, {:.0} s)",
            log.summary.seed, log.summary.time_s
        ),
        steps,
        delta,
    }
}

/// The map, pose-error, trajectory, prediction, fit and DP figures.
fn write_figures(
    scenario: &Scenario,
    results: &ReproduceResults,
    artefacts: &ReproduceArtefacts,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    if let Some(dp) = artefacts.run(results.best_dp) {
        let (seed, time) = (dp.summary.seed, dp.summary.time_s);
        let map = map_figure(
            scenario,
            dp,
            &format!("Map under the DP law (seed {seed}, {time:.0} s)"),
        );
        files.extend(super::plot::save(&map, &dir.join("map"))?);
        let title = format!("Pose error under the DP law with ±2σ bounds (seed {seed})");
        files.extend(super::plot::save(
            &pose_error_figure(dp, &title),
            &dir.join("pose_error"),
        )?);
        let mut runs = vec![("DP law", dp)];
        runs.extend(
            artefacts
                .run(ControllerKey::Heuristic)
                .map(|h| ("paper heuristic", h)),
        );
        runs.extend(
            artefacts
                .run(ControllerKey::Planner)
                .map(|p| ("planner", p)),
        );
        let trajectory = trajectory_figure(&runs, results.delta);
        files.extend(super::plot::save(&trajectory, &dir.join("trajectory"))?);
    }
    if let Some(dp) = artefacts.run(ControllerKey::Dp) {
        let fig = prediction_figure(dp, &artefacts.fitted.model, results.delta);
        files.extend(super::plot::save(&fig, &dir.join("prediction"))?);
    }
    let fit = super::plot::fit_curves::fit_figure(
        &artefacts.fitted.report,
        &artefacts.fitted.model,
        "Fitted error-growth models",
    );
    files.extend(super::plot::save(&fit, &dir.join("fit"))?);
    for (key, variant) in &artefacts.variants {
        let (suffix, what) = if *key == ControllerKey::Dp {
            ("", "fitted model")
        } else {
            ("_paper_model", "paper's published model")
        };
        let (v, u) = law_heatmaps(&variant.law, &format!("{what}, certified solver"));
        for (stem, data, legend) in [
            (format!("value{suffix}"), &v, None),
            (
                format!("policy{suffix}"),
                &u,
                Some(variant.law.action_names()),
            ),
        ] {
            write_heatmap(&dir.join(&stem), data, legend)?;
            files.push(dir.join(format!("{stem}.png")));
            files.push(dir.join(format!("{stem}.svg")));
        }
    }
    Ok(files)
}
