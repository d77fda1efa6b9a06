"""The `mosaic` command: help is light, bad input is one line and exit 2, chart and demo work."""

import json
import subprocess
import sys

import pytest

from globalchart import planar_report, polyhedral_report, write_report
from mosaicrun.cli import command_modules, main


def _run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "mosaicrun", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def test_help_imports_nothing_heavy():
    code = ("import sys; from mosaicrun.cli import build_parser; build_parser(); "
            "heavy = [m for m in ('numpy', 'matplotlib', 'scipy', 'cv2', 'skimage', 'shapely', 'trimesh') "
            "if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("mod", command_modules(), ids=lambda m: m.NAME)
def test_every_subcommand_has_help_with_example(mod, capsys):
    assert main([mod.NAME, "--help"]) == 0
    out = capsys.readouterr().out
    assert "example:" in out and f"mosaic {mod.NAME}" in out


def test_bad_arguments_one_line_exit_2(capsys):
    assert main(["chart"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err
    assert main(["no-such-command"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_chart_skips_folder_summaries_and_empty_reports(tmp_path, capsys):
    # `mosaic chart reports/*.json` on a folder run: its summary.json, and a mosaic with no interior
    # cell (placeholder zeros), are skipped with a note, the real report placed
    a, empty, summary = tmp_path / "a.json", tmp_path / "cross.json", tmp_path / "summary.json"
    write_report(planar_report([3, 3, 3, 2], [1, 1, 1, 0], [6, 5], mode="geometric"), a)
    write_report(planar_report([4], [1], [], mode="geometric"), empty)
    summary.write_text(json.dumps({"folder": "x", "analyzed": 1, "failed": [], "reports": []}))
    assert main(["chart", str(a), str(empty), str(summary), "--out", str(tmp_path / "c.png")]) == 0
    out = capsys.readouterr()
    assert "(1 of 3 report(s) placed, 2 skipped)" in out.out
    assert "skipped" in out.err and "summary of a folder" in out.err and "nothing to place" in out.err


def test_chart_on_two_reports(tmp_path):
    a = tmp_path / "mud.json"
    b = tmp_path / "cut.json"
    write_report(planar_report([3, 3, 3, 2], [1, 1, 1, 0], [6, 5], mode="geometric"), a)
    write_report(polyhedral_report([6, 7], [8, 10]), b)
    out = tmp_path / "chart.png"
    r = _run("chart", str(a), str(b), "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("args,match", [
    (["chart", "missing.json", "--out", "c.png"], "does not exist"),
    (["chart", "bad.json", "--out", "c.png"], "not a JSON report"),
    (["chart", "--out", "c.jpg"], ".png or .svg"),
    (["chart", "--out", "bad.json/c.png"], "bad.json is a file, not a folder"),
    (["chart", "--out", "c.png", "--panels", "cubic"], "unknown chart"),
])
def test_chart_bad_input(tmp_path, args, match):
    (tmp_path / "bad.json").write_text("{oops")
    r = _run(*args, cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and match in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "c.png").exists()


def test_demo_writes_reports_and_charts(tmp_path):
    r = _run("demo", "--out", str(tmp_path / "d"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "d" / "reference_charts.png").stat().st_size > 10_000
    assert (tmp_path / "d" / "global_chart.png").stat().st_size > 10_000
    for p in (tmp_path / "d").glob("*.json"):
        assert "kind" in json.loads(p.read_text())


def test_closed_pipe_is_not_an_error():
    # stdout is a pipe whose reader has gone (as with `mosaic ... | head`)
    code = ("import os, sys; r, w = os.pipe(); os.close(r); os.dup2(w, 1); "
            "from mosaicrun.cli import main; sys.exit(main(['--version']))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0
    assert "internal error" not in out.stderr and "Traceback" not in out.stderr, out.stderr


def test_chart_grows_its_axes_and_names_what_it_cannot_draw(tmp_path, capsys):
    from globalchart.charts import chart_figure
    from globalchart.report import Report, read_report, write_report

    # a 3D report beyond the Euler plane's default extent (f̄ = 20, on v = 2f − 4) is drawn, in view
    far = Report(kind="polyhedral", label="far", f_mean=20.0, v_mean=36.0, n_fragments=10)
    fig = chart_figure([far], panels=["euler"])
    ax = fig.axes[0]
    assert ax.get_xlim()[1] > 20 and ax.get_ylim()[1] > 36
    # a planar report on the Euler panel alone has no point there: said so, not counted as placed
    path = tmp_path / "far.json"
    write_report(far, path)
    flat = tmp_path / "flat.json"
    write_report(Report(kind="planar", label="flat", n_mean=3.0, v_mean=6.0, p=1.0, n_nodes=10, n_cells=5), flat)
    assert read_report(flat).kind == "planar"
    assert main(["chart", str(path), str(flat), "--panels", "euler", "--out", str(tmp_path / "c.png")]) == 0
    cap = capsys.readouterr()
    assert "(1 of 2 report(s) placed, 1 not on these panels)" in cap.out and "flat (planar) has no point on the chosen panels" in cap.err


def test_chart_says_why_a_3d_dem_report_is_left_off_and_counts_it(tmp_path, capsys):
    from globalchart.report import Report, write_report

    dem3 = tmp_path / "dem3.json"
    write_report(Report(kind="polyhedral", label="dem", n_fragments=40, pattern="voronoi"), dem3)
    flat = tmp_path / "flat.json"
    write_report(Report(kind="planar", label="flat", n_mean=3.0, v_mean=6.0, p=1.0, n_nodes=10, n_cells=5), flat)
    assert main(["chart", str(dem3), str(flat), "--out", str(tmp_path / "c.png")]) == 0
    cap = capsys.readouterr()
    assert "(1 of 2 report(s) placed, 1 skipped)" in cap.out
    assert "3D DEM report gives its pattern (voronoi)" in cap.err


def test_chart_skips_a_generator_map_and_refuses_when_nothing_lands_on_the_panels(tmp_path, capsys):
    import json

    from globalchart.report import Report, write_report

    gen = tmp_path / "gen.json"
    gen.write_text(json.dumps({"kind": "generator", "points": []}))
    flat = tmp_path / "flat.json"
    write_report(Report(kind="planar", label="flat", n_mean=3.0, v_mean=6.0, p=1.0, n_nodes=10, n_cells=5), flat)
    assert main(["chart", str(gen), str(flat), "--out", str(tmp_path / "c.png")]) == 0
    cap = capsys.readouterr()
    assert "(1 of 2 report(s) placed, 1 skipped)" in cap.out and "pattern generator's map" in cap.err
    assert "its picture is `mosaic generator --out`" in cap.err   # the option that draws it
    # a planar report on the Euler panel alone: nothing to draw, refused like an all-skipped chart
    assert main(["chart", str(flat), "--panels", "euler", "--out", str(tmp_path / "e.png")]) == 2
    assert not (tmp_path / "e.png").exists()


def test_messages_and_docs_name_only_options_the_command_has():
    # `mosaic chart` once pointed at `mosaic generator --plot`, an option that never existed
    import argparse
    import re
    from pathlib import Path

    from mosaicrun.cli import build_parser

    parser, _ = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))

    def options(p):
        found = {"--help"}
        for a in p._actions:
            found.update(a.option_strings)
            if isinstance(a, argparse._SubParsersAction):
                for q in a.choices.values():
                    found |= options(q)
        return found

    known = {name: options(p) for name, p in sub.choices.items()}
    root = Path(__file__).resolve().parents[2]
    packages = ("globalchart", "mosaic2d", "mosaic3d", "dem", "mosaicrun")
    files = [root / "README.md", *(root / "docs").glob("*.md"),
             *(f for p in packages for f in (root / p).rglob("*.py"))]
    wrong = []
    for f in files:
        for i, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            # a command line quoted in a message or a doc: up to the closing quote, backtick or pipe
            for cmd, rest in re.findall(r"mosaic (\w+)([^`'\"|;)\n]*)", line):
                if cmd in known:
                    wrong += [f"{f.relative_to(root)}:{i}: mosaic {cmd} has no {o}"
                              for o in re.findall(r"(?<![\w-])--[a-zA-Z][\w-]*", rest) if o not in known[cmd]]
    assert not wrong, "\n".join(wrong)
