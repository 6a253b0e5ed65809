#!/usr/bin/env python3
"""Issue 46's table of candidates: for each results folder, the EER with and without the welded
shapes of every method, and of each method with a directed matrix (ICP, the joint distance)
under every symmetrisation of its two directions (standard library only).

    python3 scripts/candidates.py results/paper-recognition-area results/remeshed-5000-units ...
        [--methods gh,icp,joint,joint-two-sided]
    python3 scripts/candidates.py FOLDER --ratio A B
    python3 scripts/candidates.py --criteria FOLDER ... [--methods joint,gh,icp]


Prints one markdown table a folder: a row per method (and per symmetrisation where the folder
has the method's directed matrix), "with welds / without". The EER is the eval crate's
(scripts/eer.py); a method's own row reads its symmetric matrix, so it equals summary.csv.
--ratio A B compares two methods' directed matrices pair by pair (two starts of one cost, say):
the share of ordered pairs where A's distance is above B's, and the quartiles of A / B, over
all pairs and apart within and between classes, with and without a welded shape.
--criteria checks issue 46's criteria in each folder, for the methods named by --methods
(default joint, gh, icp: the joint distance, GMDS, ICP): the joint distance's EER with welds
below both others', and without welds at most GMDS's plus one point.
"""
import statistics
import csv, sys

from eer import eer

RULES = {"min": min, "mean": lambda a, b: (a + b) / 2, "max": max}


def read_matrix(path):
    rows = list(csv.reader(open(path)))
    return rows[0][1:], [[float(x) for x in r[1:]] for r in rows[1:]]


def read_table(path):
    try:
        return list(csv.DictReader(open(path)))
    except FileNotFoundError:
        sys.exit(f"{path}: no such file; name a results folder that a run wrote")


def rate(names, d, shapes, unwelded):
    keep = [i for i, n in enumerate(names) if not (unwelded and shapes[n]["welded"] == "true")]
    cls = {i: shapes[names[i]]["class"] for i in keep}
    pairs = [(d[i][j], cls[i] == cls[j]) for a, i in enumerate(keep) for j in keep[a + 1:]]
    return eer(pairs)[0]


def ratio(folder, a, b):
    try:
        names, da = read_matrix(f"{folder}/distances/{a}.directed.csv")
        _, db = read_matrix(f"{folder}/distances/{b}.directed.csv")
    except FileNotFoundError as e:
        sys.exit(f"{e.filename}: no such matrix (only ICP and joint methods write a directed one)")
    shapes = {r["name"]: r for r in read_table(f"{folder}/shapes.csv")}
    cls = [shapes[n]["class"] for n in names]
    welded = [shapes[n]["welded"] == "true" for n in names]
    n = len(da)
    pairs = [(i, j) for i in range(n) for j in range(n) if i != j]
    # (same class, a welded shape) of each group; None: every pair.
    groups = [
        ("all", None),
        ("within a class, neither welded", (True, False)),
        ("within a class, one welded or both", (True, True)),
        ("between classes, neither welded", (False, False)),
        ("between classes, one welded or both", (False, True)),
    ]
    print(f"{a} / {b}, ordered pairs (probe, model):\n")
    print("| pairs | count | above 1 | quartiles of the ratio |")
    print("|---|---:|---:|---|")
    for label, kind in groups:
        r = [da[i][j] / db[i][j] for i, j in pairs
             if kind in (None, (cls[i] == cls[j], welded[i] or welded[j]))]
        if len(r) < 2:
            print(f"| {label} | {len(r)} | | |")
            continue
        q = statistics.quantiles(r, n=4)
        above = 100 * sum(x > 1 for x in r) / len(r)
        print(f"| {label} | {len(r)} | {above:.0f}% | " + ", ".join(f"{x:.2f}" for x in q) + " |")


def criteria(folders, methods):
    joint, gmds, icp = methods
    met = True
    for folder in folders:
        shapes = {r["name"]: r for r in read_table(f"{folder}/shapes.csv")}
        rates = {}
        for method in (joint, gmds, icp):
            try:
                names, d = read_matrix(f"{folder}/distances/{method}.csv")
            except FileNotFoundError:
                sys.exit(f"{folder}: no matrix for {method} (distances/{method}.csv)")
            rates[method] = [rate(names, d, shapes, u) for u in (False, True)]
        (j, j_unwelded), (g, g_unwelded), (i, _) = (rates[m] for m in (joint, gmds, icp))
        below = j < g and j < i
        close = j_unwelded <= g_unwelded + 1
        met &= below and close
        print(f"{folder}: {joint} {j:.2f} against {gmds} {g:.2f} and {icp} {i:.2f} with welds "
              f"({'below both' if below else 'NOT below both'}); without welds {j_unwelded:.2f} "
              f"against {gmds} {g_unwelded:.2f} + 1 ({'met' if close else 'NOT met'})")
    print("every criterion met" if met else "some criterion not met")


def main(argv):
    if not argv or "-h" in argv or "--help" in argv:
        sys.exit(__doc__)
    methods = None
    if "--methods" in argv:
        at = argv.index("--methods")
        if at + 1 >= len(argv):
            sys.exit("--methods A,B,...: name the methods")
        methods = argv[at + 1].split(",")
        del argv[at:at + 2]
    if "--criteria" in argv:
        argv = [a for a in argv if a != "--criteria"]
        methods = methods or ["joint", "gh", "icp"]
        if len(methods) != 3:
            sys.exit("--criteria --methods JOINT,GMDS,ICP: three methods")
        criteria(argv, methods)
        return
    if "--ratio" in argv:
        at = argv.index("--ratio")
        if at != 1 or len(argv) != 4:
            sys.exit("candidates.py FOLDER --ratio A B: one folder and two methods")
        ratio(argv[0], argv[2], argv[3])
        return
    for folder in argv:
        summary = [r["method"] for r in read_table(f"{folder}/summary.csv")]
        shapes = {r["name"]: r for r in read_table(f"{folder}/shapes.csv")}
        n_welded = sum(1 for s in shapes.values() if s["welded"] == "true")
        print(f"\n{folder.rstrip('/').split('/')[-1]} ({len(shapes)} shapes, {n_welded} welded)\n")
        print("| method | own matrix | min | mean | max |")
        print("|---|---:|---:|---:|---:|")
        for method in methods or summary:
            if method not in summary:
                sys.exit(f"{folder}: no method {method} in summary.csv")
            names, d = read_matrix(f"{folder}/distances/{method}.csv")
            cells = [" / ".join(f"{rate(names, d, shapes, u):.2f}" for u in (False, True))]
            try:
                names, directed = read_matrix(f"{folder}/distances/{method}.directed.csv")
            except FileNotFoundError:
                directed = None
            for rule in RULES.values():
                if directed is None:
                    cells.append("")
                    continue
                n = len(names)
                sym = [[rule(directed[i][j], directed[j][i]) for j in range(n)] for i in range(n)]
                cells.append(" / ".join(f"{rate(names, sym, shapes, u):.2f}" for u in (False, True)))
            print(f"| {method} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
