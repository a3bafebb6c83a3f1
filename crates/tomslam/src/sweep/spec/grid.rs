//! Grid axes: the dotted scenario fields a sweep varies and their values.

use super::checks::{first_duplicate, invalid};
use crate::sweep::SweepError;
use serde::{Deserialize, Serialize};

/// One grid axis: a dotted scenario field and the values it takes, as TOML literals.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridAxis {
    /// Dotted scenario field, e.g. `robot.sigma_v_per_speed`.
    pub field: String,
    /// The values in the spec's order, each as a TOML literal (`0.1`, `170`, `"nearest_neighbour"`).
    pub values: Vec<String>,
}

/// The grid table flattened to dotted fields: `"robot.sigma_v_per_speed" = [...]`,
/// `robot.sigma_v_per_speed = [...]` and `[grid.robot]` tables all name the same axis.
pub(super) fn grid_axes(grid: &toml::Table) -> Result<Vec<GridAxis>, SweepError> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
        for (k, v) in t {
            let field = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(sub) => walk(&field, sub, out),
                _ => out.push((field, v.clone())),
            }
        }
    }
    let mut flat = Vec::new();
    walk("", grid, &mut flat);
    flat.sort_by(|a, b| a.0.cmp(&b.0));
    if let Some(w) = flat.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(invalid(
            format!("grid.\"{}\"", w[0].0),
            "the field is given twice (as a quoted dotted key and as a table or dotted key); give each field once",
        ));
    }
    let mut axes = Vec::new();
    for (field, v) in flat {
        let shown = format!("grid.\"{field}\"");
        if field == "name" {
            return Err(invalid(
                shown,
                "the scenario name identifies runs and cannot be varied",
            ));
        }
        let toml::Value::Array(items) = v else {
            return Err(invalid(
                shown,
                format!("{v}: give a list of values, e.g. [0.10, 0.13]"),
            ));
        };
        if items.is_empty() {
            return Err(invalid(shown, "give at least one value"));
        }
        let values: Vec<String> = items.iter().map(|x| x.to_string()).collect();
        if let Some(d) = first_duplicate(&values) {
            return Err(invalid(shown, format!("the value {d} is given twice")));
        }
        axes.push(GridAxis { field, values });
    }
    Ok(axes)
}
