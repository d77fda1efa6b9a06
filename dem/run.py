"""One DEM run end to end: sample → strain → fragments → crack mosaic / sections → report.

:func:`run_dem` is the single-run function the CLI and the pattern generator call.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from globalchart import __version__
from globalchart.errors import MosaicInputError, MosaicValueError
from globalchart.report import Report, planar_report

from .fragments import DEFAULT_PIXEL, fragment_labels, fragment_sizes
from .pattern import MIN_FRAGMENT, SLAB, Y_SHARE, crack_survey, decide_pattern, section_survey, survey_2d
from .sample import Sample, check_run_particles, prepare_sample
from .simulation import DEMConfig, Simulation, check_strain

__all__ = ["DEMResult", "run_dem", "steps_for", "READINGS", "V_SPLIT_2D"]

#: How a 3D run's sections are read: the crack maps of the sections (each section's own slab of intact
#: bonds, dem.pattern.crack_survey; the default) or the 3D fragments (components of the intact-bond graph).
READINGS = ("cracks", "fragments")

#: 2D pattern by v̄ of the crack mosaic: primitive (v̄ = 4) below, Voronoi (v̄ = 6) above the midpoint.
V_SPLIT_2D = 5.0
#: a 2D pattern is read off at least this many interior cells of the crack mosaic (as 3D asks for
#: 5 junctions an orientation): v̄ of one or two cells is no evidence
MIN_CELLS_2D = 5
#: the default loading rate (``mosaic dem --loading fast``): 0.5 % strain per 8000 steps of dt 1e-3
DEFAULT_RATE = 0.005 / (8000 * 1e-3)
#: a run that broke this share of its bonds or more is damaged throughout, not barely fractured:
#: straining it further cannot make the crack network it lacks (runs that read a pattern break
#: up to about 60 %, bench/RESULTS.md)
HEAVY_DAMAGE = 0.5


@dataclass
class DEMResult:
    """The finished simulation, fragment labels, the report and the pictures' raw material."""

    sim: Simulation
    labels: np.ndarray
    report: Report
    mosaic: object = None
    image: np.ndarray | None = None
    geom: dict | None = None
    sections: dict = field(default_factory=dict)


def steps_for(strain, steps: int, until_strain: float | None) -> int:
    """Steps to run: ``steps`` (the strain is reached at the end), or until the largest |strain| is E.

    >>> steps_for([0.01, 0.01], 8000, None), steps_for([0.01, -0.005], 8000, 0.005)
    (8000, 4000)
    """
    if until_strain is None:
        return int(steps)
    big = float(np.max(np.abs(strain)))
    if not (until_strain > 0 and np.isfinite(until_strain)):
        raise MosaicValueError(f"--until-strain must be a positive finite strain; got {until_strain}")
    if not big > 0:  # the rate is --strain over the steps: a zero strain sets none to run at
        raise MosaicValueError(f"--until-strain {until_strain:g} runs at the rate of --strain, but every --strain is "
                               "zero, which gives no loading rate; give a nonzero --strain")
    return max(int(round(steps * until_strain / big)), 1)


def _history(sim: Simulation) -> dict:
    h = sim.history.as_arrays()
    d = sim.dim
    return {"t": h["t"].round(8).tolist(),
            "strain": h["strain"].round(8).tolist(),
            "stress": [s.diagonal().round(6).tolist() for s in h["stress"].reshape(-1, d, d)],
            "broken_fraction": h["broken"].round(6).tolist(),
            "contacts": h["contacts"].astype(int).tolist()}


