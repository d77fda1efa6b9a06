"""``mosaic tessellate``: 3D Voronoi / columnar reports and planar sections, onto the chart."""

import json

import pytest

from mosaicrun.cli import main


def test_reports_land_on_the_chart(tmp_path, capsys):
    vor, col, sec = tmp_path / "v.json", tmp_path / "c.json", tmp_path / "s.json"
    assert main(["tessellate", "--kind", "voronoi", "--n", "300", "--json", str(vor)]) == 0
    assert main(["tessellate", "--kind", "columnar", "--n", "100", "--layers", "2", "--json", str(col),
                 "--cells", str(tmp_path / "c.npz")]) == 0
    assert main(["tessellate", "--kind", "columnar", "--n", "200", "--section", "0.5", "--json", str(sec)]) == 0
    v, c, s = (json.loads(p.read_text()) for p in (vor, col, sec))
    assert v["attractor"]["name"] == "voronoi" and abs(v["f_mean"] - 15.54) < 0.6
    assert (c["f_mean"], c["v_mean"]) == (8.0, 12.0) and c["attractor"]["name"] == "columnar"
    assert s["kind"] == "planar" and s["n_mean"] == 3.0 and s["p"] == 1.0 and s["params"]["straight_tol"] == 0.01
    assert abs(s["v_mean"] - 6) < 0.3
    out = tmp_path / "chart.png"
    assert main(["chart", str(vor), str(col), str(sec), "--out", str(out)]) == 0
    assert out.stat().st_size > 10_000


@pytest.mark.parametrize("args, match", [
    (["--kind", "voronoi", "--n", "10", "--section", "1.5"], "strictly between"),
    (["--kind", "cut", "--n", "10"], "mosaic cut"),
    (["--kind", "voronoi", "--n", "100000000"], "max-cells"),
    (["--kind", "voronoi", "--n", "10", "--section", "0.5", "--cells", "x.npz"], "--cells"),
    (["--kind", "cube"], "invalid choice"),
    (["--kind", "voronoi", "--n", "3"], "needs at least 8 seeds; got --n 3"),
    (["--kind", "columnar", "--n", "1"], "base needs at least 4 columns; got --n 1"),
    (["--kind", "columnar", "--n", "3", "--section", "0.5", "--realizations", "2"], "at least 4 columns; got --n 3"),
    (["--kind", "columnar", "--n", "10", "--layers", "100000000"], "lower --n, --layers or --realizations"),
])
def test_bad_input(args, match, capsys):
    assert main(["tessellate"] + args) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1


def test_3d_tessellations_report_descriptor_means(tmp_path):
    vor, col, sec = tmp_path / "v.json", tmp_path / "c.json", tmp_path / "s.json"
    assert main(["tessellate", "--kind", "voronoi", "--n", "60", "--descriptor-sample", "6",
                 "--json", str(vor)]) == 0
    assert main(["tessellate", "--kind", "columnar", "--n", "40", "--json", str(col)]) == 0
    assert main(["tessellate", "--kind", "cut", "--n", "12", "--section", "0.5", "--json", str(sec)]) == 0
    v, c, s = (json.loads(p.read_text()) for p in (vor, col, sec))
    assert v["descriptors_sample"]["fragments"] == 6 and v["descriptors"]["f"] > 10
    assert c["descriptors_sample"]["fragments"] == c["n_fragments"] == 40   # fewer than the default 50
    assert c["descriptors"]["f"] == 8.0 and c["descriptors"]["simple"] == 1.0
    assert "descriptors" not in s and "descriptor_sample" not in s["params"]   # a planar section


def test_too_few_columns_are_refused_before_any_realization(tmp_path, capsys):
    # it failed only inside each realization: the store was made and the failures recorded first
    argv = ["tessellate", "--kind", "columnar", "--n", "2", "--store", str(tmp_path / "st"),
            "--json", str(tmp_path / "c.json")]
    assert main(argv) == 2
    err = capsys.readouterr()
    assert err.err.strip().splitlines() == ["mosaic: error: a columnar mosaic's periodic Voronoi base needs at least "
                                            "4 columns; got --n 2"]
    assert err.out == "" and list(tmp_path.iterdir()) == []
