#!/usr/bin/env python3
"""What GMDS, the joint distance and a GMDS model cost, in fast-marching fields of david0,
measured side by side in one process through the Python package on one thread: issue 45's
table, every row from one run.

    python scripts/cost_table.py [--repeats 3] [--baseline PYTHON] [--extrinsic one-sided]

Rows (the paper's sampling, 100 probe points into 1000, unit area, TOSCA cat0-cat1,
michael0-victoria0 and dog0-horse0; medians of --repeats):

- GMDS, a symmetric pair with the cross term (`native_seconds("gmds", ...)`, the shapes
  prepared beforehand);
- a joint frontier, 13 lambdas from one ICP start (`native_seconds("joint", ..., init=["icp"])`),
  with the default extrinsic term (two-sided) or the one --extrinsic names (issue 45's table
  was of the one-sided term, the default then: `--extrinsic one-sided` measures it again);
- a GMDS model of one shape (`Session.prepare(shape, "gmds")` on a fresh session: the 1000
  samples, their distances and the sample mesh), of cat0;
- for comparison, the same samples and sample mesh with their distances on the sample mesh
  itself (`sample_mesh(..., distances_on="sample-mesh")`, the paper's discretisation D_X̂: an
  approximation of the full surface's distances);
- the field itself: the marginal cost of one more source in one `geodesic_distances` call on
  david0.

The currency is the field measured in the same run, so a busy or slower machine moves both sides
of each ratio. Once the field itself gets faster it is no longer a fixed currency: --baseline
names the Python of an environment with the reference revision's package (made by
`scripts/baseline_env.sh REVISION`), whose field is timed alternately with this one's, and the
rows are then given in the baseline's fields too. Needs TOSCA ($TISIM_DATA_DIR, else
../shared/data) and the package installed (`scripts/python-check.sh environment`, then
`pip install ./python`).
"""

import os

