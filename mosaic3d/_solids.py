"""Small exact solids for tests, doctests and demos (vertex arrays)."""

from __future__ import annotations

import numpy as np

__all__ = ["cube", "box", "tetrahedron", "prism", "octahedron", "pyramid", "random_hull", "rotation",
           "tessellated_cube"]


def cube() -> np.ndarray:
    """The unit cube [0, 1]³."""
    return np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)


def box(a: float, b: float, c: float) -> np.ndarray:
    return cube() * [a, b, c]


def tetrahedron() -> np.ndarray:
    """Regular tetrahedron of edge 2√2 centred at the origin."""
    return np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)


def prism(height: float = 1.0) -> np.ndarray:
    """Right prism over an equilateral triangle inscribed in the unit circle."""
    ang = 2 * np.pi * np.arange(3) / 3
    tri = np.column_stack([np.cos(ang), np.sin(ang)])
    return np.vstack([np.column_stack([tri, np.zeros(3)]), np.column_stack([tri, np.full(3, height)])])


def octahedron() -> np.ndarray:
    return np.vstack([np.eye(3), -np.eye(3)])


def pyramid(height: float = 1.0) -> np.ndarray:
    """Square pyramid: base [−1, 1]² at z = 0, apex at (0, 0, height)."""
    return np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0], [0, 0, height]], float)


def rotation(rng=None) -> np.ndarray:
    """A uniformly random rotation matrix."""
    rng = np.random.default_rng(rng)
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def random_hull(n: int, rng=None) -> np.ndarray:
    """``n`` random points (normal cloud): their hull is a random convex polyhedron."""
    return np.random.default_rng(rng).standard_normal((n, 3))


def tessellated_cube(m: int = 3, noise: float = 0.0, rng=None) -> np.ndarray:
    """Points of an (m+1)³ grid on the surface of the unit cube (a 'scanned' cube), with noise."""
    g = np.linspace(0, 1, m + 1)
    pts = np.array([[x, y, z] for x in g for y in g for z in g])
    pts = pts[((pts == 0) | (pts == 1)).any(axis=1)]
    return pts + noise * np.random.default_rng(rng).standard_normal(pts.shape)
