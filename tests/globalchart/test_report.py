"""The report record: derived values, round trips, attractors, empty mosaics."""

import json

import pytest

from globalchart import attractor, planar_report, polyhedral_report, spherical_report
from globalchart.errors import MosaicInputError, MosaicValueError
from globalchart.report import Report, read_report, write_report

DESIGN_2D_KEYS = {"kind", "mode", "n_mean", "v_mean", "v_formula", "p", "h", "n_nodes", "n_cells",
                  "n_regular", "n_irregular", "n_cells_total", "n_nodes_total", "histograms",
                  "attractor", "params", "timings"}


def _dolomite_like():
    # 10 nodes: 6 T (n = 2), 4 Y (n = 3); cells all quadrilaterals but one pentagon
    return planar_report([2] * 6 + [3] * 4, [False] * 6 + [True] * 4, [4] * 7 + [5],
                         mode="geometric", params={"straight_tol": 15}, timings={"total": 0.1})


def test_planar_report_derives_values():
    r = _dolomite_like()
    assert r.n_mean == pytest.approx(2.4) and r.p == pytest.approx(0.4)
    assert r.v_mean == pytest.approx(33 / 8)
    assert r.v_formula == pytest.approx(2 * 2.4 / (2.4 - 0.4 - 1))
    assert r.histograms == {"n": {2: 6, 3: 4}, "v": {4: 7, 5: 1}}
    assert r.n_regular == 4 and r.n_irregular == 6
    assert r.attractor["name"] == "platonic"


def test_design_keys_present_and_json_round_trip(tmp_path):
    r = _dolomite_like()
    d = r.to_dict()
    assert DESIGN_2D_KEYS <= set(d)
    path = tmp_path / "r.json"
    write_report(r, path)
    back = read_report(path)
    assert back == r
    assert json.loads(path.read_text())["histograms"]["n"] == {"2": 6, "3": 4}


def test_extra_keys_round_trip_at_top_level():
    r = _dolomite_like().replace(extra={"node_counts": {"T": 6}})
    d = r.to_dict()
    assert d["node_counts"] == {"T": 6}
    assert Report.from_dict(d) == r


def test_spherical_report_cube():
    r = spherical_report([3] * 8, [True] * 8, [4] * 6, mu=4 / 14, n_edges=12, euler=2)
    assert r.v_formula == pytest.approx(4.0)
    assert {"n_edges", "mu", "euler"} <= set(r.to_dict())


def test_polyhedral_report_and_attractors():
    assert polyhedral_report([6] * 3, [8] * 3).attractor["name"] == "primitive"
    assert polyhedral_report([8], [12]).attractor["name"] == "columnar"
    assert polyhedral_report([15, 16], [26, 28]).attractor["name"] == "voronoi"
    assert attractor({"kind": "planar", "n_mean": 3.0, "v_mean": 5.77})["name"] == "voronoi"
    a = attractor({"kind": "planar", "n_mean": 2.0, "v_mean": 4.0})
    assert a["name"] == "platonic" and a["distance"] == 0.0


def test_empty_mosaic_reports_zeros_and_says_so():
    r = planar_report([], [], [], mode="geometric")
    assert (r.n_mean, r.v_mean, r.p, r.v_formula, r.h) == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert len(r.warnings) == 2 and r.attractor is None
    json.loads(r.to_json())  # no inf, no nan


def test_v_formula_without_value_is_a_warning_not_inf():
    r = planar_report([2, 2], [True, True], [4], mode="topological")  # n = p + 1 exactly
    assert r.v_formula == 0.0 and any("v_formula" in w for w in r.warnings)


def test_bad_kind_and_bad_json(tmp_path):
    with pytest.raises(MosaicValueError, match="kind"):
        Report(kind="cubic")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(MosaicInputError, match="bad.json"):
        read_report(bad)
    bad.write_text('{"kind": "planar", "n_mean": 3, "colour": 1, "histograms": 5}')
    with pytest.raises(MosaicInputError, match="bad.json"):
        read_report(bad)
    with pytest.raises(MosaicInputError, match="does not exist"):
        read_report(tmp_path / "missing.json")


def test_report_is_frozen():
    r = _dolomite_like()
    with pytest.raises(Exception):
        r.n_mean = 3.0


def test_empty_3d_mosaic_follows_the_2d_rule():
    # no interior fragment: zeros as in 2D (DESIGN's keys stay), one warning naming both means, no attractor
    from globalchart.report import empty_reason

    r = polyhedral_report([], [])
    assert (r.f_mean, r.v_mean, r.n_fragments) == (0.0, 0.0, 0) and r.attractor is None
    assert len(r.warnings) == 1 and "no interior fragments" in r.warnings[0]
    assert "f_mean and v_mean are reported as 0" in r.warnings[0]
    data = json.loads(r.to_json())
    assert data["f_mean"] == data["v_mean"] == 0.0 and "attractor" not in data
    back = Report.from_json(r.to_json())
    assert back.attractor is None and empty_reason(back) == empty_reason(data) == "no interior fragments"
    assert empty_reason(polyhedral_report([6], [8])) is None
    # a DEM 3D report counts fragments without f̄, v̄: no placeholders there
    assert empty_reason(Report(kind="polyhedral", n_fragments=0)) is None
    assert empty_reason(planar_report([], [], [], mode="geometric")) == "no interior nodes or cells"
    with pytest.raises(MosaicValueError, match="no interior fragments"):
        attractor({"kind": "polyhedral", "f_mean": 0.0, "v_mean": 0.0, "n_fragments": 0})
