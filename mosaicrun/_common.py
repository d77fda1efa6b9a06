"""Pieces every subcommand shares: the --json option, report output, the progress bar."""

from __future__ import annotations

import argparse
import sys


def add_json_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", metavar="PATH", help="write the report as JSON ('-' for stdout)")


def add_seed_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=nonneg_int, default=0,
                        help="random seed, a whole number ≥ 0 (default 0): the same seed gives the same results "
                             "(timings aside)")


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def nonneg_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 0, got {value}")
    return value


def bootstrap_count(text: str) -> int:
    """--bootstrap N: 0, or enough resamples for a 95 % interval (globalchart._checks.check_bootstrap)."""
    from globalchart._checks import check_bootstrap
    from globalchart.errors import MosaicError

    value = nonneg_int(text)
    try:
        return check_bootstrap(value, "--bootstrap")
    except MosaicError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def nonneg_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number ≥ 0, got {text!r}") from None
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number ≥ 0, got {text}")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got {text}")
    return value


def emit_report(report, json_path) -> None:
    """Write the report where --json says, and a short summary on stdout (on stderr with ``--json -``);
    its warnings on stderr.

    The warnings (no interior cell, free crack tips, a CRS in degrees ...) are what a user must see
    even when the summary looks like numbers; they go to stderr as ``note:`` lines, so stdout and
    ``--json -`` stay clean.
    """
    import sys

    from globalchart.report import write_report

    if json_path:
        write_report(report, json_path)
    if json_path != "-":
        print(summary_line(report))
    else:  # stdout holds the JSON alone; the line a user reads goes beside the notes
        sys.stderr.write(summary_line(report) + "\n")
    for w in report.warnings:
        sys.stderr.write(f"note: {w}\n")


def summary_line(report) -> str:
    r = report
    if r.kind == "polyhedral":
        core = f"f̄ = {r.f_mean:.3f}, v̄ = {r.v_mean:.3f}, fragments = {r.n_fragments}"
    else:
        core = (f"n̄ = {r.n_mean:.3f}, v̄ = {r.v_mean:.3f} (formula {r.v_formula:.3f}), p = {r.p:.3f}, "
                f"nodes = {r.n_nodes}, cells = {r.n_cells}")
        if r.kind == "spherical":
            core += f", μ = {r.mu:.4f}, V−E+F = {r.euler}"
    from globalchart.report import empty_reason

    empty = empty_reason(r)
    if empty:
        core += f" ({empty}: the means are placeholder zeros)"
    att = f"; nearest attractor {r.attractor['name']} at {r.attractor['distance']:.3f}" if r.attractor else ""
    label = f"{r.label}: " if r.label else ""
    return label + core + att


def progress(iterable=None, *, total=None, desc: str = "", unit: str = "it", initial: int = 0):
    """A tqdm progress bar on a terminal, silent otherwise (CI logs, pipes).

    ``initial`` counts work done before (a resumed sweep), kept out of the rate and ETA.
    """
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=desc, unit=unit, disable=not sys.stderr.isatty(),
                dynamic_ncols=True, leave=False, initial=initial)


def add_sweep_options(parser: argparse.ArgumentParser) -> None:
    """--workers, --store, --dask: the options of every command that runs an ensemble."""
    group = parser.add_argument_group("sweep (ensembles; see docs/sweeps.md)")
    group.add_argument("--workers", type=positive_int, default=1, metavar="N",
                       help="local worker processes (default 1: run in this process); with --dask local, "
                            "the size of the local Dask cluster")
    group.add_argument("--store", metavar="DIR",
                       help="resumable store: each finished task is saved there at once; rerunning the same "
                            "command reads finished tasks back and computes only the rest")
    group.add_argument("--dask", metavar="ADDRESS",
                       help="run on Dask: 'local' for a LocalCluster or a scheduler address such as "
                            "tcp://host:8786 (needs pip install 'convex-mosaics[dask]')")


def sweep_kwargs(args) -> dict:
    """The keyword arguments of ``mosaicrun.sweep.run_tasks`` from the options above."""
    return {"workers": args.workers, "store": args.store, "dask": args.dask}


def print_sweep_outcome(result, *, what: str = "task", max_failures: int = 10, failures: bool = True) -> None:
    """The counts line of a sweep on stdout, and its failures (one line each) on stderr.

    ``failures=False``: the caller names each failure itself (by file, not by task index and seed).
    """
    print(result.counts_line())
    failed = [(t, e) for t, e in zip(result.tasks, result.errors) if e is not None] if failures else []
    for t, err in failed[:max_failures]:
        sys.stderr.write(f"{what} {t.index} (seed {t.seed}) failed: {err}\n")
    if len(failed) > max_failures:
        sys.stderr.write(f"… and {len(failed) - max_failures} more failures"
                         + (f"; see 'mosaic sweep status {result.store}'" if result.store else "") + "\n")
