//! The report's tables built from the results (controllers, fit, fitted against published)
//! and the cell formatting they share.

use super::Block;
use crate::pipeline::{FittedAction, PAPER_DP_TIME_S, PAPER_HEURISTIC_TIME_S, ReproduceResults};

pub(super) fn header(cols: &[&str]) -> Vec<String> {
    cols.iter().map(|c| (*c).to_owned()).collect()
}

pub(super) fn s0(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.0}")
    } else {
        "—".to_owned()
    }
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("—".to_owned(), |v| format!("{v:.digits$}"))
}

pub(super) fn fit_table(fit: &[FittedAction]) -> Block {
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

pub(super) fn results_table(r: &ReproduceResults) -> Block {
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

/// The error bounds at which the report compares fitted and published increments.
pub(super) const INCREMENT_AT: [f64; 3] = [0.002, 0.005, 0.01];

/// The fitted coefficients and increments beside the paper's, for actions that have both.
pub(super) fn published_table(fit: &[FittedAction]) -> Option<Block> {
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
