"""Sweeps from Python: run serially, on a Dask cluster of worker processes, and by the
command line in two shards merged; all three folders have the same bytes. Bad specs, keys
and record sets raise TomslamError with the library's message."""

import os
import pickle

import pytest

import tomslam

# No `name`: the sweep is named after the file's stem, as `tomslam sweep FILE` names it (the
# name is part of the fingerprint, so a mismatch would show in runs.json).
SPEC = """\
scenarios = ["corridor"]
controllers = ["hysteresis", "script:fwd15*4"]
seeds = [1, 2]
[grid]
"robot.sigma_v_per_speed" = [0.10, 0.16]
"mission.time_limit_s" = [120]
"""


@pytest.fixture
def spec_file(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    return path


def folder_bytes(path):
    files = {p.name: p.read_bytes() for p in path.iterdir()}
    assert files, f"{path} is empty"
    return files


def assert_same_folders(a, b):
    fa, fb = folder_bytes(a), folder_bytes(b)
    assert sorted(fa) == sorted(fb)
    for name in fa:
        assert fa[name] == fb[name], f"{name} differs between {a} and {b}"


def check_result(result, spec_file):
    keys = tomslam.sweep_runs(spec_file)
    assert len(keys) == 8  # 2 grid values x 2 controllers x 2 seeds
    assert [r["key"] for r in result["records"]] == keys
    assert result["manifest"]["name"] == "tiny"
    assert result["manifest"] == tomslam.sweep_manifest(spec_file)
    assert len(result["summary"]) == 4  # variants x controllers
    assert "hysteresis" in result["summary_md"]
    assert {p.name if hasattr(p, "name") else p for p in result["files"]} >= {
        "runs.csv",
        "runs.json",
        "summary.md",
    }


def test_serial_dask_and_cli_shards_give_the_same_bytes(spec_file, tmp_path, cli):
    serial = tomslam.sweep(spec_file, out=tmp_path / "serial")
    check_result(serial, spec_file)

    from dask.distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
    ) as cluster, Client(cluster) as client:
        on_dask = tomslam.sweep(spec_file, client=client, out=tmp_path / "dask")
        # Two worker processes, not this one.
        pids = set(client.run(os.getpid).values())
        assert len(pids) == 2 and os.getpid() not in pids
    assert on_dask["records"] == serial["records"]

    for i in range(2):
        cli("sweep", spec_file, "--shard", f"{i}/2", "--out", tmp_path / f"shard{i}")
    cli("sweep", "merge", tmp_path / "shard0", tmp_path / "shard1", "--out", tmp_path / "cli")

    assert_same_folders(tmp_path / "serial", tmp_path / "cli")
    assert_same_folders(tmp_path / "dask", tmp_path / "cli")


def test_runs_from_text_and_records_in_any_order_merge_the_same(spec_file, tmp_path):
    text, base = tomslam.sweep_source(spec_file)
    assert text.startswith('name = "tiny"\n')
    keys = tomslam.sweep_runs(text, base)
    # Keys and records are plain data: they pickle, as tasks of any engine must.
    records = [
        pickle.loads(pickle.dumps(tomslam.sweep_run_one(text, k, base)))
        for k in reversed(keys)
    ]
    assert records[0]["key"] == keys[-1]
    assert len({r["run_id"] for r in records}) == 8
    merged = tomslam.sweep_merge(tomslam.sweep_manifest(text, base), records)
    assert merged["files"] is None
    assert [r["key"] for r in merged["records"]] == keys
    # The spec may stand for its manifest.
    again = tomslam.sweep_merge(spec_file, records[::2] + records[1::2])
    assert again["records"] == merged["records"]
    # The same key gives the same record.
    assert tomslam.sweep_run_one(spec_file, keys[3]) == merged["records"][3]


def test_bad_specs_keys_and_record_sets_raise_the_library_message(spec_file):
    with pytest.raises(tomslam.TomslamError, match="seeds"):
        tomslam.sweep_runs(SPEC.replace("seeds = [1, 2]", "seeds = []"))
    with pytest.raises(tomslam.ScenarioError, match="sigma_v_per_speed"):
        tomslam.sweep_runs(SPEC.replace("0.16", "-1.0"))
    with pytest.raises(tomslam.TomslamError, match="cannot read sweep spec"):
        tomslam.sweep_runs(spec_file.with_name("missing.toml"))
    keys = tomslam.sweep_runs(spec_file)
    with pytest.raises(tomslam.TomslamError, match="is not a run of this sweep"):
        tomslam.sweep_run_one(spec_file, dict(keys[0], seed=99))
    with pytest.raises(tomslam.TomslamError, match="invalid run key"):
        tomslam.sweep_run_one(spec_file, {"scenario": "corridor"})
    record = tomslam.sweep_run_one(spec_file, keys[0])
    with pytest.raises(tomslam.TomslamError, match="7 of 8 runs are missing"):
        tomslam.sweep_merge(spec_file, [record])
    with pytest.raises(tomslam.TomslamError, match="more than once"):
        tomslam.sweep_merge(spec_file, [record, record])
    foreign = dict(record, fingerprint="0" * 64)
    with pytest.raises(tomslam.TomslamError, match="belongs to another sweep"):
        tomslam.sweep_merge(spec_file, [foreign])
