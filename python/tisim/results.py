"""A run's results folder (``tisim run CONFIG`` writes ``RESULTS/NAME/``) as numpy arrays."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Union

import numpy as np


@dataclass
class Results:
    """What a run wrote: its shapes, each method's matrices and its summary.

    ``distances[name]`` is the symmetric matrix a method's ROC and MDS used and
    ``directed[name]`` the matrix before symmetrisation (for the directed methods: ICP and the
    joint distance), both in the order of ``names``. ``summary[name]`` is the row of
    ``summary.csv`` (``eer_percent``, ``auc``, ...), as floats. ``n_components`` is None for a
    folder written before ``shapes.csv`` had that column.
    """

    folder: Path
    names: List[str]
    classes: List[str]
    welded: np.ndarray
    n_components: Optional[np.ndarray]
    distances: Dict[str, np.ndarray] = field(default_factory=dict)
    directed: Dict[str, np.ndarray] = field(default_factory=dict)
    summary: Dict[str, Dict[str, float]] = field(default_factory=dict)

    @property
    def methods(self) -> List[str]:
        """The methods, in the order of the run's config."""
        return list(self.distances)


def read_results(folder: Union[str, Path]) -> Results:
    """Reads a results folder (``results/default``, say): ``shapes.csv``, ``distances/*.npy``
    and ``summary.csv``. Raises ``FileNotFoundError`` naming the file a folder lacks."""
    folder = Path(folder)
    shapes = folder / "shapes.csv"
    if not shapes.is_file():
        raise FileNotFoundError(f"{shapes}: not a tisim results folder (no shapes.csv)")
    with shapes.open(newline="") as f:
        rows = list(csv.DictReader(f))
    results = Results(
        folder=folder,
        names=[r["name"] for r in rows],
        classes=[r["class"] for r in rows],
        welded=np.array([r["welded"] == "true" for r in rows], dtype=bool),
        n_components=(
            np.array([int(r["n_components"]) for r in rows], dtype=np.int64)
            if rows and "n_components" in rows[0]
            else None
        ),
    )
    summary = folder / "summary.csv"
    order: List[str] = []
    if summary.is_file():
        with summary.open(newline="") as f:
            for row in csv.DictReader(f):
                name = row.pop("method")
                order.append(name)
                results.summary[name] = {k: float(v) for k, v in row.items() if v != ""}
    found = sorted((folder / "distances").glob("*.npy"))
    if not found:
        raise FileNotFoundError(f"{folder / 'distances'}: no distance matrices (*.npy)")
    n = len(results.names)
    for path in found:
        matrix = np.load(path)
        if matrix.shape != (n, n):
            raise ValueError(f"{path}: a {matrix.shape} matrix for {n} shapes in shapes.csv")
        if path.stem.endswith(".directed"):
            results.directed[path.stem[: -len(".directed")]] = matrix
        else:
            results.distances[path.stem] = matrix
    rank = {name: k for k, name in enumerate(order)}
    results.distances = dict(
        sorted(results.distances.items(), key=lambda kv: (rank.get(kv[0], len(rank)), kv[0]))
    )
    return results
