"""The sweep runner: seeds, identity across backends, failures, kills and concurrent runners."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from globalchart.errors import MosaicTypeError, MosaicValueError
from mosaicrun._codec import canonical_json
from mosaicrun._demo_tasks import demo_params, line_mosaic
from mosaicrun.sweep import plan_tasks, run_tasks

ROOT = Path(__file__).resolve().parents[2]
N_TASKS, TRIALS, FAIL_EVERY = 24, 6000, 9  # ~1 s of work; tasks 8 and 17 fail on purpose


def tree(path: Path) -> dict:
    """Every file under ``path`` (relative name → bytes)."""
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def demo_cmd(store, summary, *extra):
    return [sys.executable, "-m", "mosaicrun._demo_tasks", "--tasks", str(N_TASKS), "--trials", str(TRIALS),
            "--fail-every", str(FAIL_EVERY), "--seed", "5", "--store", str(store), "--summary", str(summary),
            *map(str, extra)]


def run_demo(store, summary, *extra, timeout=120):
    proc = subprocess.run(demo_cmd(store, summary, *extra), cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted run in this process's own way: one worker, fresh store."""
    d = tmp_path_factory.mktemp("reference")
    line = run_demo(d / "store", d / "summary.json", "--workers", "1")
    assert line == f"{N_TASKS} tasks: 0 reused, {N_TASKS - 2} computed, 2 failed"
    return tree(d / "store"), (d / "summary.json").read_bytes()


def n_finished(store: Path) -> int:
    tasks = store / "tasks"
    return sum(1 for p in tasks.glob("*.json") if not p.name.startswith(".")) if tasks.is_dir() else 0


def test_killed_and_resumed_sweep_is_byte_identical(tmp_path, reference):
    ref_tree, ref_summary = reference
    store, summary = tmp_path / "store", tmp_path / "summary.json"
    rng = np.random.default_rng(8)
    kills = 0
    for _ in range(4):
        before = n_finished(store)
        target = before + int(rng.integers(1, 5))
        proc = subprocess.Popen(demo_cmd(store, summary, "--workers", "2"), cwd=ROOT, start_new_session=True,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 60
        while proc.poll() is None and n_finished(store) < target and time.monotonic() < deadline:
            time.sleep(0.005)
        time.sleep(float(rng.uniform(0.0, 0.03)))  # land anywhere: mid-task, mid-write, mid-rename
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)  # the whole group, as a crash or Ctrl-C would
            kills += 1
        proc.wait()
        proc.stderr.close()
    assert kills >= 3, "the sweep finished before it could be killed; make the tasks heavier"
    # the last run may outrun its kill and finish (summary written): resuming a finished store must
    # give the same bytes too, so that is no failure (it flaked on a fast machine)
    assert kills == 4 or summary.exists()
    partial = n_finished(store)
    # a kill can land after the last task but before the summary: that store must resume too
    assert 0 < partial <= N_TASKS
    line = run_demo(store, summary, "--workers", "2")
    reused = int(line.split(": ")[1].split()[0])
    # finished tasks (not failures: those are retried) were read back, not recomputed
    assert reused >= partial - 2 and reused > 0, line
    assert line.endswith("2 failed")
    assert summary.read_bytes() == ref_summary
    assert tree(store) == ref_tree
    assert not list((store / "claims").iterdir())


def test_dask_local_cluster_gives_the_same_bytes(tmp_path, reference):
    pytest.importorskip("distributed")
    ref_tree, ref_summary = reference
    line = run_demo(tmp_path / "store", tmp_path / "summary.json", "--dask", "local", "--workers", "2")
    assert line == f"{N_TASKS} tasks: 0 reused, {N_TASKS - 2} computed, 2 failed"
    assert (tmp_path / "summary.json").read_bytes() == ref_summary
    assert tree(tmp_path / "store") == ref_tree


SCHEDULER = """
import logging, sys
import distributed
if __name__ == "__main__":
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                                  silence_logs=logging.ERROR) as cluster:
        print(cluster.scheduler_address, flush=True)
        sys.stdin.read()  # until the test closes our stdin
"""