# One worker thread: set before tisim starts rayon's pool.
os.environ["RAYON_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

PAIRS = [("cat0", "cat1"), ("michael0", "victoria0"), ("dog0", "horse0")]
SAMPLING = dict(n_samples=1000, n_probe=100)
FIELD_MESH = "tosca/david0.off"
# The marginal source: one call of 1 + EXTRA_SOURCES sources against one of 1, timed
# FIELD_REPEATS times at each point of the run where the reference is taken. Eight extra sources
# left the marginal field between 8 and 30 ms from one reading to the next on a quiet machine
# (a difference of two calls' times, each with its own jitter); 24 spreads that jitter thinner.
EXTRA_SOURCES = 24
FIELD_REPEATS = 3


def data_dir():
    return Path(os.environ.get("TISIM_DATA_DIR", Path(__file__).resolve().parents[2] / "shared/data"))


def field_ms(tisim, vertices, faces):
    """The marginal time of one more source in one geodesic_distances call, in ms."""
    n = len(vertices)
    one = [0]
    more = [k * n // (EXTRA_SOURCES + 1) for k in range(EXTRA_SOURCES + 1)]
    started = time.perf_counter()
    tisim.geodesic_distances(vertices, faces, one)
    single = time.perf_counter() - started
    started = time.perf_counter()
    tisim.geodesic_distances(vertices, faces, more)
    several = time.perf_counter() - started
    return 1000 * (several - single) / EXTRA_SOURCES


def field_only(repeats):
    import tisim

    vertices, faces = tisim.read_mesh(data_dir() / FIELD_MESH)
    field_ms(tisim, vertices, faces)  # the first call pays for the mesh's stencils and pages
    print(" ".join(str(field_ms(tisim, vertices, faces)) for _ in range(repeats)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline", help="the Python of an environment with the reference revision's tisim")
    parser.add_argument("--extrinsic", choices=["one-sided", "two-sided"],
                        help="the joint distance's extrinsic term (default: the package's)")
    parser.add_argument("--field-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.field_only:
        field_only(args.repeats)
        return
    import tisim
    from tisim import _tisim

    data = data_dir()
    if not (data / FIELD_MESH).is_file():
        sys.exit(f"no TOSCA meshes in {data}: set TISIM_DATA_DIR")
    vertices, faces = tisim.read_mesh(data / FIELD_MESH)
    fields, baseline = [], []

    def reference():
        fields.extend(field_ms(tisim, vertices, faces) for _ in range(FIELD_REPEATS))
        if args.baseline:
            out = subprocess.run(
                [args.baseline, __file__, "--field-only", "--repeats", str(FIELD_REPEATS)],
                capture_output=True, text=True, check=True,
            )
            baseline.extend(float(t) for t in out.stdout.split())

    field_ms(tisim, vertices, faces)  # the first call pays for the mesh's stencils and pages

    joint_keys = {"init": ["icp"], **SAMPLING}
    if args.extrinsic:
        joint_keys["extrinsic"] = args.extrinsic
    shapes = {}
    for pair in PAIRS:
        for name in pair:
            shapes[name] = tisim.Shape.read(data / f"tosca/{name}.off", scale="unit-area")
    reference()
    session = tisim.Session()
    model = []
    for _ in range(args.repeats):
        started = time.perf_counter()
        tisim.Session().prepare(shapes["cat0"], "gmds", **SAMPLING)
        model.append(time.perf_counter() - started)
    # What a model would cost with the paper's cheaper discretisation (an approximation, for
    # comparison): the same samples and sample mesh, their distances on the sample mesh itself.
    cat = tisim.read_mesh(data / "tosca/cat0.off")
    model_on_sample_mesh = []
    for _ in range(args.repeats):
        started = time.perf_counter()
        tisim.sample_mesh(*cat, SAMPLING["n_samples"], distances_on="sample-mesh")
        model_on_sample_mesh.append(time.perf_counter() - started)
    reference()
    for shape in shapes.values():
        session.prepare(shape, "gmds", **SAMPLING)
        session.prepare(shape, "joint", **joint_keys)
    rows = {"gmds": [], "joint": []}
    by_pair = {}
    for probe, target in PAIRS:
        pair = (shapes[probe], shapes[target])
        times = {"gmds": [], "joint": []}
        for _ in range(args.repeats):
            times["gmds"].append(_tisim.native_seconds("gmds", *pair, session.copy(), **SAMPLING))
            times["joint"].append(
                _tisim.native_seconds("joint", *pair, session.copy(), **joint_keys)
            )
        for what, values in times.items():
            rows[what].extend(values)
        by_pair[f"{probe}-{target}"] = {what: statistics.median(v) for what, v in times.items()}
        reference()
    field = statistics.median(fields) / 1000
    table = [
        ("GMDS, a symmetric pair with the cross term", statistics.median(rows["gmds"]), 5),
        (
            f"joint frontier, 13 lambdas, one ICP start ({joint_keys.get('extrinsic', 'default term')})",
            statistics.median(rows["joint"]),
            5,
        ),
        ("GMDS model of one shape (cat0)", statistics.median(model), 150),
        (
            "(cat0's samples, sample mesh and distances on the sample mesh, the paper's D_X)",
            statistics.median(model_on_sample_mesh),
            150,
        ),
    ]
    # A revision before issue 44 (a baseline run as the main package) has no version.
    version = getattr(tisim, "__version__", "(a revision without __version__)")
    print(f"tisim {version}; one thread; medians of {args.repeats} (pairs: {len(PAIRS)} x {args.repeats})")
    print(f"field: one fast-marching source on david0, {1000 * field:.1f} ms (median of {len(fields)}, {min(fields):.1f}-{max(fields):.1f})")
    if baseline:
        base = statistics.median(baseline) / 1000
        print(f"baseline field (--baseline): {1000 * base:.1f} ms (median of {len(baseline)}); this field / baseline: {field / base:.3f} (target at most 0.5)")
    header = "| work | seconds | fields | target (fields) |" + (" baseline fields |" if baseline else "")
    print(header)
    print("|---|---:|---:|---:|" + ("---:|" if baseline else ""))
    for name, seconds, target in table:
        line = f"| {name} | {seconds:.3f} | {seconds / field:.1f} | {target} |"
        if baseline:
            line += f" {seconds / base:.1f} |"
        print(line)
    print("\nBy pair (medians, in fields of this run):")
    for pair, medians in by_pair.items():
        print(f"  {pair}: GMDS {medians['gmds'] / field:.1f}, joint {medians['joint'] / field:.1f}")


if __name__ == "__main__":
    main()
