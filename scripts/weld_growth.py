#!/usr/bin/env python3
"""Per class: how much farther welded shapes are from their class than the originals are from
each other, for one method of a results folder (standard library only).

    python3 scripts/weld_growth.py results/default [METHOD]   # METHOD defaults to gmds
"""
import csv, statistics, sys
folder = sys.argv[1]
method = sys.argv[2] if len(sys.argv) > 2 else "gmds"
rows = list(csv.reader(open(f'{folder}/distances/{method}.csv')))
names = rows[0][1:]
M = [[float(x) for x in r[1:]] for r in rows[1:]]
shapes = {r[1]: r for r in list(csv.reader(open(f'{folder}/shapes.csv')))[1:]}
cls = {n: shapes[n][2] for n in names}
welded = {n: shapes[n][3] == 'true' for n in names}
print("| class | shapes | welded | median within (originals) | median welded to its class's originals | growth |")
print("|---|---:|---:|---:|---:|---:|")
for c in sorted(set(cls.values())):
    orig = [i for i, n in enumerate(names) if cls[n] == c and not welded[n]]
    wel = [i for i, n in enumerate(names) if cls[n] == c and welded[n]]
    w = [M[i][j] for i in orig for j in orig if i < j]
    g = [M[i][j] for i in wel for j in orig if names[j] != names[i].replace('-welded', '')]
    if not w or not g:
        continue
    a, b = statistics.median(w), statistics.median(g)
    print(f"| {c} | {len(orig)} | {len(wel)} | {a:.4f} | {b:.4f} | {b/a:.2f}x |")
