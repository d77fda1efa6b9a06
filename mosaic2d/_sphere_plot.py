"""Overlay of a spherical mosaic on a global map (Mollweide): cell outlines, nodes by degree, v labels."""

from __future__ import annotations

import numpy as np

from ._spherical_geom import arc_points, xyz_to_lonlat

__all__ = ["plot_sphere_overlay"]


def _split_at_antimeridian(ll: np.ndarray):
    """Break a lon/lat polyline where it jumps across ±180° (drawing only)."""
    jump = np.flatnonzero(np.abs(np.diff(ll[:, 0])) > 180) + 1
    return np.split(ll, jump)


def plot_sphere_overlay(mosaic, path, *, title: str = "") -> None:
    """Draw cells (great-circle outlines), nodes coloured by degree and each cell's v; write atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from globalchart._io import atomic_path

    geo = mosaic.geometry
    xyz = geo["xyz"]
    fig = plt.figure(figsize=(12, 6.5), dpi=120)
    ax = fig.add_subplot(111, projection="mollweide")
    for ids in geo["rings"]:
        pts = xyz[np.append(ids, ids[0])]
        arc = np.vstack([arc_points(pts[i], pts[i + 1]) for i in range(len(pts) - 1)])
        for part in _split_at_antimeridian(xyz_to_lonlat(arc)):
            ax.plot(np.radians(part[:, 0]), np.radians(part[:, 1]), color="0.25", lw=0.6)
    import matplotlib

    n = mosaic.nodes["n"]
    lo, hi = int(n.min(initial=3)), int(n.max(initial=3))  # one colour per degree that occurs
    cmap = matplotlib.colormaps["plasma"].resampled(hi - lo + 1)
    sc = ax.scatter(np.radians(mosaic.nodes["lon"]), np.radians(mosaic.nodes["lat"]), c=n, s=16,
                    cmap=cmap, vmin=lo - 0.5, vmax=hi + 0.5, zorder=3)
    fig.colorbar(sc, ax=ax, shrink=0.6, pad=0.02, label="node degree n", ticks=range(lo, hi + 1))
    for name, v, lon, lat in zip(mosaic.cells["name"], mosaic.cells["v"], mosaic.cells["lon"],
                                 mosaic.cells["lat"]):
        ax.text(np.radians(lon), np.radians(lat), f"{name}\n{v}", fontsize=5.5, ha="center", va="center",
                color="tab:blue")
    ax.grid(True, lw=0.3)
    ax.set_xticklabels([])
    ax.set_title(title or "spherical mosaic", pad=12)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, bbox_inches="tight")
    plt.close(fig)
