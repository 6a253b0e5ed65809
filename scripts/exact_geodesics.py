"""Exact polyhedral geodesic distances (the MMP algorithm, PyPI's gdist) from a few seeded
sources to a seeded set of target vertices: the reference that crates/geodesic/tests compares
fast marching against.

    pip install --no-binary gdist gdist
    python3 scripts/exact_geodesics.py ../shared/data/tosca/david0.off 5 2000 > crates/geodesic/tests/fixtures/david0-exact.txt

Output: comment lines, then one `source target distance` line per pair (0-based vertex indices
of the file, distances in file units).
"""
import importlib.metadata
import sys
import time

import gdist
import numpy as np
from off_mesh import read_off


def main():
    path, n_sources, n_targets = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    v, t = read_off(path)
    rng = np.random.default_rng(20261214)
    sources = rng.choice(len(v), size=n_sources, replace=False)
    targets = np.sort(rng.choice(len(v), size=n_targets, replace=False))
    print(f"# exact (MMP) geodesics by gdist {importlib.metadata.version('gdist')}")
    print(f"# mesh {path.split('/')[-1]}: {len(v)} vertices, {len(t)} triangles")
    seconds = []
    rows = []
    for s in sources:
        start = time.time()
        d = gdist.compute_gdist(
            v.astype(np.float64),
            t.astype(np.int32),
            source_indices=np.array([s], dtype=np.int32),
        )
        seconds.append(time.time() - start)
        rows.extend((int(s), int(x), float(d[x])) for x in targets)
    print(f"# seconds per source: {' '.join(f'{x:.2f}' for x in seconds)}")
    for s, x, d in rows:
        print(f"{s} {x} {d!r}")


if __name__ == "__main__":
    main()
