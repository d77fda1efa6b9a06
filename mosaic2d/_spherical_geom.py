"""Geometry on the unit sphere: unit vectors, vertex clustering, ring cleaning, areas, arcs.

Everything is done on 3D unit vectors; longitude and latitude appear only at
input and output. Edges are great-circle arcs between consecutive vertices,
so a ring crossing the antimeridian or looping round a pole needs no special
case (the pole points of a ring closed through the pole collapse to one
vertex and the out-and-back run along the meridian is a zero-width spike).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

__all__ = ["lonlat_to_xyz", "xyz_to_lonlat", "cluster", "clean_ring", "ring_left_area", "arc_points",
           "EXACT_RAD"]

#: Points closer than this (radians, about 6 mm on Earth) are the same point written twice.
EXACT_RAD = 1e-9


def lonlat_to_xyz(lonlat) -> np.ndarray:
    """(M, 2) degrees (lon, lat) to (M, 3) unit vectors.

    >>> lonlat_to_xyz([[0, 90], [90, 0]]).round(12).tolist()
    [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
    """
    a = np.radians(np.asarray(lonlat, dtype=float).reshape(-1, 2))
    cl = np.cos(a[:, 1])
    return np.column_stack([cl * np.cos(a[:, 0]), cl * np.sin(a[:, 0]), np.sin(a[:, 1])])


def xyz_to_lonlat(xyz) -> np.ndarray:
    """(M, 3) vectors to (M, 2) degrees (lon in [-180, 180], lat)."""
    p = np.asarray(xyz, dtype=float).reshape(-1, 3)
    p = p / np.linalg.norm(p, axis=1, keepdims=True)
    return np.degrees(np.column_stack([np.arctan2(p[:, 1], p[:, 0]), np.arcsin(np.clip(p[:, 2], -1, 1))]))


def cluster(xyz: np.ndarray, radius: float):
    """Group points closer than ``radius`` (chord ≈ angle, transitively).

    Returns
    -------
    label : (M,) ndarray of int
        Cluster of each point.
    centre : (K, 3) ndarray
        Normalized mean of each cluster.
    """
    m = xyz.shape[0]
    if m == 0:
        return np.zeros(0, np.int64), np.zeros((0, 3))
    pairs = cKDTree(xyz).query_pairs(radius, output_type="ndarray")
    g = coo_matrix((np.ones(len(pairs), np.int8), (pairs[:, 0], pairs[:, 1])), shape=(m, m))
    k, label = connected_components(g, directed=False)
    centre = np.column_stack([np.bincount(label, weights=xyz[:, j], minlength=k) for j in range(3)])
    centre /= np.linalg.norm(centre, axis=1, keepdims=True)
    return label.astype(np.int64), centre


def clean_ring(ids: np.ndarray):
    """Drop consecutive repeats and zero-width spikes from a cyclic ring of vertex ids.

    A spike is a run out and back along the same points (``a, b, a``): the tip
    ``b`` and the repeated ``a`` go, repeatedly, until none is left.

    Returns
    -------
    ids : ndarray of int
        The cleaned ring (no closing repeat; it may start at another vertex).
    n_repeats, n_spike_points : int
        How many repeated points and spike points were removed.
    spike_tips : list of int
        The vertex ids at the tips of removed spikes.

    Examples
    --------
    >>> out, rep, spk, tips = clean_ring(np.array([0, 1, 1, 2, 3, 4, 3, 5, 0]))
    >>> out.tolist(), rep, spk, tips
    ([1, 2, 3, 5, 0], 2, 2, [4])
    """
    ring = [int(i) for i in ids]
    n0 = len(ring)
    ring = [v for k, v in enumerate(ring) if v != ring[k - 1]] if ring else ring  # cyclic repeats
    while len(ring) > 1 and ring[0] == ring[-1]:
        ring.pop()
    n_repeats = n0 - len(ring)
    tips, n_spike = [], 0
    changed = True
    while changed and len(ring) >= 3:
        changed = False
        m = len(ring)
        for k in range(m):
            if ring[k - 1] == ring[(k + 1) % m]:
                tips.append(ring[k])
                # remove the tip and one copy of its base
                drop = {k, (k + 1) % m}
                ring = [v for j, v in enumerate(ring) if j not in drop]
                n_spike += 2
                changed = True
                break
    return np.asarray(ring, dtype=np.int64), n_repeats, n_spike, tips


def ring_left_area(xyz: np.ndarray) -> float:
    """Area (steradians, in [0, 4π)) of the region left of a closed ring of unit vectors.

    Sum of the signed solid angles of the triangles (c, p_i, p_i+1) from a
    reference point c off the ring (Van Oosterom & Strackee), taken modulo 4π.

    >>> import numpy as np
    >>> octant = lonlat_to_xyz([[0, 0], [90, 0], [0, 90]])   # counter-clockwise seen from outside
    >>> round(ring_left_area(octant) / (4 * np.pi), 12)
    0.125
    """
    p = np.asarray(xyz, dtype=float)
    c = p.mean(axis=0)
    if np.linalg.norm(c) < 1e-3:  # a ring near a great circle: any point well off it will do
        c = np.cross(p[0], p[len(p) // 3]) + 1e-3 * p[0]
    c = c / np.linalg.norm(c)
    a, b = p, np.roll(p, -1, axis=0)
    num = np.einsum("ij,ij->i", np.broadcast_to(c, a.shape), np.cross(a, b))
    den = 1 + a @ c + b @ c + np.einsum("ij,ij->i", a, b)
    total = float(np.sum(2 * np.arctan2(num, den)))
    return total % (4 * np.pi)


def arc_points(a: np.ndarray, b: np.ndarray, *, step_rad: float = 0.02) -> np.ndarray:
    """Points along the great-circle arc from unit vector ``a`` to ``b`` (for drawing)."""
    ang = float(np.arccos(np.clip(a @ b, -1, 1)))
    k = max(2, int(np.ceil(ang / step_rad)) + 1)
    if ang < 1e-12:
        return np.vstack([a, b])
    t = np.linspace(0, 1, k)[:, None]
    return (np.sin((1 - t) * ang) * a + np.sin(t * ang) * b) / np.sin(ang)
