"""The break model: sequential binary breakup of fragments (an irregular primitive mosaic).

Start from cells (the cut model's, or a single cube). At every generation each
*active* fragment breaks with probability ``min(1, p_scale · (1 − y1·y2))``,
``y1 = b/a`` and ``y2 = c/b`` its axis ratios from the principal extents
a ≥ b ≥ c; a fragment that does not break keeps its size to the end
(Domokos et al. 2020, Methods and SI Section 5, after Domokos et al. 2015).
A breaking fragment is cut by a plane near its centre of mass, roughly
perpendicular to its largest extent: normal = a-axis + ``spread`` · N(0, I)
(renormalized), point = centre + ``spread`` · N(0, 1) · (a, b, c)/4 along the
axes. Both halves stay active. Fragments below ``min_volume`` never break.
A single input cell (the lone cube: a = b = c, probability 0) is broken in the
first generation whatever its probability, so that the process can begin from it.
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicTypeError, MosaicValueError

from ._extents import principal_extents
from .cells import Cells
from .cut import _count, check_keep, cut_cube, random_planes
from .polytope import box, split_each

__all__ = ["break_cells", "break_model", "break_probability"]


def break_probability(cells: Cells, *, p_scale: float = 1.0) -> np.ndarray:
    """``min(1, p_scale · (1 − y1·y2))`` for every cell, from its principal extents.

    >>> from mosaic3d.polytope import box
    >>> float(break_probability(box(hi=(4, 2, 1)))[0])
    0.75
    """
    ext, _ = principal_extents(cells)
    y1y2 = ext[:, 2] / np.maximum(ext[:, 0], np.finfo(float).tiny)   # (b/a)(c/b) = c/a
    return np.clip(p_scale * (1.0 - y1y2), 0.0, 1.0)


def _nonneg(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise MosaicTypeError(f"{name} must be a number; got {value!r}")
    if not np.isfinite(value) or value < 0:
        raise MosaicValueError(f"{name} must be a finite number ≥ 0; got {value}")
    return float(value)


def break_cells(cells: Cells, *, generations: int = 8, p_scale: float = 1.0, min_volume: float = 0.0,
                spread: float = 0.25, rng=None) -> Cells:
    """Run the breakup on ``cells`` for ``generations`` steps (all cells start active).

    Parameters
    ----------
    cells : Cells
    generations : int
        Number of breakup steps (≥ 0).
    p_scale : float
        Scale of the break probability ``p_scale · (1 − y1·y2)``, clipped to [0, 1].
    min_volume : float
        Fragments smaller than this never break.
    spread : float
        Randomness of the cutting plane's direction and position (0: exactly
        through the centre, perpendicular to the largest extent).
    rng : int, numpy.random.Generator or None

    Returns
    -------
    Cells
        The final fragments; volumes sum to the input's.

    Examples
    --------
    >>> from mosaic3d.polytope import box
    >>> out = break_cells(box(), generations=6, rng=1)
    >>> bool(abs(out.volume.sum() - 1) < 1e-12), out.n_cells > 1
    (True, True)
    """
    if isinstance(generations, bool) or not isinstance(generations, (int, np.integer)) or generations < 0:
        raise MosaicValueError(f"generations must be an integer ≥ 0; got {generations!r}")
    p_scale = _nonneg(p_scale, "p_scale")
    min_volume = _nonneg(min_volume, "min_volume")
    spread = _nonneg(spread, "spread")
    rng = np.random.default_rng(rng)
    active = np.ones(cells.n_cells, dtype=bool)
    force = cells.n_cells == 1                          # a lone body breaks once to start
    for _ in range(int(generations)):
        if not active.any():
            break
        ext, axes = principal_extents(cells)
        prob = np.ones(cells.n_cells) if force else break_probability(cells, p_scale=p_scale)
        force = False
        draw = rng.random(cells.n_cells)
        breaks = active & (draw < prob) & (cells.volume >= min_volume)
        normal = axes[:, :, 0] + spread * rng.standard_normal((cells.n_cells, 3))
        shift = spread * rng.standard_normal((cells.n_cells, 3)) * ext / 4.0
        point = cells.centroid + np.einsum("kij,kj->ki", axes, shift)
        offset = np.einsum("ij,ij->i", normal, point)
        new, parent = split_each(cells, normal, offset, where=breaks)
        was_split = np.bincount(parent, minlength=cells.n_cells) > 1
        # halves stay active; a drawn non-break freezes; a plane that missed tries again
        active = (was_split | (breaks & ~was_split))[parent]
        cells = new
    return cells


def break_model(n_planes: int = 0, *, generations: int = 8, p_scale: float = 1.0, min_volume: float = 0.0,
                spread: float = 0.25, rng=None, keep: str = "interior") -> Cells:
    """One realization: the cut model with ``n_planes`` planes (0: the unit cube), then breakup.

    ``keep="interior"`` keeps fragments with no face on the cube's boundary.

    Examples
    --------
    >>> cells = break_model(10, generations=4, rng=0, keep="all")
    >>> bool(abs(cells.volume.sum() - 1) < 1e-12)
    True
    """
    if n_planes != 0:
        if isinstance(n_planes, (int, np.integer)) and not isinstance(n_planes, bool) and n_planes < 0:
            raise MosaicValueError(f"n_planes must be at least 0 (0: the unit cube); got {n_planes}")
        _count(n_planes, "n_planes")
    check_keep(keep)
    rng = np.random.default_rng(rng)
    cells = cut_cube(*random_planes(n_planes, rng=rng)) if n_planes else box()
    cells = break_cells(cells, generations=generations, p_scale=p_scale, min_volume=min_volume,
                        spread=spread, rng=rng)
    return cells.take(cells.interior) if keep == "interior" else cells
