#!/usr/bin/env python3
"""Why the joint distance finds two shapes close: both directions of a pair, each with its
distance, the λ where its λ-norm is reached and the two terms there, from ICP's and GMDS's
starts at the paper's sampling (needs the package: scripts/python-check.sh).

    target/python-venv/bin/python scripts/joint_pair.py tosca/horse0.off tosca/victoria0.off \\
        [--decimate 5000] [--scale unit-area] [--extrinsic one-sided] [--normalize probe]

Paths are relative to the data directory ($TISIM_DATA_DIR, else ../shared/data). The
distance is the run's (divided as --normalize says); the terms are in the probe's units, as
frontiers are reported. The runner's `min` keeps the smaller of the two distances.
"""
import argparse
import os
from pathlib import Path

import numpy as np
import tisim


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("probe")
    parser.add_argument("model")
    parser.add_argument("--decimate", type=int)
    parser.add_argument("--scale", default="none", help='"none" (TOSCA units), "unit-area", ...')
    parser.add_argument("--extrinsic", choices=["one-sided", "two-sided"])
    parser.add_argument("--normalize", choices=["probe", "pair"])
    args = parser.parse_args()
    data = Path(os.environ.get("TISIM_DATA_DIR", Path(__file__).resolve().parents[2] / "shared/data"))
    shapes = []
    for name in (args.probe, args.model):
        path = data / name
        if not path.is_file():
            parser.exit(2, f"{path}: no such mesh (paths are relative to {data})\n")
        shapes.append(tisim.Shape.read(path, scale=args.scale, decimate=args.decimate))
    sampling = dict(n_samples=1000, n_probe=100)
    keys = dict(init=["icp", "gmds"], **sampling)
    for key in ("extrinsic", "normalize"):
        if getattr(args, key):
            keys[key] = getattr(args, key)
    session = tisim.Session()
    for probe, model in (shapes, shapes[::-1]):
        f = tisim.joint_frontier(
            probe, model, session=session, icp=dict(n_samples=1000), gmds=sampling, **keys
        )
        k = int(np.argmin(f["d_int"] + f["d_ext"]))
        print(
            f"{probe.name} -> {model.name}: distance {f['value']:.3e}; λ-norm at λ = 1 reached"
            f" at λ = {f['lambda'][k]:.3g}: d_int {f['d_int'][k]:.2e}, d_ext {f['d_ext'][k]:.2e}"
        )


if __name__ == "__main__":
    main()
