"""Attractor classification: which attractor of the global chart a report is nearest to."""

from __future__ import annotations

import math

from .errors import MosaicValueError
from .reference import ATTRACTORS_2D, ATTRACTORS_3D

__all__ = ["attractor", "distance_to_segment"]


def distance_to_segment(point, a, b) -> float:
    """Euclidean distance from ``point`` to the segment ``a``–``b``.

    >>> distance_to_segment((3, 5), (2, 4), (4, 4))
    1.0
    >>> distance_to_segment((1, 4), (2, 4), (4, 4))
    1.0
    """
    (x, y), (ax, ay), (bx, by) = point, a, b
    dx, dy = bx - ax, by - ay
    t = ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)
    t = min(1.0, max(0.0, t))
    return math.hypot(x - (ax + t * dx), y - (ay + t * dy))


def attractor(report) -> dict:
    """Nearest attractor of a report (or a dict with its keys) and the distance to it.

    2D (planar, spherical): in the symbolic plane [n̄, v̄], the Platonic line
    v̄ = 4 (the segment from [2, 4] to [4, 4]) and the Voronoi point [3, 6].
    3D: in the Euler plane [f̄, v̄] (or the symbolic plane when only n̄ is
    known): primitive, columnar and Poisson–Voronoi.

    Returns
    -------
    dict
        ``{"name", "distance", "plane", "distances": {name: distance}}``.

    Examples
    --------
    >>> attractor({"kind": "planar", "n_mean": 2.76, "v_mean": 4.19})["name"]
    'platonic'
    >>> attractor({"kind": "polyhedral", "f_mean": 15.2, "v_mean": 26.5})["name"]
    'voronoi'
    """
    from .report import empty_reason

    get = report.get if isinstance(report, dict) else lambda k, d=None: getattr(report, k, d)
    kind, n, v, f = get("kind"), get("n_mean"), get("v_mean"), get("f_mean")
    empty = empty_reason(report)
    if empty:  # a mean over no interior node, cell or fragment is a placeholder 0, not a place on the chart
        raise MosaicValueError(f"{empty}: the report's means are placeholders, not a place on the chart")
    if kind in ("planar", "spherical"):
        if n is None or v is None or (n == 0 and v == 0):
            raise MosaicValueError("a 2D report needs n_mean and v_mean to place it on the chart")
        plane = "symbolic"
        d = {
            "platonic": distance_to_segment((n, v), *ATTRACTORS_2D["platonic"]["segment"]),
            "voronoi": math.dist((n, v), ATTRACTORS_2D["voronoi"]["point"]),
        }
    elif kind == "polyhedral":
        if f is not None and v is not None and (f or v):
            plane, point = "euler", (f, v)
        elif n is not None and v is not None:
            plane, point = "symbolic", (n, v)
        else:
            raise MosaicValueError("a 3D report needs f_mean and v_mean (or n_mean and v_mean)")
        d = {name: math.dist(point, a[plane]) for name, a in ATTRACTORS_3D.items()}
    else:
        raise MosaicValueError(f"unknown report kind {kind!r}")
    name = min(d, key=d.get)
    return {"name": name, "distance": d[name], "plane": plane, "distances": d}
