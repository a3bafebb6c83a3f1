//! The scenario file as parsed: one struct per TOML table, every field with its unit and
//! default (the embedded corridor's value), unknown fields rejected.

mod actions;
mod collect;
mod file;
mod filter;
mod fit;
mod mission;
mod path;
mod robot;
mod serde_helpers;
mod world;

pub use self::actions::{ActionConfig, ActionKind};
pub use self::collect::CollectConfig;
pub use self::file::ScenarioConfig;
pub use self::filter::{Backend, FilterConfig, Jacobians};
pub use self::fit::FitConfig;
pub use self::mission::{DistanceSource, MissionConfig};
pub use self::path::PathConfig;
pub use self::robot::{AssociationConfig, RobotConfig, SensorConfig};
pub use self::world::WorldConfig;
