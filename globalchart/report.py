"""The report record every arm produces (the contract of DESIGN.md).

A :class:`Report` is a frozen dataclass. Arms build one with
:func:`planar_report`, :func:`spherical_report` or :func:`polyhedral_report`,
which derive h̄, v_formula and the attractor and never divide by zero: a
mosaic without interior nodes or cells (2D) or interior fragments (3D) reports
zeros and a warning saying so, has no attractor, and charts leave it out
(:func:`empty_reason` tells such placeholder zeros from real means).
Arm-specific figures go to ``extra`` and are written at top level.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal, Mapping, Optional

from .errors import MosaicInputError, MosaicValueError

__all__ = [
    "Report",
    "planar_report",
    "spherical_report",
    "polyhedral_report",
    "histogram",
    "empty_reason",
    "read_report",
    "write_report",
]

Kind = Literal["planar", "spherical", "polyhedral"]
KINDS = ("planar", "spherical", "polyhedral")
MODES = ("geometric", "topological")


@dataclass(frozen=True)
class Report:
    """One analysis of one mosaic (or one ensemble), as DESIGN.md defines it.

    Means are over the interior; ``*_total`` count everything that was found.
    ``intervals`` maps a key (``"n_mean"``, ``"v_mean"``, ``"p"``, ``"f_mean"``)
    to a 95% interval ``[lo, hi]``; charts draw them as error bars.
    """

    kind: str
    mode: Optional[str] = None
    label: str = ""
    n_mean: Optional[float] = None
    v_mean: Optional[float] = None
    v_formula: Optional[float] = None
    p: Optional[float] = None
    h: Optional[float] = None
    n_nodes: Optional[int] = None
    n_cells: Optional[int] = None
    n_regular: Optional[int] = None
    n_irregular: Optional[int] = None
    n_cells_total: Optional[int] = None
    n_nodes_total: Optional[int] = None
    # spherical
    n_edges: Optional[int] = None
    mu: Optional[float] = None
    euler: Optional[int] = None
    # polyhedral
    f_mean: Optional[float] = None
    n_fragments: Optional[int] = None
    descriptors: Optional[dict] = None
    # DEM
    pattern: Optional[str] = None
    histograms: dict = field(default_factory=dict)
    intervals: dict = field(default_factory=dict)
    attractor: Optional[dict] = None
    params: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    warnings: tuple = ()
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise MosaicValueError(f"report kind must be one of {KINDS}; got {self.kind!r}")
        if self.mode is not None and self.mode not in MODES:
            raise MosaicValueError(f"report mode must be one of {MODES}; got {self.mode!r}")
        object.__setattr__(self, "warnings", tuple(self.warnings))
        if self.attractor is None:
            from .attractors import attractor

            try:
                object.__setattr__(self, "attractor", attractor(self))
            except MosaicValueError:
                pass  # nothing to place (an empty mosaic): leave it unset

    # -- serialization -------------------------------------------------
    def to_dict(self) -> dict:
        """A JSON-ready dict: set fields and ``extra`` at top level, ``None`` fields left out."""
        out: dict[str, Any] = {}
        for f in fields(self):
            if f.name == "extra":
                continue
            value = getattr(self, f.name)
            if value is None:
                continue
            out[f.name] = _plain(value)
        for key, value in self.extra.items():
            if key in out:
                raise MosaicValueError(f"extra key {key!r} collides with a report field")
            out[key] = _plain(value)
        return out

    @classmethod
    def from_dict(cls, data: Mapping) -> "Report":
        """Inverse of :meth:`to_dict`; unknown keys land in ``extra``."""
        if not isinstance(data, Mapping) or "kind" not in data:
            raise MosaicInputError("a report must be a JSON object with a 'kind' key")
        names = {f.name for f in fields(cls)} - {"extra"}
        known = {k: v for k, v in data.items() if k in names}
        extra = {k: v for k, v in data.items() if k not in names}
        try:
            if "warnings" in known:
                known["warnings"] = tuple(known["warnings"])
            if "histograms" in known:
                known["histograms"] = {name: {_key(k): int(c) for k, c in h.items()}
                                       for name, h in known["histograms"].items()}
            for key in ("n_mean", "v_mean", "v_formula", "p", "h", "f_mean", "mu"):
                if known.get(key) is not None:
                    known[key] = float(known[key])
            return cls(**known, extra=extra)
        except MosaicValueError as exc:
            raise MosaicInputError(f"not a valid report: {exc}") from None
        except (TypeError, ValueError, AttributeError) as exc:
            raise MosaicInputError(f"not a valid report: {type(exc).__name__}: {exc}") from None

    def to_json(self, *, indent: int = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, sort_keys=False, allow_nan=False) + "\n"

    @classmethod
    def from_json(cls, text: str) -> "Report":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise MosaicInputError(f"not a JSON report: {exc.msg} at line {exc.lineno}") from None
        return cls.from_dict(data)

    def replace(self, **changes) -> "Report":
        return replace(self, **changes)


def _key(k):
    try:
        return int(k)
    except (TypeError, ValueError):
        return k


def _plain(value):
    """Turn numpy scalars/arrays and tuples into JSON-ready Python objects."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):
        return _plain(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        raise MosaicValueError("a report cannot hold inf or nan; report zeros and a warning instead")
    return value


def histogram(values) -> dict:
    """Counts of integer values as ``{value: count}``, sorted by value.

    >>> histogram([3, 3, 4, 6])
    {3: 2, 4: 1, 6: 1}
    """
    import numpy as np

    arr = np.asarray(values).astype(np.int64).ravel()
    if arr.size == 0:
        return {}
    ks, counts = np.unique(arr, return_counts=True)
    return {int(k): int(c) for k, c in zip(ks, counts)}


def _mean(values, what: str, warnings: list) -> float:
    import numpy as np

    arr = np.asarray(values, dtype=float).ravel()
    if arr.size == 0:
        warnings.append(f"no interior {what}: their mean is reported as 0")
        return 0.0
    return float(arr.mean())


def planar_report(node_degrees, node_regular, cell_degrees, *, mode: str, n_nodes_total=None,
                  n_cells_total=None, mu: Optional[float] = None, kind: str = "planar",
                  **fields_) -> Report:
    """Build a planar (or, with ``mu``, spherical) report from interior degrees.

    Parameters
    ----------
    node_degrees : (N,) array_like of int
        Nodal degree n (corners) of every interior node.
    node_regular : (N,) array_like of bool
        Whether each interior node is regular.
    cell_degrees : (M,) array_like of int
        Cell degree v (corners) of every interior cell.
    mode : {"geometric", "topological"}
    mu : float, optional
        Harmonic angle excess; when given, ``v_formula`` uses the spherical formula.
    **fields_
        Any other :class:`Report` field (``params``, ``timings``, ``label``, ...).

    Examples
    --------
    >>> r = planar_report([3, 3], [True, True], [6], mode="topological")
    >>> r.n_mean, r.v_mean, r.p, r.v_formula, r.attractor["name"]
    (3.0, 6.0, 1.0, 6.0, 'voronoi')
    """
    import numpy as np

    from . import formulas

    warnings = list(fields_.pop("warnings", ()))
    nd = np.asarray(node_degrees, dtype=np.int64).ravel()
    reg = np.asarray(node_regular, dtype=bool).ravel()
    cd = np.asarray(cell_degrees, dtype=np.int64).ravel()
    if nd.shape != reg.shape:
        raise MosaicValueError(f"node_degrees and node_regular differ in length: {nd.size} vs {reg.size}")
    n_mean = _mean(nd, "nodes", warnings)
    v_mean = _mean(cd, "cells", warnings)
    p = float(reg.mean()) if reg.size else 0.0
    v_formula = 0.0
    if nd.size:
        try:
            v_formula = (formulas.v_planar(n_mean, p) if mu is None
                         else formulas.v_spherical(n_mean, p, mu))
        except MosaicValueError as exc:
            warnings.append(f"v_formula has no value here ({exc}); reported as 0")
    h = formulas.harmonic_degree(n_mean, v_mean) if n_mean + v_mean > 0 else 0.0
    hist = dict(fields_.pop("histograms", {}))
    hist.setdefault("n", histogram(nd))
    hist.setdefault("v", histogram(cd))
    return Report(
        kind=kind, mode=mode, n_mean=n_mean, v_mean=v_mean, v_formula=float(v_formula), p=p, h=float(h),
        n_nodes=int(nd.size), n_cells=int(cd.size), n_regular=int(reg.sum()),
        n_irregular=int((~reg).sum()),
        n_nodes_total=int(nd.size if n_nodes_total is None else n_nodes_total),
        n_cells_total=int(cd.size if n_cells_total is None else n_cells_total),
        mu=None if mu is None else float(mu), histograms=hist, warnings=tuple(warnings), **fields_,
    )


def spherical_report(node_degrees, node_regular, cell_degrees, *, mu: float, n_edges: int,
                     euler: int, mode: str = "topological", **fields_) -> Report:
    """A spherical report: :func:`planar_report` with μ̄, edges and V − E + F.

    >>> r = spherical_report([3]*8, [True]*8, [4]*6, mu=4/14, n_edges=12, euler=2)
    >>> round(r.v_formula, 12), r.euler
    (4.0, 2)
    """
    return planar_report(node_degrees, node_regular, cell_degrees, mode=mode, mu=mu, kind="spherical",
                         n_edges=int(n_edges), euler=int(euler), **fields_)


def polyhedral_report(face_counts, vertex_counts, **fields_) -> Report:
    """A 3D report from the faces f and vertices v of each (interior) fragment.

    >>> r = polyhedral_report([6, 6], [8, 8])
    >>> r.f_mean, r.v_mean, r.attractor["name"]
    (6.0, 8.0, 'primitive')
    """
    import numpy as np

    warnings = list(fields_.pop("warnings", ()))
    fc = np.asarray(face_counts, dtype=np.int64).ravel()
    vc = np.asarray(vertex_counts, dtype=np.int64).ravel()
    if fc.shape != vc.shape:
        raise MosaicValueError(f"face_counts and vertex_counts differ in length: {fc.size} vs {vc.size}")
    hist = dict(fields_.pop("histograms", {}))
    hist.setdefault("f", histogram(fc))
    hist.setdefault("v", histogram(vc))
    if not fc.size:  # the 2D rule: zeros, said so, and no attractor (empty_reason)
        warnings.append(f"no interior fragments: {EMPTY_3D}")
    return Report(kind="polyhedral", f_mean=float(fc.mean()) if fc.size else 0.0,
                  v_mean=float(vc.mean()) if vc.size else 0.0, n_fragments=int(fc.size),
                  histograms=hist, warnings=tuple(warnings), **fields_)


#: what a 3D report without fragments says about its means
EMPTY_3D = ("f_mean and v_mean are reported as 0, the placeholders of an empty mean (not a point of the "
            "Euler plane: charts leave the report out)")


def empty_reason(report) -> Optional[str]:
    """Why a report's means are placeholder zeros — no interior node, cell or fragment — or None.

    Such a report (or a dict with its keys) has no attractor and no point on a chart.

    Examples
    --------
    >>> empty_reason(polyhedral_report([], []))
    'no interior fragments'
    >>> empty_reason(planar_report([4], [True], [], mode="geometric"))
    'no interior cells'
    >>> empty_reason(polyhedral_report([6], [8])) is None
    True
    """
    get = report.get if isinstance(report, Mapping) else lambda k, d=None: getattr(report, k, d)
    if get("kind") == "polyhedral":
        # DEM 3D reports count fragments but give no f̄, v̄: nothing placeholder about them
        if get("f_mean") is not None and get("n_fragments") == 0:
            return "no interior fragments"
        return None
    if get("n_nodes") == 0 and get("n_cells") == 0:
        return "no interior nodes or cells"
    if get("n_nodes") == 0:
        return "no interior nodes"
    if get("n_cells") == 0:
        return "no interior cells"
    return None


def read_report(path) -> Report:
    """Read a report JSON file; a bad file raises :class:`MosaicInputError` naming it."""
    from pathlib import Path

    from ._io import MAX_TABLE_BYTES, read_text_bounded

    path = Path(path)
    try:
        text = read_text_bounded(path, max_bytes=MAX_TABLE_BYTES, what="report")
    except OSError as exc:
        raise MosaicInputError(f"cannot read report {path}: {exc.strerror or exc}") from None
    try:
        return Report.from_json(text)
    except MosaicInputError as exc:
        raise MosaicInputError(f"{path}: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise MosaicInputError(f"{path}: not a valid report ({exc})") from None


def write_report(report: Report, path) -> None:
    """Write a report as JSON to ``path`` atomically, or to stdout when ``path`` is ``"-"``."""
    import sys

    from ._io import atomic_write_text

    text = report.to_json()
    if str(path) == "-":
        sys.stdout.write(text)
        return
    atomic_write_text(path, text)
