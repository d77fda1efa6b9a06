"""Node and branch counts of a traced network as fracture-network tools give them (fractopo)."""

from __future__ import annotations

import numpy as np

from .mosaic import PlanarMosaic

__all__ = ["topology_counts", "network_branch_count"]


def topology_counts(mosaic: PlanarMosaic) -> dict:
    """Nodes by number of branches, as fracture-network tools count them.

    ``I`` free ends, ``K`` two branches (two traces joined end to end, not a
    node of the mosaic), ``Y`` three (Y and T junctions together), ``X`` four or
    more, ``E`` junctions on the frame (traces ending on the area boundary).

    >>> import numpy as np
    >>> from mosaic2d import from_wedges
    >>> m = from_wedges([(0, 0)], [0, 0, 0], np.radians([0, 90, 180]), [0, 1, 2], n_cells=3)
    >>> topology_counts(m)
    {'I': 0, 'K': 0, 'Y': 1, 'X': 0, 'E': 0}
    """
    nb, frame = mosaic.nodes["n_branches"], mosaic.nodes["frame"]
    inner = ~frame
    # a free end is a free end wherever it lies: without an area every node of a network that
    # closes no cell faces the unbounded face (the "frame"), and its tips went uncounted
    return {"I": int(np.sum(nb == 1)), "K": int(np.sum(inner & (nb == 2))),
            "Y": int(np.sum(inner & (nb == 3))), "X": int(np.sum(inner & (nb >= 4))),
            "E": int(np.sum(frame & (nb >= 3)))}


def network_branch_count(mosaic: PlanarMosaic) -> int:
    """Branches of the whole network as fracture-network tools count them (fractopo's branch count).

    A branch runs between two nodes of :func:`topology_counts` other than K (two traces joined end
    to end are one branch through it); at the frame (E) the frame's own segments are not branches.

    Two crossing traces clipped to a square: one X, four E's, four branches.

    >>> from shapely.geometry import LineString, box
    >>> from mosaic2d import analyze_traces
    >>> network_branch_count(analyze_traces([LineString([(0, 2), (4, 2)]), LineString([(2, 0), (2, 4)])],
    ...                                     area=box(0, 0, 4, 4), dangles="keep"))
    4
    """
    nb, frame = np.asarray(mosaic.nodes["n_branches"]), np.asarray(mosaic.nodes["frame"])
    ends = np.where(frame, np.maximum(nb - 2, 0), np.where(nb == 2, 0, nb))
    return int(ends.sum() // 2)
