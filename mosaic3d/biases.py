"""How people mis-measure fragments: the three sampling biases of the paper (Methods, SI 5.2.2).

- ``m0``: only fragments heavier than m0 (relative to the parent) are collected
  (:func:`mass_filter`).
- ``σ0``: marginal equilibria are missed; the centre of mass is jittered and only
  equilibria found in 95% of trials count
  (:func:`mosaic3d.equilibria.jittered_equilibria`).
- ``A0``: faces smaller than A0·P (P the smallest projected area of the fragment)
  are not seen; each is collapsed into a virtual vertex, its edges joined there,
  which makes non-simple polyhedra (:func:`collapse_small_faces`).
"""

from __future__ import annotations

import numpy as np

from .polyhedra import Polyhedra

__all__ = ["mass_filter", "collapse_small_faces", "A0_BELOW"]

#: A0 is a fraction of the smallest shadow P: 0 ≤ A0 < 1. A face as large as P is no face anyone
#: overlooks (a cube's faces are each as large as its shadow), and past 1 so many faces vanish that
#: bodies fall back to their exact counts: a larger A0 would overlook fewer faces, not more.
A0_BELOW = 1.0


def mass_filter(mass, m0: float, *, parent: float = 1.0) -> np.ndarray:
    """(K,) bool: fragments with mass > m0 · parent.

    >>> mass_filter([1e-5, 1e-3, 0.2], 1e-4).tolist()
    [False, True, True]
    """
    return np.asarray(mass, float) > float(m0) * float(parent)


def collapse_small_faces(p: Polyhedra, A0: float, *, areas=None, P=None) -> dict:
    """Face and vertex counts as seen when faces smaller than ``A0 · P`` are overlooked.

    Every small face shrinks to one virtual vertex (adjacent small faces to a single
    one); a face left with fewer than three distinct corners becomes an edge and
    disappears. A fragment that would be left with fewer than four faces or
    vertices (A0 far above the paper's 0.1) keeps its exact counts. Vectorized over all polyhedra (connected components of the vertex
    graph of the small faces' edges).

    Parameters
    ----------
    p : Polyhedra
    A0 : float
        Threshold relative to P, in [0, 1) (:data:`A0_BELOW`; 0: nothing is overlooked).
    areas : (F,) array_like, optional
        Face areas (computed if not given).
    P : (K,) array_like, optional
        Smallest projected areas (computed if not given).

    Returns
    -------
    dict of (K,) ndarray
        ``f``, ``v``, ``edges`` as seen, and ``simple`` (every seen vertex on three faces).

    Examples
    --------
    >>> import numpy as np
    >>> from mosaic3d.polyhedra import from_points
    >>> cube = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    >>> corner_cut = np.vstack([cube[1:], [[0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.05]]])
    >>> p, _ = from_points([corner_cut])
    >>> int(p.n_faces[0]), int(p.n_vertices[0])
    (7, 10)
    >>> seen = collapse_small_faces(p, 0.01)
    >>> int(seen["f"][0]), int(seen["v"][0]), bool(seen["simple"][0])
    (6, 8, True)
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from globalchart.errors import MosaicValueError

    from ._mass import face_areas

    if not 0 <= float(A0) < A0_BELOW:
        raise MosaicValueError(f"A0 must lie in [0, {A0_BELOW:g}) (a fraction of the smallest shadow P); got {A0}")
    areas = face_areas(p) if areas is None else np.asarray(areas, float)
    if P is None:
        from .axes import min_projected_area

        P = min_projected_area(p, areas)
    small = areas < float(A0) * np.asarray(P, float)[p.face_cell]
    csmall = small[p.corner_face]
    a, b = p.corners[csmall], p.head[csmall]
    m = len(p.vertices)
    g = coo_matrix((np.ones(len(a)), (a, b)), shape=(m, m))
    _, label = connected_components(g, directed=False)
    # distinct labels per cell = seen vertices (components never cross cells)
    first = np.zeros(label.max() + 1 if m else 0, bool)
    uniq = np.unique(label)
    first[uniq] = True
    owner = np.zeros(len(first), np.int64)
    owner[label] = p.vertex_cell
    # corners whose label differs from the next corner's: the edges a face keeps
    keep = label[p.corners] != label[p.head]
    kept_edges = np.bincount(p.corner_face, keep, minlength=len(p.face_size))
    face_seen = (~small) & (kept_edges >= 3)
    f = np.bincount(p.face_cell[face_seen], minlength=len(p))
    v = np.bincount(owner[uniq], minlength=len(p))
    # edges seen: darts kept in seen faces, each edge has two
    dart_seen = keep & face_seen[p.corner_face]
    e = np.bincount(p.corner_cell[dart_seen], minlength=len(p)) // 2
    # degree of a seen vertex: seen faces around it (count corners whose dart is kept)
    deg = np.bincount(label[p.corners[dart_seen]], minlength=len(first))
    nonsimple = np.bincount(owner[uniq], deg[uniq] != 3, minlength=len(p))
    simple = nonsimple == 0
    # so many faces overlooked that no polyhedron is left (f or v < 4): count it as measured
    bad = (f < 4) | (v < 4)
    deg_exact = np.logical_and.reduceat(p.vertex_degree == 3, p.vertex_offsets[:-1]) if len(p) else simple
    f, v, e = np.where(bad, p.n_faces, f), np.where(bad, p.n_vertices, v), np.where(bad, p.n_edges, e)
    return {"f": f, "v": v, "edges": e, "simple": np.where(bad, deg_exact, simple)}
