"""Shape descriptors of convex polyhedra (the paper's Table S1 and SI 5), many at once.

:func:`describe` returns a table (a dict of equal-length 1-D arrays, one row per
polyhedron) with the descriptors asked for; :func:`angles` the per-edge dihedral
angles α and per-corner face angles β; :func:`descriptor_report` a polyhedral
report with the per-fragment list, means and histograms.

Descriptor names (a closed set, :data:`DESCRIPTORS`):

``f, v, edges, simple``
    faces, vertices, edges; simple = every vertex on exactly three faces.
``alpha, beta``
    mean dihedral angle α and mean face angle β of each polyhedron, in degrees.
``Y1, Y2``
    c/a and b/a of the smallest-volume box (:func:`mosaic3d.axes.min_volume_box`),
    with its sides ``box_a, box_b, box_c``.
``y1, y2``
    c/a and b/a of the geologists' axes ``a, b, c`` (:func:`mosaic3d.axes.geological_axes`).
``S, U, H``
    stable, unstable and saddle equilibria of the homogeneous solid, with
    ``poincare`` = S + U − H (2 in general position) (:mod:`mosaic3d.equilibria`).
``volume, mass, center, extents``
    volume, mass = density × volume, centre of mass ``cx, cy, cz``, principal
    lengths ``l1 ≥ l2 ≥ l3`` (axes of the ellipsoid with the same second moments,
    2√(5λ)) and principal moments of inertia ``I1 ≤ I2 ≤ I3``.
``P``
    smallest projected area (:func:`mosaic3d.axes.min_projected_area`).
``class``
    combinatorial class key (:mod:`mosaic3d.combinatorics`) and, for f ≤ 8, its
    catalogue code ``class_code`` ``"f.v.k"`` (:mod:`mosaic3d.polyhedral_classes`;
    ``""`` for f > 8).
"""

from __future__ import annotations

from typing import Iterable

import numpy as np

from globalchart.errors import MosaicValueError

from .polyhedra import Polyhedra

__all__ = ["DESCRIPTORS", "MEAN_DESCRIPTORS", "describe", "angles", "descriptor_report", "check_descriptors",
           "descriptor_means", "sample_descriptors"]

DESCRIPTORS = ("f", "v", "edges", "simple", "alpha", "beta", "Y1", "Y2", "y1", "y2", "S", "U", "H",
               "volume", "mass", "center", "extents", "P", "class")
#: the descriptors the models' reports average (all but ``class``, which is a key, not a number)
MEAN_DESCRIPTORS = tuple(d for d in DESCRIPTORS if d != "class")


def check_descriptors(names: Iterable[str] | None) -> tuple[str, ...]:
    """Validate descriptor names against :data:`DESCRIPTORS` (None: all of them)."""
    if names is None:
        return DESCRIPTORS
    names = tuple(n.strip() for n in names if n.strip())
    bad = [n for n in names if n not in DESCRIPTORS]
    if bad:
        raise MosaicValueError(f"unknown descriptor {bad[0]!r}; choose from {', '.join(DESCRIPTORS)}")
    return names


def angles(p: Polyhedra) -> dict:
    """Dihedral angles α (one per edge) and face angles β (one per corner), in radians.

    Returns
    -------
    dict
        ``alpha`` (E,), ``alpha_cell`` (E,), ``beta`` (C,), ``beta_cell`` (C,).

    Examples
    --------
    >>> import numpy as np
    >>> from mosaic3d.polyhedra import from_points
    >>> tet = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    >>> a = angles(from_points([tet])[0])
    >>> np.degrees(a["alpha"]).round(4).tolist()[:2], np.degrees(a["beta"]).round(4).tolist()[:2]
    ([70.5288, 70.5288], [60.0, 60.0])
    """
    k = p.edge_darts
    n1, n2 = p.normals[p.corner_face[k]], p.normals[p.corner_face[p.rev[k]]]
    alpha = np.arccos(np.clip(-np.einsum("ij,ij->i", n1, n2), -1.0, 1.0))
    x = p.vertices
    a = x[p.corners]
    e1 = x[p.head] - a
    e2 = x[p.corners[p.prev]] - a
    cos = np.einsum("ij,ij->i", e1, e2) / (np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1))
    beta = np.arccos(np.clip(cos, -1.0, 1.0))
    return {"alpha": alpha, "alpha_cell": p.edge_cell, "beta": beta, "beta_cell": p.corner_cell}


