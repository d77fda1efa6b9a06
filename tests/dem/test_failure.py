"""The ratio failure rule (dem._failure): a single bond pulled, pushed, sheared, bent and twisted breaks
exactly where the sum of its stress ratios reaches 1, computed here from beam theory."""

import numpy as np
import pytest
from scipy.optimize import brentq

from dem.sample import Sample
from dem.simulation import DEMConfig, Simulation
from globalchart.errors import MosaicValueError

E, NU, RB, L0 = 1e4, 0.3, 0.5, 1.0
BIG = 1e12  # a limit that never matters


def _pair(dim):
    x = np.zeros((2, dim))
    x[1, 0] = L0
    return Sample(x + 2.0, np.full(2, 0.5), np.full(dim, 10.0), np.array([[0, 1]]))


def _section(dim):
    """A, I, J of the bond (a unit-thickness strip in 2D, a disc in 3D)."""
    if dim == 2:
        return 2 * RB, 2 * RB**3 / 3, None
    return np.pi * RB**2, np.pi * RB**4 / 4, np.pi * RB**4 / 2


def _cfg(tension=BIG, shear=BIG, bending=BIG, **kw):
    return DEMConfig(young=E, poisson=NU, tresca=7.0, failure="ratio", tensile_strength=tension,
                     shear_strength=shear, bending_strength=bending, drag=0.0, bond_damping=0.0, **kw)


def _breaks(cfg, dim, move):
    sim = Simulation(_pair(dim), cfg)
    move(sim)
    sim.forces()
    return not sim.bonds.intact[0]


def _assert_limit(cfg, dim, move_by, crit):
    """Intact just below ``crit`` (relative 1e-6), broken just above."""
    assert not _breaks(cfg, dim, lambda s: move_by(s, crit * (1 - 1e-6)))
    assert _breaks(cfg, dim, lambda s: move_by(s, crit * (1 + 1e-6)))


def _pull(sim, delta):
    sim.x[1, 0] += delta


def _sideways(sim, delta):
    sim.x[1, 1] += delta


def _bend(sim, phi):
    """Turn the two ends oppositely by φ in the x–y plane: equal and opposite end moments, no shear."""
    c, s = np.cos(phi), np.sin(phi)
    sim.bonds.ui[0, :2] = [c, s]
    sim.bonds.uj[0, :2] = [c, -s]


def _twist(sim, phi):
    """Turn the frame of j about the bond axis by φ."""
    p = sim.bonds.pi[0]
    q = np.cross([1.0, 0.0, 0.0], p)
    sim.bonds.pj[0] = np.cos(phi) * p + np.sin(phi) * q


@pytest.mark.parametrize("dim", [2, 3])
def test_pulled_bond_breaks_at_tensile_strength(dim):
    sigma_t = 5.0
    _assert_limit(_cfg(tension=sigma_t), dim, _pull, sigma_t * L0 / E)  # σ = E δ / L0


@pytest.mark.parametrize("dim", [2, 3])
def test_pushed_bond_does_not_fail_in_tension(dim):
    # the normal term counts in tension only: 100 times the tensile failure strain, squeezed, holds
    assert not _breaks(_cfg(tension=5.0), dim, lambda s: _pull(s, -100 * 5.0 * L0 / E))


