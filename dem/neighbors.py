"""Neighbour candidates with a periodic cKDTree and a skin (a Verlet list).

The list holds every pair closer than ``cutoff + skin`` when it was built; it is
rebuilt only when some pair may have come closer than ``cutoff`` since, i.e.
when the largest particle displacement (in box-scaled coordinates, so the
affine stretch of the box does not count) plus the box change over the cutoff
exceeds half the skin.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["NeighborList"]


class NeighborList:
    """Candidate pairs ``(i, j)``, ``i < j``, in a periodic orthogonal box.

    Parameters
    ----------
    cutoff : float
        Largest interaction distance (the largest diameter for contacts).
    skin : float
        Extra distance kept in the list.

    Examples
    --------
    >>> import numpy as np
    >>> nl = NeighborList(1.0, skin=0.2)
    >>> x = np.array([[0.1, 0.1], [9.9, 0.1], [5.0, 5.0]])
    >>> nl.pairs(x, np.array([10.0, 10.0])).tolist()   # 0 and 1 are neighbours across the boundary
    [[0, 1]]
    >>> nl.builds
    1
    """

    def __init__(self, cutoff: float, *, skin: float = 0.3):
        self.cutoff = float(cutoff)
        self.skin = float(skin)
        self.builds = 0
        self._pairs = np.zeros((0, 2), dtype=np.int64)
        self._s_ref = None
        self._box_ref = None
        # bound on how much any listed pair's distance changed since the build (2 × the largest
        # displacement + the stretch), as of the last check: pairs farther apart than that at the
        # build cannot have come closer than their separation minus it
        self.drift = 0.0

    def invalidate(self) -> None:
        """Force a rebuild at the next call (after bonds broke, say)."""
        self._s_ref = None

    def needs_rebuild(self, x, box) -> bool:
        if self._s_ref is None or self._s_ref.shape != x.shape:
            return True
        ds = x / box - self._s_ref
        ds -= np.round(ds)
        move = np.sqrt(np.max(np.einsum("ij,ij->i", ds * box, ds * box))) if x.size else 0.0
        stretch = np.max(np.abs(box / self._box_ref - 1.0)) * (self.cutoff + self.skin)
        self.drift = 2.0 * move + stretch
        return self.drift > self.skin

    def pairs(self, x, box) -> np.ndarray:
        """The candidate pairs for positions ``x`` (N, d) in the box of side lengths ``box`` (d,)."""
        box = np.asarray(box, dtype=float)
        if self.needs_rebuild(x, box):
            wrapped = np.mod(x, box)
            wrapped[wrapped >= box] = 0.0  # np.mod can round up to the box length itself
            tree = cKDTree(wrapped, boxsize=box)
            self._pairs = tree.query_pairs(self.cutoff + self.skin, output_type="ndarray").astype(np.int64)
            self._s_ref = x / box
            self._box_ref = box.copy()
            self.builds += 1
            self.drift = 0.0
        return self._pairs
