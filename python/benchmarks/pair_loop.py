"""One pair compared again and again on one thread, after its shapes are prepared: a process to
profile a GMDS pair or a joint frontier alone (the preparation, which a profile of a whole run
is mostly, done before it says so).

    python python/benchmarks/pair_loop.py [--what gmds|joint] [--count 25] [PROBE MODEL]

It prints `prepared` when the pairs begin and their total time at the end; docs/benchmarks.md
has the perf command that records the pairs alone.
"""

import os

os.environ["RAYON_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import tisim  # noqa: E402
from tisim import _tisim  # noqa: E402

SAMPLING = dict(n_samples=1000, n_probe=100)


def main():
    data = Path(os.environ.get("TISIM_DATA_DIR", "../shared/data"))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("meshes", nargs="*", default=[data / "tosca/cat0.off", data / "tosca/cat1.off"])
    parser.add_argument("--what", choices=["gmds", "joint"], default="gmds")
    parser.add_argument("--count", type=int, default=25)
    args = parser.parse_args()
    probe, model = (tisim.Shape.read(p, scale="unit-area") for p in args.meshes[:2])
    keys = dict(SAMPLING, **({"init": ["icp"]} if args.what == "joint" else {}))
    session = tisim.Session()
    for shape in (probe, model):
        session.prepare(shape, args.what, **keys)
    print("prepared", flush=True)
    started = time.perf_counter()
    for _ in range(args.count):
        _tisim.native_seconds(args.what, probe, model, session.copy(), **keys)
    print(f"{args.count} {args.what} pairs: {time.perf_counter() - started:.2f} s", flush=True)


if __name__ == "__main__":
    main()
