"""Crossing rules of the image pipeline against exact truth: shallow X's, ladders, T pairs, X chains."""

import numpy as np
import pytest

from mosaic2d import analyze_image
from mosaic2d.synthetic import _from_lines, render

PX = 100  # pixels per unit; cracks 3 px wide


def _interior(syn, px=PX):
    res = analyze_image(render(syn, px_per_unit=px, line_width=3, rng=0))
    n = res.mosaic.nodes
    i = n["is_node"] & ~n["frame"]
    return n["kind"][i].tolist(), n["n"][i].tolist(), np.column_stack([n["x"][i], n["y"][i]])


def _truth(syn):
    t = syn.truth().nodes
    i = t["is_node"] & ~t["frame"]
    return t["kind"][i].tolist(), t["n"][i].tolist()


def _line(p, deg, half=2.0):
    d = np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg))])
    return np.array([np.asarray(p, float) - half * d, np.asarray(p, float) + half * d])


@pytest.mark.parametrize("deg, phi", [(18, 0), (18, 47), (20, 0), (20, 17), (20, 61), (22, 80)])
def test_a_shallow_x_is_one_node_of_four_corners(deg, phi):
    # two cracks crossing at 16-20° overlap along w / sin(α/2) = 17-22 px: the skeleton has a junction
    # at each end of the overlap, 14-23 px apart; the wedges of 160-164° are corners (θ_straight 15°)
    p = (0.503, 0.5017)
    syn = _from_lines([_line(p, phi), _line(p, phi + deg)], 1, 1)
    assert _truth(syn) == (["X"], [4])
    kinds, n, xy = _interior(syn, px=200)
    assert kinds == ["X"] and n == [4]
    assert np.hypot(*(xy[0] - (200 * p[0] - 0.5, 200 * p[1] - 0.5))) <= 3


@pytest.mark.parametrize("deg, phi", [(7, 0), (8, 61), (10, 17), (12, 0), (12, 33)])
def test_a_crossing_under_the_straight_tolerance_is_one_node_of_two_corners(deg, phi):
    # at 7-12° the wide wedges (168-173°) are straight, the narrow ones corners: one node, n = 2, as in
    # the truth; not two three-branch junctions of one corner each at the two ends of the overlap. The
    # narrow wedges' cells begin beyond the overlap, 20-50 px out
    p = (0.503, 0.5017)
    syn = _from_lines([_line(p, phi), _line(p, phi + deg)], 1, 1)
    assert _truth(syn)[1] == [2]
    kinds, n, _ = _interior(syn, px=400)
    assert n == [2]


@pytest.mark.parametrize("rung, slant", [(12, 90), (20, 90), (26, 90), (20, 70)])
def test_two_parallel_cracks_joined_by_a_rung_stay_two_ts(rung, slant):
    # a ladder: both ends of the rung are T's on two parallel cracks; the four outer branches pair into
    # two straight cracks, but each crack's two halves leave the same junction, so it is no X
    y0, y1 = 0.5 - rung / 2 / PX, 0.5 + rung / 2 / PX
    dx = (y1 - y0) / np.tan(np.radians(slant))
    syn = _from_lines([_line((0.5, y0), 0), _line((0.5, y1), 0), np.array([[0.5, y0], [0.5 + dx, y1]])], 1, 1)
    assert _truth(syn) == (["T", "T"], [2, 2])
    kinds, n, xy = _interior(syn)
    assert kinds == ["T", "T"] and n == [2, 2]
    assert sorted(np.round(xy[:, 1] - 50).tolist()) == pytest.approx([-rung / 2, rung / 2], abs=2)


