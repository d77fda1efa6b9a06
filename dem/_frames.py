"""The bond frames of a 3D kernel as one stacked block, and the particles' rotations as rows.

The four attached unit vectors of every bond (``ui``, ``uj``, ``pi``, ``pj``) live in one
``(4, 3, B)`` block ``[ui, uj, pi, pj]`` of component rows, and the :class:`~dem.bonds.Bonds`
attributes are its ``(B, 3)`` Fortran-order views, so the reference functions and the kernel
read the same numbers. One pass then handles several frames at once: the two frames of a bond
end turn with one matrix–vector product (``einsum``, no temporaries), the four dots with the
bond axis are one ``einsum``. A turn rewrites the block in place, slice by slice inside the force pass,
through a scratch slice that stays in cache (a second block would cost a cold write stream). Anything that
assigns new frame arrays to the bonds (a compaction after bonds broke, the reference
:meth:`Bonds.rotate`) is noticed by identity and the block is rebuilt from them.
"""

from __future__ import annotations

import numpy as np

NAMES = ("ui", "uj", "pi", "pj")


class Frames3:
    """The stacked frames of ``bonds`` (3D), installed as the bonds' frame attributes."""

    def __init__(self, bonds):
        self.bonds = bonds
        self.block = None
        self._views = ()

    def current(self):
        """The ``(4, 3, B)`` block of the bonds' frames now (rebuilt if they were reassigned)."""
        b = self.bonds
        if len(self._views) != 4 or not all(getattr(b, name) is view for name, view in zip(NAMES, self._views)):
            self.block = np.stack([np.asarray(getattr(b, name), float).T for name in NAMES])
            self._install()
        return self.block

    def _install(self):
        self._views = tuple(self.block[k].T for k in range(4))
        for name, view in zip(NAMES, self._views):
            setattr(self.bonds, name, view)


def turn_into(R_i, R_j, old, new):
    """Turn the frames of one slice: ``new`` (4, 3, b) = R @ ``old`` per bond end.

    ``R_i``, ``R_j``: (3, 3, b) rotation matrices of the bonds' i and j particles; the i end
    carries ``ui, pi`` (block rows 0 and 2), the j end ``uj, pj`` (rows 1 and 3).
    """
    np.einsum("rkb,fkb->frb", R_i, old[0::2], out=new[0::2])
    np.einsum("rkb,fkb->frb", R_j, old[1::2], out=new[1::2])


def turn_in_place(R_i, R_j, frames, scratch):
    """Turn the frames (4, 3, b) of one slice in place, through a (4, 3, b) ``scratch`` that stays in cache
    (cheaper than writing a second block: the block's lines are in cache from the read)."""
    turn_into(R_i, R_j, frames, scratch)
    np.copyto(frames, scratch)


def rotation_rows(W, dt, out=None):
    """Rodrigues rotation matrices of angular velocities ``W`` (3, N) over ``dt`` as rows (9, N), row-major.

    ``out`` may be any (9, N) view (the kernel writes into the columns of its gather table).
    """
    phi = W * dt
    ang = np.sqrt(np.einsum("kn,kn->n", phi, phi))
    k = phi / np.where(ang > 0, ang, 1.0)
    c, s = np.cos(ang), np.sin(ang)
    oc = 1.0 - c
    k0, k1, k2 = k
    a0, a1, a2 = oc * k0, oc * k1, oc * k2
    s0, s1, s2 = s * k0, s * k1, s * k2
    R = np.empty((9, W.shape[1])) if out is None else out
    np.add(c, a0 * k0, out=R[0])
    np.subtract(a0 * k1, s2, out=R[1])
    np.add(a0 * k2, s1, out=R[2])
    np.add(a1 * k0, s2, out=R[3])
    np.add(c, a1 * k1, out=R[4])
    np.subtract(a1 * k2, s0, out=R[5])
    np.subtract(a2 * k0, s1, out=R[6])
    np.add(a2 * k1, s0, out=R[7])
    np.add(c, a2 * k2, out=R[8])
    return R
