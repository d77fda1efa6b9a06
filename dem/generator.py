"""The mechanical pattern generator: stress states (μ1, μ2, i) → DEM runs → patterns.

After the paper: with principal stresses |σ1| ≥ |σ2| ≥ |σ3|, μ1 = σ2/σ1,
μ2 = σ3/σ1, i = sgn σ1 (2D: μ = σ2/σ1). We impose strains, so each stress
state is turned into principal strains through isotropic linear elasticity,
ε = ((1 + ν) σ − ν tr σ) / E, scaled so the largest |ε| is ``magnitude``; the
stress actually reached (virial, at peak) is reported beside the nominal one.

:func:`run_point` is one grid point as a picklable module-level function,
so any runner (a local loop, a process pool, the project's sweep runner) can
drive it.
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicValueError

__all__ = ["grid", "strain_for_stress", "run_point", "stress_coordinates", "flinn_coordinates",
           "generator_figure"]

PATTERN_COLOURS = {"primitive": "tab:blue", "columnar": "tab:green", "voronoi": "tab:red",
                   "undecided": "0.55", "unfractured": "0.55"}


def grid(dim: int = 3, step: float = 0.25) -> list[dict]:
    """Grid points of both leaves: 3D (μ1, μ2) with |μ1| ≥ |μ2|; 2D μ ∈ [−1, 1].

    >>> len(grid(3, 0.25)), len(grid(2, 0.25))
    (98, 18)
    """
    if not 0 < step <= 1:
        raise MosaicValueError(f"step must lie in (0, 1]; got {step}")
    k = int(round(1.0 / step))
    if not np.isclose(k * step, 1.0):
        raise MosaicValueError(f"step must divide 1 (0.5, 0.25, 0.2, ...); got {step}")
    vals = np.round(np.linspace(-1, 1, 2 * k + 1), 10)
    pts = []
    for leaf in (1, -1):
        if dim == 2:
            pts += [{"dim": 2, "mu1": float(m), "mu2": 0.0, "leaf": leaf} for m in vals]
        else:
            pts += [{"dim": 3, "mu1": float(a), "mu2": float(b), "leaf": leaf}
                    for a in vals for b in vals if abs(b) <= abs(a) + 1e-12]
    return pts


def strain_for_stress(mu1: float, mu2: float, leaf: int, *, dim: int = 3, magnitude: float = 0.005,
                      poisson: float = 0.3) -> np.ndarray:
    """Principal strains giving the stress state i·(1, μ1, μ2) in an isotropic solid.

    >>> strain_for_stress(1, 1, 1).round(6).tolist()
    [0.005, 0.005, 0.005]
    >>> strain_for_stress(-1, 0, 1, dim=2).round(6).tolist()   # 2D pure shear (plane stress)
    [0.005, -0.005]
    """
    sig = float(leaf) * np.array([1.0, mu1, mu2][:dim])
    eps = (1 + poisson) * sig - poisson * sig.sum()
    big = np.max(np.abs(eps))
    if big == 0:
        raise MosaicValueError(f"the stress state (μ1, μ2) = ({mu1}, {mu2}) gives no strain")
    return eps / big * magnitude


def stress_coordinates(mu1, mu2, leaf):
    """(σV, σD1) of the stress state i·(1, μ1, μ2) normalised by |σ1| (SI, Fig. S9 b)."""
    sv = leaf * (1 + mu1 + mu2) / 3.0
    return sv, leaf * 1.0 - sv


def flinn_coordinates(strain):
    """Flinn diagram: (log λ1/λ2, log λ2/λ3) with λ = 1 + ε sorted, λ1 ≥ λ2 ≥ λ3.

    >>> [round(v, 6) for v in flinn_coordinates([0.01, 0.01, 0.01])]
    [0.0, 0.0]
    """
    lam = np.sort(1.0 + np.asarray(strain, float))[::-1]
    if lam.size == 2:
        lam = np.append(lam, 1.0)
        lam = np.sort(lam)[::-1]
    return float(np.log(lam[0] / lam[1])), float(np.log(lam[1] / lam[2]))


def run_point(params: dict, seed) -> dict:
    """One grid point: a DEM run at the strains of the stress state in ``params``; a JSON-ready dict.

    ``params``: ``dim``, ``mu1``, ``mu2``, ``leaf``, ``particles``, ``magnitude``,
    ``steps`` and optionally ``config`` (DEMConfig fields) and ``sections``.
    """
    from .run import run_dem
    from .simulation import DEMConfig

    dim = int(params["dim"])
    cfg = DEMConfig(**params.get("config", {}))
    eps = strain_for_stress(params["mu1"], params["mu2"], params["leaf"], dim=dim,
                            magnitude=params.get("magnitude", 0.005), poisson=cfg.poisson)
    sv, sd = stress_coordinates(params["mu1"], params["mu2"], params["leaf"])
    base = {"params": dict(params), "seed": seed, "strain": eps.tolist(), "sigma_v": sv, "sigma_d1": sd,
            "flinn": flinn_coordinates(eps)}
    # a run that fails (a sample that cannot be prepared, a box crushed below the interaction range)
    # raises: the sweep counts the point as failed, and a rerun with the store retries it. A run that
    # left no pattern is no failure: run_dem reports it, and it is an undecided point below.
    res = run_dem(int(params["particles"]), dim=dim, strain=eps, steps=int(params.get("steps", 8000)),
                  config=cfg, rng=seed, sections=int(params.get("sections", 3)), bootstrap=0,
                  label=f"mu=({params['mu1']}, {params['mu2']}), i={params['leaf']}")
    rep = res.report
    stress = np.asarray(res.sim.history.as_arrays()["stress"])
    peak = stress[np.argmax(np.abs(np.einsum("kii->k", stress)))] if stress.size else np.zeros((dim, dim))
    # a run that left no pattern (no mosaic, too few junctions) is a point of the map all the same
    undecided = rep.extra.get("no_mosaic") or (rep.extra.get("pattern_evidence") or {}).get("undecided")
    out = {**base, "pattern": rep.pattern or "undecided",
           **({"undecided": undecided or "no pattern"} if rep.pattern is None else {}),
           "stress_peak": np.diagonal(peak).tolist(), "broken_fraction": rep.extra["broken_fraction"],
           "fragments": rep.extra["fragments"], "evidence": rep.extra["pattern_evidence"]}
    if dim == 2:   # a run without a crack mosaic has no means (its report's zeros are placeholders)
        none = bool(rep.extra.get("no_mosaic"))
        out.update({"n_mean": None if none else rep.n_mean, "v_mean": None if none else rep.v_mean,
                    "p": None if none else rep.p})
    return out


def generator_figure(results: list[dict], *, title: str = ""):
    """The map of both leaves (Fig. 5 / S9 a), the (σV, σD1) diagram and the Flinn diagram."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(16, 4.2))
    axes = [fig.add_subplot(1, 4, k + 1) for k in range(4)]
    codes = {"primitive": 0, "columnar": 1, "voronoi": 2}
    flat = bool(results) and results[0]["params"]["dim"] == 2

    def mark(r):  # undecided points as rings, everywhere (the legend's)
        return {"color": PATTERN_COLOURS.get(r["pattern"], "k"), "mfc": None if r["pattern"] in codes else "none"}

    for ax, leaf in zip(axes[:2], (1, -1)):
        every = [r for r in results if r["params"]["leaf"] == leaf]
        pts = [r for r in every if r["pattern"] in codes]  # the colour field from decided points only
        if len(pts) >= 3 and pts[0]["params"]["dim"] == 3:
            from scipy.interpolate import griddata

            xy = np.array([[r["params"]["mu1"], r["params"]["mu2"]] for r in pts])
            val = np.array([codes.get(r["pattern"], 0) for r in pts], float)
            gx, gy = np.meshgrid(np.linspace(-1, 1, 121), np.linspace(-1, 1, 121))
            # patterns are categories: each grid point takes its nearest run's (a linear blend of
            # primitive 0 and voronoi 2 drew a columnar band between them), inside the runs' hull
            gz = griddata(xy, val, (gx, gy), method="nearest")
            gz[np.isnan(griddata(xy, val, (gx, gy), method="linear"))] = np.nan
            gz[np.abs(gy) > np.abs(gx) + 1e-9] = np.nan
            from matplotlib.colors import ListedColormap

            ax.pcolormesh(gx, gy, gz, cmap=ListedColormap(["#9ecae1", "#a1d99b", "#fc9272"]), vmin=-0.5,
                          vmax=2.5, shading="auto", alpha=0.6)
        for r in every:  # undecided points drawn too (grey rings): where the sweep found no pattern
            p = r["params"]
            decided = r["pattern"] in codes
            ax.plot(p["mu1"], p["mu2"], "o", color=PATTERN_COLOURS.get(r["pattern"], "k"), ms=6,
                    mfc=None if decided else "none")
        ax.set_xlim(-1.05, 1.05)
        ax.set_title(f"leaf i = {leaf:+d}")
        if flat:  # 2D: one stress ratio, the points on a line
            ax.set_ylim(-0.5, 0.5)
            ax.set_yticks([])
            ax.set_xlabel("μ = σ2/σ1")
            continue
        ax.set_ylim(-1.05, 1.05)
        ax.set_xlabel("μ1 = σ2/σ1")
        ax.set_ylabel("μ2 = σ3/σ1")
        ax.set_aspect("equal")
    ax = axes[2]
    for r in results:
        ax.plot(r["sigma_v"], r["sigma_d1"], "o", **mark(r))
    ax.axhline(0, color="0.6", lw=0.8)
    ax.axvline(0, color="0.6", lw=0.8)
    ax.set_xlabel("σV / |σ1|")
    ax.set_ylabel("σD1 / |σ1|")
    ax.set_title("volumetric vs deviatoric stress")
    ax = axes[3]
    for r in ([] if flat else results):
        if all(e >= 0 for e in r["strain"]) or r["params"]["leaf"] == 1:
            fx, fy = r["flinn"]
            ax.plot([0, fx], [0, fy], "-", color=PATTERN_COLOURS.get(r["pattern"], "k"), lw=0.6, alpha=0.5)
            ax.plot(fx, fy, "o", **mark(r))
    if flat:
        ax.text(0.5, 0.5, "Flinn diagram: 3D runs only\n(three principal stretches)", ha="center", va="center",
                transform=ax.transAxes, color="0.4")
        ax.set_xticks([])
        ax.set_yticks([])
    ax.set_xlabel("log(λ1/λ2)")
    ax.set_ylabel("log(λ2/λ3)")
    ax.set_title("Flinn diagram (tension leaf, trajectories)")
    handles = [Line2D([], [], marker="o", ls="", color=PATTERN_COLOURS[k], label=k) for k in codes]
    handles.append(Line2D([], [], marker="o", ls="", color=PATTERN_COLOURS["undecided"], mfc="none",
                          label="undecided"))
    # beside the Flinn panel, never on its trajectories
    axes[3].legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
