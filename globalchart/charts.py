"""The charts of the paper: the 2D symbolic plane, the 3D symbolic plane, the Euler plane.

Each ``draw_*`` function draws the chart's fixed content (domain, bounds,
attractors, reference mosaics) on a matplotlib ``Axes``; :func:`place_reports`
adds reports with error bars; :func:`chart_figure` picks the panels the
reports need and :func:`save_chart` writes PNG or SVG by suffix, atomically.

A report whose means are the placeholder zeros of an empty mosaic (no interior
node, cell or fragment: :func:`globalchart.report.empty_reason`) is left out,
never drawn at (0, 0); :func:`chart_figure` says so with a :class:`ChartWarning`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .errors import MosaicValueError
from .reference import ATTRACTORS_3D, NATURAL_2D, PATTERNS_2D, TABLE_3D

__all__ = ["draw_symbolic_2d", "draw_symbolic_3d", "draw_euler", "place_reports", "chart_figure",
           "save_chart", "panels_for", "ChartWarning"]


class ChartWarning(UserWarning):
    """A report given to a chart that has nothing to place (an empty mosaic's placeholder means)."""

_REPORT_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
                   "#17becf", "#bcbd22", "#7f7f7f")


def _domain_2d_outline() -> np.ndarray:
    """Outline of the admissible 2D domain, counter-clockwise, as (k, 2) points [n̄, v̄]."""
    n1 = np.linspace(3, 6, 200)          # p = 1 from the Voronoi peak down to the triangles
    n0 = np.linspace(3, 2, 100)          # p = 0 from [3, 3] up to [2, 4]
    top = np.column_stack([n1, 2 * n1 / (n1 - 2)])
    bottom = np.array([[6, 3], [3, 3]])
    left = np.column_stack([n0, 2 * n0 / (n0 - 1)])
    return np.vstack([[[2, 4]], [[3, 6]], top, bottom, left])


def draw_symbolic_2d(ax, *, labels: bool = True) -> None:
    """The 2D global chart: admissible domain, p = 0 and p = 1, attractors, patterns 1–12."""
    outline = _domain_2d_outline()
    ax.fill(outline[:, 0], outline[:, 1], color="#e8eef7", zorder=0, label="admissible domain")
    n1 = np.linspace(2.4, 7.0, 300)
    n0 = np.linspace(1.7, 7.0, 300)
    ax.plot(n1, 2 * n1 / (n1 - 2), color="#1f3b73", lw=1.2, label="p = 1")
    ax.plot(n0, 2 * n0 / (n0 - 1), color="#1f3b73", lw=1.2, ls=":", label="p = 0")
    ax.plot([2, 3], [4, 6], color="#1f3b73", lw=0.6, ls="--")
    ax.axhline(4, color="#b8860b", lw=1.5, ls="--", label="Platonic attractor v̄ = 4")
    ax.plot([3], [6], marker="*", ms=14, color="#b8860b", ls="none", label="Voronoi attractor")
    at: dict[tuple, list[str]] = {}
    for pat in PATTERNS_2D:
        marker = "s" if pat.kind == "periodic" else "o"
        xy = (float(pat.n), float(pat.v))
        ax.plot(*xy, marker=marker, ms=5, color="#444444", mfc="white", ls="none")
        at.setdefault(xy, []).append(str(pat.id))
    if labels:
        for xy, ids in at.items():
            ax.annotate(",".join(ids), xy, xytext=(4, 3), textcoords="offset points", fontsize=7,
                        color="#444444")
    for nat in NATURAL_2D:
        if nat.n is None:
            continue
        ax.plot(nat.n, nat.v, marker="D", ms=5, color="#6b8e23", ls="none")
        if labels:
            ax.annotate(nat.name, (nat.n, nat.v), xytext=(4, -9), textcoords="offset points",
                        fontsize=6, color="#6b8e23")
    ax.set(xlim=(1.8, 6.4), ylim=(2.8, 6.6), xlabel="nodal degree n̄", ylabel="cell degree v̄",
           title="2D symbolic plane")
    ax.grid(alpha=0.25)


def draw_symbolic_3d(ax, *, labels: bool = True) -> None:
    """The 3D symbolic plane: the conjectured band 3 < h̄ ≤ 4, the prismatic curve, Table S3."""
    n = np.linspace(3.05, 30, 600)
    h3 = 3 * n / (n - 3)
    h4 = np.where(n > 4.0001, 4 * n / np.maximum(n - 4, 1e-9), np.nan)
    ax.fill_between(n, h3, np.where(np.isfinite(h4), np.minimum(h4, 60), 60), color="#e8eef7",
                    zorder=0, label="3 < h̄ ≤ 4")
    ax.plot(n, h3, color="#1f3b73", ls="--", lw=1, label="h̄ = 3")
    ax.plot(n, h4, color="#1f3b73", ls="--", lw=1, label="h̄ = 4")
    m = np.linspace(6, 12, 100)
    ax.plot(m, 4 * m / (m - 4), color="k", lw=2, label="prismatic")
    _draw_table_rows(ax, "n", "v", labels)
    for name, a in ATTRACTORS_3D.items():
        ax.plot(*a["symbolic"], marker="*", ms=13, color="#b8860b", ls="none")
    ax.set(xlim=(3, 29), ylim=(3, 29), xlabel="nodal degree n̄", ylabel="vertex degree v̄",
           title="3D symbolic plane")
    ax.grid(alpha=0.25)


