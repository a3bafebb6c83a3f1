"""Every Python example of the README and the guide runs as a user runs it: saved to a file and
run in a fresh ``python`` process, in a scratch folder where ``crates/`` is the repository's.
A block after a line ``<!-- not run: REASON -->`` is skipped."""

import os
import re
import subprocess
import sys

import pytest

from conftest import REPO


def pages():
    yield REPO / "README.md"
    yield from sorted((REPO / "docs" / "src").rglob("*.md"))


def examples():
    found = []
    for page in pages():
        lines = page.read_text().splitlines()
        i = 0
        while i < len(lines):
            if lines[i].strip() == "```python":
                before = [l for l in lines[:i] if l.strip()]
                skipped = bool(before) and before[-1].strip().startswith("<!-- not run:")
                end = lines.index("```", i + 1)
                if not skipped:
                    rel = page.relative_to(REPO)
                    found.append(pytest.param("\n".join(lines[i + 1 : end]) + "\n", id=f"{rel}:{i + 1}"))
                i = end
            i += 1
    return found


EXAMPLES = examples()


def test_the_guide_has_python_examples():
    assert len(EXAMPLES) >= 3
    assert any("LocalCluster" in p.values[0] for p in EXAMPLES)


@pytest.mark.parametrize("code", EXAMPLES)
def test_example_runs_as_a_saved_script(code, tmp_path):
    (tmp_path / "crates").symlink_to(REPO / "crates")
    script = tmp_path / "example.py"
    script.write_text(code)
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    if "savefig(" in code:
        name = re.search(r'savefig\("([^"]+)"\)', code).group(1)
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if "tomslam.sweep(" in code:
        assert (tmp_path / "sweep-out" / "summary.md").is_file()
        assert "Sweep `example`" in done.stdout