def _cell_mean(values, cells, k):
    cnt = np.bincount(cells, minlength=k)
    return np.bincount(cells, values, minlength=k) / np.maximum(cnt, 1)


def describe(p: Polyhedra, *, descriptors: Iterable[str] | None = None, density: float = 1.0) -> dict:
    """A table of shape descriptors, one row per polyhedron (only those asked for are computed).

    Parameters
    ----------
    p : Polyhedra
    descriptors : iterable of str, optional
        Names from :data:`DESCRIPTORS` (default all); ``f`` and ``v`` are always included.
    density : float
        Mass per unit volume (mass = density × volume).

    Returns
    -------
    dict of str to (K,) ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from mosaic3d.polyhedra import from_points
    >>> prism = np.array([[1, 0, 0], [-.5, .866, 0], [-.5, -.866, 0],
    ...                   [1, 0, 1], [-.5, .866, 1], [-.5, -.866, 1]], float)
    >>> t = describe(from_points([prism])[0], descriptors=["S", "U", "H", "simple"])
    >>> [int(t[k][0]) for k in ("f", "v", "S", "U", "H", "poincare")], bool(t["simple"][0])
    ([5, 6, 5, 6, 9, 2], True)
    """
    want = set(check_descriptors(descriptors))
    k = len(p)
    t: dict = {"f": p.n_faces.copy(), "v": p.n_vertices.copy()}
    if "edges" in want:
        t["edges"] = p.n_edges.copy()
    if "simple" in want:
        deg = p.vertex_degree
        t["simple"] = np.logical_and.reduceat(deg == 3, p.vertex_offsets[:-1]) if k else np.zeros(0, bool)
    if want & {"alpha", "beta"}:
        ang = angles(p)
        if "alpha" in want:
            t["alpha"] = np.degrees(_cell_mean(ang["alpha"], ang["alpha_cell"], k))
        if "beta" in want:
            t["beta"] = np.degrees(_cell_mean(ang["beta"], ang["beta_cell"], k))
    mass = None
    if want & {"volume", "mass", "center", "extents", "S", "U", "H"}:
        from ._mass import mass_properties

        mass = mass_properties(p)
        vol, g, m2 = mass
        if "volume" in want:
            t["volume"] = vol
        if "mass" in want:
            t["mass"] = density * vol
        if "center" in want:
            t["cx"], t["cy"], t["cz"] = g.T
        if "extents" in want:
            lam = np.linalg.eigvalsh(m2 / np.where(vol > 0, vol, 1.0)[:, None, None])[:, ::-1]
            ext = 2 * np.sqrt(5 * np.clip(lam, 0, None))
            t["l1"], t["l2"], t["l3"] = ext.T
            inertia = density * (np.trace(m2, axis1=1, axis2=2)[:, None, None] * np.eye(3) - m2)
            mom = np.linalg.eigvalsh(inertia)
            t["I1"], t["I2"], t["I3"] = mom.T
    if want & {"S", "U", "H"}:
        from .equilibria import equilibria

        eq = equilibria(p, mass[1])
        for key in ("S", "U", "H"):
            if key in want:
                t[key] = eq[key]
        t["poincare"] = eq["poincare"]
    if want & {"Y1", "Y2"}:
        from .axes import min_volume_box

        box = min_volume_box(p)
        t["Y1"], t["Y2"] = box["Y1"], box["Y2"]
        t["box_a"], t["box_b"], t["box_c"] = box["lengths"].T
    if want & {"y1", "y2"}:
        from .axes import geological_axes

        geo = geological_axes(p)
        t["y1"], t["y2"] = geo["y1"], geo["y2"]
        t["a"], t["b"], t["c"] = geo["lengths"].T
    if "P" in want:
        from .axes import min_projected_area

        t["P"] = min_projected_area(p)
    if "class" in want:
        from .combinatorics import class_keys

        from .polyhedral_classes import class_codes

        t["class"] = class_keys(p)
        t["class_code"] = class_codes(t["class"])
    return t


