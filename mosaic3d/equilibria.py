"""Static equilibria of homogeneous convex polyhedra (and of any given centre of mass).

A point x of the surface is an equilibrium when the plane through x orthogonal
to x − G supports the body (G the centre of mass). On a convex polyhedron:

- **stable** points S lie on faces: the foot of the perpendicular from G lies
  inside the face, i.e. G is on the inner side of every plane through an edge of
  the face orthogonal to it;
- **unstable** points U are vertices p with (q − p)·(p − G) < 0 for every
  neighbour q (G − p lies inside the vertex's normal cone);
- **saddles** lie on edges: the point of the edge closest to G is interior to
  the edge and the distance |x − G| decreases into both faces. A vertex with four
  or more faces can also be a (non-smooth) saddle: going around it, the sign of the
  derivative of |x − G| along its edges changes 2k times; k ≥ 2 makes a saddle of
  index 1 − k, counted k − 1 times in ``H_vertex``.

With these counts the Poincaré–Hopf formula S + U − H = 2 (H = edge + vertex
saddles) holds for every G in general position; :func:`equilibria` reports it.

Everything is a numpy expression over the corners (darts) of all polyhedra, with a
trailing axis of T trial centres for the σ0 jitter of :func:`jittered_equilibria`.
"""

from __future__ import annotations

import numpy as np

from .polyhedra import Polyhedra

__all__ = ["equilibria", "jittered_equilibria"]

_BUDGET = 2_000_000  # corners × trials per chunk (memory ~ 30 arrays of this many floats)


