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

pub use tomslam::output::{Inputs, OutDir};

/// Removes the staging files and folders of this process when it is interrupted (SIGINT,
/// SIGTERM), then exits with 130.
pub fn remove_partial_output_on_interrupt() -> Result<()> {
    ctrlc::set_handler(|| {
        tomslam::output::remove_staging();
        std::process::exit(130);
    })
    .context("installing the interrupt handler")
}

/// Prepares the output folder `--out target` (see [`tomslam::output`]): new, empty or an
/// earlier tomslam output holding only its own files, and none of `inputs`.
pub fn out_dir(target: &Path, inputs: &Inputs) -> Result<OutDir> {
    Ok(OutDir::new("--out", target, inputs)?)
}

/// The law file of a `law:FILE` controller spec (also inside `standing-start:N:`), if any.
pub fn law_file(spec: &str) -> Option<PathBuf> {
    let inner = tomslam::controllers::split_standing_start(spec).map_or(spec, |(_, s)| s);
    inner.strip_prefix("law:").map(PathBuf::from)
}

/// The inputs of a command reading `--scenario` (if a file, not an embedded name) and the
/// given other files.
pub fn inputs<'a>(
    scenario: Option<&'a Path>,
    others: impl IntoIterator<Item = &'a Path>,
) -> Inputs {
    let file = scenario.filter(|p| embedded_name(p).is_none());
    Inputs::new().with(file.into_iter().chain(others))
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
