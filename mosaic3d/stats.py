"""Ensemble statistics of 3D fragments: f̄, v̄ with 95% intervals, the mass distribution.

Cells of one realization are not independent (neighbours share faces), so the
intervals treat each realization as one cluster: the mean is the ratio
Σ f / Σ n over realizations and its standard error the cluster-robust
(sandwich) one, ``sqrt(G / (G - 1) · Σ_r (F_r - m n_r)² ) / Σ n`` over the G
realizations that have fragments. The interval is ``m ± t · se`` with Student's t
quantile at G − 1 degrees of freedom: with the few realizations an ensemble often
has (2 to 4: t = 12.7 to 3.2), the normal quantile 1.96 would make it far too narrow.
"""

from __future__ import annotations

import math

import numpy as np

from globalchart.report import Report, polyhedral_report

__all__ = ["cluster_interval", "mass_distribution", "ensemble_report"]

#: two-sided coverage of the intervals
LEVEL = 0.95


def cluster_interval(groups) -> tuple[float, list[float]]:
    """Mean over all values of all groups and its 95% interval, groups as clusters.

    The interval is Student's: ``m ± t(0.975, G − 1) · se`` with ``se`` the cluster-robust
    standard error over the G groups that hold values. A group without values says
    nothing about the spread (its residual is zero whatever the mean), so it counts
    neither in G nor in the degrees of freedom. With one such group the values are
    treated as independent (t at n − 1; the interval is then too narrow for a mosaic,
    the report says so). One value alone, or none, has no spread: the interval is
    ``[nan, nan]`` (undefined, not zero-width).

    >>> m, (lo, hi) = cluster_interval([[6, 6, 6], [6, 6]])
    >>> m, lo, hi
    (6.0, 6.0, 6.0)
    >>> m, (lo, hi) = cluster_interval([[4, 6], [5, 7]])      # t(0.975, 1) = 12.706
    >>> m, round(hi - m, 3)
    (5.5, 6.353)
    >>> cluster_interval([[4], []])[1]
    [nan, nan]
    """
    groups = [np.asarray(g, dtype=float).ravel() for g in groups]
    filled = [g for g in groups if g.size]
    n = np.array([g.size for g in filled], dtype=float)
    tot = n.sum()
    if tot == 0:
        return 0.0, [math.nan, math.nan]
    sums = np.array([g.sum() for g in filled])
    m = float(sums.sum() / tot)
    se, df = _standard_error(filled, sums, n, m)
    if df < 1:
        return m, [math.nan, math.nan]
    from scipy.stats import t

    half = float(t.ppf(0.5 + LEVEL / 2, df)) * se
    return m, [m - half, m + half]


def _standard_error(filled, sums, n, m) -> tuple[float, int]:
    """The standard error of the ratio mean and its degrees of freedom (0: undefined)."""
    g = len(filled)
    if g > 1:   # clusters: the sandwich over the groups, G − 1 degrees of freedom
        return float(np.sqrt(g / (g - 1) * np.sum((sums - m * n) ** 2)) / n.sum()), g - 1
    one = filled[0]
    if one.size < 2:
        return 0.0, 0
    return float(one.std(ddof=1) / np.sqrt(one.size)), one.size - 1


def mass_distribution(volumes, *, bins: int = 30) -> dict:
    """Histogram of fragment masses (volumes; unit density) in log-spaced bins, plus quantiles.

    >>> d = mass_distribution([0.001, 0.01, 0.1], bins=2)
    >>> d["counts"], d["n"]
    ([1, 2], 3)
    """
    vol = np.asarray(volumes, dtype=float).ravel()
    vol = vol[vol > 0]
    if vol.size == 0:
        return {"n": 0, "bin_edges": [], "counts": [], "mean": 0.0, "quantiles": {}}
    lo, hi = float(vol.min()), float(vol.max())
    edges = np.geomspace(lo, hi, bins + 1) if hi > lo else np.array([lo, hi * (1 + 1e-12)])
    counts, _ = np.histogram(vol, bins=edges)
    qs = (0.05, 0.25, 0.5, 0.75, 0.95)
    return {"n": int(vol.size), "bin_edges": edges.tolist(), "counts": counts.astype(int).tolist(),
            "mean": float(vol.mean()), "total": float(vol.sum()),
            "quantiles": {str(q): float(v) for q, v in zip(qs, np.quantile(vol, qs))}}


