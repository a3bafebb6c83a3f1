"""robustness: writes the command line's folder, returns robustness.json, refuses bad input."""

import pytest

import tomslam

from conftest import read_json


def test_robustness_writes_the_folder_and_returns_its_json(tmp_path):
    out = tmp_path / "rob"
    result = tomslam.robustness("paper", out=out, runs=1, noise=[1.2], geometry=[])
    assert result == read_json(out / "robustness.json")
    assert [p["label"] for p in result["points"]] == ["nominal", "odometry noise ×1.2"]
    for p in result["points"]:
        assert p["law_from_start"] == ("certified_s" in p)
        assert p["heuristic"]["runs"] == 1
    for name in ["robustness.md", "robustness.png", "robustness.svg"]:
        assert (out / name).is_file(), name


def test_the_baselines_add_the_planner_and_the_best_hysteresis_within_delta(tmp_path):
    # The corridor: quick (on `paper` the planner runs its turn-back regime, minutes of CPU).
    out = tmp_path / "rob"
    result = tomslam.robustness(
        "corridor",
        out=out,
        runs=1,
        noise=[],
        geometry=[],
        floor_check=None,
        hysteresis_sweep=True,
        planner=True,
    )
    (point,) = result["points"]
    sweep = point["best_hysteresis"]
    # Four speeds × eight upper × five lower thresholds, each lower under its upper.
    assert sweep["settings"] == 152
    assert 0 <= sweep["within_delta"] <= sweep["settings"]
    if "best" in sweep:
        # Picked on the sweep's training seeds, run again on the point's seed.
        assert sweep["within_delta"] >= 1
        assert sweep["best"]["stats"]["runs"] == 1
        assert sweep["best"]["upper"] <= 0.015
    assert "skipped" not in point["planner"]
    planner = point["planner"]["stats"]
    assert planner["runs"] == 1
    assert planner["rotations_at_start_per_run"] <= planner["rotations_per_run"]
    md = (out / "robustness.md").read_text()
    assert "| settings within δ |" in md
    assert "| DP / planner [95 %] |" in md


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"noise": [0.0]}, "noise"),
        ({"geometry": [float("nan")]}, "geometry"),
        ({"stretch": [20.0]}, "stretch"),
        ({"runs": 0}, "runs"),
        ({"collections": 0}, "collections"),
        ({"w0_quantile": 1.5}, "w0_quantile"),
        ({"floor_check": 0.5}, "floor_check"),
    ],
)
def test_bad_settings_name_their_field_and_write_nothing(tmp_path, kwargs, field):
    out = tmp_path / "rob"
    with pytest.raises(tomslam.TomslamError) as e:
        tomslam.robustness("paper", out=out, **kwargs)
    assert e.value.field == field
    assert not out.exists()
