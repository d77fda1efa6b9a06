"""The initial sample: random sequential deposition, Hertzian compaction, every contact glued.

After the paper's SI (DEM, computational model): N particles with diameters
uniform on [0.9, 1.1] are deposited at random, without overlap, in a periodic
square (2D) or cube (3D); the box is then contracted with frictionless Hertzian
contacts and strong drag until the particles have 4 (2D) or 6 (3D) contacts
on average; every contact is then glued with a stress-free bond (rest length
the current distance) and the velocities are set to zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from globalchart.errors import MosaicValueError

from ._vec import minimum_image, norm
from .contacts import ContactModel, contact_forces
from .integrate import kick, mass_inertia
from .neighbors import NeighborList

__all__ = ["Sample", "prepare_sample", "lattice_sample", "deposit", "check_run_particles", "MIN_PARTICLES"]

#: Initial packing fraction of the deposition (below the RSA jamming limits 0.547 / 0.38).
DEPOSIT_FRACTION = {2: 0.45, 3: 0.30}
#: Mean contacts per particle at which compaction stops (the SI's 4 in 2D, 6 in 3D).
TARGET_CONTACTS = {2: 4.0, 3: 6.0}
#: The fewest particles a run takes. Fewer pack, at the target contacts, into a periodic box narrower
#: than twice the interaction range (2 × (largest diameter + neighbour skin) ≈ 2.8 diameters), where
#: the minimum-image rule no longer finds every neighbour. Measured on 200 seeds (prepare_sample):
#: 2D 9 particles leave 6 boxes too narrow, 10 none; 3D 29 leave 2, 30 none.
MIN_PARTICLES = {2: 10, 3: 30}


def check_run_particles(n, dim: int, *, option: str = "") -> None:
    """Refuse a run of fewer than :data:`MIN_PARTICLES` particles, before anything is prepared.

    ``option`` names the setting to change in the message (a command's ``--particles``).

    >>> check_run_particles(3, 2, option="--particles")
    Traceback (most recent call last):
    ...
    globalchart.errors.MosaicValueError: a 2D run needs at least 10 particles; got 3 (fewer pack into a periodic box narrower than twice the interaction range, about 2.8 diameters); use --particles 10 or more
    """
    least = MIN_PARTICLES.get(dim, max(MIN_PARTICLES.values()))
    if n < least:
        raise MosaicValueError(f"a {dim}D run needs at least {least} particles; got {n} (fewer pack into a periodic "
                               f"box narrower than twice the interaction range, about 2.8 diameters); "
                               f"use {option + ' ' if option else ''}{least} or more")


@dataclass
class Sample:
    """A prepared sample: positions, radii, periodic box and the glued pairs.

    ``x`` is (N, d) in [0, box); ``bonds`` is (B, 2) with i < j.
    """

    x: np.ndarray
    radius: np.ndarray
    box: np.ndarray
    bonds: np.ndarray
    params: dict = field(default_factory=dict)

    @property
    def dim(self) -> int:
        return int(self.x.shape[1])

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    @property
    def contacts_per_particle(self) -> float:
        return 2.0 * len(self.bonds) / max(self.n, 1)

    def save(self, path) -> None:
        """Write the sample as ``.npz`` (atomically)."""
        from globalchart._io import atomic_path

        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, x=self.x, radius=self.radius, box=self.box, bonds=self.bonds)

    @classmethod
    def load(cls, path) -> "Sample":
        from globalchart.errors import MosaicInputError

        import zipfile
        from pathlib import Path

        if not Path(path).exists():        # is_zipfile would call it a damaged archive
            raise MosaicInputError(f"cannot read sample {path}: it does not exist; give a file saved with "
                                   "'mosaic dem --save-sample' (or Sample.save)")
        if Path(path).is_dir():
            raise MosaicInputError(f"cannot read sample {path}: it is a folder; give the .npz file saved with "
                                   "'mosaic dem --save-sample' (or Sample.save)")
        if not zipfile.is_zipfile(path):   # numpy would try it as a pickle and say so
            raise MosaicInputError(f"cannot read sample {path}: not a .npz archive (written by 'mosaic dem "
                                   "--save-sample' or Sample.save), or a truncated one")
        try:
            with np.load(path, allow_pickle=False) as z:
                x, radius, box, bonds = (np.asarray(z[k]) for k in ("x", "radius", "box", "bonds"))
        except KeyError as exc:
            raise MosaicInputError(f"cannot read sample {path}: it has no array {exc}") from None
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise MosaicInputError(f"cannot read sample {path}: {exc} (a truncated file?)") from None
        _check_sample_arrays(path, x, radius, box, bonds)
        return cls(x.astype(float), radius.astype(float), box.astype(float), bonds.astype(np.int64))


def _check_sample_arrays(path, x, radius, box, bonds) -> None:
    """One line naming what is wrong with a loaded sample's arrays (a file edited or from elsewhere)."""
    from globalchart.errors import MosaicInputError

    def bad(what):
        raise MosaicInputError(f"sample {path}: {what}")

    if x.ndim != 2 or x.shape[1] not in (2, 3) or x.shape[0] < 2:
        bad(f"'x' must be an (N, 2) or (N, 3) array of N ≥ 2 positions; got shape {x.shape}")
    n, dim = x.shape
    if radius.shape != (n,):
        bad(f"'radius' must hold one radius per particle ({n}); got shape {radius.shape}")
    if box.shape != (dim,):
        bad(f"'box' must hold {dim} side lengths; got shape {box.shape}")
    for name, a in (("x", x), ("radius", radius), ("box", box)):
        if not np.issubdtype(a.dtype, np.number) or not np.all(np.isfinite(a)):
            bad(f"'{name}' must hold finite numbers")
    if np.any(radius <= 0) or np.any(box <= 0):
        bad("radii and box lengths must be positive")
    if bonds.size and (bonds.ndim != 2 or bonds.shape[1] != 2 or not np.issubdtype(bonds.dtype, np.integer)):
        bad(f"'bonds' must be a (B, 2) integer array of particle pairs; got shape {bonds.shape}")
    if bonds.size and (bonds.min() < 0 or bonds.max() >= n or np.any(bonds[:, 0] == bonds[:, 1])):
        bad(f"'bonds' must pair two different particles of 0..{n - 1}")
    if bonds.size == 0:
        bad("no bonds: nothing is glued (save a prepared sample with --save-sample)")


def _check_n_dim(n, dim):
    if dim not in (2, 3):
        raise MosaicValueError(f"dim must be 2 or 3; got {dim}")
    if int(n) != n or n < 2:
        raise MosaicValueError(f"the sample needs at least 2 particles; got {n}")


def deposit(radius, box, rng, *, batch: int = 4096, max_rounds: int = 10000):
    """Random sequential deposition of non-overlapping particles in a periodic box.

    Candidates are drawn in batches; a candidate is kept when it overlaps none of
    the particles placed before it, nor an earlier candidate of its batch.
    """
    n, dim = radius.size, box.size
    x = np.empty((n, dim))
    placed = 0
    rmax = radius.max()
    for _ in range(max_rounds):
        if placed == n:
            return x
        k = min(batch, n - placed)
        cand = rng.random((k, dim)) * box
        rc = radius[placed:placed + k]
        ok = np.ones(k, bool)
        if placed:
            tree = cKDTree(x[:placed], boxsize=box)
            hits = tree.query_ball_point(cand, rc + rmax)
            for a, nb in enumerate(hits):  # short lists: per-candidate check of the few near ones
                if nb:
                    d = norm(minimum_image(x[nb] - cand[a], box))
                    ok[a] = np.all(d >= radius[nb] + rc[a])
        own = cKDTree(cand, boxsize=box).query_pairs(2 * rmax, output_type="ndarray")
        if len(own):
            d = norm(minimum_image(cand[own[:, 1]] - cand[own[:, 0]], box))
            clash = own[d < rc[own[:, 0]] + rc[own[:, 1]]]
            ok[clash.max(axis=1)] = False  # the later of two clashing candidates goes
        good = np.flatnonzero(ok)
        # keep order: the accepted candidates take the radii in sequence
        take = good.size
        x[placed:placed + take] = cand[good]
        radius[placed:placed + take] = rc[good]
        placed += take
    # the fraction is fixed below the jamming limit, but a small box can still jam: the seed decides
    raise MosaicValueError(f"random sequential deposition jammed before all {n} particles were placed (small "
                           "samples can); use another seed or more particles")


def prepare_sample(n: int, *, dim: int = 2, rng=None, contacts: float | None = None,
                   kn: float = 1.0e5, density: float = 1.0, progress=None) -> Sample:
    """Deposit ``n`` particles and compact them until ``contacts`` per particle, glued.

    Parameters
    ----------
    n : int
        Number of particles.
    dim : {2, 3}
    rng : int or numpy.random.Generator, optional
    contacts : float, optional
        Mean contacts per particle to reach (default 4 in 2D, 6 in 3D).
    kn : float
        Hertz stiffness used for the compaction.

    Examples
    --------
    >>> s = prepare_sample(60, dim=2, rng=1)
    >>> s.n, s.contacts_per_particle >= 4.0
    (60, True)
    """
    _check_n_dim(n, dim)
    gen = np.random.default_rng(rng)
    target = TARGET_CONTACTS[dim] if contacts is None else float(contacts)
    if n <= target:  # under the minimum image a particle touches at most the n - 1 others
        raise MosaicValueError(f"compaction to {target:g} contacts per particle needs more than {target:g} "
                               f"particles (a particle touches at most the N - 1 others); got {n}")
    radius = gen.uniform(0.45, 0.55, size=int(n))
    vol = np.sum(np.pi * radius**2) if dim == 2 else np.sum(4 / 3 * np.pi * radius**3)
    side = (vol / DEPOSIT_FRACTION[dim]) ** (1.0 / dim)
    box = np.full(dim, side)
    x = deposit(radius, box, gen)
    mass, inertia = mass_inertia(radius, dim, density)
    model = ContactModel(kn=kn, friction=0.0, damping=0.0)
    nl = NeighborList(2 * radius.max(), skin=0.3)
    v = np.zeros_like(x)
    w = np.zeros(n) if dim == 2 else np.zeros((n, 3))
    # Hertz stiffness at 1 % overlap sets the relaxation step and a near-critical drag.
    k_typ = 1.5 * kn * np.sqrt(0.25) * np.sqrt(0.01)
    dt = 0.1 * np.sqrt(mass.min() / k_typ)
    decay = np.exp(-2.0 * np.sqrt(k_typ * mass) * 0.5 * dt / mass)
    z, cycles = 0.0, 0
    while z < target:
        cycles += 1
        if cycles > 2000:
            raise MosaicValueError(f"compaction of {n} particles stopped at {z:.2f} contacts per particle, short "
                                   f"of {target:g}; use more particles or another seed")
        # big steps while the particles barely touch, small ones near the target
        shrink = 0.01 if z < 1.0 else (0.004 if z < 0.75 * target else 0.0015)
        x *= 1.0 - shrink
        box = box * (1.0 - shrink)
        v[:] = 0.0
        force = torque = None
        for _ in range(40 if z >= 1.0 else 10):
            pairs = nl.pairs(x, box)
            if force is not None:
                kick(v, w, force, torque, mass, inertia, 0.5 * dt, decay)
                x += v * dt
            force, torque, _, k = contact_forces(pairs, x, v, w, radius, box, model)
            kick(v, w, force, torque, mass, inertia, 0.5 * dt, decay)
        z = 2.0 * k / n
        if progress is not None:
            progress(z / target)
    x = np.mod(x, box)
    pairs = nl.pairs(x, box)
    d = norm(minimum_image(x[pairs[:, 1]] - x[pairs[:, 0]], box))
    glued = pairs[d < radius[pairs[:, 0]] + radius[pairs[:, 1]]]
    glued = np.sort(glued, axis=1)
    glued = glued[np.lexsort((glued[:, 1], glued[:, 0]))]
    params = {"n": int(n), "dim": dim, "contacts_target": target, "kn": kn,
              "contacts_per_particle": 2.0 * len(glued) / n, "compaction_cycles": cycles}
    return Sample(x, radius, box, glued, params)


def lattice_sample(kind: str, cells, *, spacing: float = 1.0) -> Sample:
    """A perfect lattice of equal particles touching their nearest neighbours, all glued.

    ``kind`` is ``"triangular"`` (2D, cells = (nx, ny), ny even) or ``"fcc"`` (3D, cells = (n, n, n)).
    Used by the tests: the effective elastic constants of a Bravais lattice follow
    from the bond model exactly (the deformation is affine).

    >>> s = lattice_sample("triangular", (4, 4))
    >>> s.n, s.contacts_per_particle
    (16, 6.0)
    """
    if kind == "triangular":
        nx, ny = cells
        if ny % 2:
            raise MosaicValueError("a periodic triangular lattice needs an even number of rows")
        a = spacing
        ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
        x = np.stack([(ix + 0.5 * (iy % 2)) * a, iy * a * np.sqrt(3) / 2], axis=-1).reshape(-1, 2)
        box = np.array([nx * a, ny * a * np.sqrt(3) / 2])
    elif kind == "fcc":
        n = cells[0]
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
        g = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 1, 3)
        c = spacing * np.sqrt(2.0)
        x = ((g + basis[None]) * c).reshape(-1, 3)
        box = np.full(3, n * c)
    else:
        raise MosaicValueError(f"lattice kind must be 'triangular' or 'fcc'; got {kind!r}")
    radius = np.full(len(x), spacing / 2)
    tree = cKDTree(np.mod(x, box), boxsize=box)
    pairs = tree.query_pairs(spacing * 1.001, output_type="ndarray")
    pairs = np.sort(pairs, axis=1)
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    return Sample(x, radius, box, pairs.astype(np.int64), {"lattice": kind, "cells": list(cells)})
