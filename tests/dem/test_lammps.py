"""LAMMPS interop: files written for the BPM package, a round trip through the pip wheel when present."""

import os

import numpy as np
import pytest

from pathlib import Path

from dem._vec import minimum_image
from dem.lammps import fragments_from_dump, load_lammps, read_lammps_dump, run_input, write_lammps
from dem.sample import Sample, lattice_sample, prepare_sample
from dem.simulation import DEMConfig


def test_data_file_lists_every_particle_and_bond(tmp_path):
    s = lattice_sample("fcc", (2, 2, 2))
    data, script = write_lammps(s, tmp_path, strain=[0.01, 0.0, -0.01], steps=100)
    text = data.read_text()
    assert f"{s.n} atoms" in text and f"{len(s.bonds)} bonds" in text
    atoms = text.split("Atoms # bpm/sphere")[1].split("Bonds")[0].split()
    assert len(atoms) == 8 * s.n
    inp = script.read_text()
    for needle in ("bond_style      bpm/rotational", "nve/bpm/sphere", "fix             strain all deform",
                   "fix             drag all viscous", "read_data       data.bpm"):
        assert needle in inp
    rate = 0.01 / (100 * DEMConfig().dt)
    assert f"x erate {rate!r}" in inp


def test_bad_strain_refused(tmp_path):
    from globalchart.errors import MosaicValueError

    with pytest.raises(MosaicValueError, match="invert"):
        write_lammps(lattice_sample("fcc", (2, 2, 2)), tmp_path, strain=[-1.0, 0, 0])


def test_round_trip_through_lammps(tmp_path):
    lmp = load_lammps()
    if lmp is None:
        pytest.skip("the lammps pip wheel is not importable (pip install -e '.[lammps]')")
    s = prepare_sample(120, dim=3, rng=2)
    write_lammps(s, tmp_path, strain=[0.0005, 0.0005, 0.0005], steps=200, dump_every=100)
    run_input(tmp_path)
    fr = read_lammps_dump(tmp_path / "atoms.dump", tmp_path / "bonds.dump", dim=3, frame=0)
    np.testing.assert_allclose(fr["box"], s.box)
    np.testing.assert_allclose(np.sort(fr["radius"]), np.sort(s.radius), atol=1e-5)  # dumps keep 6 digits
    assert len(fr["bonds"]) == len(s.bonds)
    labels, last = fragments_from_dump(tmp_path, dim=3)
    np.testing.assert_allclose(last["box"], s.box * (1 + 0.0005), rtol=1e-9)
    assert last["step"] == 200
    # well below the breaking strain: every bond survives and the sample is one fragment
    assert len(last["bonds"]) == len(s.bonds) and labels.max() == 0


def test_lammps_input_runs_as_long_as_the_run_it_stands_for(tmp_path):
    # --until-strain goes on at the same rate past --strain: LAMMPS must run those steps too
    from dem.lammps import write_lammps
    from dem.sample import lattice_sample
    from dem.simulation import DEMConfig

    s = lattice_sample("triangular", (4, 4))
    write_lammps(s, tmp_path / "a", strain=[0.004, 0.004], steps=100)
    write_lammps(s, tmp_path / "b", strain=[0.004, 0.004], steps=100, run_steps=250,
                 config=DEMConfig(tresca_disorder=0.5))
    a, b = ((tmp_path / k / "in.bpm").read_text().splitlines() for k in "ab")
    rate = lambda lines: [ln for ln in lines if "erate" in ln]
    assert rate(a) == rate(b) and "run             100" in a and "run             250" in b
    assert any(ln.startswith("# note: bond limits spread by tresca_disorder") for ln in b)


