"""Per-task overhead of the sweep runner against a plain loop over the same tasks, in the same run.

Each mode runs a tiny task (a 4-line mosaic, one trial: microseconds of work)
at two sweep sizes; the slope between them is the cost the runner adds per task
and the intercept its fixed start-up cost (worker processes, a Dask cluster).
Run: ``python bench/sweep_overhead.py [--quick]``; writes its section of
bench/RESULTS.md.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import table, update_section  # noqa: E402

from mosaicrun._demo_tasks import line_mosaic  # noqa: E402
from mosaicrun.sweep import plan_tasks, run_tasks  # noqa: E402


def params(n):
    # distinct parameters so no two tasks share a key; same work for all
    return [{"lines": 4, "trials": 1, "i": i} for i in range(n)]


def plain(n):
    _, tasks = plan_tasks(line_mosaic, params(n), seed=0)
    t0 = time.perf_counter()
    for t in tasks:
        line_mosaic(t.params, t.seed)
    return time.perf_counter() - t0


def dask_alone(n, address):
    """Dask by hand (submit every task, collect as completed): what the runner builds on."""
    import distributed

    _, tasks = plan_tasks(line_mosaic, params(n), seed=0)
    with distributed.Client(address) as client:
        t0 = time.perf_counter()
        futures = [client.submit(line_mosaic, t.params, t.seed, pure=False) for t in tasks]
        for fut in distributed.as_completed(futures):
            fut.result()
        return time.perf_counter() - t0


def runner(n, *, workers=1, store=False, dask=None):
    tmp = Path(tempfile.mkdtemp(prefix="sweep-bench-"))
    try:
        t0 = time.perf_counter()
        res = run_tasks(line_mosaic, params(n), seed=0, workers=workers, dask=dask,
                        store=tmp / "store" if store else None, progress=False)
        dt = time.perf_counter() - t0
        assert res.n_computed == n, res.counts_line()
        if store:  # the resume path: every task read back from the store
            t0 = time.perf_counter()
            again = run_tasks(line_mosaic, params(n), seed=0, workers=workers, dask=dask, store=tmp / "store",
                              progress=False)
            assert again.n_reused == n
            return dt, time.perf_counter() - t0
        return dt, None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sweeps (noisier figures)")
    args = ap.parse_args(argv)
    n1, n2 = (50, 200) if args.quick else (100, 400)
    modes = [("plain loop (baseline)", None), ("runner, in process", {}),
             ("runner, in process, store", {"store": True}),
             ("runner, 2 worker processes", {"workers": 2}),
             ("runner, 2 worker processes, store", {"workers": 2, "store": True})]
    cluster, start = None, None
    try:
        import logging

        import distributed
    except ImportError:
        print("dask is not installed: Dask rows skipped (pip install -e '.[dask]')")
    else:
        # started once here, so the rows show the cost per task; dask="local" pays `start` once per sweep
        t0 = time.perf_counter()
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=logging.ERROR)
        start = time.perf_counter() - t0
        addr = cluster.scheduler_address
        modes += [("Dask alone (submit + as_completed), same cluster", {"alone": addr}),
                  ("runner, Dask LocalCluster of 2", {"dask": addr}),
                  ("runner, Dask LocalCluster of 2, store", {"dask": addr, "store": True})]
    rows, base = [], None
    for label, kw in modes:
        if kw is None:
            t1, t2, r2 = plain(n1), plain(n2), None
        elif "alone" in kw:
            t1, t2, r2 = dask_alone(n1, kw["alone"]), dask_alone(n2, kw["alone"]), None
        else:
            (t1, _), (t2, r2) = runner(n1, **kw), runner(n2, **kw)
        per_task = (t2 - t1) / (n2 - n1)
        fixed = max(t1 - per_task * n1, 0.0)
        if base is None:
            base = per_task
        rows.append([label, per_task * 1e6, max(per_task - base, 0.0) * 1e6, fixed, t2,
                     r2 * 1e6 / n2 if r2 is not None else "–"])
        print(f"{label:42s} {per_task * 1e6:9.1f} µs/task  (+{(per_task - base) * 1e6:8.1f} over the loop), "
              f"fixed {fixed:6.2f} s, {n2} tasks in {t2:6.2f} s"
              + (f", resume {r2 * 1e6 / n2:7.1f} µs/task" if r2 is not None else ""))
    if cluster is not None:
        cluster.close()
        print(f"starting the LocalCluster of 2 workers took {start:.2f} s")
    body = ("### Sweep runner overhead (`bench/sweep_overhead.py`)\n\n"
            f"A task of a few microseconds (one 4-line mosaic), sweeps of {n1} and {n2} tasks; per-task cost is "
            "the slope between the two sizes, fixed cost the intercept (starting workers or a cluster). "
            "\"Resume\" reads every task back from a finished store. The store writes and renames one file per "
            "task (no fsync), so its cost is mostly the file system's. The Dask rows use a cluster started "
            "beforehand; `dask=\"local\"` also pays its start-up"
            + (f", {start:.1f} s here" if start is not None else "") + ", once per sweep.\n\n"
            + table(["mode", "µs per task", "added µs per task vs loop", "fixed s", f"{n2} tasks, s",
                     "resume µs per task"], rows))
    update_section("sweep_overhead", body)
    print("wrote bench/RESULTS.md (section sweep_overhead)")


if __name__ == "__main__":
    main()
