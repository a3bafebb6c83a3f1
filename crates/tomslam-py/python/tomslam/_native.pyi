"""Type stubs of the tomslam Rust extension (re-exported by the ``tomslam`` package)."""

import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union, final

import numpy as np
import numpy.typing as npt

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
    "sweep_check_out",
    "sweep_manifest",
    "sweep_merge",
    "sweep_run_one",
    "sweep_runs",
    "sweep_source",
]

__version__: str

#: A table: one NumPy array per CSV column, in the file's column order.
_Table = Dict[str, np.ndarray]
_PathLike = Union[str, "os.PathLike[str]"]
_ScenarioLike = Union["Scenario", str, "os.PathLike[str]", None]
_ModelLike = Union["Model", str, "os.PathLike[str]", None]

class TomslamError(Exception):
    """Any error raised by tomslam; the message is the library's."""

    #: The dotted field path the message names (``"sensor.fov_deg"``), if any.
    field: Optional[str]
    #: The 1-based data row the message names, if any.
    row: Optional[int]

class ScenarioError(TomslamError):
    """A scenario that does not parse or validate."""

class ControllerError(TomslamError):
    """A controller spec that does not parse or does not fit the scenario."""

class ModelError(TomslamError):
    """A model that does not parse or validate, or a fit that fails (``row`` names the row)."""

class SolveError(TomslamError):
    """A DP problem or grid the solver cannot accept."""

class PlanError(TomslamError):
    """A planner option the covariance planner cannot accept, or a planner failure."""

class MissionError(TomslamError):
    """A closed-loop run that failed (for example the filter diverged)."""

@final
class Scenario:
    """A validated scenario (world, path, robot, sensor, actions, delta, collect, filter).

    Immutable; compares equal by configuration; pickles.
    """

    @staticmethod
    def embedded(name: str) -> "Scenario":
        """The embedded scenario ``name``: ``"corridor"`` (the paper's corridor), ``"paper"``
        or ``"office"`` (an office floor on an embedded occupancy-grid map)."""
    @staticmethod
    def embedded_names() -> List[str]:
        """The names of the embedded scenarios."""
    @staticmethod
    def from_toml(text: str) -> "Scenario":
        """Parses and validates TOML text (the format of ``tomslam scenario show``)."""
    @staticmethod
    def from_file(path: _PathLike) -> "Scenario":
        """Reads, parses and validates a scenario TOML file."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Scenario":
        """Validates a dict of the TOML tables; omitted fields take the corridor's values."""
    def to_toml(self) -> str:
        """The scenario as TOML text."""
    def to_dict(self) -> Dict[str, Any]:
        """The scenario as a dict of its TOML tables, every field filled in."""
    def with_changes(self, changes: Mapping[str, Any]) -> "Scenario":
        """A new scenario with nested or dotted-key changes applied, validated."""
    @property
    def name(self) -> str:
        """The scenario's name."""
    @property
    def action_names(self) -> List[str]:
        """The action names, in order."""
    @property
    def delta(self) -> float:
        """The error-bound limit delta."""
    @property
    def d0_m(self) -> float:
        """The path length from the start to the destination (m)."""
    @property
    def beacon_count(self) -> int:
        """The number of beacons."""

@final
class Simulation:
    """One closed-loop mission: ``steps``, ``scans`` (tables) and ``summary`` (dict)."""

    #: Per decision step, the columns of ``steps.csv``.
    steps: _Table
    #: Per scan, the columns of ``scans.csv`` (``mean_nis`` NaN where the cell is empty).
    scans: _Table
    #: ``summary.json``.
    summary: Dict[str, Any]
    @property
    def reached(self) -> bool:
        """Whether the destination was reached."""
    @property
    def time_s(self) -> float:
        """Mission time (s)."""
    def save(self, out: _PathLike) -> List[str]:
        """Writes the folder of ``tomslam simulate --out``; returns the files."""

