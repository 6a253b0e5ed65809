#!/usr/bin/env python3
"""The wall time of scripts/reproduce.sh's runs on a cluster, estimated from measured costs.

    scripts/cluster_estimate.py MANIFEST [CORES ...]

MANIFEST is the manifest.json of a run of ICP, GMDS and joint methods: any run whose records
carry their costs (each method's `cost`, kept in the cache with the records, so a warm rerun
or a merge of shards gives the costs of the runs that computed them), or a cold run made
before records kept costs, whose stage times are read instead (2 x compare seconds / pairs
computed, and 2 x describe seconds / shapes, on that machine's 2 threads). From it:
core-seconds per pair record of each kind (a joint method's pairs counted per start) and per
shape described, the dearest where the run has several methods of a kind. Each config that reproduce.sh runs is read from
its committed results folder (results/NAME/config.toml, every default written out, and
manifest.json), and costed as pairs x cost per pair, the joint distance scaled by its starts
and its number of lambdas, plus its shapes' describes; every method is costed at the measured
run's sampling (the paper's, for that config), whatever its own. D2 and Shape-DNA, whose pairs
cost microseconds, and the pareto runs (a few pairs) are left out.

Work that configs or methods share is counted once, in the first config of reproduce.sh's
order that has it, as the cache and the pair library share it: a pair of a method's records is
its two shapes by their meshes' SHA-256 (each results folder's manifest.json, as the cache
keys them) under a method of the same settings (the keys that only read records left out), a
joint start once whichever joint methods have it, and a shape's describe once per kind and
sampling. The last line also gives the sum with each config's work counted in full, as if no
config took work from another. The wall time on C cores is the sum over C, which assumes at
least C shards of even cost.
"""

import json
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
KINDS = ("icp", "gmds", "joint")


def measured_costs(manifest_path):
    manifest = json.loads(Path(manifest_path).read_text())
    seconds = {s["stage"]: s["seconds"] for s in manifest["stages_seconds"]}
    n_shapes = len(manifest["shapes"])
    # The resolved config beside it has every default written out (the lambdas among them).
    resolved = tomllib.loads((Path(manifest_path).parent / "config.toml").read_text())
    entries = {m.get("name", m["kind"]): m for m in resolved["methods"]}
    costs, describe = {}, {}
    for method in manifest["methods"]:
        name = method["name"]
        kind = entries[name]["kind"]
        if kind not in KINDS:
            continue
        per_pair, per_shape = method_costs(method, seconds, n_shapes)
        if per_pair is None:
            continue
        # Of several methods of a kind, the dearest per pair and lambda, and the dearest
        # describe (a method whose describes were read back from another's costs nothing).
        lambdas = len(entries[name].get("lambdas", [1.0]))
        cost = (per_pair, lambdas)
        if kind not in costs or cost[0] / cost[1] > costs[kind][0] / costs[kind][1]:
            costs[kind] = cost
        describe[kind] = max(describe.get(kind, 0.0), per_shape or 0.0)
    missing = [k for k in KINDS if k not in costs]
    if missing:
        sys.exit(f"{manifest_path}: no costs of {', '.join(missing)} (its records carry none, and the run computed none)")
    return costs, describe


def method_costs(method, seconds, n_shapes):
    """Core-seconds a pair record and a shape described of one method of a manifest: its
    records' own costs, or for a manifest from before records kept them, its stage times on
    that run's 2 threads, where the run computed pairs (None where neither says)."""
    cost = method.get("cost")
    if cost is not None:
        return cost["pairs"]["core_seconds_each"], cost["describe"]["core_seconds_each"]
    computed = method["pairs"]["computed"]
    if computed == 0:
        return None, None
    name = method["name"]
    return 2 * seconds[f"{name} compare"] / computed, 2 * seconds[f"{name} describe"] / n_shapes


def reproduced_configs():
    text = (ROOT / "scripts" / "reproduce.sh").read_text()
    return re.findall(r"^tisim run (configs/\S+\.toml)", text, re.M)


# Keys that choose how a method reads its records, not what the records are (the run keys of
# experiments/src/methods leave them out), a sweep's labels, and `init`, which a joint method
# splits into starts.
READING_KEYS = {"name", "symmetrize", "scalarization", "scalar_lambda", "epsilon", "sweep", "sweep_of", "init"}
# The keys of a method's describe (its sample mesh or samples), by which two methods share it.
DESCRIBE_KEYS = ("sampling", "n_samples", "geodesic", "distances_on")


def identity(method):
    return json.dumps({k: v for k, v in method.items() if k not in READING_KEYS}, sort_keys=True)


def config_work(config_path, costs, describe):
    """A config's work as {unit: core-seconds}: a unit is one pair of one method's records (the
    shapes by their mesh's SHA-256, as the cache keys them) or one shape's describe, so that
    two configs, or two methods of one, that share a unit count it once."""
    name = tomllib.loads((ROOT / config_path).read_text())["name"]
    folder = ROOT / "results" / name
    resolved = tomllib.loads((folder / "config.toml").read_text())
    shapes = [s["mesh_sha256"] for s in json.loads((folder / "manifest.json").read_text())["shapes"]]
    methods = {m.get("name", m["kind"]): m for m in resolved["methods"]}
    work = {}
    for method in resolved["methods"]:
        kind = method["kind"]
        if kind not in KINDS:
            continue
        per_pair, measured_lambdas = costs[kind]
        describe_key = json.dumps([kind] + [method.get(k) for k in DESCRIBE_KEYS])
        for shape in shapes:
            work[("describe", describe_key, shape)] = describe[kind]
        if kind == "gmds":
            unit = identity(method)
            for i, a in enumerate(shapes):
                for b in shapes[i + 1 :]:
                    work[(unit, min(a, b), max(a, b))] = per_pair
            continue
        if kind == "icp":
            units = [(identity(method), per_pair)]
        else:
            # One frontier per start, keyed by the start method's own identity.
            per_pair *= len(method.get("lambdas", [1.0])) / measured_lambdas
            starts = method.get("init", ["identity"])
            units = [
                (identity(method) + " from " + (identity(methods[s]) if s in methods else s), per_pair)
                for s in starts
            ]
        for unit, cost in units:
            for a in shapes:
                for b in shapes:
                    if a != b:
                        work[(unit, a, b)] = cost
    return name, len(shapes), work


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    cores = [int(c) for c in args[1:]] or [64, 256]
    costs, describe = measured_costs(args[0])
    for kind in KINDS:
        per_pair, lambdas = costs[kind]
        extra = f" ({lambdas} lambdas, one start)" if kind == "joint" else ""
        print(f"{kind}: {per_pair:.2f} core-s a pair{extra}, {describe[kind]:.1f} core-s a shape described")
    alone, done = 0.0, {}
    for config in reproduced_configs():
        name, n, work = config_work(config, costs, describe)
        new = sum(cost for unit, cost in work.items() if unit not in done)
        done.update(work)
        alone += sum(work.values())
        print(f"{name}: {n} shapes, {sum(work.values()) / 3600:.1f} core-hours, {new / 3600:.1f} of them not in the configs before it")
    total = sum(done.values())
    print(f"reproduce.sh: {total / 3600:.1f} core-hours ({alone / 3600:.1f} if no config took work from another)")
    for c in cores:
        print(f"  on {c} cores: {total / c / 3600:.2f} h ({total / c / 60:.0f} min)")


if __name__ == "__main__":
    main()
