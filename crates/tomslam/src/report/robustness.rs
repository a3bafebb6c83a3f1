//! The robustness sweep's report ([`crate::study::robustness`]): a Markdown table, the JSON
//! results and a figure of the DP law's and the heuristic's times and violations per point.

use super::plot::sweep::{SweepFigure, SweepSeries};
use super::{ReportError, write_atomic};
use crate::study::robustness::{PointStats, Robustness};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn reached(s: &Option<PointStats>) -> String {
    s.as_ref()
        .map_or("—".to_owned(), |s| format!("{}/{}", s.reached, s.runs))
}

fn time(s: &Option<PointStats>) -> String {
    match s {
        Some(s) if s.reached > 0 => format!("{:.0} ± {:.0}", s.time_mean_s, s.time_std_s),
        Some(_) => "never reached".to_owned(),
        None => "—".to_owned(),
    }
}

fn over(s: &Option<PointStats>) -> String {
    s.as_ref().map_or("—".to_owned(), |s| {
        format!(
            "{} ({:.1} %)",
            s.steps_over_delta,
            100.0 * s.share_steps_over_delta
        )
    })
}

fn ratio(p: &crate::study::robustness::RobustnessPoint) -> String {
    p.time_ratio.map_or("—".to_owned(), |r| {
        format!("{:.2} [{:.2}, {:.2}]", r.ratio, r.ci95[0], r.ci95[1])
    })
}

/// What the intervals say about the points where the DP law was slower.
fn ratio_summary(r: &Robustness) -> String {
    let slower: Vec<_> = r
        .points
        .iter()
        .filter_map(|p| p.time_ratio.map(|t| (p, t)))
        .filter(|(_, t)| t.ratio > 1.0)
        .collect();
    if slower.is_empty() {
        return String::new();
    }
    let list = |pick: fn(&[f64; 2]) -> bool| {
        slower
            .iter()
            .filter(|(_, t)| pick(&t.ci95))
            .map(|(p, t)| format!("{} ({:.2})", p.label, t.ratio))
            .collect::<Vec<_>>()
    };
    let clear = list(|ci| ci[0] > 1.0);
    let unclear = list(|ci| ci[0] <= 1.0);
    let mut out = String::from("\n\nThe DP law is slower than the heuristic at ");
    if !clear.is_empty() {
        let _ = write!(
            out,
            "{}, where the whole 95 % interval lies above 1",
            clear.join(", ")
        );
    }
    if !unclear.is_empty() {
        if !clear.is_empty() {
            out.push_str("; and at ");
        }
        let _ = write!(
            out,
            "{}, where the interval contains 1: on these seeds the two cannot be told apart",
            unclear.join(", ")
        );
    }
    out.push('.');
    out
}

/// How the interval was drawn: over seeds alone, or over collections and seeds.
fn bootstrap_text(r: &Robustness) -> String {
    let k = r.config.collections;
    if k > 1 {
        let seed = r.config.reproduce.seed;
        format!(
            "a crossed bootstrap over the laws and the seeds. Every point collects, fits and \
             solves {k} times, from collection seeds {seed} to {last}; the DP columns pool \
             the runs of all {k} laws, and the interval reflects how much the result depends \
             on the data the law was fitted on as well as on the closed-loop seeds",
            last = seed.wrapping_add(k as u64 - 1)
        )
    } else {
        "a paired bootstrap over those seeds. The law is fitted on one collection; the \
         interval holds it fixed (`--collections` draws several)"
            .to_owned()
    }
}

/// How the sweep's beacon-row points change the map, for the points it has.
fn geometry_text(r: &Robustness) -> String {
    use crate::study::robustness::Perturbation;
    let has = |f: fn(&Perturbation) -> bool| r.points.iter().any(|p| f(&p.perturbation));
    let mut out = String::new();
    if has(|p| matches!(p, Perturbation::BeaconSpacing(_))) {
        out.push_str(
            " *Beacon spacing* changes the map's density over the same stretch of corridor: \
             the first and the last beacon stay, and as many beacons stand evenly between them \
             as make the gaps nearest the factor times the old gap.",
        );
    }
    if has(|p| matches!(p, Perturbation::BeaconStretch(_))) {
        out.push_str(
            " A *stretched* beacon row has every beacon's distance from the start scaled, so \
             the row's end moves too: shortened, it may end before the destination.",
        );
    }
    out
}

