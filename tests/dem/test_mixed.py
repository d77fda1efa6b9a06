"""Mixed precision (DEMConfig(precision="mixed"), dem._mixed): the physics checks of test_physics hold,
it follows double to float32 rounding, and bonds break exactly where they do in double."""

import numpy as np
import pytest

from dem._mixed import MARGIN, RESOLUTION
from dem.sample import Sample, lattice_sample, prepare_sample
from dem.simulation import DEMConfig, Simulation
from globalchart.errors import MosaicValueError

MIXED = {"precision": "mixed"}


@pytest.fixture(scope="module")
def small3d():
    return prepare_sample(40, dim=3, rng=4)


@pytest.fixture(scope="module")
def medium3d():
    return prepare_sample(200, dim=3, rng=11)


def _kick(sim, rng, scale):
    g = np.random.default_rng(rng)
    sim.v[:] = g.normal(0, scale, sim.v.shape)
    sim.w[:] = g.normal(0, 2 * scale, sim.w.shape)


def test_precision_is_checked():
    with pytest.raises(MosaicValueError, match="precision must be one of double, mixed"):
        DEMConfig(precision="single")


def test_mixed_runs_float32_arithmetic(small3d):
    sim = Simulation(small3d, DEMConfig(**MIXED))
    sim.run(2)
    assert sim._kernel.mixed and sim._kernel._cast32.get("kn", sim.bonds.kn).dtype == np.float32
    assert sim.x.dtype == sim.v.dtype == sim.bonds.ui.dtype == np.float64  # the state stays double


def test_mixed_momentum_conserved_without_drag(small3d):
    sim = Simulation(small3d, DEMConfig(drag=0.0, tresca=1.0, young=1e3, bond_damping=0.2, **MIXED))
    _kick(sim, 1, 0.5)
    p0 = (sim.mass[:, None] * sim.v).sum(axis=0)
    sim.run(400)
    p1 = (sim.mass[:, None] * sim.v).sum(axis=0)
    scale = np.sum(sim.mass[:, None] * np.abs(sim.v))
    assert sim.broken_fraction > 0
    # each bond's force acts on both ends with opposite signs (one float32 number), summed in float64
    np.testing.assert_allclose(p1, p0, atol=1e-12 * scale)


def test_mixed_energy_conserved_without_damping(small3d):
    sim = Simulation(small3d, DEMConfig(drag=0.0, tresca=1e12, young=1e3, friction=0.0, bond_damping=0.0, dt=1e-4,
                                        record_every=1000, **MIXED))
    _kick(sim, 2, 0.02)
    e0 = sum(sim.energy().values())
    worst = 0.0
    for _ in range(10):
        sim.run(1000)
        worst = max(worst, abs(sum(sim.energy().values()) - e0) / e0)
    assert sim.bonds.intact.all()
    assert worst < 1e-4


def test_mixed_young_modulus_fcc_lattice():
    E, e = 1e4, 2e-5
    sim = Simulation(lattice_sample("fcc", (3, 3, 3)), DEMConfig(young=E, tresca=1e12, **MIXED), strain=[e, 0, 0],
                     steps=2000)
    sim.run(2000)
    c11, c12 = sim.stress()[0, 0] / e, sim.stress()[1, 1] / e
    a, rb = 1.0, 0.5
    k, kt = E * np.pi * rb**2 / a, 12 * E * (np.pi * rb**4 / 4) / a**3
    n = np.array([(1, 1, 0), (1, -1, 0), (1, 0, 1), (1, 0, -1), (0, 1, 1), (0, 1, -1)], float) / np.sqrt(2)
    # affine moduli of the lattice's normal and transverse springs (as test_physics), strain εxx
    dd = np.zeros_like(n)
    dd[:, 0] = n[:, 0]
    dn = np.einsum("bi,bi->b", dd, n)
    f = k * dn[:, None] * n + kt * (dd - dn[:, None] * n)
    sigma = np.einsum("bi,bj->ij", n, f) / ((1 / np.sqrt(2)) / 6) / len(n)
    young = lambda c1, c2: (c1 - c2) * (c1 + 2 * c2) / (c1 + c2)
    assert young(c11, c12) == pytest.approx(young(sigma[0, 0], sigma[1, 1]), rel=0.10)


def _pair():
    x = np.zeros((2, 3))
    x[1, 0] = 1.0
    return Sample(x + 2.0, np.full(2, 0.5), np.full(3, 10.0), np.array([[0, 1]]))


@pytest.mark.parametrize("limit", [1.0, 3.0], ids=["tension", "compression"])
def test_mixed_single_bond_breaks_at_tresca_stress(limit):
    tau_c = 7.0
    cfg = DEMConfig(young=1e4, tresca=tau_c, compression_strength=3.0, drag=0.0, bond_damping=0.0, **MIXED)
    crit = 2 * tau_c / cfg.young  # pure axial stress: τ_max = E δ / (2 L0)
    sign = 1.0 if limit == 1.0 else -1.0
    for factor, breaks in ((1 - 1e-6, False), (1 + 1e-6, True)):
        sim = Simulation(_pair(), cfg)
        sim.x[1, 0] += sign * crit * limit * factor
        sim.forces()
        assert (not sim.bonds.intact[0]) is breaks


def _turned(sample, precision, rng=3):
    """A bonded sample with turned frames, spins, velocities and a strain rate (as tests/dem/test_fast.py)."""
    g = np.random.default_rng(rng)
    sim = Simulation(sample, DEMConfig(bond_damping=0.3, tresca=1e12, precision=precision),
                     strain=[0.01, -0.004, 0.002], steps=50)
    sim.t = 3 * sim.config.dt
    for _ in range(3):
        sim.bonds.rotate(g.normal(0, 20.0, sim.w.shape), 1e-3)
    sim.v[:] = g.normal(0, 0.3, sim.v.shape)
    sim.w[:] = g.normal(0, 0.5, sim.w.shape)
    sim.x[:] += g.normal(0, 0.01, sim.x.shape)
    return sim


