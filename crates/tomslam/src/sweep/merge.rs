//! Merging records into the sweep's result, and writing it: runs CSV and JSON, a summary per
//! controller × variant (Markdown and CSV), and the figure. The bytes depend only on the
//! manifest and the records, never on how the runs were sharded or ordered.

use super::{Param, RunRecord, SweepError, SweepManifest};
use crate::report::plot::sweep::{SweepFigure, SweepSeries};
use crate::report::{ReportError, write_atomic};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Statistics of one controller in one variant, over the sweep's seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SummaryRow {
    /// The variant label ([`super::RunKey::variant`]).
    pub variant: String,
    /// The scenario name.
    pub scenario: String,
    /// The grid assignment.
    pub params: Vec<Param>,
    /// The controller spec.
    pub controller: String,
    /// Runs (one per seed).
    pub runs: usize,
    /// Runs that reached the destination.
    pub reached: usize,
    /// `reached / runs`.
    pub reached_share: f64,
    /// Mean time to the destination over the runs that reached it (s); `None` if none did.
    pub time_mean_s: Option<f64>,
    /// Sample standard deviation of that time (s); `None` with fewer than two such runs.
    pub time_sd_s: Option<f64>,
    /// Mean decision steps with `p > δ` per run.
    pub steps_over_delta_mean: f64,
    /// Share of runs with at least one decision step with `p > δ`.
    pub violating_share: f64,
    /// Largest `p_k` at a decision step of any run.
    pub max_p: f64,
}

/// The merged result of a sweep: every run's record in run order, and the summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Merged {
    /// The sweep.
    pub manifest: SweepManifest,
    /// One record per run, in [`SweepManifest::runs`] order.
    pub records: Vec<RunRecord>,
    /// One row per variant × controller, variants in run order, controllers in spec order.
    pub summary: Vec<SummaryRow>,
}

/// Most missing keys an error lists.
const MISSING_SHOWN: usize = 5;

/// Merges `records` (in any order) into the sweep's result.
///
/// # Errors
/// [`SweepError::ForeignRecord`] for a record of another spec (another fingerprint),
/// [`SweepError::UnknownKey`] for a key not in the sweep, [`SweepError::Duplicate`] for a run
/// given twice, [`SweepError::Incomplete`] naming missing runs.
pub fn merge(manifest: &SweepManifest, records: Vec<RunRecord>) -> Result<Merged, SweepError> {
    manifest.check()?;
    let runs = manifest.runs();
    let mut slots: Vec<Option<RunRecord>> = vec![None; runs.len()];
    for r in records {
        if r.fingerprint != manifest.fingerprint {
            return Err(SweepError::ForeignRecord {
                key: r.key.to_string(),
                found: r.fingerprint,
                expected: manifest.fingerprint.clone(),
            });
        }
        let i = manifest
            .index_of(&r.key)
            .ok_or_else(|| SweepError::UnknownKey {
                key: r.key.to_string(),
            })?;
        if slots[i].is_some() {
            return Err(SweepError::Duplicate {
                key: r.key.to_string(),
            });
        }
        slots[i] = Some(r);
    }
    let missing: Vec<String> = slots
        .iter()
        .zip(&runs)
        .filter(|(s, _)| s.is_none())
        .map(|(_, k)| format!("{k} (run id {})", k.run_id()))
        .collect();
    if !missing.is_empty() {
        let mut examples = missing[..missing.len().min(MISSING_SHOWN)].join("; ");
        if missing.len() > MISSING_SHOWN {
            examples.push_str("; …");
        }
        return Err(SweepError::Incomplete {
            count: missing.len(),
            total: runs.len(),
            examples,
        });
    }
    let records: Vec<RunRecord> = slots.into_iter().flatten().collect();
    let summary = summarise(manifest, &records);
    Ok(Merged {
        manifest: manifest.clone(),
        records,
        summary,
    })
}

