//! `tomslam sweep`: run a sweep spec, whole or one shard of it, and merge shards.

use crate::common::{Bar, Inputs, OutDir, out_dir, progress};
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use tomslam::report::write_atomic;
use tomslam::sweep::{Merged, RunKey, RunRecord, Shard, SweepManifest, SweepSpec, merge, run_many};

/// Options of `tomslam sweep`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `merge`: merge shard folders into the sweep's result.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep spec (TOML): `scenarios` (embedded names, or files relative to the spec),
    /// `controllers` (controller specs, as for `simulate --controller`), `seeds` (a list, or
    /// `{ count = N, first = S }`) and an optional `[grid]` of dotted scenario fields, e.g.
    /// `"robot.sigma_v_per_speed" = [0.10, 0.13]`; every combination is run.
    #[arg(required = true)]
    pub spec: Option<PathBuf>,
    /// Output folder. Without --shard: the merged result (runs.csv, runs.json, summary.md,
    /// summary.csv, sweep.png, sweep.svg). With --shard: the shard's records (shard.json),
    /// for `tomslam sweep merge`.
    #[arg(long, default_value = "sweep-out")]
    pub out: PathBuf,
    /// Run only shard I of N (0 ≤ I < N): every N-th run from the I-th, e.g.
    /// `--shard $SLURM_ARRAY_TASK_ID/8`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
}

/// Subcommands of `tomslam sweep`.
#[derive(Subcommand)]
pub enum SweepCommand {
    /// Merge the shard folders of one sweep (each written by `tomslam sweep SPEC --shard
    /// I/N`); fails naming the missing runs if a shard is missing, and refuses shards of
    /// different specs. The result has the same bytes however the sweep was sharded.
    Merge {
        /// Shard folders (or their shard.json files).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder for the merged result.
        #[arg(long, default_value = "sweep-out")]
        out: PathBuf,
    },
}

/// What a shard folder holds.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShardFile {
    format: String,
    shard: Shard,
    manifest: SweepManifest,
    records: Vec<RunRecord>,
}

const SHARD_FORMAT: &str = "tomslam-sweep-shard/1";
const SHARD_FILE: &str = "shard.json";

/// Runs `tomslam sweep`.
pub fn run(args: &SweepArgs) -> Result<()> {
    if let Some(SweepCommand::Merge { dirs, out }) = &args.command {
        return merge_shards(dirs, out);
    }
    let Some(spec_path) = &args.spec else {
        bail!("give a sweep spec: tomslam sweep SPEC.toml --out DIR");
    };
    let shard = args
        .shard
        .as_deref()
        .map(|s| Shard::parse(s).context("--shard"))
        .transpose()?;
    let spec = SweepSpec::from_file(spec_path)
        .with_context(|| format!("sweep spec {}", spec_path.display()))?;
    let manifest = spec.manifest();
    let out = out_dir(
        &args.out,
        &Inputs::new().with(
            std::iter::once(spec_path.as_path())
                .chain(spec.input_files().iter().map(PathBuf::as_path)),
        ),
    )?;
    let keys = match shard {
        Some(s) => manifest.shard(s),
        None => manifest.runs(),
    };
    let records = run_with_estimate(&spec, &keys)?;
    match shard {
        Some(s) => {
            let file = ShardFile {
                format: SHARD_FORMAT.to_owned(),
                shard: s,
                manifest: manifest.clone(),
                records,
            };
            write_atomic(
                &out.path().join(SHARD_FILE),
                serde_json::to_string_pretty(&file)?.as_bytes(),
            )?;
            let dir = out.commit()?;
            say!(
                "sweep {}: shard {s}, {} of {} runs; wrote {}",
                manifest.name,
                keys.len(),
                manifest.len(),
                dir.join(SHARD_FILE).display()
            );
            say!("merge the shards with: tomslam sweep merge SHARD_DIR... --out DIR");
        }
        None => {
            let merged = merge(manifest, records)?;
            write_merged(&merged, out)?;
        }
    }
    Ok(())
}

