"""Peers for `cargo bench -p geodesic`: potpourri3d's fast marching and heat method on the same
mesh, timed per source and scored against the exact (MMP) distances of the fixture. A source point `(v, [])` is vertex v.

    pip install potpourri3d
    python3 scripts/peer_geodesics.py ../shared/data/tosca/david0.off crates/geodesic/tests/fixtures/david0-exact.txt
"""
import sys
import time

import numpy as np
import potpourri3d as pp3d


def main():
    mesh_path, fixture = sys.argv[1], sys.argv[2]
    rows = np.array(
        [list(map(float, l.split())) for l in open(fixture) if not l.startswith("#")]
    )
    sources = [int(s) for s in dict.fromkeys(rows[:, 0].astype(int))]
    v, f = pp3d.read_mesh(mesh_path)
    print(f"{mesh_path}: {len(v)} vertices; {len(sources)} sources, {len(rows)} exact distances")
    start = time.time()
    fmm = pp3d.MeshFastMarchingDistanceSolver(v, f)
    fmm_setup = time.time() - start
    start = time.time()
    heat = pp3d.MeshHeatMethodDistanceSolver(v, f)
    heat_setup = time.time() - start
    solvers = {
        "potpourri3d fast marching": lambda s: fmm.compute_distance([[(s, [])]]),
        "potpourri3d heat method": lambda s: heat.compute_distance(s),
    }
    for name, setup in [("fast marching", fmm_setup), ("heat method", heat_setup)]:
        print(f"potpourri3d {name} setup: {setup:.2f} s")
    for name, solve in solvers.items():
        times, errors = [], []
        for s in sources:
            start = time.time()
            d = solve(s)
            times.append(time.time() - start)
            sel = (rows[:, 0] == s) & (rows[:, 2] > 0)
            exact = rows[sel, 2]
            errors.append(np.abs(d[rows[sel, 1].astype(int)] - exact) / exact)
        error = np.concatenate(errors).mean()
        print(f"| {name} | {1e3 * np.median(times):.1f} ms per source | {100 * error:.3f}% |")


if __name__ == "__main__":
    main()
