"""reproduce: writes the command line's folder and returns results.json."""

import tomslam

from conftest import SMALL_COLLECT, read_json


def test_reproduce_writes_the_folder_and_returns_results(tmp_path):
    s = tomslam.Scenario.embedded("corridor").with_changes(SMALL_COLLECT)
    out = tmp_path / "rep"
    results = tomslam.reproduce(s, out=out, seed=2, quick=True, runs=1)
    assert results == read_json(out / "results.json")
    assert results["config"]["seed"] == 2 and results["config"]["runs"] == 1
    for name in ["report.html", "report.md", "model.json", "data.csv", "map.png"]:
        assert (out / name).is_file(), name
    assert not list(tmp_path.glob(".rep.partial-*"))
