//! The robustness sweep: is the paper's method robust around a scenario, or does it work only
//! on a knife edge?
//!
//! Each point of the sweep perturbs one thing of the base scenario — the odometry noise (its
//! standard deviations ×0.8 … ×1.2), the beacon spacing (over the same stretch of corridor),
//! the corridor width or the depth of the beacon recesses (±10 %) — and, on request, stretches
//! the beacon row about the start, which also moves its end — and runs the paper's method on
//! it from scratch, as
//! [`super::reproduce`] does: collect SLAM data with the scenario's protocol, fit the
//! per-action models (Section III-A), solve the certified DP (Section III), and run its law and
//! the paper's heuristic in the closed loop over the same seeds. A point *holds* when the DP has
//! a law from the start, the law reaches the destination on every seed with no decision step
//! over `δ`, and it is no slower than the heuristic.
//!
//! Closed-loop times vary a lot from seed to seed (a few seeds that shuttle near `δ` take
//! twice the median), so each point also carries the ratio of the DP law's mean time to the
//! heuristic's with a 95 % interval from a paired bootstrap over the seeds
//! ([`paired_time_ratio`]): where it contains 1, the seeds run cannot tell which is faster.
//!
//! That interval holds the fitted law fixed, but the law depends on the collected data too:
//! on `paper` the DP law's time over the heuristic's at odometry noise ×1.1 ranges from 0.64
//! to 0.94 over six collection seeds (0.69 to 0.95 at nominal before its viewpoint gate). With [`RobustnessConfig::collections`] > 1 every point collects, fits
//! and solves that many times from independent collection seeds, runs every law on the same
//! closed-loop seeds, and the interval comes from a bootstrap over both collections and seeds
//! ([`crossed_time_ratio`]).
//!
//! Two baselines can run beside the heuristic on the same seeds, neither changing whether a
//! point holds: the reproduction's hysteresis sweep, of which the fastest setting with no
//! decision step over `δ` is kept ([`RobustnessConfig::hysteresis_sweep`]), and the
//! covariance planner, with whether it turns back ([`RobustnessConfig::planner`]).

use super::evaluate::{self, Candidate, ControllerKey};
use super::{LOW_FLOOR, ReproduceConfig, ReproduceError, fit, plan, solve};
use crate::collect::collect;
use crate::control::Predictor;
use crate::mission::monte_carlo::{self, MonteCarloStats};
use crate::progress::Progress;
use crate::scenario::{Scenario, edit};
use rand::{RngExt, SeedableRng};
use serde::Serialize;

/// What one point of the sweep changes in the base scenario.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", content = "factor", rename_all = "snake_case")]
pub enum Perturbation {
    /// The base scenario itself.
    Nominal,
    /// Every odometry noise standard deviation scaled by the factor (variances by its square).
    OdometryNoise(f64),
    /// Beacon spacing scaled by the factor over the same stretch of corridor
    /// ([`respace_beacons`](edit::respace_beacons)): the first and the last beacon stay, and
    /// as many beacons stand evenly between them as make the gaps nearest the factor times the
    /// mean gap (on `paper` ×0.9 gives 23 beacons 1.36 m apart, ×1.1 19 beacons 1.67 m apart;
    /// 21 at 1.5 m). The density of the map changes, not where it ends.
    BeaconSpacing(f64),
    /// Every beacon's distance along `x` from the start scaled by the factor: the spacing and
    /// the extent of the beacon row change together, so ×0.9 on `paper` ends the row 0.8 m
    /// short of the destination. Not in the default sweep ([`RobustnessConfig::stretch_factors`]).
    BeaconStretch(f64),
    /// Corridor width scaled by the factor: every wall's and beacon's offset across the
    /// corridor (along `y`) from the start.
    CorridorWidth(f64),
    /// Depth of the beacon-recess fins (walls shorter than 1 m) scaled by the factor.
    FinDepth(f64),
}

impl Perturbation {
    /// The perturbed scenario.
    pub fn apply(self, base: &Scenario) -> Scenario {
        match self {
            Perturbation::Nominal => base.clone(),
            Perturbation::OdometryNoise(f) => edit::scale_noise(base, f),
            Perturbation::FinDepth(f) => edit::scale_fins(base, f),
            Perturbation::BeaconSpacing(f) => edit::respace_beacons(base, f),
            Perturbation::BeaconStretch(f) => edit::stretch_beacons(base, f),
            Perturbation::CorridorWidth(f) => edit::scale_width(base, f),
        }
    }

