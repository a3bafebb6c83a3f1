//! Filter consistency over seeded Monte Carlo runs of the closed loop (EKF-SLAM):
//! the time-resolved, run-averaged normalised estimation error squared (NEES) against its χ²
//! band.
//!
//! For run `i` and epoch `k` (the `k`-th scan, at the same time `k·T` in every run), the NEES of
//! a quantity with error `e = x̂ − x` (heading error wrapped into `[−π, π)`) and filter
//! covariance `P` is `ε_ik = eᵀ P⁻¹ e`. If the filter is consistent, `ε_ik ~ χ²_d`, and the
//! mean over `N` independent runs `ε̄_k = (1/N)·Σ_i ε_ik` satisfies `N·ε̄_k ~ χ²_{N·d}`, so at each
//! epoch it lies with probability 95 % in
//!
//! `[χ²_{N·d}⁻¹(0.025) / N, χ²_{N·d}⁻¹(0.975) / N]` (Bar-Shalom, Li & Kirubarajan 2001, §5.4).
//!
//! A filter passes on a quantity when the time mean of `ε̄_k` lies in the band and at least
//! [`IN_BAND_TARGET`] of the epochs do ([`NeesVerdict::consistent`]). The quantities are the
//! pose (`d = 3`), its position (2) and heading (1) separately, and chosen landmarks (2).
//!
//! Runs of a state-dependent controller end at different times. Epoch `k` averages over the
//! `N_k` runs still going and is judged against the band for `N_k` runs; epochs with fewer
//! than [`NeesOptions::min_runs_share`] of the runs going are left out, and so are epochs at
//! which the quantity is undefined in one of the runs going (a covariance that is not
//! positive definite, as at `t = 0` with `P_0 = 0`; a landmark not yet mapped). Leaving out
//! runs that have ended does not bias the test: a run ends on the controller's decisions,
//! which depend only on the filter's own data, and a consistent filter's NEES is `χ²_d`
//! given those data. The time mean is judged against the band for all `N` runs.

use crate::control::Controller;
use crate::geometry::wrap_angle;
use crate::mission::{
    MissionError, MissionLog, RunOptions, ScanRecord, monte_carlo::seed_of, run_mission,
};
use crate::progress::Progress;
use crate::scenario::{Backend, Jacobians, Scenario};
use nalgebra::{Matrix2, Matrix3, Point2, Vector2, Vector3};
use rayon::prelude::*;
use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::collections::BTreeMap;

/// Share of epochs that must lie inside the band (≥ 90 %).
pub const IN_BAND_TARGET: f64 = 0.9;

/// Probability mass of the band (two-sided, 95 %).
pub const BAND_CONFIDENCE: f64 = 0.95;

/// What a NEES series is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Quantity {
    /// The robot pose `(x, y, φ)`, 3 degrees of freedom.
    Pose,
    /// The robot position `(x, y)`, 2.
    Position,
    /// The robot heading `φ`, 1.
    Heading,
    /// The position of the landmark of one beacon, 2.
    Landmark {
        /// Beacon index in the scenario's world.
        beacon: usize,
    },
}

impl Quantity {
    /// Degrees of freedom `d`.
    pub fn dof(self) -> usize {
        match self {
            Quantity::Pose => 3,
            Quantity::Position | Quantity::Landmark { .. } => 2,
            Quantity::Heading => 1,
        }
    }

    /// A short name: `pose`, `position`, `heading`, `landmark3`.
    pub fn label(self) -> String {
        match self {
            Quantity::Pose => "pose".to_owned(),
            Quantity::Position => "position".to_owned(),
            Quantity::Heading => "heading".to_owned(),
            Quantity::Landmark { beacon } => format!("landmark{beacon}"),
        }
    }

    /// The pose, the position, the heading, then one landmark per beacon in `beacons`.
    pub fn all(beacons: &[usize]) -> Vec<Quantity> {
        let mut q = vec![Quantity::Pose, Quantity::Position, Quantity::Heading];
        q.extend(beacons.iter().map(|&beacon| Quantity::Landmark { beacon }));
        q
    }
}

