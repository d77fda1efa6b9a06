"""Corners at nodes: the DESIGN.md definition, shared by every 2D source (photos, maps, DEM).

At a node the incident branches, sorted by direction, cut the plane into
*wedges*; each wedge lies inside one cell and its opening is that cell's
interior angle at the node. In geometric mode a wedge is a corner of its cell
when the angle is below 180° − θ_straight; in topological mode every wedge at
a junction of three or more cells is a corner.
"""

from __future__ import annotations

import numpy as np

from globalchart._checks import check_choice
from globalchart.errors import MosaicValueError

__all__ = ["wedges", "corner_mask", "classify_nodes", "NODE_KINDS", "MODES", "DEFAULT_STRAIGHT_TOL"]

MODES = ("geometric", "topological")
#: θ_straight of DESIGN.md, degrees.
DEFAULT_STRAIGHT_TOL = 15.0
#: -: no branch; I: free end (one branch); K: kink (two branches, not a junction); T: irregular junction;
#: Y, X: regular junctions of 3 and 4 cells; R: regular junction of 5 or more cells.
NODE_KINDS = ("-", "I", "K", "T", "Y", "X", "R")


def wedges(branch_node, branch_angle, n_nodes: int):
    """Sort the branches of every node by direction and return the wedges between them.

    Parameters
    ----------
    branch_node : (B,) array_like of int
        Node of each branch end (a branch appears once at each of its two nodes).
    branch_angle : (B,) array_like of float
        Direction of the branch leaving the node, radians, counter-clockwise from +x.
    n_nodes : int

    Returns
    -------
    first, second : (B,) ndarray of int
        Branch indices bounding each wedge, ``second`` the next branch
        counter-clockwise after ``first`` at the same node.
    angle : (B,) ndarray of float
        Opening of each wedge in radians, in (0, 2π]; a node with one branch has one wedge of 2π.
    node : (B,) ndarray of int
        Node of each wedge.

    Examples
    --------
    >>> import numpy as np
    >>> f, s, a, n = wedges([0, 0, 0], np.radians([0, 90, 180]), 1)
    >>> np.degrees(a).round(6).tolist()
    [90.0, 90.0, 180.0]
    """
    node = np.asarray(branch_node, dtype=np.int64).ravel()
    ang = np.mod(np.asarray(branch_angle, dtype=float).ravel(), 2 * np.pi)
    if node.shape != ang.shape:
        raise MosaicValueError(f"branch_node and branch_angle differ in length: {node.size} vs {ang.size}")
    if node.size and (node.min() < 0 or node.max() >= n_nodes):
        raise MosaicValueError(f"branch_node must lie in [0, {n_nodes}); got {node.min()}..{node.max()}")
    order = np.lexsort((ang, node))
    sn, sa = node[order], ang[order]
    counts = np.bincount(sn, minlength=n_nodes)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pos = np.arange(sn.size) - start[sn]
    nxt = np.where(pos + 1 < counts[sn], np.arange(sn.size) + 1, start[sn])
    opening = np.mod(sa[nxt] - sa, 2 * np.pi)
    opening[opening == 0] = 2 * np.pi  # a lone branch (or coincident ones) closes the full turn
    return order, order[nxt], opening, sn


def corner_mask(angle, *, straight_tol: float = DEFAULT_STRAIGHT_TOL, mode: str = "geometric"):
    """Which wedges are corners of their cell.

    >>> import numpy as np
    >>> corner_mask(np.radians([90, 90, 180])).tolist()
    [True, True, False]
    >>> corner_mask(np.radians([90, 90, 180]), mode="topological").tolist()
    [True, True, True]
    """
    check_choice(mode, MODES, "mode")
    angle = np.asarray(angle, dtype=float)
    if mode == "topological":
        return np.ones(angle.shape, dtype=bool)
    if not 0 <= straight_tol < 90:
        raise MosaicValueError(f"straight_tol must be in [0, 90) degrees; got {straight_tol}")
    return angle < np.pi - np.radians(straight_tol)


def classify_nodes(n_wedges, n_corners):
    """Node kind, nodal degree n and regularity from wedge and corner counts per node.

    A node with one wedge is a free end (I); two wedges is a kink of one crack (K),
    not a node of the mosaic. With three or more, n = number of corners and the
    node is regular when every incident cell has a corner there.

    Returns
    -------
    kind : (N,) ndarray of str, one of :data:`NODE_KINDS`
    n : (N,) ndarray of int
    regular : (N,) ndarray of bool
    is_node : (N,) ndarray of bool
        True for junctions (T, Y, X, R): the nodes that enter n̄ and p.

    Examples
    --------
    >>> kind, n, reg, is_node = classify_nodes([3, 3, 4, 1], [3, 2, 4, 1])
    >>> kind.tolist(), n.tolist(), reg.tolist()
    (['Y', 'T', 'X', 'I'], [3, 2, 4, 1], [True, False, True, False])
    """
    w = np.asarray(n_wedges, dtype=np.int64)
    c = np.asarray(n_corners, dtype=np.int64)
    is_node = w >= 3
    regular = is_node & (c == w)
    kind = np.full(w.shape, "T", dtype="<U1")
    kind[w == 0] = "-"
    kind[w == 1] = "I"
    kind[w == 2] = "K"
    kind[regular & (w == 3)] = "Y"
    kind[regular & (w == 4)] = "X"
    kind[regular & (w >= 5)] = "R"
    return kind, c, regular, is_node
