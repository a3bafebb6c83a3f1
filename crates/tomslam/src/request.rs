//! What a front end asks for: the options of an operation as a user gives them (a command
//! line's flags, a Python function's keyword arguments), checked once here into the
//! configurations the library runs.
//!
//! Every front end maps its arguments onto one of these requests and calls its check, so the
//! same values are accepted and refused everywhere, with the same reasons. An
//! [`InvalidOption`] names the option by its field (`runs`, `floor_check`, `w0_quantile`),
//! never by a front end's spelling of it: [`InvalidOption::render`] shows it as the front end
//! spells it (`--floor-check 0.02: …` on the command line, `floor_check = 0.02: …` in
//! Python).

use crate::dp::summary::SolveSettings;
use crate::model::fit::{FitOptions, W0Rule};
use crate::pipeline::{LOW_FLOOR, ReproduceConfig};
use crate::plan::sampled::SearchChoice;
use crate::plan::{PlanOptions, PriorMap};
use crate::scenario::Scenario;
use crate::study::robustness::RobustnessConfig;
use std::ops::RangeInclusive;

/// An option with a value the operation cannot accept.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.render(self.field, " = "))]
pub struct InvalidOption {
    /// The option's field, e.g. `runs` or `floor_check`.
    pub field: &'static str,
    /// Its value as given, when the message shows it.
    pub value: Option<String>,
    /// What is wrong and what would be valid, e.g. `give between 1 and 10000 seeds`.
    pub fix: String,
}

impl InvalidOption {
    fn new(field: &'static str, value: impl ToString, fix: impl Into<String>) -> Self {
        Self {
            field,
            value: Some(value.to_string()),
            fix: fix.into(),
        }
    }

    /// The message with the option shown as `name`, its value after `separator`:
    /// `render("--runs", " ")` gives `--runs 0: give between 1 and 10000 seeds`.
    pub fn render(&self, name: &str, separator: &str) -> String {
        match &self.value {
            Some(v) => format!("{name}{separator}{v}: {}", self.fix),
            None => format!("{name}: {}", self.fix),
        }
    }
}

/// `value` in `range`, or an error asking for that range of `what` (`seeds`, …).
fn count(
    field: &'static str,
    value: usize,
    range: RangeInclusive<usize>,
    what: &str,
) -> Result<(), InvalidOption> {
    if range.contains(&value) {
        Ok(())
    } else {
        Err(InvalidOption::new(
            field,
            value,
            format!("give between {} and {} {what}", range.start(), range.end()),
        ))
    }
}

/// A quantile in `[0, 1]`.
fn quantile(field: &'static str, q: Option<f64>) -> Result<(), InvalidOption> {
    match q {
        Some(q) if !(0.0..=1.0).contains(&q) => Err(InvalidOption::new(
            field,
            q,
            "give a quantile between 0 and 1",
        )),
        _ => Ok(()),
    }
}

/// Largest number of seeds of a Monte Carlo option (`runs`).
pub const MAX_SEEDS: usize = 10_000;
/// Largest number of factors of each robustness axis (`noise`, `geometry`, `stretch`).
pub const MAX_FACTORS: usize = 20;
/// Largest number of bootstrap replicates.
pub const MAX_BOOTSTRAP: usize = 100_000;

/// Factors on a scenario quantity: at most [`MAX_FACTORS`], each in `[0.1, 10]`, none twice.
fn factors(field: &'static str, factors: &[f64]) -> Result<(), InvalidOption> {
    if factors.len() > MAX_FACTORS {
        return Err(InvalidOption {
            field,
            value: None,
            fix: format!("{} factors; give at most {MAX_FACTORS}", factors.len()),
        });
    }
    for (i, &f) in factors.iter().enumerate() {
        if !(f.is_finite() && (0.1..=10.0).contains(&f)) {
            return Err(InvalidOption::new(
                field,
                f,
                "give factors between 0.1 and 10",
            ));
        }
        if factors[..i].contains(&f) {
            return Err(InvalidOption {
                field,
                value: None,
                fix: format!("the factor {f} is given twice; give each once"),
            });
        }
    }
    Ok(())
}

/// The options of a reproduction ([`crate::pipeline::reproduce`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ReproduceRequest {
    /// The small, fast configuration ([`ReproduceConfig::quick`]).
    pub quick: bool,
    /// Base seed.
    pub seed: u64,
    /// Seeds per controller (default: the configuration's).
    pub runs: Option<usize>,
    /// The model-error bound as this quantile (default: the scenario's `[fit]`).
    pub w0_quantile: Option<f64>,
    /// Bootstrap replicates (default: the configuration's).
    pub bootstrap: Option<usize>,
    /// Also fit models of new ground and revisits and their two-law controller.
    pub two_models: bool,
}

impl ReproduceRequest {
    /// The defaults: every option the configuration's, the two models run.
    pub fn new(quick: bool, seed: u64) -> Self {
        Self {
            quick,
            seed,
            runs: None,
            w0_quantile: None,
            bootstrap: None,
            two_models: true,
        }
    }

