"""Exact 3D mosaics sampled by a random cloud of unit density, as a DEM sample would be: the yardstick of
the section reader (bench/dem_threshold.py calibrates ``dem.pattern.Y_SHARE`` on them; tests use them)."""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicValueError

KINDS = ("voronoi", "primitive", "columnar")


def cloud_mosaic(kind: str, rng, *, side: float = 16.0, points: int = 4000):
    """Points, box and cell labels of an exact periodic mosaic: Poisson–Voronoi (60 cells), primitive
    (three periodic slabs per axis: boxes) or columnar (10 Voronoi prisms along z, cut once across)."""
    if kind not in KINDS:
        raise MosaicValueError(f"kind must be one of {KINDS}; got {kind!r}")
    g = np.random.default_rng(rng)
    L = float(side)
    pts = g.random((points, 3)) * L
    box = np.full(3, L)
    if kind == "primitive":
        lab = np.zeros(len(pts), np.int64)
        for k in range(9):
            lab = lab * 2 + ((pts[:, k % 3] - g.random() * L) % L < L / 2)
        return pts, box, np.unique(lab, return_inverse=True)[1]
    axes = 3 if kind == "voronoi" else 2
    seeds = g.random((60 if kind == "voronoi" else 10, axes)) * L
    d = pts[:, None, :axes] - seeds[None]
    d -= L * np.round(d / L)
    cell = np.argmin((d**2).sum(-1), 1)
    return pts, box, cell if kind == "voronoi" else cell * 2 + ((pts[:, 2] % L) < L / 2)
