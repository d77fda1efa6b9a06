"""Corner angles from images: branch directions at junctions, kinks, noisy renders against exact truth."""

import numpy as np
import pytest

from mosaic2d.image import analyze_image
from mosaic2d.skeleton import crack_graph
from mosaic2d.synthetic import Synthetic, breakup, render, voronoi

NOISY = dict(blur=1.0, noise=0.05, texture=0.08, uneven=0.5)


def _tee(bend_deg, stem_deg):
    """One crack through the frame, bent by ``bend_deg`` at the centre, and a stem from there.

    bend > 0 bends the crack's two sides downwards (the wedge below opens 180 − bend),
    bend < 0 upwards (the wedge below opens 180 + |bend|); the stem leaves upwards.
    """
    p = np.array([0.5, 0.5])
    a = np.radians(bend_deg / 2)
    left = p + 0.7 * np.array([-np.cos(a), -np.sin(a)])
    right = p + 0.7 * np.array([np.cos(a), -np.sin(a)])
    s = np.radians(stem_deg)
    stem = p + 0.7 * np.array([np.cos(s), np.sin(s)])
    return Synthetic(lines=[np.array([left, p, right]), np.array([p, stem])], polygons=[], width=1.0, height=1.0)


def _interior_kinds(res):
    m = res.mosaic
    return m.nodes["kind"][m.interior_nodes].tolist()


@pytest.mark.parametrize("bend, want", [(0, "T"), (20, "Y"), (-20, "T")])
@pytest.mark.parametrize("stem", [70, 90, 115])
def test_one_junction_is_t_or_y_by_its_straight_angle(bend, want, stem):
    # 180° and 200° wedges are straight (within θ_straight = 15° of 180° or beyond), 160° is a corner
    img = render(_tee(bend, stem), px_per_unit=160, line_width=3, rng=0)
    assert _interior_kinds(analyze_image(img, straight_tol=15.0)) == [want]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_one_junction_in_a_noisy_textured_photo(seed):
    # sparse cracks: the ground's noise and texture must not segment as cracks (it used to give
    # a hundred spurious nodes), and the one junction keeps its kind
    rng = np.random.default_rng(seed)
    for bend, want in ((0, "T"), (25, "Y")):
        img = render(_tee(bend, 90 + rng.uniform(-30, 30)), px_per_unit=120, line_width=3, rng=seed, **NOISY)
        assert _interior_kinds(analyze_image(img)) == [want]


def test_a_pruned_spur_leaves_no_kink():
    # a one-pixel bump on a straight crack: pruned, and its junction pixels dissolve into the crack
    sk = np.zeros((40, 40), bool)
    sk[20, :] = True
    sk[19, 20] = True
    g = crack_graph(sk, 3.0)
    inner = ~g.node_frame & ~g.node_tip
    assert not inner.any()


def _errors(syn, px, **kw):
    truth = syn.truth().report()
    r = analyze_image(render(syn, px_per_unit=px, line_width=3, rng=0, **kw)).report(bootstrap=0)
    return truth, r


@pytest.fixture(scope="module")
def breakup_mosaic():
    return breakup(150, rng=3)


def test_clean_breakup_within_the_targets(breakup_mosaic):
    truth, r = _errors(breakup_mosaic, 700)  # 42 px per mean edge
    assert truth.n_cells >= 100
    assert abs(r.v_mean - truth.v_mean) <= 0.1
    assert abs(r.n_mean - truth.n_mean) <= 0.1
    assert abs(r.p - truth.p) <= 0.05


def test_noisy_breakup_within_the_target(breakup_mosaic):
    # 27 px per mean edge with texture, uneven light, blur and noise: T's stay T's
    truth, r = _errors(breakup_mosaic, 450, **NOISY)
    assert truth.n_cells >= 100
    assert abs(r.v_mean - truth.v_mean) <= 0.2
    counts = r.extra["node_counts"]
    assert counts["K_nodes"] <= 3          # noise no longer cuts cracks into short branches
    assert counts["Y_nodes"] <= 0.18 * (counts["T_nodes"] + counts["Y_nodes"])  # truth: no Y at all


def test_noisy_voronoi_within_the_target():
    truth, r = _errors(voronoi(150, rng=3), 450, **NOISY)
    assert truth.n_cells >= 100
    assert abs(r.v_mean - truth.v_mean) <= 0.2


@pytest.mark.parametrize("make", ["voronoi", "lines", "breakup"])
def test_the_final_pass_reuses_the_first_pass_fits_exactly(monkeypatch, make):
    # the final assembly takes over the first pass's fits of branches away from merged nodes;
    # refitting everything must give the same numbers
    from mosaic2d import skeleton
    from mosaic2d.synthetic import breakup, poisson_lines

    syn = {"voronoi": lambda: voronoi(150, rng=3), "lines": lambda: poisson_lines(28, rng=43),
           "breakup": lambda: breakup(150, rng=3)}[make]()
    img = render(syn, px_per_unit=300, line_width=3, rng=0)
    g1 = analyze_image(img, reader="graph").graph
    orig = skeleton._assemble
    monkeypatch.setattr(skeleton, "_assemble", lambda *a, reuse=None, **k: orig(*a, **k))
    g0 = analyze_image(img, reader="graph").graph
    assert np.array_equal(g0.branch_angle, g1.branch_angle) and np.array_equal(g0.node_rc, g1.node_rc)
