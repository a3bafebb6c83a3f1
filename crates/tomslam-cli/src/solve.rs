//! `tomslam solve`: compute a minimal-time control law (paper Section III) and its figures.

use crate::common::Bar;
use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use tomslam::action::Heading;
use tomslam::dp::certified::DEFAULT_N_P;
use tomslam::dp::paper::{BeyondStart, PAPER_ITERATIONS};
use tomslam::dp::summary::{SolveSettings, SolveSummary, Solver, solve_and_summarise};
use tomslam::dp::{Problem, SolveOptions};
use tomslam::model::Model;

/// Which solver to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// Certified upper/lower bounds by label-setting; its law never violates p ≤ δ and never
    /// takes longer than the reported upper bound (default).
    Certified,
    /// The algorithm of Section III-C as written (signed p, bilinear interpolation, Jacobi
    /// value iteration from V0 = 0, tolerance ε); a baseline without guarantees.
    Paper,
}

/// `--beyond-start` (see [`BeyondStart`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BeyondStartArg {
    /// Successors beyond the start reuse the value at d0 (default).
    Clamp,
    /// Actions leading beyond the start are inadmissible.
    Forbid,
}

/// Arguments of `tomslam solve`.
#[derive(Args, Debug, Clone)]
pub struct SolveArgs {
    /// Error-growth model: the preset `paper` (Section IV-A) or a JSON model file.
    #[arg(long, default_value = "paper")]
    pub model: String,
    /// Solver.
    #[arg(long, value_enum, default_value_t = SolverKind::Certified)]
    pub solver: SolverKind,
    /// Grid nodes on p ∈ [0, δ] (certified; plus nodes at map floors) or on [−δ, δ] (paper).
    /// Default: 2000 for certified (within 2 % of the optimum on the paper preset), 100 for
    /// paper.
    #[arg(long)]
    pub np: Option<usize>,
    /// Grid nodes on d ∈ [0, d0]. Default: certified picks the smallest n ≥ 100 whose spacing
    /// divides every step (exact d; 209 for the paper preset); paper uses 100.
    #[arg(long)]
    pub nd: Option<usize>,
    /// Error-bound limit δ: the constraint p_k ≤ δ at every step (overrides the model's
    /// default; paper: 0.015).
    #[arg(long)]
    pub delta: Option<f64>,
    /// Start distance d0 in metres (overrides the model's default; paper: 26).
    #[arg(long)]
    pub d0: Option<f64>,
    /// Initial error bound p0 (overrides the model's default; paper: 0).
    #[arg(long)]
    pub p0: Option<f64>,
    /// Tolerance ε of the paper solver's Step 4 (s): value iteration stops when no value
    /// changes by more than ε between sweeps. Ignored by the certified solver.
    #[arg(long, default_value_t = 0.1)]
    pub epsilon: f64,
    /// Paper solver: what a backward action whose successor lies beyond the start
    /// (d > d0) is worth. `clamp` reuses the value at d0 (the paper states only the range of
    /// computation 0 ≤ d ≤ d0; with this reading its iteration converges); `forbid` makes such
    /// actions inadmissible, so nodes near the start that can only rotate grow by T(rotate)
    /// every sweep and the iteration runs to its limit. Ignored by the certified solver.
    #[arg(long, value_enum, default_value_t = BeyondStartArg::Clamp)]
    pub beyond_start: BeyondStartArg,
    /// Also run the exact oracle from the start (exact minimum time over the continuous
    /// state by label-setting; deterministic models, w0 = 0, only) and print its action
    /// sequence.
    #[arg(long)]
    pub exact: bool,
    /// Output directory (created if missing). Written atomically: control_law.csv (columns
    /// heading,p,d,action,value per node), summary.json (bracket or paper value, rollout,
    /// timings), value.{png,svg} and policy.{png,svg} (heatmaps over signed p and d). The
    /// rollout's action sequence is printed run-length encoded (e.g. `fwd15×10`).
    #[arg(long)]
    pub out: PathBuf,
}

/// Loads `paper` or a JSON file.
pub fn load_model(spec: &str) -> Result<Model> {
    Ok(Model::load(std::path::Path::new(spec))?)
}

/// A bar for solves large enough to take a while (shown only on a terminal).
fn progress_bar(total: u64) -> Bar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() || total < 2_000_000 {
        return Bar(indicatif::ProgressBar::hidden());
    }
    Bar(indicatif::ProgressBar::new(total))
}

impl SolveArgs {
    /// The library's settings for these arguments.
    fn settings(&self) -> SolveSettings {
        SolveSettings {
            solver: match self.solver {
                SolverKind::Certified => Solver::Certified,
                SolverKind::Paper => Solver::Paper,
            },
            n_p: self.np,
            n_d: self.nd,
            epsilon: self.epsilon,
            beyond_start: match self.beyond_start {
                BeyondStartArg::Clamp => BeyondStart::Clamp,
                BeyondStartArg::Forbid => BeyondStart::Forbid,
            },
            exact: self.exact,
        }
    }
}

