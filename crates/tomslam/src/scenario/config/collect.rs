//! `[collect]`: the settings of the data-collection protocol.

use serde::{Deserialize, Serialize};

/// Settings of the collection protocol (scenario table `[collect]`; the protocol is described in [`crate::collect`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollectConfig {
    /// Noise seeds per (forward, backward) action pair. Default 3.
    pub seeds_per_pair: usize,
    /// Decision steps per run. Default 150.
    pub steps_per_run: usize,
    /// Rotate back once `p > upper_factor·δ`. Default 1.3.
    pub upper_factor: f64,
    /// Rotate forward again once `p < lower_factor·δ`. Default 0.15.
    pub lower_factor: f64,
    /// Boost levels, as fractions of `δ`, one per seed of a pair (cycled): forward legs drive
    /// the fastest forward action until `p` reaches the level. Default `[0.0, 0.4, 0.7]`.
    pub boost_fractions: Vec<f64>,
}

impl Default for CollectConfig {
    fn default() -> Self {
        Self {
            seeds_per_pair: 3,
            steps_per_run: 150,
            upper_factor: 1.3,
            lower_factor: 0.15,
            boost_fractions: vec![0.0, 0.4, 0.7],
        }
    }
}
