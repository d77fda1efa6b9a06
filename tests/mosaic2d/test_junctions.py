"""Four-branch junction clusters: an X, or two close Y's / T's (mosaic2d._junctions)."""

import numpy as np
import pytest

from mosaic2d._junctions import split_clusters


def _cluster(lines, centre=(1.0, 0.0)):
    """One four-branch node at ``centre``; each branch given as (angle in degrees, a point on its line)."""
    ang = np.radians([a for a, _ in lines])
    fit = np.array([p for _, p in lines], float)
    return np.array([centre], float), np.zeros(4, np.int64), ang, fit


def _split(lines, centre=(1.0, 0.0)):
    xy, bnode, ang, fit = _cluster(lines, centre)
    new_xy, parent, bnode, ends = split_clusters(xy, bnode, ang, fit, 1, np.zeros(1, bool),
                                                 tol=np.radians(15), max_offset=2.5)
    return xy, new_xy, parent, bnode, ends


def _ray(deg, origin, r=6.0):
    o = np.asarray(origin, float)
    return deg, tuple(o + r * np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg))]))


def test_two_close_ys_are_split_where_their_lines_meet():
    # Y1 at (0, 0) with branches at 120° and 220°, Y2 at (2, 0) with 30° and 320°: one pixel cluster
    lines = [_ray(120, (0, 0)), _ray(220, (0, 0)), _ray(30, (2, 0)), _ray(320, (2, 0))]
    xy, new_xy, parent, bnode, ends = _split(lines)
    assert parent.tolist() == [0]
    assert xy[0] == pytest.approx([0, 0], abs=1e-9) and new_xy[0] == pytest.approx([2, 0], abs=1e-9)
    assert bnode.tolist() == [0, 0, 1, 1]
    # the hidden edge: along +x from Y1, along -x from Y2
    assert ends[0, :, 0].tolist() == [0, 1]
    assert np.angle(np.exp(1j * ends[0, :, 1])) == pytest.approx([0, np.pi], abs=1e-9)


def test_an_x_stays_one_node():
    lines = [_ray(a, (1, 0)) for a in (0, 70, 180, 250)]
    _, new_xy, parent, bnode, _ = _split(lines)
    assert parent.size == 0 and new_xy.shape == (0, 2) and bnode.tolist() == [0, 0, 0, 0]


def test_two_ts_with_stems_apart_are_split():
    # a crack along y = 0; a stem up at x = 0 and a stem down at x = 4: angles say X, lines do not
    lines = [_ray(0, (0, 0)), _ray(90, (0, 0)), _ray(180, (4, 0)), _ray(270, (4, 0))]
    xy, new_xy, parent, bnode, ends = _split(lines, centre=(2.0, 0.0))
    assert parent.tolist() == [0]
    stem_up = bnode[1]
    assert bnode[2] == stem_up and bnode[0] == bnode[3] != stem_up  # {up, left} and {down, right}
    pos = {0: xy[0], 1: new_xy[0]}
    assert pos[stem_up] == pytest.approx([0, 0], abs=1e-9)
    assert pos[bnode[3]] == pytest.approx([4, 0], abs=1e-9)


def test_stems_in_line_cannot_be_told_from_an_x():
    lines = [_ray(0, (0, 0)), _ray(90, (0, 0)), _ray(180, (1, 0)), _ray(270, (1, 0))]
    assert _split(lines, centre=(0.5, 0.0))[2].size == 0


def test_where_ts_dominate_a_crack_with_stems_at_one_point_is_two_ts():
    # a straight crack along y = 0 with a stem on either side meeting it at the same point, the
    # stems 25° off one line: no X (angles), and the halves' lines meet at one point, so without
    # the prior the cluster stays one node of four corners
    lines = [_ray(0, (0, 0)), _ray(80, (0, 0)), _ray(180, (0, 0)), _ray(285, (0, 0))]
    xy, bnode, ang, fit = _cluster(lines, centre=(0.0, 0.0))
    kw = dict(tol=np.radians(15), max_offset=1.0)
    assert split_clusters(xy.copy(), bnode, ang, fit, 1, np.zeros(1, bool), **kw)[1].size == 0
    new_xy, parent, bnode2, ends = split_clusters(xy, bnode, ang, fit, 1, np.zeros(1, bool), t_pairs=True, **kw)
    assert parent.tolist() == [0]
    # each node keeps one half of the crack and one stem ...
    for node in (0, 1):
        mine = set(np.flatnonzero(bnode2 == node).tolist())
        assert len(mine & {0, 2}) == 1 and len(mine & {1, 3}) == 1
    # ... half a pixel apart on the crack, joined by a hidden edge along it: two T's
    assert abs(xy[0, 1]) < 1e-9 and abs(new_xy[0, 1]) < 1e-9 and abs(new_xy[0, 0] - xy[0, 0]) == pytest.approx(0.5)
    assert np.abs(np.sin(ends[0, :, 1])).max() < 1e-9


def test_where_ts_dominate_an_x_stays_an_x():
    lines = [_ray(a, (1, 0)) for a in (0, 70, 180, 250)]
    xy, bnode, ang, fit = _cluster(lines)
    out = split_clusters(xy, bnode, ang, fit, 1, np.zeros(1, bool), tol=np.radians(15), max_offset=1.0, t_pairs=True)
    assert out[1].size == 0