def draw_euler(ax, *, labels: bool = True) -> None:
    """The Euler plane [f̄, v̄] between simple (v = 2f − 4) and simplicial (f = 2v − 4) polyhedra."""
    f = np.linspace(4, 17.5, 200)
    ax.fill_between(f, f / 2 + 2, 2 * f - 4, color="#e8eef7", zorder=0, label="convex polyhedra")
    ax.plot(f, 2 * f - 4, color="#1f3b73", lw=1.2, label="simple: v = 2f − 4")
    ax.plot(f, f / 2 + 2, color="#1f3b73", lw=1.2, ls=":", label="simplicial: f = 2v − 4")
    _draw_table_rows(ax, "f", "v", labels)
    for name, a in ATTRACTORS_3D.items():
        ax.plot(*a["euler"], marker="*", ms=13, color="#b8860b", ls="none")
        ax.annotate(name, a["euler"], xytext=(6, -10), textcoords="offset points", fontsize=7,
                    color="#b8860b")
    ax.set(xlim=(3.5, 17.5), ylim=(3.5, 29), xlabel="faces f̄", ylabel="vertices v̄",
           title="Euler plane")
    ax.grid(alpha=0.25)


def _draw_table_rows(ax, xkey: str, ykey: str, labels: bool) -> None:
    seen: dict[tuple, list[str]] = {}
    for row in TABLE_3D:
        xy = (round(float(getattr(row, xkey)), 6), round(float(getattr(row, ykey)), 6))
        seen.setdefault(xy, []).append(row.id)
    for (x, y), ids in seen.items():
        ax.plot(x, y, marker="o", ms=4, color="#444444", mfc="white", ls="none")
        if labels:
            text = ",".join(ids) if len(ids) <= 3 else f"{ids[0]},…(+{len(ids) - 1})"
            ax.annotate(text, (x, y), xytext=(3, 3), textcoords="offset points", fontsize=5.5,
                        color="#555555")


def panels_for(reports: Sequence) -> list[str]:
    """Which charts a set of reports needs: 2D reports → symbolic 2D; 3D → Euler (+ 3D symbolic)."""
    kinds = {r.kind for r in reports}
    panels = []
    if kinds & {"planar", "spherical"}:
        panels.append("symbolic2d")
    if "polyhedral" in kinds:
        if any(r.n_mean is not None for r in reports if r.kind == "polyhedral"):
            panels.append("symbolic3d")
        panels.append("euler")
    return panels or ["symbolic2d", "symbolic3d", "euler"]


_PANEL_AXES = {"symbolic2d": ("n_mean", "v_mean"), "symbolic3d": ("n_mean", "v_mean"),
               "euler": ("f_mean", "v_mean")}
_PANEL_KINDS = {"symbolic2d": ("planar", "spherical"), "symbolic3d": ("polyhedral",),
                "euler": ("polyhedral",)}