def ensemble_report(f_groups, v_groups, volume_groups, *, n_cells_total=None, warnings=(), extra=None,
                    descriptor_tables=None, descriptor_sample=None, **fields) -> Report:
    """A polyhedral report from per-realization arrays of f, v and volume.

    Parameters
    ----------
    f_groups, v_groups, volume_groups : sequences of (K_r,) array_like
        Faces, vertices and volumes of the kept fragments of each realization r.
    descriptor_tables : sequence of dict, optional
        Per realization, the descriptor table of a sample of its fragments
        (:func:`mosaic3d.descriptors.sample_descriptors`); their rows pooled give the
        report's ``descriptors`` (the means ``mosaic descriptors`` reports) and
        ``descriptors_sample`` says how many fragments of how many they average.
    descriptor_sample : int, optional
        The sample size per realization the tables were drawn with (for the report).

    Examples
    --------
    >>> r = ensemble_report([[6, 6], [6]], [[8, 8], [8]], [[0.5, 0.25], [0.25]])
    >>> r.f_mean, r.v_mean, r.n_fragments, r.intervals["f_mean"]
    (6.0, 8.0, 3, [6.0, 6.0])
    >>> r = ensemble_report([[6, 6]], [[8, 8]], [[0.5, 0.5]], descriptor_sample=1,
    ...                     descriptor_tables=[{"f": [6], "v": [8], "Y1": [0.5], "cell": [1]}])
    >>> r.descriptors, r.extra["descriptors_sample"]["fragments"]
    ({'f': 6.0, 'v': 8.0, 'Y1': 0.5}, 1)
    """
    f_groups, v_groups = list(f_groups), list(v_groups)
    f_mean, f_iv = cluster_interval(f_groups)
    v_mean, v_iv = cluster_interval(v_groups)
    warnings = list(warnings)
    extra = dict(extra or {})
    why = interval_caveat(f_groups)
    if why:
        warnings.append(why)
    # an undefined interval is left out (a report holds no nan); the caveat says why
    intervals = {k: iv for k, iv in (("f_mean", f_iv), ("v_mean", v_iv)) if not any(map(math.isnan, iv))}
    if not intervals and why:
        extra.setdefault("no_interval", why)
    extra.setdefault("mass_distribution", mass_distribution(np.concatenate(
        [np.asarray(g, float).ravel() for g in volume_groups]) if volume_groups else []))
    extra.setdefault("fragments_per_realization", [int(np.size(g)) for g in f_groups])
    if descriptor_tables is not None:
        fields["descriptors"], extra["descriptors_sample"] = _pooled_descriptors(
            list(descriptor_tables), [int(np.size(g)) for g in f_groups], descriptor_sample)
    f_all = np.concatenate([np.asarray(g, np.int64).ravel() for g in f_groups]) if f_groups else []
    v_all = np.concatenate([np.asarray(g, np.int64).ravel() for g in v_groups]) if v_groups else []
    n = len(f_all)
    return polyhedral_report(f_all, v_all, n_cells_total=int(n if n_cells_total is None else n_cells_total),
                             n_cells=n, intervals=intervals,
                             warnings=warnings, extra=extra, **fields)


def interval_caveat(groups) -> str:
    """What the intervals of these per-realization groups cannot say ("" when they are sound).

    >>> interval_caveat([[6], []])
    '1 fragment in 1 of 2 realizations: no interval (a spread needs two or more fragments); use more realizations or planes'
    >>> interval_caveat([[6, 5], [6]])
    ''
    """
    sizes = [int(np.size(g)) for g in groups]
    n_all, filled, r = sum(sizes), sum(1 for k in sizes if k), len(sizes)
    if n_all == 0:      # no fragment: the report says that instead
        return ""
    if n_all == 1:
        return (f"1 fragment in 1 of {r} realization{'s' if r > 1 else ''}: no interval (a spread needs two "
                "or more fragments); use more realizations or planes")
    if filled == 1:
        where = "one realization" if r == 1 else f"{n_all} fragments, all in one of {r} realizations"
        return (f"{where}: intervals treat its cells as independent (too narrow); use more realizations "
                "for honest intervals")
    return ""


def _pooled_descriptors(tables: list, sizes: list, per_realization) -> tuple[dict, dict]:
    """The descriptor means of the pooled sample rows, and what the sample was."""
    from .descriptors import descriptor_means

    keys = [k for k in tables[0] if all(k in t for t in tables)] if tables else []
    pooled = {k: np.concatenate([np.asarray(t[k]).ravel() for t in tables]) for k in keys}
    described = int(sum(np.size(t["f"]) for t in tables if "f" in t))
    total = int(sum(sizes))
    info = {"fragments": described, "of": total, "per_realization": per_realization,
            "how": ("every kept fragment" if described == total else
                    "a uniform sample, without replacement, of the kept fragments of each realization, "
                    "seeded by the realization's seed (all of a realization with fewer)")}
    return descriptor_means(pooled), info
