"""Fit the cut and break models to field data through the three sampling biases (m0, σ0, A0).

The paper (Methods; SI 5.2.2) compares the density histograms of the seven field
descriptors m, f, v, y1, y2, S, U with the model's after the biases, and picks
(m0, σ0, A0) minimizing the *largest* deviation over all histograms. Here the
deviation of one histogram is 1 − R², R² = 1 − Σ(h_field − h_model)² / Σ(h_field − h̄_field)²
over its bins, so the fit maximizes the smallest R² (``r2_min``; the paper's
"R²_max ≥ 0.95" means every histogram reaches that); grid points with the same
smallest R² are ranked by the next smallest, and so on.

Binning (:data:`BINS`): unit bins for the counts f, v, S, U; width 0.1 for the
axis ratios y1, y2 on [0, 1]; mass as log10(m / median m) in bins of 0.2 decades
on [−3, 1.2] (field masses are in grams and model masses relative to the parent,
so the shapes of the distributions are compared). Values outside a range fall in
its first or last bin.

The model side is prepared once (:func:`prepare_model`): masses, y1, y2, and for
every σ0 and A0 of the grids the S, U (95% of K jittered centres) and the f, v seen;
the grid search is then cheap.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from globalchart.errors import MosaicInputError, MosaicValueError

from .polyhedra import Polyhedra

__all__ = ["FIELD_COLUMNS", "BINS", "read_field_csv", "density_histogram", "r_squared", "ModelSample",
           "prepare_model", "fit_model", "FitResult", "synthetic_field", "model_polyhedra"]

FIELD_COLUMNS = ("m", "f", "v", "y1", "y2", "S", "U")
BINS = {
    "m": np.round(np.arange(-3.0, 1.2001, 0.2), 10),
    "f": np.arange(3.5, 30.5),
    "v": np.arange(3.5, 40.5),
    "S": np.arange(0.5, 20.5),
    "U": np.arange(0.5, 30.5),
    "y1": np.linspace(0.0, 1.0, 11),
    "y2": np.linspace(0.0, 1.0, 11),
}
_INTEGER = ("f", "v", "S", "U")
_MIN_MODEL = 20  # fewer selected model fragments than this: no fit at that m0


def read_field_csv(path) -> dict:
    """Field measurements: a CSV with any of the columns m, f, v, y1, y2, S, U (one row per fragment).

    Every present column must be filled on every row: m > 0; f, v ≥ 4 and S, U ≥ 1
    integers, f and v those of a polyhedron (v ≤ 2f − 4, f ≤ 2v − 4); 0 < y1 ≤ y2 ≤ 1. Column
    names are read regardless of case. Errors name the file, row and column.
    """
    import io

    from globalchart._io import MAX_TABLE_BYTES, read_text_bounded

    path = Path(path)
    text = read_text_bounded(path, max_bytes=MAX_TABLE_BYTES, what="field data")
    rows = [r for r in csv.reader(io.StringIO(text, newline="")) if any(c.strip() for c in r)]
    if not rows:
        raise MosaicInputError(f"{path}: empty; expected a header with some of {', '.join(FIELD_COLUMNS)}")
    canon = {c.casefold(): c for c in FIELD_COLUMNS}
    header = [canon.get(h.strip().casefold(), h.strip()) for h in rows[0]]   # M, F, V as m, f, v
    for h in header:
        if h not in FIELD_COLUMNS:
            sep = " (the file seems to separate its columns with ';': use ',')" if ";" in h else ""
            raise MosaicInputError(f"{path}: unknown column {h!r}; field data columns are "
                                   f"{', '.join(FIELD_COLUMNS)} (any subset){sep}")
    if len(set(header)) != len(header):
        raise MosaicInputError(f"{path}: a column appears twice in the header")
    if len(rows) < 2:
        raise MosaicInputError(f"{path}: no data rows after the header")
    out = {h: np.empty(len(rows) - 1) for h in header}
    for i, row in enumerate(rows[1:]):
        line = i + 2
        if len(row) != len(header):
            raise MosaicInputError(f"{path} row {line}: expected {len(header)} values, got {len(row)}")
        for h, cell in zip(header, row):
            cell = cell.strip()
            if not cell:
                raise MosaicInputError(f"{path} row {line}: missing value in column {h}")
            try:
                val = float(cell)
            except ValueError:
                raise MosaicInputError(f"{path} row {line}: column {h} must be a number; got {cell!r}") from None
            _check_value(path, line, h, val)
            out[h][i] = val
        if "y1" in out and "y2" in out and out["y1"][i] > out["y2"][i]:
            raise MosaicInputError(f"{path} row {line}: y1 = {out['y1'][i]:g} > y2 = {out['y2'][i]:g}, but y1 = c/a "
                                   "≤ b/a = y2 for the axes a ≥ b ≥ c (columns swapped?)")
        if "f" in out and "v" in out:
            f, v = out["f"][i], out["v"][i]
            # every convex polyhedron has f ≤ 2v − 4 and v ≤ 2f − 4 (simple ones and their duals at equality)
            if v > 2 * f - 4 or f > 2 * v - 4:
                raise MosaicInputError(f"{path} row {line}: f = {f:g}, v = {v:g} is no polyhedron "
                                       "(every convex polyhedron has v ≤ 2f − 4 and f ≤ 2v − 4)")
    return {h: (v.astype(np.int64) if h in _INTEGER else v) for h, v in out.items()}


def _check_value(path, line, h, val):
    bad = None
    if not np.isfinite(val):
        bad = "is not finite"
    elif h == "m" and val <= 0:
        bad = "must be positive"
    elif h in _INTEGER and (val != int(val) or val < (4 if h in ("f", "v") else 1)):
        bad = f"must be an integer ≥ {4 if h in ('f', 'v') else 1}"
    elif h in ("y1", "y2") and not 0 < val <= 1:
        bad = "must be in (0, 1]"
    if bad:
        raise MosaicInputError(f"{path} row {line}: column {h} {bad}; got {val:g}")


def _transform(name, values):
    values = np.asarray(values, float)
    if name == "m":
        return np.log10(values / np.median(values))
    return values


def density_histogram(name: str, values) -> np.ndarray:
    """Normalized histogram of one descriptor in the bins of :data:`BINS` (sums to 1).

    >>> density_histogram("f", [4, 6, 6, 8])[:5].tolist()
    [0.25, 0.0, 0.5, 0.0, 0.25]
    """
    edges = BINS[name]
    x = np.clip(_transform(name, values), edges[0], np.nextafter(edges[-1], -np.inf))
    h = np.histogram(x, bins=edges)[0].astype(float)
    return h / max(h.sum(), 1.0)


def r_squared(field_h, model_h) -> float:
    """R² of a model histogram against a field histogram (1 is a perfect match).

    >>> r_squared([0.5, 0.3, 0.2], [0.5, 0.3, 0.2])
    1.0
    """
    f, m = np.asarray(field_h, float), np.asarray(model_h, float)
    ss = float(((f - f.mean()) ** 2).sum())
    return 1.0 - float(((f - m) ** 2).sum()) / ss if ss > 0 else 0.0


@dataclass
class ModelSample:
    """A model's fragments with their biased descriptors precomputed on a (σ0, A0) grid."""

    name: str
    mass: np.ndarray                      # relative to the parent
    y1: np.ndarray
    y2: np.ndarray
    f: dict = field(default_factory=dict)  # A0 -> (K,)
    v: dict = field(default_factory=dict)
    S: dict = field(default_factory=dict)  # σ0 -> (K,)
    U: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)

    def values(self, name, m0, sigma0, A0):
        sel = self.mass > m0
        col = {"m": self.mass, "y1": self.y1, "y2": self.y2, "f": self.f.get(A0), "v": self.v.get(A0),
               "S": self.S.get(sigma0), "U": self.U.get(sigma0)}[name]
        return col[sel]


