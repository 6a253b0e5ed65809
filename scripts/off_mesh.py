"""Reads an OFF mesh (ASCII, triangles) into numpy arrays, for the reference scripts."""
import numpy as np


def read_off(path):
    """Vertices (n × 3 floats) and triangles (m × 3 ints) of an ASCII OFF file."""
    with open(path) as f:
        lines = [l.split("#")[0].strip() for l in f]
    lines = [l for l in lines if l]
    assert lines[0].startswith("OFF")
    nv, nf = map(int, lines[1].split()[:2])
    v = np.array([list(map(float, l.split()[:3])) for l in lines[2 : 2 + nv]])
    t = np.array([list(map(int, l.split()[1:4])) for l in lines[2 + nv : 2 + nv + nf]])
    return v, t
