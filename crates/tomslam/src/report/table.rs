//! Results as tables: named columns of equal length, with the names and in the order of the
//! CSV files the command line writes (`steps.csv`, `scans.csv`, the collected transitions,
//! `control_law.csv`, `plan.csv`), for a front end that hands results over as columns (the
//! Python package's dicts of NumPy arrays, which `pandas.DataFrame` reads as the CSV file).
//! An empty CSV cell is NaN in a number column.

use crate::collect::Transition;
use crate::dp::ControlLaw;
use crate::dp::law::{LAW_COLUMNS, heading_str};
use crate::mission::{ScanRecord, StepRecord};
use crate::report::mission::{SCANS_HEADER, STEPS_HEADER};
use crate::study::plan::{CSV_COLUMNS as PLAN_COLUMNS, PlanStudy};

/// One column of a table.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// Floating point numbers; an empty CSV cell is NaN.
    F64(Vec<f64>),
    /// Integers (counts and indices, far below 2^63).
    I64(Vec<i64>),
    /// Text.
    Str(Vec<String>),
}

/// A table: named columns of equal length, in CSV order.
pub type Table = Vec<(&'static str, Column)>;

/// A count or index as `i64` (they are far below 2^63).
pub fn int(x: usize) -> i64 {
    i64::try_from(x).unwrap_or(i64::MAX)
}

fn f64s<T>(rows: &[T], get: impl Fn(&T) -> f64) -> Column {
    Column::F64(rows.iter().map(get).collect())
}

fn ints<T>(rows: &[T], get: impl Fn(&T) -> i64) -> Column {
    Column::I64(rows.iter().map(get).collect())
}

fn strs<T>(rows: &[T], get: impl Fn(&T) -> String) -> Column {
    Column::Str(rows.iter().map(get).collect())
}

/// The six `P_rr` columns, in CSV order.
fn covariance(table: &mut Table, names: &[&'static str], covs: &[[f64; 6]]) {
    for (k, name) in names.iter().enumerate() {
        table.push((name, Column::F64(covs.iter().map(|c| c[k]).collect())));
    }
}

/// `steps.csv` of a mission.
pub fn steps(steps: &[StepRecord]) -> Table {
    let h = &STEPS_HEADER;
    let mut t: Table = vec![
        (h[0], ints(steps, |s| int(s.step))),
        (h[1], f64s(steps, |s| s.time_s)),
        (h[2], strs(steps, |s| s.action.clone())),
        (h[3], f64s(steps, |s| s.d_m)),
        (h[4], f64s(steps, |s| s.p)),
        (h[5], strs(steps, |s| heading_str(s.heading).to_owned())),
        (h[6], f64s(steps, |s| s.truth.x_m)),
        (h[7], f64s(steps, |s| s.truth.y_m)),
        (h[8], f64s(steps, |s| s.truth.heading_rad)),
        (h[9], f64s(steps, |s| s.estimate.x_m)),
        (h[10], f64s(steps, |s| s.estimate.y_m)),
        (h[11], f64s(steps, |s| s.estimate.heading_rad)),
    ];
    let covs: Vec<[f64; 6]> = steps.iter().map(|s| s.pose_cov).collect();
    covariance(&mut t, &h[12..], &covs);
    if steps.iter().any(|s| s.leg.is_some()) {
        t.push((
            crate::report::mission::LEG_COLUMN,
            ints(steps, |s| s.leg.map_or(-1, int)),
        ));
    }
    if steps.iter().any(|s| s.decided_by.is_some()) {
        t.push((
            crate::report::mission::DECIDED_BY_COLUMN,
            strs(steps, |s| s.decided_by.clone().unwrap_or_default()),
        ));
    }
    t
}

/// `scans.csv` of a mission (`mean_nis` is NaN where the CSV cell is empty).
pub fn scans(scans: &[ScanRecord]) -> Table {
    let h = &SCANS_HEADER;
    let mut t: Table = vec![
        (h[0], f64s(scans, |s| s.time_s)),
        (h[1], f64s(scans, |s| s.truth.x_m)),
        (h[2], f64s(scans, |s| s.truth.y_m)),
        (h[3], f64s(scans, |s| s.truth.heading_rad)),
        (h[4], f64s(scans, |s| s.estimate.x_m)),
        (h[5], f64s(scans, |s| s.estimate.y_m)),
        (h[6], f64s(scans, |s| s.estimate.heading_rad)),
    ];
    let covs: Vec<[f64; 6]> = scans.iter().map(|s| s.pose_cov).collect();
    covariance(&mut t, &h[7..13], &covs);
    t.push((h[13], ints(scans, |s| int(s.observed))));
    t.push((h[14], f64s(scans, |s| s.mean_nis.unwrap_or(f64::NAN))));
    t
}

/// The columns of collected transitions ([`crate::collect::transitions_csv`]).
pub const TRANSITION_COLUMNS: [&str; 9] = [
    "action", "p_k", "p_k1", "d_k", "heading", "run", "seed", "step", "d_min_m",
];

/// Collected transitions ([`crate::collect::transitions_csv`]; a seed beyond `i64` is -1).
pub fn transitions(rows: &[Transition]) -> Table {
    let h = &TRANSITION_COLUMNS;
    vec![
        (h[0], strs(rows, |r| r.action.clone())),
        (h[1], f64s(rows, |r| r.p_k)),
        (h[2], f64s(rows, |r| r.p_k1)),
        (h[3], f64s(rows, |r| r.d_k)),
        (h[4], strs(rows, |r| heading_str(r.heading).to_owned())),
        (h[5], ints(rows, |r| int(r.run))),
        (h[6], ints(rows, |r| i64::try_from(r.seed).unwrap_or(-1))),
        (h[7], ints(rows, |r| int(r.step))),
        (h[8], f64s(rows, |r| r.d_min_m.unwrap_or(f64::NAN))),
    ]
}

/// `control_law.csv` ([`ControlLaw::write_csv`]): one row per node, headings in order; the
/// action's name, empty where the law has none.
pub fn control_law(law: &ControlLaw) -> Table {
    use crate::action::Heading;
    let names = law.action_names();
    let (mut hs, mut ps, mut ds, mut acts, mut vals) = (vec![], vec![], vec![], vec![], vec![]);
    for h in Heading::ALL {
        for (i, p) in law.p_nodes(h).iter().enumerate() {
            for (j, d) in law.d_nodes().iter().enumerate() {
                hs.push(heading_str(h).to_owned());
                ps.push(*p);
                ds.push(*d);
                acts.push(
                    law.node_action(h, i, j)
                        .map_or_else(String::new, |a| names[a].clone()),
                );
                vals.push(law.node_value(h, i, j));
            }
        }
    }
    let h = &LAW_COLUMNS;
    vec![
        (h[0], Column::Str(hs)),
        (h[1], Column::F64(ps)),
        (h[2], Column::F64(ds)),
        (h[3], Column::Str(acts)),
        (h[4], Column::F64(vals)),
    ]
}

/// `plan.csv` ([`PlanStudy::csv`]): one row per planned decision step with the realised p.
pub fn plan(study: &PlanStudy) -> Table {
    let (found, stats) = (&study.found, &study.stats);
    let steps = found.as_ref().map_or(&[][..], |p| p.steps.as_slice());
    let steps = &steps[..steps.len().min(stats.len())];
    let st = |k: usize| Column::F64(stats[..steps.len()].iter().map(|s| s[k]).collect());
    let h = &PLAN_COLUMNS;
    vec![
        (h[0], ints(steps, |s| int(s.step))),
        (h[1], strs(steps, |s| s.action.clone())),
        (h[2], f64s(steps, |s| s.time_s)),
        (h[3], f64s(steps, |s| s.d_m)),
        (h[4], strs(steps, |s| heading_str(s.heading).to_owned())),
        (h[5], f64s(steps, |s| s.p)),
        (h[6], st(0)),
        (h[7], st(1)),
        (h[8], st(2)),
    ]
}