def run_dem(sample: Sample | int, *, dim: int = 2, strain=(0.005, 0.005), steps: int = 8000,
            until_strain: float | None = None, config: DEMConfig | None = None, rng=None,
            sections: int = 3, pixel: float = DEFAULT_PIXEL, min_fragment: int = MIN_FRAGMENT,
            y_share: float = Y_SHARE, straight_tol: float = 15.0, label: str = "", progress=None,
            bootstrap: int = 200, timings: dict | None = None, reading: str = "cracks",
            slab: float = SLAB) -> DEMResult:
    """Prepare (or take) a sample, strain it, and measure the fragments it broke into.

    Parameters
    ----------
    sample : Sample or int
        A prepared sample, or the number of particles to prepare one with ``rng``.
    dim : {2, 3}
    strain : (dim,) array_like of float
        Principal strains reached after ``steps`` steps (constant rate).
    steps : int
    until_strain : float, optional
        Run at the same rate until the largest |applied strain| is this (instead of ``steps``).
    config : DEMConfig, optional
    rng : int or numpy.random.Generator, optional
        Seed of the sample (and of the bootstrap intervals).
    sections : int
        3D: parallel sections per orientation.
    progress : callable, optional
        Called with the number of steps done since the last call.
    timings : dict, optional
        Timings measured before (e.g. ``{"sample": seconds}`` when the caller prepared the sample).
    reading : {"cracks", "fragments"}
        3D: which sections decide ``pattern``. ``"cracks"`` (default) reads the crack map of each
        section in its own slab (half thickness ``slab`` diameters) of intact bonds
        (:func:`dem.pattern.crack_survey`), so a crack that cuts the section counts even where its
        two sides stay joined elsewhere in 3D, as the SI reads the cracks of its sections;
        ``"fragments"`` draws the 3D fragments (components of the whole intact-bond graph). The
        report's ``sections`` and ``pattern_evidence`` are the chosen reading's; the other one is kept
        as ``fragment_sections`` / ``crack_sections`` with its evidence, and both patterns as
        ``crack_pattern`` and ``fragment_pattern``.
    Returns
    -------
    DEMResult
        ``report`` is a planar report (2D, n̄ v̄ p of the crack pattern) or a
        polyhedral one (3D: the per-section statistics), both with ``pattern``.

    Examples
    --------
    >>> res = run_dem(300, dim=2, strain=(0.004, 0.004), steps=1500, rng=0)
    >>> res.report.pattern in ("primitive", "voronoi"), res.report.extra["broken_fraction"] > 0
    (True, True)
    """
    if reading not in READINGS:
        raise MosaicValueError(f"reading must be one of {', '.join(READINGS)}; got {reading!r}")
    timings = dict(timings or {})
    t0 = time.perf_counter()
    config = config or DEMConfig()
    seed = rng if isinstance(rng, (int, np.integer)) or rng is None else None
    gen = np.random.default_rng(rng)
    if isinstance(sample, Sample):
        dim = sample.dim
    else:
        if int(sample) != sample:
            raise MosaicValueError(f"the particles of a DEM run are a whole number; got {sample}")
        check_run_particles(sample, dim)
    e = check_strain(strain, dim)
    if int(steps) != steps or steps < 1:
        raise MosaicValueError(f"steps must be a positive integer; got {steps}")
    n_steps = steps_for(e, steps, until_strain)
    if not isinstance(sample, Sample):
        sample = prepare_sample(int(sample), dim=dim, rng=gen, kn=config.kn, density=config.density)
    timings["sample"] = timings.get("sample", 0.0) + time.perf_counter() - t0
    t0 = time.perf_counter()
    sim = Simulation(sample, config, strain=e, steps=int(steps), rng=gen)
    sim.run(n_steps, callback=progress)
    timings["simulate"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    b = sim.bonds
    labels = fragment_labels(sim.n, b.i, b.j)
    sizes = fragment_sizes(labels)
    params = {"dim": dim, "particles": sim.n, "strain": e.tolist(), "steps": int(steps),
              "steps_run": n_steps, "until_strain": until_strain, "seed": seed, **config.to_dict(),
              "sections": sections, "pixel": pixel, "min_fragment": min_fragment, "y_share": y_share,
              **({"reading": reading, "slab": slab} if dim == 3 else {}),
              "version": __version__}
    extra = {"broken_fraction": sim.broken_fraction, "n_bonds": int(b.n_bonds),
             "contacts_per_particle": sample.contacts_per_particle,
             "fragments_total": int(sizes.size), "fragments": int(np.sum(sizes >= min_fragment)),
             "fragment_size_mean": float(sizes[sizes >= min_fragment].mean()) if np.any(sizes >= min_fragment)
             else 0.0,
             "dt_limit": sim.dt_limit, "strain_final": sim.strain.tolist(),
             "stress_final": sim.stress().round(8).tolist(), "history": _history(sim)}
    res = DEMResult(sim=sim, labels=labels, report=None)
    advice = fracture_advice(sim.broken_fraction, e, steps, config.dt)
    why = _no_mosaic(sizes, min_fragment, advice)
    if dim == 3:  # the crack maps of the sections: also where the fragments are joined elsewhere
        cracks = crack_survey(sim.x, sim.box, b.i, b.j, slab=slab, sections=sections, pixel=pixel,
                              min_fragment=min_fragment, straight_tol=straight_tol)
        crack_pattern, crack_ev = decide_pattern(cracks, y_share=y_share)
        extra.update(reading=reading, crack_pattern=crack_pattern)
        if reading == "cracks":
            if crack_pattern is not None:
                why = ""
            elif not why:
                why = f"no crack network on the sections to read a pattern from ({crack_ev['undecided']}); {advice}"
    survey2 = None
    if dim == 2 and not why:
        try:
            survey2 = survey_2d(sim.x, sim.box, labels, pixel=pixel, min_fragment=min_fragment,
                                straight_tol=straight_tol)
        except MosaicInputError as exc:  # pieces whose cracks never meet (strips): a result, not bad input
            why = f"no crack mosaic to measure: {exc}"
        else:
            n_cells = int(np.sum(survey2[0].interior_cells))
            if n_cells < MIN_CELLS_2D:
                why = (f"too few cells to read a pattern from: {n_cells} interior cell(s) of the crack mosaic "
                       f"(at least {MIN_CELLS_2D}); {advice}, or use more particles")
    if why:  # crushed or intact: report the run (history, broken bonds) instead of failing after it
        timings["analyze"] = time.perf_counter() - t0
        extra = {**extra, "pattern_evidence": {}, "no_mosaic": why}
        if dim == 2:
            res.report = planar_report([], [], [], mode="geometric", label=label, params=params,
                                       timings=timings, warnings=[why], extra=extra)
        else:
            # the crack maps' junction counts are the evidence that there was nothing to read: kept
            res.report = Report(kind="polyhedral", label=label, n_fragments=extra["fragments"], params=params,
                                timings=timings, warnings=(why,),
                                extra={**extra, "sections": {}, "crack_sections": cracks,
                                       "crack_pattern_evidence": crack_ev})
        return res
    if dim == 2:
        mos, img, stats, geom = survey2
        _, evidence = decide_pattern({"plane": [stats]}, y_share=y_share)
        # 2D: the paper places the crack pattern by v̄ (primitive ≈ 4, Voronoi ≈ 6); the Y share is evidence
        pattern = "voronoi" if stats["v_mean"] >= V_SPLIT_2D else "primitive"
        evidence["v_mean"], evidence["v_split"] = stats["v_mean"], V_SPLIT_2D
        timings["analyze"] = time.perf_counter() - t0
        rep = mos.report(bootstrap=bootstrap, rng=gen, label=label, params=params, timings=timings,
                         extra={**extra, "junctions": stats["junctions"], "pattern_evidence": evidence})
        res.report = rep.replace(pattern=pattern)
        res.mosaic, res.image, res.geom = mos, img, geom
    else:
        survey = section_survey(sim.x, sim.box, labels, sections=sections, pixel=pixel,
                                min_fragment=min_fragment, straight_tol=straight_tol)
        pattern, evidence = decide_pattern(survey, y_share=y_share)
        extra["fragment_pattern"] = pattern
        if reading == "cracks":  # the crack maps decide; the fragments' sections are kept as evidence
            extra["fragment_sections"], extra["fragment_pattern_evidence"] = survey, evidence
            pattern, evidence, survey = crack_pattern, crack_ev, cracks
        else:
            extra["crack_sections"], extra["crack_pattern_evidence"] = cracks, crack_ev
        timings["analyze"] = time.perf_counter() - t0
        warnings = [] if pattern is not None else [f"pattern undecided: {evidence['undecided']}; {advice}"]
        res.report = Report(kind="polyhedral", label=label, n_fragments=extra["fragments"], pattern=pattern,
                            params=params, timings=timings, warnings=tuple(warnings),
                            extra={**extra, "sections": survey, "pattern_evidence": evidence})
        res.sections = survey
    return res


def _no_mosaic(sizes, min_fragment: int, advice: str) -> str:
    """Why the fragments form no crack mosaic to measure ("" when they do); ``advice`` what to do."""
    big = sizes >= min_fragment
    if not big.any():
        return (f"crushed to debris: no fragment has {min_fragment} or more particles (largest "
                f"{int(sizes.max())}); there is no crack mosaic to measure (--min-fragment sets the size); {advice}")
    if big.sum() == 1:
        share = sizes.max() / sizes.sum()
        if share < 0.5:  # one piece left among debris: crushed, whatever the one piece
            return (f"crushed: one fragment of {int(sizes.max())} particles ({100 * share:.0f} %) among debris "
                    f"of fewer than {min_fragment}; there is no crack mosaic to measure; {advice}")
        return f"not fractured into pieces: one fragment holds {100 * share:.0f} % of the particles; {advice}"
    return ""


def fracture_advice(broken: float, strain, steps: int, dt: float) -> str:
    """What to do about a run that left no pattern, fitting what happened to it.

    A run that broke few bonds is strained further; one that broke most of them (at a loading
    rate far above the default, the likely cause) is loaded more slowly or strained less.

    >>> fracture_advice(0.02, [0.002, 0.002], 8000, 1e-3)
    '2 % of the bonds broke: strain it further (--strain, --steps) or lower --tresca'
    >>> fracture_advice(0.8, [0.01, 0.01], 300, 1e-3)[:73]
    '80 % of the bonds broke, at 53x the default loading rate (0.5 % per 8000 '
    """
    pct = f"{100 * broken:.0f} % of the bonds broke"
    if broken < HEAVY_DAMAGE:
        return f"{pct}: strain it further (--strain, --steps) or lower --tresca"
    rate = float(np.max(np.abs(strain))) / (int(steps) * dt) / DEFAULT_RATE
    if rate > 2:
        return (f"{pct}, at {rate:.0f}x the default loading rate (0.5 % per 8000 steps of dt 1e-3): damage "
                "everywhere rather than cracks; load it more slowly (more --steps) or strain it less")
    return f"{pct}: damage everywhere rather than cracks; strain it less (--strain) or raise --tresca"
