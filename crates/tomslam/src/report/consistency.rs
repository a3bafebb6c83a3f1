//! Exporters for a filter-consistency experiment ([`crate::study::consistency`]): the
//! per-epoch NEES table `nees.csv`, the summary `nees.json` and the figure `nees.{png,svg}`.

use super::plot::nees::{NeesCurve, NeesFigure, NeesPanel};
use super::{ReportError, write_atomic};
use crate::study::consistency::{
    ConsistencyReport, Estimator, Excursion, NeesEpoch, NeesOptions, NeesVerdict, Quantity,
};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Excursions listed per quantity in the summary.
pub const EXCURSIONS_LISTED: usize = 5;

/// The summary of one quantity of one estimator.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuantitySummary {
    /// The quantity's short name.
    pub quantity: String,
    /// Degrees of freedom.
    pub dof: usize,
    /// The verdict, without the full list of excursions.
    #[serde(flatten)]
    pub verdict: VerdictSummary,
}

/// A [`NeesVerdict`] with only its longest excursions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VerdictSummary {
    /// Epochs judged.
    pub epochs: usize,
    /// Time mean of the run-averaged NEES.
    pub time_mean: f64,
    /// Band for all runs (low, high).
    pub band: [f64; 2],
    /// Share of epochs in band.
    pub share_in_band: f64,
    /// Share above (over-confident).
    pub share_above: f64,
    /// Share below (under-confident).
    pub share_below: f64,
    /// Time mean in band and at least 90 % of epochs in band.
    pub consistent: bool,
    /// Number of excursions out of the band.
    pub excursions: usize,
    /// The [`EXCURSIONS_LISTED`] longest, longest first.
    pub longest_excursions: Vec<Excursion>,
}

impl From<&NeesVerdict> for VerdictSummary {
    fn from(v: &NeesVerdict) -> Self {
        Self {
            epochs: v.epochs,
            time_mean: v.time_mean,
            band: [v.band.low, v.band.high],
            share_in_band: v.share_in_band,
            share_above: v.share_above,
            share_below: v.share_below,
            consistent: v.consistent,
            excursions: v.excursions.len(),
            longest_excursions: v.longest_excursions(EXCURSIONS_LISTED),
        }
    }
}

/// The summary of one estimator.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EstimatorSummary {
    /// The estimator.
    pub estimator: Estimator,
    /// Runs that reached the destination.
    pub reached: usize,
    /// Whether every quantity is consistent.
    pub consistent: bool,
    /// One entry per quantity.
    pub quantities: Vec<QuantitySummary>,
}

/// The content of `nees.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConsistencySummary {
    /// Scenario name.
    pub scenario: String,
    /// Controller name.
    pub controller: String,
    /// The settings.
    pub options: NeesOptions,
    /// One entry per estimator.
    pub estimators: Vec<EstimatorSummary>,
}

