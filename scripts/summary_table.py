#!/usr/bin/env python3
"""Several results folders side by side: one markdown row per method, one column per folder,
from each folder's summary.csv (standard library only). The figures of results/README.md's
recognition tables come from it.

    python3 scripts/summary_table.py results/paper-recognition-area results/paper-recognition-units
        [--metric eer|nn|ft|st|auc] [--methods gh,joint,icp]

--metric eer (the default) prints "with welds / without" in %; nn, ft, st and auc print the
nearest-neighbour, first-tier and second-tier shares and the ROC's area. Rows follow the
first folder's order, then methods only later folders have; a folder without a method shows
"—".
"""
import argparse
import csv
import sys
from pathlib import Path

COLUMNS = {"nn": "nearest_neighbor", "ft": "first_tier", "st": "second_tier", "auc": "auc"}


def read_summary(folder, parser):
    path = Path(folder) / "summary.csv"
    if not path.is_file():
        parser.exit(2, f"{path}: no such file (is {folder} a results folder?)\n")
    with open(path) as f:
        return {row["method"]: row for row in csv.DictReader(f)}


def cell(row, metric):
    if row is None:
        return "—"
    if metric == "eer":
        return f"{row['eer_percent']} / {row['eer_unwelded_percent']}"
    return row[COLUMNS[metric]]  # as summary.csv writes it: rounding again could differ


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--metric", choices=["eer", *COLUMNS], default="eer")
    parser.add_argument("--methods", help="comma-separated methods, in this order")
    args = parser.parse_args()
    summaries = [read_summary(folder, parser) for folder in args.folders]
    if args.methods:
        methods = args.methods.split(",")
        unknown = [m for m in methods if not any(m in s for s in summaries)]
        if unknown:
            parser.exit(2, f"--methods: {', '.join(unknown)} in none of the folders\n")
    else:
        methods = list(dict.fromkeys(m for s in summaries for m in s))
    print("| method | " + " | ".join(Path(f).name for f in args.folders) + " |")
    print("|---|" + "---:|" * len(args.folders))
    for method in methods:
        cells = [cell(s.get(method), args.metric) for s in summaries]
        print(f"| {method} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    sys.exit(main())