def model_polyhedra(model: str, *, n_planes: int = 50, realizations: int = 1, generations: int = 6,
                    rng=None) -> Polyhedra:
    """Interior fragments of the cut or break model (issue 5's engine) as :class:`Polyhedra`."""
    from . import break_model, concat_cells, cut_model
    from .polyhedra import from_cells

    if model not in ("cut", "break"):
        raise MosaicValueError(f"model must be 'cut' or 'break'; got {model!r}")
    rng = np.random.default_rng(rng)
    parts = [cut_model(n_planes, rng=rng) if model == "cut"
             else break_model(n_planes, generations=generations, rng=rng) for _ in range(realizations)]
    return from_cells(concat_cells(parts))


def prepare_model(p: Polyhedra, *, name: str = "model", sigma0_grid=(0.0, 0.02, 0.05, 0.1),
                  A0_grid=(0.0, 0.05, 0.1, 0.2), trials: int = 100, threshold: float = 0.95,
                  parent: float = 1.0, rng=None, progress=None) -> ModelSample:
    """Everything the fit needs from a model's fragments (see the module docstring)."""
    from ._mass import face_areas, mass_properties
    from .axes import geological_axes, min_projected_area
    from .biases import collapse_small_faces
    from .equilibria import jittered_equilibria

    rng = np.random.default_rng(rng)
    vol, g, _ = mass_properties(p)
    geo = geological_axes(p)
    areas = face_areas(p)
    P = min_projected_area(p, areas)
    s = ModelSample(name, vol / parent, geo["y1"], geo["y2"],
                    params={"trials": trials, "threshold": threshold, "sigma0_grid": list(sigma0_grid),
                            "A0_grid": list(A0_grid), "n_model_fragments": len(p)})
    for a0 in A0_grid:
        seen = collapse_small_faces(p, a0, areas=areas, P=P)
        s.f[float(a0)], s.v[float(a0)] = seen["f"], seen["v"]
    grid = list(sigma0_grid) if progress is None else progress(list(sigma0_grid))
    for sig in grid:
        eq = jittered_equilibria(p, sig, trials=trials, threshold=threshold, centers=g, axes=geo["axes"],
                                 lengths=geo["lengths"], rng=rng)
        s.S[float(sig)], s.U[float(sig)] = eq["S"], eq["U"]
    return s


