//! Exporters for one closed-loop run: per-decision-step and per-scan CSV files, a JSON
//! summary, and the map (Fig. 1b) and pose-error (Fig. 3) figures.

use super::plot::map::MapFigure;
use super::plot::pose_error::PoseErrorFigure;
use super::{ReportError, write_atomic};
use crate::geometry::wrap_angle;
use crate::mission::{MissionLog, ScanRecord, StepRecord};
use crate::scenario::Scenario;
use nalgebra::Point2;
use std::path::{Path, PathBuf};

/// Header of the per-decision-step CSV.
pub const STEPS_HEADER: [&str; 18] = [
    "step",
    "time_s",
    "action",
    "d_m",
    "p",
    "heading",
    "true_x_m",
    "true_y_m",
    "true_heading_rad",
    "est_x_m",
    "est_y_m",
    "est_heading_rad",
    "P_xx",
    "P_xy",
    "P_xphi",
    "P_yy",
    "P_yphi",
    "P_phiphi",
];

/// Header of the per-scan CSV.
pub const SCANS_HEADER: [&str; 15] = [
    "time_s",
    "true_x_m",
    "true_y_m",
    "true_heading_rad",
    "est_x_m",
    "est_y_m",
    "est_heading_rad",
    "P_xx",
    "P_xy",
    "P_xphi",
    "P_yy",
    "P_yphi",
    "P_phiphi",
    "observed",
    "mean_nis",
];

fn csv_bytes<F>(header: &[&str], rows: usize, mut row: F) -> Result<Vec<u8>, ReportError>
where
    F: FnMut(usize) -> Vec<String>,
{
    let mut w = csv::Writer::from_writer(Vec::new());
    let csv_err = |e: csv::Error| ReportError::Format(e.to_string());
    w.write_record(header).map_err(csv_err)?;
    for i in 0..rows {
        w.write_record(row(i)).map_err(csv_err)?;
    }
    w.into_inner()
        .map_err(|e| ReportError::Format(e.to_string()))
}

/// The column of the leg, after [`STEPS_HEADER`], in the steps of a mission with waypoints.
pub const LEG_COLUMN: &str = "leg";

/// The column of what decided a step ([`StepRecord::decided_by`]), last, in the steps of a
/// mission whose controller says.
pub const DECIDED_BY_COLUMN: &str = "decided_by";

/// The per-decision-step table as CSV: the columns of [`STEPS_HEADER`], [`LEG_COLUMN`] for a
/// mission with waypoints and [`DECIDED_BY_COLUMN`] when some step has a note (empty where
/// a step has none).
pub fn steps_csv(steps: &[StepRecord]) -> Result<Vec<u8>, ReportError> {
    let with_legs = steps.iter().any(|s| s.leg.is_some());
    let with_notes = steps.iter().any(|s| s.decided_by.is_some());
    let mut header = STEPS_HEADER.to_vec();
    if with_legs {
        header.push(LEG_COLUMN);
    }
    if with_notes {
        header.push(DECIDED_BY_COLUMN);
    }
    csv_bytes(&header, steps.len(), |i| {
        let s = &steps[i];
        let mut r = vec![
            s.step.to_string(),
            s.time_s.to_string(),
            s.action.clone(),
            s.d_m.to_string(),
            s.p.to_string(),
            match s.heading {
                crate::action::Heading::TowardGoal => "toward_goal".to_owned(),
                crate::action::Heading::TowardStart => "toward_start".to_owned(),
            },
            s.truth.x_m.to_string(),
            s.truth.y_m.to_string(),
            s.truth.heading_rad.to_string(),
            s.estimate.x_m.to_string(),
            s.estimate.y_m.to_string(),
            s.estimate.heading_rad.to_string(),
        ];
        r.extend(s.pose_cov.iter().map(f64::to_string));
        if with_legs {
            r.push(s.leg.map_or_else(String::new, |k| k.to_string()));
        }
        if with_notes {
            r.push(s.decided_by.clone().unwrap_or_default());
        }
        r
    })
}

/// The per-scan table as CSV.
pub fn scans_csv(scans: &[ScanRecord]) -> Result<Vec<u8>, ReportError> {
    csv_bytes(&SCANS_HEADER, scans.len(), |i| {
        let s = &scans[i];
        let mut r = vec![
            s.time_s.to_string(),
            s.truth.x_m.to_string(),
            s.truth.y_m.to_string(),
            s.truth.heading_rad.to_string(),
            s.estimate.x_m.to_string(),
            s.estimate.y_m.to_string(),
            s.estimate.heading_rad.to_string(),
        ];
        r.extend(s.pose_cov.iter().map(f64::to_string));
        r.push(s.observed.to_string());
        r.push(s.mean_nis.map(|x| x.to_string()).unwrap_or_default());
        r
    })
}

