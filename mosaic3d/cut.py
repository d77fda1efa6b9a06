"""The cut model: the unit cube cut by N random planes (a regular primitive mosaic).

Each plane passes through a uniform random point of the unit cube with a
uniform random normal direction (Domokos et al. 2020, SI Section 5). Cells
with no face on the cube's boundary are *interior*; the paper averages over
those.
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicTypeError, MosaicValueError

from ._split import split_kernel
from .cells import Cells
from .polytope import add_planes, box

__all__ = ["cut_model", "random_planes", "cut_cube", "KEEP", "expected_cells"]

KEEP = ("interior", "all")


def _count(value, name: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise MosaicTypeError(f"{name} must be an integer; got {value!r}")
    if value < 1:
        raise MosaicValueError(f"{name} must be at least 1; got {value}")
    return int(value)


def check_keep(keep: str) -> str:
    if keep not in KEEP:
        raise MosaicValueError(f"keep must be one of {KEEP}; got {keep!r}")
    return keep


def random_planes(n_planes: int, *, rng=None) -> tuple[np.ndarray, np.ndarray]:
    """N planes through uniform points of the unit cube with uniform random normals.

    Returns ``(normals (N, 3), offsets (N,))`` with unit normals: plane i is
    ``normals[i] · x = offsets[i]``.

    >>> n, d = random_planes(4, rng=1)
    >>> n.shape, bool(np.allclose(np.linalg.norm(n, axis=1), 1))
    ((4, 3), True)
    """
    n_planes = _count(n_planes, "n_planes")
    rng = np.random.default_rng(rng)
    point = rng.random((n_planes, 3))
    normal = rng.standard_normal((n_planes, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    return normal, np.einsum("ij,ij->i", normal, point)


def cut_cube(normals, offsets) -> Cells:
    """All cells of the unit cube cut by the given planes (one vectorized split per plane)."""
    normals = np.asarray(normals, dtype=np.float64)
    offsets = np.asarray(offsets, dtype=np.float64)
    cells, ids = add_planes(box(), normals, offsets)
    for n, d, pid in zip(normals, offsets, ids):
        cells, _, _ = split_kernel(cells, n, d, int(pid), span=1.0)   # no cell outgrows the cube
    return cells


def cut_model(n_planes: int, *, rng=None, keep: str = "interior") -> Cells:
    """One realization of the cut model.

    Parameters
    ----------
    n_planes : int
        Number N of random planes (≥ 1).
    rng : int, numpy.random.Generator or None
        Seed or generator; same seed, same cells.
    keep : {"interior", "all"}
        Keep only cells with no face on the cube's boundary (the paper's rule), or all.

    Returns
    -------
    Cells
        Exact polytopes; ``cells.f``, ``cells.v``, ``cells.volume``, ``cells.interior``.

    Examples
    --------
    >>> cells = cut_model(20, rng=0, keep="all")
    >>> bool(abs(cells.volume.sum() - 1) < 1e-12), bool(np.all(cells.v == 2 * cells.f - 4))
    (True, True)
    >>> inner = cut_model(20, rng=0)
    >>> bool(inner.interior.all()), inner.n_cells == int(cells.interior.sum())
    (True, True)
    """
    n_planes = _count(n_planes, "n_planes")
    check_keep(keep)
    cells = cut_cube(*random_planes(n_planes, rng=rng))
    return cells.take(cells.interior) if keep == "interior" else cells


def expected_cells(n_planes: int) -> float:
    """Rough expected number of all cells of one realization (for cost estimates).

    A plane arrangement in general position inside a convex body has
    1 + N + (pairs meeting inside) + (triples meeting inside) cells; the
    fractions meeting inside the cube were fitted to simulations
    (≈ 0.95 of pairs, ≈ 0.32 of triples; within ~15% for N ≥ 10).

    >>> round(expected_cells(50))
    7487
    """
    n = float(n_planes)
    return 1 + n + 0.95 * n * (n - 1) / 2 + 0.32 * n * (n - 1) * (n - 2) / 6
