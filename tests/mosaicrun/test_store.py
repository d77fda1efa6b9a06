"""The sweep store: checksums, repair, resume, claims, stale leftovers, status and clean."""

import base64
import hashlib
import io
import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import globalchart
from globalchart.errors import MosaicInputError
from mosaicrun._demo_tasks import line_mosaic
from mosaicrun.cli import main
from mosaicrun.store import StoreWarning, SweepStore
from mosaicrun.sweep import plan_tasks, run_tasks

PARAMS = [{"lines": k, "trials": 20} for k in (3, 4, 5, 6, 7)]


def tree(path: Path) -> dict:
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def sweep(store, params=PARAMS, func=line_mosaic):
    return run_tasks(func, params, seed=4, store=store, progress=False)


@pytest.fixture
def done_store(tmp_path):
    store = tmp_path / "store"
    res = sweep(store)
    assert (res.n_reused, res.n_computed) == (0, 5)
    return store, res


def task_file(store, res, i) -> Path:
    return store / "tasks" / f"{res.tasks[i].key}.json"


def test_rerun_reads_everything_back(done_store):
    store, first = done_store
    before = tree(store)
    again = sweep(store)
    assert (again.n_reused, again.n_computed, again.n_failed) == (5, 0, 0)
    assert again.counts_line() == "5 tasks: 5 reused, 0 computed, 0 failed"
    assert tree(store) == before
    for a, b in zip(first.results, again.results):
        assert np.array_equal(a["crossings"], b["crossings"]) and a["crossings"].dtype == np.int64


@pytest.mark.parametrize("damage", ["truncate", "flip", "empty", "garbage"])
def test_damaged_task_file_is_detected_named_and_recomputed(done_store, damage):
    store, res = done_store
    before = tree(store)
    path = task_file(store, res, 2)
    raw = path.read_bytes()
    if damage == "truncate":
        path.write_bytes(raw[: len(raw) // 2])
    elif damage == "flip":  # same length, one digit of the result changed
        i = raw.rindex(b'"mean_crossings":') + len(b'"mean_crossings":')
        path.write_bytes(raw[:i] + (b"7" if raw[i:i + 1] != b"7" else b"8") + raw[i + 1:])
    elif damage == "empty":
        path.write_bytes(b"")
    else:
        path.write_bytes(b"\xff\xfe not json")
    status = SweepStore(store).status()[0]
    assert (status.count("corrupt"), status.count("done")) == (1, 4)
    with pytest.warns(StoreWarning, match=path.name):
        again = sweep(store)
    assert (again.n_reused, again.n_computed) == (4, 1)
    assert tree(store) == before


def test_a_file_smuggling_a_pickle_is_refused_without_unpickling(done_store):
    store, res = done_store
    path = task_file(store, res, 0)
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.array([{"evil": 1}], dtype=object), allow_pickle=True)
    record = json.loads(path.read_text())["record"]
    record["result"]["crossings"] = {"__ndarray__": base64.b64encode(buf.getvalue()).decode()}
    # a correct checksum: only allow_pickle=False stands between the file and pickle.loads
    body = json.dumps(record, sort_keys=True, separators=(",", ":"))
    path.write_text(f'{{"sha256":"{hashlib.sha256(body.encode()).hexdigest()}","record":{body}}}\n')
    assert SweepStore(store).load_done(res.tasks[0].key, repair=False) is None
    with pytest.warns(StoreWarning, match=path.name):
        assert sweep(store).n_computed == 1


def flaky(params, seed):
    """Fails while the file named by params['marker'] exists."""
    if Path(params["marker"]).exists():
        raise RuntimeError("marker present\nsecond line")
    return {"value": int(seed % 1000)}


def test_failed_tasks_are_retried_and_finished_ones_are_not(tmp_path):
    marker = tmp_path / "marker"
    marker.touch()
    params = [{"marker": str(marker), "i": i} for i in range(3)] + [{"marker": str(tmp_path / "none"), "i": 9}]
    first = sweep(tmp_path / "s", params, flaky)
    assert (first.n_computed, first.n_failed) == (1, 3)
    assert first.errors[0] == "RuntimeError: marker present second line"
    status = SweepStore(tmp_path / "s").status()[0]
    assert [t.state for t in status.tasks] == ["failed"] * 3 + ["done"]
    assert status.tasks[0].error == first.errors[0]
    marker.unlink()
    second = sweep(tmp_path / "s", params, flaky)
    assert (second.n_reused, second.n_computed, second.n_failed) == (1, 3, 0)
    assert not list((tmp_path / "s" / "tasks").glob("*.failed.json"))
    assert [r["value"] for r in second.results] == [t.seed % 1000 for t in second.tasks]


def test_a_new_package_version_recomputes(done_store, monkeypatch):
    store, res = done_store
    monkeypatch.setattr(globalchart, "__version__", "99.0")
    again = sweep(store)
    assert (again.n_reused, again.n_computed) == (0, 5)
    assert {t.key for t in again.tasks}.isdisjoint(t.key for t in res.tasks)
    assert len(SweepStore(store).status()) == 2  # both sweeps are listed


def test_leftovers_of_dead_runners_are_removed(done_store):
    store, res = done_store
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    from mosaicrun.store import _HOST
    stale = store / "tasks" / f".tmp~{dead}~abcd~{_HOST}~{res.tasks[0].key}.json"
    mine = store / "tasks" / f".tmp~{os.getpid()}~abcd~{_HOST}~{res.tasks[1].key}.json"
    stale.write_text("half a fi")
    mine.write_text("being written")
    orphan = store / "claims" / f"{res.tasks[2].key}.lock"
    orphan.write_text("some host 123\n")
    assert sweep(store).n_reused == 5
    assert not stale.exists() and mine.exists() and not orphan.exists()


HOLD = """
import sys, time
from mosaicrun.store import SweepStore
claim = SweepStore(sys.argv[1]).claim(sys.argv[2])
print("held" if claim else "busy", flush=True)
time.sleep(60)
"""


def test_a_claim_of_a_killed_runner_does_not_block(tmp_path):
    store = tmp_path / "s"
    SweepStore(store)
    _, tasks = plan_tasks(line_mosaic, PARAMS, seed=4)
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(store), tasks[1].key], stdout=subprocess.PIPE,
                              text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        assert SweepStore(store).claim(tasks[1].key) is None  # a live runner holds it
        # the runner computes the others and waits for task 1 until its holder dies
        killer = threading.Timer(0.5, holder.kill)
        killer.start()
        res = sweep(store)
        killer.join()
    finally:
        holder.kill()
        holder.wait()
        holder.stdout.close()
    assert (res.n_computed, res.n_failed) == (5, 0)
    assert res.results[1]["lines"] == 4


