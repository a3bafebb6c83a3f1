"""simulate: the arrays equal the command line's CSV files for the same seed."""

import pytest
import tomslam

from conftest import assert_table_equals_csv, read_csv, read_json


@pytest.mark.parametrize(
    "controller, seed",
    [("hysteresis", 3), ("script:fwd15*6,rotate,back10*2,rotate,fwd10*4", 7)],
)
def test_simulate_equals_cli(cli, tmp_path, controller, seed):
    out = tmp_path / "cli"
    cli("simulate", "--controller", controller, "--seed", seed, "--out", out)
    run = tomslam.simulate("corridor", controller=controller, seed=seed)
    assert_table_equals_csv(run.steps, out / "steps.csv")
    assert_table_equals_csv(run.scans, out / "scans.csv")
    assert run.summary == read_json(out / "summary.json")
    assert run.reached == run.summary["reached"]
    assert run.time_s == run.summary["time_s"]
    assert "seed %d" % seed in repr(run)


def test_save_writes_the_cli_folder(cli, tmp_path):
    cli("simulate", "--seed", 2, "--out", tmp_path / "cli")
    run = tomslam.simulate(seed=2)
    files = run.save(tmp_path / "py")
    names = sorted(p.name for p in map(__import__("pathlib").Path, files))
    assert names == sorted(
        ["steps.csv", "scans.csv", "summary.json", "map.png", "map.svg",
         "pose_error.png", "pose_error.svg"]
    )
    for name in ["steps.csv", "scans.csv", "summary.json"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    # A folder of someone else's files is refused, and left alone.
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(tomslam.TomslamError, match="did not write"):
        run.save(other)
    assert (other / "notes.txt").read_text() == "mine"


def test_noise_free_world_and_scales():
    run = tomslam.simulate(controller="script:fwd15*3", truth_noise_scale=0.0)
    s = run.steps
    assert (s["true_x_m"] == s["est_x_m"]).all()
    with pytest.raises(tomslam.TomslamError) as e:
        tomslam.simulate(filter_noise_scale=-1.0)
    assert e.value.field == "filter_noise_scale"


@pytest.mark.parametrize(
    "spec, match",
    [
        ("hover", "unknown controller"),
        ("script:fly*3", "fly"),
        ("hysteresis:0.1,0.001,0.01", "LOWER"),
        ("law:/nonexistent/control_law.csv", "nonexistent"),
    ],
)
def test_bad_controller_raises_controller_error(spec, match):
    with pytest.raises(tomslam.ControllerError, match=match):
        tomslam.simulate(controller=spec)


def test_scenario_arguments(tmp_path):
    s = tomslam.Scenario.embedded("corridor")
    f = tmp_path / "s.toml"
    f.write_text(s.to_toml())
    a = tomslam.simulate(s, "script:fwd10*2").steps["p"]
    for arg in [None, "corridor", f, str(f)]:
        assert (tomslam.simulate(arg, "script:fwd10*2").steps["p"] == a).all()
    with pytest.raises(TypeError):
        tomslam.simulate(42)
