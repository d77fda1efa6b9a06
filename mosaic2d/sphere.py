"""Spherical mosaics (tectonic plates) and spherical caps of planar mosaics.

Cells on the unit sphere come from PB2002-style ``.dig`` files or GeoJSON
lon/lat polygons (rings crossing the antimeridian, looping round a pole, or
split into features that ``cell_key`` merges). Everything is computed on 3D
unit vectors with great-circle edges. In topological mode (the default, and
the paper's reading of the plates) every junction of three or more cells is a
corner of each, so p = 1 and n is the number of cells meeting at a node.

The harmonic angle excess μ̄ (DESIGN.md) is reported from the counts,
4/(N_cells + N_nodes), and from the cells' spherical areas; ``v_formula`` is the
spherical formula v̄ = (2 − μ̄) n̄ / (n̄ + μ̄ − 1 − p).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from globalchart import formulas
from globalchart._checks import check_choice
from globalchart.errors import MosaicInputError, MosaicValueError
from globalchart.report import Report, spherical_report

from ._sphere_build import build_topology
from ._spherical_geom import lonlat_to_xyz, xyz_to_lonlat

__all__ = ["EARTH_RADIUS_KM", "DEFAULT_SNAP_KM", "AREA_MISMATCH_TOL", "SphericalMosaic", "spherical_mosaic",
           "analyze_sphere_file", "cap_correction", "cap_report"]

#: Mean Earth radius (IUGG), km: converts --snap-km to radians and areas to km².
EARTH_RADIUS_KM = 6371.0088
#: Default snapping distance between vertices of different cells, km (PB2002 writes 0.001°, ~0.1 km).
DEFAULT_SNAP_KM = 1.0
#: Cells covering the sphere to within this fraction of 4π are a complete mosaic; beyond it is an error.
AREA_MISMATCH_TOL = 1e-3
MODES = ("topological", "geometric")


@dataclass(frozen=True)
class SphericalMosaic:
    """A mosaic on the unit sphere: per-node and per-cell tables and what cleaning did.

    ``nodes``: ``lon, lat, n, cells_meeting, regular``; ``cells``: ``name, v, area`` (steradians), ``lon, lat``
    (a point inside for labels). ``cleaning`` counts repairs, ``defects`` what
    could not be repaired, ``spikes`` where zero-width spikes were removed.
    """

    nodes: dict
    cells: dict
    mode: str
    n_edges: int
    euler: int
    cleaning: dict
    defects: dict
    spikes: list
    params: dict = field(default_factory=dict)
    geometry: dict = field(default_factory=dict, repr=False)

    @property
    def area_mismatch(self) -> float:
        """Σ cell areas − 4π (steradians): gaps (< 0) or overlaps (> 0) between cells."""
        return float(self.cells["area"].sum() - 4 * np.pi)

    def report(self, *, label: str = "", params=None, timings=None, warnings=()) -> Report:
        """The spherical report (DESIGN.md) with μ̄ from counts and from areas in ``extra``."""
        nv, nc = int(self.nodes["n"].size), int(self.cells["v"].size)
        if nv == 0:
            raise MosaicInputError("no point is shared by three or more cells: not a mosaic "
                                   "(are the outlines snapped? try a larger --snap-km)")
        mu = formulas.angle_excess(nc, nv)
        total = float(self.cells["area"].sum())
        mu_areas = formulas.angle_excess_from_areas(self.cells["area"], total / nv)
        warns = list(warnings)
        cf = np.asarray(self.cells.get("frame", np.zeros(nc, bool)), bool)
        nf = np.asarray(self.nodes.get("frame", np.zeros(nv, bool)), bool)
        # only a mosaic that leaves part of the sphere uncovered (beyond the tolerance of a complete one)
        # is read as a patch; a complete one with a sliver of a gap keeps its whole-sphere reading
        partial = bool(cf.any()) and abs(self.area_mismatch) > AREA_MISMATCH_TOL * 4 * np.pi
        if partial:
            # cells bordering the gap are cut by it: the means over the interior, as on a planar map,
            # and μ̄ from the interior's solid angles (4/(N_C + N_N) holds for the whole sphere only)
            ic, inn = ~cf, ~nf
            if not ic.any() or not inn.any():
                raise MosaicInputError(f"the cells cover part of the sphere and every one of the {nc} borders "
                                       "the uncovered part: no interior cell or node to average over")
            # the solid angle per node from Σ v over cells = Σ n over nodes (N_C v̄ = N_N n̄), not from the
            # interior node count, which the patch's edge inflates (a square grid: 81 nodes to 64 cells)
            n_bar = float(np.mean(self.nodes["n"][inn]))
            v_bar = float(np.mean(self.cells["v"][ic]))
            omega_c = float(np.mean(self.cells["area"][ic]))
            per_node = (omega_c * n_bar / v_bar if v_bar > 0
                        else float(self.cells["area"][ic].sum()) / int(inn.sum()))
            mu = formulas.angle_excess_from_areas(self.cells["area"][ic], per_node)
            warns.append(f"partial mosaic: the means are over the {int(ic.sum())} interior cells and "
                         f"{int(inn.sum())} interior nodes ({int(cf.sum())} cells and {int(nf.sum())} nodes "
                         "border the uncovered part); μ̄ from their solid angles")
        if self.euler != 2:
            snap = self.params.get("snap_km")
            warns.append(f"V − E + F = {self.euler}, not 2: the cells do not form a closed sphere (shared outlines "
                         f"that do not meet within --snap-km {snap:g}: raise it, or check the outlines)"
                         if snap is not None else
                         f"V − E + F = {self.euler}, not 2: the cells do not form a closed sphere")
        for what, n in self.cleaning.items():
            if n:
                warns.append(f"repaired: {n} {what}")
        for s in self.spikes:
            if abs(s["lat"]) > 89.9999:  # a lon/lat ring closed through the pole: an artefact, not a defect
                warns.append(f"cell {s['cell']}: its lon/lat ring runs out to the pole and back; that run was removed")
            else:
                warns.append(f"zero-width spike removed from cell {s['cell']} at lon {s['lon']}, lat {s['lat']}")
        for what, n in self.defects.items():
            if n:
                warns.append(f"defect: {n} {what}" + (": the cells' areas and μ̄ from them are not to be trusted"
                                                       if "oriented" in what else ""))
        r_km = float(self.params.get("radius_km", EARTH_RADIUS_KM))
        mismatch = self.area_mismatch
        if abs(mismatch) > 1e-9 * 4 * np.pi:
            warns.append(f"cells cover {total / (4 * np.pi):.6%} of the sphere "
                         f"({'overlaps' if mismatch > 0 else 'gaps'} of {abs(mismatch) * r_km ** 2:.4g} km²)")
        extra = {"mu_from_areas": mu_areas, "area_total_sr": total, "area_mismatch_sr": mismatch,
                 "area_mismatch_km2": mismatch * r_km ** 2, "cleaning": dict(self.cleaning),
                 "defects": dict(self.defects), "spikes_removed": list(self.spikes),
                 "cells_by_v": {str(k): sorted(self.cells["name"][self.cells["v"] == k].tolist())
                                for k in np.unique(self.cells["v"])}}
        sel_n = ~nf if partial else slice(None)
        sel_c = ~cf if partial else slice(None)
        extra["partial"] = {"frame_cells": int(cf.sum()), "frame_nodes": int(nf.sum())} if partial else None
        return spherical_report(self.nodes["n"][sel_n], self.nodes["regular"][sel_n], self.cells["v"][sel_c], mu=mu,
                                n_edges=self.n_edges, euler=self.euler, mode=self.mode, label=label,
                                params={**self.params, **(params or {})}, timings=dict(timings or {}),
                                warnings=warns, extra=extra)

    def write_tables(self, folder) -> list[Path]:
        """``nodes.csv`` (lon, lat, n) and ``cells.csv`` (name, v, area_sr, lon, lat), atomically."""
        from .mosaic import write_tables

        return write_tables(folder, {"nodes": self.nodes, "cells": self.cells})


def spherical_mosaic(cells, *, snap_km: float = DEFAULT_SNAP_KM, radius_km: float = EARTH_RADIUS_KM,
                     mode: str = "topological", straight_tol: float = 15.0, names=None) -> SphericalMosaic:
    """Build a spherical mosaic from cells.

    Parameters
    ----------
    cells : list of SphereCell, or list of lists of (M, 3) arrays
        Cells with rings in (lon, lat) degrees (:class:`SphereCell`, as the readers
        give), or, for exact constructions, each cell as a list of rings of 3D
        vectors (normalized here).
    snap_km : float
        Vertices of different cells closer than this (on a sphere of
        ``radius_km``) are merged; 0 merges only points equal to rounding.
    mode : {"topological", "geometric"}
        Topological (default): every junction of three or more cells is a corner of
        each, p = 1. Geometric: a corner is an interior angle (in the tangent plane,
        between the great-circle edges to the neighbouring vertices) below
        180° − ``straight_tol``; use it for straight-edged cells, not wiggly outlines.
    straight_tol : float
        θ_straight in degrees (geometric mode).
    names : list of str, optional
        Cell names for 3D input (default "0", "1", ...).

    Examples
    --------
    The cube projected to the sphere: 6 cells, 8 nodes of degree 3, 12 edges.

    >>> import itertools, numpy as np
    >>> v = np.array(list(itertools.product([-1, 1], repeat=3)), float)
    >>> faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    >>> m = spherical_mosaic([[v[f]] for f in faces])
    >>> r = m.report()
    >>> (r.n_cells, r.n_nodes, r.n_edges, r.euler, r.v_mean, round(r.v_formula, 12))
    (6, 8, 12, 2, 4.0, 4.0)
    """
    from ._sphere_io import SphereCell

    check_choice(mode, MODES, "mode")
    if not (np.isfinite(snap_km) and snap_km >= 0):
        raise MosaicValueError(f"snap_km must be a finite number >= 0, got {snap_km}")
    if not (np.isfinite(radius_km) and radius_km > 0):
        raise MosaicValueError(f"radius_km must be positive, got {radius_km}")
    cells = list(cells)
    if not cells:
        raise MosaicInputError("no cells given")
    xyz_rings, ring_cell, ring_hole, cell_names = [], [], [], []
    for c, cell in enumerate(cells):
        if isinstance(cell, SphereCell):
            cell_names.append(cell.name)
            holes = cell.holes or [False] * len(cell.rings)
            for ring, hole in zip(cell.rings, holes):
                xyz_rings.append(lonlat_to_xyz(ring))
                ring_cell.append(c)
                ring_hole.append(bool(hole))
        else:
            cell_names.append(str(names[c]) if names is not None else str(c))
            for ring in cell:
                p = np.asarray(ring, dtype=float).reshape(-1, 3)
                norm = np.linalg.norm(p, axis=1, keepdims=True)
                if not np.all(np.isfinite(p)) or np.any(norm == 0):
                    raise MosaicValueError(f"cell {c}: ring vectors must be finite and non-zero")
                xyz_rings.append(p / norm)
                ring_cell.append(c)
                ring_hole.append(False)
    topo = build_topology(xyz_rings, ring_cell, ring_hole, cell_names, snap_rad=snap_km / radius_km)
    xyz = topo["xyz"]
    node_ll = xyz_to_lonlat(xyz[topo["node_ids"]])
    ring_cell = np.asarray(ring_cell)
    # a label point per cell: the normalized mean of its vertices, pulled onto the sphere
    sums = np.zeros((len(cell_names), 3))
    for r, ids in enumerate(topo["rings"]):
        sums[ring_cell[r]] += xyz[ids].sum(axis=0)
    cell_ll = xyz_to_lonlat(np.where(np.linalg.norm(sums, axis=1, keepdims=True) > 0, sums, [[1, 0, 0]]))
    meeting = topo["n"].astype(np.int64)
    n, regular, v = meeting, np.ones(meeting.size, bool), topo["v"].astype(np.int64)
    if mode == "geometric":
        from ._sphere_corners import corner_counts

        if not 0 <= straight_tol < 90:
            raise MosaicValueError(f"straight_tol must be in [0, 90) degrees; got {straight_tol}")
        n, regular, v = corner_counts(topo["rings"], topo["flip"], ring_cell, xyz, topo["is_node"],
                                      topo["n_at"], len(cell_names), straight_tol)
    nodes = {"lon": node_ll[:, 0], "lat": node_ll[:, 1], "n": n, "cells_meeting": meeting, "regular": regular,
             "frame": topo["node_frame"]}
    cells_t = {"name": np.asarray(cell_names), "v": v, "area": topo["cell_area"],
               "lon": cell_ll[:, 0], "lat": cell_ll[:, 1], "frame": topo["cell_frame"]}
    params = {"mode": mode, "snap_km": float(snap_km), "radius_km": float(radius_km)}
    if mode == "geometric":
        params["straight_tol"] = float(straight_tol)
    return SphericalMosaic(nodes=nodes, cells=cells_t, mode=mode, n_edges=topo["n_edges"], euler=topo["euler"],
                           cleaning=topo["cleaning"], defects=topo["defects"], spikes=topo["spikes"],
                           params=params, geometry={"xyz": xyz, "rings": topo["rings"],
                                                    "ring_cell": ring_cell, "node_ids": topo["node_ids"]})


def analyze_sphere_file(path, *, cell_key: str | None = None, snap_km: float = DEFAULT_SNAP_KM,
                        radius_km: float = EARTH_RADIUS_KM, mode: str = "topological",
                        straight_tol: float = 15.0, tables=None, overlay=None,
                        label: str | None = None, allow_partial: bool = False) -> Report:
    """Read a ``.dig`` or GeoJSON lon/lat cell file and give the spherical report.

    Raises :class:`MosaicInputError` when the cells cover the sphere with gaps or
    overlaps beyond :data:`AREA_MISMATCH_TOL` of 4π (the message gives the
    mismatch), unless ``allow_partial``.

    Examples
    --------
    The octahedron as a .dig file: eight octants meeting four at each of six nodes.

    >>> import tempfile, pathlib
    >>> octants = [[(lo, 0), (lo + 90, 0), (0, pole)] for lo in (0, 90, 180, 270) for pole in (90, -90)]
    >>> blocks = [[f"O{k}"] + [f"{x},{y}" for x, y in o + o[:1]] + ["*** end of line segment ***"]
    ...           for k, o in enumerate(octants)]
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "octa.dig"
    >>> _ = path.write_text(chr(10).join(line for b in blocks for line in b))
    >>> r = analyze_sphere_file(path)
    >>> (r.n_cells, r.n_nodes, r.n_edges, r.euler, r.n_mean, r.v_mean, round(r.v_formula, 12))
    (8, 6, 12, 2, 4.0, 3.0, 3.0)
    """
    from globalchart import __version__
    from globalchart._io import check_picture

    from ._sphere_io import read_sphere_file

    if overlay is not None:
        check_picture(overlay)
    t0 = time.perf_counter()
    cells, repairs = read_sphere_file(path, cell_key=cell_key)
    t1 = time.perf_counter()
    m = spherical_mosaic(cells, snap_km=snap_km, radius_km=radius_km, mode=mode, straight_tol=straight_tol)
    t2 = time.perf_counter()
    hint = repairs.pop("hint", None)
    for what, n in repairs.items():
        m.cleaning[what] = m.cleaning.get(what, 0) + n
    rel = m.area_mismatch / (4 * np.pi)
    if abs(rel) > AREA_MISMATCH_TOL and not allow_partial:
        raise MosaicInputError(
            f"{path}: the cells cover {1 + rel:.4%} of the sphere ({'overlaps' if rel > 0 else 'gaps'} of "
            f"{abs(m.area_mismatch) * radius_km ** 2:.4g} km²; "
            f"{m.defects['segments bordering one cell only (gap or overlap)']} boundary segments border one "
            f"cell only, {m.defects['segments shared by more than two cells']} are shared by more than two): "
            "fix the outlines, raise --snap-km, or pass --partial")
    report = m.report(label=label or Path(path).name.split(".")[0],
                      params={"file": str(path), "cell_key": cell_key, "version": __version__},
                      timings={"read": t1 - t0, "topology": t2 - t1}, warnings=[hint] if hint else ())
    if tables is not None:
        m.write_tables(tables)
    if overlay is not None:
        from ._sphere_plot import plot_sphere_overlay

        plot_sphere_overlay(m, overlay, title=report.label)
    return report


def cap_correction(cell_areas, *, n_mean: float, p: float, n_nodes: int, sphere_radius: float,
                   scale: float = 1.0, v_mean: float | None = None) -> dict:
    """Angle-excess correction of a planar mosaic measured on part of a sphere.

    A planar image of a planetary surface shows cells whose areas ``A`` (in
    pixels², or map units²) are, times ``scale²``, areas on a sphere of radius
    ``sphere_radius`` (same length unit as ``scale``). Each cell's angle excess is
    its solid angle Ω = A·scale²/R²; the harmonic angle excess of the mosaic is
    μ̄ = Ω_C Ω_N / (π (Ω_C + Ω_N)) with Ω_C the mean cell solid angle and Ω_N the
    solid angle per node (Ω_C n̄ / v̄ when ``v_mean`` is given, else the total over the number of
    nodes), and the spherical formula gives the corrected v̄.

    Returns
    -------
    dict
        ``mu``, ``v_formula_planar``, ``v_formula_spherical``, ``cell_solid_angles``
        (steradians), ``fraction_of_sphere``.

    Examples
    --------
    52 cells and 100 nodes covering the Earth (the plates' counts) give μ̄ = 0.0263:

    >>> c = cap_correction([4 * 3.14159265358979 / 52] * 52, n_mean=3, p=1, n_nodes=100,
    ...                    sphere_radius=1.0)
    >>> round(c["mu"], 4), round(c["v_formula_planar"], 3), round(c["v_formula_spherical"], 3)
    (0.0263, 6.0, 5.769)
    """
    if not (np.isfinite(sphere_radius) and sphere_radius > 0 and np.isfinite(scale) and scale > 0):
        raise MosaicValueError(f"sphere_radius and scale must be positive; got {sphere_radius}, {scale}")
    areas = np.asarray(cell_areas, dtype=float).ravel()
    if areas.size == 0 or n_nodes < 1:
        raise MosaicValueError("a cap correction needs at least one interior cell and one interior node")
    omega = areas * scale ** 2 / sphere_radius ** 2
    total = float(omega.sum())
    if total > 4 * np.pi * (1 + 1e-9):
        raise MosaicValueError(f"the cells cover {total / (4 * np.pi):.3g} spheres: check --sphere-radius and "
                               "the scale (same length unit)")
    # the solid angle per node: with v̄, from N_C v̄ = N_N n̄ (a map's interior node count is inflated
    # by its edge: a square grid of 64 interior cells has 81 interior nodes); else total / nodes
    per_node = total / omega.size * n_mean / v_mean if v_mean and n_mean > 0 else total / n_nodes
    mu = formulas.angle_excess_from_areas(omega, per_node)
    return {"mu": float(mu), "v_formula_planar": float(formulas.v_planar(n_mean, p)),
            "v_formula_spherical": float(formulas.v_spherical(n_mean, p, mu)),
            "cell_solid_angles": omega.tolist(), "fraction_of_sphere": total / (4 * np.pi)}


def cap_report(mosaic, *, sphere_radius: float, scale: float = 1.0, **report_kw) -> Report:
    """A planar report with the spherical-cap correction in ``extra["sphere_cap"]``.

    ``mosaic`` is a :class:`~mosaic2d.mosaic.PlanarMosaic` whose ``cells`` have an
    ``area`` column, or a planar :class:`Report` with ``extra["cell_areas"]`` (as
    every mosaic2d report has), areas in pixels² or map units² (``scale`` converts
    one unit to the unit of ``sphere_radius``).
    """
    if isinstance(mosaic, Report):
        base, areas = mosaic, mosaic.extra.get("cell_areas")
        if areas is None:
            raise MosaicValueError("the report has no cell_areas; the cap correction needs them")
    else:
        if "area" not in mosaic.cells:
            raise MosaicValueError("the mosaic has no cell areas; the cap correction needs them")
        base = mosaic.report(**report_kw)
        areas = mosaic.cells["area"][mosaic.interior_cells]
    whole = base.extra.get("map_area")
    if whole is not None and np.isfinite(sphere_radius) and sphere_radius > 0 and scale > 0:
        spheres = whole * scale ** 2 / (4 * np.pi * sphere_radius ** 2)
        if spheres > 1 + 1e-9:   # the interior alone may fit: the whole map must
            raise MosaicValueError(f"the map covers {spheres:.3g} times the sphere's area: check --sphere-radius "
                                   "and --scale (one pixel or map unit in the radius' unit)")
    cap = cap_correction(areas, n_mean=base.n_mean, p=base.p, n_nodes=base.n_nodes,
                         sphere_radius=sphere_radius, scale=scale, v_mean=base.v_mean)
    cap.pop("cell_solid_angles")
    extra = {**base.extra, "sphere_cap": {**cap, "sphere_radius": sphere_radius, "scale": scale}}
    params = {**base.params, "sphere_radius": sphere_radius, "scale": scale}
    return base.replace(extra=extra, params=params)


def cap_report_if_needed(report: Report, *, sphere_radius: float, scale: float = 1.0) -> Report:
    """:func:`cap_report`, and the corrected v_formula put in place only when it matters.

    The correction |v_spherical − v_planar| is compared with the measurement's own
    error: the half-width of the 95% interval of v̄ when the report has one, else
    the internal inconsistency |v_mean − v_formula|. The correction, the error and
    the decision are in ``extra["sphere_cap"]`` either way.

    Examples
    --------
    >>> from globalchart import planar_report
    >>> r = planar_report([3] * 100, [True] * 100, [6] * 48 + [5] * 2, mode="topological",
    ...                   extra={"cell_areas": [1.0] * 50})
    >>> cap_report_if_needed(r, sphere_radius=1e3).extra["sphere_cap"]["applied"]   # a small patch
    False
    >>> big = cap_report_if_needed(r, sphere_radius=2.0)                          # half a small moon
    >>> big.extra["sphere_cap"]["applied"], round(big.v_formula, 3) < 6
    (True, True)
    """
    capped = cap_report(report, sphere_radius=sphere_radius, scale=scale)
    cap = dict(capped.extra["sphere_cap"])
    correction = cap["v_formula_spherical"] - cap["v_formula_planar"]
    interval = report.intervals.get("v_mean")
    if interval:
        error, basis = (float(interval[1]) - float(interval[0])) / 2, "half-width of the 95% interval of v_mean"
    else:
        error, basis = abs(report.v_mean - report.v_formula), "|v_mean - v_formula|"
    applied = abs(correction) > error
    cap.update(correction=correction, error=error, error_basis=basis, applied=applied)
    extra = {**capped.extra, "sphere_cap": cap}
    if not applied:
        return capped.replace(extra=extra)
    return capped.replace(extra=extra, v_formula=cap["v_formula_spherical"], mu=cap["mu"])
