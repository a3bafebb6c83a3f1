"""collect, fit, solve and plan: the same data and results as the command line."""

import json

import numpy as np
import pytest
import tomslam

from conftest import SMALL_COLLECT, assert_table_equals_csv, read_csv, read_json


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """The corridor with a small collection protocol, and its TOML file for the CLI."""
    s = tomslam.Scenario.embedded("corridor").with_changes(SMALL_COLLECT)
    f = tmp_path_factory.mktemp("scenario") / "small.toml"
    f.write_text(s.to_toml())
    return s, f


@pytest.fixture(scope="module")
def collected(cli, small, tmp_path_factory):
    s, f = small
    csv_path = tmp_path_factory.mktemp("collect") / "data.csv"
    cli("collect", "--scenario", f, "--seed", 5, "--out", csv_path)
    return tomslam.collect(s, seed=5), csv_path


def test_collect_equals_cli(collected):
    data, csv_path = collected
    assert list(data) == [
        "action", "p_k", "p_k1", "d_k", "heading", "run", "seed", "step", "d_min_m"
    ]
    assert len(data["p_k"]) > 100
    assert_table_equals_csv(data, csv_path)


def test_fit_equals_cli_and_round_trips(cli, collected, tmp_path):
    data, csv_path = collected
    out = tmp_path / "model.json"
    cli("fit", csv_path, "--w0-quantile", 0.5, "--out", out)
    from_dict = tomslam.fit(data, w0_quantile=0.5)
    from_file = tomslam.fit(csv_path, w0_quantile=0.5)
    want = tomslam.Model.from_file(out)
    assert from_dict == from_file == want
    assert from_dict.to_json() == out.read_text()
    assert from_dict.fit_report == read_json(tmp_path / "model.fit.json")
    # JSON and pickle round trips.
    assert tomslam.Model.from_json(from_dict.to_json()) == from_dict
    import pickle

    assert pickle.loads(pickle.dumps(from_dict)) == from_dict
    c = from_dict.coefficients
    assert list(c["action"]) == from_dict.action_names
    i = from_dict.action_names.index("fwd10")
    p = 0.004
    assert from_dict.next_p("fwd10", p) == pytest.approx(p + c["alpha"][i] * p ** c["beta"][i])
    assert dict(from_dict.w0)["fwd10"] == c["w0"][i]
    assert c["w1"][i] == 0.0


def test_fit_choices_equal_cli(cli, collected, tmp_path):
    """The `[fit]` choices by their TOML names, as the CLI's flags give them."""
    data, csv_path = collected
    out = tmp_path / "margin.json"
    cli("fit", csv_path, "--w0-quantile", 0.9, "--weighting", "relative",
        "--continuous-floor", "--forward-margin", "--out", out)
    got = tomslam.fit(data, w0_quantile=0.9, weighting="relative", floor="continuous",
                      bound="forward_margin")
    assert got == tomslam.Model.from_file(out)
    assert '"floor": "continuous"' in got.to_json() and '"margin"' in got.to_json()
    margins = [a.get("margin", 0.0) for a in json.loads(got.to_json())["actions"]]
    assert [m > 0 for m in margins] == [n.startswith("fwd") for n in got.action_names]
    for option, value in [("weighting", "heavy"), ("floor", "soft"), ("bound", "big")]:
        with pytest.raises(ValueError, match=option):
            tomslam.fit(data, **{option: value})


def test_fit_on_simulation_steps_equals_cli(cli, tmp_path):
    cli("simulate", "--seed", 4, "--out", tmp_path / "run")
    cli("fit", tmp_path / "run" / "steps.csv", "--out", tmp_path / "m.json")
    run = tomslam.simulate(seed=4)
    want = (tmp_path / "m.json").read_text()
    assert tomslam.fit(run).to_json() == want
    assert tomslam.fit(run.steps).to_json() == want


