//! Scenario variants: a scenario with a grid assignment applied, validated, and every
//! controller spec parsed against it.

use super::checks::invalid;
use super::entries::{ControllerEntry, ScenarioBase};
use super::key::{Param, variant_label};
use crate::controllers::ControllerSpec;
use crate::scenario::{Scenario, ScenarioError};
use crate::sweep::SweepError;

/// One scenario variant, checked, with its controllers parsed.
pub(crate) struct Variant {
    pub(crate) scenario: Scenario,
    pub(crate) controllers: Vec<ControllerSpec>,
}

/// Sets the dotted `field` of `table` to `value`, creating tables on the way.
fn set_dotted(table: &mut toml::Table, field: &str, value: toml::Value) -> Result<(), String> {
    let mut parts: Vec<&str> = field.split('.').collect();
    let last = parts.pop().unwrap_or_default();
    let mut t = table;
    let mut path = String::new();
    for part in parts {
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(part);
        let entry = t
            .entry(part.to_owned())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{path}` is not a table of the scenario"))?;
    }
    t.insert(last.to_owned(), value);
    Ok(())
}

/// The text of an assignment for messages: ` with a = 1, b = 2` (empty without a grid).
fn assignment_text(params: &[Param]) -> String {
    if params.is_empty() {
        String::new()
    } else {
        let parts: Vec<String> = params
            .iter()
            .map(|p| format!("{} = {}", p.field, p.value))
            .collect();
        format!(" with {}", parts.join(", "))
    }
}

/// The scenario of `base` with the grid assignment `params` applied, validated.
pub(super) fn variant_scenario(
    base: &ScenarioBase,
    params: &[Param],
) -> Result<Scenario, SweepError> {
    let wrap = |source| SweepError::Scenario {
        scenario: base.entry.clone(),
        assignment: assignment_text(params),
        source,
    };
    let mut table = base.table.clone();
    for p in params {
        // The value text came from a TOML value; parsing it back as `v = TEXT` gives the value.
        let value = format!("v = {}", p.value)
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("v"))
            .ok_or_else(|| invalid(format!("grid.\"{}\"", p.field), "unreadable value"))?;
        set_dotted(&mut table, &p.field, value)
            .map_err(|reason| invalid(format!("grid.\"{}\"", p.field), reason))?;
    }
    let text = toml::to_string(&table).map_err(|e| wrap(ScenarioError::Parse(e.to_string())))?;
    Scenario::from_toml_str(&text).map_err(wrap)
}

/// The variant of `base` with the grid assignment `params`: its scenario, and every
/// controller spec parsed against it.
pub(super) fn make_variant(
    base: &ScenarioBase,
    params: &[Param],
    controllers: &[ControllerEntry],
) -> Result<Variant, SweepError> {
    let scenario = variant_scenario(base, params)?;
    let variant = variant_label(&base.name, params);
    let controllers = controllers
        .iter()
        .map(|c| {
            ControllerSpec::parse(&c.resolved, &scenario, false).map_err(|source| {
                SweepError::Controller {
                    variant: variant.clone(),
                    source: Box::new(source),
                }
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Variant {
        scenario,
        controllers,
    })
}
