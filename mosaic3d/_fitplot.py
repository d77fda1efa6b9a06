"""Field against model histograms, one panel per descriptor (like the paper's Figs. S11–S12)."""

from __future__ import annotations

import numpy as np

_LABELS = {"m": "log10(m / median m)", "f": "faces f", "v": "vertices v", "y1": "y1 = c/a",
           "y2": "y2 = b/a", "S": "stable equilibria S", "U": "unstable equilibria U"}
_COLOURS = {"cut": "#1f77b4", "break": "#d62728"}


def fit_figure(fits, *, title: str = ""):
    """A matplotlib figure: field histogram (bars) and each fitted model (lines) per descriptor."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .fit import BINS

    names = list(fits[0].field_hist)
    ncol = min(len(names), 4)
    nrow = int(np.ceil(len(names) / ncol))
    fig, axs = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.9 * nrow), squeeze=False)
    for ax, name in zip(axs.ravel(), names):
        edges = BINS[name]
        mid = 0.5 * (edges[1:] + edges[:-1])
        width = np.diff(edges)
        ax.bar(mid, fits[0].field_hist[name], width=width * 0.9, color="#bbbbbb", label="field")
        for fit in fits:
            ax.step(mid, fit.model_hist[name], where="mid", color=_COLOURS.get(fit.model, "k"), lw=1.6,
                    label=f"{fit.model} (R² = {fit.r2[name]:.3f})")
        ax.set_xlabel(_LABELS.get(name, name))
        ax.set_ylabel("density")
        used = np.flatnonzero(fits[0].field_hist[name] + sum(f.model_hist[name] for f in fits) > 0)
        if used.size and name in ("f", "v", "S", "U"):
            ax.set_xlim(edges[used[0]] - 0.5, edges[used[-1] + 1] + 0.5)
        ax.legend(fontsize=7)
    for ax in axs.ravel()[len(names):]:
        ax.axis("off")
    sub = "; ".join(f"{f.model}: m0 = {f.params['m0']:.2g}, σ0 = {f.params['sigma0']:g}, "
                    f"A0 = {f.params['A0']:g}, min R² = {f.r2_min:.3f}" for f in fits)
    fig.suptitle((title + "\n" if title else "") + sub, fontsize=9)
    fig.tight_layout()
    return fig


def save_figure(fig, path) -> None:
    from globalchart._io import atomic_path

    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)