def test_fit_errors_name_the_row(collected):
    data, _ = collected
    bad = {k: v.copy() for k, v in data.items()}
    bad["p_k"][2] = np.nan
    with pytest.raises(tomslam.ModelError) as e:
        tomslam.fit(bad)
    assert e.value.row == 3
    assert "row 3" in str(e.value)
    bad = {k: v.copy() for k, v in data.items()}
    bad["action"] = bad["action"].astype(object)
    bad["action"][0] = "teleport"
    with pytest.raises(tomslam.ModelError) as e:
        tomslam.fit(bad)
    assert e.value.row == 1 and "teleport" in str(e.value)
    with pytest.raises(tomslam.ModelError, match="columns"):
        tomslam.fit({"x": [1.0, 2.0]})
    with pytest.raises(tomslam.ModelError, match="equal length"):
        tomslam.fit({"action": ["fwd5"], "p_k": [0.001, 0.002], "p_k1": [0.002]})
    with pytest.raises(tomslam.ModelError, match="model JSON"):
        tomslam.Model.from_json("{}")


def test_solve_equals_cli_and_law_runs_in_slam(cli, tmp_path):
    out = tmp_path / "law"
    cli("solve", "--np", 120, "--out", out)
    law = tomslam.solve("paper", n_p=120)
    assert_table_equals_csv(law.table, out / "control_law.csv")
    assert law.to_csv() == (out / "control_law.csv").read_text()
    want = read_json(out / "summary.json")
    got = law.summary
    for timing in ["solve_time_s"]:
        del want[timing], got[timing]
    assert got == want
    # The arrays with their axes are the same table.
    t = law.table
    h = "toward_goal"
    rows = t["heading"] == h
    n_p, n_d = len(law.p_grid[h]), len(law.d_grid)
    assert law.value[h].shape == (n_p, n_d)
    np.testing.assert_array_equal(law.value[h].ravel(), t["value"][rows])
    np.testing.assert_array_equal(np.repeat(law.p_grid[h], n_d), t["p"][rows])
    names = np.array([""] + law.action_names)
    assert list(names[law.action[h].ravel() + 1]) == list(t["action"][rows])
    assert law.lookup(0.0, 26.0) == want["rollout_actions"][0]
    # The same law inside SLAM: a ControlLaw object and the CLI's law:FILE agree.
    spec = "law:%s" % (out / "control_law.csv")
    cli("simulate", "--controller", spec, "--seed", 2, "--out", tmp_path / "sim")
    run = tomslam.simulate(controller=law, seed=2)
    assert_table_equals_csv(run.steps, tmp_path / "sim" / "steps.csv")
    files = law.save(tmp_path / "py")
    assert {p.rsplit("/", 1)[-1] for p in map(str, files)} >= {"control_law.csv", "value.png"}


def test_solve_errors():
    with pytest.raises(tomslam.SolveError):
        tomslam.solve(p0=1.0)
    with pytest.raises(tomslam.SolveError) as e:
        tomslam.solve(solver="magic")
    assert e.value.field == "solver"
    law = tomslam.solve(solver="paper", n_p=40, n_d=40)
    assert law.summary["solver"] == "paper"
    assert law.value["toward_goal"].shape[1] == 40


def test_plan_equals_cli(cli, tmp_path):
    out = tmp_path / "plan"
    cli("plan", "--budget", 200, "--runs", 2, "--seed", 3, "--margin", 0.0005, "--out", out)
    p = tomslam.plan(budget=200, runs=2, seed=3, margin=0.0005)
    assert_table_equals_csv(p.steps, out / "plan.csv")
    want = read_json(out / "plan.json")
    got = p.summary
    del want["planning_wall_time_s"], got["planning_wall_time_s"]
    assert got == want
    assert p.outcome == want["outcome"] and p.actions == want["actions"]
    assert p.script == "script:" + ",".join(p.actions)
    with pytest.raises(tomslam.PlanError) as e:
        tomslam.plan(margin=1.0, runs=1)
    assert e.value.field == "margin"


def test_sampled_plan_equals_cli(cli, tmp_path):
    out = tmp_path / "plan"
    cli("plan", "--scenario", "paper", "--particles", 2, "--runs", 2, "--out", out)
    p = tomslam.plan("paper", particles=2, runs=2)
    assert p.outcome == "sampled"
    assert_table_equals_csv(p.steps, out / "plan.csv")
    want = read_json(out / "plan.json")
    got = p.summary
    del want["planning_wall_time_s"], got["planning_wall_time_s"]
    assert got == want
    with pytest.raises(tomslam.PlanError) as e:
        tomslam.plan("paper", search="sampled", particles=0, runs=1)
    assert e.value.field == "particles"