/// When the start cannot reach the destination, adds what each action allows under the model
/// (which one is the obstacle) and what to change.
fn with_reach_hint(e: anyhow::Error, problem: &Problem) -> anyhow::Error {
    let first = match e.downcast_ref::<tomslam::dp::DpError>() {
        Some(tomslam::dp::DpError::UnreachableStart { .. }) => "no law from the start",
        Some(tomslam::dp::DpError::NotCertified { .. }) => {
            "no certified law from the start on this grid (a finer grid, --np and --nd, may \
             certify one if the lower bound is close to a feasible time)"
        }
        Some(
            tomslam::dp::DpError::GridTooSmall { .. }
            | tomslam::dp::DpError::GridTooLarge { .. }
            | tomslam::dp::DpError::TooManyPNodes { .. }
            | tomslam::dp::DpError::PaperTooLarge { .. },
        ) => return anyhow::anyhow!("{e} (--np sets n_p, --nd sets n_d)"),
        _ => return e,
    };
    let reach = tomslam::model::reach::describe_reach(
        problem.model(),
        problem.delta(),
        problem.p0(),
        problem.d0_m(),
    );
    e.context(format!(
        "{first}. Under this model, with the worst-case error w0 on every step:\n  {reach}\n\
         To change that: for a model fitted from SLAM data, look at its fit figure and try a \
         smaller `fit --w0-quantile` (w0 is added to every step) or more collection runs; \
         otherwise a larger δ (`--delta`), slower forward actions, or driving with the \
         covariance planner (`simulate --controller planner`), which plans on the filter \
         itself and needs no model"
    ))
}

/// Runs `tomslam solve`.
pub fn run(args: &SolveArgs) -> Result<()> {
    let settings = args.settings();
    tomslam::request::check_solve(&settings).map_err(crate::common::flag)?;
    let model = load_model(&args.model)?;
    let problem = Problem::from_model(model, args.delta, args.d0, args.p0)?;
    let out = crate::common::out_dir(&args.out, &crate::common::Inputs::new().with([&args.model]))?;
    let n_p = settings.n_p.unwrap_or(DEFAULT_N_P) as u64;
    let bar = match settings.solver {
        Solver::Certified => progress_bar(4 * n_p * 300),
        Solver::Paper => Bar(indicatif::ProgressBar::hidden()),
    };
    let solved = solve_and_summarise(&problem, &args.model, &settings, &bar);
    bar.0.finish_and_clear();
    let (law, summary) = solved
        .map_err(anyhow::Error::from)
        .map_err(|e| with_reach_hint(e, &problem))?;
    tomslam::report::solve::write_solve(&law, &summary, out.path())?;
    out.commit()?;
    print_summary(args, &summary)
}

fn print_summary(args: &SolveArgs, summary: &SolveSummary) -> Result<()> {
    match (summary.v_start_lower_s, summary.v_start_upper_s) {
        (Some(lo), Some(up)) => say!("V(start) ∈ [{lo}, {up}] s (certified bracket)"),
        _ => say!(
            "V(start) ≈ {:.1} s (paper solver, beyond the start: {}; {} iterations, {} — the paper reports {PAPER_ITERATIONS} on its model; no guarantee)",
            summary.v_start_paper_s.unwrap_or(f64::NAN),
            summary.beyond_start.map_or("—", |b| match b {
                BeyondStart::Clamp => "clamp",
                BeyondStart::Forbid => "forbid",
            }),
            summary.iterations.unwrap_or(0),
            summary.termination
        ),
    }
    say!(
        "rollout (worst-case w): {} s, {}, {} violations: {}",
        summary.rollout_time_s,
        summary.rollout_termination,
        summary.rollout_violations,
        summary.rollout_summary
    );
    if let Some(t) = summary.exact_time_s {
        say!(
            "exact optimum: {t} s: {}",
            summary.exact_actions.clone().unwrap_or_default()
        );
    }
    say!(
        "solve time {:.3} s; wrote {}",
        summary.solve_time_s,
        args.out.display()
    );
    Ok(())
}

/// `tomslam bench solve`: certified solve times for the paper preset, on the default grid
/// (2000 p nodes, the exact d spacing: 209 nodes) and at 100×100, 1000×1000 and 4000×1000.
pub fn bench_solve() -> Result<()> {
    let problem = Problem::from_model(Model::preset("paper")?, None, None, None)?;
    let default_n_d = tomslam::dp::certified::resolve_n_d(&problem, None);
    for (n_p, n_d) in [
        (DEFAULT_N_P, default_n_d),
        (100, 100),
        (1000, 1000),
        (4000, 1000),
    ] {
        let opts = SolveOptions {
            n_p,
            n_d: Some(n_d),
        };
        let reps = if n_p * n_d <= 10_000 { 200 } else { 3 };
        let mut best = f64::INFINITY;
        let mut bracket = (0.0, 0.0);
        let mut edges = (0, 0);
        for _ in 0..reps {
            let t = Instant::now();
            let sol = tomslam::dp::solve_certified(&problem, &opts)?;
            best = best.min(t.elapsed().as_secs_f64());
            bracket = sol.bracket(Heading::TowardGoal, 0.0, 26.0);
            edges = (
                sol.upper_report.edges_relaxed,
                sol.lower_report.edges_relaxed,
            );
        }
        if !bracket.1.is_finite() && n_p >= 1000 {
            bail!("no certified law at {n_p}x{n_d}");
        }
        say!(
            "paper preset {n_p:>5} x {n_d:<5}: {:>10.3} ms (best of {reps}; upper+lower passes, residual check), V(start) in [{}, {}], edges relaxed {} + {}",
            best * 1e3,
            bracket.0,
            bracket.1,
            edges.0,
            edges.1
        );
    }
    Ok(())
}
