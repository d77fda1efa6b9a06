"""Bond failure rules other than the default Tresca rule.

``"tresca"`` (the default, computed in :mod:`dem._beam`): a bond breaks when the
largest shear stress over its cross-section, √((σ/2)² + τ²) at the rim with
σ = |F_n|/A + M_b r_b/I and τ = |F_s|/A + |M_t| r_b/J, exceeds the Tresca limit;
it is blind to the sign of the normal force (a shortened bond holds up to
``compression_strength`` times the limit, a separate rule in the simulation).

``"ratio"`` (this module): a sum of ratios, as LAMMPS' ``bond_style bpm/rotational``
breaks its bonds (F_r/F_cr + F_s/F_cs + T_b/T_cb + T_t/T_ct ≥ 1), written in stresses
so one set of limits serves bonds of every size::

    max(F_n, 0)/A / σ_t  +  |F_s|/A / τ_c  +  M_b r_b/I / σ_b  +  |M_t| r_b/J / τ_c  ≥  1

The normal term counts only in tension (a squeezed bond fails only by shear,
bending or twist; ``compression_relief`` w > 0 subtracts w |F_n|/A / σ_t for a
squeezed bond, so compression strengthens it, as the signed normal term of
bpm/rotational does at w = 1), and the tensile limit σ_t can be set far below the shear
limit τ_c and the bending limit σ_b, so that failure is tensile-dominated: bonds
break along the stretched directions and cracks open normal to them.

The kernel reports each rule as an equivalent stress compared with the bond's
Tresca limit: the ratio rule reports ``tresca × Σ ratios``, so a bond breaks when
the sum reaches ``limit / tresca`` (1 without ``tresca_disorder``; with it, every
limit of a bond is scaled by the same drawn factor).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from globalchart.errors import MosaicValueError

__all__ = ["FAILURE_RULES", "RatioRule", "ratio_sum"]

#: The bond failure rules (``DEMConfig.failure``, ``mosaic dem --failure``).
FAILURE_RULES = ("tresca", "ratio")


def ratio_sum(fn, fs, mb, mt, *, area, rb_inertia, rb_polar, tension, shear, bending, relief=0.0):
    """The ratio sum of the ``"ratio"`` rule: a bond breaks when it reaches 1.

    Parameters
    ----------
    fn : ndarray
        Normal force, tension positive.
    fs, mb, mt : ndarray
        Magnitudes of the shear force, the larger bending moment of the two ends and the twisting
        moment (``mt`` may be None in 2D).
    area, rb_inertia, rb_polar : ndarray
        Cross-section A, r_b/I and r_b/J (``rb_polar`` unused when ``mt`` is None).
    tension, shear, bending : float
        The limits σ_t (tensile normal stress), τ_c (shear stress, of the shear force and of the
        twist) and σ_b (bending stress at the rim).
    relief : float
        w ≥ 0: a squeezed bond's normal stress lowers the sum by w |σ_n| / σ_t (the sum is clipped at
        0), so compression strengthens a bond against shear and bending (w = 1: the signed F_r/F_cr
        of LAMMPS' bpm/rotational); 0 (default): the normal term counts in tension only.

    Examples
    --------
    A bond at half its tensile limit and a quarter of its shear limit, squeezed or not:

    >>> import numpy as np
    >>> one = np.ones(2)
    >>> ratio_sum(np.array([1.0, -5.0]), 0.5 * one, 0 * one, None, area=one, rb_inertia=one,
    ...           rb_polar=one, tension=2.0, shear=2.0, bending=3.0).tolist()
    [0.75, 0.25]
    """
    out = np.maximum(fn, 0.0) / (area * tension)
    if relief:
        out -= relief * np.maximum(-fn, 0.0) / (area * tension)
    out += fs / (area * shear)
    out += mb * rb_inertia / bending
    if mt is not None:
        out += mt * rb_polar / shear
    if relief:
        np.maximum(out, 0.0, out=out)
    return out


@dataclass(frozen=True)
class RatioRule:
    """The ``"ratio"`` rule as the force kernel's hook (:attr:`dem._fast.ForceKernel.failure`).

    ``tension``, ``shear``, ``bending``: the limits σ_t, τ_c, σ_b; ``tresca``: the Tresca limit
    the kernel's output is compared with (the rule reports ``tresca × Σ ratios``).
    """

    tension: float
    shear: float
    bending: float
    tresca: float
    relief: float = 0.0

    def __post_init__(self):
        for name in ("tension", "shear", "bending", "tresca"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise MosaicValueError(f"the {name} strength of the ratio failure rule must be a positive "
                                       f"number; got {value}")

    def __call__(self, c, fn, fsh, mb, s, out):
        """Write the equivalent stress of the bonds of one slice of the bond pass into ``out``.

        ``c``: the slice's per-bond constants (``inv_area``, ``rb_I``, ``rb_J``), ``fn`` the normal
        force, ``fsh`` (d, b) the shear force, ``mb`` the bending moment, ``s`` the signed twisting
        moment (None in 2D).
        """
        fs = np.sqrt(np.einsum("kb,kb->b", fsh, fsh))
        out[...] = ratio_sum(fn, fs, mb, None if s is None else np.abs(s), area=1.0 / c["inv_area"],
                             rb_inertia=c["rb_I"], rb_polar=c.get("rb_J"), tension=self.tension,
                             shear=self.shear, bending=self.bending, relief=self.relief)
        out *= self.tresca


def make_rule(config):
    """The kernel hook of ``config.failure`` (None for the default Tresca rule, computed in the pass)."""
    if config.failure not in FAILURE_RULES:
        raise MosaicValueError(f"failure must be one of {', '.join(FAILURE_RULES)}; got {config.failure!r}")
    if config.failure == "tresca":
        return None
    for name in ("tensile_strength", "shear_strength", "bending_strength"):
        value = getattr(config, name)
        if not (np.isfinite(value) and value > 0):
            raise MosaicValueError(f"{name} must be a positive number; got {value}")
    if not (np.isfinite(config.compression_relief) and config.compression_relief >= 0):
        raise MosaicValueError(f"compression_relief must be a non-negative number; got {config.compression_relief}")
    return RatioRule(tension=config.tensile_strength, shear=config.shear_strength,
                     bending=config.bending_strength, tresca=config.tresca, relief=config.compression_relief)
