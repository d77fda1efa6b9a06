"""The sweep runner: many (function, parameters, seed) tasks, on any number of workers, resumable.

An ensemble (realizations of a cut model, a grid of DEM runs, a folder of photos)
is a list of parameter dicts and one function. :func:`run_tasks` derives each
task's seed, runs the tasks in this process, in local worker processes or on a
Dask cluster, and, with a ``store``, files each finished task at once so that an
interrupted sweep, rerun, computes only what is missing.

Seeds
-----
Task ``i`` with parameters ``P`` gets the integer seed::

    SeedSequence(entropy=seed, spawn_key=(H(P), k)).generate_state(1, uint64)[0] >> 1

where ``H(P)`` is the first 128 bits of the SHA-256 of ``P``'s canonical JSON and
``k`` counts the earlier tasks with the same ``P`` (0 for the first); parameters named in
``seed_free`` (what to keep or how to read a result, not what to draw) are left out of ``P``
for the seed, so asking for more output does not change the random mosaic. So a task's
seed depends on what it is, not on where it sits in the list: adding points to a
grid or realizations to an ensemble (``k`` = 200, 201, … after the first 200)
leaves every existing task's seed, and hence its stored result, unchanged. The
seed is a plain 63-bit integer, so one task can be rerun alone with the arm's own
``--seed``. Parameters are compared by their canonical JSON: ``1`` and ``1.0``
are different parameters.

Identity
--------
Results are the same whatever the backend, the number of workers or the order
in which tasks finish: each task's result depends only on its parameters and its
seed, and results are filed by task index. Each result is handed back exactly as
the store holds it (canonical JSON, tuples as lists, numpy scalars as numbers,
arrays as arrays), computed or read back alike. The store's bytes are identical
whenever the task function is deterministic (keep wall-clock timings out of what
it returns, or accept that they differ).
"""

from __future__ import annotations

import collections
import hashlib
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from globalchart.errors import MosaicTypeError, MosaicValueError

from ._backends import make_backend
from ._codec import EncodeError, canonical_json, decode_json
from .store import SweepStore, task_key

__all__ = ["Task", "SweepResult", "SweepInterrupted", "run_tasks", "plan_tasks", "task_seed", "function_name"]

_POLL = 0.2  # seconds between looks at tasks another runner is computing


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep with a store; the message says how much is saved and how to resume."""


@dataclass(frozen=True)
class Task:
    """One task: its place in the list, its parameters (canonical), its seed and its store key."""

    index: int
    params: dict
    seed: int
    key: str


@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_tasks` hands back.

    ``results[i]`` is task ``i``'s dict, or None if it failed, when ``errors[i]``
    holds its one-line error. ``n_reused`` tasks were read back from the store
    (finished earlier, or by another runner meanwhile), ``n_computed`` were
    computed by this call and succeeded, ``n_failed`` raised in this call.
    """

    function: str
    seed: int
    version: str
    tasks: tuple
    results: tuple
    errors: tuple
    n_reused: int
    n_computed: int
    n_failed: int
    store: str | None = None

    @property
    def ok(self) -> bool:
        """True when every task finished."""
        return self.n_failed == 0

    def counts_line(self) -> str:
        """One line for the user, e.g. ``"20 tasks: 12 reused, 8 computed, 0 failed"``."""
        return (f"{len(self.tasks)} tasks: {self.n_reused} reused, {self.n_computed} computed, "
                f"{self.n_failed} failed")

    def summary(self) -> dict:
        """What was run and how each task ended, independent of how often the sweep was interrupted."""
        return {
            "function": self.function, "seed": self.seed, "version": self.version,
            "n_tasks": len(self.tasks), "n_done": sum(e is None for e in self.errors),
            "n_failed": sum(e is not None for e in self.errors),
            "tasks": [{"index": t.index, "key": t.key, "seed": t.seed, "params": t.params,
                       "state": "done" if e is None else "failed", "error": e}
                      for t, e in zip(self.tasks, self.errors)],
        }


def function_name(func) -> str:
    """``module:qualname`` of a module-level function; refuse lambdas and nested functions.

    Examples
    --------
    >>> function_name(np.mean)
    'numpy:mean'
    """
    if not callable(func):
        raise MosaicTypeError(f"func must be a function; got a {type(func).__name__}")
    module, qual = getattr(func, "__module__", None), getattr(func, "__qualname__", None)
    if module == "__main__":  # run as `python -m pkg.mod`: key by the importable name
        spec = getattr(sys.modules.get("__main__"), "__spec__", None)
        module = spec.name if spec is not None and spec.name else module
    if not module or not qual or "<" in qual:
        raise MosaicTypeError(f"func must be a module-level function (worker processes import it by name); "
                              f"got {qual or func!r}")
    return f"{module}:{qual}"