    /// A short label, as in the table and the figure.
    pub fn label(self) -> String {
        match self {
            Perturbation::Nominal => "nominal".to_owned(),
            Perturbation::OdometryNoise(f) => format!("odometry noise ×{f}"),
            Perturbation::BeaconSpacing(f) => format!("beacon spacing ×{f}"),
            Perturbation::BeaconStretch(f) => format!("beacon row stretched ×{f}"),
            Perturbation::CorridorWidth(f) => format!("corridor width ×{f}"),
            Perturbation::FinDepth(f) => format!("fin depth ×{f}"),
        }
    }
}

/// Settings of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessConfig {
    /// Collection protocol, seeds, DP grid and `w_i0` rule of every point (the bootstrap and
    /// the Section V option are not used).
    pub reproduce: ReproduceConfig,
    /// Factors on the odometry noise standard deviations.
    pub noise_factors: Vec<f64>,
    /// Factors on the geometry: beacon spacing, corridor width and (when the scenario has
    /// fins) fin depth.
    pub geometry_factors: Vec<f64>,
    /// Factors of [`Perturbation::BeaconStretch`], after the geometry points (default none).
    pub stretch_factors: Vec<f64>,
    /// Also refit every point with the power laws' floor lowered to this `p` (instead of the
    /// paper's 0.0005, below which every action maps `p` to the floor itself) and record
    /// whether that model still has a law from the start: whether the law owes its
    /// existence to the floor rule. `None` skips the check.
    pub floor_check: Option<f64>,
    /// Independent collections per point (at least 1): collection `c` collects its SLAM data
    /// from base seed `seed + c` and gets its own fit and law; every law runs the same
    /// closed-loop seeds. 1 is the paper's method as it is, one fit per point.
    pub collections: usize,
    /// Also run the reproduction's hysteresis sweep (speed × upper × lower threshold) at
    /// every point on its training seeds ([`ReproduceConfig::sweep_training_seed`]), and
    /// report its fastest setting that reached on every training seed with no decision step
    /// over `δ`, run again on the point's seeds ([`RobustnessPoint::best_hysteresis`]): the
    /// paper's heuristic passes `δ` on about a fifth of its steps, this baseline on none.
    /// It does not change whether a point holds.
    pub hysteresis_sweep: bool,
    /// Also run the receding-horizon covariance planner ([`crate::plan`]) at every point on
    /// the same seeds ([`RobustnessPoint::planner`]): the fastest controller within `δ` in
    /// the reproduction, and whether it turns back there. It does not change whether a
    /// point holds.
    pub planner: bool,
    /// Also run each collection's DP law after a standing start of this many rotations on
    /// the spot ([`crate::control::StandingStart`]), on the same seeds, with a verdict of its
    /// own ([`RobustnessPoint::dp_standing_start`]); 0 leaves it out. It does not change
    /// whether a point holds, which is the paper's method's verdict.
    pub standing_start: usize,
}

impl RobustnessConfig {
    /// The default sweep: noise ×0.8, ×0.9, ×1.1, ×1.2 and geometry ×0.9, ×1.1, with the
    /// reproduction's settings.
    pub fn new(reproduce: ReproduceConfig) -> Self {
        Self {
            reproduce,
            noise_factors: vec![0.8, 0.9, 1.1, 1.2],
            geometry_factors: vec![0.9, 1.1],
            stretch_factors: Vec::new(),
            floor_check: Some(LOW_FLOOR),
            collections: 1,
            hysteresis_sweep: false,
            planner: false,
            standing_start: 2,
        }
    }

    /// The points of the sweep on `base`, nominal first: one perturbation at a time.
    pub fn points(&self, base: &Scenario) -> Vec<Perturbation> {
        let has_fins = edit::has_fins(&base.world.walls);
        let mut points = vec![Perturbation::Nominal];
        points.extend(
            self.noise_factors
                .iter()
                .map(|&f| Perturbation::OdometryNoise(f)),
        );
        for &f in &self.geometry_factors {
            points.push(Perturbation::BeaconSpacing(f));
        }
        for &f in &self.geometry_factors {
            points.push(Perturbation::CorridorWidth(f));
        }
        if has_fins {
            for &f in &self.geometry_factors {
                points.push(Perturbation::FinDepth(f));
            }
        }
        points.extend(
            self.stretch_factors
                .iter()
                .map(|&f| Perturbation::BeaconStretch(f)),
        );
        points
    }
}

