"""`mosaic cut --store`: interrupted with Ctrl-C and rerun, it reuses what was finished."""

import json
import signal
import subprocess
import sys
import time

import pytest


def _cmd(store, out, realizations=40):
    return [sys.executable, "-m", "mosaicrun", "cut", "--planes", "20", "--realizations", str(realizations),
            "--seed", "7", "--store", str(store), "--json", str(out)]


def _science(path):
    d = json.loads(path.read_text())
    return {k: d[k] for k in ("f_mean", "v_mean", "n_fragments", "histograms", "intervals")}


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT delivery")
def test_ctrl_c_then_rerun_reuses_finished_realizations(tmp_path):
    store, out = tmp_path / "store", tmp_path / "cut.json"
    proc = subprocess.Popen(_cmd(store, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list((store / "tasks").glob("*.json"))) >= 3 if (store / "tasks").is_dir() else False:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:
        pytest.skip("the run finished before it could be interrupted")
    assert proc.returncode == 130 and "rerun the same command to resume" in err
    assert not out.exists()                      # no half-written report

    rerun = subprocess.run(_cmd(store, out), capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    tasks = json.loads(out.read_text())["tasks"]
    assert tasks["reused"] >= 3 and tasks["reused"] + tasks["computed"] == 40 and tasks["failed"] == 0

    fresh = tmp_path / "fresh.json"
    subprocess.run(_cmd(tmp_path / "store2", fresh), check=True, capture_output=True, timeout=300)
    assert _science(out) == _science(fresh)       # the same ensemble, interrupted or not

    again = subprocess.run(_cmd(store, out, realizations=50), capture_output=True, text=True, timeout=300)
    assert json.loads(out.read_text())["tasks"] == {"tasks": 50, "reused": 40, "computed": 10, "failed": 0}


def test_stores_of_the_same_seed_are_the_same_bytes(tmp_path):
    # docs/sweeps.md: same seed, same stored bytes, whatever the worker count (a task's run time was
    # stored in its result, so every task file differed)
    from mosaicrun.cli import main

    for name, workers in (("one", "1"), ("two", "2")):
        assert main(["cut", "--planes", "8", "--realizations", "6", "--seed", "3", "--store", str(tmp_path / name),
                     "--workers", workers, "--json", str(tmp_path / f"{name}.json")]) == 0
    one = sorted((tmp_path / "one" / "tasks").glob("*.json"))
    two = sorted((tmp_path / "two" / "tasks").glob("*.json"))
    assert [p.name for p in one] == [p.name for p in two] and len(one) == 6
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(one, two))


def test_a_corrupt_task_file_is_one_warning_line(tmp_path):
    import subprocess
    import sys

    # a fresh process: the warning filters are the command line's own, not the test runner's
    argv = [sys.executable, "-c", "from mosaicrun.cli import main; raise SystemExit(main())", "cut", "--planes", "8",
            "--realizations", "4", "--seed", "1", "--store", str(tmp_path / "s"), "--json", str(tmp_path / "r.json")]
    assert subprocess.run(argv, capture_output=True).returncode == 0
    task = sorted((tmp_path / "s" / "tasks").glob("*.json"))[0]
    task.write_bytes(task.read_bytes()[:50])               # truncated, as by a full disk
    run = subprocess.run(argv, capture_output=True, text=True)
    assert run.returncode == 0
    err = [line for line in run.stderr.splitlines() if line.strip() and "tasks:" not in line]  # the counts line
    assert len(err) == 1 and err[0].startswith("mosaic: warning: sweep store:")
