"""Ensemble statistics of 3D fragments: f̄, v̄ with 95% intervals, the mass distribution.

Cells of one realization are not independent (neighbours share faces), so the
intervals treat each realization as one cluster: the mean is the ratio
Σ f / Σ n over realizations and its standard error the cluster-robust
(sandwich) one, ``sqrt(R / (R - 1) · Σ_r (F_r - m n_r)² ) / Σ n``.
"""

from __future__ import annotations

import numpy as np

from globalchart.report import Report, polyhedral_report

__all__ = ["cluster_interval", "mass_distribution", "ensemble_report"]

Z95 = 1.959963984540054


def cluster_interval(groups) -> tuple[float, list[float]]:
    """Mean over all values of all groups and its 95% interval, groups as clusters.

    With one group the values are treated as independent (and the interval is
    then too narrow for a mosaic; the report says so).

    >>> m, (lo, hi) = cluster_interval([[6, 6, 6], [6, 6]])
    >>> m, lo, hi
    (6.0, 6.0, 6.0)
    """
    groups = [np.asarray(g, dtype=float).ravel() for g in groups]
    n = np.array([g.size for g in groups], dtype=float)
    tot = n.sum()
    if tot == 0:
        return 0.0, [0.0, 0.0]
    sums = np.array([g.sum() for g in groups])
    m = float(sums.sum() / tot)
    if len(groups) > 1:
        r = len(groups)
        se = float(np.sqrt(r / (r - 1) * np.sum((sums - m * n) ** 2)) / tot)
    else:
        g = groups[0]
        se = float(g.std(ddof=1) / np.sqrt(g.size)) if g.size > 1 else 0.0
    return m, [m - Z95 * se, m + Z95 * se]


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
    filled = [g for g in f_groups if np.size(g)]
    n_all = sum(int(np.size(g)) for g in f_groups)
    if len(f_groups) == 1 and np.size(f_groups[0]):    # (no fragment: the report says that instead)
        warnings.append("one realization: intervals treat its cells as independent (too narrow); "
                        "use more realizations for honest intervals")
    elif 0 < n_all < 2 or (len(f_groups) > 1 and len(filled) == 1):
        warnings.append(f"{n_all} fragment(s) in {len(filled)} of {len(f_groups)} realization(s): the intervals "
                        "rest on too few to mean anything; use more realizations or planes")
    extra = dict(extra or {})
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
                             n_cells=n, intervals={"f_mean": f_iv, "v_mean": v_iv},
                             warnings=warnings, extra=extra, **fields)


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