/// Each point's per-collection ratios, when there are several collections.
fn per_collection(r: &Robustness) -> String {
    if r.config.collections < 2 {
        return String::new();
    }
    let mut out = String::from("\nDP / heuristic of each collection's law, in seed order:\n\n");
    for p in &r.points {
        let each: Vec<String> = p
            .collections
            .iter()
            .map(|c| match (c.time_ratio, &c.certified_s) {
                (Some(t), _) => format!("{t:.2}"),
                (None, None) => "no law".to_owned(),
                (None, Some(_)) => "—".to_owned(),
            })
            .collect();
        let _ = writeln!(out, "- {}: {}", p.label, each.join(", "));
    }
    out
}

/// The sweep as a Markdown table, one row per point, with a summary line.
pub fn to_markdown(r: &Robustness) -> String {
    let (held, all) = r.held();
    let mut md = format!(
        "# Robustness of the paper's method around `{}`\n\n\
         Each point changes one thing of the scenario and runs the whole method on it: collect, \
         fit, solve the certified DP on the fitted model, then its law and the paper's heuristic \
         over the same {} seeds. A point holds when the DP has a law from the start, the law \
         reaches the destination on every seed with no decision step over δ, and it is no \
         slower than the heuristic. *DP / heuristic* is the ratio of their mean times over \
         the seeds both reached, with a 95 % interval from {bootstrap} ({resamples} \
         resamples).{geometry}{floor}\n\n**{held} of {all} points hold.**{ratios}\n\n",
        r.scenario,
        r.config.reproduce.runs,
        bootstrap = bootstrap_text(r),
        resamples = crate::study::robustness::RATIO_RESAMPLES,
        ratios = ratio_summary(r),
        geometry = geometry_text(r),
        floor = r.config.floor_check.map_or(String::new(), |f| format!(
            " The column *law, floor {f}* refits the point with the power laws' floor lowered \
             from the paper's 0.0005 to {f} (below the floor every action maps p to the floor \
             itself, so a drive that starts below it costs almost nothing in the model): where \
             the law exists only with the paper's floor, it owes its existence to that rule."
        ))
    );
    let f = r.config.floor_check.unwrap_or(f64::NAN);
    md.push_str(&format!(
        "| point | DP law from the start (certified s) | law, floor {f} | DP reached | DP time (s) | DP steps over δ | heuristic reached | heuristic time (s) | heuristic steps over δ | DP / heuristic | holds |\n|---|---|---|---|---|---|---|---|---|---|---|\n"
    ));
    for p in &r.points {
        let law = match p.certified_s {
            Some([lo, hi]) => format!("yes ({lo:.0}–{hi:.0})"),
            None => "no".to_owned(),
        };
        let _ = writeln!(
            md,
            "| {} | {law} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            p.label,
            match p.law_with_low_floor {
                Some(true) => "yes",
                Some(false) => "no",
                None => "—",
            },
            reached(&p.dp),
            time(&p.dp),
            over(&p.dp),
            reached(&p.heuristic),
            time(&p.heuristic),
            over(&p.heuristic),
            ratio(p),
            if p.holds { "yes" } else { "no" }
        );
    }
    md.push_str(&per_collection(r));
    md.push_str(&standing_start_table(r));
    md.push_str(&sweep_table(r));
    md.push_str(&planner_table(r));
    let reasons: Vec<_> = r
        .points
        .iter()
        .filter_map(|p| p.no_law.as_ref().map(|n| (p, n)))
        .collect();
    if !reasons.is_empty() {
        md.push_str("\nWhy there is no law from the start:\n\n");
        for (p, n) in reasons {
            let first = n.lines().next().unwrap_or_default();
            let _ = writeln!(md, "- {}: {first}", p.label);
        }
    }
    md
}