def task_seed(seed: int, params_json: str, occurrence: int = 0) -> int:
    """The 63-bit seed of a task (see the module docstring).

    Examples
    --------
    >>> task_seed(0, '{"n":3}') == task_seed(0, '{"n":3}')
    True
    >>> task_seed(0, '{"n":3}', 0) != task_seed(0, '{"n":3}', 1)
    True
    """
    h = int.from_bytes(hashlib.sha256(params_json.encode("utf-8")).digest()[:16], "big")
    ss = np.random.SeedSequence(entropy=int(seed), spawn_key=(h, int(occurrence)))
    return int(ss.generate_state(1, np.uint64)[0]) >> 1


def plan_tasks(func, params_list, *, seed: int = 0, seed_free=()) -> tuple[str, list[Task]]:
    """The function's name and the tasks of a sweep, without running anything.

    ``seed_free`` names parameters that change what a task reports but not what it draws (which
    outputs to keep, how to read the result): they are left out of the seed, so the same random
    mosaic comes out with and without them, and stay in the store key.
    """
    from globalchart import __version__

    name = function_name(func)
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise MosaicTypeError(f"seed must be a non-negative integer; got {seed!r}")
    if isinstance(params_list, dict) or not hasattr(params_list, "__iter__"):
        raise MosaicTypeError("params_list must be a list of dicts, one per task")
    seen = collections.Counter()
    tasks = []
    for i, params in enumerate(params_list):
        if not isinstance(params, dict):
            raise MosaicTypeError(f"params_list[{i}] must be a dict; got a {type(params).__name__}")
        try:
            pj = canonical_json(params, where=f"params_list[{i}]", allow_nan=False)
        except EncodeError as exc:
            raise MosaicTypeError(str(exc)) from None
        sj = pj if not seed_free else canonical_json({k: v for k, v in params.items() if k not in seed_free})
        s = task_seed(int(seed), sj, seen[sj])
        seen[sj] += 1
        tasks.append(Task(i, decode_json(pj), s, task_key(name, pj, s, __version__)))
    return name, tasks


def _inode(path):
    try:
        return os.stat(path).st_ino
    except FileNotFoundError:
        return None


class _NoBar:
    def update(self, n=1):
        pass

    def set_postfix_str(self, s, refresh=True):
        pass

    def close(self):
        pass


def _check_options(workers, dask):
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise MosaicValueError(f"workers must be a positive integer; got {workers!r}")
    if dask is not None and (not isinstance(dask, str) or not dask.strip()):
        raise MosaicValueError(f"dask must be None, 'local' or a scheduler address; got {dask!r}")


def run_tasks(func, params_list, *, seed: int = 0, store=None, workers: int = 1, dask: str | None = None,
              desc: str = "", progress: bool = True, seed_free=()) -> SweepResult:
    """Run ``func(params, seed)`` for every dict in ``params_list``; resume from ``store``.

    Parameters
    ----------
    func : callable
        A module-level function ``func(params: dict, seed: int) -> dict`` whose
        result holds JSON values (numbers, strings, lists, dicts) and numpy arrays,
        or a :class:`globalchart.Report`. Pass ``seed`` on as the arm's ``rng``.
    params_list : list of dict
        One JSON-able dict per task.
    seed : int
        Root seed of the sweep; task seeds derive from it (module docstring).
    store : str, Path or SweepStore, optional
        Folder of the resumable store. Finished tasks found there are read back,
        failed ones retried; each task computed is written there as it finishes.
    workers : int
        Local worker processes (1 runs in this process), or the size of the
        LocalCluster with ``dask="local"``.
    dask : str, optional
        ``"local"`` for a Dask LocalCluster, or a scheduler address
        ``"tcp://host:8786"``. Needs the ``dask`` extra.
    desc : str
        Label of the progress bar and of the sweep in the store's manifest.
    progress : bool
        Show a progress bar (only on a terminal).
    seed_free : tuple of str
        Parameters left out of the task seeds (:func:`plan_tasks`).

    Returns
    -------
    SweepResult

    Examples
    --------
    >>> from mosaicrun._demo_tasks import line_mosaic
    >>> res = run_tasks(line_mosaic, [{"lines": 5, "trials": 2}, {"lines": 8, "trials": 2}], seed=1,
    ...                 progress=False)
    >>> res.counts_line()
    '2 tasks: 0 reused, 2 computed, 0 failed'
    >>> [r["lines"] for r in res.results]
    [5, 8]
    """
    _check_options(workers, dask)
    name, tasks = plan_tasks(func, params_list, seed=seed, seed_free=seed_free)
    if store is not None and not isinstance(store, SweepStore):
        store = SweepStore(Path(store))
    return _Run(func, name, int(seed), tasks, store, desc).run(int(workers), dask.strip() if dask else None,
                                                               progress)


