//! Tests of single modules (kept here rather than in the library so that `cargo test` builds
//! the library once).

mod action;
mod geometry;
mod metric;
mod model;
mod scenario;