/// The map figure of a run.
pub fn map_figure(scenario: &Scenario, log: &MissionLog, title: &str) -> MapFigure {
    MapFigure {
        title: title.to_owned(),
        walls: scenario.world.walls.iter().map(|s| (s.a, s.b)).collect(),
        beacons: scenario.world.beacons.clone(),
        landmarks: log
            .landmarks
            .iter()
            .map(|l| (l.position, l.covariance))
            .collect(),
        true_path: log.scans.iter().map(|s| s.truth.position()).collect(),
        estimated_path: log.scans.iter().map(|s| s.estimate.position()).collect(),
        start: scenario.path.point_at(0.0),
        goal: *scenario
            .path
            .points()
            .last()
            .unwrap_or(&Point2::new(0.0, 0.0)),
        blocked: scenario
            .world
            .grid
            .as_deref()
            .map(crate::report::plot::map::blocked_runs)
            .unwrap_or_default(),
        planned_path: if scenario.world.grid.is_some() {
            scenario.path.points().to_vec()
        } else {
            Vec::new()
        },
    }
}

/// The pose-error figure of a run, with at most [`POSE_ERROR_POINTS`] scans per series.
pub fn pose_error_figure(log: &MissionLog, title: &str) -> PoseErrorFigure {
    // Every k-th scan and the last, at most POSE_ERROR_POINTS: a long mission has more scans
    // than the figure has pixels across, and its SVG would grow with every one.
    let n = log.scans.len();
    let stride = n.div_ceil(POSE_ERROR_POINTS).max(1);
    let s: Vec<&ScanRecord> = log
        .scans
        .iter()
        .enumerate()
        .filter(|(i, _)| i % stride == 0 || i + 1 == n)
        .map(|(_, r)| r)
        .collect();
    PoseErrorFigure {
        title: title.to_owned(),
        time_s: s.iter().map(|r| r.time_s).collect(),
        error: [
            s.iter().map(|r| r.estimate.x_m - r.truth.x_m).collect(),
            s.iter().map(|r| r.estimate.y_m - r.truth.y_m).collect(),
            s.iter()
                .map(|r| wrap_angle(r.estimate.heading_rad - r.truth.heading_rad))
                .collect(),
        ],
        sigma: [
            s.iter().map(|r| r.pose_cov[0].max(0.0).sqrt()).collect(),
            s.iter().map(|r| r.pose_cov[3].max(0.0).sqrt()).collect(),
            s.iter().map(|r| r.pose_cov[5].max(0.0).sqrt()).collect(),
        ],
    }
}

/// Scans drawn at most per series of the pose-error figure (it is 1200 pixels wide).
pub const POSE_ERROR_POINTS: usize = 1200;

/// Writes `steps.csv`, `scans.csv`, `summary.json`, `map.{png,svg}` and
/// `pose_error.{png,svg}` into `dir`, which must exist. Returns the files written.
pub fn write_run(
    scenario: &Scenario,
    log: &MissionLog,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    let steps = dir.join("steps.csv");
    write_atomic(&steps, &steps_csv(&log.steps)?)?;
    files.push(steps);
    let scans = dir.join("scans.csv");
    write_atomic(&scans, &scans_csv(&log.scans)?)?;
    files.push(scans);
    let summary = dir.join("summary.json");
    let json =
        serde_json::to_vec_pretty(&log.summary).map_err(|e| ReportError::Format(e.to_string()))?;
    write_atomic(&summary, &json)?;
    files.push(summary);
    let title = format!(
        "{} — {} (seed {}): {}",
        scenario.name,
        log.summary.controller,
        log.summary.seed,
        if log.summary.reached {
            format!("reached in {:.0} s", log.summary.time_s)
        } else {
            "destination not reached".to_owned()
        }
    );
    files.extend(super::plot::save(
        &map_figure(scenario, log, &format!("Map: {title}")),
        &dir.join("map"),
    )?);
    files.extend(super::plot::save(
        &pose_error_figure(log, &format!("Pose error with ±2σ bounds: {title}")),
        &dir.join("pose_error"),
    )?);
    Ok(files)
}
