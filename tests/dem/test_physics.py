"""Physics checks of the bonded-particle model: conservation laws, elastic moduli, Tresca breaking."""

from functools import partial

import numpy as np
import pytest

from dem.bonds import BondModel, Bonds, bond_forces
from dem.integrate import mass_inertia, stable_dt
from dem.sample import Sample, lattice_sample, prepare_sample
from dem.simulation import DEMConfig, Simulation

Double = partial(DEMConfig, precision="double")  # the double path (test_mixed.py: mixed)


@pytest.fixture(scope="module")
def small2d():
    return prepare_sample(40, dim=2, rng=3)


@pytest.fixture(scope="module")
def small3d():
    return prepare_sample(40, dim=3, rng=4)


def _kick(sim, rng, scale=0.05):
    g = np.random.default_rng(rng)
    sim.v[:] = g.normal(0, scale, sim.v.shape)
    sim.w[:] = g.normal(0, 2 * scale, sim.w.shape)


@pytest.mark.parametrize("which", ["small2d", "small3d"])
def test_momentum_conserved_without_drag(which, request):
    sample = request.getfixturevalue(which)
    # weak glue: bonds break and broken pairs turn into frictional Hertz contacts on the way
    sim = Simulation(sample, Double(drag=0.0, tresca=1.0, young=1e3, bond_damping=0.2))
    _kick(sim, 1, scale=0.5)
    p0 = (sim.mass[:, None] * sim.v).sum(axis=0)
    sim.run(400)
    p1 = (sim.mass[:, None] * sim.v).sum(axis=0)
    scale = np.sum(sim.mass[:, None] * np.abs(sim.v))
    assert sim.broken_fraction > 0  # contacts did act
    np.testing.assert_allclose(p1, p0, atol=1e-12 * scale)


@pytest.mark.parametrize("which", ["small2d", "small3d"])
def test_energy_conserved_without_damping(which, request):
    sample = request.getfixturevalue(which)
    sim = Simulation(sample, Double(drag=0.0, tresca=1e12, young=1e3, friction=0.0, bond_damping=0.0, dt=1e-4,
                                   record_every=1000))
    _kick(sim, 2, scale=0.02)
    e = sim.energy()
    e0 = sum(e.values())
    worst = 0.0
    for _ in range(10):
        sim.run(1000)
        worst = max(worst, abs(sum(sim.energy().values()) - e0) / e0)
    assert sim.bonds.intact.all()
    assert worst < 1e-4


def _affine_moduli(directions, k, kt, volume_per_bond):
    """C11, C12 of a Bravais lattice of normal (k) and transverse (kt) bond springs, affine strain εxx."""
    n = np.asarray(directions, float)
    n /= np.linalg.norm(n, axis=1)[:, None]
    eps = np.zeros((n.shape[1], n.shape[1]))
    eps[0, 0] = 1.0
    dd = n @ eps.T                        # δd per unit length and strain
    dn = np.einsum("bi,bi->b", dd, n)
    f = k * dn[:, None] * n + kt * (dd - dn[:, None] * n)
    sigma = np.einsum("bi,bj->ij", n, f) / volume_per_bond / len(n)
    return sigma[0, 0], sigma[1, 1]


def _measure(sample, young):
    e = 2e-5
    sim = Simulation(sample, Double(young=young, tresca=1e12), strain=[e] + [0] * (sample.dim - 1),
                     steps=2000)
    sim.run(2000)
    s = sim.stress()
    return s[0, 0] / e, s[1, 1] / e


def test_young_modulus_triangular_lattice():
    E = 1e4
    c11, c12 = _measure(lattice_sample("triangular", (8, 8)), E)
    a, rb = 1.0, 0.5
    k, kt = E * 2 * rb / a, 12 * E * (2 * rb**3 / 3) / a**3
    angles = np.radians([0, 60, 120])
    dirs = np.stack([np.cos(angles), np.sin(angles)], 1)
    p11, p12 = _affine_moduli(dirs, k, kt, np.sqrt(3) / 2 / 3)  # cell area √3/2, 3 bonds per particle
    young = lambda c1, c2: (c1**2 - c2**2) / c1
    assert young(c11, c12) == pytest.approx(young(p11, p12), rel=0.10)
    assert c11 == pytest.approx(p11, rel=0.02)