def test_a_2d_export_gives_lammps_the_models_masses_dashpots_and_contact_radii(tmp_path):
    # bpm/rotational takes its damping as a force per velocity (the fraction of critical was once written
    # raw, 40 times too little), read_data weighs particles as spheres (0.67 of a disc's mass), and a
    # glued pair must not overlap in LAMMPS, whose contacts have no rest overlap
    lmp = load_lammps()
    if lmp is None:
        pytest.skip("the lammps pip wheel is not importable (pip install -e '.[lammps]')")
    from dem.lammps import _coefficients

    s = prepare_sample(150, dim=2, rng=3)
    cfg = DEMConfig()
    write_lammps(s, tmp_path, config=cfg, strain=[0.0005, 0.0005], steps=50, dump_every=50)
    r = np.asarray(s.radius)
    m = cfg.density * np.pi * r ** 2
    mi, mj = m[s.bonds[:, 0]], m[s.bonds[:, 1]]
    c = _coefficients(s, cfg)
    np.testing.assert_allclose(c["gamma"], 2 * cfg.bond_damping * np.sqrt(c["Kr"] * mi * mj / (mi + mj)), rtol=1e-12)
    assert np.ptp(c["gamma"]) > 0.05 * c["gamma"].mean()  # every bond its own dashpot, not the mean's
    L = _run_until(lmp, tmp_path, None)
    try:
        order = np.argsort(L.numpy.extract_atom("id")[: s.n])
        mass = np.array(L.numpy.extract_atom("rmass")[: s.n])[order]
        rc = np.array(L.numpy.extract_atom("radius")[: s.n])[order]
        r0 = np.array(L.numpy.extract_atom("d_radius0")[: s.n])[order]
    finally:
        L.close()
    np.testing.assert_allclose(mass, m, rtol=1e-12)
    np.testing.assert_allclose(r0, r, rtol=1e-15)
    i, j = s.bonds.T
    L0 = np.linalg.norm(minimum_image(s.x[j] - s.x[i], s.box), axis=1)
    assert np.all(rc[i] + rc[j] <= L0 * (1 + 1e-12)) and np.all(rc <= r)
    assert np.any(r[i] + r[j] > L0 + 1e-3)  # the model's radii do overlap there


# -- one bond, LAMMPS against the model --------------------------------------------------------------


def _run_until(lmp, folder, more=("run 0",)):
    """A LAMMPS instance that has read ``folder``'s in.bpm up to its dumps and run (then ``more``)."""
    lines = [ln for ln in (Path(folder) / "in.bpm").read_text().splitlines() if not ln.startswith(("dump", "run"))]
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        L = lmp.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
        # the bonds left, for _bonds_left (thermo's 'bonds' keeps the initial count)
        L.commands_string("\n".join(lines + ["compute bonds_left all reduce sum c_nbond",
                                              "thermo_style custom step c_bonds_left", "thermo_modify norm no"]
                                     + list(more or ())))
    finally:
        os.chdir(cwd)
    return L


def _bonds_left(L):
    return L.last_thermo()["c_bonds_left"] / 2


def _set(L, x, turns=None, v=None):
    """Put LAMMPS' particles at ``x`` (N, d), turned by ``turns`` (rotation vectors), moving at ``v``; run 0."""
    g = lambda a: format(float(a), ".17g")
    for k in range(len(x)):
        p = np.zeros(3)
        p[: x.shape[1]] = x[k]
        L.command(f"set atom {k + 1} x {g(p[0])} y {g(p[1])} z {g(p[2])}")
        rv = np.zeros(3) if turns is None else np.asarray(turns[k], float)
        a = np.linalg.norm(rv)
        ax = rv / a if a > 0 else np.array([0.0, 0.0, 1.0])
        L.command(f"set atom {k + 1} quat {g(ax[0])} {g(ax[1])} {g(ax[2])} {g(np.degrees(a))}")
        if v is not None:
            u = np.zeros(3)
            u[: x.shape[1]] = v[k]
            L.command(f"set atom {k + 1} vx {g(u[0])} vy {g(u[1])} vz {g(u[2])}")
    L.command("run 0")
    n = len(x)
    order = np.argsort(L.numpy.extract_atom("id")[:n])
    f = np.array(L.numpy.extract_atom("f")[:n])[order]
    t = np.array(L.numpy.extract_atom("torque")[:n])[order]
    return f[:, : x.shape[1]], (t[:, 2] if x.shape[1] == 2 else t)


