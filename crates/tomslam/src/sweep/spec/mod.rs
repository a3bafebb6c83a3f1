//! The sweep spec: parsed, every variant validated and every controller spec checked once;
//! its manifest, which lists the runs and identifies the spec; run keys, run ids and shards.
//!
//! * `key`: [`RunKey`], [`Param`] and [`Shard`]; `manifest`: [`SweepManifest`];
//! * `sweep_spec`: [`SweepSpec`]; `parse`: the spec file and its parsing;
//! * `grid`: [`GridAxis`]; `entries`: the controller and scenario entries;
//! * `variant`: the scenario variants; `fingerprint`: the sweep's fingerprint;
//! * `checks`: the invalid-field error and the duplicate check the parsers share.

mod checks;
mod entries;
mod fingerprint;
mod grid;
mod key;
mod manifest;
mod parse;
mod sweep_spec;
mod variant;

pub use grid::GridAxis;
pub use key::{Param, RunKey, Shard};
pub use manifest::SweepManifest;
pub use sweep_spec::SweepSpec;
pub(crate) use variant::Variant;
