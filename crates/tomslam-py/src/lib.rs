//! `tomslam._native`: the Rust extension module of the `tomslam` Python package.
//!
//! Every function here is a thin binding over the `tomslam` library, doing what the command
//! line does for the same subcommand (`crates/tomslam-cli/src`): the same library calls, the
//! same defaults, the same columns. Long computations run with the interpreter released
//! (`detached`), and every failure — including a panic, which would be a bug — becomes a
//! `tomslam.TomslamError` (or a subclass) carrying the library's message.
//!
//! The Python package (`python/tomslam`) re-exports these names; its type stubs
//! (`_native.pyi`) describe them for editors.

#![warn(clippy::expect_used, clippy::too_many_lines)]

mod columns;
mod data;
mod errors;
mod law;
mod mission;
mod outdir;
mod plan;
mod reproduce;
mod robustness;
mod scenario;
mod sweep;

use pyo3::prelude::*;

/// Runs `f` with the interpreter released, turning a panic (a bug in tomslam) into an error
/// rather than a `PanicException`.
pub(crate) fn detached<T, F>(py: Python<'_>, f: F) -> Result<T, errors::Failure>
where
    F: FnOnce() -> Result<T, errors::Failure> + Send,
    T: Send,
{
    py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_owned());
            Err(errors::Failure::other(format!(
                "internal error (a bug in tomslam; please report it): {what}"
            )))
        })
    })
}

/// The Rust extension of the `tomslam` package: scenarios, closed-loop simulation, data
/// collection, model fitting, the DP solvers, the covariance planner, the reproduction and
/// the robustness sweep,
/// bound from the tomslam library. Import `tomslam`, which re-exports everything here.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    scenario::register(m)?;
    mission::register(m)?;
    data::register(m)?;
    law::register(m)?;
    plan::register(m)?;
    reproduce::register(m)?;
    robustness::register(m)?;
    sweep::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
