"""The same operation through the command line and through Python writes the same output
folder, byte for byte: one library writes both (wall times in the JSON summaries aside)."""

from conftest import read_json
import tomslam


def assert_same_folder(cli_dir, py_dir, timings=None):
    """Every file of the two folders (the manifest too) has the same bytes; in the JSON files
    of `timings`, every field but the listed wall times is equal."""
    timings = timings or {}
    names = sorted(p.name for p in cli_dir.iterdir())
    assert names == sorted(p.name for p in py_dir.iterdir())
    for name in names:
        if name in timings:
            want, got = read_json(cli_dir / name), read_json(py_dir / name)
            for key in timings[name]:
                del want[key], got[key]
            assert got == want, name
        else:
            assert (cli_dir / name).read_bytes() == (py_dir / name).read_bytes(), name


def test_simulate_folder_is_the_cli_folder(cli, tmp_path):
    cli("simulate", "--seed", 4, "--out", tmp_path / "cli")
    tomslam.simulate(seed=4).save(tmp_path / "py")
    assert_same_folder(tmp_path / "cli", tmp_path / "py")


def test_solve_folder_is_the_cli_folder(cli, tmp_path):
    cli("solve", "--np", 120, "--out", tmp_path / "cli")
    tomslam.solve("paper", n_p=120).save(tmp_path / "py")
    assert_same_folder(
        tmp_path / "cli", tmp_path / "py", {"summary.json": ["solve_time_s"]}
    )


def test_plan_folder_is_the_cli_folder(cli, tmp_path):
    cli("plan", "--budget", 200, "--runs", 2, "--seed", 3, "--out", tmp_path / "cli")
    tomslam.plan(budget=200, runs=2, seed=3).save(tmp_path / "py")
    assert_same_folder(
        tmp_path / "cli", tmp_path / "py", {"plan.json": ["planning_wall_time_s"]}
    )


def test_options_are_refused_alike(cli, tmp_path):
    """One check in the library: the same value is refused by both, each naming the option
    in its own spelling."""
    import subprocess

    import pytest

    with pytest.raises(tomslam.TomslamError) as e:
        tomslam.robustness("corridor", out=tmp_path / "py", floor_check=0.5)
    assert e.value.field == "floor_check"
    assert str(e.value).startswith("floor_check = 0.5: give a floor p between 0 and δ")
    from conftest import _cli_command, REPO

    done = subprocess.run(
        _cli_command()
        + ["robustness", "--scenario", "corridor", "--floor-check", "0.5", "--out",
           str(tmp_path / "cli")],
        cwd=REPO, capture_output=True, text=True,
    )
    assert done.returncode != 0
    assert "--floor-check 0.5: give a floor p between 0 and δ" in done.stderr