    /// The checked configuration on `scenario`.
    ///
    /// # Errors
    /// [`InvalidOption`] naming `runs` (1 to [`MAX_SEEDS`]), `w0_quantile` (0 to 1) or
    /// `bootstrap` (at most [`MAX_BOOTSTRAP`]).
    pub fn config(&self, scenario: &Scenario) -> Result<ReproduceConfig, InvalidOption> {
        let mut config = if self.quick {
            ReproduceConfig::quick(scenario, self.seed)
        } else {
            ReproduceConfig::full(scenario, self.seed)
        };
        if let Some(n) = self.runs {
            count("runs", n, 1..=MAX_SEEDS, "seeds")?;
            config.runs = n;
        }
        quantile("w0_quantile", self.w0_quantile)?;
        if let Some(q) = self.w0_quantile {
            config.w0_rule = W0Rule::Quantile(q);
        }
        if let Some(b) = self.bootstrap {
            if b > MAX_BOOTSTRAP {
                return Err(InvalidOption::new(
                    "bootstrap",
                    b,
                    format!("give at most {MAX_BOOTSTRAP} replicates"),
                ));
            }
            config.bootstrap = b;
        }
        config.two_models = self.two_models;
        Ok(config)
    }
}

/// The options of a robustness sweep ([`crate::study::robustness::robustness`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RobustnessRequest {
    /// Seeds per controller and point.
    pub runs: usize,
    /// Base seed.
    pub seed: u64,
    /// Factors on the odometry noise (default: [`RobustnessConfig::new`]'s).
    pub noise: Option<Vec<f64>>,
    /// Factors on the geometry (default: [`RobustnessConfig::new`]'s).
    pub geometry: Option<Vec<f64>>,
    /// Stretches of the beacon row (default: none).
    pub stretch: Option<Vec<f64>>,
    /// The model-error bound as this quantile (default: the scenario's `[fit]`).
    pub w0_quantile: Option<f64>,
    /// The lowered floor of the floor check, `None` to skip it.
    pub floor_check: Option<f64>,
    /// Independent collections per point.
    pub collections: usize,
    /// Also run the hysteresis sweep at every point.
    pub hysteresis_sweep: bool,
    /// Also run the covariance planner at every point.
    pub planner: bool,
    /// Rotations of the standing start, 0 to leave it out.
    pub standing_start: usize,
}

impl Default for RobustnessRequest {
    /// The defaults of `tomslam robustness`.
    fn default() -> Self {
        Self {
            runs: 40,
            seed: 1,
            noise: None,
            geometry: None,
            stretch: None,
            w0_quantile: None,
            floor_check: Some(LOW_FLOOR),
            collections: 1,
            hysteresis_sweep: false,
            planner: false,
            standing_start: 2,
        }
    }
}

impl RobustnessRequest {
    /// The checked configuration on `scenario`: the full reproduction's, without bootstrap or
    /// the two models.
    ///
    /// # Errors
    /// [`InvalidOption`] naming `runs` (1 to [`MAX_SEEDS`]), `w0_quantile` (0 to 1),
    /// `floor_check` (above 0 and below the scenario's δ), `collections` (1 to 100),
    /// `standing_start` (at most 100), or `noise`, `geometry` or `stretch` (see
    /// [`MAX_FACTORS`]; each factor in `[0.1, 10]`, none twice).
    pub fn config(&self, scenario: &Scenario) -> Result<RobustnessConfig, InvalidOption> {
        count("runs", self.runs, 1..=MAX_SEEDS, "seeds")?;
        quantile("w0_quantile", self.w0_quantile)?;
        let delta = scenario.task.delta;
        if let Some(f) = self.floor_check
            && !(f > 0.0 && f < delta)
        {
            return Err(InvalidOption::new(
                "floor_check",
                f,
                format!("give a floor p between 0 and δ = {delta}"),
            ));
        }
        count(
            "collections",
            self.collections,
            1..=100,
            "collections per point",
        )?;
        if self.standing_start > 100 {
            return Err(InvalidOption::new(
                "standing_start",
                self.standing_start,
                "give at most 100 rotations",
            ));
        }
        let mut reproduce = ReproduceConfig::full(scenario, self.seed);
        let defaults = RobustnessConfig::new(reproduce.clone());
        let noise = self.noise.clone().unwrap_or(defaults.noise_factors);
        let geometry = self.geometry.clone().unwrap_or(defaults.geometry_factors);
        let stretch = self.stretch.clone().unwrap_or(defaults.stretch_factors);
        factors("noise", &noise)?;
        factors("geometry", &geometry)?;
        factors("stretch", &stretch)?;
        reproduce.runs = self.runs;
        reproduce.bootstrap = 0;
        reproduce.two_models = false;
        if let Some(q) = self.w0_quantile {
            reproduce.w0_rule = W0Rule::Quantile(q);
        }
        Ok(RobustnessConfig {
            reproduce,
            noise_factors: noise,
            geometry_factors: geometry,
            stretch_factors: stretch,
            floor_check: self.floor_check,
            collections: self.collections,
            hysteresis_sweep: self.hysteresis_sweep,
            planner: self.planner,
            standing_start: self.standing_start,
        })
    }
}

