"""Small vector helpers shared by the DEM modules (2D and 3D with one code path).

In 2D a rotation, an angular velocity, a torque or a bending moment is a
pseudo-scalar (its z component), shape ``(B,)``; in 3D a vector, shape ``(B, 3)``.
"""

from __future__ import annotations

import numpy as np


def dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def norm(a):
    return np.sqrt(np.einsum("ij,ij->i", a, a))


def cross_vv(a, b):
    """a × b for two vectors: a pseudo-scalar in 2D, a vector in 3D (column-wise, ~2× np.cross)."""
    if a.shape[-1] == 2:
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    np.subtract(a1 * b2, a2 * b1, out=out[:, 0])
    np.subtract(a2 * b0, a0 * b2, out=out[:, 1])
    np.subtract(a0 * b1, a1 * b0, out=out[:, 2])
    return out


def cross_vp(a, p):
    """a × p for a vector and a pseudo-vector (2D: a × p ẑ)."""
    if a.shape[-1] == 2:
        return np.stack([a[:, 1] * p, -a[:, 0] * p], axis=1)
    return cross_vv(a, p)


def cross_pv(p, a):
    """p × a for a pseudo-vector and a vector (2D: p ẑ × a)."""
    if a.shape[-1] == 2:
        return np.stack([-p * a[:, 1], p * a[:, 0]], axis=1)
    return cross_vv(p, a)


def pnorm(p):
    """Magnitude of a pseudo-vector array."""
    return np.abs(p) if p.ndim == 1 else norm(p)


def minimum_image(d, box):
    """Shortest periodic image of the separations ``d`` in an orthogonal box."""
    return d - box * np.round(d / box)


def scatter(index, values, n):
    """Sum ``values`` (B,) or (B, k) into ``n`` bins by ``index`` (np.bincount, not np.add.at)."""
    if values.ndim == 1:
        return np.bincount(index, weights=values, minlength=n)
    return np.stack([np.bincount(index, weights=values[:, k], minlength=n)
                     for k in range(values.shape[1])], axis=1)


def scatter_pair(i, j, fi, fj, n):
    """Sum per-pair quantities onto both partners in one bincount per component."""
    return scatter(np.concatenate([i, j]), np.concatenate([fi, fj]), n)


def rotate(u, w, dt):
    """Rotate unit vectors ``u`` (B, d) by angular velocity ``w`` over ``dt`` (exact rotation).

    2D: ``w`` is (B,); 3D: (B, 3), Rodrigues' formula.
    """
    if u.shape[-1] == 2:
        a = w * dt
        c, s = np.cos(a), np.sin(a)
        return np.stack([c * u[:, 0] - s * u[:, 1], s * u[:, 0] + c * u[:, 1]], axis=1)
    phi = w * dt
    ang = norm(phi)
    safe = np.where(ang > 0, ang, 1.0)
    k = phi / safe[:, None]
    c, s = np.cos(ang)[:, None], np.sin(ang)[:, None]
    return u * c + cross_vv(k, u) * s + k * (dot(k, u)[:, None] * (1 - c))


def rotation_matrices(w, dt):
    """Per-particle rotation matrices (N, 3, 3) for angular velocities ``w`` over ``dt`` (Rodrigues)."""
    phi = w * dt
    ang = norm(phi)
    safe = np.where(ang > 0, ang, 1.0)
    k = phi / safe[:, None]
    c, s = np.cos(ang), np.sin(ang)
    K = np.zeros((len(w), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    R = np.einsum("n,ij->nij", c, np.eye(3)) + s[:, None, None] * K
    R += (1 - c)[:, None, None] * np.einsum("ni,nj->nij", k, k)
    return R
