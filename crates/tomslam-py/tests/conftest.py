"""Shared fixtures: the command-line tool to compare against, and CSV reading."""

import csv
import json
import os
import shlex
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]

# A data-collection protocol small enough for a test (the corridor's takes seconds).
SMALL_COLLECT = {
    "collect": {"seeds_per_pair": 1, "steps_per_run": 40, "boost_fractions": [0.0]}
}


def _cli_command():
    """The tomslam binary: $TOMSLAM_BIN (set by .ci/run), else `cargo run`."""
    exe = os.environ.get("TOMSLAM_BIN")
    if exe:
        return shlex.split(exe)
    return ["cargo", "run", "-q", "--locked", "-p", "tomslam-cli", "--"]


@pytest.fixture(scope="session")
def cli():
    """Runs `tomslam ARGS...` from the repository root; returns its stdout."""
    base = _cli_command()

    def run(*args):
        done = subprocess.run(
            base + [str(a) for a in args],
            cwd=REPO,
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


def read_csv(path):
    """A CSV file as a dict of column -> list of cell texts."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [r[i] for r in body] for i, name in enumerate(header)}


def assert_table_equals_csv(table, path):
    """Every column of `table` equals the CSV file's, exactly (numbers are written in
    shortest round-trip form, so parsing the text gives the same float)."""
    want = read_csv(path)
    assert list(table) == list(want), "columns differ"
    for name, cells in want.items():
        got = table[name]
        assert len(got) == len(cells), name
        if got.dtype.kind in "fi":
            expect = np.array([float(c) if c != "" else np.nan for c in cells])
            np.testing.assert_array_equal(got, expect, err_msg=name)
        else:
            assert list(got) == cells, name


def read_json(path):
    with open(path) as f:
        return json.load(f)
