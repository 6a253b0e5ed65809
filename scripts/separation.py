#!/usr/bin/env python3
"""Why an EER can be poor while nearest neighbours are right: per method of a results folder,
the median distance within classes and between them, and per class how its median
within-class distance compares with the global one (standard library only).

    python3 scripts/separation.py results/paper-recognition-units [METHOD ...]

The EER takes one threshold for every pair; a method whose within-class distances differ
from class to class (one class's poses spread wider than another's classes are apart) fails
that threshold, although each shape's nearest neighbour may still be of its class.
"""
import csv, statistics, sys

folder = sys.argv[1]
summary = {r["method"]: r for r in csv.DictReader(open(f"{folder}/summary.csv"))}
methods = sys.argv[2:] or list(summary)
shapes = {r[1]: r for r in list(csv.reader(open(f"{folder}/shapes.csv")))[1:]}

print("| method | EER % | NN | median within | median between | between / within | class medians within, lowest to highest (× global within) |")
print("|---|---:|---:|---:|---:|---:|---|")
for method in methods:
    rows = list(csv.reader(open(f"{folder}/distances/{method}.csv")))
    names = rows[0][1:]
    d = [[float(x) for x in r[1:]] for r in rows[1:]]
    cls = [shapes[n][2] for n in names]
    n = len(names)
    within = [d[i][j] for i in range(n) for j in range(i + 1, n) if cls[i] == cls[j]]
    between = [d[i][j] for i in range(n) for j in range(i + 1, n) if cls[i] != cls[j]]
    w, b = statistics.median(within), statistics.median(between)
    per_class = []
    for c in sorted(set(cls)):
        own = [d[i][j] for i in range(n) for j in range(i + 1, n) if cls[i] == cls[j] == c]
        if own:
            per_class.append((statistics.median(own) / w, c))
    spread = ", ".join(f"{c} {r:.2f}" for r, c in sorted(per_class))
    s = summary[method]
    print(f"| {method} | {s['eer_percent']} | {float(s['nearest_neighbor']):.3f} | {w:.4g} | {b:.4g} | {b / w:.2f} | {spread} |")
