#!/usr/bin/env python3
"""How many of the pairs that a results folder shares with another run's records it lists the
other way round (before issue 27 such reused GMDS records came back with their two embeddings
swapped, and a joint distance started from them read the wrong model's triangles).

    python3 scripts/reversed_pairs.py results/paper-recognition-area results/benchmark-area ...

The first folder is the run whose records the others reused; each other folder's line gives
the shapes in common, the pairs among them listed in the opposite order, and those pairs."""
import csv
import sys


def order(folder):
    with open(f"{folder}/shapes.csv") as f:
        return [row["name"] for row in csv.DictReader(f)]


source = order(sys.argv[1])
position = {name: i for i, name in enumerate(source)}
for folder in sys.argv[2:]:
    common = [n for n in order(folder) if n in position]
    reversed_pairs = [
        (a, b)
        for k, a in enumerate(common)
        for b in common[k + 1:]
        if position[a] > position[b]
    ]
    total = len(common) * (len(common) - 1) // 2
    shown = ", ".join(f"{a}-{b}" for a, b in reversed_pairs[:5])
    more = " ..." if len(reversed_pairs) > 5 else ""
    print(f"{folder}: {len(common)} shapes in common, {len(reversed_pairs)} of {total} pairs "
          f"the other way round{': ' + shown + more if reversed_pairs else ''}")