def test_a_running_dask_scheduler_by_address_gives_the_same_bytes(tmp_path, reference):
    pytest.importorskip("distributed")
    ref_tree, ref_summary = reference
    script = tmp_path / "scheduler.py"
    script.write_text(SCHEDULER)
    cluster = subprocess.Popen([sys.executable, str(script)], cwd=ROOT, stdin=subprocess.PIPE,
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        address = cluster.stdout.readline().strip()
        assert address.startswith("tcp://"), address
        line = run_demo(tmp_path / "store", tmp_path / "summary.json", "--dask", address)
    finally:
        cluster.stdin.close()
        try:
            cluster.wait(timeout=30)
        except subprocess.TimeoutExpired:
            cluster.kill()
            cluster.wait()
        cluster.stdout.close()
    assert line == f"{N_TASKS} tasks: 0 reused, {N_TASKS - 2} computed, 2 failed"
    assert (tmp_path / "summary.json").read_bytes() == ref_summary
    assert tree(tmp_path / "store") == ref_tree


def test_two_concurrent_runners_share_the_work(tmp_path, reference):
    ref_tree, ref_summary = reference
    store = tmp_path / "store"
    procs = [subprocess.Popen(demo_cmd(store, tmp_path / f"summary{k}.json", "--workers", "1"), cwd=ROOT,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for k in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1] for o in outs]
    computed = [int(o[0].split(", ")[1].split()[0]) for o in outs]
    assert sum(computed) == N_TASKS - 2, outs  # no finished task computed twice
    for k in range(2):
        assert (tmp_path / f"summary{k}.json").read_bytes() == ref_summary
    assert tree(store) == ref_tree


def test_results_do_not_depend_on_workers_or_order():
    params = [{"lines": k, "trials": 50} for k in range(3, 9)]
    one = run_tasks(line_mosaic, params, seed=3, progress=False)
    two = run_tasks(line_mosaic, params, seed=3, workers=2, progress=False)
    rev = run_tasks(line_mosaic, params[::-1], seed=3, progress=False)
    for a, b, c in zip(one.results, two.results, rev.results[::-1]):
        assert canonical_json(a) == canonical_json(b) == canonical_json(c)
    assert one.summary() == two.summary()
    assert [t.seed for t in one.tasks] == [t.seed for t in rev.tasks[::-1]]


def test_task_seeds_survive_adding_tasks():
    base = demo_params(6)
    _, tasks = plan_tasks(line_mosaic, base, seed=11)
    _, more = plan_tasks(line_mosaic, [{"lines": 99, "trials": 1}] + base + base[:2], seed=11)
    assert [t.seed for t in more[1:7]] == [t.seed for t in tasks]
    assert [t.key for t in more[1:7]] == [t.key for t in tasks]
    # repeated parameters (realizations) get distinct seeds, in order of appearance
    _, reps = plan_tasks(line_mosaic, [{"lines": 5, "trials": 1}] * 4, seed=11)
    assert len({t.seed for t in reps}) == 4
    _, reps8 = plan_tasks(line_mosaic, [{"lines": 5, "trials": 1}] * 8, seed=11)
    assert [t.seed for t in reps8[:4]] == [t.seed for t in reps]
    _, other = plan_tasks(line_mosaic, base, seed=12)
    assert not {t.seed for t in other} & {t.seed for t in tasks}


def test_results_reproduce_the_santalo_crossing_probability():
    # a real property of the task, checked through the runner: E[I] = K(K-1)/4 in a disk
    res = run_tasks(line_mosaic, [{"lines": k, "trials": 4000} for k in (5, 10, 20)], seed=2, progress=False)
    for r in res.results:
        assert np.all(r["cells"] == 1 + r["lines"] + r["crossings"])
        assert r["mean_crossings"] == pytest.approx(r["expected_crossings"], rel=0.03)


def test_a_failing_task_is_recorded_and_the_rest_go_on():
    params = [{"lines": 4, "trials": 5}, {"lines": 4, "trials": 5, "fail": True}, {"lines": 6, "trials": 5}]
    res = run_tasks(line_mosaic, params, workers=2, progress=False)
    assert (res.n_computed, res.n_failed, res.ok) == (2, 1, False)
    assert res.results[1] is None and res.results[0]["lines"] == 4 and res.results[2]["lines"] == 6
    assert res.errors[1] == "ValueError: task asked to fail (lines=4)"
    assert "\n" not in res.errors[1]
    assert res.summary()["tasks"][1]["state"] == "failed"


def returns_a_set(params, seed):
    return {"x": {1, 2}}


def returns_a_list(params, seed):
    return [1, 2]


def returns_numpy(params, seed):
    return {"a": np.float32(0.5), "b": (np.int64(3), 4), "c": np.eye(2, dtype=np.float32), 5: True}


def test_results_come_back_as_the_store_holds_them(tmp_path):
    res = run_tasks(returns_numpy, [{}], progress=False)
    r = res.results[0]
    assert r["a"] == 0.5 and type(r["a"]) is float and r["b"] == [3, 4] and r["5"] is True
    assert r["c"].dtype == np.float32 and np.array_equal(r["c"], np.eye(2))
    again = run_tasks(returns_numpy, [{}], store=tmp_path / "s", progress=False)
    reread = run_tasks(returns_numpy, [{}], store=tmp_path / "s", progress=False)
    assert reread.n_reused == 1
    assert canonical_json(again.results) == canonical_json(reread.results)


def test_unstorable_results_are_task_failures():
    res = run_tasks(returns_a_set, [{}], progress=False)
    assert res.errors[0].startswith("EncodeError: result['x']: values of type set cannot be stored")
    res = run_tasks(returns_a_list, [{}], progress=False)
    assert "must return a dict" in res.errors[0]


def test_bad_arguments_give_one_clear_error():
    with pytest.raises(MosaicTypeError, match="module-level function"):
        run_tasks(lambda p, s: {}, [{}])
    with pytest.raises(MosaicTypeError, match=r"params_list\[1\] must be a dict"):
        run_tasks(line_mosaic, [{}, 3])
    with pytest.raises(MosaicTypeError, match=r"params_list\[0\]\['x'\]: values of type set"):
        run_tasks(line_mosaic, [{"x": {1}}])
    with pytest.raises(MosaicTypeError, match="Out of range float"):
        run_tasks(line_mosaic, [{"x": float("nan")}])
    with pytest.raises(MosaicTypeError, match="seed must be a non-negative integer"):
        run_tasks(line_mosaic, [{}], seed=-1)
    with pytest.raises(MosaicValueError, match="workers must be a positive integer"):
        run_tasks(line_mosaic, [{}], workers=0)


def test_missing_dask_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    with pytest.raises(MosaicValueError, match=r"pip install 'convex-mosaics\[dask\]'"):
        run_tasks(line_mosaic, [{"lines": 3, "trials": 1}], dask="local")


def test_an_empty_sweep_is_fine(tmp_path):
    res = run_tasks(line_mosaic, [], store=tmp_path / "s")
    assert res.counts_line() == "0 tasks: 0 reused, 0 computed, 0 failed" and res.ok


def test_a_worker_that_dies_fails_its_tasks_not_the_sweep(tmp_path):
    params = [{"lines": 4, "trials": 5, "crash": True}] + [{"lines": k, "trials": 5} for k in range(5, 12)]
    res = run_tasks(line_mosaic, params, workers=2, store=tmp_path / "s", progress=False)
    assert res.errors[0].startswith("a worker process died")
    assert res.results[-1]["lines"] == 11 and res.n_computed >= 4
    again = run_tasks(line_mosaic, params[1:], workers=2, store=tmp_path / "s", progress=False)
    assert again.ok and again.n_reused == res.n_computed and again.n_computed == 7 - res.n_computed


def test_shared_sweep_options():
    import argparse

    from mosaicrun._common import add_sweep_options, sweep_kwargs

    parser = argparse.ArgumentParser()
    add_sweep_options(parser)
    args = parser.parse_args(["--workers", "3", "--store", "runs/x", "--dask", "local"])
    assert sweep_kwargs(args) == {"workers": 3, "store": "runs/x", "dask": "local"}
    assert sweep_kwargs(parser.parse_args([])) == {"workers": 1, "store": None, "dask": None}


def interrupted_at_three(params, seed):
    if params["i"] == 3:
        raise KeyboardInterrupt  # as Ctrl-C would, in the runner's own process
    return {"i": params["i"]}


def test_ctrl_c_says_what_is_saved_and_the_rerun_resumes(tmp_path):
    from mosaicrun.sweep import SweepInterrupted

    params = [{"i": i} for i in range(6)]
    with pytest.raises(SweepInterrupted, match=r"3 of 6 tasks are finished in .*; rerun the same command"):
        run_tasks(interrupted_at_three, params, store=tmp_path / "s", progress=False)
    assert not list((tmp_path / "s" / "claims").iterdir())
    res = run_tasks(interrupted_at_three, params[:3] + params[4:], store=tmp_path / "s", progress=False)
    assert (res.n_reused, res.n_computed) == (3, 2)


def test_a_dask_address_that_is_not_one():
    pytest.importorskip("distributed")
    with pytest.raises(MosaicValueError, match="--dask takes 'local' or a scheduler address"):
        run_tasks(line_mosaic, [{"lines": 3, "trials": 1}], dask="nonsense")


def live_members(pgid: int) -> list[int]:
    """Processes of a process group that are not zombies (Linux /proc)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            out.append(int(stat.parent.name))
    return out


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
def test_workers_do_not_outlive_a_runner_killed_alone(tmp_path):
    store = tmp_path / "store"
    proc = subprocess.Popen(demo_cmd(store, tmp_path / "summary.json", "--workers", "2"), cwd=ROOT,
                            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while n_finished(store) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
        assert proc.poll() is None, "the sweep finished before it could be killed"
        assert len(live_members(proc.pid)) >= 3  # the runner and its two workers
        os.kill(proc.pid, signal.SIGKILL)  # the runner alone, not its group
        proc.wait()
        deadline = time.monotonic() + 10
        while live_members(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = {pid: Path(f"/proc/{pid}/cmdline").read_bytes()[:120] for pid in live_members(proc.pid)}
        assert left == {}
    finally:
        for pid in live_members(proc.pid):
            os.kill(pid, signal.SIGKILL)


def test_an_unreachable_dask_scheduler_is_one_line(monkeypatch):
    pytest.importorskip("distributed")
    import socket

    from globalchart.errors import MosaicInputError
    from mosaicrun import _backends

    with socket.socket() as sock:  # a port nobody listens on
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    monkeypatch.setattr(_backends, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(MosaicInputError, match=f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}"):
        run_tasks(line_mosaic, [{"lines": 3, "trials": 1}], dask=f"tcp://127.0.0.1:{port}")
