"""The hot path of a DEM step: all forces and torques, and the turning of the bond frames.

:class:`ForceKernel` gives the forces of :func:`dem.bonds.bond_forces` (with the
dashpots) plus :func:`dem.contacts.contact_forces` over every neighbour pair, as
:class:`~dem.simulation.Simulation` used to assemble them, arranged for numpy
throughput (the reference functions stay the definition; tests/dem/test_fast.py
holds the two to 1e-12):

- state as ``(d, N)`` component rows: the simulation keeps its (N, d) arrays in
  Fortran order, whose transposes these are, so every pass runs over contiguous rows;
- a glued pair's contact is computed in the bond pass (:mod:`dem._beam` in 2D,
  :mod:`dem._beam3` in 3D, with the frames stacked by :mod:`dem._frames`) from the
  bond's geometry and glue-point velocity; the contact list holds only the pairs
  not glued now (a bond that breaks joins it at once), each cut at its own reach
  r_i + r_j − δ0 + skin, as LAMMPS' granular neighbour lists are, sorted by their
  gap at the rebuild so that a step looks only at those that can touch;
- the periodic image of every bond and pair is an integer shift fixed at each
  neighbour rebuild: between rebuilds no separation moves by more than the skin,
  so the minimum image cannot change (checked; otherwise rounded every step);
- bond arrays are compacted when bonds break, never masked per step.
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicValueError

from ._beam import bond_pass, dot, pair_pass
from ._beam3 import bond_pass3
from ._frames import Frames3, new_frames2, rotation_rows, turn_frames2, turn_in_place, turn_into
from ._images import _image, _Shift
from ._mixed import Cast32, bonds3_mixed, refine, rotation_delta_rows

__all__ = ["ForceKernel", "PRECISIONS"]

#: Arithmetic of the 3D bond pass (``DEMConfig.precision``): float64 throughout, or float32 per bond on a
#: float64 state (:mod:`dem._mixed`).
PRECISIONS = ("double", "mixed")

CHUNK = 8192  # bonds per slice of the bond pass: its ~50 temporary rows stay in a core's cache
CHUNK_MIXED = 16384  # the same bytes in float32 (≈ 5 % faster than 8192 there: half the calls)


def _rows(a):
    """The (d, N) component rows of an (N, d) array (no copy if it is in Fortran order); (N,) as is."""
    return a if a.ndim == 1 else np.ascontiguousarray(a.T)


class ForceKernel:
    """Forces, torques, virial and Tresca stresses of a bonded sample with contacts, per step.

    Parameters
    ----------
    bonds : Bonds
    radius, mass : (N,) ndarray
    contact : ContactModel
    zeta : float
        Bond dashpot, fraction of critical damping.
    neighbors : NeighborList
        Shared with the caller (a rebuild there is seen here).
    glued_keys, glued_overlap : ndarray
        Sorted keys ``min(i, j) N + max(i, j)`` of every pair glued at the start and the
        overlap each was glued at.
    precision : {"double", "mixed"}
        ``"mixed"``: the 3D bond pass in float32 on the float64 state (:mod:`dem._mixed`; 2D
        runs in double either way).

    Examples
    --------
    The kernel of a simulation: a displaced particle feels its bonds, and the forces balance.

    >>> import numpy as np
    >>> from dem.sample import lattice_sample
    >>> from dem.simulation import Simulation
    >>> sim = Simulation(lattice_sample("triangular", (4, 4)))
    >>> sim.x[5] += [0.01, 0.002]
    >>> f, t, vir, tres, contacts = sim._kernel.compute(sim.x, sim.v, sim.w, sim.box)
    >>> bool(f[5, 0] < 0), bool(np.abs(f.sum(axis=0)).max() < 1e-9), f.shape, t.shape
    (True, True, (16, 2), (16,))
    """

    def __init__(self, bonds, radius, mass, contact, zeta, neighbors, glued_keys, glued_overlap, *,
                 precision="double"):
        if precision not in PRECISIONS:
            raise MosaicValueError(f"precision must be one of {', '.join(PRECISIONS)}; got {precision!r}")
        self.bonds, self.radius, self.mass, self.contact = bonds, radius, mass, contact
        self.zeta = float(zeta)
        self.failure = None  # breaking rule other than Tresca: a dem._failure hook writing into ``tres``
        self.neighbors = neighbors
        self.n = radius.size
        self.dim = bonds.dim
        self._glued_keys, self._glued_overlap = glued_keys, glued_overlap
        self._builds = None
        self._derive()
        self.p_i = self.p_j = np.zeros(0, np.int64)
        self.p_rs0 = self.p_kh = self._p_gap = np.zeros(0)
        self._shift_p = None
        self._frames = Frames3(bonds) if self.dim == 3 else None
        self._tables = {}  # 3D gather tables by width (and dtype)
        self.mixed = precision == "mixed" and self.dim == 3
        self.chunk = CHUNK_MIXED if self.mixed else CHUNK  # the slices of the bond pass (and of _kb_where)
        self._cast32 = Cast32() if self.mixed else None
        self._state = None  # mixed: the last compute's rows, for refine()

    def _derive(self):
        b, r = self.bonds, self.radius
        ri, rj = r[b.i], r[b.j]
        mi, mj = self.mass[b.i], self.mass[b.j]
        ov0 = np.maximum(ri + rj - b.L0, 0.0)
        # per-bond constants, compacted with the bonds: P = 2 c of the bending moments, −γ of the
        # dashpot, the glued contact's reach r_i + r_j − δ0 and Hertz factor, section factors
        self.c = {"ri": ri, "rj": rj, "P": 2.0 * b.kb,
                  "ngam": -2.0 * self.zeta * np.sqrt(b.kn * (mi * mj / (mi + mj))),
                  "rs0": ri + rj - ov0, "kh": self.contact.kn * np.sqrt(ri * rj / (ri + rj)),
                  "inv_area": 1.0 / b.area, "rb_I": b.rb / b.inertia}
        if self.dim == 3:
            self.c["rb_J"] = b.rb / b.polar
            self.c["rij"] = np.stack([ri, rj])  # (2, B)
        self._kb = None  # image counts of the bonds (d, B)
        self._ends = None  # bond ends (i then j) for the scatter
        self._turn = None  # rotations of the particles not yet applied to the bond frames

    # -- neighbours ------------------------------------------------------
    def _refresh(self, X, x, box):
        pairs = self.neighbors.pairs(x, box)
        if self._builds == self.neighbors.builds and self._kb is not None:
            return
        self._builds = self.neighbors.builds
        b, n, skin = self.bonds, self.n, self.neighbors.skin
        self._kb, self._kb_exact = _image(X.take(b.j, axis=1) - X.take(b.i, axis=1), box, skin)
        self._kb_split()
        pi, pj = pairs[:, 0], pairs[:, 1]
        keys = pi * n + pj
        ik = np.sort(np.minimum(b.i, b.j) * n + np.maximum(b.i, b.j))  # the pairs glued now
        if ik.size and keys.size:
            pos = np.minimum(np.searchsorted(ik, keys), ik.size - 1)
            free = ik[pos] != keys
            pi, pj, keys = pi[free], pj[free], keys[free]
        ov0 = np.zeros(keys.size)
        gk = self._glued_keys
        if gk.size and keys.size:
            pos = np.minimum(np.searchsorted(gk, keys), gk.size - 1)
            hit = gk[pos] == keys
            ov0[hit] = self._glued_overlap[pos[hit]]
        r = self.radius
        rs0 = r[pi] + r[pj] - ov0
        d = X.take(pj, axis=1) - X.take(pi, axis=1)
        d -= box[:, None] * np.round(d / box[:, None])
        gap = np.sqrt(np.einsum("kb,kb->b", d, d)) - rs0
        near = np.flatnonzero(gap < skin)
        # sorted by their gap now: until the next rebuild only the pairs whose gap was below the
        # neighbour list's drift bound can touch, a prefix (see compute)
        near = near[np.argsort(gap[near], kind="stable")]
        self._p_gap = gap[near]
        self.p_i, self.p_j, self.p_rs0 = pi[near], pj[near], rs0[near]
        ri, rj = r[self.p_i], r[self.p_j]
        self.p_kh = self.contact.kn * np.sqrt(ri * rj / (ri + rj))
        self._shift_p = _Shift(X.take(self.p_j, axis=1) - X.take(self.p_i, axis=1), box, skin)

    def _kb_split(self):
        """The nonzero image shifts per slice of the bond pass and component: (slice-local indices, counts)
        (one 1D fancy index per row is ~10× cheaper than a 2D one over the bonds with any shift)."""
        self._kb_where = []
        for start in range(0, self._kb.shape[1], self.chunk):
            kb = self._kb[:, start:start + self.chunk]
            self._kb_where.append([(ix, kb[r, ix]) for r in range(kb.shape[0]) for ix in [np.flatnonzero(kb[r])]])

    # -- forces ----------------------------------------------------------
    def compute(self, x, v, w, box, rate=None):
        """Force (N, d), torque, virial (d, d), Tresca stress of each intact bond, number of contacts."""
        X, V, W = _rows(x), _rows(v), _rows(w)
        box = np.asarray(box, dtype=float)
        n, dim = self.n, self.dim
        self._refresh(X, x, box)
        RW = self.radius * W
        b = self.bonds
        virial = np.zeros((dim, dim))
        tres, contacts = np.zeros(0), 0
        nb, rows = b.n_intact, dim + (1 if dim == 2 else 3)
        if nb and dim == 3 and self.mixed:
            self._state = X, V, RW, box, rate
            acc, vir, tres, contacts = bonds3_mixed(self, X, V, RW, box, rate, self.chunk)
            virial += vir
        elif nb and dim == 3:
            acc, vir, tres, contacts = self._bonds3(X, V, RW, box, rate)
            virial += vir
        elif nb:
            # per-end weights [−f_j | f_j] and [t_i | t_j] side by side: one bincount per component
            ends = np.empty((rows, 2 * nb))
            f_i, f_j = ends[:dim, :nb], ends[:dim, nb:]
            t_i, t_j = ends[dim, :nb], ends[dim, nb:]
            tres = np.empty(nb)
            rate_col = None if rate is None else np.asarray(rate, dtype=float)[:, None]
            turn, self._turn = self._turn, None
            turned = new_frames2(b) if turn is not None else None
            # in slices that keep the pass's temporaries in cache
            for start in range(0, nb, self.chunk):
                sl = slice(start, start + self.chunk)
                if turn is not None:
                    turn_frames2(b, sl, turn, turned)
                i, j = b.i[sl], b.j[sl]
                d = X.take(j, axis=1)
                d -= X.take(i, axis=1)
                self._shift_bonds(d, start, box)
                L = np.sqrt(dot(d, d))
                vrel = V.take(j, axis=1)
                vrel -= V.take(i, axis=1)
                if rate_col is not None:
                    vrel += rate_col * d
                S = RW.take(j, axis=-1)
                S += RW.take(i, axis=-1)
                vir, touching = bond_pass(self, sl, d, L, vrel, S, f_j[:, sl], t_i[..., sl], t_j[..., sl],
                                          tres[sl])
                np.negative(f_j[:, sl], out=f_i[:, sl])
                virial += vir
                contacts += touching
            acc = self._scatter_ends(ends)
        else:
            acc = np.zeros((rows, n))
        force, torque = acc[:dim], (acc[dim] if dim == 2 else acc[dim:])
        self._turn = None
        n_p = self._active_pairs()
        if n_p:
            d = X.take(self.p_j[:n_p], axis=1)
            d -= X.take(self.p_i[:n_p], axis=1)
            self._shift_p.apply(d, box)
            L = np.sqrt(np.einsum("kb,kb->b", d, d))
            res = pair_pass(self, d, L, V, RW, rate)
            if res is not None:
                i, j, dc, f_j, t_i, t_j = res
                contacts += i.size
                _scatter(force, torque, i, j, f_j, t_i, t_j)
                virial -= dc @ f_j.T
        return force.T, (torque if dim == 2 else torque.T), virial, tres, contacts

    def _active_pairs(self):
        """How many of the contact pairs (a prefix) may touch now.

        The pairs are sorted by their gap at the last rebuild; no pair's distance has changed by
        more than the neighbour list's ``drift`` since, so those with a larger gap cannot touch
        (with a margin for rounding). Pairs of bonds broken since the rebuild are not sorted: all count.
        """
        n_p = self.p_i.size
        if n_p and self._p_gap.size == n_p:
            bound = self.neighbors.drift * (1.0 + 1e-9) + 1e-12 * (1.0 + self.neighbors.cutoff)
            n_p = int(np.searchsorted(self._p_gap, bound, side="right"))
        return n_p

    def _shift_bonds(self, d, start, box):
        """Minimum images of the bond vectors ``d`` of the slice from ``start`` (fixed shifts or rounding)."""
        if self._kb_exact:
            for r, (ix, kr) in enumerate(self._kb_where[start // self.chunk]):
                if ix.size:
                    row = d[r]
                    row[ix] -= box[r] * kr
        else:
            d -= box[:, None] * np.round(d / box[:, None])

    def _scatter_ends(self, ends):
        """Per-particle sums (rows, N) of the per-end weights ``ends`` (rows, 2B): i ends, then j ends."""
        if self._ends is None:
            self._ends = np.concatenate([self.bonds.i, self.bonds.j])
        return np.stack([np.bincount(self._ends, weights=ends[r], minlength=self.n) for r in range(len(ends))])

    def _table(self, width, dtype=np.float64):
        """The (width, N) gather table: rows x, v, r ω (9), then the pending rotations (9); mixed
        (float32): v, r ω (6), then R − I (9)."""
        t = self._tables.get((width, dtype))
        if t is None:
            t = self._tables[width, dtype] = np.empty((width, self.n), dtype)
        return t

    def _table32(self, width):
        return self._table(width, np.float32)

    def refine(self, tres, limit):
        """Mixed precision: the failure stresses ``tres`` of the last :meth:`compute` that lie within
        ``dem._mixed.MARGIN`` of their ``limit`` computed again in float64, in place (double: as is)."""
        return refine(self, tres, limit) if self.mixed else tres

    def _bonds3(self, X, V, RW, box, rate):
        """The 3D bond pass: per-particle force and torque rows (6, N), virial, Tresca stresses, contacts."""
        b, nb = self.bonds, self.bonds.n_intact
        turn, self._turn = self._turn, None
        H = self._table(18 if turn is not None else 9)  # the rotations are in rows 9–17 already
        H[0:3], H[3:6], H[6:9] = X, V, RW
        frames = self._frames.current()
        scratch = np.empty((4, 3, min(self.chunk, nb))) if turn is not None else None
        gbuf = None
        f_j = np.empty((3, nb))  # force on j (−f_j on i)
        ends = np.empty((3, 2 * nb))  # [t_i | t_j] side by side: one bincount per component
        t_ij = ends.reshape(3, 2, nb).transpose(1, 0, 2)  # (2, 3, B): torques on i, on j
        tres = np.empty(nb)
        rate_col = None if rate is None else np.asarray(rate, dtype=float)[:, None]
        virial, contacts = np.zeros((3, 3)), 0
        # in slices that keep the pass's temporaries in cache
        for start in range(0, nb, self.chunk):
            sl = slice(start, start + self.chunk)
            m = min(self.chunk, nb - start)
            if gbuf is None or gbuf.shape[2] != m:
                gbuf = np.empty((2, H.shape[0], m))  # reused by the slices (the indices are in range)
            Gi = H.take(b.i[sl], axis=1, out=gbuf[0], mode="clip")
            Gj = H.take(b.j[sl], axis=1, out=gbuf[1], mode="clip")
            D = Gj[:6]
            D -= Gi[:6]  # d and v_j − v_i
            S = Gj[6:9]
            S += Gi[6:9]
            if turn is not None:
                turn_in_place(Gi[9:].reshape(3, 3, m), Gj[9:].reshape(3, 3, m), frames[:, :, sl], scratch[:, :, :m])
            self._shift_bonds(D[:3], start, box)
            if rate_col is not None:
                D[3:] += rate_col * D[:3]
            vir, touching = bond_pass3(self, sl, D, S, frames[:, :, sl], f_j[:, sl], t_ij[:, :, sl], tres[sl])
            virial += vir
            contacts += touching
        n = self.n
        acc = np.empty((6, n))
        for r in range(3):  # bincounts of f_j at j minus at i: no pass for −f_j
            np.subtract(np.bincount(b.j, weights=f_j[r], minlength=n), np.bincount(b.i, weights=f_j[r], minlength=n),
                        out=acc[r])
        acc[3:] = self._scatter_ends(ends)
        return acc, virial, tres, contacts

    def break_bonds(self, which):
        """Break the intact bonds selected by the mask ``which``; their pairs become contacts. Returns ids."""
        b = self.bonds
        which = np.asarray(which, bool)
        keep = ~which
        gi, gj = b.i[which], b.j[which]
        rs0, kh = self.c.get("rs0_pair", self.c["rs0"])[which], self.c["kh"][which]  # rs0_pair: glued_contact off
        shift_new = _Shift.of(self._kb[:, which], self._kb_exact) if self._kb is not None else None
        ids = b.break_bonds(which)
        kept = np.flatnonzero(keep)
        self.c = {key: value.take(kept, axis=-1) for key, value in self.c.items()}
        self._ends = None
        if self._kb is not None:
            self._kb = self._kb.take(kept, axis=1)
            self._kb_split()
        if self._shift_p is not None:
            self._shift_p = _Shift.join(self._shift_p, shift_new, self.p_i.size)
            self.p_i, self.p_j = np.concatenate([self.p_i, gi]), np.concatenate([self.p_j, gj])
            self.p_rs0, self.p_kh = np.concatenate([self.p_rs0, rs0]), np.concatenate([self.p_kh, kh])
        return ids

    # -- drift -----------------------------------------------------------
    def rotate(self, w, dt, *, lazy: bool = False) -> None:
        """Turn the bond frames with the particles' exact rotations over ``dt`` (as :meth:`Bonds.rotate`).

        ``lazy``: keep the rotations and turn each slice of frames in the next :meth:`compute`,
        while it is in cache (the frames are stale until then).
        """
        if self._turn is not None:
            self.flush()
        if self.bonds.n_intact == 0:
            return
        if self.dim == 2:
            a = w * dt
            self._turn = np.stack([np.cos(a), np.sin(a)])
        elif self.mixed:  # R − I into the float32 gather table, read by the bond pass (dem._mixed)
            self._turn = rotation_delta_rows(_rows(w), dt, out=self._table32(15)[6:])
        else:  # into the gather table's rotation rows, read by the bond pass
            self._turn = rotation_rows(_rows(w), dt, out=self._table(18)[9:])
        if not lazy:
            self.flush()

    def flush(self) -> None:
        """Apply rotations kept by a lazy :meth:`rotate` now."""
        if self._turn is None:
            return
        turn, self._turn = self._turn, None
        b = self.bonds
        if self.dim == 3:
            frames = self._frames.current()
            scratch = np.empty((4, 3, min(self.chunk, b.n_intact)))
            for start in range(0, b.n_intact, self.chunk):
                sl = slice(start, start + self.chunk)
                R_i, R_j = (turn.take(idx, axis=1).reshape(3, 3, -1) for idx in (b.i[sl], b.j[sl]))
                if self.mixed:  # u += (R − I) u (dem._mixed)
                    inc = scratch[:, :, :R_i.shape[-1]]
                    turn_into(R_i.astype(float), R_j.astype(float), frames[:, :, sl], inc)
                    frames[:, :, sl] += inc
                else:
                    turn_in_place(R_i, R_j, frames[:, :, sl], scratch[:, :, :R_i.shape[-1]])
            return
        new = new_frames2(b)
        for start in range(0, b.n_intact, self.chunk):
            turn_frames2(b, slice(start, start + self.chunk), turn, new)


def _scatter(force, torque, i, j, f_j, t_i, t_j):
    """Add per-pair forces (−f_j on i, f_j on j) and torques onto the particles."""
    n = force.shape[1]
    for k in range(force.shape[0]):
        force[k] += np.bincount(j, weights=f_j[k], minlength=n)
        force[k] -= np.bincount(i, weights=f_j[k], minlength=n)
    if torque.ndim == 1:
        torque += np.bincount(i, weights=t_i, minlength=n)
        torque += np.bincount(j, weights=t_j, minlength=n)
    else:
        for k in range(3):
            torque[k] += np.bincount(i, weights=t_i[k], minlength=n)
            torque[k] += np.bincount(j, weights=t_j[k], minlength=n)