/// One controller's closed-loop results at a point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointStats {
    /// Seeds run.
    pub runs: usize,
    /// Seeds that reached the destination.
    pub reached: usize,
    /// Mean time over the seeds that reached (s; 0 when none did).
    pub time_mean_s: f64,
    /// Its standard deviation (s).
    pub time_std_s: f64,
    /// Decision steps with `p > δ`, over all seeds.
    pub steps_over_delta: usize,
    /// Share of all decision steps with `p > δ`.
    pub share_steps_over_delta: f64,
    /// Largest `p` at a decision step.
    pub max_p: f64,
    /// Time to the destination per seed, in seed order (s; `None` where it did not reach).
    pub times_s: Vec<Option<f64>>,
    /// Backward drives per run, the turn-backs of the paper's premise.
    pub backward_per_run: f64,
    /// Rotations per run.
    pub rotations_per_run: f64,
    /// Rotations per run made on the spot at the start, before the first drive.
    pub rotations_at_start_per_run: f64,
}

impl From<&MonteCarloStats> for PointStats {
    fn from(s: &MonteCarloStats) -> Self {
        Self {
            runs: s.runs,
            reached: s.reached,
            time_mean_s: if s.reached > 0 { s.time_mean_s } else { 0.0 },
            time_std_s: if s.reached > 0 { s.time_std_s } else { 0.0 },
            steps_over_delta: s.summaries.iter().map(|m| m.steps_over_delta).sum(),
            share_steps_over_delta: s.share_steps_over_delta,
            max_p: s.max_p,
            times_s: s
                .summaries
                .iter()
                .map(|m| m.reached.then_some(m.time_s))
                .collect(),
            backward_per_run: s.per_run(|m| m.backward_steps),
            rotations_per_run: s.per_run(|m| m.rotations),
            rotations_at_start_per_run: s.per_run(|m| m.rotations_at_start),
        }
    }
}

/// The result at one point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessPoint {
    /// What was perturbed.
    pub perturbation: Perturbation,
    /// Its label.
    pub label: String,
    /// Whether the DP on the fitted model has a law from the start.
    pub law_from_start: bool,
    /// Its certified bracket on the time from the start, `[lower, upper]` (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certified_s: Option<[f64; 2]>,
    /// Why there is no law from the start, if there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_law: Option<String>,
    /// With the fit's floor lowered to [`RobustnessConfig::floor_check`]: whether that
    /// model has a law from the start (`None`: not checked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub law_with_low_floor: Option<bool>,
    /// The DP law in the closed loop (when it has a law from the start).
    pub dp: Option<PointStats>,
    /// The paper's heuristic in the closed loop, same seeds (when the scenario has its
    /// actions).
    pub heuristic: Option<PointStats>,
    /// Why the heuristic did not run, if it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heuristic_skipped: Option<String>,
    /// The DP law's mean time over the heuristic's on the seeds both reached, with its
    /// interval: from the paired bootstrap over seeds ([`paired_time_ratio`]), or with
    /// several collections the crossed one over laws and seeds ([`crossed_time_ratio`]).
    /// `None` when fewer than two seeds have both times.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_ratio: Option<TimeRatio>,
    /// Whether the point holds: a law from the start, every seed reached, no decision step
    /// over `δ`, and a mean time no longer than the heuristic's (with several collections:
    /// a law from the start at every one, and the DP statistics over all their runs).
    pub holds: bool,
    /// Each collection's own result, when the sweep has more than one per point (empty
    /// otherwise; [`Self::dp`] then pools all of them, collection by collection).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub collections: Vec<CollectionResult>,
    /// The hysteresis sweep at this point, with [`RobustnessConfig::hysteresis_sweep`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_hysteresis: Option<SweepBaseline>,
    /// The covariance planner at this point, with [`RobustnessConfig::planner`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerPoint>,
    /// The DP laws after a standing start, with [`RobustnessConfig::standing_start`] > 0 and
    /// a law from the start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_standing_start: Option<StandingStartPoint>,
}

