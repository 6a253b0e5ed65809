"""First Laplace-Beltrami eigenvalues of a mesh by lapy (linear FEM, consistent mass), the
reference that crates/descriptors/tests/lapy_reference.rs compares tisim against.

    pip install lapy
    python3 scripts/lapy_reference.py ../shared/data/tosca/david0.off 21 > crates/descriptors/tests/fixtures/david0-lapy.txt
"""
import sys
import time

import numpy as np
from lapy import Solver, TriaMesh


def read_off(path):
    with open(path) as f:
        lines = [l.split("#")[0].strip() for l in f]
    lines = [l for l in lines if l]
    assert lines[0].startswith("OFF")
    nv, nf = map(int, lines[1].split()[:2])
    v = np.array([list(map(float, l.split()[:3])) for l in lines[2 : 2 + nv]])
    t = np.array([list(map(int, l.split()[1:4])) for l in lines[2 + nv : 2 + nv + nf]])
    return v, t


def main():
    path, k = sys.argv[1], int(sys.argv[2])
    v, t = read_off(path)
    mesh = TriaMesh(v, t)
    start = time.time()
    evals, _ = Solver(mesh, lump=False).eigs(k=k)
    elapsed = time.time() - start
    print(f"# lapy {__import__('lapy').__version__}: first {k} eigenvalues of {path} in {elapsed:.2f} s (linear elements, consistent mass)")
    for e in evals:
        print(repr(float(e)))


if __name__ == "__main__":
    main()
