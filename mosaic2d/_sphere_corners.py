"""Corners of spherical cells by angle (geometric mode on the sphere).

At a node, a cell's interior angle is measured in the tangent plane between
the great-circle directions to the ring's neighbouring vertices, with the ring
oriented counter-clockwise seen from outside; the parts of a cell split
through the node add up. A corner is an angle below 180° − θ_straight, as in
the plane (DESIGN.md).
"""

from __future__ import annotations

import numpy as np

__all__ = ["corner_counts"]


def _tangent_angle(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Direction (radians, counter-clockwise seen from outside) from unit vectors x towards p."""
    # a fixed tangent frame per point: e1 from the axis least aligned with x
    axis = np.eye(3)[np.argmin(np.abs(x), axis=1)]
    e1 = np.cross(x, axis)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(x, e1)
    d = p - np.einsum("ij,ij->i", p, x)[:, None] * x
    return np.arctan2(np.einsum("ij,ij->i", d, e2), np.einsum("ij,ij->i", d, e1))


def corner_counts(rings, flip, ring_cell, xyz, is_node, n_at, n_cells: int, straight_tol: float):
    """Nodal degree, regularity and cell degree from interior angles.

    Returns
    -------
    n : (V,) int, corners at each node (V = number of nodes, in vertex order)
    regular : (V,) bool, every cell meeting there has a corner
    v : (n_cells,) int, corners of each cell
    """
    x_idx, a_idx, b_idx, cells = [], [], [], []
    for r, ids in enumerate(rings):
        at = is_node[ids]
        if not at.any():
            continue
        prev, nxt = np.roll(ids, 1), np.roll(ids, -1)
        if flip[r]:  # walk it counter-clockwise: swap the neighbours
            prev, nxt = nxt, prev
        x_idx.append(ids[at])
        a_idx.append(prev[at])
        b_idx.append(nxt[at])
        cells.append(np.full(int(at.sum()), ring_cell[r]))
    k = xyz.shape[0]
    if not x_idx:
        return np.zeros(int(is_node.sum()), np.int64), np.zeros(0, bool), np.zeros(n_cells, np.int64)
    x_idx, a_idx, b_idx, cells = map(np.concatenate, (x_idx, a_idx, b_idx, cells))
    x = xyz[x_idx]
    angle = np.mod(_tangent_angle(x, xyz[a_idx]) - _tangent_angle(x, xyz[b_idx]), 2 * np.pi)
    key, inv = np.unique(x_idx * n_cells + cells, return_inverse=True)
    total = np.bincount(inv.ravel(), weights=angle, minlength=key.size)
    corner = total < np.pi - np.radians(straight_tol)
    vert, cell = key // n_cells, key % n_cells
    n_all = np.bincount(vert[corner], minlength=k)
    v = np.bincount(cell[corner], minlength=n_cells)
    nodes = np.flatnonzero(is_node)
    return n_all[nodes].astype(np.int64), n_all[nodes] == n_at[nodes], v.astype(np.int64)