fn summarise(manifest: &SweepManifest, records: &[RunRecord]) -> Vec<SummaryRow> {
    let per_variant = manifest.controllers.len() * manifest.seeds.len();
    let seeds = manifest.seeds.len();
    let mut rows = Vec::new();
    for (v, (scenario, params)) in manifest.variants().into_iter().enumerate() {
        for (c, controller) in manifest.controllers.iter().enumerate() {
            let start = v * per_variant + c * seeds;
            let group = &records[start..start + seeds];
            let times: Vec<f64> = group
                .iter()
                .filter(|r| r.reached)
                .map(|r| r.time_s)
                .collect();
            let n = group.len() as f64;
            let mean = (!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64);
            let sd = mean.filter(|_| times.len() >= 2).map(|m| {
                (times.iter().map(|t| (t - m).powi(2)).sum::<f64>() / (times.len() - 1) as f64)
                    .sqrt()
            });
            rows.push(SummaryRow {
                variant: group[0].key.variant(),
                scenario: scenario.clone(),
                params: params.clone(),
                controller: controller.clone(),
                runs: group.len(),
                reached: times.len(),
                reached_share: times.len() as f64 / n,
                time_mean_s: mean,
                time_sd_s: sd,
                steps_over_delta_mean: group.iter().map(|r| r.steps_over_delta as f64).sum::<f64>()
                    / n,
                violating_share: group.iter().filter(|r| r.steps_over_delta > 0).count() as f64 / n,
                max_p: group.iter().map(|r| r.max_p).fold(0.0, f64::max),
            });
        }
    }
    rows
}

