"""tisim: topology-invariant similarity of nonrigid shapes (Bronstein, Bronstein and Kimmel 2009).

The methods of the ``tisim`` runner on numpy arrays: GMDS (the Gromov-Hausdorff distance), the
joint intrinsic-extrinsic distance and its Pareto frontier, ICP, shape-DNA and D2; geodesics and
sampling; ROC, retrieval scores and classical MDS; and a run's results folder as arrays.

Every method takes the keys of a config's ``[[methods]]`` entry as keyword arguments, with the
same defaults (``tisim.method_keys("gmds")`` lists them), and gives the numbers ``tisim run``
gives. Shapes are ``tisim.Shape`` objects or ``(vertices, faces)`` tuples; a ``tisim.Session``
keeps what a shape's preparation computed, so comparing it against many others prepares it once.

Conventions of every function:

- Vertices are ``(n, 3)`` and faces ``(m, 3)`` arrays (or anything ``numpy.asarray`` takes) in
  any memory order or stride. Vertices of another real type are converted to float64; faces
  must be integers of any width (floats raise ``TypeError``). A wrong shape raises
  ``ValueError``.
- A wrong key or value raises ``ValueError`` naming it. A mesh that cannot be read or built
  raises ``MeshError`` (the file and line, or the problem); a method that fails on a shape or
  pair (a shape of several components for GMDS or the joint distance, say) raises
  ``MethodError``; both are ``tisim.Error``.
- Every computation releases the GIL, so threads run calls side by side.

``tisim.__version__`` names the code the native module was built from, as ``tisim --version``
and every results folder's manifest do: ``0.1.0+git.REVISION`` (PEP 440's local version), with
``.modified`` where the build had uncommitted changes.
"""

from ._tisim import (
    __version__,
    Error,
    MeshError,
    MethodError,
    Session,
    Shape,
    classical_mds,
    d2,
    farthest_point_samples,
    geodesic_distances,
    gmds,
    icp,
    joint_frontier,
    method_keys,
    read_mesh,
    retrieval_scores,
    roc,
    run,
    sample_mesh,
    shape_dna,
    shape_dna_distance,
)
from .results import Results, read_results

__all__ = [
    "Error",
    "MeshError",
    "MethodError",
    "Results",
    "Session",
    "Shape",
    "classical_mds",
    "d2",
    "farthest_point_samples",
    "geodesic_distances",
    "gmds",
    "icp",
    "joint_frontier",
    "method_keys",
    "read_mesh",
    "read_results",
    "retrieval_scores",
    "roc",
    "run",
    "sample_mesh",
    "shape_dna",
    "shape_dna_distance",
]
