//! The logged transitions a fit reads, and their CSV reader.

use super::FitError;
use serde::{Deserialize, Serialize};

/// One logged decision step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitRow {
    /// Action name.
    pub action: String,
    /// Error bound before the action.
    pub p_k: f64,
    /// Error bound after the action (CSV column `p_next`, alias `p_k1`).
    #[serde(alias = "p_k1")]
    pub p_next: f64,
}

/// The layout of a transition log, detected from its header by [`read_fit_rows`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LogFormat {
    /// One transition per row: `action, p_k, p_next` (or `p_k1`, as `tomslam collect`
    /// writes; extra columns are ignored).
    Transitions,
    /// One decision step per row, as `tomslam simulate` writes `steps.csv`
    /// (`step, time_s, action, d_m, p, heading, …`): consecutive rows give
    /// `(action_k, p_k, p_{k+1})`; a row with an empty action (the final one) starts no
    /// transition.
    Steps,
}

/// Reads transitions `(action, p_k, p_{k+1})` from CSV, detecting the layout from the header
/// ([`LogFormat`]). Short rows, unparsable or non-finite numbers are errors naming the row.
pub fn read_fit_rows<R: std::io::Read>(r: R) -> Result<(Vec<FitRow>, LogFormat), FitError> {
    let bad = |row: usize, reason: String| FitError::BadCsv { row, reason };
    let mut rd = csv::ReaderBuilder::new().flexible(true).from_reader(r);
    let header = rd.headers().map_err(|e| bad(0, e.to_string()))?.clone();
    let col = |name: &str| header.iter().position(|h| h.trim() == name);
    let (format, cols) = match (col("action"), col("p_k"), col("p_next").or(col("p_k1"))) {
        (Some(a), Some(p), Some(q)) => (LogFormat::Transitions, [a, p, q]),
        _ => match (col("step"), col("action"), col("p")) {
            (Some(s), Some(a), Some(p)) => (LogFormat::Steps, [a, p, s]),
            _ => {
                return Err(bad(
                    0,
                    format!(
                        "expected columns action,p_k,p_next (or p_k1), or a steps.csv with \
                         step,action,p; found {}",
                        header.iter().collect::<Vec<_>>().join(",")
                    ),
                ));
            }
        },
    };
    let width = cols.iter().max().map_or(0, |c| c + 1);
    let mut parsed: Vec<(String, f64, f64)> = Vec::new();
    for (k, rec) in rd.records().enumerate() {
        let row = k + 1;
        let rec = rec.map_err(|e| bad(row, e.to_string()))?;
        if rec.len() < width {
            return Err(bad(
                row,
                format!("{} fields, at least {width} expected", rec.len()),
            ));
        }
        let num = |c: usize| -> Result<f64, FitError> {
            let text = rec[c].trim();
            let v: f64 = text
                .parse()
                .map_err(|_| bad(row, format!("{} = `{text}` is not a number", &header[c])))?;
            if !v.is_finite() {
                return Err(bad(row, format!("{} = {v} is not finite", &header[c])));
            }
            Ok(v)
        };
        let action = rec[cols[0]].trim().to_owned();
        let p = num(cols[1])?;
        let third = num(cols[2])?;
        parsed.push((action, p, third));
    }
    let rows = match format {
        LogFormat::Transitions => parsed
            .into_iter()
            .map(|(action, p_k, p_next)| FitRow {
                action,
                p_k,
                p_next,
            })
            .collect(),
        LogFormat::Steps => parsed
            .windows(2)
            .filter(|w| !w[0].0.is_empty() && w[1].2 == w[0].2 + 1.0)
            .map(|w| FitRow {
                action: w[0].0.clone(),
                p_k: w[0].1,
                p_next: w[1].1,
            })
            .collect(),
    };
    Ok((rows, format))
}