def _sideways_ratios(delta, dim, tension, shear, bending, relief=0.0, push=0.0):
    """Σ ratios of a sideways displacement δ of j (after pushing it ``push`` towards i), ends held
    parallel (beam theory with ψ = sin θ)."""
    area, inertia, _ = _section(dim)
    L = np.hypot(L0 - push, delta)
    sin, cos = delta / L, (L0 - push) / L
    c = E * inertia / L0
    sigma = E / L0 * (L - L0)
    fs = 12 * c * sin * cos / L  # both end moments 6 c ψ, their sum over L perpendicular to the chord
    mb = 6 * c * sin
    total = (max(sigma, 0) - relief * max(-sigma, 0)) / tension + fs / area / shear + mb * RB / inertia / bending
    return max(total, 0.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_sheared_bond_breaks_at_shear_strength(dim):
    tau_c = 4.0
    area, inertia, _ = _section(dim)
    # only the shear term counts: 12 c sin θ cos θ / (L A) = τ_c
    crit = brentq(lambda d: _sideways_ratios(d, dim, BIG, tau_c, BIG) - 1.0, 1e-9, 0.5, xtol=1e-15, rtol=1e-14)
    assert crit == pytest.approx(tau_c * area * L0**3 / (12 * E * inertia), rel=1e-3)  # the small-angle limit
    _assert_limit(_cfg(shear=tau_c), dim, _sideways, crit)


@pytest.mark.parametrize("dim", [2, 3])
def test_sheared_bond_breaks_where_the_ratio_sum_reaches_one(dim):
    lim = dict(tension=0.5, shear=4.0, bending=6.0)
    crit = brentq(lambda d: _sideways_ratios(d, dim, **lim) - 1.0, 1e-9, 0.5, xtol=1e-15, rtol=1e-14)
    _assert_limit(_cfg(**lim), dim, _sideways, crit)


@pytest.mark.parametrize("dim", [2, 3])
def test_bent_bond_breaks_at_bending_strength(dim):
    sigma_b = 6.0
    # opposite end turns: m = 2 c sin φ at both ends, no shear force, no stretch; σ_b = m r_b / I
    crit = np.arcsin(sigma_b * L0 / (2 * E * RB))
    _assert_limit(_cfg(bending=sigma_b), dim, _bend, crit)
    # the shear and tensile limits play no part in pure bending
    _assert_limit(_cfg(bending=sigma_b, shear=1e-3, tension=1e-3), dim, _bend, crit)


def test_twisted_bond_breaks_at_shear_strength():
    tau_c = 4.0
    G = E / (2 * (1 + NU))
    crit = np.arcsin(tau_c * L0 / (G * RB))  # τ_t = kT sin φ r_b / J = G sin φ r_b / L0
    _assert_limit(_cfg(shear=tau_c), 3, _twist, crit)


@pytest.mark.parametrize("dim", [2, 3])
def test_squeezed_bond_holds_more_shear_with_compression_relief(dim):
    lim, push = dict(tension=2.0, shear=4.0, bending=6.0), 2e-4
    plain = brentq(lambda d: _sideways_ratios(d, dim, **lim, push=push) - 1.0, 1e-9, 0.5, xtol=1e-15, rtol=1e-14)
    relieved = brentq(lambda d: _sideways_ratios(d, dim, **lim, relief=1.0, push=push) - 1.0, 1e-9, 0.5,
                      xtol=1e-15, rtol=1e-14)
    assert relieved > plain * 1.01
    for crit, cfg in ((plain, _cfg(**lim)), (relieved, _cfg(**lim, compression_relief=1.0))):
        def move(sim, delta):
            sim.x[1, 0] -= push
            sim.x[1, 1] += delta
        _assert_limit(cfg, dim, move, crit)


def test_disorder_scales_every_limit_of_a_bond():
    cfg = _cfg(tension=5.0, tresca_disorder=0.5)
    sim = Simulation(_pair(2), cfg, rng=3)
    factor = sim.tresca_limit[0] / cfg.tresca
    assert factor != 1.0
    for scale, broken in ((1 - 1e-6, False), (1 + 1e-6, True)):
        sim = Simulation(_pair(2), cfg, rng=3)
        _pull(sim, factor * 5.0 * L0 / E * scale)
        sim.forces()
        assert (not sim.bonds.intact[0]) is broken


def test_bad_failure_options_are_one_line_errors():
    with pytest.raises(MosaicValueError, match="failure must be one of"):
        DEMConfig(failure="mohr")
    with pytest.raises(MosaicValueError, match="tensile_strength must be a positive number"):
        DEMConfig(failure="ratio", tensile_strength=-1.0)
    with pytest.raises(MosaicValueError, match="compression_relief must be a non-negative"):
        DEMConfig(failure="ratio", compression_relief=-0.5)


def test_lammps_limits_of_the_ratio_rule():
    from dem.lammps import _coefficients

    cfg = _cfg(tension=2.0, shear=5.0, bending=7.0)
    c = _coefficients(_pair(3), cfg)
    area, inertia, polar = _section(3)
    assert c["Fcr"] == pytest.approx(2.0 * area) and c["Fcs"] == pytest.approx(5.0 * area)
    assert c["Tcb"] == pytest.approx(7.0 * inertia / RB) and c["Tct"] == pytest.approx(5.0 * polar / RB)
