//! `tomslam calibrate`: simulator parameters fitted so that the error models fitted from the
//! scenario's SLAM data match the paper's published ones.

use crate::common::{Bar, load_scenario_config_or, progress};
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use tomslam::report::write_atomic;
use tomslam::study::calibrate::{CalibrateOptions, Calibration, Knob, calibrate, calibrated_toml};

/// Options of `tomslam calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    /// Base scenario: an embedded name (`corridor`, `paper`) or a TOML file. Knobs start from
    /// its values (scale knobs from 1).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Knobs to fit, comma-separated: v_var_per_speed, w_var_per_speed, speed_noise_scale,
    /// floor_noise_scale, sensor_noise_scale, max_range, fin_depth_scale, fuse_min_travel.
    #[arg(
        long,
        default_value = "v_var_per_speed,w_var_per_speed,speed_noise_scale,floor_noise_scale,max_range"
    )]
    pub knobs: String,
    /// Largest number of objective evaluations (each one a data collection and fit).
    #[arg(long, default_value_t = 150)]
    pub max_evals: usize,
    /// Seed of the data collection, the same for every candidate.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Every forward action driven all the way from the start must pass FORWARD_MARGIN·δ
    /// before the destination, or the objective pays for it; 0 drops that term.
    #[arg(long, default_value_t = 1.05)]
    pub forward_margin: f64,
    /// The fitted model's progress ratio at δ — the most a backward action lowers p per
    /// metre, worst case, over the least a forward action raises it — must reach LAW_MARGIN,
    /// or the objective pays for it (the paper's published model has 1.125; below 1 its DP has
    /// no way to make progress by backing up); 0 drops that term.
    #[arg(long, default_value_t = 0.0)]
    pub law_margin: f64,
    /// Name of the calibrated scenario.
    #[arg(long, default_value = "calibrated")]
    pub name: String,
    /// Output folder: scenario.toml (loadable with --scenario), calibration.json and the
    /// figure calibration.{png,svg}.
    #[arg(long, default_value = "calibrate-out")]
    pub out: PathBuf,
}

/// Runs `tomslam calibrate`.
pub fn run(args: &CalibrateArgs) -> Result<()> {
    let base = load_scenario_config_or(args.scenario.as_deref(), "corridor")?;
    let knobs = args
        .knobs
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(Knob::parse)
        .collect::<Result<Vec<_>, _>>()
        .context("--knobs")?;
    let mut options = CalibrateOptions::new(knobs, &args.name);
    options.max_evals = args.max_evals;
    options.seed = args.seed;
    options.forward_margin = args.forward_margin;
    options.law_margin = args.law_margin;
    let out = crate::common::out_dir(
        &args.out,
        &crate::common::inputs(args.scenario.as_deref(), []),
    )?;
    let bar = Bar(progress(args.max_evals as u64, "calibrate"));
    let (calibration, config) = calibrate(&base, &options, &bar).context("calibration failed")?;
    bar.0.finish_and_clear();
    let dir = out.path().to_path_buf();
    write_atomic(
        &dir.join("scenario.toml"),
        calibrated_toml(&calibration, &config)?.as_bytes(),
    )?;
    write_atomic(
        &dir.join("calibration.json"),
        serde_json::to_string_pretty(&calibration)?.as_bytes(),
    )?;
    tomslam::report::plot::save(
        &tomslam::report::plot::calibration::calibration_figure(&calibration),
        &dir.join("calibration"),
    )?;
    let dir = out.commit()?;
    print_summary(&calibration)?;
    say!(
        "wrote {0}/scenario.toml, calibration.json, calibration.png and .svg; run it with --scenario {0}/scenario.toml",
        dir.display()
    );
    Ok(())
}

fn print_summary(c: &Calibration) -> Result<()> {
    say!(
        "calibrated `{}` from `{}`: J = {:.5} (RMS log error {:.3}; start {:.5}) after {} evaluations ({:?})",
        c.scenario,
        c.base,
        c.objective,
        c.rms_log_error,
        c.start_objective,
        c.history.len(),
        c.termination
    );
    for k in &c.knobs {
        say!(
            "  {:<20} {:>12.5e}  (start {:.4e}; {})",
            k.knob.name(),
            k.value,
            k.start,
            k.meaning
        );
    }
    for a in &c.actions {
        say!(
            "  {:<8} α = {:>8}, β = {:>5} (paper {:.4}, {:.2}); max error over p ∈ [0.003, 0.015]: {:.1} %",
            a.action,
            a.alpha.map_or("—".to_owned(), |x| format!("{x:.4}")),
            a.beta.map_or("—".to_owned(), |x| format!("{x:.2}")),
            a.paper_alpha,
            a.paper_beta,
            100.0 * a.max_rel_error
        );
    }
    if let Some(r) = c.progress_ratio {
        say!(
            "  progress ratio at δ (backing up vs driving on, per metre, worst case): {r:.3} (paper's model 1.125)"
        );
    }
    for f in &c.forward {
        say!(
            "  {} driven all the way: largest p before the destination {:.4}{}",
            f.action,
            f.max_p,
            f.d_first_over_delta_m
                .map_or(String::new(), |d| format!(", over δ with {d:.1} m to go"))
        );
    }
    Ok(())
}
