//! Running the sweep: every point collected, fitted, solved and run in the closed loop.

use super::ratio::mean_ratio;
use super::{
    BestHysteresis, CollectionResult, Perturbation, PlannerPoint, PointStats, Robustness,
    RobustnessConfig, RobustnessPoint, StandingStartPoint, SweepBaseline, crossed_time_ratio,
};
use crate::collect::collect;
use crate::control::Predictor;
use crate::mission::monte_carlo::{self, MonteCarloStats};
use crate::pipeline::evaluate::{self, Candidate, ControllerKey};
use crate::pipeline::{ReproduceConfig, ReproduceError, fit, plan, solve};
use crate::progress::Progress;
use crate::scenario::Scenario;

/// Runs the sweep. Deterministic: the same base, settings and seed give the same result.
pub fn robustness(
    base: &Scenario,
    config: &RobustnessConfig,
    progress: &dyn Progress,
) -> Result<Robustness, ReproduceError> {
    let points = config
        .points(base)
        .into_iter()
        .map(|p| point(base, p, config, progress))
        .collect::<Result<_, _>>()?;
    Ok(Robustness {
        scenario: base.name.clone(),
        config: config.clone(),
        points,
    })
}

/// One collection's fit and its law at a perturbed scenario `s`.
struct Fitted {
    law: Result<solve::SolvedLaw, String>,
    law_with_low_floor: Option<bool>,
    predictor: Predictor,
}

fn fit_one(
    s: &Scenario,
    label: &str,
    seed: u64,
    sweep: &RobustnessConfig,
    progress: &dyn Progress,
) -> Result<Fitted, ReproduceError> {
    let config = &sweep.reproduce;
    let stage = if sweep.collections > 1 {
        format!("{label}: collect (seed {seed})")
    } else {
        format!("{label}: collect")
    };
    progress.stage(&stage, crate::collect::run_count(s, &config.collect) as u64);
    let data = collect(s, &config.collect, seed, progress)?;
    let boot = fit::BootstrapConfig {
        replicates: 0,
        seed,
    };
    let fitted = fit::fit_stage(s, &data, config.w0_rule, boot)?;
    let law =
        solve::solve_law(&fitted.model, s, config).map_err(|e| format!("dynamic programming: {e}"));
    let law_with_low_floor = match sweep.floor_check {
        Some(floor) => Some(crate::pipeline::has_law_with_floor(
            s, &data, config, floor,
        )?),
        None => None,
    };
    Ok(Fitted {
        law,
        law_with_low_floor,
        predictor: fit::model_predictor(s, &fitted.model),
    })
}

