//! The relinearisation settings of a smoother and the counters of its work.

/// How the smoother relinearises (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmootherConfig {
    /// Keyframes between two relinearisation checks. Default 10.
    pub relinearise_every: usize,
    /// A variable whose position step exceeds this (m) is relinearised. Default 0.005.
    pub position_threshold_m: f64,
    /// A pose whose heading step exceeds this (rad) is relinearised. Default 0.25°.
    pub heading_threshold_rad: f64,
    /// Gauss–Newton iterations per check at most. Default 2.
    pub max_iterations: usize,
    /// Keyframes between two stored copies of the dense block. Default 25.
    pub checkpoint_every: usize,
}

impl Default for SmootherConfig {
    fn default() -> Self {
        Self {
            relinearise_every: 10,
            position_threshold_m: 0.005,
            heading_threshold_rad: 0.25_f64.to_radians(),
            max_iterations: 2,
            checkpoint_every: 25,
        }
    }
}

/// Counters of the work a smoother has done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SmootherStats {
    /// Keyframes in the graph.
    pub keyframes: usize,
    /// Gauss–Newton iterations over the past (relinearisations).
    pub relinearisations: usize,
    /// Keyframes eliminated again by those iterations, in total.
    pub reeliminated: usize,
}
