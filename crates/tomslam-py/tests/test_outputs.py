"""Outputs are checked before the work, as the command line checks --out and --mcap
(tomslam::output): an output that is one of the call's input files, or an output folder
holding a file tomslam did not write, is refused with a TomslamError naming the argument,
before any mission runs, and nothing on disk changes."""

import time

import pytest

import tomslam

SWEEP = """\
scenarios = ["scen.toml"]
controllers = ["script:fwd15*4"]
seeds = [1]
"""

# A full reproduction or robustness study of the paper scenario takes minutes; refused before
# the work, the call returns at once.
AT_ONCE_S = 20.0


def snapshot(folder):
    """Every file under `folder` (hidden ones too) with its bytes."""
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture
def inputs(tmp_path):
    """A scenario file and a sweep spec naming it."""
    scenario = tmp_path / "scen.toml"
    scenario.write_text(tomslam.Scenario.embedded("paper").to_toml())
    spec = tmp_path / "spec.toml"
    spec.write_text(SWEEP)
    return scenario, spec


def refused(call, match):
    start = time.monotonic()
    with pytest.raises(tomslam.TomslamError, match=match) as e:
        call()
    assert time.monotonic() - start < AT_ONCE_S, "refused only after the work"
    return e.value


def no_runs(monkeypatch):
    """Makes every sweep run fail the test: a refused sweep must not start one."""

    def boom(*args, **kwargs):
        raise AssertionError("a sweep run started before its output was checked")

    monkeypatch.setattr(tomslam._native, "sweep_run_one", boom)


def test_an_output_equal_to_an_input_file_is_refused_before_the_work(
    inputs, tmp_path, monkeypatch
):
    scenario, spec = inputs
    law = tmp_path / "control_law.csv"
    law.write_text("heading,p,d,action,value\n")
    before = snapshot(tmp_path)
    calls = [
        (lambda: tomslam.reproduce(str(scenario), out=scenario), "out", "scen"),
        (lambda: tomslam.robustness(scenario, out=scenario), "out", "scen"),
        (lambda: tomslam.simulate(scenario, "script:fwd15", mcap=scenario), "mcap", "scen"),
        (lambda: tomslam.simulate(None, "law:%s" % law, mcap=law), "mcap", "control_law"),
    ]
    for call, field, name in calls:
        err = refused(call, r"%s = .*: is the input .*%s\." % (field, name))
        assert err.field == field
    no_runs(monkeypatch)
    # The spec file itself, a scenario file it names, and the folder holding both.
    for out, match in [
        (spec, r"out = .*spec\.toml: is the input"),
        (scenario, r"out = .*scen\.toml: is the input"),
        (tmp_path, r"contains the input"),
    ]:
        err = refused(lambda: tomslam.sweep(spec, out=out), match)
        assert err.field == "out"
        err = refused(lambda: tomslam.sweep_check_out(spec, out), match)
        assert err.field == "out"
    assert snapshot(tmp_path) == before


def test_an_output_folder_holding_a_foreign_file_is_refused_before_the_work(
    inputs, tmp_path, monkeypatch
):
    scenario, spec = inputs
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    before = snapshot(tmp_path)
    no_runs(monkeypatch)
    calls = [
        lambda: tomslam.reproduce(scenario, out=out),
        lambda: tomslam.robustness("paper", out=out),
        lambda: tomslam.sweep(spec, out=out),
        lambda: tomslam.sweep_check_out(spec, out),
    ]
    foreign = r"out = .*out: the folder exists and holds files tomslam did not write \(notes\.txt\)"
    for call in calls:
        err = refused(call, foreign)
        assert err.field == "out"
    assert snapshot(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "scen.toml", "spec.toml"]
