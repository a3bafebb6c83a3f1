//! The reference of every scenario field: its unit, its valid range and what it means.
//!
//! [`FIELDS`] is the one source of this reference. Validation ([`super::ScenarioConfig::validate`])
//! takes each numeric field's bounds from it, and [`reference_markdown`] renders it, with each
//! field's default from [`super::ScenarioConfig::default`], as the guide's page
//! `docs/src/scenarios-reference.md`; a test fails when the committed page differs.

mod field;
mod lookup;
mod reference;
mod table;

pub use self::field::{Field, Range};
pub use self::lookup::field_at;
pub(crate) use self::lookup::{check_number, count_bounds};
pub use self::reference::{default_text, range_text, reference_markdown};
pub use self::table::FIELDS;
