#!/usr/bin/env python3
"""Time per method of a run, from its manifest: describe and compare seconds, the pairs the run
computed itself, and the compare time per computed pair (wall clock, and times the cores used).

A run that read its pairs from the cache or from another run's records computed none, and its
time per pair is then blank: read the figures from the manifest of the run that computed them.

    python3 scripts/stage_times.py results/paper-sweeps-area [--cores 2]
    python3 scripts/stage_times.py results/paper-sweeps-area/manifest-cold.json
"""
import argparse
import json
import pathlib


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "run", type=pathlib.Path, help="a results folder (holds manifest.json), or a manifest"
    )
    parser.add_argument("--cores", type=int, default=2, help="cores the run used (default 2)")
    args = parser.parse_args()
    path = args.run / "manifest.json" if args.run.is_dir() else args.run
    manifest = json.loads(path.read_text())
    seconds = {s["stage"]: s["seconds"] for s in manifest["stages_seconds"]}
    print(f"| method | describe (s) | compare (s) | pairs computed | s per pair | s per pair x {args.cores} cores |")
    print("|---|---:|---:|---:|---:|---:|")
    for method in manifest["methods"]:
        name = method["name"]
        describe = seconds.get(f"{name} describe", 0.0)
        compare = seconds.get(f"{name} compare", 0.0)
        computed = method.get("pairs", {}).get("computed", 0)
        per_pair = f"{compare / computed:.3f}" if computed else ""
        per_core = f"{args.cores * compare / computed:.3f}" if computed else ""
        print(f"| {name} | {describe:.1f} | {compare:.1f} | {computed} | {per_pair} | {per_core} |")


if __name__ == "__main__":
    main()
