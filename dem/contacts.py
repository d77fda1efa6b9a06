"""Contacts between particles that are not (or no longer) glued: Hertz with Coulomb friction.

Normal force ``F_n = kn √R* δ^{3/2}`` (δ the overlap, R* = r_i r_j / (r_i + r_j)),
as LAMMPS' ``hertz`` granular model. The tangential force opposes the sliding
velocity of the contact points, ``F_t = −min(γ_t |v_t|, μ F_n) v̂_t``: Coulomb's
limit μ F_n while sliding, a stiff viscous regularisation below it (no
tangential spring history, so contacts need no bookkeeping as they open and close).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from globalchart.errors import MosaicValueError

from ._vec import cross_pv, cross_vv, dot, minimum_image, norm, scatter_pair

__all__ = ["ContactModel", "contact_forces", "contact_energy"]


@dataclass(frozen=True)
class ContactModel:
    """Hertz stiffness ``kn``, friction coefficient, tangential regularisation γ_t."""

    kn: float = 1.0e5
    friction: float = 0.5
    damping: float = 1.0e3

    def __post_init__(self):
        if not (np.isfinite(self.kn) and self.kn > 0):
            raise MosaicValueError(f"contact stiffness kn must be a positive number; got {self.kn}")
        if not (np.isfinite(self.friction) and self.friction >= 0):
            raise MosaicValueError(f"friction must be a non-negative number; got {self.friction}")
        if not (np.isfinite(self.damping) and self.damping >= 0):
            raise MosaicValueError(f"contact damping must be a non-negative number; got {self.damping}")


def contact_forces(pairs, x, v, w, radius, box, model: ContactModel, *, rate=None, overlap0=None):
    """Forces and torques of the overlapping candidate pairs.

    Parameters
    ----------
    pairs : (P, 2) ndarray of int
        Candidate pairs (not glued).
    x, v : (N, d) ndarray
        Positions and velocities (peculiar: relative to the affine flow ``rate ⊙ x``).
    w : (N,) or (N, 3) ndarray
        Angular velocities.
    radius : (N,) ndarray
    box : (d,) ndarray
    rate : (d,) ndarray, optional
        True strain rate of the box; adds the affine part of the relative velocity.
    overlap0 : (P,) ndarray, optional
        Overlap at which each pair is at rest: a broken bond was glued at the
        overlap left by the compaction, and its contact starts from there
        (the sample is stress-free when glued, and stays so when a bond breaks).

    Returns
    -------
    force, torque, virial, n_contacts

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([[0.0, 0.0], [0.99, 0.0]]); z = np.zeros((2, 2))
    >>> f, t, vir, k = contact_forces(np.array([[0, 1]]), x, z, np.zeros(2), np.full(2, 0.5),
    ...                               np.array([10.0, 10.0]), ContactModel(kn=1e5))
    >>> k, bool(f[0, 0] < 0 < f[1, 0])   # pushed apart
    (1, True)
    """
    n_part, dim = x.shape
    zt = np.zeros(n_part) if dim == 2 else np.zeros((n_part, 3))
    if len(pairs) == 0:
        return np.zeros((n_part, dim)), zt, np.zeros((dim, dim)), 0
    i, j = pairs[:, 0], pairs[:, 1]
    d = minimum_image(x[j] - x[i], box)
    L = norm(d)
    overlap = radius[i] + radius[j] - L
    if overlap0 is not None:
        overlap = overlap - overlap0
    touch = overlap > 0
    if not np.any(touch):
        return np.zeros((n_part, dim)), zt, np.zeros((dim, dim)), 0
    i, j, d, L, overlap = i[touch], j[touch], d[touch], L[touch], overlap[touch]
    n = d / L[:, None]
    ri, rj = radius[i], radius[j]
    reff = ri * rj / (ri + rj)
    fn = model.kn * np.sqrt(reff) * overlap**1.5
    vrel = v[j] - v[i] - cross_pv(w[j], rj[:, None] * n) - cross_pv(w[i], ri[:, None] * n)
    if rate is not None:
        vrel = vrel + np.asarray(rate) * d
    vt = vrel - dot(vrel, n)[:, None] * n
    speed = norm(vt)
    mag = np.minimum(model.damping * speed, model.friction * fn)
    ft = -(mag / np.where(speed > 0, speed, 1.0))[:, None] * vt  # on j
    f_j = fn[:, None] * n + ft
    force = scatter_pair(i, j, -f_j, f_j, n_part)
    # j's contact point at −rj n, i's at +ri n; i feels −ft
    t_i = cross_vv(ri[:, None] * n, -ft)
    t_j = cross_vv(-rj[:, None] * n, ft)
    torque = scatter_pair(i, j, t_i, t_j, n_part)
    virial = -np.einsum("bi,bj->ij", d, f_j)
    return force, torque, virial, int(i.size)


def contact_energy(pairs, x, radius, box, model: ContactModel, *, overlap0=None) -> float:
    """Elastic energy of the Hertz contacts, (2/5) kn √R* δ^{5/2} summed (the potential of the normal force)."""
    if len(pairs) == 0:
        return 0.0
    i, j = pairs[:, 0], pairs[:, 1]
    L = norm(minimum_image(x[j] - x[i], box))
    overlap = radius[i] + radius[j] - L - (0.0 if overlap0 is None else overlap0)
    touch = overlap > 0
    reff = radius[i] * radius[j] / (radius[i] + radius[j])
    return float(np.sum(0.4 * model.kn * np.sqrt(reff[touch]) * overlap[touch] ** 2.5))
