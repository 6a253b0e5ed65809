#!/usr/bin/env python3
"""The GMDS records a results folder's cache holds, pair by pair and direction by direction:
the distortion each embedding reached, its refinement sweeps and start, and the pair's cross
term and distance. Two runs' listings side by side show where their embeddings differ even
when the pairs' distances agree (a distance is the larger direction's).

    python3 scripts/gmds_records.py RESULTS FOLDER

RESULTS is the --results folder (its cache/ is read), FOLDER a run's folder in it (its
shapes.csv names the shapes). Every entry of cache/pairs/ that decodes as GMDS records of those
shapes is listed (one per GMDS method of the run), in the encoding of
experiments/src/methods/gmds.rs (GmdsRecord) and experiments/src/pairwise.rs (PairRecords)."""
import csv
import pathlib
import struct
import sys

MAGIC = b"TISIM-CACHE-1"


class Reader:
    def __init__(self, payload):
        self.payload, self.at = payload, 0

    def take(self, fmt):
        value = struct.unpack_from(fmt, self.payload, self.at)[0]
        self.at += struct.calcsize(fmt)
        return value

    def usize(self):
        return self.take("<Q")

    def f64(self):
        return self.take("<d")

    def bool(self):
        return self.take("<B")


def embedding(r):
    n = r.usize()
    if n > 1 << 24:
        raise ValueError("not an embedding")
    for _ in range(n):
        r.usize(), r.f64(), r.f64(), r.f64()
    stress, distortion, sweeps, converged, start = r.f64(), r.f64(), r.usize(), r.bool(), r.usize()
    return distortion, sweeps, start


def gmds_records(payload, n):
    r = Reader(payload)
    if r.usize() != n or r.bool() != 1:
        raise ValueError("another shape set or a directed method")
    records = {}
    for i in range(n):
        for j in range(i + 1, n):
            value = r.f64()
            forward, backward = embedding(r), embedding(r)
            has_cross, cross = r.bool(), r.f64()
            records[(i, j)] = (value, forward, backward, cross if has_cross else None)
    if r.at != len(payload):
        raise ValueError("bytes left over")
    return records


def main():
    results, folder = pathlib.Path(sys.argv[1]), sys.argv[2]
    with open(results / folder / "shapes.csv") as f:
        names = [row["name"] for row in csv.DictReader(f)]
    for path in sorted((results / "cache" / "pairs").glob("*.bin")):
        data = path.read_bytes()
        if not data.startswith(MAGIC):
            continue
        payload = data[len(MAGIC) + 8 + 32:]
        try:
            records = gmds_records(payload, len(names))
        except (ValueError, struct.error):
            continue
        print(f"{path.name}:")
        print("pair | distance | cross | forward: distortion, sweeps, start | backward: the same")
        for (i, j), (value, forward, backward, cross) in records.items():
            show = lambda e: f"{e[0]:.6g}, {e[1]}, {e[2]}"
            print(f"{names[i]}–{names[j]} | {value:.6g} | {cross:.6g} | {show(forward)} | {show(backward)}")


main()