@final
class Model:
    """An error-growth model ``p_{k+1} = f_i(p_k)`` per action, with ``w0``."""

    @staticmethod
    def paper() -> "Model":
        """The paper's published model (Section IV-A)."""
    @staticmethod
    def from_json(text: str) -> "Model":
        """Parses and validates model JSON (as ``tomslam fit`` writes)."""
    @staticmethod
    def from_file(path: _PathLike) -> "Model":
        """Reads a model JSON file."""
    def to_json(self) -> str:
        """The model as pretty JSON."""
    def to_dict(self) -> Dict[str, Any]:
        """The model as a dict (the JSON's structure)."""
    def save(self, path: _PathLike) -> None:
        """Writes the model JSON to ``path``."""
    def next_p(self, action: str, p: float) -> float:
        """``f_i(p)``: the model's next error bound after ``action`` from ``p``."""
    @property
    def action_names(self) -> List[str]:
        """The action names, in model order."""
    @property
    def coefficients(self) -> _Table:
        """Per action: action, kind, alpha, beta, p_floor (NaN unless a power law), w0, w1."""
    @property
    def w0(self) -> List[Tuple[str, float]]:
        """``(action, w0)`` per action."""
    @property
    def fit_report(self) -> Optional[Dict[str, Any]]:
        """The fit report (``<stem>.fit.json``) for a fitted model, else None."""

@final
class ControlLaw:
    """A DP control law and value function on a grid per heading."""

    @property
    def headings(self) -> List[str]:
        """``["toward_goal", "toward_start"]``."""
    @property
    def action_names(self) -> List[str]:
        """The names that ``action`` indexes."""
    @property
    def p_grid(self) -> Dict[str, npt.NDArray[np.float64]]:
        """The p nodes per heading."""
    @property
    def d_grid(self) -> npt.NDArray[np.float64]:
        """The d nodes (m)."""
    @property
    def value(self) -> Dict[str, npt.NDArray[np.float64]]:
        """V (s) per heading, ``[i_p, j_d]``; inf where no law."""
    @property
    def action(self) -> Dict[str, npt.NDArray[np.int64]]:
        """Action index per heading, ``[i_p, j_d]``; -1 where no law."""
    @property
    def table(self) -> _Table:
        """The columns of ``control_law.csv``: heading, p, d, action, value."""
    @property
    def summary(self) -> Dict[str, Any]:
        """``summary.json`` of ``tomslam solve``."""
    def lookup(self, p: float, d_m: float, heading: str = "toward_goal") -> Optional[str]:
        """The action name at a continuous state, or None."""
    def to_csv(self) -> str:
        """``control_law.csv`` as text."""
    def save(self, out: _PathLike) -> List[str]:
        """Writes the folder of ``tomslam solve --out``; returns the files."""

@final
class Plan:
    """The open-loop covariance plan from the start, with the p SLAM realised for it."""

    #: The columns of ``plan.csv``.
    steps: _Table
    #: ``plan.json``.
    summary: Dict[str, Any]
    @property
    def outcome(self) -> str:
        """``"optimal"``, ``"budget"``, ``"infeasible"`` or ``"heuristic"``."""
    @property
    def actions(self) -> List[str]:
        """The planned action names."""
    @property
    def duration_s(self) -> Optional[float]:
        """The plan's duration (s)."""
    @property
    def lower_bound_s(self) -> float:
        """The proved lower bound on the optimal duration (s)."""
    @property
    def script(self) -> Optional[str]:
        """The plan as a ``script:...`` controller spec."""
    def save(self, out: _PathLike) -> List[str]:
        """Writes the folder of ``tomslam plan --out``; returns the files."""

def simulate(
    scenario: _ScenarioLike = None,
    controller: Union[str, ControlLaw] = "hysteresis",
    *,
    seed: int = 1,
    force: bool = False,
    filter_noise_scale: float = 1.0,
    filter_sensor_noise_scale: float = 1.0,
    truth_noise_scale: float = 1.0,
    mcap: Optional[_PathLike] = None,
    bag: Optional[_PathLike] = None,
) -> Simulation:
    """One closed-loop mission, as ``tomslam simulate`` (``mcap``: also write the MCAP
    recording, as ``--mcap FILE``; ``bag``: the ROS 2 bag, as ``--bag FILE``)."""

def collect(scenario: _ScenarioLike = None, *, seed: int = 1) -> _Table:
    """The data-collection protocol's transitions, as ``tomslam collect``'s CSV columns."""

def collect_from_bag(
    bag: _PathLike,
    scenario: _ScenarioLike = None,
    *,
    pose_topic: str = "/pose",
    pose_type: Optional[str] = None,
    cmd_topic: str = "/cmd_vel",
    action_topic: Optional[str] = None,
    speed_tolerance: float = 0.05,
    stamp_tolerance: float = 0.05,
    distance: Optional[str] = None,
) -> _Table:
    """A ROS 2 bag's transitions, as ``tomslam collect --from-bag``'s CSV columns."""

