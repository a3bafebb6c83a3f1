//! Running the two passes: one after the other on small grids, on two threads otherwise.
//!
//! The passes are independent: the lower one runs on a second thread (the machines have two
//! cores) and reports its progress through an atomic, which this thread forwards once the upper
//! pass is done, so `progress` still sees the upper pass, then the lower. The upper pass is the
//! lighter one, so this thread then checks the lower residual on one heading while the second
//! thread checks the other. Each pass is sequential, so the result does not depend on the
//! thread count.

use super::graph::{Edges, build_edges, lower_from_raw_upper, raw_upper_images, widen_upper};
use super::label_setting::{Combine, Settled, label_setting, settle, to_public};
use super::residual::bellman_residual;
use crate::dp::SolverReport;
use crate::dp::grid::Grid;
use crate::dp::{DpError, Problem};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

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
    let main_thread = std::thread::current();
    std::thread::scope(|scope| {
        let second = scope.spawn(|| {
            let lo_edges = build_edges(problem, grid, false, lo_images);
            // Waking the main thread costs a system call: it polls instead, and is woken only
            // at the end (an unpark before it parks leaves a token, so none is lost).
            let s = settle(n_p, n_d, &lo_edges, Combine::Min, &mut |k, _| {
                lower_settled.store(k, Ordering::Relaxed);
            });
            let (lo_edges, s) = lower_pass.get_or_init(|| (lo_edges, s));
            main_thread.unpark();
            bellman_residual(n_p, n_d, lo_edges, Combine::Min, &s.value, 0..1)
        });
        let upper_edges = build_edges(problem, grid, true, up_images);
        let (upper, policy, upper_report) =
            label_setting(n_p, n_d, &upper_edges, Combine::Max, progress);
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
        let r1 = bellman_residual(n_p, n_d, lo_edges, Combine::Min, &s.value, 1..2);
        let lower = to_public(&s.value, n_p, n_d);
        let r0 = second.join().map_err(|_| DpError::SolverThread)?;
        Ok(Passes {
            upper_edges,
            upper,
            policy,
            upper_report,
            lower,
            lower_report: s.report(r0.max(r1)),
        })
    })
}