def _turned(bonds, turns):
    """The bonds' attached frames turned with their particles by ``turns`` (rotation vectors, (N, 3))."""
    from scipy.spatial.transform import Rotation

    R = Rotation.from_rotvec(np.asarray(turns, float)).as_matrix()
    d = bonds.dim
    for side, names in ((bonds.i, ("ui", "pi")), (bonds.j, ("uj", "pj"))):
        for name in names[: 1 if d == 2 else 2]:
            u = getattr(bonds, name)
            setattr(bonds, name, np.asfortranarray(np.einsum("bij,bj->bi", R[side][:, :d, :d], u)))
    return bonds


def _beam(sample, cfg, x, turns, v=None):
    from dem.bonds import Bonds, bond_damping, bond_forces
    from dem.integrate import mass_inertia

    b = _turned(Bonds(sample.bonds[:, 0], sample.bonds[:, 1], sample.x, sample.radius, sample.box,
                      cfg.bond_model()), turns)
    f, t, _, _ = bond_forces(b, x, sample.box, sample.n)
    if v is not None:
        w = np.zeros(sample.n) if sample.dim == 2 else np.zeros((sample.n, 3))
        m, _ = mass_inertia(sample.radius, sample.dim, cfg.density)
        fd, td = bond_damping(b, x, v, w, sample.radius, sample.box, cfg.bond_damping, m)
        f = f + fd
    return f, t


def _lammps_or_skip():
    lmp = load_lammps()
    if lmp is None:
        pytest.skip("the lammps pip wheel is not importable (pip install -e '.[lammps]')")
    return lmp


# a bond between unequal particles glued at an overlap, along a skew direction
_AXIS = {2: np.array([0.6, -0.8]), 3: np.array([0.6, -0.3, 0.74]) / np.linalg.norm([0.6, -0.3, 0.74])}
_L0 = 0.93


def _one_bond(dim):
    x = np.stack([np.full(dim, 3.0), 3.0 + _L0 * _AXIS[dim]])
    return Sample(x, np.array([0.5, 0.45]), np.full(dim, 10.0), np.array([[0, 1]]))


def _sideways(dim):
    n = _AXIS[dim]
    if dim == 2:
        return np.array([-n[1], n[0]])
    p = np.cross(n, [0.0, 0.0, 1.0])
    return p / np.linalg.norm(p)


def _moves(dim):
    """(name, displacement of j, rotation vectors of i and j), each near 0.6 of its ratio-rule limit in LAMMPS."""
    n, s = _AXIS[dim], _sideways(dim)
    bend_axis = np.array([0.0, 0.0, 1.0]) if dim == 2 else np.cross(n, s)
    zero = np.zeros(3)
    moves = [("stretch", 1.7e-3 * n, zero, zero), ("shear", 4e-3 * s, zero, zero),
             ("turn j", 0 * n, zero, 4e-3 * bend_axis), ("turn i", 0 * n, 4e-3 * bend_axis, zero),
             ("bend", 0 * n, -2e-3 * bend_axis, 2e-3 * bend_axis)]
    if dim == 3:
        moves += [("twist", 0 * n, zero, 0.02 * np.append(n, [])[:3])]
    return moves


@pytest.mark.parametrize("dim", [2, 3])
def test_one_bond_has_the_beams_forces_and_torques_in_lammps(tmp_path, dim):
    # Every mode of one bond, stretched, sheared sideways, one end turned, bent, twisted, to about 0.6 of
    # its breaking sum: LAMMPS' forces and torques are the clamped beam's. They agree to O(deformation)
    # (observed <= 3e-5 of the largest component, 3e-4 for the twist of 0.02: the finite rotations are
    # parametrized differently, LAMMPS takes angles, the beam their sines), plus LAMMPS' floor of
    # ~1e-8 Ks L0 (acos of cosines near 1). bpm/rotational's default 'smooth' would scale them by
    # 1 - B^4 (B the breaking sum): 13 %.
    lmp = _lammps_or_skip()
    s = _one_bond(dim)
    cfg = DEMConfig(failure="ratio", compression_relief=1.0, drag=0.0, bond_damping=0.0)
    write_lammps(s, tmp_path, config=cfg, strain=[0.0] * dim, steps=10)
    L = _run_until(lmp, tmp_path)
    try:
        for name, dx, ti, tj in _moves(dim):
            x = s.x.copy()
            x[1] += dx
            fl, tl = _set(L, x, [ti, tj])
            fo, to = _beam(s, cfg, x, [ti, tj])
            scale = max(np.abs(fo).max(), np.abs(to).max())
            assert np.abs(fl - fo).max() < 1e-3 * scale, name
            assert np.abs(tl - to).max() < 1e-3 * scale, name
    finally:
        L.close()


