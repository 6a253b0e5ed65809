"""The examples run as a reader would run them, so they cannot rot."""

from __future__ import annotations

import subprocess
import sys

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
