"""The optimized force kernel (dem._fast) against the straightforward reference functions.

The reference is how the forces are defined: the beams and their dashpots by
dem.bonds.bond_forces, and every neighbour pair (glued ones from the overlap they
were glued at) by dem.contacts.contact_forces, summed. The kernel rearranges that
work; it must agree to rounding on a random bonded sample with turned frames,
random velocities and spins, some broken bonds, touching contacts and a strain rate.
"""

from functools import partial

import numpy as np
import pytest

from dem.bonds import bond_forces
from dem.contacts import contact_forces
from dem.sample import prepare_sample
from dem.simulation import DEMConfig, Simulation

Double = partial(DEMConfig, precision="double")  # the double path (test_mixed.py: mixed)


def _reference(sim):
    damp = (sim.v, sim.w, sim.radius, sim.mass, sim.config.bond_damping, sim.rate)
    fb, tb, vir_b, tres = bond_forces(sim.bonds, sim.x, sim.box, sim.n, damping=damp)
    pairs = sim._contact_candidates()
    fc, tc, vir_c, k = contact_forces(pairs, sim.x, sim.v, sim.w, sim.radius, sim.box, sim.contact,
                                      rate=sim.rate, overlap0=sim._overlap0)
    return fb + fc, tb + tc, vir_b + vir_c, tres, k


def _close(a, b, rel=1e-12):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(float(np.max(np.abs(b))), 1e-300)
    assert a.shape == b.shape
    assert np.max(np.abs(a - b)) <= rel * scale


@pytest.fixture(scope="module", params=[2, 3], ids=["2d", "3d"])
def prepared(request):
    dim = request.param
    return prepare_sample(150 if dim == 2 else 200, dim=dim, rng=11)


def _state(sample, rng):
    g = np.random.default_rng(rng)
    dim = sample.dim
    sim = Simulation(sample, Double(bond_damping=0.3, tresca=1e12), strain=[0.01, -0.004, 0.002][:dim],
                     steps=50)
    sim.t = 3 * sim.config.dt  # a nonzero strain rate history
    # turned frames (bending and twist), random velocities and spins, compressed contacts
    for _ in range(3):
        sim.bonds.rotate(g.normal(0, 20.0, sim.w.shape), 1e-3)
    sim.v[:] = g.normal(0, 0.3, sim.v.shape)
    sim.w[:] = g.normal(0, 0.5, sim.w.shape)
    sim.x[:] += g.normal(0, 0.01, sim.x.shape)
    return sim, g


def test_kernel_matches_reference_forces(prepared):
    sim, g = _state(prepared, 1)
    k = sim._kernel
    f, t, vir, tres, nc = k.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)
    rf, rt, rvir, rtres, rnc = _reference(sim)
    for a, b in ((f, rf), (t, rt), (vir, rvir), (tres, rtres)):
        _close(a, b)
    assert nc == rnc > 0
    # break a third of the bonds: their pairs become contacts from the overlap they were glued at
    k.break_bonds(g.random(sim.bonds.n_intact) < 0.33)
    sim.x[:] += g.normal(0, 0.01, sim.x.shape)
    f, t, vir, tres, nc = k.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)
    rf, rt, rvir, rtres, rnc = _reference(sim)
    for a, b in ((f, rf), (t, rt), (vir, rvir), (tres, rtres)):
        _close(a, b)
    assert nc == rnc > 0 and not sim.bonds.intact.all()


def test_kernel_rotation_matches_reference_frames(prepared):
    sim, g = _state(prepared, 2)
    b = sim.bonds
    names = ("ui", "uj") if b.dim == 2 else ("ui", "uj", "pi", "pj")
    before = {name: getattr(b, name).copy() for name in names}
    w = g.normal(0, 30.0, sim.w.shape)
    b.rotate(w, 1e-3)
    ref = {name: getattr(b, name).copy() for name in names}
    for name in names:
        setattr(b, name, np.asfortranarray(before[name]))
    sim._kernel.rotate(w, 1e-3)
    for name in names:
        _close(getattr(b, name), ref[name], 1e-14)


def test_kernel_run_follows_reference_run(prepared):
    """Twenty steps with the kernel and with the reference forces stay together to rounding (the
    stiff regularised friction amplifies rounding step by step, so a short run)."""
    runs = []
    for use_reference in (False, True):
        sim, _ = _state(prepared, 3)
        if use_reference:
            def forces(sim=sim):
                sim._kernel.flush()  # the step turns the frames lazily, for the kernel's pass
                f, t, sim._virial, tres, sim._n_contacts = _reference(sim)
                return f, t
            sim.forces = forces
        sim.run(20)
        runs.append((sim.x.copy(), sim.w.copy(), sim.stress()))
    for a, b in zip(*runs):
        _close(a, b, 1e-10)


def test_kernel_fallback_to_rounded_images(prepared):
    """Where the fixed image shifts could go stale (boxes barely larger than the interaction range)
    the kernel rounds the minimum image every step instead; that path gives the same forces."""
    sim, g = _state(prepared, 4)
    k = sim._kernel
    k.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)
    k._kb_exact = k._shift_p.exact = False
    k.break_bonds(g.random(sim.bonds.n_intact) < 0.2)  # broken pairs carry the flag into the contact list
    f, t, vir, tres, nc = k.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)
    assert not k._shift_p.exact
    rf, rt, rvir, rtres, rnc = _reference(sim)
    for a, b in ((f, rf), (t, rt), (vir, rvir), (tres, rtres)):
        _close(a, b)
    assert nc == rnc


def test_kernel_contact_prefix_after_moves(prepared):
    """Between rebuilds the kernel looks only at the pairs whose gap at the rebuild was below the
    neighbour list's drift bound; after moves that bring new pairs into contact (no rebuild) the
    forces still match the reference over every neighbour pair."""
    sim, g = _state(prepared, 5)
    k = sim._kernel
    k.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)
    builds = sim.neighbors.builds
    sim.x[:] += g.uniform(-0.04, 0.04, sim.x.shape)  # 2 × the largest move stays below the skin
    f, t, vir, tres, nc = k.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)
    assert sim.neighbors.builds == builds
    assert 0 < k._active_pairs() < k.p_i.size  # the prefix is a real subset
    rf, rt, rvir, rtres, rnc = _reference(sim)
    for a, b in ((f, rf), (t, rt), (vir, rvir), (tres, rtres)):
        _close(a, b)
    assert nc == rnc > 0


def test_kernel_in_many_slices_matches_reference(prepared):
    """Slices of 64 bonds (image shifts and a pending turn of the frames in each slice) give the
    reference forces, on the frames the pass turned."""
    sim, g = _state(prepared, 6)
    k = sim._kernel
    k.chunk = 64
    k.rotate(g.normal(0, 30.0, sim.w.shape), 1e-3, lazy=True)  # turned slice by slice inside compute
    f, t, vir, tres, nc = k.compute(sim.x, sim.v, sim.w, sim.box, sim.rate)
    assert len(k._kb_where) > 3 and sum(ix.size for per in k._kb_where for ix, _ in per) > 0
    rf, rt, rvir, rtres, rnc = _reference(sim)
    for a, b in ((f, rf), (t, rt), (vir, rvir), (tres, rtres)):
        _close(a, b)
    assert nc == rnc