/// Runs `keys`, printing their count first and, after the first run, an estimate of the
/// time the rest will take.
fn run_with_estimate(spec: &SweepSpec, keys: &[RunKey]) -> Result<Vec<RunRecord>> {
    let manifest = spec.manifest();
    let variants = manifest.scenarios.len() * manifest.assignment_count();
    eprintln!(
        "sweep {}: {} runs ({variants} variants × {} controllers × {} seeds{})",
        manifest.name,
        keys.len(),
        manifest.controllers.len(),
        manifest.seeds.len(),
        if keys.len() == manifest.len() {
            String::new()
        } else {
            format!(", this shard's share of {}", manifest.len())
        }
    );
    let Some((first, rest)) = keys.split_first() else {
        return Ok(Vec::new());
    };
    let t0 = std::time::Instant::now();
    let mut records = run_many(
        spec,
        std::slice::from_ref(first),
        &tomslam::progress::Silent,
    )?;
    let one = t0.elapsed().as_secs_f64();
    if !rest.is_empty() {
        let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        let estimate = one * rest.len() as f64 / threads as f64;
        eprintln!(
            "  the first run took {one:.2} s: about {} more on {threads} threads (runs differ; this is a rough guide)",
            duration(estimate)
        );
    }
    let bar = Bar(progress(rest.len() as u64, "sweep"));
    records.extend(run_many(spec, rest, &bar)?);
    bar.0.finish_and_clear();
    Ok(records)
}

/// `42 s`, `12 min`, `3.5 h` or `2.1 days`.
fn duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else if seconds < 172_800.0 {
        format!("{:.1} h", seconds / 3600.0)
    } else {
        format!("{:.1} days", seconds / 86_400.0)
    }
}

fn write_merged(merged: &Merged, out: OutDir) -> Result<()> {
    let files = merged.write(out.path())?;
    let files: Vec<PathBuf> = files.iter().map(|f| out.final_path(f)).collect();
    out.commit()?;
    say_raw!("{}", merged.summary_markdown());
    for f in files {
        say!("  wrote {}", f.display());
    }
    Ok(())
}

fn read_shard(dir: &Path) -> Result<ShardFile> {
    let file = if dir.is_dir() {
        dir.join(SHARD_FILE)
    } else {
        dir.to_path_buf()
    };
    let text = tomslam::input::read_text_bounded(&file, tomslam::input::MAX_TABLE_BYTES)
        .with_context(|| {
            format!(
                "cannot read {} (give folders written by `tomslam sweep SPEC --shard I/N`)",
                file.display()
            )
        })?;
    let shard: ShardFile = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a sweep shard file", file.display()))?;
    if shard.format != SHARD_FORMAT {
        bail!(
            "{}: format `{}`, expected `{SHARD_FORMAT}`",
            file.display(),
            shard.format
        );
    }
    shard
        .manifest
        .check()
        .with_context(|| format!("{}", file.display()))?;
    Ok(shard)
}

/// `tomslam sweep merge DIR... --out DIR`.
fn merge_shards(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let out = out_dir(out, &Inputs::new().with(dirs))?;
    let mut manifest: Option<(SweepManifest, &Path)> = None;
    let mut records = Vec::new();
    for dir in dirs {
        let shard = read_shard(dir)?;
        match &manifest {
            None => manifest = Some((shard.manifest, dir)),
            Some((m, first)) if m.fingerprint != shard.manifest.fingerprint => bail!(
                "{} holds a shard of sweep `{}` (fingerprint {}), but {} one of sweep `{}` (fingerprint {}): shards of different specs cannot be merged",
                dir.display(),
                shard.manifest.name,
                shard.manifest.fingerprint,
                first.display(),
                m.name,
                m.fingerprint
            ),
            Some(_) => {}
        }
        records.extend(shard.records);
    }
    let Some((manifest, _)) = manifest else {
        bail!("give at least one shard folder");
    };
    let merged = merge(&manifest, records).context("cannot merge the shards")?;
    write_merged(&merged, out)
}
