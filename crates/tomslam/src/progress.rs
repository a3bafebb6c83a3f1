//! Progress reporting for long computations (data collection, DP solves, Monte Carlo runs).
//!
//! The library never prints: a long computation takes a `&dyn Progress` and reports stages and
//! units of work done; the command-line tool draws a progress bar from it, tests pass
//! [`Silent`]. Calls may come from several threads at once (the trait is `Sync`), and never
//! change what is computed.

/// A sink for progress reports.
pub trait Progress: Sync {
    /// A stage with `total` units of work starts (`name` is shown to the user).
    fn stage(&self, name: &str, total: u64);
    /// `units` more units of the current stage are done.
    fn advance(&self, units: u64);
    /// One more unit of the current stage is done.
    fn tick(&self) {
        self.advance(1);
    }
}

/// A [`Progress`] that reports nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn stage(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
}
