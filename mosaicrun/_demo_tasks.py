"""A small but real sweep task, importable by worker processes: random line mosaics in a disk.

Lines hitting the unit disk are drawn isotropically (direction uniform, distance
from the centre uniform in [0, 1)). In general position ``K`` such chords cut the
disk into ``F = 1 + K + I`` cells, ``I`` being the crossings inside the disk (each
chord adds one cell plus one per chord it crosses), and every crossing is a
regular X node (n = 4). Two such lines cross inside a convex body of area ``A``
and perimeter ``L`` with probability ``2πA / L²`` (Santaló), ½ for the disk, so
``E[I] = K(K − 1)/4``. The tests and ``bench/sweep_overhead.py`` run this task;
``python -m mosaicrun._demo_tasks --help`` runs a sweep of it from the shell.
"""

from __future__ import annotations

import os

import numpy as np


def line_mosaic(params: dict, seed) -> dict:
    """Crossings and cells of ``trials`` random mosaics of ``lines`` chords of the unit disk.

    ``params``: ``lines`` (K), ``trials``; ``fail`` (optional, true) raises and ``crash``
    ends the worker process, to exercise failure handling. Returns per-trial crossings and cells and their means.

    Examples
    --------
    >>> r = line_mosaic({"lines": 6, "trials": 3}, 0)
    >>> bool(np.all(r["cells"] == 1 + 6 + r["crossings"]))
    True
    """
    if params.get("crash"):  # the worker process dies, as on running out of memory
        os._exit(70)
    if params.get("fail"):
        raise ValueError(f"task asked to fail (lines={params.get('lines')})")
    k, trials = int(params["lines"]), int(params["trials"])
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0.0, np.pi * 2, size=(trials, k))
    dist = rng.uniform(0.0, 1.0, size=(trials, k))
    a, b = np.cos(theta), np.sin(theta)
    i, j = np.triu_indices(k, 1)
    det = a[:, i] * b[:, j] - a[:, j] * b[:, i]
    # Cramer's rule for a_i x + b_i y = d_i, a_j x + b_j y = d_j; parallel pairs (det = 0) do not cross.
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (dist[:, i] * b[:, j] - dist[:, j] * b[:, i]) / det
        y = (a[:, i] * dist[:, j] - a[:, j] * dist[:, i]) / det
    crossings = np.count_nonzero(np.isfinite(x) & (x * x + y * y < 1.0), axis=1).astype(np.int64)
    cells = 1 + k + crossings
    return {"lines": k, "trials": trials, "crossings": crossings, "cells": cells,
            "mean_crossings": float(crossings.mean()), "expected_crossings": k * (k - 1) / 4,
            "n_mean": 4.0}


def demo_params(n_tasks: int, *, trials: int = 400, fail_every: int = 0) -> list[dict]:
    """Parameters of a demo sweep: line counts 4, 5, 6, … and, if asked, a failing task now and then."""
    out = []
    for t in range(n_tasks):
        p = {"lines": 4 + t % 12, "trials": trials}
        if fail_every and t % fail_every == fail_every - 1:
            p["fail"] = True
        out.append(p)
    return out


def main(argv=None) -> int:
    """Run a demo sweep; print the counts line; write its summary (with result means) as canonical JSON."""
    import argparse
    import sys

    from globalchart._io import atomic_write_text

    from mosaicrun._codec import canonical_json
    from mosaicrun._demo_tasks import line_mosaic as task  # by its importable name, not __main__'s
    from mosaicrun.sweep import run_tasks

    ap = argparse.ArgumentParser(prog="python -m mosaicrun._demo_tasks", description=main.__doc__)
    ap.add_argument("--tasks", type=int, default=24)
    ap.add_argument("--trials", type=int, default=400)
    ap.add_argument("--fail-every", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--store")
    ap.add_argument("--dask")
    ap.add_argument("--summary", help="write the summary JSON here")
    args = ap.parse_args(argv)
    from globalchart.errors import MosaicError

    try:
        res = run_tasks(task, demo_params(args.tasks, trials=args.trials, fail_every=args.fail_every),
                        seed=args.seed, store=args.store, workers=args.workers, dask=args.dask,
                        desc="line mosaics")
    except MosaicError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(f"interrupted: {exc or 'rerun the same command to resume'}", file=sys.stderr)
        return 130
    summary = res.summary()
    summary["mean_crossings"] = [r["mean_crossings"] if r else None for r in res.results]
    if args.summary:
        atomic_write_text(args.summary, canonical_json(summary) + "\n")
    print(res.counts_line())
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