def test_every_bond_gets_its_own_beam_and_dashpot_in_lammps(tmp_path):
    # three unequal particles, two unequal bonds, every particle displaced, turned and moving: LAMMPS'
    # forces (beams + dashpots) and torques (beams) are the model's bond by bond (one coefficient set for
    # all, the mean beam's, is 7 % off here). The agreement is O(deformation): LAMMPS' shear force Ks r γ
    # grows with the bond's length r, the beam's 12 E I sin γ cos γ / (L0 r) falls with it, 2 × the
    # stretch apart. The dashpots' torques differ: the model's act at the glue points r_i n, r_j n,
    # LAMMPS' at the bond's midpoint.
    lmp = _lammps_or_skip()
    x = np.array([[3.0, 3.0, 3.0], [3.93, 3.1, 3.0], [4.5, 3.9, 3.2]])
    s = Sample(x, np.array([0.5, 0.45, 0.55]), np.full(3, 10.0), np.array([[0, 1], [1, 2]]))
    cfg = DEMConfig(failure="ratio", compression_relief=1.0, drag=0.0)
    write_lammps(s, tmp_path, config=cfg, strain=[0.0] * 3, steps=10)
    rng = np.random.default_rng(5)
    dx, turns, v = 3e-4 * rng.normal(size=(3, 3)), 3e-4 * rng.normal(size=(3, 3)), 0.05 * rng.normal(size=(3, 3))
    L = _run_until(lmp, tmp_path)
    try:
        fl, _ = _set(L, x + dx, turns, v)
        _, tl = _set(L, x + dx, turns, 0 * v)
    finally:
        L.close()
    fo, _ = _beam(s, cfg, x + dx, turns, v)
    _, to = _beam(s, cfg, x + dx, turns)
    scale = max(np.abs(fo).max(), np.abs(to).max())
    assert np.abs(fl - fo).max() < 1e-3 * scale
    assert np.abs(tl - to).max() < 1e-3 * scale


def _step(L):
    """One step of 1e-12: bpm/rotational breaks bonds in a run's steps, never in its setup (run 0)."""
    L.command("timestep 1e-12")
    L.command("run 1")


def _breaks_in_lammps(lmp, folder, x, turns=None):
    L = _run_until(lmp, folder)
    try:
        _set(L, x, turns)
        _step(L)
        left = _bonds_left(L)
    finally:
        L.close()
    return left == 0


@pytest.mark.parametrize("failure, dim", [("ratio", 2), ("ratio", 3), ("tresca", 3)])
def test_one_bond_breaks_at_the_same_stretch_in_lammps(tmp_path, failure, dim):
    from dem.simulation import Simulation

    lmp = _lammps_or_skip()
    s = _one_bond(dim)
    cfg = DEMConfig(failure=failure, compression_relief=1.0, drag=0.0, bond_damping=0.0)
    # pure tension: σ_t (ratio) or 2 τ_c (Tresca) = E δ / L0
    crit = (cfg.tensile_strength if failure == "ratio" else 2 * cfg.tresca) * _L0 / cfg.young
    write_lammps(s, tmp_path, config=cfg, strain=[0.0] * dim, steps=10)
    # to 1e-5: LAMMPS finds the bond's shear angle as acos(cos γ), which reads a straight bond as turned by
    # up to √(2 ε_machine) ≈ 1.5e-8 rad, a shear force that adds ~2e-6 to the breaking sum
    for factor, broken in ((1 - 1e-5, False), (1 + 1e-5, True)):
        x = s.x.copy()
        x[1] += factor * crit * _AXIS[dim]
        assert _breaks_in_lammps(lmp, tmp_path, x) is broken
        sim = Simulation(s, cfg)
        sim.x[:] = x
        sim.forces()
        assert (not sim.bonds.intact[0]) is broken


