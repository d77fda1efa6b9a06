"""The 3D bond pass on stacked component rows: beam, dashpot and the glued pair's Hertz contact.

The same forces as :func:`dem.bonds.bond_forces` (with its dashpot) plus
:func:`dem.contacts.contact_forces` on the glued pairs, as :func:`dem._beam.bond_pass`
computes them in 2D, with the frames as one ``(4, 3, b)`` block ``[ui, uj, pi, pj]``
(:mod:`dem._frames`) so that one numpy call handles several vectors, and with exact
vector identities that save passes:

- the shear force is the part of ``g = ui × mi + uj × mj + s pi × pj`` normal to the
  axis n; with ``u × (n × v) = n (u·v) − v (u·n)`` the n parts drop out, so
  ``g⊥ = [−P ((2 ai + aj) ui + (ai + 2 aj) uj) + s pi × pj]⊥`` with ``a = u·n``
  (no cross products, exactly, for frames of any length);
- ``−u × (m × n) = n (u·m) − m (u·n)``, and ``ui·mi = −P uj·ψi``, ``uj·mj = P uj·ψi``,
  so the bending torques need dots, not crosses; ``p × (q × n) = q (p·n) − n (p·q)``
  likewise for the twist;
- the dashpot and the contact's friction act at the same lever arms (``r n``), so
  their torques share one cross product; ``ωj × (rj n) + ωi × (ri n) = (rj ωj + ri ωi) × n``.

The result matches the reference implementations to rounding (tests/dem/test_fast.py).
"""

from __future__ import annotations

import numpy as np

from ._beam import _glued_contacts


def cross(a, b, out=None):
    """a × b over the component axis −2 of broadcastable (..., 3, B) arrays."""
    if out is None:  # (np.broadcast_shapes is slow)
        out = np.empty(a.shape if a.ndim >= b.ndim else b.shape, dtype=np.result_type(a, b))
    tmp = np.empty(out.shape[:-2] + out.shape[-1:], dtype=out.dtype)
    for k in range(3):
        p, q = (k + 1) % 3, (k + 2) % 3
        o = out[..., k, :]
        np.multiply(a[..., p, :], b[..., q, :], out=o)
        np.multiply(a[..., q, :], b[..., p, :], out=tmp)
        o -= tmp
    return out


def _dot(a, b):
    return np.einsum("kb,kb->b", a, b)


def bond_pass3(k, sl, D, S, F, f_out, t_out, tres_out):
    """Force on j, torques on i and j, Tresca stress of the intact bonds ``sl`` (a slice), 3D.

    ``D`` (6, b): the bond vectors d = x_j − x_i (rows 0–2) and v_j − v_i + the affine flow
    (rows 3–5, overwritten); ``S`` (3, b): r_i ω_i + r_j ω_j; ``F`` (4, 3, b) the frames.
    ``f_out`` (3, b), ``t_out`` (2, 3, b) (torque on i, on j), ``tres_out`` (b,) receive the results.
    Returns the virial (3, 3) and the number of glued pairs in contact.
    """
    b = k.bonds
    c = {key: value[..., sl] for key, value in k.c.items()}
    d, vrel = D[:3], D[3:]
    L = np.sqrt(_dot(d, d))
    inv_l = 1.0 / L
    return beam3(k, c, d, L, d * inv_l, inv_l, L - b.L0[sl], b.kn[sl], b.kt[sl], vrel, S, F, f_out, t_out,
                 tres_out)


def beam3(k, c, d, L, n, inv_l, stretch, kn, kt, vrel, S, F, f_out, t_out, tres_out):
    """The body of :func:`bond_pass3` on the slice's geometry, in the precision of its arrays.

    ``c``: the slice's per-bond constants; ``d``, ``n``, ``inv_l``: bond vectors, unit axes,
    1 / L; ``L`` the lengths and ``stretch`` L − L0 (float64 also in mixed precision: the
    glued contact's overlap and the normal force are differences of nearly equal lengths);
    ``kn``, ``kt``: normal and twisting stiffness. ``vrel`` is overwritten.
    """
    cm = k.contact
    P = c["P"]
    A = np.einsum("fkb,kb->fb", F, n)  # ui·n, uj·n, pi·n, pj·n
    psi = cross(n, F[0:2])  # ψi, ψj
    m = psi + (psi[0] + psi[1])  # mi = P (2ψi + ψj), mj = P (ψi + 2ψj)
    m *= P
    pij = cross(F[2], F[3])
    s = kt * _dot(n, pij)
    # shear force on j: −g⊥ / L (module docstring)
    ab = A[0:2] + (A[0] + A[1])
    ab *= -P
    g = np.einsum("fb,fkb->kb", ab, F[0:2])
    pij *= s
    g += pij
    g -= _dot(g, n) * n
    fsh = g
    fsh *= -inv_l
    # torques: ti = −ai mi + h n − s (pi·n) pj, tj = −aj mj − h n + s (pj·n) pi, h = s pi·pj − P uj·ψi
    h = s * _dot(F[2], F[3])
    h -= P * _dot(F[1], psi[0])
    T = np.multiply(m, np.negative(A[0:2])[:, None, :], out=t_out)
    coef = np.empty_like(A)  # [h, −h, −s pi·n, s pj·n]: the n and pj / pi terms of both ends at once
    coef[0] = h
    np.negative(h, out=coef[1])
    np.multiply(s, A[2:4], out=coef[2:4])
    np.negative(coef[2], out=coef[2])
    T += coef[0:2, None, :] * n
    T += coef[2:4, None, :] * F[3:1:-1]
    # relative velocity of the glue points (= of the contact points)
    vrel += cross(n, S)
    fn = kn * stretch
    f_j = np.multiply(fn, n, out=f_out)
    np.subtract(fsh, f_j, out=f_j)
    soft = c.get("soft")  # a softening bond's remaining stiffness 1 − D (DEMConfig.softening)
    if soft is not None:
        f_j *= soft
        T *= soft
    sel, ft = _glued_contacts(c, cm, L, n, vrel, f_j)
    lever = None  # forces acting at the glue/contact points r n: friction and dashpot
    virial = -(d @ f_j.T)  # the stress leaves the dashpots out, as dem.bonds.bond_forces does
    if k.zeta > 0:
        lever = vrel
        lever *= c["ngam"]  # the dashpot, −γ v_rel
        if soft is not None:
            lever *= soft
        f_j += lever
    if sel.size:
        if lever is None:
            lever = np.zeros_like(f_j)
        lever[:, sel] += ft
    if lever is not None:
        cl = cross(lever, n)
        T += c["rij"][:, None, :] * cl  # r_i and r_j: the lever arms of the two ends
    # Tresca: largest shear stress over the cross-section
    mm = np.einsum("fkb,fkb->fb", m, m)
    mb = np.sqrt(np.maximum(mm[0], mm[1], out=mm[0]))
    if k.failure is not None:  # another breaking rule (dem._failure)
        k.failure(c, fn, fsh, mb, s, tres_out)
        return virial, int(sel.size)
    sigma = np.abs(fn)
    sigma *= c["inv_area"]
    sigma += mb * c["rb_I"]
    tau = np.sqrt(_dot(fsh, fsh))
    tau *= c["inv_area"]
    tau += np.abs(s) * c["rb_J"]
    sigma *= 0.5
    sigma *= sigma
    tau *= tau
    sigma += tau
    np.sqrt(sigma, out=tres_out)  # (np.hypot is several times slower)
    return virial, int(sel.size)