/// The acceptance band of a run-averaged NEES.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Band {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Band {
    /// Whether `x` lies in the band (ends included).
    pub fn contains(&self, x: f64) -> bool {
        (self.low..=self.high).contains(&x)
    }
}

/// The two-sided [`BAND_CONFIDENCE`] band of the mean of `runs` independent `χ²_dof` variables:
/// `[χ²_{N·d}⁻¹(0.025) / N, χ²_{N·d}⁻¹(0.975) / N]`. `None` for `runs = 0` or `dof = 0`.
pub fn nees_band(runs: usize, dof: usize) -> Option<Band> {
    let n = runs as f64;
    let chi = ChiSquared::new(n * dof as f64).ok()?;
    let tail = 0.5 * (1.0 - BAND_CONFIDENCE);
    Some(Band {
        low: chi.inverse_cdf(tail) / n,
        high: chi.inverse_cdf(1.0 - tail) / n,
    })
}

/// An estimator whose consistency is measured: one of the EKF's linearisations or the
/// smoother.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Estimator {
    /// The standard EKF ([`Jacobians::Standard`]).
    Standard,
    /// The first-estimates EKF ([`Jacobians::FirstEstimates`]).
    FirstEstimates,
    /// The ideal EKF ([`Jacobians::Ideal`]), a simulation-only reference.
    Ideal,
    /// The smoother ([`crate::smoother`]).
    Smoother,
}

impl Estimator {
    /// The estimators `tomslam consistency` compares: the three EKFs, then the smoother.
    pub const ALL: [Estimator; 4] = [
        Estimator::Standard,
        Estimator::FirstEstimates,
        Estimator::Ideal,
        Estimator::Smoother,
    ];

    /// The name in reports: `standard`, `first_estimates`, `ideal` or `smoother`.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Standard => "standard",
            Estimator::FirstEstimates => "first_estimates",
            Estimator::Ideal => "ideal",
            Estimator::Smoother => "smoother",
        }
    }

    /// `scenario` set up to run this estimator (its `[filter]` back end and Jacobians; the
    /// smoother keeps the scenario's Jacobians, with which the planner predicts from it).
    pub fn apply(self, scenario: &mut Scenario) {
        let (backend, jacobians) = match self {
            Estimator::Standard => (Backend::Ekf, Jacobians::Standard),
            Estimator::FirstEstimates => (Backend::Ekf, Jacobians::FirstEstimates),
            Estimator::Ideal => (Backend::Ekf, Jacobians::Ideal),
            Estimator::Smoother => (Backend::Smoother, scenario.filter.jacobians),
        };
        scenario.filter.backend = backend;
        scenario.filter.jacobians = jacobians;
    }
}

impl From<Jacobians> for Estimator {
    fn from(j: Jacobians) -> Self {
        match j {
            Jacobians::Standard => Estimator::Standard,
            Jacobians::FirstEstimates => Estimator::FirstEstimates,
            Jacobians::Ideal => Estimator::Ideal,
        }
    }
}

impl std::fmt::Display for Estimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Settings of a NEES Monte Carlo experiment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NeesOptions {
    /// Number of runs `N`. Default 50.
    pub runs: usize,
    /// Run `i` uses the seed `base_seed + i`. Default 1.
    pub base_seed: u64,
    /// Beacons whose landmark NEES is computed too. Default none.
    pub beacons: Vec<usize>,
    /// Factor on the process-noise variance the filter assumes ([`RunOptions`]). Default 1.
    pub filter_noise_scale: f64,
    /// Factor on the sensor-noise variance the filter assumes ([`RunOptions`]). Default 1.
    pub filter_sensor_noise_scale: f64,
    /// Epochs at which fewer than this share of the runs are still going are left out.
    /// Default 0.5.
    pub min_runs_share: f64,
}

impl Default for NeesOptions {
    fn default() -> Self {
        Self {
            runs: 50,
            base_seed: 1,
            beacons: Vec::new(),
            filter_noise_scale: 1.0,
            filter_sensor_noise_scale: 1.0,
            min_runs_share: 0.5,
        }
    }
}

/// The NEES of `e` under the covariance `p` (Cholesky); `None` if `p` is not positive definite.
fn nees3(e: &Vector3<f64>, p: &Matrix3<f64>) -> Option<f64> {
    p.cholesky().map(|c| e.dot(&c.solve(e)))
}

