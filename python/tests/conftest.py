"""Shapes for the tests, made here with numpy: no data download, and small enough that every
method runs on them in seconds."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


def icosphere(level: int):
    """A unit sphere: the icosahedron subdivided `level` times, vertices on the sphere."""
    t = (1 + 5**0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    vertices = [np.array(p, float) / np.linalg.norm(p) for p in v]
    faces = f
    for _ in range(level):
        midpoint = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = vertices[a] + vertices[b]
                vertices.append(m / np.linalg.norm(m))
                midpoint[key] = len(vertices) - 1
            return midpoint[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    return np.array(vertices), np.array(faces, dtype=np.int64)


def write_off(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    lines = ["OFF", f"{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(repr(float(x)) for x in p) for p in vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in t) for t in faces]
    path.write_text("\n".join(lines) + "\n")


def family(level: int = 3):
    """Two classes of two shapes each: ellipsoids (long along x) and peanuts (a waist), each
    pose a different bend; names are `CLASS-POSE`, so the runner reads the classes from them."""
    sphere, faces = icosphere(level)
    x, y, z = sphere.T
    shapes = {}
    for pose, bend in enumerate([0.0, 0.35]):
        ellipsoid = np.c_[2.0 * x, 0.8 * y, 0.6 * z]
        waist = 1 - 0.45 * np.exp(-(x / 0.35) ** 2)
        peanut = np.c_[1.8 * x, 0.9 * y * waist, 0.9 * z * waist]
        for name, v in [("ellipsoid", ellipsoid), ("peanut", peanut)]:
            bent = v.copy()
            bent[:, 1] += bend * v[:, 0] ** 2  # bending: lengths along the surface nearly kept
            shapes[f"{name}-{pose}"] = (bent, faces)
    return shapes


@pytest.fixture(scope="session")
def sphere():
    return icosphere(4)


@pytest.fixture(scope="session")
def family_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("family")
    for name, (v, f) in family().items():
        write_off(folder / f"{name}.off", v, f)
    return folder


# The methods of the comparison with the runner, small: 200-point sample meshes, 30-point probes.
METHODS = {
    "gmds": dict(n_samples=200, n_probe=30),
    "icp": dict(n_samples=200),
    "joint": dict(n_samples=200, n_probe=30, init=["icp"], lambdas=[0.1, 1.0, 10.0]),
    "shape-dna": dict(n_eigenvalues=10),
    "d2": dict(n_samples=512, n_pairs=16384),
}


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(v)


@pytest.fixture(scope="session")
def family_config(family_dir, tmp_path_factory):
    """A config of the family's four shapes and METHODS, at unit area."""
    lines = [
        'name = "family"',
        "seed = 1",
        f'data_dir = "{family_dir}"',
        "[dataset]",
        'kind = "files"',
        "[[dataset.sources]]",
        'glob = "*.off"',
        "[preprocess]",
        'scale = "unit-area"',
    ]
    for kind, keys in METHODS.items():
        lines += ["[[methods]]", f'kind = "{kind}"']
        lines += [f"{k} = {toml_value(v)}" for k, v in keys.items()]
    lines += ["[output]", 'formats = ["svg"]']
    path = tmp_path_factory.mktemp("config") / "family.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def tisim_binary():
    """The `tisim` command: $TISIM_BIN, else the workspace's release build, else PATH."""
    for candidate in [os.environ.get("TISIM_BIN"), REPO / "target/release/tisim", shutil.which("tisim")]:
        if candidate and Path(candidate).is_file():
            return Path(candidate)
    return None


@pytest.fixture(scope="session")
def cli_results(family_config, tmp_path_factory):
    """The family's results as the `tisim` command computes them."""
    binary = tisim_binary()
    if binary is None:
        if os.environ.get("TISIM_REQUIRE_CLI"):
            pytest.fail("no tisim binary (TISIM_BIN, target/release/tisim or PATH), and TISIM_REQUIRE_CLI is set")
        pytest.skip("no tisim binary: build it with cargo build --release -p tisim, or set TISIM_BIN")
    out = tmp_path_factory.mktemp("cli")
    subprocess.run(
        [str(binary), "run", str(family_config), "--results", str(out), "--quiet"],
        check=True,
    )
    return out / "family"
