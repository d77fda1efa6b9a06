"""Mixed precision for the 3D bond pass: float64 state, float32 per-bond force arithmetic.

``DEMConfig(precision="mixed")``. The state (positions, velocities, angular velocities,
the bond frames, the integration) and the per-particle sums of the forces stay float64;
what a bond's forces are computed from is formed in float64 and cast:

- the bond vector d = x_j − x_i and its periodic shift, its length L and the stretch
  L − L0 (a difference of nearly equal numbers: float32 would lose four digits of it), so
  the normal force and the glued contact's overlap are as exact as in double;
- the unit axis n, the frames, the relative velocities and r ω go to float32, and the beam,
  twist, dashpot and Tresca arithmetic of :func:`dem._beam3.beam3` runs on them: float32
  halves the memory traffic of numpy's elementwise passes and doubles their SIMD width;
- the frames turn in float64 by increments: the gathered rows hold R − I (float32, from
  2 sin²(θ/2), no cancellation) and each frame gets ``u += (R − I) u``, so the float32
  rounding touches only the small increment (≈ 1e-7 of |ω dt|) and the frames keep
  float64 accuracy over any number of steps;
- float32 resolves a bond's turn against its frames to ≈ 1e-7 rad, so the bending and
  shear stresses carry an absolute error of up to ≈ 1.7e-7 E (measured, E the glue's Young
  modulus, whatever the deformation): a bond whose float32 failure stress comes within
  :data:`MARGIN` of its limit plus :data:`RESOLUTION` × E is computed again in float64
  (:meth:`dem._fast.ForceKernel.refine`) before the breaking test, so bonds break exactly
  where they do in double (with a very stiff glue, failure strains τ_c/E near 1e-6, that is most
  bonds near failure and mixed runs at double's pace).
"""

from __future__ import annotations

import numpy as np

from ._beam3 import beam3, bond_pass3
from ._frames import turn_into

F32 = np.float32
#: The band below a bond's limit in which its float32 failure stress is recomputed in float64:
#: MARGIN × limit + RESOLUTION × E (float32's failure stresses are off by up to ≈ 1.7e-7 E; six times that)
MARGIN = 1e-3
RESOLUTION = 1e-6
# per-bond constants kept float64: the glued contact's reach and Hertz factor (an overlap is a small difference)
KEEP64 = ("rs0", "rs0_pair", "kh")


class Cast32:
    """float32 copies of per-bond arrays, made again when the source array is replaced (compaction)."""

    def __init__(self):
        self._cache = {}

    def get(self, name, value):
        hit = self._cache.get(name)
        if hit is None or hit[0] is not value:
            hit = self._cache[name] = (value, value.astype(F32))
        return hit[1]

    def constants(self, c, sl):
        """The slice ``sl`` of the kernel's constants ``c``: float32 but for KEEP64; ``soft`` (changed in
        place by the softening rule) is cast per slice."""
        out = {}
        for key, value in c.items():
            if key in KEEP64:
                out[key] = value[..., sl]
            elif key == "soft":
                out[key] = value[sl].astype(F32)
            else:
                out[key] = self.get(key, value)[..., sl]
        return out


def rotation_delta_rows(W, dt, out):
    """R − I of the Rodrigues rotations of ``W`` (3, N) over ``dt``, as rows (9, N) into ``out`` (float32).

    The same matrices as :func:`dem._frames.rotation_rows` less the identity, with 1 − cos θ as
    2 sin²(θ/2), so the small increments are not differences of numbers near 1.

    Examples
    --------
    >>> from dem._frames import rotation_rows
    >>> W = np.random.default_rng(0).normal(size=(3, 5))
    >>> delta = rotation_delta_rows(W, 1e-3, np.empty((9, 5), np.float32))
    >>> R = rotation_rows(W, 1e-3)
    >>> R[0::4] -= 1.0
    >>> bool(np.max(np.abs(delta - R)) < 1e-6 * np.max(np.abs(R)))
    True
    """
    phi = np.multiply(W, dt, dtype=F32)  # float32 throughout: the increments need float32's relative precision only
    ang = np.sqrt(np.einsum("kn,kn->n", phi, phi))
    k = phi
    k /= np.where(ang > 0, ang, F32(1.0))
    s = np.sin(ang)
    h = np.sin(F32(0.5) * ang)
    omc = F32(2.0) * h * h  # 1 − cos θ
    a = omc * k
    sk = np.multiply(-s, k)
    np.multiply(a, k, out=out[0::4])  # the diagonal: −(1 − c)(1 − k_r²)
    out[0::4] -= omc
    for r, q, plus, minus in ((0, 1, 1, 3), (0, 2, 6, 2), (1, 2, 5, 7)):
        kk = a[r] * k[q]
        o = 3 - r - q
        np.add(kk, sk[o], out=out[plus])
        np.subtract(kk, sk[o], out=out[minus])
    return out