/// As [`nees3`] for two dimensions.
fn nees2(e: &Vector2<f64>, p: &Matrix2<f64>) -> Option<f64> {
    p.cholesky().map(|c| e.dot(&c.solve(e)))
}

/// The NEES of `quantity` after one scan; `None` where it is undefined.
pub fn scan_nees(scan: &ScanRecord, quantity: Quantity, beacons: &[Point2<f64>]) -> Option<f64> {
    let (t, x) = (&scan.truth, &scan.estimate);
    let e = Vector3::new(
        x.x_m - t.x_m,
        x.y_m - t.y_m,
        wrap_angle(x.heading_rad - t.heading_rad),
    );
    let c = &scan.pose_cov;
    let p = Matrix3::new(c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5]);
    match quantity {
        Quantity::Pose => nees3(&e, &p),
        Quantity::Position => nees2(&e.xy(), &p.fixed_view::<2, 2>(0, 0).into_owned()),
        Quantity::Heading => (p[(2, 2)] > 0.0).then(|| e[2] * e[2] / p[(2, 2)]),
        Quantity::Landmark { beacon } => {
            let truth = beacons.get(beacon)?;
            let l = scan.landmarks.iter().find(|l| l.beacon == Some(beacon))?;
            nees2(&(l.position - truth), &l.covariance)
        }
    }
}

/// The NEES of each quantity at each scan of one run: `[quantity][epoch]`.
fn run_nees(log: &MissionLog, quantities: &[Quantity], beacons: &[Point2<f64>]) -> RunNees {
    RunNees {
        time_s: log.scans.iter().map(|s| s.time_s).collect(),
        values: quantities
            .iter()
            .map(|&q| log.scans.iter().map(|s| scan_nees(s, q, beacons)).collect())
            .collect(),
    }
}

/// The NEES of one run.
struct RunNees {
    time_s: Vec<f64>,
    values: Vec<Vec<Option<f64>>>,
}

/// The run-averaged NEES of one quantity at one epoch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NeesEpoch {
    /// Time of the epoch (s).
    pub time_s: f64,
    /// Runs averaged, `N_k`.
    pub runs: usize,
    /// Mean NEES over those runs.
    pub mean: f64,
    /// The band for `N_k` runs.
    pub band: Band,
}

/// The run-averaged NEES of one quantity over the epochs where it is judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NeesSeries {
    /// The quantity.
    pub quantity: Quantity,
    /// Its degrees of freedom.
    pub dof: usize,
    /// Runs made, `N`.
    pub runs: usize,
    /// The band for all `N` runs, against which the time mean is judged.
    pub band: Band,
    /// The epochs, in time order.
    pub epochs: Vec<NeesEpoch>,
}

/// Which side of the band an excursion is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Above the band: the filter is over-confident (its covariance too small).
    Above,
    /// Below the band: the filter is under-confident (too pessimistic).
    Below,
}

/// A maximal stretch of consecutive epochs outside the band on one side.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Excursion {
    /// Side of the band.
    pub side: Side,
    /// Time of the first epoch outside (s).
    pub from_s: f64,
    /// Time of the last epoch outside (s).
    pub to_s: f64,
    /// Epochs in the stretch.
    pub epochs: usize,
    /// The value furthest from the band.
    pub extreme: f64,
}

/// The judgement of one [`NeesSeries`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NeesVerdict {
    /// The quantity.
    pub quantity: Quantity,
    /// The band.
    pub band: Band,
    /// Epochs judged.
    pub epochs: usize,
    /// Mean of the run-averaged NEES over the epochs.
    pub time_mean: f64,
    /// Share of epochs inside the band.
    pub share_in_band: f64,
    /// Share above it (over-confident).
    pub share_above: f64,
    /// Share below it (under-confident).
    pub share_below: f64,
    /// Whether the time mean lies in the band and at least [`IN_BAND_TARGET`] of the epochs
    /// do (false for an empty series).
    pub consistent: bool,
    /// Where the series leaves the band, in time order.
    pub excursions: Vec<Excursion>,
}

