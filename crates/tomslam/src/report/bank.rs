//! The output folder of a bank study ([`crate::pipeline::bank`]): per environment and for the
//! pooled model a folder `NAME/` with `data.csv` (the transitions), `model.json` (the fit by
//! the environment's own rules), `matching_model.json` (the same fit with median bounds, which
//! the bank matches on) and, where the law has a value from the start, `control_law.csv`; `bank.toml` (the bank file of the members
//! with a law, runnable as `bank:bank.toml`); `bank.json` (the study) and `bank.md` (its
//! tables).

use super::{ReportError, write_atomic};
use crate::pipeline::bank::{BankArtefacts, BankStudy, MemberArtefacts, bank_toml, member_dir};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes a member's folder under `dir`; returns the files written.
fn write_member(m: &MemberArtefacts, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let folder = dir.join(member_dir(&m.name));
    std::fs::create_dir_all(&folder).map_err(|e| ReportError::Io {
        path: folder.display().to_string(),
        message: e.to_string(),
    })?;
    let data = crate::collect::transitions_csv(&m.data)
        .map_err(|e| ReportError::Format(format!("{}/data.csv: {e}", m.name)))?;
    let mut files = vec![
        (folder.join("data.csv"), data),
        (folder.join("model.json"), m.model.to_json().into_bytes()),
        (
            folder.join("matching_model.json"),
            m.matching.to_json().into_bytes(),
        ),
    ];
    if let Some(law) = &m.law {
        let mut bytes = Vec::new();
        law.write_csv(&mut bytes)
            .map_err(|e| ReportError::Format(format!("{}/control_law.csv: {e}", m.name)))?;
        files.push((folder.join("control_law.csv"), bytes));
    }
    for (path, bytes) in &files {
        write_atomic(path, bytes)?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

/// The study's tables: the environments' models and laws, then the controllers.
pub fn bank_markdown(study: &BankStudy) -> String {
    let mut md = format!(
        "# A bank of models on `{}`\n\n{} seeds from seed {}; the bank matches over the last {} transitions and switches on a log-likelihood lead of {}.\n\n",
        study.target, study.runs, study.seed, study.window, study.switch_margin
    );
    md.push_str(
        "| model | collection runs | transitions | DP law from the start: V ∈ [L, U] (s) | on the model (w = 0) |\n|---|---|---|---|---|\n",
    );
    for m in study.members.iter().chain([&study.pooled]) {
        let (bracket, rollout) = match (&m.dp, &m.dp_infeasible) {
            (Some(d), _) => (
                format!("[{:.0}, {:.0}]", d.v_lower_s, d.v_upper_s),
                format!("{:.0} s: {}", d.rollout_time_s, d.rollout_actions),
            ),
            (None, why) => (
                format!("none: {}", why.as_deref().unwrap_or("not solved")),
                "—".to_owned(),
            ),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {bracket} | {rollout} |",
            m.name, m.collection_runs, m.transitions
        );
    }
    md.push_str(
        "\n| controller | reached | time (s) | steps over δ | max p | decided by (share of decision steps) |\n|---|---|---|---|---|---|\n",
    );
    for r in &study.controllers {
        let shares: Vec<String> = r
            .decided_by
            .iter()
            .map(|(k, n)| format!("{k} {:.1} %", 100.0 * *n as f64 / r.steps.max(1) as f64))
            .collect();
        let _ = writeln!(
            md,
            "| {} | {}/{} | {} | {:.1} % | {:.5} | {} |",
            r.controller,
            r.reached,
            r.runs,
            if r.reached > 0 {
                format!("{:.0} ± {:.0}", r.time_mean_s, r.time_std_s)
            } else {
                "—".to_owned()
            },
            100.0 * r.share_steps_over_delta,
            r.max_p,
            if shares.is_empty() {
                "—".to_owned()
            } else {
                shares.join(", ")
            }
        );
    }
    for (name, why) in &study.skipped {
        let _ = writeln!(md, "\n- {name}: not run — {why}");
    }
    md.push_str("\nDescriptions:\n\n");
    for r in &study.controllers {
        let _ = writeln!(md, "- {}: {}", r.controller, r.description);
    }
    md
}

/// Writes the folder of a bank study into `dir`; returns the files written.
///
/// # Errors
/// [`ReportError`] naming the file that could not be formatted or written.
pub fn write_bank_study(
    study: &BankStudy,
    artefacts: &BankArtefacts,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    for m in artefacts.members.iter().chain([&artefacts.pooled]) {
        files.extend(write_member(m, dir)?);
    }
    let json = serde_json::to_vec_pretty(study).map_err(|e| ReportError::Format(e.to_string()))?;
    for (name, bytes) in [
        ("bank.toml", bank_toml(study).into_bytes()),
        ("bank.json", json),
        ("bank.md", bank_markdown(study).into_bytes()),
    ] {
        let path = dir.join(name);
        write_atomic(&path, &bytes)?;
        files.push(path);
    }
    Ok(files)
}
