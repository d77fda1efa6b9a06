"""``mosaic analyze FOLDER``: the images of a folder through the sweep runner (one report each, a summary).

Private to :mod:`mosaicrun.commands.analyze`, whose :func:`~mosaicrun.commands.analyze.analyze_task`
stays the task function (a store keys tasks by its name).
"""

from __future__ import annotations


def run_folder(folder, args) -> int:
    """``mosaic analyze FOLDER``: every image through the sweep runner, one report each and a summary."""
    import json
    from pathlib import Path

    from globalchart._io import atomic_write_text
    from globalchart.errors import MosaicInputError
    from globalchart.report import Report, write_report
    from mosaic2d.image_io import IMAGE_SUFFIXES

    from .._common import print_sweep_outcome, summary_line, sweep_kwargs
    from ..sweep import run_tasks
    from .analyze import _IMAGE_OPTIONS, _check_outputs, _note, analyze_task

    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES)
    broken = sorted(p for p in folder.iterdir() if p.is_symlink() and not p.exists()
                    and p.suffix.lower() in IMAGE_SUFFIXES)
    if args.overlay:  # overlays written into the folder itself are this command's output, not photos
        made = {(Path(args.overlay) / f"{n}_overlay.png").resolve() for n in output_names(files).values()}
        files = [f for f in files if f.resolve() not in made]
    if not files:
        raise MosaicInputError(f"folder {folder} holds no images ({', '.join(IMAGE_SUFFIXES)})")
    ours = {Path(d).resolve() for d in (args.json, args.tables, args.overlay, args.store) if d and d != "-"}
    subs = [p for p in folder.iterdir() if p.is_dir() and not p.name.startswith(".") and p.resolve() not in ours]
    if subs:  # one level only: a survey's subfolders may hold other runs' outputs
        _note(f"note: {len(subs)} subfolder(s) of {folder} not read (first: {subs[0].name}); a folder is read "
              "one level deep: give a subfolder to read its images")
    if args.label:
        raise MosaicInputError("--label names one report; a folder gives one report per image (named by file)")
    if args.json == "-":
        raise MosaicInputError("with a folder, --json names a folder for the reports (not '-')")
    _check_outputs(args, folder=True)
    outs = {k: Path(v) for k, v in (("json", args.json), ("tables", args.tables), ("overlay", args.overlay))
            if v}
    names = output_names(files)
    if args.store:  # a store that cannot be made is refused before any output folder is
        from globalchart._io import check_distinct, check_folder

        from ..store import STORE_PARTS

        check_folder(args.store, "--store")
        # reports beside the store: one of store.png's, a report named store.json, would replace its marker
        reports = [f"{n}.json" for n in names.values()] + ["summary.json", "summary.csv"]
        check_distinct(files=[("--json", outs["json"] / r) for r in reports] if "json" in outs else [],
                       folders=[("--store", args.store, STORE_PARTS)])
    for d in outs.values():
        d.mkdir(parents=True, exist_ok=True)
    options = {k: getattr(args, k, None) for k in _IMAGE_OPTIONS}
    # the file's content is part of the task: an image replaced under the same name is analysed again
    tasks = [{"file": str(f.resolve()), "sha256": _digest(f), "options": options,
              "tables": str((outs["tables"] / names[f]).resolve()) if "tables" in outs else None,
              "overlay": str((outs["overlay"] / f"{names[f]}_overlay.png").resolve()) if "overlay" in outs
              else None}
             for f in files]
    try:
        res = run_tasks(analyze_task, tasks, seed=args.seed, desc="images", **sweep_kwargs(args))
    except KeyboardInterrupt as exc:
        if args.store:
            raise  # the sweep's own message: what is saved and how to resume
        raise KeyboardInterrupt("no report was written (reports and summary come at the end); rerun with "
                                "--store DIR to keep each image's result as it finishes and resume") from exc
    if args.store:
        print_sweep_outcome(res, what="image", failures=False)   # each skipped image is named below
        # a task read back from the store wrote its tables and overlay when it ran; rebuild those since removed
        redo = [t for t, err in zip(tasks, res.errors) if err is None and _outputs_missing(t)]
        for t in redo:
            analyze_task(t, args.seed)
        if redo:
            _note(f"note: rebuilt the tables or overlays of {len(redo)} image(s) read back from the store")
    # every file is written before the first line is printed: a reader that leaves early (`| head`)
    # cannot cut the run short between two reports, or before the summary
    lines = []
    rows, failed = [], [{"file": p.name, "error": "a broken link (its target does not exist)"} for p in broken]
    for row in failed:
        _note(f"{row['file']}: skipped: {row['error']}")
    for f, result, err in zip(files, res.results, res.errors):
        if err is not None:
            failed.append({"file": f.name, "error": err})
            _note(f"{f.name}: skipped: {err}")
            continue
        rep = Report.from_dict(result)
        if names[f] != f.stem:  # a.png beside a.tif: the label names the file, as the report's name does
            rep = rep.replace(label=f.name)
        if "json" in outs:
            write_report(rep, outs["json"] / f"{names[f]}.json")
        lines.append(summary_line(rep))
        rows.append({"file": f.name, "n_mean": rep.n_mean, "v_mean": rep.v_mean, "v_formula": rep.v_formula,
                     "p": rep.p, "n_nodes": rep.n_nodes, "n_cells": rep.n_cells, "intervals": rep.intervals,
                     "reader": rep.params.get("reader", ""), "warnings": list(rep.warnings)})
    summary = {"folder": str(folder), "analyzed": len(rows), "failed": failed, "reports": rows,
               "tasks": {"reused": res.n_reused, "computed": res.n_computed, "failed": res.n_failed}}
    if "json" in outs:
        atomic_write_text(outs["json"] / "summary.json", json.dumps(summary, indent=2) + "\n")
        import csv
        import io

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["file", "n_mean", "v_mean", "v_formula", "p", "n_nodes", "n_cells", "reader", "error",
                    "warnings"])
        for r in rows:  # the warnings (short edges, zeros for nothing measured ...) travel with the numbers
            w.writerow([r["file"], f"{r['n_mean']:.6g}", f"{r['v_mean']:.6g}", f"{r['v_formula']:.6g}",
                        f"{r['p']:.6g}", r["n_nodes"], r["n_cells"], r["reader"], "", " | ".join(r["warnings"])])
        for r in failed:  # every image of the folder has its row, the skipped ones with the reason
            w.writerow([r["file"], "", "", "", "", "", "", "", r["error"], ""])
        atomic_write_text(outs["json"] / "summary.csv", buf.getvalue())
    total = len(files) + len(broken)
    for line in lines:
        print(line)
    print(f"{len(rows)} of {total} image(s) analyzed" + (f"; {len(failed)} skipped" if failed else ""))
    if not rows:
        raise MosaicInputError(f"no image in {folder} could be analyzed (first: {failed[0]['error']})")
    if failed:  # as the ensemble commands: a failed task is an error (exit 2), here after the others' output
        first = failed[0]
        kept = "; the other reports and the summary are written" if "json" in outs else ""
        hint = (f"; fix or remove them and rerun with --store {args.store} to analyse only those"
                if args.store else "")
        raise MosaicInputError(f"{len(failed)} of {total} images failed, the first ({first['file']}) with: "
                               f"{first['error']}{kept}{hint}")
    return 0


def output_names(files) -> dict:
    """Base name of each image's outputs: its stem, or its whole name where stems repeat (a.png, a.jpg)."""
    from collections import Counter

    stems = Counter(f.stem for f in files)
    names = {f: f.stem if stems[f.stem] == 1 else f.name.replace(".", "_") for f in files}
    # a.png + a.tif + a_png.png: "a_png" twice; number what still repeats, in file order
    seen: Counter = Counter()
    taken = Counter(names.values())
    for f in sorted(files):
        if taken[names[f]] > 1:
            seen[names[f]] += 1
            names[f] = f"{names[f]}_{seen[names[f]]}"
    if len(set(names.values())) < len(names):  # (a_png_1.png beside the above): never one report for two
        from globalchart.errors import MosaicInputError

        dup = next(n for n, c in Counter(names.values()).items() if c > 1)
        raise MosaicInputError(f"two images of the folder would share the report name {dup!r}; rename one")
    return names


def _digest(path) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _outputs_missing(task) -> bool:
    from pathlib import Path

    return bool((task["overlay"] and not Path(task["overlay"]).exists())
                or (task["tables"] and not (Path(task["tables"]) / "cells.csv").exists()))
