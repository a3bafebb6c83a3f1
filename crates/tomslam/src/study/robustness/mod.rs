//! The robustness sweep: is the paper's method robust around a scenario, or does it work only
//! on a knife edge?
//!
//! Each point of the sweep perturbs one thing of the base scenario — the odometry noise (its
//! standard deviations ×0.8 … ×1.2), the beacon spacing (over the same stretch of corridor),
//! the corridor width or the depth of the beacon recesses (±10 %) — and, on request, stretches
//! the beacon row about the start, which also moves its end — and runs the paper's method on
//! it from scratch, as
//! [`crate::pipeline::reproduce`] does: collect SLAM data with the scenario's protocol, fit the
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
//!
//! * `perturbation`: what a point changes ([`Perturbation`], by [`crate::scenario::edit`]);
//! * `config`: the settings and the points they make ([`RobustnessConfig`]);
//! * `results`: what a point and the sweep found ([`RobustnessPoint`], [`Robustness`]);
//! * `ratio`: the time ratios and their bootstrap intervals ([`TimeRatio`]);
//! * `run`: the sweep itself ([`robustness`]).

mod config;
mod perturbation;
mod ratio;
mod results;
mod run;

pub use config::RobustnessConfig;
pub use perturbation::Perturbation;
pub use ratio::{RATIO_RESAMPLES, TimeRatio, crossed_time_ratio, paired_time_ratio};
pub use results::{
    BestHysteresis, CollectionResult, PlannerPoint, PointStats, Robustness, RobustnessPoint,
    StandingStartPoint, SweepBaseline,
};
pub use run::robustness;
