"""Where tasks run: in this process, in local worker processes, or on a Dask cluster.

A backend takes ``submit(index, func, params_json, seed)`` and hands back finished
tasks from ``wait(timeout)`` as ``(index, (ok, payload, traceback))`` in whatever
order they finish; the runner files them by index, so the order never shows in
the results. ``capacity`` is how many tasks may be in flight at once (twice the
local workers, so a worker never idles while the runner writes a result; more on
Dask, whose scheduler round trip is slower).
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import threading
import time
import traceback

from globalchart.errors import MosaicInputError, MosaicValueError

from ._codec import canonical_json, decode_json

_ERROR_CHARS = 500
CONNECT_TIMEOUT = "10s"  # to reach a Dask scheduler given by address
_TRACEBACK_CHARS = 20_000


def one_line(exc: BaseException) -> str:
    """``"TypeName: message"`` on one line, cut to a readable length; the package's own errors by their
    message alone (it is written for the user, as the command line prints it)."""
    from globalchart.errors import MosaicError

    text = " ".join((str(exc) if isinstance(exc, MosaicError) else f"{type(exc).__name__}: {exc}").split())
    return text if len(text) <= _ERROR_CHARS else text[:_ERROR_CHARS - 1] + "…"


def execute(func, params_json: str, seed: int):
    """Run one task where it lands; never raises for the task's own errors.

    Returns ``(True, result_json, None)`` or ``(False, one_line_error, traceback)``.
    The result is encoded here, in the worker, so an unstorable result is the
    task's failure and the encoding work is spread over the workers.
    """
    try:
        result = func(decode_json(params_json), seed)
        if not isinstance(result, dict) and callable(getattr(result, "to_dict", None)):
            result = result.to_dict()  # a globalchart Report
        if not isinstance(result, dict):
            raise TypeError(f"a task must return a dict; {getattr(func, '__qualname__', func)} "
                            f"returned a {type(result).__name__}")
        return True, canonical_json(result, where="result"), None
    except Exception as exc:  # noqa: BLE001 - a failing task is data, not a crash
        tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        return False, one_line(exc), tb[-_TRACEBACK_CHARS:]


class SerialBackend:
    """Tasks run one by one in this process (``workers=1``): no start-up cost, easy to debug."""

    capacity = 1

    def __init__(self):
        self._queue = []

    def submit(self, index, func, params_json, seed):
        self._queue.append((index, func, params_json, seed))

    def wait(self, timeout=None):
        out = [(index, execute(func, params_json, seed)) for index, func, params_json, seed in self._queue]
        self._queue.clear()
        return out

    def close(self, *, abort=False):
        self._queue.clear()


def _worker_init(runner_pid: int):
    # Ctrl-C reaches the whole process group; only the runner should handle it,
    # so workers are not killed halfway through writing a traceback.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # A worker outlives a runner killed alone (kill -9 of its pid) and would idle forever:
    # it leaves as soon as it is re-parented (or at once, if the runner died while it started).
    def watch():
        while os.getppid() == runner_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="mosaic-parent-watch").start()


def _context():
    # spawn starts clean interpreters, children of the runner itself: no inherited
    # threads (tqdm, Dask) or file descriptors (claim locks), and a parent to watch.
    return multiprocessing.get_context("spawn")


class PoolBackend:
    """Tasks run in ``workers`` local processes. A worker that dies fails its tasks, not the sweep."""

    def __init__(self, workers: int):
        self.workers = workers
        self.capacity = 2 * workers
        self._pool = None
        self._futures = {}

    def _ensure(self):
        if self._pool is None:
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(self.workers, mp_context=_context(), initializer=_worker_init,
                                             initargs=(os.getpid(),))

    def submit(self, index, func, params_json, seed):
        self._ensure()
        self._futures[self._pool.submit(execute, func, params_json, seed)] = index

    def wait(self, timeout=None):
        from concurrent.futures import FIRST_COMPLETED
        from concurrent.futures import wait as fwait
        from concurrent.futures.process import BrokenProcessPool

        done, _ = fwait(list(self._futures), timeout=timeout, return_when=FIRST_COMPLETED)
        out, broken = [], False
        for fut in done:
            index = self._futures.pop(fut)
            exc = fut.exception()
            if exc is None:
                out.append((index, fut.result()))
            else:
                broken |= isinstance(exc, BrokenProcessPool)
                msg = ("a worker process died while this task was running (out of memory, "
                       "or killed); rerun to retry it" if isinstance(exc, BrokenProcessPool) else one_line(exc))
                out.append((index, (False, msg, None)))
        if broken:  # every other task of the dead pool fails the same way; start a fresh pool
            self.close(abort=True)
        return out

    def close(self, *, abort=False):
        if self._pool is None:
            return
        pool, self._pool = self._pool, None
        if abort:
            for proc in list(getattr(pool, "_processes", {}).values()):
                proc.terminate()  # do not wait for running tasks nobody will collect
        pool.shutdown(wait=not abort, cancel_futures=True)


class DaskBackend:
    """Tasks run on a Dask cluster: ``"local"`` starts a LocalCluster of ``workers`` processes."""

    def __init__(self, address: str, workers: int):
        try:
            import distributed
        except ImportError:
            raise MosaicValueError("--dask needs Dask distributed, an optional extra: "
                                   "pip install 'convex-mosaics[dask]'") from None
        self._distributed = distributed
        self._cluster = None
        if address == "local":
            try:
                self._cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                         dashboard_address=None, silence_logs=logging.ERROR)
            except Exception as exc:  # noqa: BLE001 - e.g. workers that cannot import the caller's __main__
                raise MosaicInputError(f"could not start a local Dask cluster: {one_line(exc)}") from None
            self.client = distributed.Client(self._cluster)
        else:
            if "://" not in address and ":" not in address:
                raise MosaicValueError(f"--dask takes 'local' or a scheduler address such as "
                                       f"tcp://host:8786; got {address!r}")
            try:
                self.client = distributed.Client(address, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError, ValueError) as exc:
                raise MosaicInputError(f"cannot reach the Dask scheduler at {address}: {one_line(exc)}") from None
        nthreads = sum(self.client.nthreads().values()) or workers
        # a round trip through the scheduler costs milliseconds: keep enough tasks queued to hide it
        self.capacity = max(8 * nthreads, 32)
        self._futures = {}
        self._done = distributed.as_completed()

    def submit(self, index, func, params_json, seed):
        fut = self.client.submit(execute, func, params_json, seed, pure=False)
        self._futures[fut] = index
        self._done.add(fut)

    def wait(self, timeout=None):
        # as_completed hands over results as they arrive, without a blocking round trip
        # through the event loop per call (which distributed.wait costs)
        if timeout is None:
            batch = self._done.next_batch(block=True)
        else:
            end = time.monotonic() + timeout
            while not self._done.has_ready() and time.monotonic() < end:
                time.sleep(0.01)
            batch = self._done.next_batch(block=False)
        out = []
        for fut in batch:
            index = self._futures.pop(fut)
            if fut.status == "finished":
                out.append((index, fut.result()))
            else:  # the worker died more often than the scheduler allows (KilledWorker), or cancelled
                exc = fut.exception() if fut.status == "error" else RuntimeError(f"task {fut.status}")
                out.append((index, (False, one_line(exc), None)))
        return out

    def close(self, *, abort=False):
        futures, self._futures = list(self._futures), {}
        try:
            if futures:
                self.client.cancel(futures)
            self.client.close()
        finally:
            if self._cluster is not None:
                self._cluster.close()
                self._cluster = None


def make_backend(workers: int, dask: str | None):
    if dask:
        return DaskBackend(dask, workers)
    return SerialBackend() if workers == 1 else PoolBackend(workers)