def test_mixed_forces_match_double_to_float32(medium3d):
    runs = {p: _turned(medium3d, p) for p in ("double", "mixed")}
    out = {p: sim._kernel.compute(sim.x, sim.v, sim.w, sim.box, sim.rate) for p, sim in runs.items()}
    for a, b in zip(out["double"][:4], out["mixed"][:4]):
        scale = np.max(np.abs(a))
        # float32 resolves the bonds' turns to ~1e-7 of their frames; the forces follow to ~1e-6
        assert np.max(np.abs(a - b)) < 5e-6 * scale
        assert np.max(np.abs(a - b)) > 1e-12 * scale  # really float32 arithmetic
    assert out["double"][4] == out["mixed"][4] > 0  # the same glued contacts touch


def test_mixed_run_follows_double(medium3d):
    """A quiet run (no friction, no breaking): 100 steps of mixed stay with double to float32 rounding,
    the frames (turned by float32 increments on float64 frames) to well below float32's own resolution."""
    runs = []
    for p in ("double", "mixed"):
        sim = Simulation(medium3d, DEMConfig(tresca=1e12, friction=0.0, precision=p), strain=[0.01, -0.004, 0.002],
                         steps=500)
        _kick(sim, 4, 0.01)
        sim.run(100)
        runs.append((sim.x.copy(), sim.w.copy(), sim.stress(), sim.bonds.ui.copy(), sim.bonds.pj.copy()))
    for (a, b), tol in zip(zip(*runs), (1e-8, 3e-4, 3e-5, 3e-7, 3e-7)):
        assert np.max(np.abs(a - b)) < tol * np.max(np.abs(a))


def test_mixed_refines_near_limit_bonds_in_double(medium3d):
    """float32's failure stresses lie within the refinement band of double's; bonds in the band below
    their limit get double's failure stress (to 1e-12), the rest keep float32's; the breaking decision
    then is exactly double's."""
    sims = {p: _turned(medium3d, p, rng=5) for p in ("double", "mixed")}
    tres = {p: sim._kernel.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)[3] for p, sim in sims.items()}
    ref = tres["double"]
    young = sims["mixed"].config.young
    assert np.max(np.abs(tres["mixed"] - ref)) < RESOLUTION * young / 3  # measured ≈ 1.2e-7 E
    limit = ref * np.where(np.arange(ref.size) % 2 == 0, 1 + 1e-7, 1 - 1e-7)  # every bond right at its limit
    limit[::5] = 10 * ref.max()  # some far below it
    got = sims["mixed"]._kernel.refine(tres["mixed"].copy(), limit)
    near = ref > limit * (1 - MARGIN) - RESOLUTION * young
    assert near.sum() > 0.5 * ref.size
    np.testing.assert_allclose(got[near], ref[near], rtol=1e-12)
    assert np.array_equal(got > limit, ref > limit)
    assert np.array_equal(got[::5], tres["mixed"][::5])  # far from the limit: left as float32 gave them


def test_mixed_slices_change_nothing_per_bond(medium3d):
    """Mixed precision in slices of 64 bonds (shifts and frame turns per slice) gives the same forces,
    torques, failure stresses and turned frames as in one slice, bit for bit (the virial to rounding)."""
    sims = [_turned(medium3d, "mixed") for _ in range(2)]
    sims[1]._kernel.chunk = 64
    w = np.random.default_rng(7).normal(0, 30.0, sims[0].w.shape)
    out = []
    for sim in sims:
        sim._kernel.rotate(w, 1e-3, lazy=True)
        out.append(sim._kernel.compute(sim.x, sim.v, sim.w, sim.box, sim.rate))
    assert sims[0].bonds.n_intact > 8 * 64 and len(sims[1]._kernel._kb_where) > 8
    for q in (0, 1, 3):  # force, torque, failure stress
        assert np.array_equal(out[0][q], out[1][q])
    np.testing.assert_allclose(out[1][2], out[0][2], rtol=1e-5, atol=1e-6 * np.abs(out[0][2]).max())
    for name in ("ui", "uj", "pi", "pj"):
        assert np.array_equal(getattr(sims[0].bonds, name), getattr(sims[1].bonds, name))


@pytest.mark.parametrize("lazy", [False, True], ids=["now", "in-pass"])
def test_mixed_frames_turn_by_float32_increments(medium3d, lazy):
    """The frames turned by float32 increments R − I (at once, or slice by slice inside the pass) match the
    reference Rodrigues rotation in float64 to ≈ 1e-7 of the turn (its float32 rounding), below the 6e-8 to
    which float32 frames would be held at every step."""
    sim = _turned(medium3d, "mixed")
    b, names = sim.bonds, ("ui", "uj", "pi", "pj")
    before = {name: getattr(b, name).copy() for name in names}
    w = np.random.default_rng(8).normal(0, 30.0, sim.w.shape)  # |ω dt| ≈ 0.05
    b.rotate(w, 1e-3)
    ref = {name: getattr(b, name).copy() for name in names}
    for name in names:
        setattr(b, name, np.asfortranarray(before[name]))
    sim._kernel.rotate(w, 1e-3, lazy=lazy)
    if lazy:
        sim._kernel.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)
    turn = np.max(np.linalg.norm(w, axis=1)) * 1e-3
    for name in names:
        err = np.max(np.abs(getattr(b, name) - ref[name]))
        assert 0 < err < min(3e-7 * turn, 3e-8)
