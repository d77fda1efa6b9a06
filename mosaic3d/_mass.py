"""Mass properties of many polyhedra at once: volume, centre of mass, second moments, face areas.

Each face is fanned into triangles from its first corner and each triangle is
joined to a reference point of its polyhedron (its vertex mean, which keeps
the sums well conditioned) into a signed tetrahedron; sums over tetrahedra are
scattered per polyhedron with ``np.bincount``.
"""

from __future__ import annotations

import numpy as np

from .polyhedra import Polyhedra


def _fan(p: Polyhedra):
    """(T,) corner triples (first, i, i+1) of the fan triangulation of every face."""
    first = p.face_offsets[:-1][p.corner_face]
    # corner c with c != first and next(c) != first forms triangle (first, c, next(c))
    sel = (np.arange(len(p.corners)) != first) & (p.next != first)
    c = np.flatnonzero(sel)
    return first[c], c, p.next[c]


def reference_points(p: Polyhedra) -> np.ndarray:
    """(K, 3) vertex mean of every polyhedron."""
    cnt = np.maximum(p.n_vertices, 1)[:, None]
    return np.stack([np.bincount(p.vertex_cell, p.vertices[:, d], minlength=len(p))
                     for d in range(3)], 1) / cnt


def face_areas(p: Polyhedra) -> np.ndarray:
    """(F,) area of every face."""
    a, b, c = _fan(p)
    x = p.vertices[p.corners]
    cr = np.cross(x[b] - x[a], x[c] - x[a])
    area = 0.5 * np.einsum("ij,ij->i", cr, p.normals[p.corner_face[a]])
    return np.bincount(p.corner_face[a], area, minlength=len(p.face_size))


def mass_properties(p: Polyhedra):
    """Volume (K,), centre of mass (K, 3) and central second moments (K, 3, 3) ∫(x−g)(x−g)ᵀ dV."""
    k = len(p)
    ref = reference_points(p)
    a, b, c = _fan(p)
    cell = p.corner_cell[a]
    x = p.vertices[p.corners] - ref[p.corner_cell]
    xa, xb, xc = x[a], x[b], x[c]
    vol6 = np.einsum("ij,ij->i", xa, np.cross(xb, xc))
    vol = vol6 / 6.0
    volume = np.bincount(cell, vol, minlength=k)
    s = xa + xb + xc  # the fourth vertex is the reference point, at the origin
    mom1 = np.stack([np.bincount(cell, vol * s[:, d], minlength=k) for d in range(3)], 1) / 4.0
    safe = np.where(volume > 0, volume, 1.0)
    g = mom1 / safe[:, None]
    # ∫ x xᵀ over a tetrahedron with a vertex at 0: V/20 (Σ v vᵀ + s sᵀ)
    m2 = np.einsum("ti,tj->tij", xa, xa) + np.einsum("ti,tj->tij", xb, xb) \
        + np.einsum("ti,tj->tij", xc, xc) + np.einsum("ti,tj->tij", s, s)
    m2 *= (vol / 20.0)[:, None, None]
    second = np.zeros((k, 3, 3))
    for i in range(3):
        for j in range(i, 3):
            second[:, i, j] = second[:, j, i] = np.bincount(cell, m2[:, i, j], minlength=k)
    central = second - volume[:, None, None] * np.einsum("ki,kj->kij", g, g)
    return volume, g + ref, central