def test_folders_that_are_not_stores_are_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(MosaicInputError, match="not a sweep store and not empty"):
        SweepStore(tmp_path)
    with pytest.raises(MosaicInputError, match="is a file"):
        SweepStore(tmp_path / "notes.txt")
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "store.json").write_text('{"format": "something else"}')
    with pytest.raises(MosaicInputError, match="does not describe a sweep store"):
        SweepStore(bad)
    with pytest.raises(MosaicInputError, match="no store.json"):
        SweepStore(tmp_path / "new", create=False)


def test_sweep_status_and_clean_commands(tmp_path, capsys):
    marker = tmp_path / "marker"
    marker.touch()
    params = [{"marker": str(marker), "i": i} for i in range(2)] + [{"marker": "/nonexistent", "i": 5}]
    sweep(tmp_path / "s", params, flaky)
    assert main(["sweep", "status", str(tmp_path / "s")]) == 0
    out = capsys.readouterr().out
    assert "3 tasks" in out and "done 1, failed 2, pending 0" in out
    assert "failed task 0" in out and "RuntimeError: marker present second line" in out
    assert main(["sweep", "status", str(tmp_path / "s"), "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["sweeps"][0]["failed"] == 2 and data["sweeps"][0]["failures"][1]["index"] == 1
    assert main(["sweep", "clean", str(tmp_path / "s")]) == 0
    assert "removed 2 failure record(s)" in capsys.readouterr().out
    assert main(["sweep", "status", str(tmp_path / "s")]) == 0
    assert "done 1, failed 0, pending 2" in capsys.readouterr().out
    assert main(["sweep", "status", str(tmp_path / "nothing")]) == 2
    assert "no sweep store at" in capsys.readouterr().err


def test_sweep_commands_on_a_hostile_store_give_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "store.json").write_bytes(b"\x00\xff" * 1000)
    for action in ("status", "clean"):
        assert main(["sweep", action, str(bad)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "does not describe a sweep store" in err
    assert sorted(p.name for p in bad.iterdir()) == ["store.json"]  # nothing written


def test_print_sweep_outcome(tmp_path, capsys):
    from mosaicrun._common import print_sweep_outcome

    params = [{"lines": 3, "trials": 1, "fail": True}] * 3 + [{"lines": 3, "trials": 1}]
    res = run_tasks(line_mosaic, params, store=tmp_path / "s", progress=False)
    print_sweep_outcome(res, what="realization", max_failures=2)
    out, err = capsys.readouterr()
    assert out == "4 tasks: 0 reused, 1 computed, 3 failed\n"
    assert err.splitlines()[0] == (f"realization 0 (seed {res.tasks[0].seed}) failed: "
                                   "ValueError: task asked to fail (lines=3)")
    assert err.splitlines()[2].startswith("… and 1 more failures; see 'mosaic sweep status")