impl NeesVerdict {
    /// The longest excursions, longest first (at most `count`).
    pub fn longest_excursions(&self, count: usize) -> Vec<Excursion> {
        let mut e = self.excursions.clone();
        e.sort_by(|a, b| b.epochs.cmp(&a.epochs).then(a.from_s.total_cmp(&b.from_s)));
        e.truncate(count);
        e
    }
}

impl NeesSeries {
    /// Judges the series against its band.
    pub fn verdict(&self) -> NeesVerdict {
        let n = self.epochs.len();
        let share = |f: &dyn Fn(&NeesEpoch) -> bool| {
            if n == 0 {
                0.0
            } else {
                self.epochs.iter().filter(|e| f(e)).count() as f64 / n as f64
            }
        };
        let time_mean = if n == 0 {
            f64::NAN
        } else {
            self.epochs.iter().map(|e| e.mean).sum::<f64>() / n as f64
        };
        let share_in_band = share(&|e| e.band.contains(e.mean));
        NeesVerdict {
            quantity: self.quantity,
            band: self.band,
            epochs: n,
            time_mean,
            share_in_band,
            share_above: share(&|e| e.mean > e.band.high),
            share_below: share(&|e| e.mean < e.band.low),
            consistent: n > 0 && self.band.contains(time_mean) && share_in_band >= IN_BAND_TARGET,
            excursions: self.excursions(),
        }
    }

    /// Maximal stretches of consecutive epochs outside the band on one side.
    fn excursions(&self) -> Vec<Excursion> {
        let mut out: Vec<Excursion> = Vec::new();
        let mut previous: Option<Side> = None;
        for e in &self.epochs {
            let side = if e.mean > e.band.high {
                Some(Side::Above)
            } else if e.mean < e.band.low {
                Some(Side::Below)
            } else {
                None
            };
            match (side, out.last_mut()) {
                (Some(s), Some(last)) if previous == Some(s) => {
                    last.to_s = e.time_s;
                    last.epochs += 1;
                    let further = match s {
                        Side::Above => e.mean > last.extreme,
                        Side::Below => e.mean < last.extreme,
                    };
                    if further {
                        last.extreme = e.mean;
                    }
                }
                (Some(s), _) => out.push(Excursion {
                    side: s,
                    from_s: e.time_s,
                    to_s: e.time_s,
                    epochs: 1,
                    extreme: e.mean,
                }),
                (None, _) => {}
            }
            previous = side;
        }
        out
    }
}

/// The NEES series of every quantity of one estimator.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EstimatorNees {
    /// The estimator.
    pub estimator: Estimator,
    /// Runs that reached the destination.
    pub reached: usize,
    /// One series per quantity, in the order of [`Quantity::all`].
    pub series: Vec<NeesSeries>,
}

impl EstimatorNees {
    /// The verdicts of all series.
    pub fn verdicts(&self) -> Vec<NeesVerdict> {
        self.series.iter().map(NeesSeries::verdict).collect()
    }

    /// The series of `quantity`, if computed.
    pub fn series_of(&self, quantity: Quantity) -> Option<&NeesSeries> {
        self.series.iter().find(|s| s.quantity == quantity)
    }

    /// Whether every series is consistent.
    pub fn consistent(&self) -> bool {
        self.series.iter().all(|s| s.verdict().consistent)
    }
}

/// The run average of quantity `q` at every epoch with at least `min_runs` runs going and
/// the quantity defined in all of them.
fn average(runs: &[RunNees], q: usize, quantity: Quantity, min_runs: usize) -> NeesSeries {
    let dof = quantity.dof();
    let epochs = runs.iter().map(|r| r.time_s.len()).max().unwrap_or(0);
    let mut bands: BTreeMap<usize, Band> = BTreeMap::new();
    let mut out = Vec::new();
    for k in 0..epochs {
        let going: Vec<&RunNees> = runs.iter().filter(|r| k < r.time_s.len()).collect();
        if going.len() < min_runs.max(1) {
            continue;
        }
        let Some(values) = going
            .iter()
            .map(|r| r.values[q][k])
            .collect::<Option<Vec<f64>>>()
        else {
            continue;
        };
        let n = values.len();
        let Some(band) = band_cached(&mut bands, n, dof) else {
            continue;
        };
        out.push(NeesEpoch {
            time_s: going[0].time_s[k],
            runs: n,
            mean: values.iter().sum::<f64>() / n as f64,
            band,
        });
    }
    NeesSeries {
        quantity,
        dof,
        runs: runs.len(),
        band: nees_band(runs.len(), dof).unwrap_or(Band {
            low: f64::NAN,
            high: f64::NAN,
        }),
        epochs: out,
    }
}