def _elementwise(p: Polyhedra, g: np.ndarray):
    """Per face/vertex/edge booleans for centres ``g`` of shape (K, T, 3).

    Returns stable (F, T), unstable (M, T), vertex-saddle multiplicity (M, T), edge saddle (E, T).
    """
    x = p.vertices
    a = x[p.corners]
    e = x[p.head] - a
    m = np.cross(p.normals[p.corner_face], e)  # in-face normal of each dart, pointing into its face
    gc = g[p.corner_cell]                      # (C, T, 3)
    val = np.einsum("ctk,ck->ct", gc, m) - np.einsum("ck,ck->c", a, m)[:, None]
    stable = np.minimum.reduceat(val, p.face_offsets[:-1], axis=0) > 0 if len(val) else val[:0] > 0
    r = a[:, None, :] - gc                     # p − G at the dart's tail
    neg_next = np.einsum("ck,ctk->ct", e, r) < 0
    neg_prev = neg_next[p.rev[p.prev]]  # the dart tail→prev is the reverse of prev's dart
    order = np.argsort(p.corners, kind="stable")
    starts = np.searchsorted(p.corners[order], np.arange(len(x)))
    if len(order):
        unstable = np.logical_and.reduceat(neg_next[order], starts, axis=0)
        changes = np.add.reduceat((neg_next != neg_prev)[order].astype(np.int64), starts, axis=0)
    else:
        unstable = np.zeros((0, g.shape[1]), bool)
        changes = np.zeros((0, g.shape[1]), np.int64)
    hv = np.maximum(changes // 2 - 1, 0)
    k = p.edge_darts
    kr = p.rev[k]
    ek = e[k]
    t = np.einsum("ctk,ck->ct", gc[k] - a[k][:, None, :], ek) / np.einsum("ck,ck->c", ek, ek)[:, None]
    u = a[k][:, None, :] + t[..., None] * ek[:, None, :] - gc[k]
    saddle = (t > 0) & (t < 1) & (np.einsum("ctk,ck->ct", u, m[k]) < 0) \
        & (np.einsum("ctk,ck->ct", u, m[kr]) < 0)
    return stable, unstable, hv, saddle


def _per_cell(values, offsets):
    """Sum the rows of ``values`` (N, ...) per cell given the cell offsets (K + 1,)."""
    if len(values) == 0:
        return np.zeros((len(offsets) - 1,) + values.shape[1:], np.int64)
    cum = np.concatenate([np.zeros((1,) + values.shape[1:], np.int64), np.cumsum(values, axis=0)])
    return cum[offsets[1:]] - cum[offsets[:-1]]


def _edge_offsets(p: Polyhedra) -> np.ndarray:
    return np.searchsorted(p.edge_cell, np.arange(len(p) + 1))


def _chunks(p: Polyhedra, trials: int):
    """Cell ranges whose corners × trials stay within the memory budget."""
    cpc = np.diff(p.face_offsets[p.cell_face_offsets])  # corners per cell
    cum = np.concatenate([[0], np.cumsum(cpc)])
    per = max(_BUDGET // max(trials, 1), 1)
    i = 0
    while i < len(p):
        j = int(np.searchsorted(cum, cum[i] + per, side="right")) - 1
        j = max(j, i + 1)
        yield i, min(j, len(p))
        i = j


def equilibria(p: Polyhedra, centers=None) -> dict:
    """Numbers of static equilibria of every polyhedron.

    Parameters
    ----------
    p : Polyhedra
    centers : (K, 3) array_like of float, optional
        Centres of mass (default: of the homogeneous solids).

    Returns
    -------
    dict of (K,) ndarray
        ``S`` (stable), ``U`` (unstable), ``H`` (saddles: on edges plus
        ``H_vertex`` at vertices) and ``poincare`` (S + U − H, 2 in general position).

    Examples
    --------
    >>> import numpy as np
    >>> from mosaic3d.polyhedra import from_points
    >>> cube = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    >>> eq = equilibria(from_points([cube])[0])
    >>> [int(eq[k][0]) for k in ("S", "U", "H", "poincare")]
    [6, 8, 12, 2]
    """
    if centers is None:
        from ._mass import mass_properties

        centers = mass_properties(p)[1]
    g = np.asarray(centers, dtype=float).reshape(len(p), 1, 3)
    out = {k: np.zeros(len(p), np.int64) for k in ("S", "U", "H", "H_vertex")}
    for i, j in _chunks(p, 1):
        q = p.subset(np.arange(i, j)) if (i, j) != (0, len(p)) else p
        st, un, hv, sa = _elementwise(q, g[i:j])
        out["S"][i:j] = _per_cell(st, q.cell_face_offsets)[:, 0]
        out["U"][i:j] = _per_cell(un, q.vertex_offsets)[:, 0]
        out["H_vertex"][i:j] = _per_cell(hv, q.vertex_offsets)[:, 0]
        out["H"][i:j] = _per_cell(sa, _edge_offsets(q))[:, 0] + out["H_vertex"][i:j]
    out["poincare"] = out["S"] + out["U"] - out["H"]
    return out


def jittered_equilibria(p: Polyhedra, sigma0: float, *, trials: int = 100, threshold: float = 0.95,
                        centers=None, axes=None, lengths=None, rng=None) -> dict:
    """S and U as a careful experimenter finds them: equilibria that survive a jittered centre.

    The centre of mass is moved by normal noise of standard deviations
    ``sigma0 * (a, b, c)`` along the body's axes, ``trials`` times; an equilibrium
    counts when it exists in at least ``threshold`` of the trials (the paper's
    95%). All trials of a chunk of polyhedra are one array operation.

    Parameters
    ----------
    p : Polyhedra
    sigma0 : float
        Relative standard deviation (0 gives the exact counts).
    trials : int
    threshold : float
    centers : (K, 3) array_like, optional
        Centres of mass (default: of the homogeneous solids).
    axes : (K, 3, 3) array_like, optional
        Unit axis vectors (rows a, b, c); default: the geological axes of
        :func:`mosaic3d.axes.geological_axes`.
    lengths : (K, 3) array_like, optional
        Axis lengths (a, b, c) matching ``axes``.
    rng : int or numpy.random.Generator or None

    Returns
    -------
    dict of (K,) ndarray of int
        ``S`` and ``U``.

    Examples
    --------
    >>> import numpy as np
    >>> from mosaic3d.polyhedra import from_points
    >>> cube = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    >>> r = jittered_equilibria(from_points([cube])[0], 0.01, trials=50, rng=0)
    >>> int(r["S"][0]), int(r["U"][0])
    (6, 8)
    """
    rng = np.random.default_rng(rng)
    if centers is None:
        from ._mass import mass_properties

        centers = mass_properties(p)[1]
    if axes is None or lengths is None:
        from .axes import geological_axes

        geo = geological_axes(p)
        axes, lengths = geo["axes"], geo["lengths"]
    centers = np.asarray(centers, float)
    scaled = np.asarray(axes, float) * np.asarray(lengths, float)[:, :, None] * float(sigma0)
    out = {"S": np.zeros(len(p), np.int64), "U": np.zeros(len(p), np.int64)}
    need = int(np.ceil(threshold * trials - 1e-9))
    for i, j in _chunks(p, trials):
        q = p.subset(np.arange(i, j)) if (i, j) != (0, len(p)) else p
        xi = rng.standard_normal((j - i, trials, 3))
        g = centers[i:j, None, :] + np.einsum("ktl,kld->ktd", xi, scaled[i:j])
        st, un, _, _ = _elementwise(q, g)
        out["S"][i:j] = _per_cell(st.sum(axis=1) >= need, q.cell_face_offsets)
        out["U"][i:j] = _per_cell(un.sum(axis=1) >= need, q.vertex_offsets)
    return out
