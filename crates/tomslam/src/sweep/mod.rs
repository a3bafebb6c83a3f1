//! Parameter sweeps: controllers × scenario variants × noise seeds, run anywhere one run at a
//! time, merged into one result whose bytes do not depend on how the runs were spread out.
//!
//! A sweep is written in TOML (see `crates/tomslam/sweeps/example.toml`):
//!
//! ```toml
//! name = "example"
//! scenarios = ["corridor"]                  # embedded names, or files relative to the spec
//! controllers = ["hysteresis", "script:fwd15*4"]
//! seeds = { count = 2, first = 1 }          # or a list: seeds = [1, 2]
//! [grid]                                    # optional; full cartesian product
//! "robot.sigma_v_per_speed" = [0.10, 0.13]
//! ```
//!
//! [`SweepSpec::from_file`] parses it, applies every grid assignment to every scenario's TOML
//! table and validates the result (so an error names the grid field, the value and the scenario
//! field that rejects it), and parses every controller spec against every variant: a spec that
//! loads runs. [`SweepSpec::runs`] lists the runs in a fixed order — scenario, grid assignment
//! (the first axis varying slowest), controller, seed — each identified by its [`RunKey`]: its
//! inputs, nothing else. A run's noise seed is the key's seed, so every controller meets the
//! same noise in the same variant, and [`run_one`] gives the same [`RunRecord`] for a key on
//! any machine, thread or shard. [`merge`] puts records back in the spec's order, checking that
//! every run is there exactly once and that all records carry the spec's
//! [`SweepManifest::fingerprint`]; [`Merged::write`] writes the tables and the figure.
//!
//! The library runs nothing in the background and knows no scheduler: an engine (a Slurm job
//! array, a Kubernetes indexed job, Dask) runs [`run_one`] on keys — or the CLI's
//! `tomslam sweep SPEC --shard I/N` on the shard [`SweepManifest::shard`] picks — and the
//! records are merged at the end.
//!
//! Run ids ([`RunKey::run_id`]) and fingerprints are SHA-256 digests, the same on every
//! platform and version of Rust.

mod merge;
mod run;
mod spec;

pub use merge::{MERGED_FILES, Merged, SummaryRow, merge};
pub use run::{RunRecord, run_many, run_one};
pub use spec::{GridAxis, Param, RunKey, Shard, SweepManifest, SweepSpec};

use crate::controllers::SpecError;
use crate::mission::MissionError;
use crate::report::ReportError;
use crate::scenario::ScenarioError;

/// Largest number of runs a sweep may have (10⁵: at about a second per mission, a day on
/// four cores; shard a larger study into several sweeps).
pub const MAX_RUNS: usize = 100_000;

/// Largest number of scenario variants (scenarios × grid assignments) a sweep may have: each
/// is validated, and kept, when the spec is read.
pub const MAX_VARIANTS: usize = 1_000;

/// Why a sweep cannot be read, run or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The spec file (or a file it names) could not be read.
    #[error("cannot read sweep spec {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The spec is not valid TOML or has a wrong type or an unknown field.
    #[error("invalid sweep spec: {0}")]
    Parse(String),
    /// A field of the spec has a value that cannot be used.
    #[error("sweep spec field `{field}`: {reason}")]
    Invalid {
        /// The field, e.g. `seeds.count` or `grid."robot.sigma_v_per_speed"`.
        field: String,
        /// What is wrong and what would be valid.
        reason: String,
    },
    /// A scenario, or a grid assignment applied to it, is not a valid scenario.
    #[error("sweep scenario `{scenario}`{assignment}: {source}")]
    Scenario {
        /// The scenario entry as written in the spec.
        scenario: String,
        /// The grid assignment, e.g. ` with robot.sigma_v_per_speed = 0.1` (empty if none).
        assignment: String,
        /// The scenario's own error, naming the field.
        source: ScenarioError,
    },
    /// A controller spec does not fit a scenario variant.
    #[error("sweep controller in variant `{variant}`: {source}")]
    Controller {
        /// The variant.
        variant: String,
        /// The controller spec's error (boxed: it is large).
        source: Box<SpecError>,
    },
    /// A shard is not of the form `I/N` with `0 ≤ I < N`.
    #[error(
        "`{text}` is not a shard: expected I/N, two whole numbers with 0 ≤ I < N, e.g. 0/4 … 3/4"
    )]
    BadShard {
        /// The text given.
        text: String,
    },
    /// A key is not one of the spec's runs.
    #[error("run {key} is not a run of this sweep")]
    UnknownKey {
        /// The key, as text.
        key: String,
    },
    /// A run failed.
    #[error("run {key}: {source}")]
    Run {
        /// The key, as text.
        key: String,
        /// The mission's error.
        source: MissionError,
    },
    /// A record was made for another sweep spec.
    #[error(
        "record of run {key} belongs to another sweep (fingerprint {found}, this sweep's is {expected}): shards of different specs cannot be merged"
    )]
    ForeignRecord {
        /// The key, as text.
        key: String,
        /// The record's fingerprint.
        found: String,
        /// The spec's fingerprint.
        expected: String,
    },
    /// A run appears twice among the records.
    #[error("run {key} appears more than once among the records (a shard given twice?)")]
    Duplicate {
        /// The key, as text.
        key: String,
    },
    /// Runs are missing from the records.
    #[error("{count} of {total} runs are missing, for example: {examples}")]
    Incomplete {
        /// How many are missing.
        count: usize,
        /// Runs in the sweep.
        total: usize,
        /// The first missing keys, as text.
        examples: String,
    },
    /// A manifest (from a shard file) describes no sweep this version could have made.
    #[error("sweep manifest: {0}")]
    BadManifest(String),
    /// An output could not be written.
    #[error(transparent)]
    Report(#[from] ReportError),
}
