"""The bond frames of the force kernel: 3D as one stacked block, the particles' rotations as rows; 2D turns.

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
    k = phi
    k /= np.where(ang > 0, ang, 1.0)  # the unit axes
    c, s = np.cos(ang), np.sin(ang)
    R = np.empty((9, W.shape[1])) if out is None else out
    a = (1.0 - c) * k  # (1 − c) k, stacked
    sk = np.multiply(-s, k)  # −sin θ k
    np.multiply(a, k, out=R[0::4])  # the diagonal: c + (1 − c) k_r²
    R[0::4] += c
    # R[1] = kk − s k2, R[3] = kk + s k2; R[2] = kk + s k1, R[6] = kk − s k1; R[5] = kk − s k0,
    # R[7] = kk + s k0, with kk = (1 − c) k_r k_q the symmetric part
    for r, q, plus, minus in ((0, 1, 1, 3), (0, 2, 6, 2), (1, 2, 5, 7)):
        kk = a[r] * k[q]
        o = 3 - r - q
        np.add(kk, sk[o], out=R[plus])
        np.subtract(kk, sk[o], out=R[minus])
    return R


def new_frames2(b):
    """2D: empty (d, B) rows for the turned frames; each is installed (as its (B, d) Fortran view) at once,
    and :func:`turn_frames2` fills it slice by slice from the old frames."""
    out = {}
    for name in ("ui", "uj"):
        out[name] = (getattr(b, name).T, np.empty((b.dim, b.n_intact)))
        setattr(b, name, out[name][1].T)
    return out


def turn_frames2(b, sl, R, new):
    """Turn the 2D frames of the bonds ``sl`` by the particle rotations ``R`` ((2, N) cos, sin):
    ``new[name] = (old rows, new rows)``, read from the old, written into the new (3D: dem._frames)."""
    for name, idx in (("ui", b.i[sl]), ("uj", b.j[sl])):
        u, out = new[name][0][:, sl], new[name][1][:, sl]
        ce, se = R[0].take(idx), R[1].take(idx)
        np.multiply(ce, u[0], out=out[0])
        out[0] -= se * u[1]
        np.multiply(se, u[0], out=out[1])
        out[1] += ce * u[1]
