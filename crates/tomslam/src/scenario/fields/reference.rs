//! The guide's reference page: each field's range and default as text, and the page.

use super::field::{Field, Range};
use super::table::FIELDS;
use crate::scenario::config::ScenarioConfig;

/// The text of a range, as the reference page shows it.
pub fn range_text(f: &Field) -> String {
    let number = |x: f64| {
        if x >= 1.0e5 && x == x.trunc() {
            format!("{x:e}")
        } else {
            x.to_string()
        }
    };
    let range = match f.range {
        Range::Positive { max: Some((m, _)) } => format!("(0, {}]", number(m)),
        Range::Positive { max: None } => "> 0".to_owned(),
        Range::NonNegative { max: Some((m, _)) } => format!("[0, {}]", number(m)),
        Range::NonNegative { max: None } => "≥ 0".to_owned(),
        Range::Count { min, max } => format!("{min} to {max}"),
        Range::Fraction { closed: true } => "[0, 1]".to_owned(),
        Range::Fraction { closed: false } => "[0, 1)".to_owned(),
        Range::Choice(c) => c
            .iter()
            .map(|c| format!("`\"{c}\"`"))
            .collect::<Vec<_>>()
            .join(", "),
        Range::Free => String::new(),
    };
    match (range.is_empty(), f.rule.is_empty()) {
        (false, false) => format!("{range}; {}", f.rule),
        (true, _) => f.rule.to_owned(),
        (false, true) => range,
    }
}

/// The default of the field at `path`: its value in [`ScenarioConfig::default`] (the embedded
/// corridor's), shortened for lists.
pub fn default_text(path: &str) -> String {
    let Ok(value) = toml::Value::try_from(ScenarioConfig::default()) else {
        return String::new();
    };
    let lookup = |v: &toml::Value, key: &str| v.get(key).cloned();
    let (table, key) = path.split_once('.').unwrap_or(("", path));
    let found = if let Some(table) = table.strip_suffix("[]") {
        let n = value
            .get(table)
            .and_then(|a| a.as_array())
            .map_or(0, Vec::len);
        return format!("per action; the default set is the paper's {n} actions");
    } else if table.is_empty() {
        lookup(&value, key)
    } else {
        value.get(table).and_then(|t| lookup(t, key))
    };
    match found {
        // The back end is omitted from the file when it is the EKF.
        None if path == "filter.backend" => "`\"ekf\"`".to_owned(),
        // Fields absent from the default scenario.
        None if matches!(
            path,
            "world.map" | "path.start" | "path.goal" | "path.robot_radius_m" | "mission.waypoints"
        ) =>
        {
            "none".to_owned()
        }
        // Fields that are omitted from the file when 0.
        None => "0".to_owned(),
        Some(toml::Value::Array(a)) if a.iter().any(|v| v.is_array()) => {
            format!("{} entries (`tomslam scenario show`)", a.len())
        }
        Some(toml::Value::String(s)) => format!("`\"{s}\"`"),
        Some(v) => format!("`{v}`"),
    }
}

/// The guide's reference page of every scenario field, `docs/src/scenarios-reference.md`.
pub fn reference_markdown() -> String {
    let mut s = String::from(
        "# Scenario fields\n\n\
         <!-- Generated from tomslam::scenario::fields::FIELDS by the test \
         `scenario_reference_page_is_current`; do not edit. Regenerate with \
         `TOMSLAM_WRITE_DOCS=1 cargo test -p tomslam --test it scenario_reference`. -->\n\n\
         Every field of a scenario file, with its unit, its default (the embedded `corridor`'s \
         value, taken by an omitted field) and the values validation accepts. A value outside \
         them is rejected with a message naming the field. `actions[].x` is the field `x` of \
         every `[[actions]]` entry. The same table drives validation, so this page and the \
         checks cannot disagree.\n",
    );
    let mut table = None;
    for f in FIELDS {
        let t = f.path.split_once('.').map_or("", |(t, _)| t);
        if table != Some(t) {
            table = Some(t);
            let title = match t {
                "" => "Top level".to_owned(),
                "actions[]" => "`[[actions]]`".to_owned(),
                t => format!("`[{t}]`"),
            };
            s.push_str(&format!(
                "\n## {title}\n\n| field | unit | default | valid values | meaning |\n|---|---|---|---|---|\n"
            ));
        }
        let key = f.path.split_once('.').map_or(f.path, |(_, k)| k);
        // A `|` inside a cell, even in code, would end it.
        let cell = |t: &str| t.replace('|', "\\|");
        s.push_str(&format!(
            "| `{key}` | {} | {} | {} | {} |\n",
            cell(f.unit),
            cell(&default_text(f.path)),
            cell(&range_text(f)),
            cell(f.meaning)
        ));
    }
    s
}
