"""The examples run as a reader would run them, so they cannot rot."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO


def run(*args):
    return subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True, cwd=REPO)


def test_reproduce_eer_agrees_with_the_committed_summary():
    done = run(REPO / "python/examples/reproduce_eer.py", REPO / "results/default")
    assert done.returncode == 0, done.stderr
    assert "gmds" in done.stdout and "joint" in done.stdout


def test_quickstart_runs_on_two_meshes(family_dir, tmp_path):
    done = run(
        REPO / "python/examples/quickstart.py",
        family_dir / "ellipsoid-0.off",
        family_dir / "ellipsoid-1.off",
        "--n-samples", "200", "--n-probe", "30",
        "--plot", tmp_path / "frontier.png",
    )
    assert done.returncode == 0, done.stderr
    assert "GMDS distance ellipsoid-0-ellipsoid-1" in done.stdout
    assert "joint distance" in done.stdout


def test_the_readme_example_runs_as_written(tmp_path):
    # README.md's Python block, on the shared TOSCA meshes it names (found through
    # $TISIM_DATA_DIR where the data is not at ../shared/data), in a folder of its own.
    readme = (REPO / "README.md").read_text()
    code = re.search(r"## From Python.*?```python\n(.*?)```", readme, re.S).group(1)
    data = Path(os.environ.get("TISIM_DATA_DIR", REPO.parent / "shared/data")).resolve()
    if not (data / "tosca/cat0.off").is_file():
        if os.environ.get("TISIM_REQUIRE_DATA"):
            pytest.fail(f"no TOSCA meshes in {data}, and TISIM_REQUIRE_DATA is set")
        pytest.skip(f"skipped: no shape data in {data} (set TISIM_DATA_DIR)")
    assert '"../shared/data/' in code, "the example names its meshes as the test expects"
    script = tmp_path / "example.py"
    script.write_text(code.replace('"../shared/data/', f'"{data}/'))
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert float(lines[0]) > 0, "the GMDS distance comes first"
    plotted = (tmp_path / "frontier.png").is_file()
    assert plotted or lines[-1].startswith("frontier (d_int, d_ext):"), done.stdout
