//! The paper preset (Section IV-B): certified bracket, exact optimum, rollouts, paper baseline.

use tomslam::dp::Termination;
use tomslam::dp::oracle::exact_min_time;
use tomslam::dp::paper::{BeyondStart, PAPER_ITERATIONS, PaperOptions, solve_paper};
use tomslam::dp::rollout::{Noise, rollout};
use tomslam::dp::{Problem, SolveOptions, solve_certified};
use tomslam::model::paper_model;

fn paper() -> Problem {
    Problem::from_model(paper_model(), None, None, None).unwrap()
}

#[test]
fn certified_default_grid_within_two_percent_of_exact() {
    let pb = paper();
    let exact = exact_min_time(&pb, pb.start(), 50_000_000)
        .unwrap()
        .unwrap();
    let sol = solve_certified(&pb, &SolveOptions::default()).unwrap();
    let (lo, up) = sol.bracket(pb.start().heading, pb.p0(), pb.d0_m());
    let law = sol.control_law(&pb);
    let r = rollout(&pb, &law, pb.start(), Noise::Zero, 100_000);
    let names = pb.model().action_names();
    eprintln!(
        "exact seq {}",
        tomslam::dp::rollout::summarize(&names, &exact.actions)
    );
    eprintln!(
        "rollout seq {}",
        tomslam::dp::rollout::summarize(&names, &r.actions)
    );
    eprintln!(
        "exact {} lo {lo} up {up} rollout {} labels {}",
        exact.time_s, r.time_s, exact.labels_settled
    );
    assert!(r.succeeded());
    assert!(lo <= exact.time_s + 1e-9 && exact.time_s <= up + 1e-9);
    assert!(r.time_s <= up + 1e-9 && r.time_s >= exact.time_s - 1e-9);
    assert!(
        r.time_s <= 1.02 * exact.time_s,
        "rollout {} vs exact {}",
        r.time_s,
        exact.time_s
    );
}

#[test]
fn bracket_narrows_with_refinement() {
    let pb = paper();
    let mut last = f64::INFINITY;
    for n_p in [100, 400, 1600] {
        let sol = solve_certified(&pb, &SolveOptions { n_p, n_d: None }).unwrap();
        let (lo, up) = sol.bracket(pb.start().heading, pb.p0(), pb.d0_m());
        let law = sol.control_law(&pb);
        let r = rollout(&pb, &law, pb.start(), Noise::Zero, 100_000);
        eprintln!(
            "n_p {n_p}: [{lo}, {up}] rollout {} ok {}",
            r.time_s,
            r.succeeded()
        );
        assert!(up - lo <= last + 1e-9);
        last = up - lo;
    }
}

/// The paper solver on its own model, as measured: its iterations, `V(start)` and the rollout
/// of its law on the model (deterministic; a change to the solver shows up here).
#[test]
fn paper_solver_baseline() {
    let pb = paper();
    let sol = solve_paper(&pb, &PaperOptions::default()).unwrap();
    let law = sol.control_law(&pb);
    let r = rollout(&pb, &law, pb.start(), Noise::Zero, 10_000);
    assert_eq!(sol.report.iterations, 46);
    let v = sol.value_at(0.0, 26.0);
    assert!((v - 236.12332189843093).abs() <= 1e-9 * v, "V(start) = {v}");
    assert_eq!(format!("{:?}", r.termination), "Reached");
    assert_eq!(r.time_s, 9219.0);
    assert_eq!(r.actions.len(), 371);
}

/// With successors beyond the start clamped to the value at d0 (the default), the paper's
/// iteration on its own model converges, in more sweeps than the paper's 14 but not many.
#[test]
fn paper_solver_converges_with_clamped_start() {
    let pb = paper();
    let sol = solve_paper(&pb, &PaperOptions::default()).unwrap();
    eprintln!(
        "clamp: {} iterations (paper {PAPER_ITERATIONS})",
        sol.report.iterations
    );
    assert_eq!(sol.report.termination, Termination::Converged);
    assert!(sol.report.residual <= 0.1);
    assert!(sol.report.iterations >= PAPER_ITERATIONS && sol.report.iterations <= 100);
}

/// Forbidding actions beyond the start leaves nodes near the start with a high p only the
/// rotation: their value grows by T(rotate) = 36 s per sweep and the iteration never stops.
#[test]
fn paper_solver_forbidding_the_start_side_runs_to_its_limit() {
    let pb = paper();
    let opts = PaperOptions {
        max_iterations: 300,
        beyond_start: BeyondStart::Forbid,
        ..PaperOptions::default()
    };
    let sol = solve_paper(&pb, &opts).unwrap();
    assert_eq!(sol.report.termination, Termination::MaxIterations);
    assert_eq!(sol.report.iterations, 300);
    assert!(
        (sol.report.residual - 36.0).abs() < 1e-6,
        "{}",
        sol.report.residual
    );
}
