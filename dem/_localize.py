"""Two options tried to let 3D compression localize: softening bonds and the fragment-frame drag.

``DEMConfig.softening`` s: a bond past its limit is damaged instead of broken. κ, the largest ratio
of its failure stress as if undamaged (a measure of its deformation) to its limit so far, sets its
remaining stiffness 1 − D = (1 + s − κ) / (s κ), so the stress it carries falls linearly from the
limit at κ = 1 to 0 at κ = 1 + s, where it breaks; the force kernel scales the beam's forces,
moments and dashpot by it (``ForceKernel.c["soft"]``, compacted with the bonds), from the next step on.

``DEMConfig.drag_frame = "fragment"``: the drag pulls each particle towards the mass-weighted mean
velocity of its fragment (component of intact bonds) instead of the affine flow, so fragments move as
wholes freely (they may slide past each other) while their inner motion is damped as before.

See docs/dem.md (*3D protocol scan*) for what they did.
"""

from __future__ import annotations

import numpy as np

from ._vec import minimum_image, norm
from .fragments import fragment_labels
from .integrate import drag_decay

__all__ = ["FRAGMENT_EVERY", "soften", "fragment_drag"]

#: With ``drag_frame="fragment"``: the fragments are found again at most this often (steps) while bonds break.
FRAGMENT_EVERY = 10


def soften(sim, tres, over):
    """Damage the intact bonds past their limit (mask ``over``); returns the mask of those that break.

    ``tres`` is each intact bond's failure stress from the force kernel (of the undamaged bond).
    """
    b, cfg = sim.bonds, sim.config
    s = cfg.softening
    k = np.flatnonzero(over)
    ratio = tres[k] / sim.tresca_limit[b.id[k]]
    if cfg.failure == "tresca" and cfg.compression_strength != 1.0:
        short = norm(minimum_image(sim.x[b.j[k]] - sim.x[b.i[k]], sim.box)) < b.L0[k]
        ratio[short] /= cfg.compression_strength
    kappa = np.maximum(sim.kappa[b.id[k]], ratio)
    sim.kappa[b.id[k]] = kappa
    soft = sim._kernel.c["soft"]
    soft[k] = np.clip((1.0 + s - kappa) / (s * np.maximum(kappa, 1.0)), 0.0, 1.0)
    breaking = np.zeros_like(over)
    breaking[k] = kappa >= 1.0 + s
    return breaking


def fragment_drag(sim) -> None:
    """Decay each particle's velocity relative to its fragment's mean velocity (half a kick), in place."""
    b = sim.bonds
    if sim._frag is None or (sim._frag[2] != b.n_intact and sim.step_count - sim._frag[3] >= FRAGMENT_EVERY):
        labels = fragment_labels(sim.n, b.i, b.j)
        sim._frag = labels, np.bincount(labels, weights=sim.mass), b.n_intact, sim.step_count
    labels, frag_mass = sim._frag[:2]
    vt = sim.v.T
    mean = np.stack([np.bincount(labels, weights=sim.mass * row) for row in vt]) / frag_mass
    rel = vt - mean[:, labels]
    drag_decay(rel, sim.decay, sim.drag_cap)
    np.add(mean[:, labels], rel, out=vt)
