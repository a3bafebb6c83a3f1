"""The type stubs editors read (_native.pyi) match the extension: every name, class,
method and signature (mypy's stubtest)."""

import subprocess
import sys


def test_stubs_match_the_extension():
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "--ignore-disjoint-bases", "tomslam._native"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
