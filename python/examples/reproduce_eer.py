"""A committed result's EERs from its folder alone: the distance matrices and the shapes'
classes read by `tisim.read_results`, the ROC curves by `tisim.roc`, printed beside the EERs
the run wrote in summary.csv.

    python python/examples/reproduce_eer.py results/paper-recognition-area

Exits with status 1 if any EER differs from the summary's (at its two decimals).
"""

import sys

import numpy as np

import tisim


def main(folder: str) -> int:
    results = tisim.read_results(folder)
    unwelded = ~results.welded
    classes = np.array(results.classes)
    print(f"{folder}: {len(results.names)} shapes, {int(results.welded.sum())} welded")
    print(f"{'method':<28} {'EER %':>8} {'summary':>8} {'EER % unwelded':>15} {'summary':>8}")
    mismatches = 0
    for name, d in results.distances.items():
        eer = 100 * tisim.roc(d, classes)["eer"]
        row = results.summary.get(name, {})
        line = f"{name:<28} {eer:8.2f} {row.get('eer_percent', float('nan')):8.2f}"
        mismatches += round(eer, 2) != row.get("eer_percent")
        if results.welded.any():
            eer_unwelded = 100 * tisim.roc(d[np.ix_(unwelded, unwelded)], classes[unwelded])["eer"]
            line += f" {eer_unwelded:15.2f} {row.get('eer_unwelded_percent', float('nan')):8.2f}"
            mismatches += round(eer_unwelded, 2) != row.get("eer_unwelded_percent")
        print(line)
    if mismatches:
        print(f"{mismatches} EERs differ from summary.csv", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "results/default"))
