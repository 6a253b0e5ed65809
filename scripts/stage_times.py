#!/usr/bin/env python3
"""Time per method of a run, from its manifest: this run's describe and compare seconds, the
pairs it computed itself, and what the method's records cost the runs that computed them, in
core-seconds (wall seconds times worker threads) a shape described and a pair.

The costs travel with the records (each method's `cost` in the manifest), so a warm rerun or
a merge of shards gives them too. A manifest written before records kept their cost has only
its own stage times: its costs are then compare seconds x --cores / pairs computed and
describe seconds x --cores / shapes, blank where the run computed no pairs (read it from the manifest of the run that computed them).

    python3 scripts/stage_times.py results/paper-sweeps-area [--cores 2]
    python3 scripts/stage_times.py results/paper-sweeps-area/manifest-cold.json
"""
import argparse
import json
import pathlib


def number(x, digits=3):
    return "" if x is None else f"{x:.{digits}f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "run", type=pathlib.Path, help="a results folder (holds manifest.json), or a manifest"
    )
    parser.add_argument(
        "--cores", type=int, default=2,
        help="cores a manifest without recorded costs used (default 2)",
    )
    args = parser.parse_args()
    path = args.run / "manifest.json" if args.run.is_dir() else args.run
    manifest = json.loads(path.read_text())
    seconds = {s["stage"]: s["seconds"] for s in manifest["stages_seconds"]}
    print("| method | describe (s) | compare (s) | pairs computed | core-s a shape | core-s a pair | measured on |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for method in manifest["methods"]:
        name = method["name"]
        describe = seconds.get(f"{name} describe", 0.0)
        compare = seconds.get(f"{name} compare", 0.0)
        computed = method.get("pairs", {}).get("computed", 0)
        cost = method.get("cost")
        if cost is not None:
            per_shape, per_pair = cost["core_seconds_per_shape"], cost["core_seconds_per_pair"]
            runs = cost["describe"]["runs"] + cost["pairs"]["runs"]
            machines = sorted({f"{r['threads']} of {r['cores']} cores, {r['revision'][:12]}" for r in runs})
            where = "; ".join(machines)
        else:
            n_shapes = len(manifest["shapes"])
            per_shape = args.cores * describe / n_shapes if computed else None
            per_pair = args.cores * compare / computed if computed else None
            where = f"this run, {args.cores} cores" if computed else ""
        print(
            f"| {name} | {describe:.1f} | {compare:.1f} | {computed} | {number(per_shape, 2)} "
            f"| {number(per_pair)} | {where} |"
        )


if __name__ == "__main__":
    main()