class _Run:
    """The state of one call of :func:`run_tasks`."""

    def __init__(self, func, name, seed, tasks, store, desc):
        from globalchart import __version__

        self.func, self.name, self.seed, self.tasks, self.store = func, name, seed, tasks, store
        self.label = desc or name.rsplit(":", 1)[-1]
        self.version = __version__
        n = len(tasks)
        self.results, self.errors = [None] * n, [None] * n
        self.counts = {"reused": 0, "computed": 0, "failed": 0}
        self.params_json = [canonical_json(t.params) for t in tasks]
        self.bar = _NoBar()
        self.todo = collections.deque()
        # Failures of earlier runs are retried; one a concurrent runner records during this run
        # (a new file, so a new inode) is taken as this run's answer, not computed again.
        self.failed_before = {}
        if store is None:
            self.todo.extend(range(n))
            return
        store.clean_stale()
        store.write_sweep({"function": name, "version": self.version, "seed": seed, "desc": desc,
                           "tasks": [{"key": t.key, "seed": t.seed, "params": t.params} for t in tasks]})
        for t in tasks:
            if not self._reuse(t.index):
                self.todo.append(t.index)
                self.failed_before[t.key] = _inode(store.failed_path(t.key))

    def _reuse(self, i) -> bool:
        """Take task ``i``'s result from the store if it is there."""
        rec = self.store.load_done(self.tasks[i].key)
        if rec is None:
            return False
        self.results[i] = rec["result"]
        self.counts["reused"] += 1
        self.bar.update(1)
        return True

    def _failed_meanwhile(self, i) -> bool:
        """Take task ``i``'s failure if a concurrent runner recorded it during this run."""
        key = self.tasks[i].key
        ino = _inode(self.store.failed_path(key))
        rec = self.store.load_failed(key) if ino is not None and ino != self.failed_before.get(key) else None
        if rec is None:
            return False
        self.errors[i] = rec.get("error", "failed in another runner")
        self.counts["failed"] += 1
        self.bar.update(1)
        return True

    def _record(self, t, **fields):
        return {"key": t.key, "function": self.name, "params": t.params, "seed": t.seed,
                "version": self.version, **fields}

    def _finish(self, i, outcome, claim):
        t, (ok, payload, tb) = self.tasks[i], outcome
        try:
            if ok:
                self.results[i] = decode_json(payload)
                if self.store is not None:
                    self.store.write_done(t.key, self._record(t, status="done"), result_json=payload)
                self.counts["computed"] += 1
            else:
                self.errors[i] = payload
                if self.store is not None:
                    self.store.write_failed(t.key, self._record(t, status="failed", error=payload, traceback=tb))
                self.counts["failed"] += 1
        finally:
            if claim is not None:
                self.store.release(claim)
        self.bar.update(1)
        if self.counts["failed"]:
            self.bar.set_postfix_str(f"{self.counts['failed']} failed")

    def run(self, workers, dask, progress) -> SweepResult:
        store, todo, n = self.store, self.todo, len(self.tasks)
        if progress and todo:
            from ._common import progress as _progress

            self.bar = _progress(total=n, desc=self.label, unit="task", initial=self.counts["reused"])
        backend = make_backend(min(workers, len(todo)), dask) if todo else None
        inflight, deferred = {}, []
        try:
            while todo or deferred or inflight:
                while todo and len(inflight) < backend.capacity:
                    i, claim = todo.popleft(), None
                    if store is not None:
                        claim = store.claim(self.tasks[i].key)
                        if claim is None:  # another live runner computes it: collect its result later
                            deferred.append(i)
                            continue
                        # finished, or failed, by another runner before we claimed it
                        if self._reuse(i) or self._failed_meanwhile(i):
                            store.release(claim)
                            continue
                    backend.submit(i, self.func, self.params_json[i], self.tasks[i].seed)
                    inflight[i] = claim
                if inflight:
                    for i, outcome in backend.wait(timeout=_POLL if deferred else None):
                        self._finish(i, outcome, inflight.pop(i))
                elif deferred:
                    time.sleep(_POLL)
                todo.extend(deferred)
                deferred.clear()
        except BaseException as exc:
            if backend is not None:
                backend.close(abort=True)
                backend = None
            for claim in inflight.values():
                if claim is not None:
                    store.release(claim)
            if isinstance(exc, KeyboardInterrupt) and not isinstance(exc, SweepInterrupted) and store is not None:
                finished = self.counts["reused"] + self.counts["computed"]
                raise SweepInterrupted(f"{finished} of {n} tasks are finished in {store.path}; "
                                       "rerun the same command to resume") from None
            raise
        finally:
            self.bar.close()
            if backend is not None:
                backend.close()
        c = self.counts
        return SweepResult(self.name, self.seed, self.version, tuple(self.tasks), tuple(self.results),
                           tuple(self.errors), c["reused"], c["computed"], c["failed"],
                           str(store.path) if store is not None else None)