/// The DP laws of a point after a standing start, pooled over the collections as
/// [`RobustnessPoint::dp`] is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StandingStartPoint {
    /// Rotations on the spot before the law takes over.
    pub rotations: usize,
    /// The closed-loop results.
    pub stats: PointStats,
    /// Its mean time over the heuristic's, as [`RobustnessPoint::time_ratio`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_ratio: Option<TimeRatio>,
    /// Whether it meets the point's target: every seed reached, no decision step over `δ`,
    /// and no slower than the heuristic.
    pub holds: bool,
}

/// The covariance planner at a point of the sweep, on the point's seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannerPoint {
    /// Its closed-loop results (`None` when it could not run, with the reason in
    /// [`Self::skipped`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stats: Option<PointStats>,
    /// Why it did not run, if it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skipped: Option<String>,
    /// The DP law's mean time over the planner's, as [`RobustnessPoint::time_ratio`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_ratio: Option<TimeRatio>,
}

/// The hysteresis sweep at a point: how many settings ran, and the fastest that stayed
/// within `δ`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepBaseline {
    /// Settings of the sweep run at the point.
    pub settings: usize,
    /// Settings that reached on every seed with no decision step over `δ`.
    pub within_delta: usize,
    /// The fastest of those, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best: Option<BestHysteresis>,
}

/// The fastest setting of a point's hysteresis sweep within `δ` on the sweep's training seeds,
/// run again on the point's seeds for its per-seed times.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BestHysteresis {
    /// Driving speed (m/s).
    pub speed_m_per_s: f64,
    /// Rotate back above this `p`.
    pub upper: f64,
    /// Forward again at this `p`.
    pub lower: f64,
    /// Its closed-loop results.
    pub stats: PointStats,
    /// The DP law's mean time over this setting's, as [`RobustnessPoint::time_ratio`]
    /// (paired over seeds, or crossed over laws and seeds); `None` without a law or with
    /// fewer than two common seeds. The setting was picked on the sweep's training seeds, not
    /// on these.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_ratio: Option<TimeRatio>,
}

/// One collection's fit and law at a point of a sweep with several collections per point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CollectionResult {
    /// Base seed of the collection.
    pub seed: u64,
    /// Its certified bracket on the time from the start, `[lower, upper]` (s), when the DP on
    /// its fit has a law from the start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certified_s: Option<[f64; 2]>,
    /// Its law in the closed loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp: Option<PointStats>,
    /// Its law's mean time over the heuristic's, on the seeds both reached.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_ratio: Option<f64>,
}

/// One controller's mean time over another's on the same seeds, with a 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TimeRatio {
    /// Mean time of the first over mean time of the second, over the seeds both reached.
    pub ratio: f64,
    /// The 2.5 % and 97.5 % quantiles of the same ratio over [`RATIO_RESAMPLES`] resamples
    /// of those seeds (drawn with replacement, each seed keeping both of its times; with
    /// several laws, of the laws and the seeds).
    pub ci95: [f64; 2],
    /// Seeds on which both reached (with several laws: pairs of a law and a seed on which
    /// both reached).
    pub seeds: usize,
}

/// Resamples of the paired bootstrap in [`paired_time_ratio`].
pub const RATIO_RESAMPLES: usize = 2000;

/// The ratio of mean times `a / b` over the seeds where both have a time (`a[i]`, `b[i]` are
/// the times of seed `i`), with a 95 % percentile interval from a paired bootstrap: each
/// resample draws that many seeds with replacement and keeps both times of every seed drawn,
/// so the interval reflects the seed-to-seed spread of the difference, not of each
/// controller alone. Deterministic for a given `seed`. `None` with fewer than two such seeds
/// or a zero mean.
pub fn paired_time_ratio(a: &[Option<f64>], b: &[Option<f64>], seed: u64) -> Option<TimeRatio> {
    let pairs: Vec<(f64, f64)> = a.iter().zip(b).filter_map(|(x, y)| x.zip(*y)).collect();
    let n = pairs.len();
    let ratio_of = |sum: (f64, f64)| (sum.1 > 0.0).then(|| sum.0 / sum.1);
    let sum = |it: &mut dyn Iterator<Item = (f64, f64)>| {
        it.fold((0.0, 0.0), |(sa, sb), (x, y)| (sa + x, sb + y))
    };
    let ratio = mean_ratio(a, b)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let ratios: Vec<f64> = (0..RATIO_RESAMPLES)
        .filter_map(|_| ratio_of(sum(&mut (0..n).map(|_| pairs[rng.random_range(0..n)]))))
        .collect();
    if ratios.is_empty() {
        return None;
    }
    Some(interval(ratio, ratios, n))
}

