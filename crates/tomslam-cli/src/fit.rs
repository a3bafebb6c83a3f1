//! `tomslam fit`: fit error-growth models to logged `(action, p_k, p_{k+1})` rows.

use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use tomslam::model::fit::{FitRow, W0Rule, fit_model};

/// Arguments of `tomslam fit`.
#[derive(Args, Debug, Clone)]
pub struct FitArgs {
    /// CSV with columns action, p_k, p_next (header required).
    pub data: PathBuf,
    /// Model whose kinematics (action names, speeds, durations) are kept: `paper` or a JSON
    /// file. Actions without rows keep its maps.
    #[arg(long, default_value = "paper")]
    pub base: String,
    /// Floor: rows with p_k below it are not fitted (the floor rule covers them).
    #[arg(long, default_value_t = tomslam::model::PAPER_P_FLOOR)]
    pub p_floor: f64,
    /// w_i0 as this quantile (0..1) of |residual| instead of the largest |residual|.
    #[arg(long)]
    pub w0_quantile: Option<f64>,
    /// Output model JSON; the fit report goes next to it as `<stem>.fit.json`.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `tomslam fit`.
pub fn run(args: &FitArgs) -> Result<()> {
    let base = crate::solve::load_model(&args.base)?;
    let mut rd = csv::Reader::from_path(&args.data)
        .with_context(|| format!("reading {}", args.data.display()))?;
    let mut rows = Vec::new();
    for (k, rec) in rd.deserialize::<FitRow>().enumerate() {
        rows.push(rec.with_context(|| format!("{}: data row {}", args.data.display(), k + 1))?);
    }
    let rule = args.w0_quantile.map_or(W0Rule::MaxAbs, W0Rule::Quantile);
    let (model, report) = fit_model(&base, &rows, args.p_floor, rule)?;
    std::fs::write(&args.out, model.to_json())?;
    std::fs::write(
        args.out.with_extension("fit.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    for a in &report.actions {
        match &a.fit {
            Some(f) => say!(
                "{}: n = {}, α = {:.6} ± {:.2e}, β = {:.4} ± {:.2e}, residual sd {:.2e}, w0 = {:.2e}",
                a.action,
                f.n,
                f.alpha,
                f.std_err[0],
                f.beta,
                f.std_err[1],
                f.residual_sd,
                a.w0
            ),
            None => say!("{}: {} rows, map kept", a.action, a.rows),
        }
    }
    say!("wrote {}", args.out.display());
    Ok(())
}