@pytest.mark.parametrize("offset", [3, 4, 5, 7, 10])
def test_two_ts_on_the_two_sides_of_a_crack_stay_two_ts(offset):
    # stems up and down from one straight crack, ``offset`` px apart along it (more than 0.5 w + 1 px).
    # The joining branch is too short to tell its own direction, and Lee's skeleton pulls each
    # junction towards its stem, off the crack: placed where crack and stem lines meet, both
    # junctions lie on the crack, which then runs through both (two T's, not two Y's)
    x0, x1 = 0.5 - offset / 2 / PX, 0.5 + offset / 2 / PX
    syn = _from_lines([_line((0.5, 0.5), 0), np.array([[x0, 0.5], [x0, 2.5]]), np.array([[x1, 0.5], [x1, -1.5]])],
                      1, 1)
    assert _truth(syn) == (["T", "T"], [2, 2])
    kinds, n, _ = _interior(syn)
    assert kinds == ["T", "T"] and n == [2, 2]


@pytest.mark.parametrize("offset", [0, 1, 2])
def test_two_ts_with_stems_in_line_read_as_an_x(offset):
    # documented ambiguity (docs/images.md): stems less than 0.5 w + 1 px apart along the crack lie
    # on one line as far as the raster can tell (the fitted lines of true X's scatter by as much);
    # the image reads one X, which the truth has only for offset 0
    x0, x1 = 0.5 - offset / 2 / PX, 0.5 + offset / 2 / PX
    syn = _from_lines([_line((0.5, 0.5), 0), np.array([[x0, 0.5], [x0, 2.5]]), np.array([[x1, 0.5], [x1, -1.5]])],
                      1, 1)
    assert _truth(syn) == ((["X"], [4]) if offset == 0 else (["T", "T"], [2, 2]))
    kinds, n, _ = _interior(syn)
    assert kinds == ["X"] and n == [4]


@pytest.mark.parametrize("gap", [14, 16, 20])
def test_two_crossings_along_a_crack_keep_their_branch_directions(gap):
    # two crossings ``gap`` px apart along a crack at 56°, crossed at 44° and 39°: the cluster of their
    # junctions becomes two X nodes; each outer branch keeps the direction fitted at the junction it
    # leaves (not around the centre of the merged cluster, which cuts a few pixels off its far side)
    p = np.array([0.5, 0.5])
    d = np.array([np.cos(np.radians(56)), np.sin(np.radians(56))])
    q = p + gap / PX * d
    syn = _from_lines([_line(p, 56), _line(p, 100), _line(q, 95)], 1, 1)
    assert _truth(syn) == (["X", "X"], [4, 4])
    kinds, n, _ = _interior(syn)
    assert kinds == ["X", "X"] and n == [4, 4]


def test_a_branch_of_a_merged_node_is_fitted_around_its_own_junction():
    # a node merged from junctions 16 px apart (its pixels reach 11 px from its centre); a 13 px branch
    # leaves its left junction upwards, beside the centre, to another junction. Fitted in the annulus
    # beyond the merged pixels around the node's centre, the branch keeps 3 pixels (too few: "short");
    # around the junction it leaves, the full fit length, and its mean is still given from the node
    from mosaic2d._directions import DIR_TOL, _fit_directions
    from mosaic2d.skeleton import GRAPH_TOL

    w = 3.0
    rows = np.arange(48, 35, -1)                      # from the junction at (49.5, 40) up to (35, 40)
    pix = (rows.astype(float), np.full(rows.size, 40.0), np.ones(rows.size, np.int64))
    node_rc = np.array([[50.0, 48.0], [35.0, 40.0]])  # the merged node (centre 8 px right), the far junction
    be, bnode = np.array([1, 1]), np.array([0, 1])
    t = {**GRAPH_TOL, "straight_tol": 15.0}
    node_rad = np.array([11.0, 1.0])
    kw = dict(end_rc=np.array([[49.5, 40.0], [35.0, 40.0]]), end_rad=np.array([1.0, 1.0]))
    theta, mx, my, n = _fit_directions(pix, be, bnode, node_rc, w, None, t, node_rad, 2, **kw)
    _, _, _, n0 = _fit_directions(pix, be, bnode, node_rc, w, None, t, node_rad, 2)
    assert n0[0] < DIR_TOL["short_px"] <= 8 <= n[0]
    assert np.degrees(theta[0]) == pytest.approx(90.0, abs=1e-6)
    assert mx[0] == pytest.approx(-8.0)               # x of the fitted pixels relative to the node


