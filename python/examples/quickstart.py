"""Two meshes, their GMDS distance and the joint distance's Pareto frontier, plotted with
matplotlib if it is installed (the README's example).

    python python/examples/quickstart.py                      # TOSCA's cat0 and cat1
    python python/examples/quickstart.py a.off b.obj --n-samples 300 --n-probe 30 --plot f.png

Meshes from trimesh, open3d or igl work the same way: tisim.Shape(mesh.vertices, mesh.faces).
"""

import argparse
import os
from pathlib import Path

import tisim


def main() -> None:
    data = Path(os.environ.get("TISIM_DATA_DIR", "../shared/data"))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("probe", nargs="?", default=data / "tosca/cat0.off")
    parser.add_argument("model", nargs="?", default=data / "tosca/cat1.off")
    parser.add_argument("--n-samples", type=int, default=1000, help="model samples (the paper: 1000)")
    parser.add_argument("--n-probe", type=int, default=100, help="probe points (the paper: 100)")
    parser.add_argument("--plot", default="frontier.png", help="where the frontier's picture goes")
    args = parser.parse_args()

    probe = tisim.Shape.read(args.probe, scale="unit-area")
    model = tisim.Shape.read(args.model, scale="unit-area")
    session = tisim.Session()  # both shapes are prepared once, for GMDS and the joint start
    sampling = dict(n_samples=args.n_samples, n_probe=args.n_probe)

    gh = tisim.gmds(probe, model, session=session, **sampling)
    print(f"GMDS distance {probe.name}-{model.name}: {gh['distance']:.5f}")

    frontier = tisim.joint_frontier(
        probe, model, session=session, init=["icp", "gmds"], gmds=sampling, **sampling
    )
    for lam, d_int, d_ext in zip(frontier["lambda"], frontier["d_int"], frontier["d_ext"]):
        print(f"  lambda {lam:9.4g}: d_int {d_int:.3e}  d_ext {d_ext:.3e}")
    print(f"joint distance (lambda-norm at 1): {frontier['value']:.3e}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    fig, ax = plt.subplots(figsize=(4, 3.5))
    ax.loglog(frontier["d_int"], frontier["d_ext"], "o-")
    ax.set_xlabel("intrinsic distortion d_int")
    ax.set_ylabel("extrinsic misfit d_ext")
    ax.set_title(f"{probe.name} into {model.name}")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f"frontier plotted in {args.plot}")


if __name__ == "__main__":
    main()
