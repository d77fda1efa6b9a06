"""``mosaic fit`` end to end on small synthetic field data, and its bad-input messages."""

import json

import numpy as np
import pytest

from mosaicrun.cli import main


@pytest.fixture(scope="module")
def field_csv(tmp_path_factory):
    from mosaic3d.fit import model_polyhedra, prepare_model, synthetic_field

    s = prepare_model(model_polyhedra("cut", n_planes=15, rng=4), name="cut", sigma0_grid=(0.05,),
                      A0_grid=(0.1,), trials=20, rng=1)
    d = synthetic_field(s, m0=1e-4, sigma0=0.05, A0=0.1, n=150, rng=2, columns=("m", "f", "v", "y1", "S", "U"))
    path = tmp_path_factory.mktemp("field") / "field.csv"
    rows = ["m,f,v,y1,S,U"] + [f"{d['m'][i]:.6g},{d['f'][i]},{d['v'][i]},{d['y1'][i]:.6g},{d['S'][i]},{d['U'][i]}"
                               for i in range(150)]
    path.write_text("\n".join(rows) + "\n")
    return path


def test_fit_both_models_with_plots(field_csv, tmp_path):
    out = tmp_path / "fit.json"
    rc = main(["fit", str(field_csv), "--planes", "15", "--trials", "20", "--generations", "3",
               "--m0", "1e-5:1e-3:5", "--sigma0", "0,0.05", "--A0", "0,0.1",
               "--plot", str(tmp_path / "h.png"), "--chart", str(tmp_path / "e.png"), "--json", str(out)])
    assert rc == 0
    r = json.loads(out.read_text())
    assert r["kind"] == "polyhedral" and r["label"] == "field data" and r["n_fragments"] == 150
    assert set(r["fits"]) == {"cut", "break"} and r["best_model"] in ("cut", "break")
    for fit in r["fits"].values():
        assert set(fit["r2"]) == {"m", "f", "v", "y1", "S", "U"}
        assert fit["r2_min"] == pytest.approx(min(fit["r2"].values()))
        assert fit["params"]["sigma0"] in (0, 0.05) and fit["params"]["A0"] in (0, 0.1)
        h = fit["histograms"]["f"]
        assert len(h["bins"]) == len(h["field"]) + 1 and sum(h["model"]) == pytest.approx(1)
    assert r["params"]["seed"] == 0 and "version" in r["params"]
    assert (tmp_path / "h.png").stat().st_size > 1000 and (tmp_path / "e.png").stat().st_size > 1000


def test_fit_same_seed_same_bytes(field_csv, tmp_path):
    args = ["fit", str(field_csv), "--model", "cut", "--planes", "15", "--trials", "10",
            "--m0", "1e-5,1e-4", "--sigma0", "0.05", "--A0", "0.1"]
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(args + ["--json", str(a)]) == 0 and main(args + ["--json", str(b)]) == 0
    strip = lambda p: {k: v for k, v in json.loads(p.read_text()).items() if k != "timings"}  # noqa: E731
    assert strip(a) == strip(b)


@pytest.mark.parametrize("extra,message", [
    (["--m0", "abc"], "--m0: expected a comma list"),
    (["--sigma0", "-1"], "--sigma0: values must be finite and ≥ 0"),
    (["--m0", "1:0.1:3"], "--m0: expected"),
    (["--model", "cut", "--planes", "100000"], "would make about 5.3e+13 cells"),
    (["--model", "break", "--planes", "20", "--generations", "80"], "above --max-cells"),
])
def test_fit_bad_options(field_csv, capsys, extra, message):
    assert main(["fit", str(field_csv)] + extra) == 2
    assert message in capsys.readouterr().err


def test_fit_bad_field_file(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("m,f,weight\n1,6,3\n")
    assert main(["fit", str(bad), "--json", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err
    assert "unknown column 'weight'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.json").exists()


def test_fit_large_dataset_columns_only(tmp_path):
    # the paper's large data set has m, y1, y2, S, U but no f, v: the report places the best model
    from mosaic3d.fit import model_polyhedra, prepare_model, synthetic_field

    s = prepare_model(model_polyhedra("cut", n_planes=15, rng=8), name="cut", sigma0_grid=(0.05,),
                      A0_grid=(0.0,), trials=20, rng=1)
    d = synthetic_field(s, m0=1e-4, sigma0=0.05, A0=0.0, n=120, rng=2, columns=("y1", "y2", "S", "U"))
    path = tmp_path / "large.csv"
    path.write_text("y1,y2,S,U\n" + "".join(f"{d['y1'][i]:.5f},{d['y2'][i]:.5f},{d['S'][i]},{d['U'][i]}\n"
                                            for i in range(120)))
    out = tmp_path / "fit.json"
    assert main(["fit", str(path), "--model", "cut", "--planes", "15", "--trials", "20",
                 "--m0", "1e-5,1e-4", "--sigma0", "0,0.05", "--A0", "0", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["label"] == "cut model fitted to field data" and r["field_columns"] == ["y1", "y2", "S", "U"]
    assert set(r["fits"]["cut"]["r2"]) == {"y1", "y2", "S", "U"}
    assert r["n_fragments"] == r["fits"]["cut"]["n_selected"]


@pytest.mark.parametrize("text, message", [
    ("y1,y2\n0.5,0.3\n", "y1 = 0.5 > y2 = 0.3"),                     # c/a > b/a: no fragment has it
    ("m;f;v\n1;6;8\n", "separate its columns with ';'"),
])
def test_fit_field_rows_no_fragment_has(tmp_path, capsys, text, message):
    path = tmp_path / "field.csv"
    path.write_text(text)
    assert main(["fit", str(path), "--model", "cut", "--planes", "10", "--trials", "5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_fit_reads_column_names_in_any_case(tmp_path):
    from mosaic3d.fit import read_field_csv

    p = tmp_path / "upper.csv"
    p.write_text("M,F,V,Y1,Y2\n1.5,6,8,0.4,0.7\n")
    data = read_field_csv(p)
    assert sorted(data) == ["f", "m", "v", "y1", "y2"] and data["f"].tolist() == [6]


@pytest.mark.parametrize("a0", ["2", "0,0.1,1", "1.0"])
def test_fit_refuses_an_A0_outside_its_range_before_any_work(field_csv, tmp_path, capsys, a0):
    # A0 = 2 was searched, and reported as the best fit: past 1 bodies fall back to their exact counts
    out = tmp_path / "fit.json"
    assert main(["fit", str(field_csv), "--model", "cut", "--planes", "15", "--trials", "5", "--A0", a0,
                 "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [f"mosaic: error: --A0: values must lie in [0, 1), a fraction of the "
                                        f"fragment's smallest shadow P (docs/descriptors.md); got {a0!r}"]
    assert not out.exists()


@pytest.mark.parametrize("m0", ["1", "0.001,2", "1e-3:1.5:4"])
def test_fit_refuses_an_m0_that_collects_no_fragment(field_csv, tmp_path, capsys, m0):
    # m0 ≥ 1 keeps no fragment: a grid of such values failed only after the model work
    out = tmp_path / "fit.json"
    assert main(["fit", str(field_csv), "--model", "cut", "--planes", "15", "--trials", "5", "--m0", m0,
                 "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--m0: values must lie in [0, 1)" in err[0] and not out.exists()
