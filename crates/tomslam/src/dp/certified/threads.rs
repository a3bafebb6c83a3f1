//! Running the two passes: one after the other on small grids, on two threads otherwise.
//!
//! The passes are independent: the lower one runs on a second thread (the machines have two
//! cores) and reports its progress through an atomic, which this thread forwards once the upper
//! pass is done, so `progress` still sees the upper pass, then the lower. The residual checks
//! are split by heading: the second thread checks the lower pass on one heading, this thread
//! the upper pass on one heading, a third thread, started when the upper pass is done, the
//! upper pass on the other heading, and the lower pass's other heading goes to whichever of
//! the first two is free first. Each pass is sequential, so the result does not depend on the
//! thread count.

use super::graph::{
    Combine, Edges, build_edges, lower_from_raw_upper, raw_upper_images, widen_upper,
};
use super::label_setting::{Settled, label_setting, settle, to_public};
use super::residual::bellman_residual;
use crate::dp::SolverReport;
use crate::dp::grid::Grid;
use crate::dp::{DpError, Problem};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Below this many nodes the passes run one after the other: starting a thread costs about as
/// much as solving a grid this small.
const PARALLEL_MIN_NODES: usize = 2000;

/// Both passes' results, in the public layout.
pub(super) struct Passes {
    pub(super) upper_edges: Vec<Edges>,
    pub(super) upper: Vec<f64>,
    pub(super) policy: Vec<u8>,
    pub(super) upper_report: SolverReport,
    pub(super) lower: Vec<f64>,
    pub(super) lower_report: SolverReport,
}

/// Per action, the `[inf, sup]` image of every p cell.
type Images = Vec<Vec<(f64, f64)>>;

/// The cell images of both passes. Lower cell `a`, `[p_a, p_{a+1}]`, is upper cell `a + 1`:
/// the images (the costly part of the setup) are computed once for both.
fn images(problem: &Problem, grid: &Grid) -> (Images, Images) {
    let (mut up, mut lo) = (Vec::new(), Vec::new());
    for am in &problem.model().actions {
        let raw = raw_upper_images(grid, am);
        lo.push(lower_from_raw_upper(grid, am, &raw));
        up.push(widen_upper(grid, am, raw));
    }
    (up, lo)
}

/// Runs the upper and the lower pass.
pub(super) fn run_passes(
    problem: &Problem,
    grid: &Grid,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Passes, DpError> {
    let (n_p, n_d) = (grid.n_p(), grid.n_d());
    let (up_images, lo_images) = images(problem, grid);
    if 2 * n_p * n_d < PARALLEL_MIN_NODES {
        let upper_edges = build_edges(problem, grid, true, &up_images);
        let (upper, policy, upper_report) =
            label_setting(n_p, n_d, &upper_edges, Combine::Max, progress);
        let lo_edges = build_edges(problem, grid, false, &lo_images);
        let (lower, _, lower_report) = label_setting(n_p, n_d, &lo_edges, Combine::Min, progress);
        return Ok(Passes {
            upper_edges,
            upper,
            policy,
            upper_report,
            lower,
            lower_report,
        });
    }
    run_parallel(problem, grid, &up_images, &lo_images, progress)
}

fn run_parallel(
    problem: &Problem,
    grid: &Grid,
    up_images: &[Vec<(f64, f64)>],
    lo_images: &[Vec<(f64, f64)>],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Passes, DpError> {
    let (n_p, n_d) = (grid.n_p(), grid.n_d());
    let lower_settled = AtomicUsize::new(0);
    let lower_pass: OnceLock<(Vec<Edges>, Settled)> = OnceLock::new();
    let upper_pass: OnceLock<(Vec<Edges>, Settled)> = OnceLock::new();
    // The lower residual's second heading goes to whichever thread is free first: the second
    // thread after its first heading, or this one after the upper pass's share.
    let lower_second_half = AtomicBool::new(false);
    let lower_r1: OnceLock<f64> = OnceLock::new();
    let main_thread = std::thread::current();
    let passes = std::thread::scope(|scope| {
        let second = scope.spawn(|| {
            let lo_edges = build_edges(problem, grid, false, lo_images);
            // Waking the main thread costs a system call: it polls instead, and is woken only
            // at the end (an unpark before it parks leaves a token, so none is lost).
            let s = settle(n_p, n_d, &lo_edges, Combine::Min, &mut |k, _| {
                lower_settled.store(k, Ordering::Relaxed);
            });
            let (lo_edges, s) = lower_pass.get_or_init(|| (lo_edges, s));
            main_thread.unpark();
            let r = bellman_residual(n_p, n_d, lo_edges, Combine::Min, &s.value, 0..1);
            if !lower_second_half.swap(true, Ordering::AcqRel) {
                let r1 = bellman_residual(n_p, n_d, lo_edges, Combine::Min, &s.value, 1..2);
                lower_r1.get_or_init(|| r1);
            }
            (r, to_public(&s.value, n_p, n_d))
        });
        let upper_edges = build_edges(problem, grid, true, up_images);
        let up = settle(n_p, n_d, &upper_edges, Combine::Max, progress);
        let (upper_edges, up) = upper_pass.get_or_init(|| (upper_edges, up));
        // The upper residual's second heading and the policy's layout change on a third
        // thread: the two cores share the residual halves and the layout changes, whichever
        // pass finished first.
        let third = scope.spawn(|| {
            let r = bellman_residual(n_p, n_d, upper_edges, Combine::Max, &up.value, 1..2);
            (r, to_public(&up.policy, n_p, n_d))
        });
        let u0 = bellman_residual(n_p, n_d, upper_edges, Combine::Max, &up.value, 0..1);
        let upper = to_public(&up.value, n_p, n_d);
        let n = 2 * n_p * n_d;
        let mut seen = 0;
        let (lo_edges, s) = loop {
            if let Some(done) = lower_pass.get() {
                break done;
            }
            let k = lower_settled.load(Ordering::Relaxed);
            if k != seen {
                seen = k;
                progress(k, n);
            }
            std::thread::park_timeout(std::time::Duration::from_millis(10));
        };
        progress(n, n);
        if !lower_second_half.swap(true, Ordering::AcqRel) {
            let r1 = bellman_residual(n_p, n_d, lo_edges, Combine::Min, &s.value, 1..2);
            lower_r1.get_or_init(|| r1);
        }
        let (r0, lower) = second.join().map_err(|_| DpError::SolverThread)?;
        let (u1, policy) = third.join().map_err(|_| DpError::SolverThread)?;
        // Set by whichever thread took the half; both have finished.
        let r1 = lower_r1.get().copied().ok_or(DpError::SolverThread)?;
        Ok::<_, DpError>((
            upper,
            policy,
            up.report(u0.max(u1)),
            lower,
            s.report(r0.max(r1)),
        ))
    })?;
    let (upper, policy, upper_report, lower, lower_report) = passes;
    let (upper_edges, _) = upper_pass.into_inner().ok_or(DpError::SolverThread)?;
    Ok(Passes {
        upper_edges,
        upper,
        policy,
        upper_report,
        lower,
        lower_report,
    })
}
