"""The 2D pass over the intact bonds on component rows (beam, dashpot and the glued pair's Hertz
contact), the contact pass of the pairs not glued (2D and 3D), and their small vector helpers.

The same forces as :func:`dem.bonds.bond_forces` (with its dashpot) plus
:func:`dem.contacts.contact_forces` on the glued pairs, computed once per bond
on ``(d, B)`` component arrays (every operation runs over contiguous rows); in 2D
ψ, the moments and the torques are z components. The 3D bond pass is
:func:`dem._beam3.bond_pass3`. Exact identities that save passes:

- the dashpot and the contact's friction act at the same lever arms (``r n``), so
  their torques share one cross product;
- ``ωj × (rj n) + ωi × (ri n) = (rj ωj + ri ωi) × n`` with ``r ω`` per particle.

The result matches the reference implementations to rounding (tests/dem/test_fast.py).
"""

from __future__ import annotations

import numpy as np


def cross3(a, b):
    """Row-wise a × b of two (3, B) component arrays."""
    out = np.empty_like(a)
    np.multiply(a[1], b[2], out=out[0])
    out[0] -= a[2] * b[1]
    np.multiply(a[2], b[0], out=out[1])
    out[1] -= a[0] * b[2]
    np.multiply(a[0], b[1], out=out[2])
    out[2] -= a[1] * b[0]
    return out


def dot(a, b):
    """Row-wise a · b of two (d, B) component arrays."""
    out = a[0] * b[0]
    for k in range(1, a.shape[0]):
        out += a[k] * b[k]
    return out


def _glued_contacts(c, cm, L, n, vrel, f_j):
    """Add to ``f_j`` the glued pairs' Hertz contacts, from the overlap each was glued at (few touch:
    a subset); their indices and tangential (friction) forces, which also act at the lever arms."""
    sel = np.flatnonzero(c["rs0"] > L)
    if not sel.size:
        return sel, None
    ov = c["rs0"][sel] - L[sel]
    ns = n[:, sel]
    fnc = c["kh"][sel] * (ov * np.sqrt(ov))
    ft = _friction(vrel[:, sel], ns, fnc, cm.damping, cm.friction)
    f_j[:, sel] += fnc * ns + ft
    return sel, ft


def _friction(vrel, n, fnc, gamma, mu):
    """Tangential contact force −min(γ |v_t|, μ F_n) v̂_t (on j) of the relative velocity ``vrel``."""
    vt = vrel - dot(vrel, n) * n
    speed = np.sqrt(dot(vt, vt))
    mag = np.minimum(gamma * speed, mu * fnc)
    mag /= np.where(speed > 0, speed, 1.0)
    vt *= -mag
    return vt


def bond_pass(k, sl, d, L, vrel, S, f_out, ti_out, tj_out, tres_out):
    """2D: force on j, torques on i and j, Tresca stress of the intact bonds ``sl`` (a slice) into the ``*_out`` views.

    ``k`` is the :class:`~dem._fast.ForceKernel` (bonds and per-bond constants),
    ``d`` (2, b) the bond vectors j − i, ``L`` their lengths, ``vrel`` (2, b) the
    velocities v_j − v_i (+ the affine flow), ``S`` (b,) r_i ω_i + r_j ω_j.
    Returns the virial (2, 2) and the number of glued pairs in contact.
    """
    b, cm = k.bonds, k.contact
    c = {key: value[sl] for key, value in k.c.items()}
    inv_l = 1.0 / L
    n = d * inv_l
    ui, uj = b.ui.T[:, sl], b.uj.T[:, sl]
    fn = b.kn[sl] * (L - b.L0[sl])
    P = c["P"]
    psi_i = n[0] * ui[1] - n[1] * ui[0]  # ψ, m and the torques are z components
    psi_j = n[0] * uj[1] - n[1] * uj[0]
    sp = psi_i + psi_j
    m_i = sp + psi_i
    m_i *= P
    m_j = sp + psi_j
    m_j *= P
    g = np.empty_like(d)
    np.multiply(ui[1], m_i, out=g[0])
    g[0] += uj[1] * m_j
    np.multiply(ui[0], m_i, out=g[1])
    g[1] += uj[0] * m_j
    np.negative(g[1], out=g[1])
    t_i = m_i * -dot(ui, n)
    t_j = m_j * -dot(uj, n)
    g -= dot(g, n) * n
    fsh = g
    fsh *= -inv_l  # shear force on j
    # relative velocity of the glue points (= of the contact points)
    vrel[0] += S * n[1]
    vrel[1] -= S * n[0]
    f_j = np.multiply(fn, n, out=f_out)
    np.subtract(fsh, f_j, out=f_j)
    soft = c.get("soft")  # a softening bond's remaining stiffness 1 − D (DEMConfig.softening)
    if soft is not None:
        f_j *= soft
        t_i *= soft
        t_j *= soft
    sel, ft = _glued_contacts(c, cm, L, n, vrel, f_j)
    lever = None  # forces acting at the glue/contact points r n: friction and dashpot
    virial = -(d @ f_j.T)  # the stress leaves the dashpots out, as dem.bonds.bond_forces does
    if k.zeta > 0:
        lever = c["ngam"] * vrel  # the dashpot, −γ v_rel
        if soft is not None:
            lever *= soft
        f_j += lever
    if sel.size:
        if lever is None:
            lever = np.zeros_like(f_j)
        lever[:, sel] += ft
    if lever is None:
        ti_out[...] = t_i
        tj_out[...] = t_j
    else:
        cl = lever[0] * n[1] - lever[1] * n[0]
        np.add(t_i, c["ri"] * cl, out=ti_out)
        np.add(t_j, c["rj"] * cl, out=tj_out)
    # Tresca: largest shear stress over the cross-section
    mb = np.maximum(np.abs(m_i), np.abs(m_j))
    if k.failure is not None:  # another breaking rule (dem._failure)
        k.failure(c, fn, fsh, mb, None, tres_out)
        return virial, int(sel.size)
    sigma = np.abs(fn) * c["inv_area"]
    sigma += mb * c["rb_I"]
    tau = np.sqrt(dot(fsh, fsh)) * c["inv_area"]
    sigma *= 0.5
    np.hypot(sigma, tau, out=tres_out)
    return virial, int(sel.size)


def pair_pass(k, d, L, V, RW, rate):
    """Force on j, torques on i and j of the touching pairs that are not glued now (Hertz + Coulomb)."""
    dim = d.shape[0]
    cm = k.contact
    ov = k.p_rs0[:L.size] - L  # the pairs that may touch are a prefix (ForceKernel._active_pairs)
    sel = np.flatnonzero(ov > 0)
    if sel.size == 0:
        return None
    i, j = k.p_i[sel], k.p_j[sel]
    d, L, ov = d[:, sel], L[sel], ov[sel]
    n = d / L
    ri, rj = k.radius[i], k.radius[j]
    fnc = k.p_kh[sel] * (ov * np.sqrt(ov))
    vrel = V.take(j, axis=1)
    vrel -= V.take(i, axis=1)
    S = RW.take(j, axis=-1)
    S += RW.take(i, axis=-1)
    if dim == 3:
        vrel -= cross3(S, n)
    else:
        vrel[0] += S * n[1]
        vrel[1] -= S * n[0]
    if rate is not None:
        vrel += np.asarray(rate)[:, None] * d
    ft = _friction(vrel, n, fnc, cm.damping, cm.friction)
    f_j = fnc * n
    f_j += ft
    cl = cross3(ft, n) if dim == 3 else ft[0] * n[1] - ft[1] * n[0]
    return i, j, d, f_j, ri * cl, rj * cl