/// The ratio of mean times `a / b` over the seeds where both have a time: the estimate of
/// [`paired_time_ratio`], without its interval. `None` with fewer than two such seeds or a
/// zero mean.
fn mean_ratio(a: &[Option<f64>], b: &[Option<f64>]) -> Option<f64> {
    let (mut sa, mut sb, mut n) = (0.0, 0.0, 0usize);
    for (x, y) in a.iter().zip(b).filter_map(|(x, y)| x.zip(*y)) {
        sa += x;
        sb += y;
        n += 1;
    }
    (n >= 2 && sb > 0.0).then(|| sa / sb)
}

/// The estimate with the 2.5 % and 97.5 % quantiles of its resampled values (not empty).
fn interval(ratio: f64, mut resampled: Vec<f64>, seeds: usize) -> TimeRatio {
    resampled.sort_by(f64::total_cmp);
    let at = |q: f64| resampled[((resampled.len() - 1) as f64 * q).round() as usize];
    TimeRatio {
        ratio,
        ci95: [at(0.025), at(0.975)],
        seeds,
    }
}

/// The ratio of mean times of several laws (`rows[c][i]`: law `c` on seed `i`) over one
/// controller (`b[i]`) on the same seeds, over every pair `(c, i)` where both have a time,
/// with a 95 % percentile interval from a crossed bootstrap: each resample draws the laws and
/// the seeds, each with replacement, and keeps every pair of a drawn law and a drawn seed. The
/// interval so reflects how much the ratio depends on the law (the data it was fitted on) as
/// well as on the seeds; the paired bootstrap over all pairs would treat the laws' runs as
/// independent seeds and come out too narrow. Deterministic for a given `seed`. `None` with
/// fewer than two such pairs or a zero mean; with one law, [`paired_time_ratio`].
pub fn crossed_time_ratio(
    rows: &[Vec<Option<f64>>],
    b: &[Option<f64>],
    seed: u64,
) -> Option<TimeRatio> {
    if let [row] = rows {
        return paired_time_ratio(row, b, seed);
    }
    let (k, n) = (rows.len(), b.len());
    let time = |c: usize, i: usize| rows[c].get(i).copied().flatten().zip(b[i]);
    let ratio_of = |laws: &[usize], seeds: &[usize]| {
        let (mut sa, mut sb, mut pairs) = (0.0, 0.0, 0usize);
        for &c in laws {
            for (x, y) in seeds.iter().filter_map(|&i| time(c, i)) {
                sa += x;
                sb += y;
                pairs += 1;
            }
        }
        (sb > 0.0).then(|| (sa / sb, pairs))
    };
    let every_law: Vec<usize> = (0..k).collect();
    let every_seed: Vec<usize> = (0..n).collect();
    let (ratio, pairs) = ratio_of(&every_law, &every_seed)?;
    if pairs < 2 {
        return None;
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let ratios: Vec<f64> = (0..RATIO_RESAMPLES)
        .filter_map(|_| {
            let laws: Vec<usize> = (0..k).map(|_| rng.random_range(0..k)).collect();
            let seeds: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            ratio_of(&laws, &seeds).map(|r| r.0)
        })
        .collect();
    if ratios.is_empty() {
        return None;
    }
    Some(interval(ratio, ratios, pairs))
}

/// The whole sweep, as written to `robustness.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robustness {
    /// The base scenario's name.
    pub scenario: String,
    /// The settings.
    pub config: RobustnessConfig,
    /// One result per point, nominal first.
    pub points: Vec<RobustnessPoint>,
}

impl Robustness {
    /// Points that hold, out of all.
    pub fn held(&self) -> (usize, usize) {
        let held = self.points.iter().filter(|p| p.holds).count();
        (held, self.points.len())
    }
}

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
    law: Result<solve::Variant, String>,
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
    let law = solve::solve_variant(&fitted.model, s, config)
        .map_err(|e| format!("dynamic programming: {e}"));
    let law_with_low_floor = match sweep.floor_check {
        Some(floor) => Some(super::has_law_with_floor(s, &data, config, floor)?),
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
        let entry = match super::planner_skipped(&plan::plan_stage(s, config)) {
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
