"""The prior on close T pairs follows the share of T's among the resolved junctions."""

import numpy as np
import pytest

from mosaic2d import skeleton
from mosaic2d.image import analyze_image
from mosaic2d.synthetic import breakup, bricks, render, voronoi


def test_share_of_resolved_ts():
    brick = analyze_image(render(bricks(5, 8), px_per_unit=30, line_width=3), reader="graph").info["graph"]
    vor = analyze_image(render(voronoi(150, rng=19), px_per_unit=450, line_width=3, rng=0),
                        reader="graph").info["graph"]
    assert brick["t_share_resolved"] == 1.0 and brick["resolved_junctions"] >= 10 and not brick["t_rare"]
    assert vor["t_share_resolved"] < 0.5 and vor["resolved_junctions"] >= 10 and vor["t_rare"]


def test_voronoi_close_pairs_stay_ys(monkeypatch):
    """Where T's are rare, close Y pairs are not straightened into T's: v̄ of a Voronoi draw the rule
    was not tuned on comes within the target, and closer than with the T-dominated tolerance."""
    syn = voronoi(150, rng=17)
    truth = syn.truth().report()
    img = render(syn, px_per_unit=450, line_width=3, rng=0)
    r = analyze_image(img, reader="graph").report(bootstrap=0)
    monkeypatch.setitem(skeleton.GRAPH_TOL, "t_common", 0.0)         # never "rare": the old reading
    old = analyze_image(img, reader="graph").report(bootstrap=0)
    assert abs(r.v_mean - truth.v_mean) <= 0.1 and abs(r.p - truth.p) <= 0.05
    assert abs(r.v_mean - truth.v_mean) < abs(old.v_mean - truth.v_mean)
    assert r.n_cells == pytest.approx(truth.n_cells, rel=0.05)


def test_breakup_close_pairs_are_two_ts(monkeypatch):
    """Where T's dominate, two close junctions on one crack are two T's on less evidence: a breakup
    draw the rule was not tuned on comes within the clean targets at 18 px per edge, closer than
    with the default evidence."""
    from mosaic2d.synthetic import breakup

    syn = breakup(150, rng=23)
    truth = syn.truth().report()
    img = render(syn, px_per_unit=300, line_width=3, rng=0)
    res = analyze_image(img, reader="graph")
    r = res.report(bootstrap=0)
    monkeypatch.setitem(skeleton.GRAPH_TOL, "t_dominant", 2.0)       # never dominant
    old = analyze_image(img, reader="graph").report(bootstrap=0)
    assert res.info["graph"]["t_share_resolved"] >= 0.8
    assert abs(r.n_mean - truth.n_mean) <= 0.1 and abs(r.v_mean - truth.v_mean) <= 0.1
    assert abs(r.p - truth.p) <= 0.05 < abs(old.p - truth.p)


def _kb11_image(shared_data, px_per_m):
    """KB11's traces in the bbox-shaped rectangle at the area's centre, drawn as 3 px cracks, and that
    rectangle (the bench's set-up, bench/image_real_traces.py)."""
    import json

    import shapely
    from shapely.geometry import box, shape

    from mosaic2d.synthetic import Synthetic, render

    d = shared_data / "kb11"
    traces = [g for f in json.loads((d / "KB11_traces.geojson").read_text())["features"]
              for g in shapely.get_parts(shape(f["geometry"]))]
    area = shape(json.loads((d / "KB11_area.geojson").read_text())["features"][0]["geometry"])
    x0, y0, x1, y1 = area.bounds
    c = area.centroid
    lo, hi = 0.0, 1.0
    for _ in range(30):  # the largest such rectangle inside the mapped area
        f = (lo + hi) / 2
        rect = box(c.x - f * (x1 - x0) / 2, c.y - f * (y1 - y0) / 2, c.x + f * (x1 - x0) / 2, c.y + f * (y1 - y0) / 2)
        lo, hi = (f, hi) if area.contains(rect) else (lo, f)
    rect = box(c.x - lo * (x1 - x0) / 2, c.y - lo * (y1 - y0) / 2, c.x + lo * (x1 - x0) / 2, c.y + lo * (y1 - y0) / 2)
    lines = [np.asarray(t.coords)[:, :2] - rect.bounds[:2] for t in traces]
    w, h = rect.bounds[2] - rect.bounds[0], rect.bounds[3] - rect.bounds[1]
    return traces, rect, render(Synthetic(lines=lines, polygons=[], width=w, height=h), px_per_unit=px_per_m,
                                line_width=3, rng=0)


def test_a_t_dominated_joint_network_with_crossings_keeps_its_xs(shared_data):
    # KB11 (a real outcrop's traces): 90 % of its resolved junctions are T's, but its close junctions
    # are crossings about as often as T pairs, so the breakup priors (four-branch clusters split into
    # two T's, T pairs on less evidence) must not apply: they cost its n̄ 0.1
    from mosaic2d.vector import analyze_traces

    traces, rect, img = _kb11_image(shared_data, 160)
    res = analyze_image(img)
    g = res.info["graph"]
    assert g["t_share_resolved"] >= 0.8 and not g["x_rare"]
    r = res.report(bootstrap=0)
    t = analyze_traces(traces, area=rect, snap=3.0 / 160).report(bootstrap=0)
    assert abs(r.n_mean - t.n_mean) <= 0.12 and abs(r.p - t.p) <= 0.06


def test_breakup_has_rare_crossings():
    g = analyze_image(render(breakup(150, rng=3), px_per_unit=300, line_width=3, rng=0)).info["graph"]
    assert g["t_share_resolved"] >= 0.8 and g["x_rare"]
