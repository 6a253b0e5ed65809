#!/usr/bin/env python3
"""Where a method's EER comes from: at the EER threshold, the false rejects within each class
and the false accepts between each pair of classes (standard library only).

    python3 scripts/confusion.py results/paper-recognition-area [METHOD ...] [--unwelded]
        [--local-scaling K] [--symmetrize min|mean|max]

--unwelded leaves the welded shapes out (the EER "without welded" of the summaries).
--symmetrize RULE reads the method's directed matrix (distances/METHOD.directed.csv, which ICP
and joint methods write) and combines d(i, j) and d(j, i) by RULE, as the methods'
`symmetrize` key does, in place of the method's own symmetric matrix: the committed records
read under another symmetrisation, with no recomputation.
--local-scaling K first divides every distance d(i, j) by sqrt(s_i s_j), s_i being the
distance from shape i to its K-th nearest neighbour (Zelnik-Manor and Perona's local scaling):
a per-query normalisation that needs no labels, to test whether classes of unequal spread are
what defeats the single threshold.

The EER and its threshold are computed as the eval crate does (crates/eval/src/roc.rs): the
ROC's first point with FAR >= FRR and the one before it, linearly interpolated.
"""
import csv, math, sys
from collections import Counter

from eer import eer

argv = sys.argv[1:]
if not argv or "-h" in argv or "--help" in argv:
    sys.exit(__doc__)
unwelded = "--unwelded" in argv
k_scale = None
RULES = {"min": min, "max": max, "mean": lambda a, b: (a + b) / 2}
rule = None
if "--symmetrize" in argv:
    at = argv.index("--symmetrize")
    rule = argv[at + 1] if at + 1 < len(argv) else ""
    if rule not in RULES:
        sys.exit(f"--symmetrize {rule}: not one of {', '.join(RULES)}")
    del argv[at:at + 2]
if "--local-scaling" in argv:
    at = argv.index("--local-scaling")
    try:
        k_scale = int(argv[at + 1])
    except (IndexError, ValueError):
        sys.exit("--local-scaling K: K is a whole number of neighbours")
    del argv[at:at + 2]
args = [a for a in argv if not a.startswith("--")]
if not args:
    sys.exit("confusion.py: name a results folder (--help for usage)")
folder, methods = args[0], args[1:]
try:
    summary = [r["method"] for r in csv.DictReader(open(f"{folder}/summary.csv"))]
except FileNotFoundError:
    sys.exit(f"{folder}/summary.csv: no such file; name a results folder that a run wrote")
methods = methods or summary
shapes = {r["name"]: r for r in csv.DictReader(open(f"{folder}/shapes.csv"))}


for method in methods:
    path = f"{folder}/distances/{method}{'.directed' if rule else ''}.csv"
    try:
        rows = list(csv.reader(open(path)))
    except FileNotFoundError:
        sys.exit(f"{path}: no such matrix" + (" (only ICP and joint methods write a directed one)" if rule else ""))
    names = rows[0][1:]
    d = [[float(x) for x in r[1:]] for r in rows[1:]]
    if rule:
        combine = RULES[rule]
        d = [[combine(d[i][j], d[j][i]) for j in range(len(names))] for i in range(len(names))]
    keep = [i for i, n in enumerate(names) if not (unwelded and shapes[n]["welded"] == "true")]
    if k_scale:
        scale = {i: sorted(d[i][j] for j in keep if j != i)[k_scale - 1] for i in keep}
        d = [[d[i][j] / math.sqrt(scale[i] * scale[j]) if i in scale and j in scale else 0.0
              for j in range(len(names))] for i in range(len(names))]
    cls = {i: shapes[names[i]]["class"] for i in keep}
    pairs = [(d[i][j], cls[i] == cls[j], i, j) for a, i in enumerate(keep) for j in keep[a + 1:]]
    rate, threshold = eer([(x, s) for x, s, _, _ in pairs])
    total, wrong = Counter(), Counter()
    for x, same, i, j in pairs:
        key = tuple(sorted((cls[i], cls[j])))
        total[key] += 1
        wrong[key] += (x > threshold) if same else (x <= threshold)
    note = (" without welded" if unwelded else "") + (f", local scaling k = {k_scale}" if k_scale else "")
    note += f", directed matrix symmetrised by {rule}" if rule else ""
    print(f"\n{method}{note}: EER {rate:.2f}%, threshold {threshold:.4g}\n")
    print("| classes | pairs | errors at the threshold | share |")
    print("|---|---:|---:|---:|")
    for key in sorted(wrong, key=lambda c: (-wrong[c] / total[c], c)):
        if wrong[key]:
            kind = "rejected within" if key[0] == key[1] else "accepted between"
            label = key[0] if key[0] == key[1] else f"{key[0]} / {key[1]}"
            print(f"| {label} ({kind}) | {total[key]} | {wrong[key]} | {100 * wrong[key] / total[key]:.0f}% |")
