"""``mosaic cut`` as a user runs it."""

import json

import numpy as np
import pytest

from mosaic3d.cells import load_cells
from mosaicrun.cli import main


def _run(args, capsys):
    rc = main(args)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cut_writes_report_cells_and_meshes(tmp_path, capsys):
    rep, npz, exp = tmp_path / "r.json", tmp_path / "c.npz", tmp_path / "meshes"
    rc, out, err = _run(["cut", "--planes", "15", "--realizations", "3", "--seed", "2", "--json", str(rep),
                         "--cells", str(npz), "--export", str(exp), "--limit", "2", "--format", "ply"], capsys)
    assert rc == 0, err
    data = json.loads(rep.read_text())
    assert data["kind"] == "polyhedral" and data["params"]["n_planes"] == 15 and data["params"]["seed"] == 2
    cells = load_cells(npz)
    assert cells.n_cells == data["n_fragments"] == sum(data["fragments_per_realization"])
    assert abs(np.mean(cells.f) - data["f_mean"]) < 1e-12
    assert sorted(np.unique(cells.realization).tolist()) == [0, 1, 2]
    lo, hi = data["intervals"]["f_mean"]
    assert lo <= data["f_mean"] <= hi
    assert data["mass_distribution"]["n"] == cells.n_cells
    assert abs(data["mass_distribution"]["total"] - cells.volume.sum()) < 1e-12
    assert len(list(exp.glob("*.ply"))) == 2
    assert sum(data["histograms"]["f"].values()) == data["n_fragments"]