def bonds3_mixed(k, X, V, RW, box, rate, chunk):
    """:meth:`dem._fast.ForceKernel._bonds3` in mixed precision (same results to float32 rounding)."""
    b, nb = k.bonds, k.bonds.n_intact
    cast = k._cast32
    turn, k._turn = k._turn, None
    H = k._table32(15 if turn is not None else 6)  # v, r ω, then R − I (rows 6–14, written by rotate)
    H[0:3], H[3:6] = V, RW
    frames = k._frames.current()
    m0 = min(chunk, nb)
    F32b = np.empty((4, 3, m0), F32)
    inc = np.empty((4, 3, m0), F32) if turn is not None else None
    xbuf = np.empty((2, 3, m0))
    gbuf = np.empty((2, H.shape[0], m0), F32)
    f_j = np.empty((3, nb), F32)
    ends = np.empty((3, 2 * nb), F32)
    t_ij = ends.reshape(3, 2, nb).transpose(1, 0, 2)
    tres = np.empty(nb)
    rate32 = None if rate is None else np.asarray(rate, dtype=float)[:, None].astype(F32)
    virial, contacts = np.zeros((3, 3)), 0
    kn, kt, L0 = cast.get("kn", b.kn), cast.get("kt", b.kt), b.L0
    for start in range(0, nb, chunk):
        sl = slice(start, start + chunk)
        m = min(chunk, nb - start)
        if m != xbuf.shape[2]:
            xbuf, gbuf = xbuf[:, :, :m], gbuf[:, :, :m]
            F32b = F32b[:, :, :m]
            inc = None if inc is None else inc[:, :, :m]
        ii, jj = b.i[sl], b.j[sl]
        d = X.take(jj, axis=1, out=xbuf[0], mode="clip")
        d -= X.take(ii, axis=1, out=xbuf[1], mode="clip")
        k._shift_bonds(d, start, box)
        L = np.sqrt(np.einsum("kb,kb->b", d, d))
        stretch = (L - L0[sl]).astype(F32)
        inv_l = np.divide(1.0, L, dtype=F32)
        d32 = d.astype(F32)
        n = d32 * inv_l
        Gi = H.take(ii, axis=1, out=gbuf[0], mode="clip")
        Gj = H.take(jj, axis=1, out=gbuf[1], mode="clip")
        vrel = Gj[0:3]
        vrel -= Gi[0:3]
        S = Gj[3:6]
        S += Gi[3:6]
        F = frames[:, :, sl]
        np.copyto(F32b, F)
        if turn is not None:
            turn_into(Gi[6:].reshape(3, 3, m), Gj[6:].reshape(3, 3, m), F32b, inc)
            F += inc
            F32b += inc
        if rate32 is not None:
            vrel += rate32 * d32
        c = cast.constants(k.c, sl)
        vir, touching = beam3(k, c, d32, L, n, inv_l, stretch, kn[sl], kt[sl], vrel, S, F32b, f_j[:, sl],
                              t_ij[:, :, sl], tres[sl])
        virial += vir
        contacts += touching
    n_p = k.n
    acc = np.empty((6, n_p))
    for r in range(3):
        np.subtract(np.bincount(b.j, weights=f_j[r], minlength=n_p), np.bincount(b.i, weights=f_j[r], minlength=n_p),
                    out=acc[r])
    acc[3:] = k._scatter_ends(ends)
    return acc, virial, tres, contacts


def refine(k, tres, limit):
    """The failure stresses ``tres`` of the kernel ``k``'s last compute that lie within the band of
    their ``limit`` (:data:`MARGIN`, :data:`RESOLUTION`) computed again in float64
    (:func:`dem._beam3.bond_pass3`), in place; returns them."""
    if not k.mixed or k._state is None or tres.size != k.bonds.n_intact:
        return tres
    idx = np.flatnonzero(tres > limit * (1.0 - MARGIN) - RESOLUTION * k.bonds.model.young)
    if idx.size:
        X, V, RW, box, rate = k._state
        b = k.bonds
        D = np.concatenate([X.take(b.j[idx], axis=1) - X.take(b.i[idx], axis=1),
                            V.take(b.j[idx], axis=1) - V.take(b.i[idx], axis=1)])
        if k._kb_exact:
            D[:3] -= box[:, None] * k._kb[:, idx]
        else:
            D[:3] -= box[:, None] * np.round(D[:3] / box[:, None])
        if rate is not None:
            D[3:] += np.asarray(rate, dtype=float)[:, None] * D[:3]
        S = RW.take(b.j[idx], axis=1) + RW.take(b.i[idx], axis=1)
        out = np.empty(idx.size)
        bond_pass3(k, idx, D, S, k._frames.current()[:, :, idx], np.empty((3, idx.size)),
                   np.empty((2, 3, idx.size)), out)
        tres[idx] = out
    return tres
