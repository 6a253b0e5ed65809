#!/usr/bin/env python3
"""Why the joint distance finds two shapes close: both directions of each pair, each with its
distance, the λ where its λ-norm is reached, the two terms there and how much of the fit is
folded over, from ICP's and GMDS's starts at the paper's sampling (needs the package:
scripts/python-check.sh).

    target/python-venv/bin/python scripts/joint_pair.py tosca/horse0.off tosca/victoria0.off \\
        [PROBE MODEL ...] [--decimate 5000] [--scale unit-area] [--extrinsic one-sided]
        [--normalize probe]

Paths are relative to the data directory ($TISIM_DATA_DIR, else ../shared/data). The
distance is the run's (divided as --normalize says); the terms are in the probe's units, as
frontiers are reported. The runner's `min` keeps the smaller of the two distances.

"flipped" is the share of the deformed probe's area whose triangles face against the model
there (against the area-weighted normal of the model sample nearest to each triangle's
centroid), the smaller of the two orientations' shares, since a fit may mirror a symmetric
shape whole. Neither term sees a fold; this does, coarsely: a probe of 100 points has
triangles as wide as a limb, so even a fit within a class reads 0.13 to 0.31
(results/README.md).
"""
import argparse
import os
from pathlib import Path

import numpy as np
import tisim


def vertex_normals(points, triangles):
    """Area-weighted unit normals at the vertices of a mesh."""
    t = np.asarray(triangles)
    n = np.cross(points[t[:, 1]] - points[t[:, 0]], points[t[:, 2]] - points[t[:, 0]])
    normals = np.zeros_like(points)
    for corner in range(3):
        np.add.at(normals, t[:, corner], n)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)


def flipped_share(frontier, k):
    """The share of the area of a frontier's deformed probe k facing against the model, the
    smaller of the two orientations' (see the module's text)."""
    z, t = frontier["z"][k], np.asarray(frontier["probe_triangles"])
    model_points = frontier["model_points"]
    n = np.cross(z[t[:, 1]] - z[t[:, 0]], z[t[:, 2]] - z[t[:, 0]])
    area = np.linalg.norm(n, axis=1)
    centroids = z[t].mean(axis=1)
    nearest = np.argmin(((centroids[:, None, :] - model_points[None]) ** 2).sum(-1), axis=1)
    normals = vertex_normals(model_points, frontier["model_triangles"])
    facing = area[np.einsum("ij,ij->i", n, normals[nearest]) > 0].sum() / area.sum()
    return min(facing, 1 - facing)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("meshes", nargs="+", metavar="PROBE MODEL", help="one or more pairs")
    parser.add_argument("--decimate", type=int)
    parser.add_argument("--scale", default="none", help='"none" (TOSCA units), "unit-area", ...')
    parser.add_argument("--extrinsic", choices=["one-sided", "two-sided"])
    parser.add_argument("--normalize", choices=["probe", "pair"])
    args = parser.parse_args()
    if len(args.meshes) % 2:
        parser.exit(2, f"{len(args.meshes)} paths: give them in pairs, PROBE MODEL ...\n")
    data = Path(os.environ.get("TISIM_DATA_DIR", Path(__file__).resolve().parents[2] / "shared/data"))
    shapes = {}
    for name in args.meshes:
        path = data / name
        if not path.is_file():
            parser.exit(2, f"{path}: no such mesh (paths are relative to {data})\n")
        if name not in shapes:
            shapes[name] = tisim.Shape.read(path, scale=args.scale, decimate=args.decimate)
    sampling = dict(n_samples=1000, n_probe=100)
    keys = dict(init=["icp", "gmds"], **sampling)
    for key in ("extrinsic", "normalize"):
        if getattr(args, key):
            keys[key] = getattr(args, key)
    session = tisim.Session()
    for a, b in zip(args.meshes[::2], args.meshes[1::2]):
        for probe, model in ((shapes[a], shapes[b]), (shapes[b], shapes[a])):
            f = tisim.joint_frontier(
                probe, model, session=session, icp=dict(n_samples=1000), gmds=sampling, **keys
            )
            k = int(np.argmin(f["d_int"] + f["d_ext"]))
            print(
                f"{probe.name} -> {model.name}: distance {f['value']:.3e}; λ-norm at λ = 1"
                f" reached at λ = {f['lambda'][k]:.3g}: d_int {f['d_int'][k]:.2e},"
                f" d_ext {f['d_ext'][k]:.2e}, flipped {flipped_share(f, k):.2f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
