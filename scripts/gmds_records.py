#!/usr/bin/env python3
"""The GMDS records a results folder's cache holds, pair by pair and direction by direction:
the distortion each embedding reached, its refinement sweeps and start, and the pair's cross
term and distance. Two runs' listings side by side show where their embeddings differ even
when the pairs' distances agree (a distance is the larger direction's).

    python3 scripts/gmds_records.py RESULTS FOLDER

    python3 scripts/gmds_records.py RESULTS FOLDER --changed REVISION JOINT

RESULTS is the --results folder (its cache/ is read), FOLDER a run's folder in it (its
shapes.csv names the shapes). With --changed, it lists instead the directed entries of
FOLDER/distances/JOINT.directed.csv (a joint distance started from GMDS) that differ from
REVISION's, each with whether its direction's embedding is the one that sets the pair's GMDS
distance (the larger distortion) or not (where GMDS chooses among tied embeddings). Every entry of cache/pairs/ that decodes as GMDS records of those
shapes is listed (one per GMDS method of the run), named by the method of FOLDER/distances/
whose matrix holds its distances, in the encoding of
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


def all_gmds_records(results, n):
    """Each cache entry that decodes as GMDS records of n shapes: (file name, records)."""
    for path in sorted((results / "cache" / "pairs").glob("*.bin")):
        data = path.read_bytes()
        if not data.startswith(MAGIC):
            continue
        try:
            yield path.name, gmds_records(data[len(MAGIC) + 8 + 32:], n)
        except (ValueError, struct.error):
            continue


def method_of(results, folder, names, records):
    """The method of FOLDER/distances/ whose symmetric matrix holds these records' distances
    (to 1e-12 relative: the CSV's decimal form), or a phrase saying none does."""
    from rerun_diff import matrix

    for path in sorted((results / folder / "distances").glob("*.csv")):
        if path.name.endswith(".directed.csv"):
            continue
        file_names, values = matrix(path.read_text())
        if file_names != names:
            continue
        if all(
            abs(values[names[i]][names[j]] - value) <= 1e-12 * abs(value)
            for (i, j), (value, *_) in records.items()
        ):
            return path.stem
    return "no distance file of the folder"


def changed_directions(results, folder, names, revision, joint):
    from rerun_diff import at_revision, matrix

    path = f"{results / folder}/distances/{joint}.directed.csv"
    old_names, old = matrix(at_revision(revision, path))
    with open(path) as f:
        new_names, new = matrix(f.read())
    if old_names != names or new_names != names:
        sys.exit(f"{path}: the shapes differ from {revision}'s or from shapes.csv")
    index = {name: k for k, name in enumerate(names)}
    changed = [(p, m) for p in names for m in names if old[p][m] != new[p][m]]
    for entry, records in all_gmds_records(results, len(names)):
        setting = 0
        method = method_of(results, folder, names, records)
        print(f"{entry} ({method}): {len(changed)} directed entries of {joint} changed against {revision}")
        print("probe → model | before | after | the direction's distortion | the other's | sets the distance")
        for p, m in changed:
            i, j = index[p], index[m]
            _, forward, backward, _ = records[(min(i, j), max(i, j))]
            own, other = (forward, backward) if i < j else (backward, forward)
            sets = own[0] >= other[0]
            setting += sets
            print(f"{p} → {m} | {old[p][m]:.6g} | {new[p][m]:.6g} | {own[0]:.6g} | {other[0]:.6g} | {'yes' if sets else 'no'}")
        print(f"{setting} of {len(changed)} set their pair's distance")


def main():
    results, folder = pathlib.Path(sys.argv[1]), sys.argv[2]
    with open(results / folder / "shapes.csv") as f:
        names = [row["name"] for row in csv.DictReader(f)]
    if sys.argv[3:4] == ["--changed"]:
        changed_directions(results, folder, names, sys.argv[4], sys.argv[5])
        return
    for name, records in all_gmds_records(results, len(names)):
        print(f"{name} ({method_of(results, folder, names, records)}):")
        print("pair | distance | cross | forward: distortion, sweeps, start | backward: the same")
        for (i, j), (value, forward, backward, cross) in records.items():
            show = lambda e: f"{e[0]:.6g}, {e[1]}, {e[2]}"
            print(f"{names[i]}–{names[j]} | {value:.6g} | {cross:.6g} | {show(forward)} | {show(backward)}")


main()