/// The summary of a report.
pub fn summary(report: &ConsistencyReport) -> ConsistencySummary {
    ConsistencySummary {
        scenario: report.scenario.clone(),
        controller: report.controller.clone(),
        options: report.options.clone(),
        estimators: report
            .estimators
            .iter()
            .map(|v| EstimatorSummary {
                estimator: v.estimator,
                reached: v.reached,
                consistent: v.consistent(),
                quantities: v
                    .series
                    .iter()
                    .map(|s| QuantitySummary {
                        quantity: s.quantity.label(),
                        dof: s.dof,
                        verdict: VerdictSummary::from(&s.verdict()),
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// The quantities of a report, in the order of its first estimator.
fn quantities(report: &ConsistencyReport) -> Vec<Quantity> {
    report
        .estimators
        .first()
        .map(|v| v.series.iter().map(|s| s.quantity).collect())
        .unwrap_or_default()
}

/// The CSV header: `time_s`, then per quantity and estimator the mean, the runs averaged and
/// the band, e.g. `pose_standard`, `pose_standard_runs`, `pose_standard_band_low`,
/// `pose_standard_band_high`.
pub fn nees_csv_header(report: &ConsistencyReport) -> Vec<String> {
    let mut h = vec!["time_s".to_owned()];
    for q in quantities(report) {
        for v in &report.estimators {
            let stem = format!("{}_{}", q.label(), v.estimator);
            h.push(stem.clone());
            h.push(format!("{stem}_runs"));
            h.push(format!("{stem}_band_low"));
            h.push(format!("{stem}_band_high"));
        }
    }
    h
}

/// Every epoch of every series by time (times are the same `k·T` in every run, so equal
/// epochs have bit-equal times), as `[column block] → epoch`.
fn epochs_by_time(report: &ConsistencyReport) -> BTreeMap<u64, Vec<Option<NeesEpoch>>> {
    let blocks: Vec<(usize, Quantity)> = quantities(report)
        .into_iter()
        .flat_map(|q| (0..report.estimators.len()).map(move |v| (v, q)))
        .collect();
    let mut rows: BTreeMap<u64, Vec<Option<NeesEpoch>>> = BTreeMap::new();
    for (b, (v, q)) in blocks.iter().enumerate() {
        let Some(series) = report.estimators[*v].series_of(*q) else {
            continue;
        };
        for e in &series.epochs {
            // Times are non-negative, so their bit patterns sort like the numbers.
            let row = rows
                .entry(e.time_s.to_bits())
                .or_insert_with(|| vec![None; blocks.len()]);
            row[b] = Some(*e);
        }
    }
    rows
}

/// The per-epoch table as CSV; a cell is empty where a series has no value at that time.
pub fn nees_csv(report: &ConsistencyReport) -> Result<Vec<u8>, ReportError> {
    let csv_err = |e: csv::Error| ReportError::Format(e.to_string());
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(nees_csv_header(report)).map_err(csv_err)?;
    for (bits, row) in epochs_by_time(report) {
        // Scan times are multiples of the period; round off the sum's last bits.
        let mut r = vec![((f64::from_bits(bits) * 1e6).round() / 1e6).to_string()];
        for cell in row {
            match cell {
                Some(e) => r.extend([
                    e.mean.to_string(),
                    e.runs.to_string(),
                    e.band.low.to_string(),
                    e.band.high.to_string(),
                ]),
                None => r.extend(std::iter::repeat_n(String::new(), 4)),
            }
        }
        w.write_record(r).map_err(csv_err)?;
    }
    w.into_inner()
        .map_err(|e| ReportError::Format(e.to_string()))
}

/// The figure: one panel per quantity, one curve and band per estimator.
pub fn nees_figure(report: &ConsistencyReport) -> NeesFigure {
    let panels = quantities(report)
        .into_iter()
        .map(|q| {
            let series: Vec<_> = report
                .estimators
                .iter()
                .filter_map(|v| Some((v.estimator, v.series_of(q)?)))
                .collect();
            let verdicts: Vec<String> = series
                .iter()
                .map(|(j, s)| {
                    let v = s.verdict();
                    format!(
                        "{j} {:.0} % of epochs in band (mean {:.2})",
                        100.0 * v.share_in_band,
                        v.time_mean
                    )
                })
                .collect();
            NeesPanel {
                caption: format!("{} (d = {}): {}", q.label(), q.dof(), verdicts.join(", ")),
                y_label: format!("mean {} NEES", q.label()),
                dof: q.dof(),
                curves: series
                    .iter()
                    .map(|(_, s)| NeesCurve {
                        points: s.epochs.iter().map(|e| (e.time_s, e.mean)).collect(),
                        band: s
                            .epochs
                            .iter()
                            .map(|e| (e.time_s, e.band.low, e.band.high))
                            .collect(),
                    })
                    .collect(),
            }
        })
        .collect();
    NeesFigure {
        title: format!(
            "Mean NEES over {} runs: {} — {}",
            report.options.runs, report.scenario, report.controller
        ),
        estimators: report
            .estimators
            .iter()
            .map(|v| v.estimator.to_string())
            .collect(),
        panels,
    }
}

/// Writes `nees.csv`, `nees.json` and `nees.{png,svg}` into `dir`, which must exist. Returns
/// the files written.
pub fn write_consistency(
    report: &ConsistencyReport,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let csv = dir.join("nees.csv");
    write_atomic(&csv, &nees_csv(report)?)?;
    let json = dir.join("nees.json");
    let bytes = serde_json::to_vec_pretty(&summary(report))
        .map_err(|e| ReportError::Format(e.to_string()))?;
    write_atomic(&json, &bytes)?;
    let mut files = vec![csv, json];
    files.extend(super::plot::save(&nees_figure(report), &dir.join("nees"))?);
    Ok(files)
}