/// Runs one controller entry over the point's seeds (`None` when it was skipped, with the
/// reason in the evaluation).
fn run_entry(
    s: &Scenario,
    entry: Candidate,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<evaluate::Evaluation, ReproduceError> {
    Ok(evaluate::evaluate(s, &[entry], config, progress)?)
}

/// One collection at a point: its base seed, fit and law, and the law's closed-loop runs
/// (`None` without a law from the start).
struct Collected {
    seed: u64,
    fitted: Fitted,
    runs: Option<MonteCarloStats>,
    /// The same law after a standing start, when the sweep asks for it.
    standing: Option<MonteCarloStats>,
}

impl Collected {
    fn certified(&self) -> Option<[f64; 2]> {
        self.fitted
            .law
            .as_ref()
            .ok()
            .map(|v| [v.summary.v_lower_s, v.summary.v_upper_s])
    }
}

/// Every collection of a point: collect, fit, solve and run the law.
fn collections(
    s: &Scenario,
    label: &str,
    sweep: &RobustnessConfig,
    progress: &dyn Progress,
) -> Result<Vec<Collected>, ReproduceError> {
    let config = &sweep.reproduce;
    (0..sweep.collections.max(1))
        .map(|c| {
            let seed = monte_carlo::seed_of(config.seed, c);
            let fitted = fit_one(s, label, seed, sweep, progress)?;
            let entry = evaluate::law_entry(
                ControllerKey::Dp,
                &fitted.law,
                s,
                &fitted.predictor,
                "DP law u*(p, d) on the fitted model",
            );
            let runs = run_entry(s, entry, config, progress)?
                .controllers
                .into_iter()
                .next()
                .map(|c| c.stats);
            let standing = if sweep.standing_start > 0 {
                let law = evaluate::law_entry(
                    ControllerKey::DpStandingStart,
                    &fitted.law,
                    s,
                    &fitted.predictor,
                    "DP law u*(p, d) on the fitted model",
                );
                let entry = evaluate::standing_start_entry(
                    ControllerKey::DpStandingStart,
                    law,
                    s,
                    sweep.standing_start,
                );
                run_entry(s, entry, config, progress)?
                    .controllers
                    .into_iter()
                    .next()
                    .map(|c| c.stats)
            } else {
                None
            };
            Ok(Collected {
                seed,
                fitted,
                runs,
                standing,
            })
        })
        .collect()
}

/// Each collection's own result, for a sweep with several.
fn collection_results(all: &[Collected], heuristic: Option<&PointStats>) -> Vec<CollectionResult> {
    if all.len() < 2 {
        return Vec::new();
    }
    all.iter()
        .map(|c| {
            let dp = c.runs.as_ref().map(PointStats::from);
            let time_ratio = dp
                .as_ref()
                .zip(heuristic)
                .and_then(|(d, h)| mean_ratio(&d.times_s, &h.times_s));
            CollectionResult {
                seed: c.seed,
                certified_s: c.certified(),
                dp,
                time_ratio,
            }
        })
        .collect()
}

fn point(
    base: &Scenario,
    perturbation: Perturbation,
    sweep: &RobustnessConfig,
    progress: &dyn Progress,
) -> Result<RobustnessPoint, ReproduceError> {
    let config = &sweep.reproduce;
    let label = perturbation.label();
    let s = perturbation.apply(base);
    let all = collections(&s, &label, sweep, progress)?;
    let heuristic_run = run_entry(&s, evaluate::heuristic_entry(&s), config, progress)?;
    let heuristic = heuristic_run
        .controllers
        .first()
        .map(|c| PointStats::from(&c.stats));
    let law_from_start = all.iter().all(|c| c.fitted.law.is_ok());
    // Every run of every law, collection by collection; none when a collection has no law.
    let pooled: Vec<_> = all
        .iter()
        .flat_map(|c| c.runs.iter().flat_map(|m| m.summaries.iter().cloned()))
        .collect();
    let dp = law_from_start.then(|| PointStats::from(&monte_carlo::stats(&pooled)));
    let holds = match (&dp, &heuristic) {
        (Some(d), Some(h)) => {
            d.reached == d.runs
                && d.steps_over_delta == 0
                && (h.reached == 0 || d.time_mean_s <= h.time_mean_s)
        }
        (Some(d), None) => d.reached == d.runs && d.steps_over_delta == 0,
        _ => false,
    };
    let rows: Vec<Vec<Option<f64>>> = all
        .iter()
        .filter_map(|c| c.runs.as_ref().map(|m| PointStats::from(m).times_s))
        .collect();
    let time_ratio = heuristic
        .as_ref()
        .filter(|_| law_from_start)
        .and_then(|h| crossed_time_ratio(&rows, &h.times_s, config.seed));
    let brackets: Vec<[f64; 2]> = all.iter().filter_map(Collected::certified).collect();
    let no_law = all.iter().find_map(|c| {
        c.fitted.law.as_ref().err().map(|e| match all.len() {
            1 => e.clone(),
            _ => format!("collection seed {}: {e}", c.seed),
        })
    });
    let low_floor: Vec<bool> = all
        .iter()
        .filter_map(|c| c.fitted.law_with_low_floor)
        .collect();
    let (planner, best_hysteresis) =
        baselines(&s, law_from_start.then_some(&rows[..]), sweep, progress)?;
    let dp_standing_start =
        standing_start_point(&all, heuristic.as_ref(), sweep).filter(|_| law_from_start);
    Ok(RobustnessPoint {
        perturbation,
        label,
        law_from_start,
        certified_s: law_from_start.then(|| {
            [
                brackets.iter().map(|b| b[0]).fold(f64::INFINITY, f64::min),
                brackets
                    .iter()
                    .map(|b| b[1])
                    .fold(f64::NEG_INFINITY, f64::max),
            ]
        }),
        no_law,
        law_with_low_floor: (!low_floor.is_empty()).then(|| low_floor.iter().all(|&b| b)),
        collections: collection_results(&all, heuristic.as_ref()),
        dp,
        heuristic,
        heuristic_skipped: heuristic_run
            .skipped
            .iter()
            .find(|k| k.key == ControllerKey::Heuristic)
            .map(|k| k.reason.clone()),
        time_ratio,
        holds,
        best_hysteresis,
        planner,
        dp_standing_start,
    })
}

/// Every collection's law after the standing start, pooled; `None` when it did not run.
fn standing_start_point(
    all: &[Collected],
    heuristic: Option<&PointStats>,
    sweep: &RobustnessConfig,
) -> Option<StandingStartPoint> {
    let runs: Vec<&MonteCarloStats> = all.iter().filter_map(|c| c.standing.as_ref()).collect();
    if runs.is_empty() || runs.len() != all.len() {
        return None;
    }
    let pooled: Vec<_> = runs
        .iter()
        .flat_map(|m| m.summaries.iter().cloned())
        .collect();
    let stats = PointStats::from(&monte_carlo::stats(&pooled));
    let rows: Vec<Vec<Option<f64>>> = runs.iter().map(|m| PointStats::from(*m).times_s).collect();
    let holds = stats.reached == stats.runs
        && stats.steps_over_delta == 0
        && heuristic.is_none_or(|h| h.reached == 0 || stats.time_mean_s <= h.time_mean_s);
    Some(StandingStartPoint {
        rotations: sweep.standing_start,
        time_ratio: heuristic
            .and_then(|h| crossed_time_ratio(&rows, &h.times_s, sweep.reproduce.seed)),
        stats,
        holds,
    })
}

/// The optional baselines at the perturbed scenario `s`: the covariance planner and the
/// hysteresis sweep's best setting within `δ`, each against the DP laws' per-seed times
/// `rows` (one row per collection; `None` without a law from the start).
fn baselines(
    s: &Scenario,
    rows: Option<&[Vec<Option<f64>>]>,
    sweep: &RobustnessConfig,
    progress: &dyn Progress,
) -> Result<(Option<PlannerPoint>, Option<SweepBaseline>), ReproduceError> {
    let config = &sweep.reproduce;
    let planner = if sweep.planner {
        let entry = match crate::pipeline::planner_skipped(&plan::plan_stage(s, config)) {
            Some(skipped) => Err(skipped),
            None => evaluate::planner_entry(s, config),
        };
        let run = run_entry(s, entry, config, progress)?;
        let stats = run.controllers.first().map(|c| PointStats::from(&c.stats));
        Some(PlannerPoint {
            dp_ratio: stats
                .as_ref()
                .zip(rows)
                .and_then(|(p, r)| crossed_time_ratio(r, &p.times_s, config.seed)),
            stats,
            skipped: run.skipped.first().map(|k| k.reason.clone()),
        })
    } else {
        None
    };
    let best_hysteresis = if sweep.hysteresis_sweep {
        Some(sweep_baseline(s, rows, config, progress)?)
    } else {
        None
    };
    Ok((planner, best_hysteresis))
}

/// The hysteresis sweep at the perturbed scenario `s` and its fastest setting within `δ`,
/// run again for its per-seed times; `rows` are the DP laws' per-seed times (one row per
/// collection) for the ratio.
fn sweep_baseline(
    s: &Scenario,
    rows: Option<&[Vec<Option<f64>>]>,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<SweepBaseline, ReproduceError> {
    let sweep = evaluate::sweep_stage(s, config, progress)?;
    let within_delta = sweep
        .iter()
        .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
        .count();
    let best = match evaluate::best_of_sweep(&sweep) {
        None => None,
        Some(e) => {
            let entry = evaluate::hysteresis_entry(
                ControllerKey::BestHysteresis,
                &s.actions,
                (e.speed_m_per_s, e.upper, e.lower),
                "best of the hysteresis sweep within δ".to_owned(),
            );
            let stats = run_entry(s, entry, config, progress)?
                .controllers
                .first()
                .map(|c| PointStats::from(&c.stats));
            stats.map(|stats| BestHysteresis {
                speed_m_per_s: e.speed_m_per_s,
                upper: e.upper,
                lower: e.lower,
                dp_ratio: rows.and_then(|r| crossed_time_ratio(r, &stats.times_s, config.seed)),
                stats,
            })
        }
    };
    Ok(SweepBaseline {
        settings: sweep.len(),
        within_delta,
        best,
    })
}
