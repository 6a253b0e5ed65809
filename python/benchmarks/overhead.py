"""The Python bindings' overhead and threads, measured side by side in one process.

    python python/benchmarks/overhead.py [PROBE MODEL [PROBE2 MODEL2]] [--repeats 5]

Overhead: a GMDS pair and a joint frontier (from ICP) at the paper's sampling (100 probe
points into 1000), each timed as the Python call (`tisim.gmds`, `tisim.joint_frontier`, wall
clock around the call) and as the runner's own call inside Rust (`tisim._tisim.native_seconds`,
the `tisim::api` call the binding wraps), alternately, on fresh sessions whose shapes are
prepared beforehand (so both time the pair, not the shapes' preparation). Prints the medians
and their ratio; the target is a ratio of at most 1.05.

Threads: two GMDS pairs in a ThreadPoolExecutor of two against the same two one after the
other; with the GIL released the pool's wall time is about half, and the process's CPU time
over wall time about the number of cores.
"""

import argparse
import os
import statistics
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import tisim
from tisim import _tisim

SAMPLING = dict(n_samples=1000, n_probe=100)


def prepared(shapes):
    session = tisim.Session()
    for shape in shapes:
        session.prepare(shape, "gmds", **SAMPLING)
        session.prepare(shape, "joint", init=["icp"], **SAMPLING)
    return session


def overhead(probe, model, repeats):
    rows = []
    calls = {
        "gmds pair": (
            lambda s: tisim.gmds(probe, model, session=s, **SAMPLING),
            lambda s: _tisim.native_seconds("gmds", probe, model, s, **SAMPLING),
        ),
        "joint frontier": (
            lambda s: tisim.joint_frontier(probe, model, session=s, init=["icp"], **SAMPLING),
            lambda s: _tisim.native_seconds("joint", probe, model, s, init=["icp"], **SAMPLING),
        ),
    }
    base = prepared([probe, model])
    for name, (python_call, native_call) in calls.items():
        python, native = [], []
        for _ in range(repeats):
            session = base.copy()  # the prepared shapes, no pair yet
            started = time.perf_counter()
            python_call(session)
            python.append(time.perf_counter() - started)
            native.append(native_call(base.copy()))
        p, n = statistics.median(python), statistics.median(native)
        rows.append((name, p, n))
        print(f"{name:15}: Python {p:.3f} s, Rust {n:.3f} s (medians of {repeats}), ratio {p / n:.3f}")
    return rows


def threads(shapes):
    pairs = [(shapes[0], shapes[1]), (shapes[2], shapes[3])]
    bases = [prepared(pair) for pair in pairs]
    sessions = [b.copy() for b in bases]

    def one(k):
        return tisim.gmds(*pairs[k], session=sessions[k], **SAMPLING)

    cpu, started = time.process_time(), time.perf_counter()
    for k in range(2):
        one(k)
    serial = time.perf_counter() - started
    serial_cpu = (time.process_time() - cpu) / serial
    sessions = [b.copy() for b in bases]
    cpu, started = time.process_time(), time.perf_counter()
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(one, range(2)))
    wall = time.perf_counter() - started
    cpu = time.process_time() - cpu
    print(
        f"two gmds pairs: {serial:.2f} s one after the other (CPU time over wall time "
        f"{serial_cpu:.2f}), {wall:.2f} s in a pool of two threads ({cpu / wall:.2f}); "
        f"cores: {os.cpu_count()}"
    )


def main():
    data = Path(os.environ.get("TISIM_DATA_DIR", "../shared/data"))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("meshes", nargs="*", default=[data / f"tosca/{n}.off" for n in ("cat0", "cat1", "dog0", "dog1")])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    shapes = [tisim.Shape.read(p, scale="unit-area") for p in args.meshes]
    overhead(shapes[0], shapes[1], args.repeats)
    if len(shapes) >= 4:
        threads(shapes)


if __name__ == "__main__":
    main()