def test_young_modulus_fcc_lattice():
    E = 1e4
    c11, c12 = _measure(lattice_sample("fcc", (3, 3, 3)), E)
    a, rb = 1.0, 0.5
    k, kt = E * np.pi * rb**2 / a, 12 * E * (np.pi * rb**4 / 4) / a**3
    dirs = [(1, 1, 0), (1, -1, 0), (1, 0, 1), (1, 0, -1), (0, 1, 1), (0, 1, -1)]
    p11, p12 = _affine_moduli(dirs, k, kt, (1 / np.sqrt(2)) / 6)
    young = lambda c1, c2: (c1 - c2) * (c1 + 2 * c2) / (c1 + c2)
    assert young(c11, c12) == pytest.approx(young(p11, p12), rel=0.10)


def _pair(dim):
    x = np.zeros((2, dim))
    x[1, 0] = 1.0
    return Sample(x + 2.0, np.full(2, 0.5), np.full(dim, 10.0), np.array([[0, 1]]))


@pytest.mark.parametrize("dim", [2, 3])
def test_single_bond_breaks_at_tresca_stress(dim):
    tau_c = 7.0
    cfg = Double(young=1e4, tresca=tau_c, drag=0.0, bond_damping=0.0)
    # pure tension: τ_max = σ/2 = kN δ / (2A) = E δ / (2 L0)
    crit = 2 * tau_c / cfg.young
    for factor, breaks in ((1 - 1e-6, False), (1 + 1e-6, True)):
        sim = Simulation(_pair(dim), cfg)
        sim.x[1, 0] += crit * factor
        sim.forces()
        assert (not sim.bonds.intact[0]) is breaks


@pytest.mark.parametrize("dim", [2, 3])
def test_shortened_bond_breaks_at_compression_strength(dim):
    tau_c, factor_c = 7.0, 3.0
    cfg = Double(young=1e4, tresca=tau_c, compression_strength=factor_c, drag=0.0, bond_damping=0.0)
    crit = 2 * tau_c / cfg.young  # pure axial stress: τ_max = E δ / (2 L0)
    for sign, limit in ((1.0, 1.0), (-1.0, factor_c)):
        for factor, breaks in ((1 - 1e-6, False), (1 + 1e-6, True)):
            sim = Simulation(_pair(dim), cfg)
            sim.x[1, 0] += sign * crit * limit * factor
            sim.forces()
            assert (not sim.bonds.intact[0]) is breaks


def test_tresca_disorder_spreads_limits_reproducibly(small2d):
    cfg = Double(tresca=2.0, tresca_disorder=0.4)
    a = Simulation(small2d, cfg, rng=5).tresca_limit
    b = Simulation(small2d, cfg, rng=5).tresca_limit
    assert np.array_equal(a, b) and a.min() >= 2.0 * 0.6 and a.max() <= 2.0 * 1.4
    assert a.std() == pytest.approx(2.0 * 0.4 / np.sqrt(3), rel=0.25)  # uniform on tresca·[1 − w, 1 + w]
    assert np.all(Simulation(small2d, Double(tresca=2.0)).tresca_limit == 2.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_bond_shear_stress_matches_beam_theory(dim):
    model = BondModel(young=1e4, tresca=1e12)
    s = _pair(dim)
    b = Bonds(s.bonds[:, 0], s.bonds[:, 1], s.x, s.radius, s.box, model)
    delta = 1e-6  # small enough that the stretch δ²/2 stays below the tolerance
    x = s.x.copy()
    x[1, 1] += delta
    f, t, _, tres = bond_forces(b, x, s.box, 2)
    rb, L, E = 0.5, 1.0, model.young
    area, inertia = (2 * rb, 2 * rb**3 / 3) if dim == 2 else (np.pi * rb**2, np.pi * rb**4 / 4)
    fs = 12 * E * inertia * delta / L**3          # clamped–clamped beam, ends held
    m = 6 * E * inertia * delta / L**2
    sigma, tau = m * rb / inertia, fs / area
    assert abs(f[1, 1]) == pytest.approx(fs, rel=1e-6)
    assert tres[0] == pytest.approx(np.sqrt((sigma / 2) ** 2 + tau**2), rel=1e-6)


def test_chain_breaks_when_strain_reaches_tresca_limit():
    n = 12
    x = np.stack([np.arange(n) + 0.5, np.full(n, 2.0)], 1)
    bonds = np.array([[k, k + 1] for k in range(n - 1)] + [[0, n - 1]])
    s = Sample(x, np.full(n, 0.5), np.array([n, 6.0]), bonds)
    cfg = Double(young=1e4, tresca=5.0)
    crit = 2 * 5.0 / 1e4
    steps = 4000
    sim = Simulation(s, cfg, strain=[2 * crit, 0.0], steps=steps)
    sim.run(steps)
    first = np.nanmin(sim.break_time)
    strain_at_break = sim.erate[0] * first
    assert strain_at_break == pytest.approx(crit, abs=2 * sim.erate[0] * cfg.dt)


def test_bond_dashpot_dissipates_and_keeps_momentum(small2d):
    from dem.bonds import bond_damping

    sim = Simulation(small2d, Double(drag=0.0, tresca=1e12, bond_damping=0.5))
    _kick(sim, 4, scale=0.05)
    f, t = bond_damping(sim.bonds, sim.x, sim.v, sim.w, sim.radius, sim.box, 0.5, sim.mass)
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-12)
    # power of the dashpots on the particles is never positive
    power = np.sum(f * sim.v) + np.sum(t * sim.w)
    assert power < 0
    e0 = sum(sim.energy().values())
    sim.run(300)
    assert sum(sim.energy().values()) < e0


