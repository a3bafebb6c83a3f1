"""tomslam: time-optimal robot motion control in EKF-SLAM, from Python.

The package binds the tomslam Rust library. Each function does what the command-line
subcommand of the same name does, with the same defaults, and returns its files' contents as
Python objects: tables as dicts of NumPy arrays (one entry per CSV column, so
``pandas.DataFrame(table)`` gives the file), JSON files as dicts.

>>> import tomslam
>>> run = tomslam.simulate("corridor", controller="hysteresis", seed=1)
>>> run.summary["reached"]
True

Scenarios: :class:`Scenario` (``Scenario.embedded("corridor")``, ``from_toml``,
``from_file``, ``from_dict``, ``with_changes``). Closed loop: :func:`simulate`. The paper's
pipeline: :func:`collect`, :func:`fit` (a :class:`Model`), :func:`solve` (a
:class:`ControlLaw`), the covariance planner :func:`plan` (a :class:`Plan`), and everything
with its report: :func:`reproduce`; the method at points around a scenario:
:func:`robustness`. Sweeps (controllers × scenario variants × seeds):
:func:`sweep`, serially or one task per run on a ``dask.distributed`` client, over
:func:`sweep_runs`, :func:`sweep_run_one` and :func:`sweep_merge` (:func:`sweep_check_out`
checks an output folder before the runs). Errors raise
:class:`TomslamError` or a subclass with the library's message; ``err.field`` names the
field (``"sensor.fov_deg"``) and ``err.row`` the data row where the library names one. Long
calls release the GIL.
"""

from ._native import (
    ControlLaw,
    ControllerError,
    MissionError,
    Model,
    ModelError,
    Plan,
    PlanError,
    Scenario,
    ScenarioError,
    Simulation,
    SolveError,
    TomslamError,
    __version__,
    collect,
    collect_from_bag,
    fit,
    plan,
    reproduce,
    robustness,
    simulate,
    solve,
    sweep_check_out,
    sweep_manifest,
    sweep_merge,
    sweep_run_one,
    sweep_runs,
    sweep_source,
)
from ._sweep import sweep

# Every tomslam exception has these attributes; the library sets them when it names a field
# or a data row.
TomslamError.field = None
TomslamError.row = None

__all__ = [
    "ControlLaw",
    "ControllerError",
    "MissionError",
    "Model",
    "ModelError",
    "Plan",
    "PlanError",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "SolveError",
    "TomslamError",
    "__version__",
    "collect",
    "collect_from_bag",
    "fit",
    "plan",
    "reproduce",
    "robustness",
    "simulate",
    "solve",
    "sweep",
    "sweep_check_out",
    "sweep_manifest",
    "sweep_merge",
    "sweep_run_one",
    "sweep_runs",
    "sweep_source",
]
