#!/usr/bin/env python3
"""How right the runner's ETA was: for each stage of a run's progress log (standard error when
it is not a terminal), the ETA printed once a tenth of the stage was done, against the time the
stage then really took to finish.

    target/release/tisim run configs/default.toml 2> run.log
    python3 scripts/eta_check.py run.log

A stage shorter than the runner's ten seconds between lines has no ETA line and is listed as
such. The issue's target: every ratio between 0.5 and 2.
"""
import re
import sys

PROGRESS = re.compile(
    r"^(?P<stage>.+?): (?P<pos>\d+)/(?P<len>\d+) after (?P<after>\d+) s "
    r"\([\d.]+/s, eta (?P<eta>[\d.]+) (?P<unit>s|min)\)$"
)
DONE = re.compile(r"^(?P<stage>.+?): done, (?P<pos>\d+)/(?P<len>\d+) in (?P<total>[\d.]+) s$")
BEFORE = re.compile(r"^(?P<stage>.+?): (?P<done>\d+) of (?P<len>\d+) done before")


def main(path):
    first_eta = {}  # stage -> (elapsed, eta seconds, share done)
    before = {}
    rows = []
    for line in open(path, encoding="utf-8", errors="replace"):
        line = line.rstrip("\n")
        if m := BEFORE.match(line):
            before[m["stage"]] = int(m["done"])
        elif m := PROGRESS.match(line):
            stage = m["stage"]
            start = before.get(stage, 0)
            todo = int(m["len"]) - start
            share = (int(m["pos"]) - start) / todo if todo else 1.0
            if stage not in first_eta and share >= 0.1:
                eta = float(m["eta"]) * (60 if m["unit"] == "min" else 1)
                first_eta[stage] = (int(m["after"]), eta, share)
        elif m := DONE.match(line):
            stage, total = m["stage"], float(m["total"])
            if stage in first_eta:
                after, eta, share = first_eta.pop(stage)
                left = total - after
                if left < 2:
                    # Lines come every ten seconds: a stage of about ten has none before its end.
                    rows.append((stage, total, f"{100 * share:.0f}%", f"{eta:.0f}", f"{left:.0f}", "under 2 s left"))
                else:
                    rows.append((stage, total, f"{100 * share:.0f}%", f"{eta:.0f}", f"{left:.0f}", f"{eta / left:.2f}"))
            else:
                rows.append((stage, total, "-", "-", "-", "no ETA line (under 10 s)"))
    print("| stage | took (s) | ETA read at | ETA (s) | really left (s) | ETA / left |")
    print("|---|---:|---:|---:|---:|---|")
    for stage, total, share, eta, left, ratio in rows:
        print(f"| {stage} | {total:.1f} | {share} | {eta} | {left} | {ratio} |")
    bad = [r for r in rows if r[5][0].isdigit() and not 0.5 <= float(r[5]) <= 2.0]
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