/// [`nees_band`], remembered per run count (the χ² quantiles are the costly part).
fn band_cached(bands: &mut BTreeMap<usize, Band>, runs: usize, dof: usize) -> Option<Band> {
    if let Some(b) = bands.get(&runs) {
        return Some(*b);
    }
    let b = nees_band(runs, dof)?;
    bands.insert(runs, b);
    Some(b)
}

/// Runs `options.runs` missions of `make()`'s controller in `scenario` with the estimator
/// `estimator` (an EKF linearisation, given as [`Jacobians`] or [`Estimator`], or the smoother;
/// replacing the scenario's `[filter]` choice), in parallel and with results independent of
/// the thread count, and averages the NEES per epoch. `progress` ticks once per run.
pub fn nees_monte_carlo<F>(
    scenario: &Scenario,
    make: F,
    estimator: impl Into<Estimator>,
    options: &NeesOptions,
    progress: &dyn Progress,
) -> Result<EstimatorNees, MissionError>
where
    F: Fn() -> Box<dyn Controller> + Sync,
{
    let estimator = estimator.into();
    let mut scenario = scenario.clone();
    estimator.apply(&mut scenario);
    let quantities = Quantity::all(&options.beacons);
    let beacons = &scenario.world.beacons;
    let runs: Vec<Result<(RunNees, bool), MissionError>> = (0..options.runs)
        .into_par_iter()
        .map(|i| {
            let run_options = RunOptions {
                seed: seed_of(options.base_seed, i),
                filter_noise_scale: options.filter_noise_scale,
                filter_sensor_noise_scale: options.filter_sensor_noise_scale,
                record_scans: true,
                record_beacons: options.beacons.clone(),
                ..RunOptions::default()
            };
            let log = run_mission(&scenario, make().as_mut(), &run_options)?;
            progress.tick();
            Ok((run_nees(&log, &quantities, beacons), log.summary.reached))
        })
        .collect();
    let runs: Vec<(RunNees, bool)> = runs.into_iter().collect::<Result<_, _>>()?;
    let reached = runs.iter().filter(|(_, r)| *r).count();
    let runs: Vec<RunNees> = runs.into_iter().map(|(r, _)| r).collect();
    let min_runs = (options.min_runs_share.clamp(0.0, 1.0) * options.runs as f64).ceil() as usize;
    Ok(EstimatorNees {
        estimator,
        reached,
        series: quantities
            .iter()
            .enumerate()
            .map(|(q, &quantity)| average(&runs, q, quantity, min_runs))
            .collect(),
    })
}

/// Every estimator on the same seeds: the report of `tomslam consistency`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConsistencyReport {
    /// Scenario name.
    pub scenario: String,
    /// Controller name.
    pub controller: String,
    /// The settings.
    pub options: NeesOptions,
    /// One entry per estimator, in the order of [`Estimator::ALL`].
    pub estimators: Vec<EstimatorNees>,
}

/// [`nees_monte_carlo`] for every estimator of [`Estimator::ALL`]: the standard and the
/// first-estimates EKF, the ideal EKF as the reference, and the smoother.
pub fn compare_estimators<F>(
    scenario: &Scenario,
    make: F,
    options: &NeesOptions,
    progress: &dyn Progress,
) -> Result<ConsistencyReport, MissionError>
where
    F: Fn() -> Box<dyn Controller> + Sync,
{
    progress.stage("NEES runs", (Estimator::ALL.len() * options.runs) as u64);
    let estimators = Estimator::ALL
        .iter()
        .map(|&e| nees_monte_carlo(scenario, &make, e, options, progress))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ConsistencyReport {
        scenario: scenario.name.clone(),
        controller: make().name(),
        options: options.clone(),
        estimators,
    })
}