/// Each point's DP law after a standing start, when it ran: its results, whether it turns
/// back, and whether it meets the point's target.
fn standing_start_table(r: &Robustness) -> String {
    let n = r.config.standing_start;
    if n == 0 {
        return String::new();
    }
    let held = r
        .points
        .iter()
        .filter(|p| p.dp_standing_start.as_ref().is_some_and(|s| s.holds))
        .count();
    let mut out = format!(
        "\nThe same DP laws after a standing start: {n} rotations on the spot before the first \
         drive, then the law (a p-only model cannot plan this, since a rotation leaves p where \
         it is). Same seeds, same target; the paper's method's verdict above is unchanged. \
         **It meets the target at {held} of {} points.**\n\n\
         | point | reached | time (s) | steps over δ | backward drives / run | / heuristic [95 %] | holds |\n\
         |---|---|---|---|---|---|---|\n",
        r.points.len()
    );
    for p in &r.points {
        let stats = p.dp_standing_start.as_ref().map(|s| s.stats.clone());
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} |",
            p.label,
            reached(&stats),
            time(&stats),
            over(&stats),
            stats
                .as_ref()
                .map_or("—".to_owned(), |s| format!("{:.1}", s.backward_per_run)),
            p.dp_standing_start
                .as_ref()
                .and_then(|s| s.time_ratio)
                .map_or("—".to_owned(), |t| {
                    format!("{:.2} [{:.2}, {:.2}]", t.ratio, t.ci95[0], t.ci95[1])
                }),
            match &p.dp_standing_start {
                Some(s) if s.holds => "yes",
                Some(_) => "no",
                None => "— (no law)",
            }
        );
    }
    out
}

/// The hysteresis sweep's best setting within `δ` at each point, when the sweep ran.
fn sweep_table(r: &Robustness) -> String {
    if !r.config.hysteresis_sweep {
        return String::new();
    }
    let mut out = String::from(
        "\nThe fastest setting of the hysteresis sweep (speed × rotate back above × forward \
         again at) that reached on every seed with no decision step over δ, picked at each \
         point on the sweep's own training seeds and run again on the point's seeds (the \
         columns *reached*, *time* and *DP / it*); it does not change whether a point \
         holds.\n\n\
         | point | settings within δ | best within δ | reached | time (s) | DP / it [95 %] |\n\
         |---|---|---|---|---|---|\n",
    );
    for p in &r.points {
        let Some(b) = &p.best_hysteresis else {
            continue;
        };
        let (setting, stats, ratio) = match &b.best {
            Some(h) => (
                format!(
                    "{} cm/s, {:.4} / {:.4}",
                    (h.speed_m_per_s * 1e11).round() / 1e9,
                    h.upper,
                    h.lower
                ),
                Some(h.stats.clone()),
                h.dp_ratio.map_or("—".to_owned(), |t| {
                    format!("{:.2} [{:.2}, {:.2}]", t.ratio, t.ci95[0], t.ci95[1])
                }),
            ),
            None => ("none".to_owned(), None, "—".to_owned()),
        };
        let _ = writeln!(
            out,
            "| {} | {} of {} | {setting} | {} | {} | {ratio} |",
            p.label,
            b.within_delta,
            b.settings,
            reached(&stats),
            time(&stats),
        );
    }
    out
}

