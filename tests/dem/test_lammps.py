"""LAMMPS interop: files written for the BPM package, a round trip through the pip wheel when present."""

import os

import numpy as np
import pytest

from dem.lammps import fragments_from_dump, load_lammps, read_lammps_dump, write_lammps
from dem.sample import lattice_sample, prepare_sample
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
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        L = lmp.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
        L.file("in.bpm")
        L.close()
    finally:
        os.chdir(cwd)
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


def test_a_2d_export_gives_lammps_the_models_discs_and_dashpots(tmp_path):
    # bpm/rotational takes its damping as a force per velocity (the fraction of critical was written
    # raw, 40 times too little), and LAMMPS gave 2D particles sphere masses (0.67 of the discs')
    lmp = load_lammps()
    if lmp is None:
        pytest.skip("the lammps pip wheel is not importable (pip install -e '.[lammps]')")
    from dem.simulation import DEMConfig

    s = prepare_sample(150, dim=2, rng=3)
    cfg = DEMConfig()
    write_lammps(s, tmp_path, config=cfg, strain=[0.0005, 0.0005], steps=50, dump_every=50)
    script = (tmp_path / "in.bpm").read_text()
    coeff = [float(t) for t in next(x for x in script.splitlines() if x.startswith("bond_coeff")).split()[2:]]
    r = np.asarray(s.radius)
    m = cfg.density * np.pi * r ** 2
    mi, mj = m[s.bonds[:, 0]], m[s.bonds[:, 1]]
    gamma = 2 * cfg.bond_damping * np.sqrt(coeff[0] * np.mean(mi * mj / (mi + mj)))
    assert coeff[8] == pytest.approx(gamma) and coeff[9] == pytest.approx(gamma)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        L = lmp.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
        L.file("in.bpm")
        mass = np.array(L.numpy.extract_atom("rmass")[: len(r)])
        rad = np.array(L.numpy.extract_atom("radius")[: len(r)])
        L.close()
    finally:
        os.chdir(cwd)
    np.testing.assert_allclose(mass, cfg.density * np.pi * rad ** 2, rtol=1e-9)
    # the dump of a 2D run reads back as 2D without being told (it used to come back (N, 3))
    fr = read_lammps_dump(tmp_path / "atoms.dump", tmp_path / "bonds.dump")
    assert fr["x"].shape == (len(r), 2) and fr["box"].shape == (2,)
    np.testing.assert_allclose(fr["box"], s.box * (1 + 0.0005), rtol=1e-9)
