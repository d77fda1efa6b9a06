"""A measured planar mosaic: per-node and per-cell tables, the report, the CSV tables.

Every 2D source (crack photos, traced maps, polygon maps, DEM crack patterns,
sections of 3D mosaics) ends in :func:`from_wedges`, so the DESIGN.md
definitions (corners, n, v, p, interior) are applied in exactly one place.
Geometry is (x, y); image sources say in their docs how rows and columns map to it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from globalchart._checks import check_bootstrap
from globalchart.errors import MosaicValueError
from globalchart.report import Report, planar_report

from .corners import DEFAULT_STRAIGHT_TOL, classify_nodes, corner_mask, wedges

__all__ = ["PlanarMosaic", "from_wedges", "bootstrap_intervals"]


@dataclass(frozen=True)
class PlanarMosaic:
    """Per-node and per-cell tables of a planar mosaic (dicts of equal-length 1-D arrays).

    ``nodes`` has ``x, y, kind, n, regular, is_node, frame, n_branches``;
    ``cells`` has ``v, frame`` plus whatever the source adds (``area``,
    ``perimeter``, ``cx``, ``cy`` ...). Interior means ``frame`` is False.
    """

    nodes: dict
    cells: dict
    mode: str
    straight_tol: float
    params: dict = field(default_factory=dict)

    @property
    def interior_nodes(self) -> np.ndarray:
        return self.nodes["is_node"] & ~self.nodes["frame"]

    @property
    def interior_cells(self) -> np.ndarray:
        return ~self.cells["frame"]

    def counts(self) -> dict:
        """How many of each node kind (interior), frame nodes and frame cells there are."""
        kinds = self.nodes["kind"]
        inner = ~self.nodes["frame"]
        out = {f"{k}_nodes": int(np.sum((kinds == k) & inner)) for k in ("X", "Y", "T", "R", "I", "K")}
        out["frame_nodes"] = int(np.sum(self.nodes["frame"] & self.nodes["is_node"]))
        out["frame_cells"] = int(np.sum(self.cells["frame"]))
        return out

    def report(self, *, bootstrap: int = 0, rng=None, **fields) -> Report:
        """The planar report over the interior; ``bootstrap`` resamples for 95% intervals."""
        inn, inc = self.interior_nodes, self.interior_cells
        nd, reg, cv = self.nodes["n"][inn], self.nodes["regular"][inn], self.cells["v"][inc]
        params = {"mode": self.mode, "straight_tol": self.straight_tol, **self.params,
                  **fields.pop("params", {})}
        extra = {"node_counts": self.counts(), **fields.pop("extra", {})}
        if "area" in self.cells:
            extra.setdefault("cell_areas", np.sort(self.cells["area"][inc]).tolist())
            extra.setdefault("map_area", float(np.sum(self.cells["area"])))   # frame cells too
        intervals = dict(fields.pop("intervals", {}))
        if bootstrap:
            intervals.update(bootstrap_intervals(nd, reg, cv, n_boot=bootstrap, rng=rng))
            params["bootstrap"] = bootstrap
        return planar_report(nd, reg, cv, mode=self.mode,
                             n_nodes_total=int(self.nodes["is_node"].sum()),
                             n_cells_total=int(self.cells["v"].size), params=params, extra=extra,
                             intervals=intervals, **fields)

    def write_tables(self, folder) -> list[Path]:
        """Write ``nodes.csv`` and ``cells.csv`` into ``folder`` (created if missing), atomically."""
        return write_tables(folder, {"nodes": self.nodes, "cells": self.cells})


def write_tables(folder, tables: dict) -> list[Path]:
    """Write each ``{name: table}`` as ``folder/name.csv`` (folder created if missing), atomically."""
    from globalchart._io import atomic_write_text

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, table in tables.items():
        path = folder / f"{name}.csv"
        atomic_write_text(path, _csv(table))
        paths.append(path)
    return paths


def _csv(table: dict) -> str:
    keys = list(table)
    cols = [np.asarray(table[k]) for k in keys]
    lines = [",".join(keys)]
    for row in zip(*cols):
        lines.append(",".join(_fmt(x) for x in row))
    return "\n".join(lines) + "\n"


def _fmt(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "1" if x else "0"
    if isinstance(x, (float, np.floating)):
        return repr(float(x))  # round-trips: UTM metres keep their millimetres
    return str(x)


def from_wedges(node_xy, branch_node, branch_angle, branch_cell_ccw, *, n_cells: int,
                node_frame=None, cell_frame=None, cell_columns=None, mode: str = "geometric",
                straight_tol: float = DEFAULT_STRAIGHT_TOL, params=None) -> PlanarMosaic:
    """Build a :class:`PlanarMosaic` from branch directions at nodes and the cells beside them.

    Parameters
    ----------
    node_xy : (N, 2) array_like of float
        Node positions.
    branch_node : (B,) array_like of int
        Node of each branch end.
    branch_angle : (B,) array_like of float
        Direction (radians, counter-clockwise from +x) of that branch leaving its node,
        fitted over a short distance from the node.
    branch_cell_ccw : (B,) array_like of int
        The cell lying counter-clockwise of the branch at that node, i.e. in the
        wedge from this branch to the next one counter-clockwise; -1 for none
        (outside the mapped area).
    n_cells : int
    node_frame, cell_frame : (N,), (n_cells,) array_like of bool, optional
        Frame flags (excluded from the means, counted).
    cell_columns : dict of (n_cells,) arrays, optional
        Extra per-cell columns (area, perimeter, centroid ...).

    Examples
    --------
    A T junction: a crack ending on a straight one. The cell on the straight
    side (cell 2, between the branches at 180° and 0°) has no corner there.

    >>> import numpy as np
    >>> m = from_wedges([(0, 0)], [0, 0, 0], np.radians([0, 90, 180]), [0, 1, 2], n_cells=3)
    >>> m.nodes["kind"].tolist(), m.nodes["n"].tolist(), m.cells["v"].tolist()
    (['T'], [2], [1, 1, 0])
    """
    xy = np.asarray(node_xy, dtype=float).reshape(-1, 2)
    n_nodes = xy.shape[0]
    bn = np.asarray(branch_node, dtype=np.int64).ravel()
    bc = np.asarray(branch_cell_ccw, dtype=np.int64).ravel()
    if bc.shape != bn.shape:
        raise MosaicValueError(f"branch_cell_ccw has {bc.size} entries for {bn.size} branches")
    first, _, angle, wnode = wedges(bn, branch_angle, n_nodes)
    wcell = bc[first]
    is_corner = corner_mask(angle, straight_tol=straight_tol, mode=mode)
    n_wedges = np.bincount(wnode, minlength=n_nodes)
    # A wedge that is a corner counts for the node only at a junction (3+ wedges).
    junction = n_wedges[wnode] >= 3
    counted = is_corner & junction
    n_corners = np.bincount(wnode, weights=counted, minlength=n_nodes).astype(np.int64)
    kind, n, regular, is_node = classify_nodes(n_wedges, n_corners)
    n = np.where(is_node, n, 0)
    inside = wcell >= 0
    if np.any(wcell >= n_cells):
        raise MosaicValueError(f"branch_cell_ccw refers to cell {wcell.max()} of {n_cells}")
    v = np.bincount(wcell[inside & counted], minlength=n_cells).astype(np.int64)
    node_frame = np.zeros(n_nodes, bool) if node_frame is None else np.asarray(node_frame, bool)
    # A junction whose wedge opens onto "no cell" touches the outside: it is a frame node.
    outside_wedge = np.bincount(wnode[~inside], minlength=n_nodes) > 0
    nodes = {"x": xy[:, 0], "y": xy[:, 1], "kind": kind, "n": n, "regular": regular, "is_node": is_node,
             "frame": node_frame | outside_wedge, "n_branches": n_wedges}
    cells = {"v": v, "frame": np.zeros(n_cells, bool) if cell_frame is None else np.asarray(cell_frame, bool)}
    for key, col in (cell_columns or {}).items():
        cells[key] = np.asarray(col)
    return PlanarMosaic(nodes=nodes, cells=cells, mode=mode, straight_tol=float(straight_tol),
                        params=dict(params or {}))


def bootstrap_intervals(node_degrees, node_regular, cell_degrees, *, n_boot: int = 1000, rng=None,
                        level: float = 0.95) -> dict:
    """Percentile bootstrap intervals of n̄, v̄ and p (nodes and cells resampled independently).

    >>> iv = bootstrap_intervals([3, 3, 3, 2], [1, 1, 1, 0], [6, 5, 7], n_boot=200, rng=0)
    >>> iv["n_mean"][0] <= 2.75 <= iv["n_mean"][1]
    True
    """
    n_boot = check_bootstrap(n_boot, "n_boot")
    gen = np.random.default_rng(rng)
    nd = np.asarray(node_degrees, dtype=float)
    reg = np.asarray(node_regular, dtype=float)
    cd = np.asarray(cell_degrees, dtype=float)
    lo, hi = 100 * (1 - level) / 2, 100 * (1 + level) / 2
    out = {}
    if nd.size:
        idx = gen.integers(0, nd.size, size=(n_boot, nd.size))
        out["n_mean"] = np.percentile(nd[idx].mean(axis=1), [lo, hi]).tolist()
        out["p"] = np.percentile(reg[idx].mean(axis=1), [lo, hi]).tolist()
    if cd.size:
        idx = gen.integers(0, cd.size, size=(n_boot, cd.size))
        out["v_mean"] = np.percentile(cd[idx].mean(axis=1), [lo, hi]).tolist()
    return out
