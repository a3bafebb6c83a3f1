//! Looking a field up in the table, and checking a number or a count against its range.

use super::field::{Field, Range};
use super::table::FIELDS;
use crate::scenario::ScenarioError;

/// The field at `path` (`actions[].speed_m_per_s` for a field of an action), if [`FIELDS`]
/// has it.
pub fn field_at(path: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.path == path)
}

/// The range of the field at `path`, or the error that [`FIELDS`] does not describe it.
fn range_of(path: &str) -> Result<Range, ScenarioError> {
    field_at(path)
        .map(|f| f.range)
        .ok_or_else(|| ScenarioError::FieldTable {
            field: path.to_owned(),
            reason: "has no entry".to_owned(),
        })
}

/// Checks the number `x` of the field `name` (its dotted path, with an index for an action:
/// `actions[2].speed_m_per_s`) against its range in [`FIELDS`].
pub(crate) fn check_number(name: &str, x: f64) -> Result<f64, ScenarioError> {
    let table_path = table_path(name);
    match range_of(&table_path)? {
        Range::Positive { max } => {
            let x = crate::scenario::validate::positive(name, x)?;
            match max {
                Some((max, what)) => crate::scenario::validate::at_most(name, x, max, what),
                None => Ok(x),
            }
        }
        Range::NonNegative { max } => {
            let x = crate::scenario::validate::non_negative(name, x)?;
            match max {
                Some((max, what)) => crate::scenario::validate::at_most(name, x, max, what),
                None => Ok(x),
            }
        }
        other => Err(ScenarioError::FieldTable {
            field: name.to_owned(),
            reason: format!("is not a bounded number but {other:?}"),
        }),
    }
}

/// The bounds of a [`Range::Count`] field.
pub(crate) fn count_bounds(path: &str) -> Result<(usize, usize), ScenarioError> {
    match range_of(path)? {
        Range::Count { min, max } => Ok((min, max)),
        other => Err(ScenarioError::FieldTable {
            field: path.to_owned(),
            reason: format!("is not a count but {other:?}"),
        }),
    }
}

/// `actions[3].name` → `actions[].name`.
fn table_path(name: &str) -> String {
    match (name.find('['), name.find(']')) {
        (Some(a), Some(b)) if a < b => format!("{}[]{}", &name[..a], &name[b + 1..]),
        _ => name.to_owned(),
    }
}
