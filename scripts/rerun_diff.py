#!/usr/bin/env python3
"""What a rerun changed in a results folder: for each method, the entries of its distance matrix
that differ from those of a git revision, the largest difference (relative to the entry), the
pair where it is, and the EER and the EER without welds before and after.

    python3 scripts/rerun_diff.py REVISION results/FOLDER

Reads the folder's distances/*.csv and summary.csv in the working tree and at REVISION."""
import csv
import io
import subprocess
import sys


def at_revision(revision, path):
    try:
        return subprocess.run(
            ["git", "show", f"{revision}:{path}"], check=True, capture_output=True, text=True
        ).stdout
    except subprocess.CalledProcessError:
        return None


def matrix(text):
    rows = list(csv.reader(io.StringIO(text)))
    names = rows[0][1:]
    return names, {r[0]: dict(zip(names, map(float, r[1:]))) for r in rows[1:]}


def summary(text):
    return {r["method"]: r for r in csv.DictReader(io.StringIO(text))}


def main():
    revision, folder = sys.argv[1], sys.argv[2].rstrip("/")
    before = summary(at_revision(revision, f"{folder}/summary.csv") or "method\n")
    with open(f"{folder}/summary.csv") as f:
        after = summary(f.read())
    print(f"| method | entries changed | largest relative change | at | EER % before → after | without welds |")
    print("|---|---:|---:|---|---|---|")
    for method, row in after.items():
        old_text = at_revision(revision, f"{folder}/distances/{method}.csv")
        eer = f"{before.get(method, {}).get('eer_percent', '–')} → {row['eer_percent']}"
        unwelded = f"{before.get(method, {}).get('eer_unwelded_percent', '–')} → {row['eer_unwelded_percent']}"
        if old_text is None:
            print(f"| {method} | new | | | {eer} | {unwelded} |")
            continue
        with open(f"{folder}/distances/{method}.csv") as f:
            names, new = matrix(f.read())
        old_names, old = matrix(old_text)
        if names != old_names:
            print(f"| {method} | shapes differ | | | {eer} | {unwelded} |")
            continue
        changed, worst, where = 0, 0.0, ""
        for a in names:
            for b in names:
                x, y = old[a][b], new[a][b]
                if x != y:
                    changed += 1
                    relative = abs(x - y) / max(abs(x), abs(y))
                    if relative > worst:
                        worst, where = relative, f"{a}–{b}: {x:.6g} → {y:.6g}"
        print(f"| {method} | {changed} of {len(names) ** 2} | {worst:.3g} | {where} | {eer} | {unwelded} |")


if __name__ == "__main__":
    main()
