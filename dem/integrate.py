"""Particle masses, the stability limit of the bonded network, velocity-Verlet with rotations.

Particles are discs of unit thickness in 2D (m = ρπr², I = m r²/2) and
spheres in 3D (m = ρ 4/3 π r³, I = 2/5 m r²). Velocities are *peculiar*:
relative to the affine flow of the deforming box, which moves the positions
itself (LAMMPS' ``fix deform ... remap x``); the viscous drag pulls them to 0,
i.e. every particle towards the affine background velocity. The drag is
integrated exactly over each half kick (``v ← v·exp(−η dt / 2m)``), so it is
stable for any η.
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicValueError

__all__ = ["mass_inertia", "stable_dt", "kick", "drag_decay"]


def mass_inertia(radius, dim: int, density: float = 1.0):
    """Mass and moment of inertia of discs (2D, unit thickness) or spheres (3D).

    >>> m, i = mass_inertia(np.array([0.5]), 3)
    >>> round(float(m[0]), 6), round(float(i[0] / (m[0] * 0.25)), 6)
    (0.523599, 0.4)
    """
    r = np.asarray(radius, dtype=float)
    if dim == 2:
        m = density * np.pi * r**2
        return m, 0.5 * m * r**2
    m = density * 4.0 / 3.0 * np.pi * r**3
    return m, 0.4 * m * r**2


def stable_dt(bonds, mass, inertia, contact_k=None) -> float:
    """Stability limit 2/ω_max of velocity-Verlet for the bonded network (a Gershgorin bound).

    ω² of a bond alone is the largest of its axial mode kN (1/m_i + 1/m_j), its
    shear-bending mode 12c/L0² (1/m_i + 1/m_j) + 6c (1/I_i + 1/I_j) and its
    twisting mode 2 kT (1/I_i + 1/I_j). A particle held by several bonds
    vibrates faster than any one of them: by Gershgorin's theorem ω²_max is at
    most the largest sum of the bond ω² over the bonds of one particle, which
    for equal masses is the exact row-sum bound 2 Σ k / m. A single bond is the
    special case; in a 2D network of four bonds per particle the limit is about
    half the single-bond one, where an undamped run first goes unstable.

    ``contact_k`` (per bond, optional): the normal stiffness of the pair's Hertz contact, which
    acts beside the bond (or in its place once it breaks) and adds to the axial mode; at the
    SI's kn it is an order of magnitude stiffer than the glue, so it sets the limit.
    """
    if bonds is None or bonds.n_bonds == 0:
        return np.inf
    i, j = bonds.i, bonds.j
    im = 1.0 / mass[i] + 1.0 / mass[j]
    ii = 1.0 / inertia[i] + 1.0 / inertia[j]
    axial = bonds.kn if contact_k is None else bonds.kn + contact_k
    w2 = np.maximum(axial * im, 12.0 * bonds.kb / bonds.L0**2 * im + 6.0 * bonds.kb * ii)
    w2 = np.maximum(w2, 2.0 * bonds.kt * ii)
    n = mass.shape[0]
    per_particle = np.bincount(i, weights=w2, minlength=n) + np.bincount(j, weights=w2, minlength=n)
    return float(2.0 / np.sqrt(per_particle.max()))


def kick(v, w, force, torque, mass, inertia, half_dt, decay=None, cap=None):
    """Half a kick of velocity-Verlet, then the exact drag decay of the peculiar velocity.

    ``cap`` (per particle, the largest speed change the drag may make in this
    half kick: η v_c half_dt / m for a drag force saturating at η v_c) turns
    the linear drag into one that stops growing above the speed v_c; below it
    the decay is the exact linear one, so the two agree for slow particles.

    >>> v = np.array([[0.1, 0.0, 0.0], [2.0, 0.0, 0.0]], order="F"); w = np.zeros((2, 3), order="F")
    >>> z = np.zeros((2, 3)); m = np.ones(2)
    >>> kick(v, w, z, z, m, m, 0.5, decay=np.full(2, 0.5), cap=np.full(2, 0.25))
    >>> v[:, 0].tolist()
    [0.05, 1.75]
    """
    vt = v.T  # (d, N) rows: contiguous for the simulation's Fortran-order state
    vt += (half_dt / mass) * force.T
    if w.ndim == 1:
        w += (half_dt / inertia) * torque
    else:
        wt = w.T
        wt += (half_dt / inertia) * torque.T
    if decay is not None:
        drag_decay(vt, decay, cap)


def drag_decay(vt, decay, cap=None) -> None:
    """The drag's exact decay of the (d, N) velocity rows ``vt`` over half a kick, in place.

    ``decay`` per particle exp(−η half_dt / m); ``cap`` (optional) the largest speed change the drag
    may make (a drag force saturating at η v_c).

    >>> vt = np.array([[0.1, 2.0]]); drag_decay(vt, np.full(2, 0.5), np.full(2, 0.25)); vt.tolist()
    [[0.05, 1.75]]
    """
    if cap is None:
        vt *= decay
        return
    speed = np.sqrt(np.sum(vt * vt, axis=0))
    loss = np.minimum(speed * (1.0 - decay), cap)  # the linear drag's speed change, saturated at the cap
    vt *= np.where(speed > 0, 1.0 - loss / np.where(speed > 0, speed, 1.0), 1.0)


def check_finite(v, dt, rmin) -> None:
    """Stop a run that blew up (a time step too large for the network, say) with one clear line."""
    if not np.all(np.isfinite(v)) or (v.size and np.max(np.abs(v)) * dt > 0.2 * rmin):
        raise MosaicValueError(f"the run became unstable (a particle moved over 0.2 radii in one step); "
                               f"lower dt (now {dt:g}) or the strain rate")
