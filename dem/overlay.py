"""Snapshot pictures: particles coloured by fragment (2D), or the three orthogonal sections (3D)."""

from __future__ import annotations

import numpy as np

__all__ = ["snapshot_figure", "save_snapshot"]


def _colours(labels, seed: int = 7):
    """One random bright colour per fragment (debris grey), the same for the same labels."""
    k = int(labels.max()) + 1 if labels.size else 1
    gen = np.random.default_rng(seed)
    pal = gen.uniform(0.25, 0.95, size=(k, 3))
    return pal


def snapshot_figure(x, box, radius, labels, *, images=None, nodes=None, title: str = "", min_fragment: int = 3):
    """A matplotlib figure of a sample: discs coloured by fragment (2D) or section images (3D).

    ``images`` (3D): list of (name, label image) to draw side by side. ``nodes``
    (2D, optional): dict with ``x, y, kind`` of the measured crack junctions, drawn on top.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.collections import EllipseCollection
    from matplotlib.figure import Figure

    pal = _colours(labels)
    sizes = np.bincount(labels)
    if x.shape[1] == 2:
        fig = Figure(figsize=(7, 7 * box[1] / box[0]))
        ax = fig.add_subplot(1, 1, 1)
        col = pal[labels]
        col[sizes[labels] < min_fragment] = 0.55
        xy = np.mod(x, box)
        coll = EllipseCollection(2 * radius, 2 * radius, np.zeros_like(radius), units="xy", offsets=xy,
                                 offset_transform=ax.transData, facecolors=col, edgecolors="none")
        ax.add_collection(coll)
        if nodes is not None:
            marks = {"Y": ("o", "red"), "T": ("s", "blue"), "X": ("D", "black"), "R": ("*", "black")}
            for kind, (m, c) in marks.items():
                sel = nodes["kind"] == kind
                if np.any(sel):
                    ax.plot(nodes["x"][sel], nodes["y"][sel], m, ms=4, mfc="none", mec=c, label=kind)
            ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
        ax.set_xlim(0, box[0])
        ax.set_ylim(0, box[1])
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    else:
        images = images or []
        fig = Figure(figsize=(4 * max(len(images), 1), 4.2))
        for k, (name, img) in enumerate(images):
            ax = fig.add_subplot(1, max(len(images), 1), k + 1)
            rgb = pal[np.clip(img - 1, 0, len(pal) - 1)]
            edge = np.zeros(img.shape, bool)
            edge[:, 1:] |= img[:, 1:] != img[:, :-1]
            edge[1:, :] |= img[1:, :] != img[:-1, :]
            rgb[edge] = 0.1
            ax.imshow(rgb, interpolation="nearest")
            ax.set_title(name, fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def save_snapshot(fig, path) -> None:
    """Save a snapshot figure atomically (PNG or SVG by suffix)."""
    from globalchart._io import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130)