fn csv_bytes(header: &[String], rows: &[Vec<String>]) -> Result<Vec<u8>, ReportError> {
    let err = |e: csv::Error| ReportError::Format(e.to_string());
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(err)?;
    for r in rows {
        w.write_record(r).map_err(err)?;
    }
    w.into_inner()
        .map_err(|e| ReportError::Format(e.to_string()))
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// The file names [`Merged::write`] writes, in order.
pub const MERGED_FILES: [&str; 6] = [
    "runs.csv",
    "runs.json",
    "summary.csv",
    "summary.md",
    "sweep.png",
    "sweep.svg",
];

impl Merged {
    /// The runs table: id, key (one column per grid field), outcome and summary numbers.
    pub fn runs_csv(&self) -> Result<Vec<u8>, ReportError> {
        let mut header: Vec<String> = vec!["run_id".into(), "scenario".into()];
        header.extend(self.manifest.grid.iter().map(|a| a.field.clone()));
        header.extend(
            [
                "controller",
                "seed",
                "outcome",
                "reached",
                "time_s",
                "steps",
                "rotations",
                "max_p",
                "max_p_scan",
                "steps_over_delta",
                "delta",
                "final_d_m",
                "controller_name",
                "stop_reason",
            ]
            .map(String::from),
        );
        let rows: Vec<Vec<String>> = self
            .records
            .iter()
            .map(|r| {
                let mut row = vec![r.run_id.clone(), r.key.scenario.clone()];
                row.extend(r.key.params.iter().map(|p| p.value.clone()));
                row.extend([
                    r.key.controller.clone(),
                    r.key.seed.to_string(),
                    r.outcome.clone(),
                    r.reached.to_string(),
                    r.time_s.to_string(),
                    r.steps.to_string(),
                    r.rotations.to_string(),
                    r.max_p.to_string(),
                    r.max_p_scan.to_string(),
                    r.steps_over_delta.to_string(),
                    r.delta.to_string(),
                    r.final_d_m.to_string(),
                    r.controller_name.clone(),
                    r.stop_reason.clone(),
                ]);
                row
            })
            .collect();
        csv_bytes(&header, &rows)
    }

    /// The summary table as CSV.
    pub fn summary_csv(&self) -> Result<Vec<u8>, ReportError> {
        let header = [
            "variant",
            "controller",
            "runs",
            "reached",
            "reached_share",
            "time_mean_s",
            "time_sd_s",
            "steps_over_delta_mean",
            "violating_share",
            "max_p",
        ]
        .map(String::from);
        let rows: Vec<Vec<String>> = self
            .summary
            .iter()
            .map(|s| {
                vec![
                    s.variant.clone(),
                    s.controller.clone(),
                    s.runs.to_string(),
                    s.reached.to_string(),
                    s.reached_share.to_string(),
                    opt(s.time_mean_s),
                    opt(s.time_sd_s),
                    s.steps_over_delta_mean.to_string(),
                    s.violating_share.to_string(),
                    s.max_p.to_string(),
                ]
            })
            .collect();
        csv_bytes(&header, &rows)
    }

    /// The summary table as Markdown, under a line naming the sweep.
    pub fn summary_markdown(&self) -> String {
        let m = &self.manifest;
        let mut md = format!(
            "# Sweep `{}`\n\n{} runs: {} scenario variant(s) × {} controller(s) × {} seed(s). \
             Fingerprint `{}`.\n\nTime: mean ± sample sd over the runs that reached the \
             destination. Steps over δ: decision steps with p > δ, mean per run; runs over δ: \
             share of runs with at least one.\n\n",
            m.name,
            self.records.len(),
            m.scenarios.len() * m.assignment_count(),
            m.controllers.len(),
            m.seeds.len(),
            m.fingerprint
        );
        md.push_str(
            "| variant | controller | reached | time (s) | steps over δ | runs over δ | max p |\n\
             |---|---|---|---|---|---|---|\n",
        );
        for s in &self.summary {
            let time = match (s.time_mean_s, s.time_sd_s) {
                (Some(t), Some(sd)) => format!("{t:.1} ± {sd:.1}"),
                (Some(t), None) => format!("{t:.1}"),
                _ => "—".to_owned(),
            };
            let _ = writeln!(
                md,
                "| {} | `{}` | {}/{} | {} | {:.2} | {:.0} % | {:.5} |",
                s.variant,
                s.controller,
                s.reached,
                s.runs,
                time,
                s.steps_over_delta_mean,
                100.0 * s.violating_share,
                s.max_p
            );
        }
        md
    }

    /// The figure: time and violations per controller across the variants.
    pub fn figure(&self) -> SweepFigure {
        let m = &self.manifest;
        let nc = m.controllers.len();
        let variants: Vec<String> = m
            .variants()
            .iter()
            .map(|(s, params)| {
                // With one scenario its name says nothing; the assignment is the variant.
                let mut parts: Vec<String> = if m.scenarios.len() > 1 || params.is_empty() {
                    vec![s.clone()]
                } else {
                    Vec::new()
                };
                // The last part of the field names the quantity (the CSV has the full name).
                parts.extend(params.iter().map(|p| {
                    let short = p.field.rsplit('.').next().unwrap_or(&p.field);
                    format!("{short}={}", p.value)
                }));
                parts.join(", ")
            })
            .collect();
        let series = m
            .controllers
            .iter()
            .enumerate()
            .map(|(c, controller)| {
                let rows: Vec<&SummaryRow> = self.summary.iter().skip(c).step_by(nc).collect();
                SweepSeries {
                    label: controller.clone(),
                    time_s: rows
                        .iter()
                        .map(|r| r.time_mean_s.map(|t| (t, r.time_sd_s.unwrap_or(0.0))))
                        .collect(),
                    steps_over_delta: rows.iter().map(|r| r.steps_over_delta_mean).collect(),
                }
            })
            .collect();
        SweepFigure {
            title: format!(
                "sweep {}: {} seeds per controller and variant",
                m.name,
                m.seeds.len()
            ),
            variants,
            series,
        }
    }

    /// Writes [`MERGED_FILES`] into `dir` (which must exist); returns the paths.
    ///
    /// # Errors
    /// [`SweepError::Report`] if a file cannot be formatted or written.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
        let json =
            serde_json::to_string_pretty(self).map_err(|e| ReportError::Format(e.to_string()))?;
        let files: [(&str, Vec<u8>); 4] = [
            ("runs.csv", self.runs_csv()?),
            ("runs.json", json.into_bytes()),
            ("summary.csv", self.summary_csv()?),
            ("summary.md", self.summary_markdown().into_bytes()),
        ];
        let mut written = Vec::new();
        for (name, bytes) in files {
            let path = dir.join(name);
            write_atomic(&path, &bytes)?;
            written.push(path);
        }
        let figure = crate::report::plot::save(&self.figure(), &dir.join("sweep"))
            .map_err(ReportError::from)?;
        written.extend(figure);
        Ok(written)
    }
}