def place_reports(ax, reports: Iterable, panel: str, *, labels: Sequence[str] | None = None) -> int:
    """Draw the reports that belong on ``panel`` as points with 95% error bars; return how many.

    A few reports are labelled beside their points; with more, the legend alone
    names them (labels of crowded points would cover each other).
    """
    from .report import empty_reason

    xkey, ykey = _PANEL_AXES[panel]
    items = []
    skipped = getattr(ax.figure, "_mosaic_skipped", {})
    for i, r in enumerate(reports):
        if r.kind not in _PANEL_KINDS[panel]:
            continue
        empty = empty_reason(r)
        if empty:       # placeholder zeros: no point at (0, 0)
            skipped[i] = empty
            continue
        x, y = getattr(r, xkey), getattr(r, ykey)
        if x is None or y is None or not (np.isfinite(x) and np.isfinite(y)):
            continue
        items.append((i, r, x, y))
    if items:   # the axes grow to hold every point (the reference region stays in view)
        xs, ys = [it[2] for it in items], [it[3] for it in items]
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        px, py = 0.05 * (x1 - x0), 0.05 * (y1 - y0)
        ax.set_xlim(min(x0, min(xs) - px), max(x1, max(xs) + px))
        ax.set_ylim(min(y0, min(ys) - py), max(y1, max(ys) + py))
    placed = getattr(ax.figure, "_mosaic_placed", set())
    placed.update(i for i, *_ in items)
    ax.figure._mosaic_placed = placed
    ax.figure._mosaic_skipped = skipped
    for i, r, x, y in items:
        colour = _REPORT_COLOURS[i % len(_REPORT_COLOURS)]
        marker = "osD^vP"[(i // len(_REPORT_COLOURS)) % 6]   # past ten reports colours repeat, markers do not
        label = (labels[i] if labels else None) or r.label or f"report {i + 1}"
        ax.errorbar([x], [y], xerr=_err(r.intervals.get(xkey), x), yerr=_err(r.intervals.get(ykey), y),
                    marker=marker, ms=7, color=colour, ls="none", capsize=3, zorder=5, label=label)
        if len(items) <= 3:
            ax.annotate(label, (x, y), xytext=(6, 6), textcoords="offset points", fontsize=8,
                        color=colour, weight="bold")
    return len(items)


def _err(interval, value):
    if not interval:
        return None
    lo, hi = float(interval[0]), float(interval[1])
    return [[max(0.0, value - lo)], [max(0.0, hi - value)]]


_DRAW = {"symbolic2d": draw_symbolic_2d, "symbolic3d": draw_symbolic_3d, "euler": draw_euler}


def chart_figure(reports: Sequence = (), *, panels: Sequence[str] | None = None,
                 labels: Sequence[str] | None = None, title: str | None = None):
    """A figure with the chart panels the reports need, the reports placed on them.

    Reports of empty mosaics are left out with a :class:`ChartWarning` each (``fig._mosaic_skipped``
    maps their indices to the reason).
    """
    import warnings

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    panels = list(panels or panels_for(reports))
    unknown = [p for p in panels if p not in _DRAW]
    if unknown:
        raise MosaicValueError(f"unknown chart panel {unknown[0]!r}; choose from {sorted(_DRAW)}")
    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 5.6), squeeze=False)
    for ax, panel in zip(axes[0], panels):
        _DRAW[panel](ax)
        place_reports(ax, reports, panel, labels=labels)
        ax.legend(fontsize=6.5, loc="lower right" if panel == "euler" else "upper right", framealpha=0.85)
    for i, why in sorted(getattr(fig, "_mosaic_skipped", {}).items()):
        name = (labels[i] if labels else None) or reports[i].label or f"report {i + 1}"
        warnings.warn(f"{name}: {why}, its means are placeholder zeros; left off the chart", ChartWarning,
                      stacklevel=2)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    for ax in axes[0]:
        _declutter(ax)
    return fig


#: Offsets (points) a label may move to, nearest first, when it would cover another.
_LABEL_OFFSETS = [(0, 0), (0, -11), (0, 11), (-1, 0), (-1, -11), (-1, 11), (0, -22), (0, 22), (-1, -22), (-1, 22),
                  (0, -33), (0, 33), (-1, -33), (-1, 33)]


def _declutter(ax) -> None:
    """Move each annotation, in drawing order, to the first nearby place where it covers no earlier one.

    ``(-1, dy)`` puts the label on the left of its point. A label that fits nowhere takes the place
    where it covers least (three reports' labels on one cluster of points used to keep their first
    place, each on top of the others).
    """
    from matplotlib.text import Annotation

    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    placed = []
    frame = ax.get_window_extent(renderer)
    for t in [a for a in ax.texts if isinstance(a, Annotation)]:
        x0, y0 = t.get_position()  # the offset in points (textcoords "offset points")
        if t.anncoords != "offset points":
            continue
        width = t.get_window_extent(renderer).width * 72.0 / fig.dpi
        best = None
        for fx, dy in _LABEL_OFFSETS:
            pos = (x0 if fx == 0 else -x0 - width, y0 + dy)
            t.set_position(pos)
            box = t.get_window_extent(renderer)
            inside = frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
            cover = sum(_overlap_area(box, b) for b in placed)
            if inside and cover == 0:
                break
            if inside and (best is None or cover < best[0]):
                best = (cover, pos)
        else:
            t.set_position(best[1] if best else (x0, y0))
            box = t.get_window_extent(renderer)
        placed.append(box)


def _overlap_area(a, b) -> float:
    """Area (display units²) two bounding boxes share."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return w * h if w > 0 and h > 0 else 0.0


def save_chart(fig, path) -> Path:
    """Save a figure as PNG or SVG (by suffix), atomically; close it."""
    import matplotlib.pyplot as plt

    from ._io import atomic_path

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("png", "svg"):
        plt.close(fig)
        raise MosaicValueError(f"chart output must end in .png or .svg; got {path.name!r}")
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=150)
    finally:
        plt.close(fig)
    return path
