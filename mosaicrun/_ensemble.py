"""Run the realizations of an ensemble through the sweep runner (:mod:`mosaicrun.sweep`).

Every ensemble command calls :func:`run_ensemble` with a picklable module-level
``func(params: dict, seed) -> dict`` and gets the results back in task order,
computed here, in local workers, on Dask, or read back from ``--store``.
"""

from __future__ import annotations

import sys

# Keys that describe the ensemble, not one realization: left out of each task's
# parameters so that its store key (and seed) stays put when R grows.
_ENSEMBLE_KEYS = ("realizations", "seed")
# Keys that choose what a realization reports (cells kept, averaged over, sectioned, described), not the
# mosaic it draws: out of the seeds, so --cells, --keep all or a section show the mosaic a plain run measured.
_SEED_FREE = ("with_cells", "keep", "section", "straight_tol", "sweep_planes", "descriptor_sample")


def run_ensemble(func, params: dict, count: int, *, seed: int, workers: int = 1, store=None,
                 dask=None, desc: str = "realizations") -> tuple[list, dict]:
    """``count`` realizations of ``func`` with ``params``; returns (results, task counts).

    The counts (``reused``, ``computed``, ``failed``) go into the report so a
    resumed run says how much it reused. Any failed realization is an error
    naming the first failure; rerunning with the same ``--store`` retries only those.
    """
    from globalchart.errors import MosaicError

    from .sweep import run_tasks

    task = {k: v for k, v in params.items() if k not in _ENSEMBLE_KEYS}
    res = run_tasks(func, [task] * count, seed=seed, store=store, workers=workers, dask=dask, desc=desc,
                    seed_free=_SEED_FREE)
    counts = {"tasks": count, "reused": res.n_reused, "computed": res.n_computed, "failed": res.n_failed}
    if store:
        sys.stderr.write(res.counts_line() + f" (store {store})\n")
    if not res.ok:
        first = next(e for e in res.errors if e is not None)
        hint = f"; rerun with --store {store} to retry only those" if store else ""
        raise MosaicError(f"{res.n_failed} of {count} realizations failed, the first with: {first}{hint}")
    return res.results, counts
