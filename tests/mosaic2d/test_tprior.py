"""The prior on close T pairs follows the share of T's among the resolved junctions."""

import pytest

from mosaic2d import skeleton
from mosaic2d.image import analyze_image
from mosaic2d.synthetic import bricks, render, voronoi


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