def test_largest_stable_time_step_is_stable(small2d):
    # dt just below the network's limit: an undamped run stays bounded; above it it is refused
    quiet = dict(drag=0.0, tresca=1e12, friction=0.0, bond_damping=0.0)
    limit = Simulation(small2d, Double(**quiet, dt=1e-5)).dt_limit
    with pytest.raises(ValueError, match="stability limit"):
        Simulation(small2d, Double(**quiet, dt=limit * 1.0001))
    sim = Simulation(small2d, Double(**quiet, dt=0.95 * limit, record_every=10**6))
    _kick(sim, 5, scale=0.02)
    e0 = sum(sim.energy().values())
    sim.run(2000)
    e1 = sum(sim.energy().values())
    assert np.all(np.isfinite(sim.x)) and abs(e1 - e0) < 0.1 * e0


def test_stiff_contacts_count_in_the_time_step_check(small2d):
    # at the SI's kn a glued pair's Hertz contact is stiffer than its bond: the step check counts it,
    # and contacts 1e25 times stiffer are refused before a run that would blow up
    bonds_only = stable_dt(Simulation(small2d, Double(dt=1e-5)).bonds, *mass_inertia(small2d.radius, 2, 1.0))
    limit = Simulation(small2d, Double(dt=1e-5)).dt_limit
    assert limit < 0.8 * bonds_only
    with pytest.raises(ValueError, match="set by the glued pairs. contacts"):
        Simulation(small2d, Double(kn=1e30))
    with pytest.raises(ValueError, match=r"set by the bonds \(young 1e\+09\)"):
        Simulation(small2d, Double(young=1e9))


def test_strains_up_to_where_the_box_would_invert():
    from dem.simulation import check_strain

    assert check_strain([-0.999, 0.5], 2).tolist() == [-0.999, 0.5]
    with pytest.raises(ValueError, match="invert the box"):
        check_strain([-1.0, 0.0], 2)
    with pytest.raises(ValueError, match="finite"):
        check_strain([np.nan, 0.0], 2)


@pytest.mark.parametrize("dim", [2, 3])
def test_glued_pair_touches_only_after_its_bond_breaks_without_glued_contact(dim):
    push = 1e-3
    forces = {}
    for glued in (True, False):
        sim = Simulation(_pair(dim), Double(young=1e4, tresca=1e12, drag=0.0, bond_damping=0.0,
                                               glued_contact=glued))
        sim.x[1, 0] -= push
        forces[glued] = sim.forces()[0][1, 0]
    kN = 1e4 * sim.bonds.area[0] / 1.0
    assert forces[False] == pytest.approx(kN * push, rel=1e-9)  # the bond alone
    hertz = 1e5 * np.sqrt(0.25) * push**1.5  # kn √R* δ^{3/2}, R* = 1/4
    assert forces[True] == pytest.approx(kN * push + hertz, rel=1e-9)
    # once broken, the pair is a contact from the overlap it was glued at
    sim = Simulation(_pair(dim), Double(young=1e4, tresca=1e-9, drag=0.0, bond_damping=0.0, glued_contact=False))
    sim.x[1, 0] -= push
    sim.forces()
    assert not sim.bonds.intact[0]
    assert sim.forces()[0][1, 0] == pytest.approx(hertz, rel=1e-9)