_STRING_COLUMNS = ("class", "class_code")

#: bins of the real-valued descriptors in reports and fits: (low, high, width)
REAL_BINS = {"y1": (0.0, 1.0, 0.05), "y2": (0.0, 1.0, 0.05), "Y1": (0.0, 1.0, 0.05),
             "Y2": (0.0, 1.0, 0.05), "alpha": (0.0, 180.0, 5.0), "beta": (0.0, 180.0, 5.0)}


def binned(values, low, high, width) -> dict:
    """Counts in bins of ``width`` from ``low``, keyed by the bin's lower edge (``"0.05"``).

    Keys keep two decimals so that they never read back as integers (the report's
    integer histograms of f, v, S, U are keyed by int).

    >>> binned([0.01, 0.07, 0.99], 0.0, 1.0, 0.5)
    {'0.00': 2, '0.50': 1}
    """
    values = np.asarray(values, float)
    nb = int(round((high - low) / width))
    idx = np.clip(np.floor((values - low) / width).astype(int), 0, nb - 1)
    counts = np.bincount(idx, minlength=nb)
    return {f"{low + i * width:.2f}": int(c) for i, c in enumerate(counts)}


def descriptor_report(table: dict, *, angles_: dict | None = None, names=None, label: str = "",
                      params=None, timings=None, warnings=(), extra=None):
    """A polyhedral report: means, histograms and the ``fragments`` list of a descriptor table."""
    from globalchart.report import histogram, polyhedral_report

    k = len(table["f"])
    names = list(names) if names is not None else [f"fragment {i}" for i in range(k)]
    cols = [c for c in table if c not in _STRING_COLUMNS]
    frags = []
    for i in range(k):
        row = {"name": names[i]}
        for c in cols:
            val = table[c][i]
            row[c] = bool(val) if c == "simple" else (int(val) if np.issubdtype(np.asarray(table[c]).dtype,
                                                                                 np.integer) else float(val))
        for c in _STRING_COLUMNS:
            if c in table:
                row[c] = str(table[c][i])
        frags.append(row)
    means = descriptor_means(table)
    hist = {}
    for c in ("S", "U", "H"):
        if c in table:
            hist[c] = histogram(table[c])
    for c, (lo, hi, w) in REAL_BINS.items():
        if c in table:
            hist[c] = binned(table[c], lo, hi, w)
    ex = {"fragments": frags}
    if "class" in table:
        from .combinatorics import class_histogram

        ex["classes_f_le_8"] = class_histogram(table["class"], table["f"])
        ex["n_classes_f_le_8"] = len(ex["classes_f_le_8"])
        if "class_code" in table:
            from .polyhedral_classes import code_histogram

            # the SI histogram: counts per catalogue code "f.v.k", in catalogue order
            ex["class_codes_f_le_8"] = code_histogram(table["class_code"])
    if angles_ is not None:
        ex["angle_histograms"] = {"alpha": binned(np.degrees(angles_["alpha"]), 0, 180, 5),
                                  "beta": binned(np.degrees(angles_["beta"]), 0, 180, 5)}
        if len(angles_["alpha"]):
            means["alpha_all"] = float(np.degrees(angles_["alpha"]).mean())
            means["beta_all"] = float(np.degrees(angles_["beta"]).mean())
    if "poincare" in table and k:
        bad = int(np.sum(np.asarray(table["poincare"]) != 2))
        ex["poincare_failures"] = bad
        if bad:
            warnings = tuple(warnings) + (f"S + U − H ≠ 2 for {bad} fragment(s) (degenerate centre of "
                                          "mass on an edge or a face boundary)",)
    ex.update(extra or {})
    return polyhedral_report(table["f"], table["v"], descriptors=means, histograms=hist, label=label,
                             params=dict(params or {}), timings=dict(timings or {}),
                             warnings=tuple(warnings), extra=ex)