def test_a_sideways_bond_breaks_in_lammps_by_its_shear_force_alone(tmp_path):
    # What still differs: bpm/rotational's Tb is the moment of the ends' relative rotation, so a sideways
    # displacement (ends parallel) counts only Fr/Fcr + Fs/Fcs; the ratio rule here also counts the
    # end moments it causes, F_s L0 / 2 against σ_b I / r_b, and breaks the bond 5 times sooner.
    from scipy.optimize import brentq

    from dem.lammps import _coefficients
    from dem.simulation import Simulation

    lmp = _lammps_or_skip()
    s = _one_bond(3)
    cfg = DEMConfig(failure="ratio", compression_relief=1.0, drag=0.0, bond_damping=0.0)
    write_lammps(s, tmp_path, config=cfg, strain=[0.0] * 3, steps=10)
    c = {k: float(v[0]) for k, v in _coefficients(s, cfg).items()}

    def lammps_sum(d):  # bpm/rotational: Fs = Ks r γ, γ the angle the bond turned, Fr = Kr (r − L0)
        r = np.hypot(_L0, d)
        return c["Kr"] * (r - _L0) / c["Fcr"] + c["Ks"] * r * np.arctan2(d, _L0) / c["Fcs"] - 1.0

    crit = brentq(lammps_sum, 1e-9, 0.5, xtol=1e-15)
    for factor, broken in ((1 - 1e-5, False), (1 + 1e-5, True)):
        x = s.x.copy()
        x[1] += factor * crit * _sideways(3)
        assert _breaks_in_lammps(lmp, tmp_path, x) is broken
    sim = Simulation(s, cfg)
    sim.x[1] += 0.2 * crit * _sideways(3)
    sim.forces()
    assert not sim.bonds.intact[0]


def test_a_broken_bond_leaves_its_pair_at_rest_in_lammps(tmp_path):
    # the pair was glued at an overlap of 0.07: in LAMMPS with the model's radii the broken bond's
    # contact would push the two apart at once with kn √R* 0.07^1.5 ≈ 900 (the bond held 2.4)
    lmp = _lammps_or_skip()
    from dem.contacts import ContactModel, contact_forces

    s = _one_bond(3)
    cfg = DEMConfig(failure="ratio", compression_relief=1.0, drag=0.0, bond_damping=0.0)
    write_lammps(s, tmp_path, config=cfg, strain=[0.0] * 3, steps=10)
    n = _AXIS[3]
    L = _run_until(lmp, tmp_path)
    try:
        _set(L, s.x, [np.zeros(3), 0.2 * n])  # twisted far past its limit: broken
        _step(L)
        f, _ = _set(L, s.x, [np.zeros(3), 0.2 * n])
        assert _bonds_left(L) == 0
        assert np.abs(f).max() < 1e-9
        x = s.x.copy()
        x[1] -= 0.005 * n  # pushed 0.005 closer: Hertz from the glued overlap, as here
        f, _ = _set(L, x, [np.zeros(3), 0.2 * n])
    finally:
        L.close()
    ov0 = 0.95 - _L0
    fo, *_ = contact_forces(np.array([[0, 1]]), x, np.zeros((2, 3)), np.zeros((2, 3)), s.radius, s.box,
                            ContactModel(kn=cfg.kn), overlap0=np.array([ov0]))
    # the contact radii (0.5 − ov0/2, 0.45 − ov0/2) make R* 3.6 % smaller: √R* 1.8 % off
    np.testing.assert_allclose(f, fo, rtol=0.025)
    assert fo[1] @ n > 1.0


