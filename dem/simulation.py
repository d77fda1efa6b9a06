"""One strain-controlled DEM run of a glued sample in a periodic, affinely deforming box.

The box lengths grow at constant rate, ``L_k(t) = L_k(0) (1 + ė_k t)``, with
principal strains ``e_k`` reached after ``steps`` time steps; positions are
remapped affinely every step and the drag η pulls every particle towards the
affine background velocity, which keeps the stress homogeneous (SI, DEM).
Broken bonds become Hertz–Coulomb contacts.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from globalchart.errors import MosaicValueError

from ._fast import PRECISIONS, ForceKernel
from ._vec import minimum_image, norm
from .bonds import BondModel, Bonds, bond_energy
from ._failure import make_rule
from .contacts import ContactModel, contact_energy
from ._localize import fragment_drag, soften
from .integrate import check_finite, kick, mass_inertia, stable_dt
from .neighbors import NeighborList
from .sample import MIN_PARTICLES, Sample

__all__ = ["DEMConfig", "Simulation", "DRAG_FRAMES", "PRECISIONS"]

#: What the drag pulls each particle's velocity towards (``DEMConfig.drag_frame``, ``--drag-frame``).
DRAG_FRAMES = ("affine", "fragment")


@dataclass(frozen=True)
class DEMConfig:
    """Every parameter of a run (after the SI: kn 1e5, ρ 1, μ 0.5, E 1e3 (its soft material), ν 0.3).

    The time step default is 1e-3, not the SI's 1e-4: with E = 1e3 the
    stability limit of the bonded network and its Hertz contacts (a Gershgorin bound
    over each particle's bonds) is ≈ 0.003 in 3D and 0.004 in 2D, so 1e-3 is still
    3–4 times below it and the runs cost 10 times less; pass ``dt=1e-4`` for the SI's value.

    The drag default is η = 30, not the SI's 1000: η·ė sets the fragment size
    (the drag towards the affine flow loads every fragment by a body force
    ∝ η ė ℓ), and at our rate (0.5 % over 8000 steps; the SI's is not given)
    η = 1000 grinds the sample to debris. ``compression_strength`` = 3.5: a
    shortened bond breaks only at 3.5 times the Tresca limit (glue, like rock,
    is stronger in compression); with the plain, sign-blind Tresca rule pure
    shear fails isotropically and gives the same Voronoi-like mosaic as
    tension. Both chosen by a scan (docs/dem.md, *The loading protocol*).

    ``tresca`` is the Tresca limit of the glue (largest shear stress it
    carries); ``compression_strength`` the factor on it for bonds shorter than
    their rest length; ``tresca_disorder`` w spreads it over the bonds, uniform
    on ``tresca·[1 − w, 1 + w]`` (drawn from the run's seed; 0: every bond the
    same); ``drag`` the viscous coefficient η of F = −η (v − v_affine);
    ``drag_speed`` v_c (default None: linear drag at every speed) saturates the
    drag: F = −η v up to the peculiar speed v_c, −η v_c v/|v| above it. Slow
    departures from the affine flow (a fragment's rigid motion, ∼ ė ℓ) stay
    damped as with the linear drag, while the fast recoil of the two flanks of a
    breaking bond (∼ the failure strain × the sound speed) is nearly free, so a
    crack can unload its surroundings (an option for 3D localization,
    bench/RESULTS.md ``dem3d_scan``);
    ``failure`` the bond's breaking rule, ``"tresca"`` (default) or ``"ratio"``
    (:mod:`dem._failure`): the sum max(σ_n, 0)/σ_t + τ_s/τ_c + σ_b/σ_b,c + τ_t/τ_c ≥ 1 of
    LAMMPS' bpm/rotational in stresses, the normal term in tension only, with the limits
    ``tensile_strength`` σ_t, ``shear_strength`` τ_c and ``bending_strength`` σ_b,c (used by
    ``"ratio"`` only; ``compression_strength`` is the Tresca rule's and unused there),
    ``compression_relief`` w ≥ 0 (ratio only) the weight of a squeezed bond's normal stress,
    which lowers the sum by w |σ_n|/σ_t (w = 1: bpm/rotational's signed normal term);
    ``glued_contact`` (default True) lets a glued pair touch while its bond holds (a Hertz contact
    in parallel with the glue, from the overlap it was glued at); False: it touches only once its
    bond has broken, as bonded pairs skip the pair style in LAMMPS' BPM, so the bond alone carries
    compression and its failure softens the material there;
    ``drag_frame`` what the drag pulls towards: ``"affine"`` (default) the affine flow, F = −η v
    (v peculiar); ``"fragment"`` the mass-weighted mean velocity of the particle's fragment (its
    component of intact bonds, found again every ``dem._localize.FRAGMENT_EVERY`` steps while bonds break),
    F = −η (v − v̄_fragment): a fragment's internal motion is damped as before, while its motion as a
    whole is free, so blocks may slide past each other (one piece: the same as ``"affine"`` up to the
    sample's mean velocity, which stays 0);
    ``softening`` s ≥ 0 (default 0: brittle) makes a bond soften before it breaks: with κ the largest
    ratio of its failure stress (as if undamaged, i.e. its deformation) to its limit so far, its
    stiffness (beam forces, moments and dashpot; not the glued pair's contact) is scaled by
    1 − D = (1 + s − κ) / (s κ) for 1 ≤ κ ≤ 1 + s, so the stress it carries falls linearly from the
    limit at κ = 1 to 0 at κ = 1 + s, where it breaks (the damage acts from the next step on);
    ``bond_damping`` the fraction of critical damping of each bond's dashpot
    (0 for energy-conserving runs); ``record_every`` the spacing of the history in steps;
    ``precision`` the arithmetic of the 3D bond pass, ``"mixed"`` (default; :mod:`dem._mixed`:
    float32 per bond on the float64 state, with the stretch, the glued contacts' overlaps and the
    bonds near their limit in float64, ≈ 1.4× faster; every physics check holds, forces agree with
    double to ≈ 1e-6 relative) or ``"double"`` (float64 throughout, the reference functions' to
    rounding); 2D runs in double either way.
    """

    young: float = 1.0e3
    poisson: float = 0.3
    tresca: float = 1.5
    tresca_disorder: float = 0.0
    compression_strength: float = 3.5
    failure: str = "tresca"
    tensile_strength: float = 3.0
    shear_strength: float = 6.0
    bending_strength: float = 6.0
    compression_relief: float = 0.0
    glued_contact: bool = True
    radius_ratio: float = 1.0
    kn: float = 1.0e5
    friction: float = 0.5
    contact_damping: float = 1.0e3
    bond_damping: float = 0.1
    density: float = 1.0
    dt: float = 1.0e-3
    drag: float = 30.0
    drag_speed: float | None = None
    drag_frame: str = "affine"
    softening: float = 0.0
    skin: float = 0.3
    record_every: int = 100
    precision: str = "mixed"

    def __post_init__(self):
        if not (np.isfinite(self.bond_damping) and self.bond_damping >= 0):
            raise MosaicValueError(f"bond_damping must be a non-negative number; got {self.bond_damping}")
        if not (np.isfinite(self.compression_strength) and self.compression_strength >= 1):
            raise MosaicValueError(f"compression_strength must be a number >= 1; got {self.compression_strength}")
        if not (np.isfinite(self.tresca_disorder) and 0 <= self.tresca_disorder < 1):
            raise MosaicValueError(f"tresca_disorder must lie in [0, 1); got {self.tresca_disorder}")
        for name in ("density", "dt", "skin"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise MosaicValueError(f"{name} must be a positive number; got {value}")
        if not (np.isfinite(self.drag) and self.drag >= 0):
            raise MosaicValueError(f"drag must be a non-negative number; got {self.drag}")
        if self.drag_speed is not None and not (np.isfinite(self.drag_speed) and self.drag_speed > 0):
            raise MosaicValueError(f"drag_speed must be a positive number (or None); got {self.drag_speed}")
        if self.drag_frame not in DRAG_FRAMES:
            raise MosaicValueError(f"drag_frame must be one of {', '.join(DRAG_FRAMES)}; got {self.drag_frame!r}")
        if not (np.isfinite(self.softening) and self.softening >= 0):
            raise MosaicValueError(f"softening must be a non-negative number; got {self.softening}")
        if self.precision not in PRECISIONS:
            raise MosaicValueError(f"precision must be one of {', '.join(PRECISIONS)}; got {self.precision!r}")
        if int(self.record_every) != self.record_every or self.record_every < 1:
            raise MosaicValueError(f"record_every must be a positive integer; got {self.record_every}")
        self.bond_model()
        self.contact_model()
        make_rule(self)

    def bond_model(self) -> BondModel:
        return BondModel(young=self.young, poisson=self.poisson, tresca=self.tresca,
                         radius_ratio=self.radius_ratio)

    def contact_model(self) -> ContactModel:
        return ContactModel(kn=self.kn, friction=self.friction, damping=self.contact_damping)

    def to_dict(self) -> dict:
        return asdict(self)


def check_strain(strain, dim: int) -> np.ndarray:
    """Principal strains as a (dim,) array; strains at or below −1 would invert the box."""
    e = np.asarray(strain, dtype=float).ravel()
    if e.size != dim:
        raise MosaicValueError(f"--strain needs {dim} principal strains for a {dim}D run; got {e.size}")
    if not np.all(np.isfinite(e)):
        raise MosaicValueError(f"strains must be finite; got {e.tolist()}")
    if np.any(e <= -1.0):
        raise MosaicValueError(f"a strain of {e.min():g} would invert the box; strains must be above -1")
    return e


@dataclass
class History:
    """Recorded every ``record_every`` steps: time, applied strain, stress, broken fraction, contacts."""

    t: list = field(default_factory=list)
    strain: list = field(default_factory=list)
    stress: list = field(default_factory=list)
    broken: list = field(default_factory=list)
    contacts: list = field(default_factory=list)
    kinetic: list = field(default_factory=list)

    def as_arrays(self) -> dict:
        return {k: np.asarray(v) for k, v in asdict(self).items()}


class Simulation:
    """The state of one run: particles, bonds, box, clock, history.

    Parameters
    ----------
    sample : Sample
    config : DEMConfig
    strain : (d,) array_like
        Principal (engineering) strains reached after ``steps`` steps.
    steps : int
        Steps over which ``strain`` is applied at constant rate (sets the rate).
    rng : int or numpy.random.Generator, optional
        Seed of the bonds' Tresca limits when ``config.tresca_disorder`` > 0.

    Examples
    --------
    >>> from dem.sample import lattice_sample
    >>> sim = Simulation(lattice_sample("triangular", (6, 6)), DEMConfig(), strain=[0.001, 0.001], steps=200)
    >>> sim.run(200)
    >>> bool(sim.stress()[0, 0] > 0), sim.broken_fraction
    (True, 0.0)
    """

    def __init__(self, sample: Sample, config: DEMConfig | None = None, *, strain=None, steps: int = 10000,
                 rng=None):
        self.config = config = config or DEMConfig()
        self.sample = sample
        self.dim = dim = sample.dim
        if sample.n < 1:
            raise MosaicValueError("the sample has no particles")
        self.n = sample.n
        self.radius = np.asarray(sample.radius, float)
        self.mass, self.inertia = mass_inertia(self.radius, dim, config.density)
        # (N, d) state in Fortran order: its transposes are the (d, N) rows the force kernel runs on
        self.x = np.asfortranarray(np.array(sample.x, dtype=float))
        self.v = np.zeros_like(self.x)
        self.w = np.zeros(self.n) if dim == 2 else np.zeros((self.n, 3), order="F")
        self.box0 = np.array(sample.box, dtype=float)
        self.box = self.box0.copy()
        self.bonds = Bonds(sample.bonds[:, 0], sample.bonds[:, 1], self.x, self.radius, self.box,
                           config.bond_model())
        # per-bond Tresca limits (original numbering; ``bonds.id`` maps the intact ones to it)
        w = config.tresca_disorder
        u = np.random.default_rng(rng).random(self.bonds.n_bonds) if w > 0 else np.full(self.bonds.n_bonds, 0.5)
        self.tresca_limit = config.tresca * (1.0 + w * (2.0 * u - 1.0))
        self.contact = config.contact_model()
        self.dt_limit = stable_dt(self.bonds, self.mass, self.inertia, self._contact_stiffness(config))
        if not config.dt < self.dt_limit:
            bonds_only = stable_dt(self.bonds, self.mass, self.inertia)
            stiff = (f"the glued pairs' contacts (kn {self.contact.kn:g})" if bonds_only > 1.5 * self.dt_limit
                     else f"the bonds (young {config.young:g})")
            raise MosaicValueError(f"dt = {config.dt:g} is above the stability limit {self.dt_limit:.3g} of "
                                   f"the bonded network, set by {stiff}; use dt well below it (the defaults "
                                   f"run 3-4 times below: e.g. {self.dt_limit / 4:.2g}) or softer ones")
        self.strain_target = check_strain(np.zeros(dim) if strain is None else strain, dim)
        if int(steps) != steps or steps < 1:
            raise MosaicValueError(f"steps must be a positive integer; got {steps}")
        self.erate = self.strain_target / (int(steps) * config.dt)  # engineering rate
        self.cutoff = 2.0 * self.radius.max()
        self._check_box_fits()
        self.neighbors = NeighborList(self.cutoff, skin=config.skin)
        self._pair_key = None
        self._contact_pairs = np.zeros((0, 2), np.int64)
        self._overlap0 = np.zeros(0)
        self.step_count = 0
        self.t = 0.0
        self.history = History()
        self.decay = np.exp(-config.drag * 0.5 * config.dt / self.mass) if config.drag > 0 else None
        self.drag_cap = (config.drag * config.drag_speed * 0.5 * config.dt / self.mass
                         if config.drag > 0 and config.drag_speed is not None else None)
        self.break_time = np.full(self.bonds.n_bonds, np.nan)
        self.kappa = np.zeros(self.bonds.n_bonds)  # softening: the largest stress / limit so far (original ids)
        self._frag = None  # drag_frame "fragment": (labels, masses of the fragments, intact bonds, step)
        self._force = None
        b = self.bonds
        bi, bj = np.minimum(b.all_i, b.all_j), np.maximum(b.all_i, b.all_j)
        keys = bi * self.n + bj
        order = np.argsort(keys)
        self._glued_keys = keys[order]
        self._glued_overlap = np.maximum(self.radius[bi] + self.radius[bj] - b.all_L0, 0.0)[order]
        self._kernel = ForceKernel(self.bonds, self.radius, self.mass, self.contact, config.bond_damping,
                                   self.neighbors, self._glued_keys, self._glued_overlap,
                                   precision=config.precision)
        self._kernel.failure = make_rule(config)
        if config.softening > 0:
            self._kernel.c["soft"] = np.ones(self.bonds.n_intact)
        if not config.glued_contact:  # the glued pairs' contacts start when their bonds break
            c = self._kernel.c
            c["rs0_pair"], c["rs0"] = c["rs0"], np.full_like(c["rs0"], -np.inf)

    def _check_box_fits(self) -> None:
        """Refuse a sample whose box is already narrower than twice the interaction range.

        Said here, before any step: the check in :meth:`step` would otherwise blame the strain of a
        run in tension for what is a sample of too few particles.
        """
        need = 2.0 * (self.cutoff + self.config.skin)
        if np.any(self.box0 < need):
            raise MosaicValueError(
                f"the sample's box ({self.box0.min():.2f} across) is narrower than twice the interaction range "
                f"({need:.2f}): {self.n} particles are too few for a periodic {self.dim}D run; use a sample of at "
                f"least {MIN_PARTICLES[self.dim]} particles")

    def _contact_stiffness(self, config):
        """Normal stiffness dF/dδ = 1.5 kn √R* √δ of each glued pair's Hertz contact, for the step check.

        At the overlap it was glued at, or, if larger, at the overlap where the contact carries the
        force that breaks a squeezed bond (up to 5 % of the pair's size, past what a Hertz contact
        stands for): samples glued at zero overlap (lattices) still get a stiffness, growing as kn^(2/3).
        """
        b = self.bonds
        ri, rj = self.radius[b.i], self.radius[b.j]
        rstar = ri * rj / (ri + rj)
        d0 = np.maximum(ri + rj - b.L0, 0.0)
        force = 2.0 * config.compression_strength * config.tresca * b.area
        scale = self.contact.kn * np.sqrt(rstar)
        with np.errstate(over="ignore", invalid="ignore"):
            d_ref = np.minimum((force / scale) ** (2.0 / 3.0), 0.05 * (ri + rj))
            return 1.5 * scale * np.sqrt(np.maximum(d0, d_ref))

    # -- geometry --------------------------------------------------------
    @property
    def strain(self) -> np.ndarray:
        """Applied engineering strain of the box now."""
        return self.box / self.box0 - 1.0

    @property
    def rate(self) -> np.ndarray:
        """True strain rate of the box now (ė / (1 + e))."""
        return self.erate / (1.0 + self.erate * self.t)

    @property
    def volume(self) -> float:
        return float(np.prod(self.box))

    @property
    def broken_fraction(self) -> float:
        return float(1.0 - self.bonds.intact.mean()) if self.bonds.n_bonds else 0.0

    def _contact_candidates(self) -> np.ndarray:
        """Every neighbour pair is a potential Hertz contact; a glued pair (bonded now or once)
        touches from the overlap it was glued at, so the sample starts stress-free, and in
        compression the contact carries load in parallel with the glue (a glued contact is a
        contact plus a cylinder of glue)."""
        builds = self.neighbors.builds
        pairs = self.neighbors.pairs(self.x, self.box)
        if self.neighbors.builds != builds or self._pair_key is None:
            self._contact_pairs = pairs
            self._overlap0 = np.zeros(len(pairs))
            if self._glued_keys.size and len(pairs):
                keys = pairs[:, 0] * self.n + pairs[:, 1]
                pos = np.minimum(np.searchsorted(self._glued_keys, keys), self._glued_keys.size - 1)
                hit = self._glued_keys[pos] == keys
                self._overlap0[hit] = self._glued_overlap[pos[hit]]
            self._pair_key = builds
        return self._contact_pairs

    # -- forces ----------------------------------------------------------
    def forces(self):
        """Forces and torques now (bonds, their dashpots, contacts: dem._fast); breaks the overstressed bonds."""
        f, tq, self._virial, tres, self._n_contacts = self._kernel.compute(self.x, self.v, self.w, self.box,
                                                                           self.rate)
        limit = self.tresca_limit[self.bonds.id]
        breaking = self._kernel.refine(tres, limit) > limit  # mixed: near-limit bonds again in float64
        if self.config.failure == "tresca" and self.config.compression_strength != 1.0 and np.any(breaking):
            # only candidates can break; a shortened one holds up to compression_strength × its limit
            b = self.bonds
            k = np.flatnonzero(breaking)
            short = norm(minimum_image(self.x[b.j[k]] - self.x[b.i[k]], self.box)) < b.L0[k]
            k = k[short]
            breaking[k] = tres[k] > self.config.compression_strength * self.tresca_limit[b.id[k]]
        if self.config.softening > 0 and np.any(breaking):
            breaking = soften(self, tres, breaking)
        if np.any(breaking):
            ids = self._kernel.break_bonds(breaking)
            self.break_time[ids] = self.t
        return f, tq

    def stress(self) -> np.ndarray:
        """Virial stress tensor (tension positive) of the last force evaluation."""
        if self._force is None:
            self._force = self.forces()
        return self._virial / self.volume

    def energy(self) -> dict:
        """Kinetic (translational, rotational), bond and contact energy (peculiar velocities)."""
        kt = 0.5 * float(np.sum(self.mass[:, None] * self.v**2))
        w2 = self.w**2 if self.w.ndim == 1 else np.sum(self.w**2, axis=1)
        kr = 0.5 * float(np.sum(self.inertia * w2))
        pairs, ov0 = self._contact_candidates(), self._overlap0
        if not self.config.glued_contact and len(pairs):  # bonded pairs do not touch
            b = self.bonds
            bonded = np.sort(np.minimum(b.i, b.j) * self.n + np.maximum(b.i, b.j))
            free = ~np.isin(pairs[:, 0] * self.n + pairs[:, 1], bonded)
            pairs, ov0 = pairs[free], ov0[free]
        ec = contact_energy(pairs, self.x, self.radius, self.box, self.contact, overlap0=ov0)
        return {"kinetic": kt, "rotational": kr, "bond": bond_energy(self.bonds, self.x, self.box),
                "contact": ec}

    # -- time stepping ---------------------------------------------------
    def step(self) -> None:
        dt = self.config.dt
        if self._force is None:
            self._force = self.forces()
        f, tq = self._force
        affine = self.config.drag_frame == "affine"
        kick(self.v, self.w, f, tq, self.mass, self.inertia, 0.5 * dt, *((self.decay, self.drag_cap) if affine
                                                                          else (None, None)))
        if not affine and self.decay is not None:
            fragment_drag(self)
        self.x += self.v * dt
        self._kernel.rotate(self.w, dt, lazy=True)  # applied in forces() below, slice by slice
        self.t += dt
        new_box = self.box0 * (1.0 + self.erate * self.t)
        if np.any(new_box < 2.0 * (self.cutoff + self.config.skin)):
            # the box fitted at the start (_check_box_fits): only a compressive strain shrinks it
            raise MosaicValueError(f"the compressive strain has shrunk the box to {new_box.min():.3f} across, below "
                                   f"twice the interaction range ({2.0 * (self.cutoff + self.config.skin):.3f}); "
                                   "use smaller compressive strains or more particles")
        self.x *= new_box / self.box
        self.box = new_box
        self._force = f, tq = self.forces()
        kick(self.v, self.w, f, tq, self.mass, self.inertia, 0.5 * dt, *((self.decay, self.drag_cap) if affine
                                                                          else (None, None)))
        if not affine and self.decay is not None:
            fragment_drag(self)
        self.step_count += 1
        if self.step_count % 64 == 0:
            check_finite(self.v, dt, self.radius.min())

    def record(self) -> None:
        h = self.history
        h.t.append(self.t)
        h.strain.append(self.strain.copy())
        h.stress.append(self.stress().copy())
        h.broken.append(self.broken_fraction)
        h.contacts.append(self._n_contacts)
        h.kinetic.append(0.5 * float(np.sum(self.mass[:, None] * self.v**2)))

    def run(self, steps: int, *, callback=None) -> None:
        """Advance ``steps`` steps, recording every ``record_every``; ``callback(k)`` after each chunk."""
        every = self.config.record_every
        if self.step_count == 0 and not self.history.t:
            self.record()
        for k in range(int(steps)):
            self.step()
            if self.step_count % every == 0:
                self.record()
                if callback is not None:
                    callback(every)
        check_finite(self.v, self.config.dt, self.radius.min())

    def wrapped_positions(self) -> np.ndarray:
        return np.mod(self.x, self.box)
