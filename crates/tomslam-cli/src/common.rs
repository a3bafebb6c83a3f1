//! Pieces shared by the subcommands: scenario loading, controller specs, output folders and
//! progress bars.

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use tomslam::control::Controller;
use tomslam::controllers::ControllerSpec;
use tomslam::progress::Progress;
use tomslam::scenario::Scenario;

/// The name of an embedded scenario if `path` is one (a bare name such as `paper`, without a
/// folder or an extension; `./paper` is a file).
fn embedded_name(path: &Path) -> Option<&str> {
    let s = path.to_str()?;
    (!s.contains(['/', '\\', '.'])).then_some(s)
}

/// Loads `--scenario NAME|FILE` (an embedded scenario by name, see `tomslam scenario show`,
/// or a TOML file), or the embedded corridor when none is given.
pub fn load_scenario(path: Option<&Path>) -> Result<Scenario> {
    load_scenario_or(path, "corridor")
}

/// Loads `--scenario NAME|FILE`, or the embedded scenario `default` when none is given.
pub fn load_scenario_or(path: Option<&Path>, default: &str) -> Result<Scenario> {
    load_scenario_config_or(path, default)?
        .validate()
        .with_context(|| {
            format!(
                "scenario {}",
                path.map_or_else(|| default.to_owned(), |p| p.display().to_string())
            )
        })
}

/// The parsed (not yet validated) config of `--scenario NAME|FILE`, or of the embedded
/// scenario `default`.
pub fn load_scenario_config_or(
    path: Option<&Path>,
    default: &str,
) -> Result<tomslam::scenario::ScenarioConfig> {
    use tomslam::scenario::{EMBEDDED, ScenarioConfig};
    let what = path.map_or_else(|| default.to_owned(), |p| p.display().to_string());
    let name = path.map_or(Some(default), embedded_name);
    match name {
        Some(n) => match ScenarioConfig::embedded(n) {
            Some(c) => Ok(c.with_context(|| format!("embedded scenario {n}"))?),
            None => {
                let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
                bail!(
                    "scenario {what}: no embedded scenario of that name (embedded: {}); give a TOML file path, e.g. ./{n}.toml",
                    names.join(", ")
                )
            }
        },
        None => {
            let p = path.unwrap_or(Path::new(default));
            Ok(ScenarioConfig::from_file(p).with_context(|| format!("scenario {what}"))?)
        }
    }
}

/// Builds a controller from a spec (see [`tomslam::controllers`]). With `force`, a control
/// law is used even if it does not fit the scenario (another δ or d0, actions its headings do
/// not allow).
pub fn controller_from_spec(
    spec: &str,
    scenario: &Scenario,
    force: bool,
) -> Result<Box<dyn Controller>> {
    Ok(controller_prototype(spec, scenario, force)?.make())
}

/// Parses a controller spec once, for many runs (see [`tomslam::controllers`]).
pub fn controller_prototype(
    spec: &str,
    scenario: &Scenario,
    force: bool,
) -> Result<ControllerSpec> {
    Ok(ControllerSpec::parse(spec, scenario, force)?)
}

/// Marks a folder as written by tomslam, so that a later run may replace it whole.
const MARKER: &str = ".tomslam-output";

/// Staging folders of this process, removed if it is interrupted (SIGINT, SIGTERM).
static STAGING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes the staging folders of this process when it is interrupted, then exits with 130.
pub fn remove_partial_output_on_interrupt() -> Result<()> {
    ctrlc::set_handler(|| {
        if let Ok(dirs) = STAGING.lock() {
            for d in dirs.iter() {
                let _ = std::fs::remove_dir_all(d);
            }
        }
        std::process::exit(130);
    })
    .context("installing the interrupt handler")
}

/// An output folder written whole or not at all: every file goes into a staging folder beside
/// the target, which [`OutDir::commit`] renames into place (replacing an earlier tomslam
/// output there); on an error or an interrupt the staging folder is removed, so the target
/// never holds a mix of two runs or a half-written one.
pub struct OutDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl OutDir {
    /// Prepares `target`: it must be new, empty, or an earlier tomslam output folder.
    pub fn new(target: &Path) -> Result<Self> {
        let name = target
            .file_name()
            .with_context(|| format!("--out {}: give a folder name", target.display()))?;
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
        if target.exists() {
            let ours = target.join(MARKER).exists();
            let empty = std::fs::read_dir(target)
                .with_context(|| format!("--out {}: not a readable folder", target.display()))?
                .next()
                .is_none();
            if !ours && !empty {
                bail!(
                    "--out {}: the folder exists and holds files tomslam did not write; give a new or empty folder",
                    target.display()
                );
            }
        }
        let staging = parent.join(format!(
            ".{}.partial-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&staging);
        std::fs::create_dir(&staging)
            .with_context(|| format!("cannot create {}", staging.display()))?;
        if let Ok(mut dirs) = STAGING.lock() {
            dirs.push(staging.clone());
        }
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// Where to write the files.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The final path of a file written under [`OutDir::path`].
    pub fn final_path(&self, file: &Path) -> PathBuf {
        file.strip_prefix(&self.staging)
            .map_or_else(|_| file.to_path_buf(), |rel| self.target.join(rel))
    }

    /// Moves the finished folder into place; returns the target.
    pub fn commit(mut self) -> Result<PathBuf> {
        std::fs::write(self.staging.join(MARKER), b"written by tomslam\n")
            .context("marking the output folder")?;
        let old = self.staging.with_extension("old");
        if self.target.exists() {
            std::fs::rename(&self.target, &old)
                .with_context(|| format!("cannot replace {}", self.target.display()))?;
        }
        std::fs::rename(&self.staging, &self.target)
            .with_context(|| format!("cannot create {}", self.target.display()))?;
        let _ = std::fs::remove_dir_all(&old);
        self.committed = true;
        if let Ok(mut dirs) = STAGING.lock() {
            dirs.retain(|d| d != &self.staging);
        }
        Ok(self.target.clone())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
            if let Ok(mut dirs) = STAGING.lock() {
                dirs.retain(|d| d != &self.staging);
            }
        }
    }
}

/// A progress bar as the library's [`Progress`] sink.
pub struct Bar(pub ProgressBar);

impl Progress for Bar {
    fn stage(&self, name: &str, total: u64) {
        self.0.set_length(total);
        self.0.set_position(0);
        self.0.set_message(name.to_owned());
    }
    fn advance(&self, units: u64) {
        self.0.inc(units);
    }
}

/// A progress bar drawn only when stdout is a terminal.
pub fn progress(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len),
        if std::io::stdout().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    // The template is a constant; should it ever fail to parse, the default style serves.
    if let Ok(style) = ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} {elapsed}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_owned());
    bar
}
