"""The softening bond (DEMConfig.softening) and the fragment-frame drag (DEMConfig.drag_frame), exactly.

A single bond pulled past its limit carries the linear softening law's force, F = k δ_c (1 + s − κ)/s
with κ = δ/δ_c, keeps its damage when unloaded (secant stiffness), breaks at κ = 1 + s; squeezed, it
softens from compression_strength times the limit. A bonded pair moving as a whole is not dragged in
the fragment frame and decays exactly as exp(−η t/m) in the affine one; its relative motion is damped
the same in both."""

import numpy as np
import pytest

from dem.sample import Sample
from dem.simulation import DEMConfig, Simulation
from globalchart.errors import MosaicValueError

E, NU, L0, TRESCA = 1e4, 0.3, 1.0, 2.0
# (dim, precision, relative tolerances of the elastic and the softened force): to rounding in double;
# mixed (3D) carries float32 forces
RUNS = pytest.mark.parametrize("dim, precision, tol", [(2, "double", (1e-12, 1e-9)), (3, "double", (1e-12, 1e-9)),
                                                       (3, "mixed", (1e-6, 1e-6))], ids=["2d", "3d", "3d-mixed"])


def _pair(dim):
    x = np.zeros((2, dim))
    x[1, 0] = L0
    return Sample(x + 2.0, np.full(2, 0.5), np.full(dim, 10.0), np.array([[0, 1]]))


def _sim(dim, **kw):
    cfg = DEMConfig(young=E, poisson=NU, tresca=TRESCA, drag=0.0, bond_damping=0.0, glued_contact=False, **kw)
    return Simulation(_pair(dim), cfg)


def _axial(sim, delta):
    """Normal force on particle 1 (tension negative: it pulls 1 back) after moving it to L0 + delta."""
    sim.x[1, 0] = 2.0 + L0 + delta
    sim.forces()  # the damage of this deformation acts from the next evaluation on
    f, _ = sim.forces()
    return -f[1, 0]


@RUNS
def test_softening_law_of_a_pulled_bond(dim, precision, tol):
    s = 1.5
    sim = _sim(dim, softening=s, precision=precision)
    kn = sim.bonds.kn[0]
    crit = 2.0 * TRESCA * sim.bonds.area[0] / kn  # τ_max = σ/2 = F / 2A reaches the limit
    assert _axial(sim, 0.9 * crit) == pytest.approx(kn * 0.9 * crit, rel=tol[0])  # elastic below the peak
    for kappa in (1.2, 1.8, 2.4):
        assert _axial(sim, kappa * crit) == pytest.approx(kn * crit * (1 + s - kappa) / s, rel=tol[1])
    # unloading keeps the damage: the secant stiffness of κ = 2.4
    assert _axial(sim, 1.0 * crit) == pytest.approx(kn * crit * (1 + s - 2.4) / (s * 2.4), rel=tol[1])
    assert sim.bonds.intact[0]
    _axial(sim, (1 + s) * (1 + 1e-6) * crit)
    assert not sim.bonds.intact[0]


@RUNS
def test_squeezed_bond_softens_from_its_compressive_strength(dim, precision, tol):
    s, cs = 1.0, 3.5
    sim = _sim(dim, softening=s, compression_strength=cs, precision=precision)
    kn = sim.bonds.kn[0]
    crit = cs * 2.0 * TRESCA * sim.bonds.area[0] / kn
    assert _axial(sim, -0.95 * crit) == pytest.approx(-kn * 0.95 * crit, rel=tol[0])
    assert _axial(sim, -1.5 * crit) == pytest.approx(-kn * crit * (1 + s - 1.5) / s, rel=tol[1])


def test_brittle_by_default():
    sim = _sim(3)
    crit = 2.0 * TRESCA * sim.bonds.area[0] / sim.bonds.kn[0]
    _axial(sim, 1.001 * crit)
    assert not sim.bonds.intact[0]
    with pytest.raises(MosaicValueError, match="softening"):
        DEMConfig(softening=-1.0)
    with pytest.raises(MosaicValueError, match="drag_frame"):
        DEMConfig(drag_frame="neighbours")


def _moving_pair(frame, v1, v2, steps=200, eta=5.0):
    cfg = DEMConfig(young=E, poisson=NU, drag=eta, drag_frame=frame, bond_damping=0.0)
    sim = Simulation(_pair(3), cfg)
    sim.v[0], sim.v[1] = v1, v2
    sim.run(steps)
    return sim


def test_fragment_drag_leaves_a_moving_block_free():
    u = np.array([0.01, -0.02, 0.005])
    free = _moving_pair("fragment", u, u)
    np.testing.assert_allclose(free.v, np.tile(u, (2, 1)), rtol=0, atol=1e-15)
    affine = _moving_pair("affine", u, u)
    decay = np.exp(-5.0 * 200 * affine.config.dt / affine.mass[0])
    np.testing.assert_allclose(affine.v, np.tile(u * decay, (2, 1)), rtol=1e-12)


def test_fragment_drag_damps_relative_motion_as_the_affine_drag():
    u = np.array([0.002, 0.001, 0.0])
    a = _moving_pair("fragment", u, -u)
    b = _moving_pair("affine", u, -u)
    np.testing.assert_allclose(a.v, b.v, rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-15)
    assert np.abs(a.v).max() < 0.5 * np.abs(u).max()  # and it is damped


def test_lammps_export_refuses_what_bpm_lacks(tmp_path):
    from dem.lammps import write_lammps

    for kw in ({"softening": 1.0}, {"drag_frame": "fragment"}):
        with pytest.raises(MosaicValueError, match="bpm/rotational"):
            write_lammps(_pair(3), tmp_path, config=DEMConfig(**kw))
