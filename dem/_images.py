"""Fixed minimum-image shifts of the bonds and contact pairs of the force kernel (:mod:`dem._fast`).

The periodic image of every bond and pair is an integer shift fixed at each neighbour
rebuild: between rebuilds no separation moves by more than the skin, so the minimum image
cannot change (checked; otherwise the kernel rounds it every step).
"""

from __future__ import annotations

import numpy as np


def _image(d, box, skin):
    """Image counts ``k`` of separations ``d`` (d, P) and whether they stay valid until the next rebuild."""
    k = np.rint(d / box[:, None])
    frac = np.abs(d / box[:, None] - k)
    # between rebuilds no separation changes by more than the skin (in box-scaled coordinates)
    return k, bool(frac.size == 0 or np.all(frac.max(axis=1) + skin / box < 0.45))


class _Shift:
    """Fixed minimum-image shifts of the separations of index pairs (see the module docstring)."""

    def __init__(self, d, box, skin):
        k, self.exact = _image(d, box, skin)
        self.n = d.shape[1]
        self.idx = np.flatnonzero(np.any(k != 0, axis=0))
        self.k = k[:, self.idx]

    def apply(self, d, box):
        """Shift the separations ``d`` (d, P') of the first P' pairs."""
        if not self.exact:
            d -= box[:, None] * np.round(d / box[:, None])
        elif self.idx.size:
            q = self.idx.size if d.shape[1] >= self.n else int(np.searchsorted(self.idx, d.shape[1]))
            if q:
                d[:, self.idx[:q]] -= box[:, None] * self.k[:, :q]

    @staticmethod
    def of(k, exact):
        """Shifts from the image counts ``k`` (d, P)."""
        out = _Shift.__new__(_Shift)
        out.exact, out.idx, out.n = exact, np.flatnonzero(np.any(k != 0, axis=0)), k.shape[1]
        out.k = k[:, out.idx]
        return out

    @staticmethod
    def join(a, b, n_a):
        out = _Shift.__new__(_Shift)
        out.exact = a.exact and b.exact
        out.n = a.n + b.n
        out.idx = np.concatenate([a.idx, b.idx + n_a])
        out.k = np.concatenate([a.k, b.k], axis=1)
        return out
