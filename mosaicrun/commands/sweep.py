"""``mosaic sweep``: look after a sweep store (what is done, failed, pending; clear failures)."""

from __future__ import annotations

NAME = "sweep"
HELP = "inspect or tidy a sweep store made with --store (status, clean)"
EXAMPLE = "mosaic sweep status runs/cut-store"


def add_arguments(parser) -> None:
    from .._common import add_json_option

    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    st = sub.add_parser("status", help="done / failed / pending tasks of each sweep, with failures' errors",
                        description="Done, failed and pending tasks of every sweep in the store; "
                                    "each failure with its one-line error.")
    st.add_argument("store", metavar="DIR", help="the store folder given to --store")
    st.add_argument("--all", action="store_true", help="list every failure, not only the first 20")
    add_json_option(st)
    cl = sub.add_parser("clean", help="forget failures (they become pending) and remove leftovers of "
                                      "killed runs; finished tasks are kept",
                        description="Delete failure records (the tasks become pending; a rerun retries "
                                    "failures anyway), temporary files of dead runners and unheld claims.")
    cl.add_argument("store", metavar="DIR", help="the store folder given to --store")


def run(args) -> int:
    from pathlib import Path

    from globalchart.errors import MosaicInputError

    from ..store import STORE_PARTS, SweepStore

    path = Path(args.store)
    if not path.is_dir():
        raise MosaicInputError(f"no sweep store at {path} (not a folder)")
    if getattr(args, "json", None) and args.json != "-":  # (status only) a report over the store's own files
        from globalchart._io import check_distinct, check_writable

        check_writable(args.json)
        check_distinct(files=[("--json", args.json)], inputs=[(None, path / part) for part in STORE_PARTS])
    store = SweepStore(path, create=False)
    if args.action == "clean":
        removed = store.clean_stale()
        n = store.remove_failed()
        print(f"{path}: removed {n} failure record(s), {removed['temporary']} temporary file(s), "
              f"{removed['claims']} stale claim(s)")
        return 0
    return _status(store, args)


def _status(store, args) -> int:
    sweeps = store.status()
    if args.json:
        import json

        from globalchart._io import atomic_write_text

        data = {"store": str(store.path), "sweeps": [
            {"sweep": s.sweep_id, "function": s.function, "version": s.version, "seed": s.seed,
             "desc": s.desc, "n_tasks": len(s.tasks),
             **{state: s.count(state) for state in ("done", "failed", "pending", "corrupt")},
             "failures": [{"index": t.index, "key": t.key, "params": t.params, "error": t.error}
                          for t in s.tasks if t.state == "failed"]} for s in sweeps]}
        text = json.dumps(data, indent=2) + "\n"
        if args.json == "-":
            print(text, end="")
            return 0
        atomic_write_text(args.json, text)
    if not sweeps:
        print(f"{store.path}: no sweeps recorded yet")
        return 0
    for s in sweeps:
        label = f" ({s.desc})" if s.desc else ""
        print(f"sweep {s.sweep_id}{label}: {s.function}, version {s.version}, seed {s.seed}, "
              f"{len(s.tasks)} tasks")
        line = f"  done {s.count('done')}, failed {s.count('failed')}, pending {s.count('pending')}"
        if s.count("corrupt"):
            line += f", corrupt {s.count('corrupt')} (recomputed on the next run)"
        print(line)
        failed = [t for t in s.tasks if t.state == "failed"]
        shown = failed if args.all else failed[:20]
        for t in shown:
            params = ", ".join(f"{k}={v}" for k, v in t.params.items())
            print(f"  failed task {t.index} ({params}): {t.error}")
        if len(failed) > len(shown):
            print(f"  … {len(failed) - len(shown)} more failures (--all lists them)")
    return 0
