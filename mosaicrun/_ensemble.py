"""Run independent realizations: a plain local process pool (the seam for ``mosaicrun.sweep``).

Every ensemble command calls :func:`_run_ensemble` with a picklable module-level
``func(params: dict, seed) -> dict`` and the realizations' seeds, and gets the
results back in seed order. Swapping in the resumable sweep runner means
changing this one function.
"""

from __future__ import annotations


def realization_seeds(seed: int, count: int):
    """Independent child seeds of ``seed`` (``numpy.random.SeedSequence(seed).spawn(count)``)."""
    import numpy as np

    return np.random.SeedSequence(seed).spawn(count)


def _run_ensemble(func, params: dict, seeds, *, workers: int = 1, desc: str = "realizations") -> list:
    """``[func(params, s) for s in seeds]``, in order, on ``workers`` local processes, with a bar."""
    from ._common import progress

    seeds = list(seeds)
    if workers <= 1 or len(seeds) <= 1:
        return [func(params, s) for s in progress(seeds, total=len(seeds), desc=desc, unit="real")]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = multiprocessing.get_context("spawn")    # no fork of a threaded parent
    with ProcessPoolExecutor(max_workers=min(workers, len(seeds)), mp_context=ctx) as pool:
        futures = [pool.submit(func, params, s) for s in seeds]
        for _ in progress(as_completed(futures), total=len(futures), desc=desc, unit="real"):
            pass
        return [f.result() for f in futures]
