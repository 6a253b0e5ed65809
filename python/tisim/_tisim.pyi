"""Type stubs of tisim's native module (python/src/lib.rs), for editors and type checkers.

Method keywords (``**keys``) are the keys of a config's ``[[methods]]`` entry of that kind, with
its defaults: ``tisim.method_keys(kind)`` lists them.
"""

from os import PathLike
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Path = Union[str, PathLike]
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

__version__: str

class Error(Exception):
    """An error of tisim's libraries or runner (the base of MeshError and MethodError)."""

class MeshError(Error):
    """A mesh that cannot be read or built: the file and line, or the face, and the problem."""

class MethodError(Error):
    """A method that failed on a shape or pair, with the runner's message."""

class Shape:
    """A shape as the runner holds it: repaired, decimated and scaled as a ``[preprocess]`` table says."""

    def __init__(
        self,
        vertices: ArrayLike,
        faces: ArrayLike,
        name: Optional[str] = None,
        scale: Optional[str] = None,
        components: Optional[str] = None,
        decimate: Optional[int] = None,
    ) -> None: ...
    @staticmethod
    def read(
        path: Path,
        scale: Optional[str] = None,
        components: Optional[str] = None,
        decimate: Optional[int] = None,
    ) -> "Shape": ...
    @property
    def name(self) -> str: ...
    @property
    def vertices(self) -> FloatArray: ...
    @property
    def faces(self) -> IntArray: ...
    @property
    def n_components(self) -> int: ...
    @property
    def scale_factor(self) -> float: ...
    @property
    def repairs(self) -> str: ...

ShapeLike = Union[Shape, Tuple[ArrayLike, ArrayLike]]

class Session:
    """Keeps shapes' descriptions and pairs' records: in memory, or in a cache folder."""

    def __init__(self, cache: Optional[Path] = None, seed: int = 1) -> None: ...
    def copy(self) -> "Session": ...
    def prepare(
        self,
        shape: ShapeLike,
        kind: str,
        icp: Optional[Dict[str, Any]] = None,
        gmds: Optional[Dict[str, Any]] = None,
        **keys: Any,
    ) -> None: ...

def read_mesh(path: Path) -> Tuple[FloatArray, IntArray]: ...
def geodesic_distances(
    vertices: ArrayLike, faces: ArrayLike, sources: Sequence[int], geodesic: str = "fast-marching"
) -> FloatArray: ...
def farthest_point_samples(
    vertices: ArrayLike, faces: ArrayLike, n_samples: int, geodesic: str = "fast-marching"
) -> IntArray: ...
def sample_mesh(
    vertices: ArrayLike,
    faces: ArrayLike,
    n_samples: int,
    geodesic: str = "fast-marching",
    distances_on: str = "surface",
) -> Tuple[IntArray, IntArray, FloatArray]: ...
def icp(probe: ShapeLike, model: ShapeLike, session: Optional[Session] = None, **keys: Any) -> Dict[str, Any]: ...
def d2(probe: ShapeLike, model: ShapeLike, session: Optional[Session] = None, **keys: Any) -> float: ...
def shape_dna(
    shape: Union[ShapeLike, ArrayLike],
    faces: Optional[ArrayLike] = None,
    session: Optional[Session] = None,
    **keys: Any,
) -> FloatArray: ...
def shape_dna_distance(
    probe: ShapeLike, model: ShapeLike, session: Optional[Session] = None, **keys: Any
) -> float: ...
def gmds(probe: ShapeLike, model: ShapeLike, session: Optional[Session] = None, **keys: Any) -> Dict[str, Any]: ...
def joint_frontier(
    probe: ShapeLike,
    model: ShapeLike,
    session: Optional[Session] = None,
    icp: Optional[Dict[str, Any]] = None,
    gmds: Optional[Dict[str, Any]] = None,
    **keys: Any,
) -> Dict[str, Any]: ...
def method_keys(kind: str, **keys: Any) -> Dict[str, Any]: ...
def roc(d: ArrayLike, labels: Sequence[Any]) -> Dict[str, Any]: ...
def retrieval_scores(d: ArrayLike, labels: Sequence[Any]) -> Dict[str, Any]: ...
def classical_mds(d: ArrayLike, dimension: int = 2) -> Tuple[FloatArray, FloatArray, float]: ...
def native_seconds(
    what: str, probe: ShapeLike, model: ShapeLike, session: Session, **keys: Any
) -> float: ...
def run(config: Path, results: Path = "results", data_dir: Optional[Path] = None) -> str: ...