/// Largest number of SLAM runs of a plan.
pub const MAX_PLAN_RUNS: usize = 10_000;
/// Largest search budget of a plan (expansions; the default is 1500).
pub const MAX_PLAN_BUDGET: usize = 100_000;

/// The options of an open-loop plan and its SLAM runs ([`crate::study::plan::study`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanRequest {
    /// The margin below δ the predicted p keeps.
    pub margin: f64,
    /// Which beacons the prediction may assume.
    pub map: PriorMap,
    /// Labels expanded before the search stops.
    pub budget: usize,
    /// Which search plans.
    pub search: SearchChoice,
    /// Sampled futures of the sampled search.
    pub particles: usize,
    /// SLAM runs of the plan.
    pub runs: usize,
    /// Base seed of those runs.
    pub seed: u64,
}

impl Default for PlanRequest {
    /// The defaults of `tomslam plan`.
    fn default() -> Self {
        Self {
            margin: crate::plan::DEFAULT_MARGIN,
            map: PriorMap::Scenario,
            budget: PlanOptions::default().max_expansions,
            search: SearchChoice::Auto,
            particles: crate::plan::sampled::DEFAULT_PARTICLES,
            runs: 20,
            seed: 1,
        }
    }
}

/// Why a plan request cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum PlanRequestError {
    /// An option is out of range.
    #[error(transparent)]
    Option(#[from] InvalidOption),
    /// Predicting whether turning back is necessary (to choose the search) failed.
    #[error("predicting whether turning back is necessary: {0}")]
    Search(crate::ekf::EkfError),
}

impl PlanRequest {
    /// The checked options on `scenario`, with the search chosen.
    ///
    /// # Errors
    /// [`PlanRequestError::Option`] naming `runs` (1 to [`MAX_PLAN_RUNS`]), `budget` (1 to
    /// [`MAX_PLAN_BUDGET`]), `margin` (in `[0, δ)`) or `particles`;
    /// [`PlanRequestError::Search`] if the prediction that chooses the search fails.
    pub fn options(&self, scenario: &Scenario) -> Result<PlanOptions, PlanRequestError> {
        if !(1..=MAX_PLAN_RUNS).contains(&self.runs) {
            return Err(InvalidOption::new(
                "runs",
                self.runs,
                format!(
                    "give between 1 and {MAX_PLAN_RUNS} SLAM runs of the plan (its realised p needs at least one)"
                ),
            )
            .into());
        }
        count("budget", self.budget, 1..=MAX_PLAN_BUDGET, "expansions")?;
        let delta = scenario.task.delta;
        if !(self.margin.is_finite() && (0.0..delta).contains(&self.margin)) {
            return Err(InvalidOption::new(
                "margin",
                self.margin,
                format!("give a margin p in [0, δ) with δ = {delta}"),
            )
            .into());
        }
        count(
            "particles",
            self.particles,
            1..=crate::plan::sampled::MAX_PARTICLES,
            "sampled futures",
        )?;
        let mode = self
            .search
            .mode(scenario, self.margin, self.particles)
            .map_err(PlanRequestError::Search)?;
        Ok(PlanOptions {
            mode,
            margin: self.margin,
            prior_map: self.map,
            max_expansions: self.budget,
            ..PlanOptions::default()
        })
    }
}

/// Checks the solver settings of a solve ([`crate::dp::summary::solve_and_summarise`]); the
/// grid sizes are checked by the solvers.
///
/// # Errors
/// [`InvalidOption`] naming `epsilon` (above 0 and at most 1e4 s), checked whatever the
/// solver, so that a bad value is never silently ignored.
pub fn check_solve(settings: &SolveSettings) -> Result<(), InvalidOption> {
    let e = settings.epsilon;
    if e.is_finite() && e > 0.0 && e <= 1.0e4 {
        Ok(())
    } else {
        Err(InvalidOption::new(
            "epsilon",
            format!("{e:e}"),
            "give a tolerance in seconds greater than 0 and at most 1e4",
        ))
    }
}

/// Checks the options of a fit ([`crate::model::fit::fit_model_with`]).
///
/// # Errors
/// [`InvalidOption`] naming `p_floor` (above 0 and at most 1e6, the range of p) or
/// `w0_quantile` (0 to 1).
pub fn check_fit(options: &FitOptions) -> Result<(), InvalidOption> {
    let f = options.p_floor;
    if !(f.is_finite() && f > 0.0 && f <= 1e6) {
        return Err(InvalidOption::new(
            "p_floor",
            format!("{f:e}"),
            "give a floor p greater than 0 and at most 1e6 (the range of p)",
        ));
    }
    match options.w0_rule {
        W0Rule::Quantile(q) => quantile("w0_quantile", Some(q)),
        _ => Ok(()),
    }
}