@pytest.mark.parametrize("speed", [1e-4, 1.0])
def test_contacts_have_the_models_friction_in_lammps(tmp_path, speed):
    # F_t = −min(γ_t |v_t|, μ F_n) v̂_t, viscous below the Coulomb limit (slow) and at it (fast); the export
    # once gave LAMMPS' tangential model zero damping, i.e. no friction at all
    lmp = _lammps_or_skip()
    from dem.contacts import ContactModel, contact_forces

    # particle 1 touches 2 (overlap 0.01), glued to 0 without overlap (so its contact radius is its own)
    n, side = _AXIS[3], _sideways(3)
    x = np.stack([np.full(3, 3.0) - 1.0 * side, np.full(3, 3.0), 3.0 + 0.94 * n])
    s = Sample(x, np.array([0.5, 0.5, 0.45]), np.full(3, 10.0), np.array([[0, 1]]))
    cfg = DEMConfig(drag=0.0, bond_damping=0.0)
    write_lammps(s, tmp_path, config=cfg, strain=[0.0] * 3, steps=10)
    v = np.zeros((3, 3))
    v[2] = speed * side
    L = _run_until(lmp, tmp_path)
    try:
        fl, _ = _set(L, x, v=v)
    finally:
        L.close()
    fo, *_ = contact_forces(np.array([[1, 2]]), x, v, np.zeros((3, 3)), s.radius, s.box, cfg.contact_model())
    assert np.abs(fo[2] @ side) > 1e-3
    np.testing.assert_allclose(fl[2], fo[2], rtol=1e-6, atol=1e-9 * np.abs(fo).max())


def test_a_2d_dump_reads_back_as_2d(tmp_path):
    # read_lammps_dump tells a 2D run's dump from a 3D one (it used to come back (N, 3))
    lmp = load_lammps()
    if lmp is None:
        pytest.skip("the lammps pip wheel is not importable (pip install -e '.[lammps]')")
    s = prepare_sample(150, dim=2, rng=3)
    write_lammps(s, tmp_path, strain=[0.0005, 0.0005], steps=50, dump_every=50)
    run_input(tmp_path)
    fr = read_lammps_dump(tmp_path / "atoms.dump", tmp_path / "bonds.dump")
    assert fr["x"].shape == (s.n, 2) and fr["box"].shape == (2,)
    np.testing.assert_allclose(fr["box"], s.box * (1 + 0.0005), rtol=1e-9)
    np.testing.assert_allclose(np.sort(fr["radius"]), np.sort(s.radius), atol=1e-5)


def test_bonds_beyond_the_type_limit_share_types_within_a_stated_error(monkeypatch, tmp_path):
    import dem.lammps as dl

    s = prepare_sample(300, dim=3, rng=4)
    write_lammps(s, tmp_path / "all", strain=[0.001] * 3, steps=10)
    exact = (tmp_path / "all" / "in.bpm").read_text()
    assert exact.count("bond_coeff") == len(s.bonds) and "grouped" not in exact  # every bond its own beam
    monkeypatch.setattr(dl, "MAX_BOND_TYPES", 100)
    write_lammps(s, tmp_path / "few", strain=[0.001] * 3, steps=10)
    script = (tmp_path / "few" / "in.bpm").read_text()
    k = script.count("bond_coeff")
    assert 1 < k <= 100
    note = next(ln for ln in script.splitlines() if "grouped" in ln)
    err = float(note.split("within ")[1].split(" %")[0]) / 100
    types = np.array([[float(v) for v in ln.split()[2:]] for ln in script.splitlines() if ln.startswith("bond_coeff")])
    btype = [int(ln.split()[1]) - 1 for ln in (tmp_path / "few" / "data.bpm").read_text().split("Bonds")[1]
             .split("Radius0")[0].strip().splitlines()]
    own = dl._coefficients(s, DEMConfig())
    kr = own["Kr"]
    assert np.max(np.abs(types[btype, 0] / kr - 1)) <= err * (1 + 1e-9) < 0.2