def descriptor_means(table: dict) -> dict:
    """The mean of every numeric column of a descriptor table (the report's ``descriptors`` block).

    Columns without a value (no fragment) are left out, not reported as 0. With ``alpha``,
    ``beta`` and ``edges`` in the table, ``alpha_all`` and ``beta_all`` are the means over
    every edge and every face corner of all fragments (a fragment has E edges and 2E corners),
    the same numbers :func:`descriptor_report` takes from :func:`angles`.

    >>> descriptor_means({"f": [6, 4], "v": [8, 4], "edges": [12, 6], "alpha": [90.0, 60.0],
    ...                   "beta": [90.0, 60.0], "class": ["a", "b"]})["alpha_all"]
    80.0
    """
    means = {}
    for c, values in table.items():
        if c in _STRING_COLUMNS or c == "cell":   # keys and a sample's cell indices have no mean
            continue
        arr = np.asarray(values, float).ravel()
        if arr.size:
            means[c] = float(arr.mean())
    if {"alpha", "beta", "edges"} <= set(table):
        e = np.asarray(table["edges"], float).ravel()
        if e.sum() > 0:
            means["alpha_all"] = float(np.asarray(table["alpha"], float) @ e / e.sum())
            means["beta_all"] = float(np.asarray(table["beta"], float) @ e / e.sum())
    return means


def sample_descriptors(cells, count: int, *, rng=None, descriptors: Iterable[str] = MEAN_DESCRIPTORS) -> dict:
    """Shape descriptors of a seeded sample of ``count`` cells (all of them when there are no more).

    The cheap way to give a model's report the descriptor means of ``mosaic descriptors``: the
    smallest box (Y1, Y2) costs ~0.5 ms a cut-model cell and ~6 ms a Voronoi cell, more than
    making the mosaic, so a report averages a uniform sample drawn without replacement.

    Parameters
    ----------
    cells : Cells
        Exact cells (:class:`mosaic3d.cells.Cells`), described as they are (no hull recomputed).
    count : int
        Sample size, ≥ 0.
    rng : int or numpy.random.Generator, optional
    descriptors : iterable of str
        Names from :data:`DESCRIPTORS` (default :data:`MEAN_DESCRIPTORS`).

    Returns
    -------
    dict of str to (k,) ndarray
        The :func:`describe` table of the k = min(count, K) sampled cells, rows in cell order,
        and ``cell``, their indices.

    Examples
    --------
    >>> from mosaic3d import cut_model
    >>> t = sample_descriptors(cut_model(10, rng=0), 5, rng=1, descriptors=["Y1"])
    >>> len(t["cell"]), sorted(t)
    (5, ['Y1', 'Y2', 'box_a', 'box_b', 'box_c', 'cell', 'f', 'v'])
    """
    from .polyhedra import from_cells

    names = check_descriptors(descriptors)
    if count < 0:
        raise MosaicValueError(f"the sample size must be ≥ 0; got {count}")
    n = cells.n_cells
    idx = (np.arange(n) if count >= n
           else np.sort(np.random.default_rng(rng).choice(n, count, replace=False)))
    table = describe(from_cells(cells.take(idx)), descriptors=names)
    table["cell"] = idx.astype(np.int64)
    return table