@dataclass
class FitResult:
    model: str
    params: dict          # best m0, sigma0, A0
    r2: dict              # descriptor -> R² at the best parameters
    r2_min: float
    n_selected: int
    field_hist: dict
    model_hist: dict
    grid: list            # [m0, sigma0, A0, r2_min] for every grid point

    def to_dict(self) -> dict:
        return {"model": self.model, "params": self.params, "r2": self.r2, "r2_min": self.r2_min,
                "n_selected": self.n_selected,
                "histograms": {k: {"bins": BINS[k].tolist(), "field": self.field_hist[k].tolist(),
                                   "model": self.model_hist[k].tolist()} for k in self.field_hist}}


def fit_model(field_data: dict, sample: ModelSample, *, m0_grid=None) -> FitResult:
    """Grid search of (m0, σ0, A0) maximizing the smallest R² over the field's histograms."""
    names = [c for c in FIELD_COLUMNS if c in field_data]
    if not names:
        raise MosaicValueError("field data has none of the columns " + ", ".join(FIELD_COLUMNS))
    m0_grid = np.geomspace(1e-6, 1e-2, 17) if m0_grid is None else np.asarray(m0_grid, float)
    fh = {c: density_histogram(c, field_data[c]) for c in names}
    sigmas = sorted(sample.S) if {"S", "U"} & set(names) else [min(sample.S)]
    a0s = sorted(sample.f) if {"f", "v"} & set(names) else [min(sample.f)]
    best, grid = None, []
    for m0 in m0_grid:
        sel = sample.mass > m0
        if sel.sum() < _MIN_MODEL:
            continue
        base = {c: r_squared(fh[c], density_histogram(c, sample.values(c, m0, 0, 0)))
                for c in names if c in ("m", "y1", "y2")}
        for sig in sigmas:
            su = {c: r_squared(fh[c], density_histogram(c, sample.values(c, m0, sig, 0)))
                  for c in names if c in ("S", "U")}
            for a0 in a0s:
                fv = {c: r_squared(fh[c], density_histogram(c, sample.values(c, m0, 0, a0)))
                      for c in names if c in ("f", "v")}
                r2 = {**base, **su, **fv}
                key = tuple(sorted(r2.values()))  # maximin; ties go to the next-worst histogram
                grid.append([float(m0), float(sig), float(a0), key[0]])
                if best is None or key > best[0]:
                    best = (key, float(m0), float(sig), float(a0), r2, int(sel.sum()))
    if best is None:
        raise MosaicValueError(f"every m0 of the grid leaves fewer than {_MIN_MODEL} model fragments; "
                               "lower m0 or use more planes/realizations")
    key, m0, sig, a0, r2, n = best
    worst = key[0]
    mh = {c: density_histogram(c, sample.values(c, m0, sig, a0)) for c in names}
    return FitResult(sample.name, {"m0": m0, "sigma0": sig, "A0": a0}, {c: float(r2[c]) for c in names},
                     float(worst), n, fh, mh, grid)


def synthetic_field(sample: ModelSample, *, m0: float, sigma0: float, A0: float, n: int,
                    columns=FIELD_COLUMNS, rng=None) -> dict:
    """Field data drawn from a prepared model with known biases (for tests and the demo)."""
    rng = np.random.default_rng(rng)
    sel = np.flatnonzero(sample.mass > m0)
    if sel.size == 0:
        raise MosaicValueError(f"no model fragment is heavier than m0 = {m0:g}")
    pick = rng.choice(sel, size=n, replace=sel.size < n)
    full = {"m": sample.mass, "y1": sample.y1, "y2": sample.y2, "f": sample.f[float(A0)],
            "v": sample.v[float(A0)], "S": sample.S[float(sigma0)], "U": sample.U[float(sigma0)]}
    return {c: full[c][pick] for c in columns}