/// The covariance planner at each point, when it ran: its results, whether it turns back,
/// and the DP law's time against it.
fn planner_table(r: &Robustness) -> String {
    if !r.config.planner {
        return String::new();
    }
    let mut out = String::from(
        "\nThe receding-horizon covariance planner at each point on the same seeds, and whether \
         it turns back (backward drives per run) or turns on the spot at the start instead. It \
         does not change whether a point holds.\n\n\
         | point | planner reached | time (s) | steps over δ | backward drives / run | rotations / run (at the start) | DP / planner [95 %] |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for p in &r.points {
        let Some(pl) = &p.planner else {
            continue;
        };
        let turns = pl.stats.as_ref().map_or("—".to_owned(), |s| {
            format!(
                "{:.1} ({:.1})",
                s.rotations_per_run, s.rotations_at_start_per_run
            )
        });
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {turns} | {} |",
            p.label,
            match (&pl.stats, &pl.skipped) {
                (None, Some(why)) => format!("not run: {why}"),
                _ => reached(&pl.stats),
            },
            time(&pl.stats),
            over(&pl.stats),
            pl.stats
                .as_ref()
                .map_or("—".to_owned(), |s| format!("{:.1}", s.backward_per_run)),
            pl.dp_ratio.map_or("—".to_owned(), |t| {
                format!("{:.2} [{:.2}, {:.2}]", t.ratio, t.ci95[0], t.ci95[1])
            }),
        );
    }
    out
}

fn series(label: &str, r: &Robustness, pick: impl Fn(usize) -> Option<PointStats>) -> SweepSeries {
    let n = r.points.len();
    SweepSeries {
        label: label.to_owned(),
        time_s: (0..n)
            .map(|i| {
                pick(i)
                    .filter(|s| s.reached > 0)
                    .map(|s| (s.time_mean_s, s.time_std_s))
            })
            .collect(),
        steps_over_delta: (0..n)
            .map(|i| {
                pick(i).map_or(f64::NAN, |s| {
                    s.steps_over_delta as f64 / s.runs.max(1) as f64
                })
            })
            .collect(),
    }
}

/// The figure: time to the destination (mean ± sd over the seeds that reached) and decision
/// steps over `δ` per run, for the DP law and the heuristic (and, when they ran, the DP law
/// after a standing start, the covariance planner and the hysteresis sweep's best setting
/// within `δ`) at every point (no marker where a controller did not run: no law from the
/// start, or a scenario without the heuristic's actions; no series for one that ran nowhere).
pub fn figure(r: &Robustness) -> SweepFigure {
    SweepFigure {
        title: format!(
            "Robustness around `{}`: DP law on the fitted model vs the paper's heuristic",
            r.scenario
        ),
        variants: r.points.iter().map(|p| p.label.clone()).collect(),
        series: {
            let mut s = vec![
                series("DP law (fitted model)", r, |i| r.points[i].dp.clone()),
                series("paper's heuristic", r, |i| r.points[i].heuristic.clone()),
            ];
            if r.config.standing_start > 0 {
                s.push(series("DP law after a standing start", r, |i| {
                    r.points[i]
                        .dp_standing_start
                        .as_ref()
                        .map(|s| s.stats.clone())
                }));
            }
            if r.config.planner {
                s.push(series("covariance planner", r, |i| {
                    r.points[i].planner.as_ref().and_then(|p| p.stats.clone())
                }));
            }
            if r.config.hysteresis_sweep {
                s.push(series("best hysteresis within δ", r, |i| {
                    r.points[i]
                        .best_hysteresis
                        .as_ref()
                        .and_then(|b| b.best.as_ref())
                        .map(|b| b.stats.clone())
                }));
            }
            // A baseline that ran at no point (the planner without a plan from the start,
            // say) would only add a legend entry.
            s.retain(|x| {
                x.time_s.iter().any(Option::is_some)
                    || x.steps_over_delta.iter().any(|v| v.is_finite())
            });
            s
        },
    }
}

/// Writes `robustness.json`, `robustness.md` and `robustness.{png,svg}` into `dir`, which must
/// exist. Returns the files written.
pub fn write_robustness(r: &Robustness, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let json = dir.join("robustness.json");
    let bytes = serde_json::to_vec_pretty(r).map_err(|e| ReportError::Format(e.to_string()))?;
    write_atomic(&json, &bytes)?;
    let md = dir.join("robustness.md");
    write_atomic(&md, to_markdown(r).as_bytes())?;
    let mut files = vec![json, md];
    files.extend(super::plot::save(&figure(r), &dir.join("robustness"))?);
    Ok(files)
}
