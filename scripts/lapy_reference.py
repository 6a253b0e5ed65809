"""First Laplace-Beltrami eigenvalues of a mesh by lapy (linear FEM, consistent mass), the
reference that crates/descriptors/tests/lapy_reference.rs compares tisim against.

    pip install lapy
    python3 scripts/lapy_reference.py ../shared/data/tosca/david0.off 21 > crates/descriptors/tests/fixtures/david0-lapy.txt
"""
import sys
import time

import numpy as np
from off_mesh import read_off
from lapy import Solver, TriaMesh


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
