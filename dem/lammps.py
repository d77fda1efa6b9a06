"""LAMMPS interop for runs that outgrow one machine: BPM data + input out, dumps back in.

:func:`write_lammps` writes a prepared :class:`~dem.sample.Sample` as a LAMMPS
data file (``atom_style bpm/sphere``, every glued pair a bond) and an input
script for the BPM package: ``bond_style bpm/rotational``, ``fix
nve/bpm/sphere``, ``fix deform`` at the same constant engineering strain rates
(``remap x``), ``fix viscous`` (the drag η), granular Hertz contacts with
Coulomb friction between unbonded particles, and dumps of the atoms and the
surviving bonds. :func:`read_lammps_dump` reads those dumps back, and
:func:`fragments_from_dump` hands them to the same fragment / section analysis
as a native run.

The BPM model is equivalent, not identical, to :mod:`dem.bonds`. Each bond gets its own
beam's coefficients (a bond type per distinct set): Kr = E A / L0, Ks = 12 E I / L0³,
Kb = E I / L0, Kt = G J / L0, which give one bond's forces and torques as the clamped
beam's to O(deformation) (tests/dem/test_lammps.py), and the dashpots γ = 2 ζ √(kN m*).
Bonds break sharply (``smooth no``) when Fr/Fcr + Fs/Fcs + Tb/Tcb + Tt/Tct ≥ 1, the limits
those at which a beam alone in pure tension, shear, bending or twist reaches the Tresca limit
(``failure="ratio"``: the ratio rule's limits as forces and moments). Unlike the ratio rule,
bpm/rotational's Tb is the moment of the ends' relative rotation only: the end moments a
sideways displacement causes (F_s L0 / 2) do not count against Tcb. Broken and new contacts use
``pair granular`` (hertz, and the model's friction: linear_nohistory with the tangential
damping γ_t); bonded pairs do not touch (``special_bonds lj 0 1 1``). So that a breaking bond's
pair starts at rest, as here (a glued pair's contact starts from the overlap it was glued at),
LAMMPS gets contact radii with no glued pair overlapping (:func:`_contact_radii`) and
densities that keep the model's masses; the model's radii travel along (``d_radius0``) for
the dumps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from globalchart.errors import MosaicInputError, MosaicValueError

from .sample import Sample

__all__ = ["write_lammps", "run_input", "read_lammps_dump", "fragments_from_dump", "load_lammps", "DATA_NAME",
           "INPUT_NAME"]

DATA_NAME = "data.bpm"
INPUT_NAME = "in.bpm"
ATOM_DUMP = "atoms.dump"
BOND_DUMP = "bonds.dump"


def _coefficients(sample: Sample, config):
    """bpm/rotational's coefficients of every bond, (B,) arrays (the beams of :class:`dem.bonds.Bonds`).

    bpm/rotational (Wang 2009) takes Kr as force per stretch, Ks as force per sideways displacement
    (Fs = Ks r γ, γ the bond's angle in particle 2's frame; a rotation of one end adds ½ Ks r θ, its
    torques ¼ Ks r² θ), Kb and Kt as moment per relative rotation: with Ks = 12 E I / L0³ and
    Kb = E I / L0 a clamped beam's shear force and end moments come out exactly (6 E I / L0² θ,
    4 and 2 E I / L0 θ for one end turned by θ; tests/dem/test_lammps.py).
    """
    from .bonds import Bonds

    b = Bonds(sample.bonds[:, 0], sample.bonds[:, 1], sample.x, sample.radius, sample.box, config.bond_model())
    tc = config.tresca
    L = b.L0
    E, G = config.young, config.bond_model().shear_modulus
    A, I, J, rb = b.area, b.inertia, b.polar, b.rb
    if sample.dim == 2:  # no twist in 2D; a finite Kt, Tct keeps LAMMPS' arithmetic finite
        J = 2 * I
    out = {"Kr": E * A / L, "Ks": 12 * E * I / L**3, "Kt": G * J / L, "Kb": E * I / L,
           "Fcr": 2 * tc * A, "Fcs": tc * A, "Tct": tc * J / rb, "Tcb": 2 * tc * I / rb}
    # the dashpot as bpm/rotational takes it, a force per velocity: γ = 2 ζ √(kN m*), ζ the fraction of
    # critical damping here (dem.bonds.bond_damping), m* the pair's reduced mass (discs in 2D)
    m = _masses(sample, config)
    mi, mj = m[sample.bonds[:, 0]], m[sample.bonds[:, 1]]
    out["gamma"] = 2 * config.bond_damping * np.sqrt(E * A / L * (mi * mj / (mi + mj)))
    if getattr(config, "failure", "tresca") == "ratio":  # the same sum of ratios, its limits as forces/moments
        out.update(Fcr=config.tensile_strength * A, Fcs=config.shear_strength * A,
                   Tct=config.shear_strength * J / rb, Tcb=config.bending_strength * I / rb)
    return out


#: Bond types written at most (an input of about 10 MB): beyond it bonds of nearly equal coefficients
#: share a type (a random sample's every bond differs; a 20,000-particle sample has 60,000 bonds, each its
#: own type; the millions of bonds of a run that outgrows one machine would swamp the input).
MAX_BOND_TYPES = 65536


def _bond_types(table: np.ndarray):
    """Distinct coefficient rows and each bond's row; beyond :data:`MAX_BOND_TYPES`, rows grouped.

    Grouping rounds each coefficient's logarithm on a grid, coarser until the types fit, and gives
    each type its bonds' geometric mean. Returns (types, type of each bond, largest relative error).

    >>> t = np.exp(np.linspace(0, 0.1, 10000))[:, None] * np.ones((1, 3))
    >>> kinds, k, err = _bond_types(t)
    >>> len(kinds) <= MAX_BOND_TYPES, err < 1e-4
    (True, True)
    """
    kinds, btype = np.unique(table, axis=0, return_inverse=True)
    btype = np.asarray(btype).ravel()
    if len(kinds) <= MAX_BOND_TYPES:
        return kinds, btype, 0.0
    with np.errstate(divide="ignore"):
        logs = np.where(table > 0, np.log(np.where(table > 0, table, 1.0)), -np.inf)
    step = 1e-5
    while True:
        key = np.where(np.isfinite(logs), np.round(logs / step), -1)
        _, btype = np.unique(key, axis=0, return_inverse=True)
        btype = np.asarray(btype).ravel()
        if btype.max() + 1 <= MAX_BOND_TYPES:
            break
        step *= 2
    k = int(btype.max()) + 1
    count = np.bincount(btype, minlength=k)[:, None]
    mean_log = np.zeros((k, table.shape[1]))
    np.add.at(mean_log, btype, np.where(np.isfinite(logs), logs, 0.0))
    kinds = np.where(np.isfinite(logs[np.unique(btype, return_index=True)[1]]), np.exp(mean_log / count), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(table > 0, np.abs(kinds[btype] / table - 1.0), 0.0)
    return kinds, btype, float(rel.max())


def _masses(sample: Sample, config) -> np.ndarray:
    r = np.asarray(sample.radius, float)
    return config.density * (np.pi * r**2 if sample.dim == 2 else 4 / 3 * np.pi * r**3)


def _contact_radii(sample: Sample) -> np.ndarray:
    """Radii for LAMMPS' contacts such that no glued pair overlaps: r − ½ max(glued overlaps of the particle).

    Here a broken bond's contact starts at rest from the overlap the pair was glued at; LAMMPS' pair
    granular has no such offset, so with the model's radii a breaking bond would at once push its pair
    apart with the full Hertz force of that overlap (≈ 50× a bond's strength, an avalanche). With these
    radii it starts at rest or a little short of touching.
    """
    from ._vec import minimum_image, norm

    r = np.asarray(sample.radius, float)
    i, j = sample.bonds[:, 0], sample.bonds[:, 1]
    ov = np.maximum(r[i] + r[j] - norm(minimum_image(sample.x[j] - sample.x[i], sample.box)), 0.0)
    shrink = np.zeros(sample.n)
    np.maximum.at(shrink, i, 0.5 * ov)
    np.maximum.at(shrink, j, 0.5 * ov)
    return r - shrink


def check_lammps_config(config) -> list[str]:
    """Refuse what bpm/rotational cannot represent; return notes on what it represents only roughly.

    Called before any work (a sample preparation can be long).
    """
    if config.softening > 0 or config.drag_frame != "affine":
        raise MosaicValueError("LAMMPS' bpm/rotational has no softening bonds and fix viscous drags towards the "
                               "affine flow only; write the LAMMPS files without --softening / --drag-frame")
    notes = []
    if config.compression_strength != 1 and getattr(config, "failure", "tresca") == "tresca":
        notes.append(f"squeezed bonds hold to compression_strength {config.compression_strength:g} times the limit "
                     "here; bpm/rotational's breaking rule has no such factor (a squeezed bond's normal force "
                     "counts against its limit as in the ratio rule with compression relief 1)")
    if getattr(config, "failure", "tresca") == "ratio" and config.compression_relief != 1:
        notes.append(f"compression_relief {config.compression_relief:g} here; bpm/rotational's signed normal term "
                     "is compression relief 1 (a squeezed bond's normal force counts against its other terms)")
    if getattr(config, "failure", "tresca") == "ratio":
        notes.append("the ratio rule's bending term counts the beam's end moments here; bpm/rotational's counts "
                     "only the ends' relative rotation, so a bond sheared sideways breaks later in LAMMPS")
    if config.tresca_disorder > 0:
        notes.append(f"bond limits spread by tresca_disorder {config.tresca_disorder:g} here; each bond is "
                     "written with its limits without the run's drawn factor")
    if config.drag_speed is not None:
        notes.append(f"drag saturating above drag_speed {config.drag_speed:g} here; LAMMPS' fix viscous is "
                     "linear (η is written)")
    return notes


def write_lammps(sample: Sample, folder, *, config=None, strain=None, steps: int = 8000,
                 dump_every: int | None = None, run_steps: int | None = None) -> list[Path]:
    """Write ``data.bpm`` and ``in.bpm`` for LAMMPS' BPM package into ``folder``.

    ``strain`` is reached at the end of ``steps`` (the rate); ``run_steps`` (default ``steps``) is how
    long LAMMPS runs at that rate, as ``run_dem(until_strain=...)`` goes on past the strain.

    Run with ``lmp -in in.bpm`` (or ``mpirun -np 64 lmp -in in.bpm``) inside
    that folder; read the result back with :func:`fragments_from_dump`.

    Examples
    --------
    >>> import tempfile
    >>> from dem.sample import lattice_sample
    >>> d = tempfile.mkdtemp()
    >>> [p.name for p in write_lammps(lattice_sample("fcc", (2, 2, 2)), d, strain=[0.01] * 3, steps=100)]
    ['data.bpm', 'in.bpm']
    """
    from globalchart._io import atomic_write_text, check_folder

    from .simulation import DEMConfig, check_strain

    config = config or DEMConfig()
    notes = check_lammps_config(config)
    dim = sample.dim
    e = check_strain(np.zeros(dim) if strain is None else strain, dim)
    if int(steps) != steps or steps < 1:
        raise MosaicValueError(f"steps must be a positive integer; got {steps}")
    run_steps = int(steps) if run_steps is None else int(run_steps)
    if run_steps < 1:
        raise MosaicValueError(f"run_steps must be a positive integer; got {run_steps}")
    # a file where the folder should be, before the data are built (the files make the folder, mkdir -p)
    folder = check_folder(folder, "LAMMPS folder")
    x = np.mod(sample.x, sample.box)
    n, nb = sample.n, len(sample.bonds)
    box = np.append(sample.box, 1.0) if dim == 2 else sample.box
    z = np.zeros(n) if dim == 2 else x[:, 2]
    # one bond type per distinct coefficient set: every bond gets its own beam's stiffnesses, limits
    # and dashpot (a lattice has one type)
    c = _coefficients(sample, config)
    gam = c["gamma"]
    zero = np.zeros(nb)
    table = np.column_stack([c[k] for k in ("Kr", "Ks", "Kt", "Kb", "Fcr", "Fcs", "Tct", "Tcb")]
                            + [gam, gam, zero, zero])
    kinds, btype, err = _bond_types(table)
    if err > 0:
        notes.append(f"the {nb} bonds' coefficients are grouped into {len(kinds)} bond types (at most "
                     f"{MAX_BOND_TYPES}), each within {100 * err:.2g} % of its bond's own")
    # contact radii that leave no glued pair overlapping, the model's masses (read_data weighs every
    # particle as a sphere of its diameter and density, in 2D too)
    rc = _contact_radii(sample)
    dens = _masses(sample, config) / (4 / 3 * np.pi * rc**3)
    lines = ["LAMMPS data file: bonded-particle sample from dem.sample (convex-mosaics)", "",
             f"{n} atoms", f"{nb} bonds", "1 atom types", f"{len(kinds)} bond types", "",
             f"0.0 {float(box[0])!r} xlo xhi", f"0.0 {float(box[1])!r} ylo yhi",
             (f"-0.5 0.5 zlo zhi" if dim == 2 else f"0.0 {float(box[2])!r} zlo zhi"), "",
             "Atoms # bpm/sphere", ""]
    lines += [f"{k + 1} 1 1 {float(2 * rc[k])!r} {float(dens[k])!r} {float(x[k, 0])!r} {float(x[k, 1])!r} "
              f"{float(z[k])!r}" for k in range(n)]
    lines += ["", "Bonds", ""]
    lines += [f"{k + 1} {t + 1} {a + 1} {b + 1}" for k, (t, (a, b)) in enumerate(zip(btype, sample.bonds))]
    lines += ["", "Radius0", ""]  # the model's radii, for the dumps (fix property/atom d_radius0)
    lines += [f"{k + 1} {float(sample.radius[k])!r}" for k in range(n)]
    data = "\n".join(lines) + "\n"
    coeffs = "".join(f"bond_coeff      {t + 1} " + " ".join(repr(float(v)) for v in row) + "\n"
                     for t, row in enumerate(kinds))
    rate = e / (int(steps) * config.dt)
    every = int(dump_every or run_steps)
    axes = "xyz"[:dim]
    deform = " ".join(f"{a} erate {float(r)!r}" for a, r in zip(axes, rate))
    # friction as here: |F_t| = min(γ_t |v_t|, μ F_n); LAMMPS scales its tangential damping from the
    # normal one (which the model lacks), so the normal one is a negligible 1e-6 γ_t
    eta_n = 1e-6 * config.contact_damping
    xt = 1e6 if eta_n > 0 else 0.0
    script = f"""# LAMMPS input (BPM package) written by dem.lammps for a convex-mosaics DEM run
# strains {e.tolist()} over {steps} steps of dt {config.dt}, run for {run_steps} steps; drag eta {config.drag}
{"".join(f"# note: {n}" + chr(10) for n in notes)}units           lj
dimension       {dim}
boundary        p p p
atom_style      bpm/sphere
special_bonds   lj 0.0 1.0 1.0 coul 1.0 1.0 1.0
newton          on off
comm_modify     vel yes cutoff {2.5 * float(sample.radius.max()) * 2:.4g}
fix             radius0 all property/atom d_radius0
read_data       {DATA_NAME} fix radius0 NULL Radius0
neighbor        {config.skin} bin
neigh_modify    every 1 delay 0 check yes

pair_style      granular
pair_coeff      * * hertz {float(config.kn)!r} {eta_n!r} damping velocity tangential linear_nohistory {xt!r} {float(config.friction)!r}

# smooth no: a bond carries its full force until it breaks (bpm/rotational's default scales it by 1 - B^4)
bond_style      bpm/rotational smooth no
{coeffs}
fix             integrate all nve/bpm/sphere{" disc" if dim == 2 else ""}
fix             drag all viscous {float(config.drag)!r}
fix             strain all deform 1 {deform} remap x
{"fix             flat all enforce2d" if dim == 2 else ""}
timestep        {float(config.dt)!r}
thermo          {max(every // 10, 1)}
compute         nbond all nbond/atom
compute         bonds all property/local batom1 batom2 btype
dump            atoms all custom {every} {ATOM_DUMP} id type radius x y z d_radius0
dump_modify     atoms sort id
dump            bonds all local {every} {BOND_DUMP} c_bonds[1] c_bonds[2] c_bonds[3]
run             {run_steps}
"""
    paths = [folder / DATA_NAME, folder / INPUT_NAME]
    atomic_write_text(paths[0], data)
    atomic_write_text(paths[1], script)
    return paths


def _blocks(path):
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise MosaicInputError(f"cannot read LAMMPS dump {path}: {exc.strerror or exc}") from None
    chunks = text.split("ITEM: TIMESTEP")
    if len(chunks) < 2:
        raise MosaicInputError(f"{path} is not a LAMMPS dump (no 'ITEM: TIMESTEP')")
    return chunks[1:]


def _parse(chunk, what):
    lines = chunk.strip().splitlines()
    step = int(lines[0])
    k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: NUMBER OF"))
    count = int(lines[k + 1])
    kb = next(i for i, l in enumerate(lines) if l.startswith("ITEM: BOX BOUNDS"))
    bounds = np.array([[float(v) for v in lines[kb + 1 + a].split()[:2]] for a in range(3)])
    kh = next(i for i, l in enumerate(lines) if l.startswith(f"ITEM: {what}"))
    cols = lines[kh].split()[2:]
    rows = lines[kh + 1: kh + 1 + count]
    table = np.array([r.split() for r in rows], dtype=float).reshape(count, len(cols))
    return step, bounds, cols, table


def read_lammps_dump(atoms_path, bonds_path, *, dim: int | None = None, frame: int = -1) -> dict:
    """Positions, radii, box and surviving bonds of one frame of the dumps :func:`write_lammps` asked for.

    ``dim`` None (default): 2 when every z is 0 in the slab −0.5 … 0.5 that :func:`write_lammps`
    gives a 2D run, else 3.

    Returns a dict with ``x`` (N, dim), ``radius``, ``box`` (dim,), ``bonds`` (B, 2, 0-based) and ``step``.
    """
    step, bounds, cols, table = _parse(_blocks(atoms_path)[frame], "ATOMS")
    if dim is None:
        z = table[:, cols.index("z")] if "z" in cols else np.zeros(1)
        dim = 2 if np.all(z == 0) and bounds[2].tolist() == [-0.5, 0.5] else 3
    if dim not in (2, 3):
        raise MosaicValueError(f"dim must be 2 or 3; got {dim}")
    try:
        ids = table[:, cols.index("id")].astype(np.int64)
        pos = table[:, [cols.index(c) for c in "xyz"[:dim]]]
        rad = table[:, cols.index("d_radius0" if "d_radius0" in cols else "radius")]
    except ValueError:
        raise MosaicInputError(f"{atoms_path} lacks id/radius/x/y/z columns (got {cols})") from None
    order = np.argsort(ids)
    ids, pos, rad = ids[order], pos[order], rad[order]
    lo, hi = bounds[:dim, 0], bounds[:dim, 1]
    index = np.full(ids.max() + 1, -1)
    index[ids] = np.arange(ids.size)
    bsteps = [_parse(ch, "ENTRIES") for ch in _blocks(bonds_path)]
    match = [b for b in bsteps if b[0] == step]
    if not match:
        raise MosaicInputError(f"{bonds_path} has no frame at step {step} of {atoms_path}")
    _, _, _, bt = match[-1]
    if bt.size:
        alive = bt[:, 2] > 0
        bonds = np.sort(index[bt[alive, :2].astype(np.int64)], axis=1)
    else:
        bonds = np.zeros((0, 2), np.int64)
    return {"x": np.mod(pos - lo, hi - lo), "radius": rad, "box": hi - lo, "bonds": bonds, "step": step,
            "ids": ids}


def fragments_from_dump(folder, *, dim: int | None = None, frame: int = -1):
    """Fragment labels of a finished LAMMPS run in ``folder`` plus the frame read (for sections, images)."""
    from .fragments import fragment_labels

    folder = Path(folder)
    fr = read_lammps_dump(folder / ATOM_DUMP, folder / BOND_DUMP, dim=dim, frame=frame)
    labels = fragment_labels(len(fr["x"]), fr["bonds"][:, 0], fr["bonds"][:, 1])
    return labels, fr


def load_lammps():
    """Import the ``lammps`` Python module (pip wheel), loading the MPI library it needs; None if absent."""
    import ctypes
    import sys

    try:
        import lammps  # noqa: F401
    except ImportError:
        return None
    for cand in (Path(sys.prefix) / "lib" / "libmpi.so.12", Path(sys.prefix) / "lib" / "libmpi.so"):
        if cand.exists():
            try:
                ctypes.CDLL(str(cand), mode=ctypes.RTLD_GLOBAL)
                break
            except OSError:
                pass
    try:
        from lammps import lammps as _lmp

        _lmp(cmdargs=["-log", "none", "-screen", "none", "-nocite"]).close()
    except OSError:
        return None
    import lammps

    return lammps


def run_input(folder, *, log: str = "none") -> None:
    """Run the ``in.bpm`` that :func:`write_lammps` wrote into ``folder``, there, in LAMMPS (the pip wheel).

    ``log``: LAMMPS' log file in ``folder`` ("none": no log). Without the wheel a
    :class:`MosaicInputError` says how to get it.
    """
    import os

    lmp = load_lammps()
    if lmp is None:
        raise MosaicInputError("LAMMPS' Python module is not importable: pip install -e '.[lammps]', or run "
                               f"`lmp -in {INPUT_NAME}` in {folder}")
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        L = lmp.lammps(cmdargs=["-log", log, "-screen", "none", "-nocite"])
        L.file(INPUT_NAME)
        L.close()
    finally:
        os.chdir(cwd)