@pytest.mark.parametrize("a1, a2, gap", [(136.5, 98.3, 11), (136.5, 98.3, 13), (136.5, 98.3, 17), (60, 100, 11),
                                         (60, 100, 13), (130, 70, 15), (50, 120, 15), (50, 120, 17)])
def test_three_cracks_around_a_resolved_triangle_are_three_x_nodes(a1, a2, gap):
    # a crack crossed ``gap`` px apart by two others that meet below it: a triangle of 11-17 px sides
    # that survives the 3 px cracks. Its junctions are joined by branches of up to 3.5 crack widths,
    # and the triangle's third side, longer still, closes a loop inside the cluster: one X node at each
    # crossing, the sides between them hidden edges along the cracks
    p = np.array([0.5, 0.5])
    syn = _from_lines([_line(p, 0, 3.0), _line(p, a1, 3.0), _line(p + [gap / PX, 0], a2, 3.0)], 1, 1)
    assert _truth(syn) == (["X", "X", "X"], [4, 4, 4])
    kinds, n, _ = _interior(syn)
    assert kinds == ["X", "X", "X"] and n == [4, 4, 4]


@pytest.mark.parametrize("crack, stem, gap", [(-30, 207, 5), (-30, 195, 5), (-30, 207, 6), (-30, 195, 8),
                                              (25, 215, 5)])
def test_a_stem_ending_a_few_pixels_past_another_t_keeps_both_ts(crack, stem, gap):
    # a straight crack (at ``crack`` degrees) with a stem straight down from A, and another crack ending
    # on that stem ``gap`` px below A at B (coming in at ``stem`` degrees): two T's. The short piece of
    # stem between them is bent by both junctions; it continues B's lower branch, so B is a T on it
    A = np.array([0.5, 0.55])
    B = A - [0, gap / PX]
    d = np.array([np.cos(np.radians(crack)), np.sin(np.radians(crack))])
    e = np.array([np.cos(np.radians(stem)), np.sin(np.radians(stem))])
    syn = _from_lines([np.array([A - 2 * d, A + 2 * d]), np.array([A, [0.5, -1.5]]), np.array([B, B + 2 * e])], 1, 1)
    assert _truth(syn) == (["T", "T"], [2, 2])
    kinds, n, _ = _interior(syn)
    assert kinds == ["T", "T"] and n == [2, 2]


@pytest.mark.parametrize("deg, gap, steep", [(8, 6, 70), (10, 8, 70), (12, -8, 110), (8, 12, 80), (12, 6, 70)])
def test_a_shallow_crossing_crossed_by_a_third_crack_leaves_no_fork_node(deg, gap, steep):
    # two cracks crossing at 8-12° (under θ_straight) overlap along w / sin(α/2) = 29-43 px, and a third
    # crack crosses that overlap 6-12 px from their crossing: the skeleton has a fork junction at each
    # end of the overlap and a crossing on it. The forks used to stay nodes of one corner (two straight
    # wide wedges) 15-20 px from any vertex; they belong to the crossing on the overlap: one node where
    # the third crack crosses, each of the six cells around the three vertices with its corner there
    px, p = 400, (0.503, 0.5017)
    q = (p[0] + gap / px, p[1])
    syn = _from_lines([_line(p, 0), _line(p, deg), _line(q, steep)], 1, 1)
    assert sorted(_truth(syn)[1]) == [2, 4, 4]
    kinds, n, xy = _interior(syn, px=px)
    assert n == [6]
    assert np.hypot(*(xy[0] - (px * q[0] - 0.5, px * q[1] - 0.5))) <= 4