def test_workers_do_not_change_the_result(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert _run(["cut", "--planes", "12", "--realizations", "3", "--json", str(a)], capsys)[0] == 0
    assert _run(["cut", "--planes", "12", "--realizations", "3", "--json", str(b), "--workers", "2"], capsys)[0] == 0
    ra, rb = json.loads(a.read_text()), json.loads(b.read_text())
    assert ra["histograms"] == rb["histograms"] and ra["mass_distribution"] == rb["mass_distribution"]


def test_output_options_do_not_change_the_mosaic(tmp_path, capsys):
    # the same seed draws the same mosaics with or without --cells, and --keep all averages those mosaics
    plain, cells, all_ = (tmp_path / f"{k}.json" for k in ("plain", "cells", "all"))
    base = ["cut", "--planes", "14", "--realizations", "2", "--seed", "4"]
    assert _run(base + ["--json", str(plain)], capsys)[0] == 0
    assert _run(base + ["--json", str(cells), "--cells", str(tmp_path / "c.npz")], capsys)[0] == 0
    assert _run(base + ["--json", str(all_), "--keep", "all", "--cells", str(tmp_path / "a.npz")], capsys)[0] == 0
    rp, rc, ra = (json.loads(p.read_text()) for p in (plain, cells, all_))
    assert rp["histograms"] == rc["histograms"] and rp["n_fragments"] == rc["n_fragments"]
    assert ra["n_interior"] == rp["n_fragments"] and ra["n_cells_all"] == rp["n_cells_all"]
    everything = load_cells(tmp_path / "a.npz")
    assert everything.n_cells == ra["n_fragments"] == rp["n_cells_all"]


@pytest.mark.parametrize("args, match", [
    (["--planes", "0"], "positive integer"),
    (["--planes", "3.5"], "positive integer"),
    (["--planes", "5", "--realizations", "0"], "positive integer"),
    (["--planes", "1000000"], "max-cells"),
    (["--planes", "40", "--realizations", "100", "--max-cells", "1e5"], "about"),
    (["--planes", "5", "--json", f"{__file__}/dir/r.json"], "is a file, not a folder"),
    (["--planes", "5", "--cells", "out.txt"], ".npz"),
    (["--planes", "5", "--keep", "inside"], "invalid choice"),
])
def test_bad_input_is_one_line_and_exit_2(args, match, capsys):
    rc, out, err = _run(["cut"] + args, capsys)
    assert rc == 2
    assert match in err and len(err.strip().splitlines()) == 1


def test_demo_step(tmp_path):
    from mosaicrun.commands import cut

    reports, pictures = cut.demo(tmp_path)
    data = json.loads(reports[0].read_text())
    assert 5 < data["f_mean"] < 6 and data["n_fragments"] > 1000
    assert pictures[0].stat().st_size > 10_000


def test_break_command(tmp_path, capsys):
    rep = tmp_path / "b.json"
    rc, out, err = _run(["break", "--planes", "10", "--generations", "4", "--realizations", "2",
                         "--min-volume", "1e-5", "--json", str(rep)], capsys)
    assert rc == 0, err
    data = json.loads(rep.read_text())
    assert data["params"]["model"] == "break" and data["params"]["min_volume"] == 1e-5
    assert data["n_fragments"] == sum(data["fragments_per_realization"]) > 0
    rc, out, err = _run(["break", "--planes", "50", "--generations", "60"], capsys)
    assert rc == 2 and "max-cells" in err


def test_lone_cube_break_says_why_nothing_is_interior(capsys):
    rc, out, err = _run(["break", "--planes", "0", "--generations", "4"], capsys)
    assert rc == 0 and "fragments = 0" in out and "--keep all averages them" in err


def test_break_size_estimate_is_high_but_not_absurd():
    # the refusal guard must not pass runs far larger than it says, nor refuse cheap ones (it
    # assumed every fragment breaks every generation: 10^4 times too many at 20 generations)
    from types import SimpleNamespace

    from mosaic3d import break_model
    from mosaicrun.commands.break_ import estimate_cells

    for planes, gens in ((10, 12), (0, 14)):
        made = break_model(planes, generations=gens, rng=3, keep="all").n_cells
        est = estimate_cells(SimpleNamespace(planes=planes, generations=gens, p_scale=1.0, min_volume=0.0))
        assert made <= est <= 50 * made, (planes, gens, made, est)


def test_sweep_planes_table_plot_and_report(tmp_path, capsys):
    table, plot, rep = tmp_path / "s.csv", tmp_path / "s.png", tmp_path / "s.json"
    rc, out, err = _run(["cut", "--sweep-planes", "6:18:6", "--realizations", "4", "--table", str(table),
                         "--plot", str(plot), "--json", str(rep)], capsys)
    assert rc == 0, err
    lines = table.read_text().splitlines()
    assert lines[0].startswith("n_planes,f_mean") and [l.split(",")[0] for l in lines[1:]] == ["6", "12", "18"]
    data = json.loads(rep.read_text())
    assert [r["n_planes"] for r in data["sweep"]] == [6, 12, 18] and data["params"]["n_planes"] == 18
    f = [r["f_mean"] for r in data["sweep"]]
    assert f[0] < f[1] < f[2] < 6                         # approaching the cuboid from below
    assert plot.stat().st_size > 5_000
    assert _run(["cut", "--sweep-planes", "9:3"], capsys)[0] == 2
    assert _run(["cut", "--planes", "5", "--plot", str(plot)], capsys)[0] == 2


def test_model_reports_carry_the_descriptor_means_of_mosaic_descriptors(tmp_path, capsys):
    # DESIGN.md: 3D reports have the descriptor means. With a sample larger than the mosaic every kept
    # fragment is described, so the means are those 'mosaic descriptors' gives for the same cells
    rep, npz, desc = tmp_path / "r.json", tmp_path / "c.npz", tmp_path / "d.json"
    assert _run(["cut", "--planes", "9", "--seed", "3", "--descriptor-sample", "100000", "--json", str(rep),
                 "--cells", str(npz)], capsys)[0] == 0
    assert _run(["descriptors", "--cells", str(npz), "--json", str(desc)], capsys)[0] == 0
    r, d = json.loads(rep.read_text()), json.loads(desc.read_text())
    assert r["descriptors_sample"]["fragments"] == r["descriptors_sample"]["of"] == r["n_fragments"]
    assert r["descriptors_sample"]["how"] == "every kept fragment"
    assert r["params"]["descriptor_sample"] == 100000
    assert set(r["descriptors"]) == set(d["descriptors"]) - {"hull_excess"}
    for key, value in d["descriptors"].items():
        if key != "hull_excess":
            assert r["descriptors"][key] == pytest.approx(value, rel=1e-7, abs=1e-12), key
    assert 0 < r["descriptors"]["Y1"] <= r["descriptors"]["Y2"] <= 1


def test_descriptors_of_a_seeded_sample_and_skippable(tmp_path, capsys):
    a, b, c, none = (tmp_path / f"{k}.json" for k in ("a", "b", "c", "none"))
    base = ["cut", "--planes", "20", "--realizations", "2", "--seed", "5", "--descriptor-sample", "7"]
    assert _run(base + ["--json", str(a)], capsys)[0] == 0
    assert _run(base + ["--json", str(b), "--workers", "2"], capsys)[0] == 0
    assert _run(base[:-1] + ["8", "--json", str(c)], capsys)[0] == 0
    assert _run(base[:-1] + ["0", "--json", str(none)], capsys)[0] == 0
    ra, rb, rc, rn = (json.loads(p.read_text()) for p in (a, b, c, none))
    info = ra["descriptors_sample"]
    assert (info["fragments"], info["of"], info["per_realization"]) == (14, ra["n_fragments"], 7)
    assert "sample" in info["how"] and "seeded" in info["how"]
    assert ra["descriptors"] == rb["descriptors"]                 # the same sample in workers
    assert rc["descriptors"] != ra["descriptors"]
    assert rc["histograms"] == ra["histograms"] == rn["histograms"]   # the sample size draws no mosaic
    assert "descriptors" not in rn and "descriptors_sample" not in rn
    assert _run(base[:-1] + ["-1"], capsys)[0] == 2


def test_break_and_the_sweep_report_descriptors(tmp_path, capsys):
    brk, sweep = tmp_path / "b.json", tmp_path / "s.json"
    assert _run(["break", "--planes", "8", "--generations", "3", "--json", str(brk)], capsys)[0] == 0
    assert _run(["cut", "--sweep-planes", "5:10:5", "--descriptor-sample", "9", "--json", str(sweep)],
                capsys)[0] == 0
    b, s = json.loads(brk.read_text()), json.loads(sweep.read_text())
    assert {"Y1", "Y2", "y1", "y2", "S", "U", "alpha_all"} <= set(b["descriptors"])
    assert b["descriptors_sample"]["per_realization"] == 50
    assert s["params"]["n_planes"] == 10 and s["descriptors_sample"]["per_realization"] == 9


def test_demo_reports_are_the_commands_own(tmp_path, capsys):
    # the demo's cut_model.json is what `mosaic cut ... --json` writes: tasks and descriptors included
    from mosaicrun.commands import break_, cut

    (tmp_path / "demo").mkdir()
    paths = cut.demo(tmp_path / "demo")[0] + break_.demo(tmp_path / "demo")[0]
    cli = tmp_path / "cut.json", tmp_path / "break.json"
    assert _run(["cut", "--planes", "20", "--realizations", "10", "--seed", "0", "--json", str(cli[0])],
                capsys)[0] == 0
    assert _run(["break", "--planes", "15", "--generations", "6", "--realizations", "5", "--seed", "0",
                 "--json", str(cli[1])], capsys)[0] == 0
    for demo_path, cli_path in zip(paths, cli):
        d, c = json.loads(demo_path.read_text()), json.loads(cli_path.read_text())
        assert d["tasks"] == c["tasks"] == {"tasks": d["params"]["realizations"], "reused": 0,
                                            "computed": d["params"]["realizations"], "failed": 0}
        assert "descriptors" in d
        d.pop("timings"), c.pop("timings")
        assert d == c


def test_no_interior_fragment_is_zeros_a_note_and_no_chart_point(tmp_path, capsys):
    # two planes leave no cell off the cube's surface: the 2D rule (zeros, said so), and the chart skips it
    rep, ok = tmp_path / "r.json", tmp_path / "ok.json"
    rc, out, err = _run(["cut", "--planes", "2", "--json", str(rep)], capsys)
    assert rc == 0, err
    data = json.loads(rep.read_text())
    assert (data["f_mean"], data["v_mean"], data["n_fragments"]) == (0.0, 0.0, 0) and "attractor" not in data
    assert any("f_mean and v_mean are reported as 0" in w for w in data["warnings"])
    assert not any("one realization" in w for w in data["warnings"])   # no interval to be too narrow
    assert data["descriptors"] == {} and data["descriptors_sample"]["fragments"] == 0
    assert "placeholder zeros" in out and "no interior fragments" in err
    assert _run(["cut", "--planes", "12", "--json", str(ok)], capsys)[0] == 0
    rc, out, err = _run(["chart", str(rep), str(ok), "--out", str(tmp_path / "c.png")], capsys)
    assert rc == 0 and "(1 of 2 report(s) placed, 1 skipped)" in out
    assert f"skipped {rep}: no interior fragments" in err


def test_a_sweep_leaves_an_n_without_interior_fragments_blank(tmp_path, capsys):
    # N = 2 planes leave no interior fragment: its placeholder zeros are no point of the curve
    import json

    table, rep = tmp_path / "s.csv", tmp_path / "s.json"
    rc, out, err = _run(["cut", "--sweep-planes", "2:8:3", "--realizations", "2", "--seed", "1", "--table",
                         str(table), "--json", str(rep), "--plot", str(tmp_path / "s.png")], capsys)
    assert rc == 0 and "N =   2: no interior fragment, no mean" in out
    rows = table.read_text().splitlines()
    assert rows[1] == "2,,,,,,,0" and rows[2].startswith("5,")
    sweep = json.loads(rep.read_text())["sweep"]
    assert sweep[0]["f_mean"] is None and sweep[-1]["f_mean"] > 0


def test_intervals_from_a_single_fragment_are_said_to_mean_nothing(tmp_path, capsys):
    import json

    rep = tmp_path / "r.json"
    rc, out, err = _run(["cut", "--planes", "5", "--realizations", "3", "--seed", "1", "--json", str(rep)], capsys)
    data = json.loads(rep.read_text())
    assert rc == 0 and data["n_fragments"] == 1
    # one fragment has no spread: no interval (it was a zero-width [4, 4]), and the warning says why
    assert data["intervals"] == {} and "no interval" in data["no_interval"]
    assert any("no interval (a spread needs two or more fragments)" in w for w in data["warnings"])


def test_a_sweep_row_on_one_fragment_has_no_interval_and_says_why(tmp_path, capsys):
    table = tmp_path / "s.csv"
    rc, out, err = _run(["cut", "--sweep-planes", "5:10:5", "--realizations", "2", "--seed", "1",
                         "--table", str(table)], capsys)
    first, second = out.splitlines()[:2]
    assert rc == 0 and first.startswith("N =   5: f̄ = 4.000, v̄ = 4.000, fragments = 1 (1 fragment")
    assert "no interval" in first and "[" not in first and "[" in second
    assert table.read_text().splitlines()[1] == "5,4,,,4,,,1"


def test_two_realizations_get_students_interval(tmp_path, capsys):
    # the interval of f̄ over 2 realizations is t(0.975, 1) = 12.7 standard errors wide each side
    from scipy import stats

    from mosaic3d.cells import load_cells

    rep, npz = tmp_path / "r.json", tmp_path / "c.npz"
    assert _run(["cut", "--planes", "10", "--realizations", "2", "--seed", "1", "--json", str(rep),
                 "--cells", str(npz)], capsys)[0] == 0
    data, cells = json.loads(rep.read_text()), load_cells(npz)
    f = [cells.f[cells.realization == r] for r in (0, 1)]
    m = data["f_mean"]
    se = np.sqrt(2 * sum((g.sum() - m * g.size) ** 2 for g in f)) / sum(g.size for g in f)  # the sandwich
    want = (m - stats.t.ppf(0.975, 1) * se, m + stats.t.ppf(0.975, 1) * se)
    assert data["intervals"]["f_mean"] == pytest.approx(list(want), rel=1e-12)


def test_extending_a_sweep_reuses_the_planes_already_in_the_store(tmp_path, capsys):
    store = tmp_path / "st"
    assert _run(["cut", "--sweep-planes", "4:8:2", "--realizations", "2", "--seed", "1", "--store", str(store)],
                capsys)[0] == 0
    rc, out, err = _run(["cut", "--sweep-planes", "4:10:2", "--realizations", "2", "--seed", "1",
                         "--store", str(store)], capsys)
    counts = [ln for ln in (out + err).splitlines() if "tasks:" in ln]
    # N = 4 and 6 come back from the store; 8 (no longer the largest: no descriptors) and 10 are computed
    assert rc == 0 and [("2 reused" in c) for c in counts] == [True, True, False, False]
