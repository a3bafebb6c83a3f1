//! Pieces shared by the subcommands: scenario loading, controller specs, output folders and
//! progress bars.

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::Path;
use tomslam::control::Controller;
use tomslam::controllers::{ControllerSpec, SpecError};
use tomslam::progress::Progress;
use tomslam::scenario::{Scenario, ScenarioConfig, ScenarioSource};

/// Where `--scenario NAME|FILE` (or the embedded scenario `default`) comes from (see
/// [`ScenarioSource`]).
fn source<'a>(path: Option<&'a Path>, default: &'a str) -> ScenarioSource<'a> {
    path.map_or(ScenarioSource::Embedded(default), ScenarioSource::of)
}

/// Loads `--scenario NAME|FILE` (an embedded scenario by name, see `tomslam scenario show`,
/// or a TOML file), or the embedded corridor when none is given.
pub fn load_scenario(path: Option<&Path>) -> Result<Scenario> {
    load_scenario_or(path, "corridor")
}

/// Loads `--scenario NAME|FILE`, or the embedded scenario `default` when none is given.
pub fn load_scenario_or(path: Option<&Path>, default: &str) -> Result<Scenario> {
    let source = source(path, default);
    source.load().with_context(|| format!("scenario {source}"))
}

/// The parsed (not yet validated) config of `--scenario NAME|FILE`, or of the embedded
/// scenario `default`.
pub fn load_scenario_config_or(path: Option<&Path>, default: &str) -> Result<ScenarioConfig> {
    let source = source(path, default);
    source
        .load_config()
        .with_context(|| format!("scenario {source}"))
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
    ControllerSpec::parse(spec, scenario, force).map_err(|e| match e {
        SpecError::LawMismatch { path, error } => anyhow::anyhow!(
            "control law {path} does not fit the scenario (--force uses it anyway): {error}"
        ),
        other => other.into(),
    })
}

pub use tomslam::output::{Inputs, OutDir};

/// A library option error shown with the option's flag: the field `w0_quantile` is
/// `--w0-quantile`.
pub fn flag(e: tomslam::request::InvalidOption) -> anyhow::Error {
    anyhow::anyhow!(e.render(&format!("--{}", e.field.replace('_', "-")), " "))
}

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

/// The inputs of a command reading `--scenario` (if a file, not an embedded name, with the
/// map file its `world.map` names) and the given other files.
pub fn inputs<'a>(
    scenario: Option<&'a Path>,
    others: impl IntoIterator<Item = &'a Path>,
) -> Inputs {
    let mut inputs = Inputs::new().with(others);
    if let Some(s) = scenario {
        add_scenario_inputs(&mut inputs, s);
    }
    inputs
}

/// Adds the files of `--scenario`-like argument `scenario` to `inputs`: the scenario file (not
/// an embedded name) and its map image (not an embedded map).
pub fn add_scenario_inputs(inputs: &mut Inputs, scenario: &Path) {
    let source = ScenarioSource::of(scenario);
    let Some(file) = source.input_file() else {
        return;
    };
    inputs.add(file);
    if let Some(map) = source
        .load_config()
        .ok()
        .and_then(|c| c.world.map)
        .filter(|m| tomslam::scenario::embedded_map_name(m).is_none())
    {
        inputs.add(map);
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
