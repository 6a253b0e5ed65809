#!/usr/bin/env python3
"""Writes the four small meshes of experiments/tests/fixtures/golden/ (the cache-version test's
fixed input): an icosphere of 642 vertices, stretched into two blobs and two beans, the second
of each class bent. Rerunning it rewrites the same bytes; the files are committed so that the
test's input never changes with the code."""
import math
import os

def icosphere(levels):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    v = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in v]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(levels):
        mid = {}
        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = [(x + y) / 2 for x, y in zip(v[a], v[b])]
                n = math.sqrt(sum(c * c for c in p))
                v.append(tuple(c / n for c in p))
                mid[key] = len(v) - 1
            return mid[key]
        g = []
        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            g += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = g
    return v, f

def bent(p, angle):
    # Bend about the y axis: the angle grows along x.
    x, y, z = p
    a = angle * x
    return (math.sin(a) / angle if angle else x, y, z + (1 - math.cos(a)) / angle if angle else z)

def write(path, v, f):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(v)} {len(f)} 0\n")
        for p in v:
            out.write("{:.9f} {:.9f} {:.9f}\n".format(*p))
        for t in f:
            out.write("3 {} {} {}\n".format(*t))

here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "experiments", "tests",
                    "fixtures", "golden")
v, f = icosphere(3)
shapes = {
    "blob0": ((1.0, 0.8, 0.6), 0.0),
    "blob1": ((1.0, 0.8, 0.6), 0.8),
    "bean0": ((2.0, 0.7, 0.7), 0.4),
    "bean1": ((2.0, 0.7, 0.7), 1.0),
}
for name, (scale, angle) in shapes.items():
    moved = [bent(tuple(c * s for c, s in zip(p, scale)), angle) for p in v]
    write(os.path.join(here, name + ".off"), moved, f)

# Awkward meshes for the test that no input aborts a run (experiments/tests/awkward.rs).
awkward = os.path.join(here, "..", "awkward")
os.makedirs(awkward, exist_ok=True)
# A tetrahedron: fewer vertices than any method samples.
write(os.path.join(awkward, "tiny.off"),
      [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)],
      [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)])
# A flat 12 x 12 grid: every vertex shares z = 0 (a k-d tree's degenerate axis).
n = 12
grid_v = [(i / (n - 1), j / (n - 1), 0.0) for j in range(n) for i in range(n)]
grid_f = []
for j in range(n - 1):
    for i in range(n - 1):
        a = j * n + i
        grid_f += [(a, a + 1, a + n + 1), (a, a + n + 1, a + n)]
write(os.path.join(awkward, "flat.off"), grid_v, grid_f)
# Two unit spheres far apart: two components of equal area.
sv, sf = icosphere(2)
two_v = [p for p in sv] + [(x + 3.0, y, z) for x, y, z in sv]
two_f = [t for t in sf] + [tuple(v + len(sv) for v in t) for t in sf]
write(os.path.join(awkward, "two-spheres.off"), two_v, two_f)
# A sphere whose file repeats one position 40 times (the repairs merge them; the k-d trees of
# the libraries are tested with coincident points directly).
dup_v = list(sv) + [sv[0]] * 40
dup_f = list(sf) + [(len(sv) + k, sf[0][1], sf[0][2]) for k in range(40)]
write(os.path.join(awkward, "coincident.off"), dup_v, dup_f)
# A sphere with a needle: one vertex pulled out far along the normal, so its triangles are
# slivers a thousand times longer than wide.
needle_v = list(sv)
x, y, z = needle_v[0]
needle_v[0] = (x * 30.0, y * 30.0, z * 30.0)
write(os.path.join(awkward, "needle.off"), needle_v, sf)