def fit(
    data: Union[_Table, Simulation, _PathLike],
    *,
    base: _ModelLike = None,
    p_floor: float = 0.0005,
    w0_quantile: Optional[float] = None,
    weighting: str = "uniform",
    floor: str = "paper",
    bound: str = "constant",
) -> Model:
    """Levenberg–Marquardt fit per action, as ``tomslam fit``; ``weighting``, ``floor`` and
    ``bound`` are the choices of a scenario's ``[fit]``."""

def solve(
    model: _ModelLike = None,
    *,
    solver: str = "certified",
    n_p: Optional[int] = None,
    n_d: Optional[int] = None,
    delta: Optional[float] = None,
    d0: Optional[float] = None,
    p0: Optional[float] = None,
    epsilon: float = 0.1,
    beyond_start: str = "clamp",
    exact: bool = False,
) -> ControlLaw:
    """The minimal-time DP, as ``tomslam solve``."""

def plan(
    scenario: _ScenarioLike = None,
    *,
    margin: float = 0.0003,
    map: str = "scenario",
    budget: int = 1500,
    search: str = "auto",
    particles: int = 8,
    runs: int = 20,
    seed: int = 1,
) -> Plan:
    """The open-loop covariance plan, as ``tomslam plan``."""

def reproduce(
    scenario: _ScenarioLike = None,
    *,
    out: _PathLike = "reproduce-out",
    seed: int = 1,
    quick: bool = False,
    runs: Optional[int] = None,
) -> Dict[str, Any]:
    """The paper end to end with its report, as ``tomslam reproduce`` (default scenario:
    ``paper``); returns results.json."""

def robustness(
    scenario: _ScenarioLike = None,
    *,
    out: _PathLike = "robustness-out",
    runs: int = 40,
    seed: int = 1,
    noise: Optional[List[float]] = None,
    geometry: Optional[List[float]] = None,
    stretch: Optional[List[float]] = None,
    w0_quantile: Optional[float] = None,
    floor_check: Optional[float] = 0.0001,
    collections: int = 1,
    hysteresis_sweep: bool = False,
    planner: bool = False,
    standing_start: int = 2,
) -> Dict[str, Any]:
    """The paper's whole method at points around a scenario (default: ``paper``), as
    ``tomslam robustness``; returns robustness.json. ``geometry`` respaces the beacons over
    the same stretch of corridor (and scales the width); ``stretch`` also stretches the beacon
    row about the start, which moves its end. ``hysteresis_sweep`` also runs the
    hysteresis sweep at every point and reports its fastest setting within delta
    (``best_hysteresis``); ``planner`` also runs the covariance planner at every point
    (``planner``; ``planner["skipped"]`` says why where its search finds no plan from the
    start); ``standing_start`` runs each point's DP law after that many rotations on
    the spot at the start (``dp_standing_start``; 0: not)."""

#: A sweep spec: TOML text (a string with a line break) or the path of a spec file.
_SweepSpecLike = Union[str, "os.PathLike[str]"]

def sweep_source(
    spec: _SweepSpecLike, base_dir: Optional[_PathLike] = None
) -> Tuple[str, Path]:
    """The spec as self-contained TOML text and the absolute folder of its relative files."""

def sweep_manifest(
    spec: _SweepSpecLike, base_dir: Optional[_PathLike] = None
) -> Dict[str, Any]:
    """The sweep's manifest (name, fingerprint, scenarios, grid, controllers, seeds)."""

def sweep_runs(
    spec: _SweepSpecLike, base_dir: Optional[_PathLike] = None
) -> List[Dict[str, Any]]:
    """Every run's key, in the sweep's fixed order."""

def sweep_run_one(
    spec: _SweepSpecLike, key: Mapping[str, Any], base_dir: Optional[_PathLike] = None
) -> Dict[str, Any]:
    """Runs one run of the sweep (GIL released) and returns its record."""

def sweep_check_out(
    spec: _SweepSpecLike, out: _PathLike, *, base_dir: Optional[_PathLike] = None
) -> None:
    """Checks, before any run, that the merged result may be written into ``out`` (as
    ``tomslam sweep`` checks ``--out``); raises ``TomslamError`` naming ``out``."""

def sweep_merge(
    manifest_or_spec: Union[Mapping[str, Any], _SweepSpecLike],
    records: List[Dict[str, Any]],
    out: Optional[_PathLike] = None,
    *,
    base_dir: Optional[_PathLike] = None,
) -> Dict[str, Any]:
    """Merges run records; with ``out``, writes the folder ``tomslam sweep`` writes."""
