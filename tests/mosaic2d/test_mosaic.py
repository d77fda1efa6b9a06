"""The shared 2D core on exact small mosaics built from straight segments."""

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, box

from globalchart import v_planar
from mosaic2d import from_wedges


def _mosaic_from_segments(segments, frame, **kw):
    """Exact wedges from straight segments: the test's own independent construction."""
    lines = shapely.node(shapely.MultiLineString(segments + [list(frame.exterior.coords)]))
    parts = list(lines.geoms)
    cells = list(shapely.polygonize(parts).geoms)
    keys, xy, bn, ba = {}, [], [], []
    for part in parts:
        c = list(part.coords)
        for end, nxt in ((c[0], c[1]), (c[-1], c[-2])):
            k = (round(end[0], 9), round(end[1], 9))
            if k not in keys:
                keys[k] = len(xy)
                xy.append(end)
            bn.append(keys[k])
            ba.append(np.arctan2(nxt[1] - end[1], nxt[0] - end[0]))
    bn, ba = np.array(bn), np.array(ba)
    bc = []
    for node, ang in zip(bn, ba):
        # a point just counter-clockwise of the branch lies in the cell beside it
        probe = Point(np.add(xy[node], 1e-6 * np.array([np.cos(ang + 1e-3), np.sin(ang + 1e-3)])))
        bc.append(next((i for i, c in enumerate(cells) if c.contains(probe)), -1))
    node_frame = [frame.exterior.distance(Point(p)) < 1e-9 for p in xy]
    cell_frame = [c.exterior.intersection(frame.exterior).length > 1e-9 for c in cells]
    return from_wedges(xy, bn, ba, bc, n_cells=len(cells), node_frame=node_frame,
                       cell_frame=cell_frame, **kw)


def _grid_segments(k):
    return [[(i, 0), (i, k)] for i in range(1, k)] + [[(0, j), (k, j)] for j in range(1, k)]


def test_square_grid_is_regular_x():
    m = _mosaic_from_segments(_grid_segments(4), box(0, 0, 4, 4))
    r = m.report()
    assert (r.n_mean, r.v_mean, r.p) == (4.0, 4.0, 1.0)
    assert r.n_nodes == 9 and r.n_cells == 4
    assert r.v_formula == pytest.approx(4.0)
    assert m.counts()["X_nodes"] == 9


def test_t_junctions_have_two_corners():
    segs = _grid_segments(3) + [[(1.5, 1), (1.5, 2)]]
    r = _mosaic_from_segments(segs, box(0, 0, 3, 3)).report()
    assert r.n_nodes == 6 and r.n_irregular == 2
    assert r.n_mean == pytest.approx(20 / 6)
    assert r.p == pytest.approx(4 / 6)
    assert r.v_mean == 4.0
    assert r.v_formula == pytest.approx(v_planar(20 / 6, 4 / 6)) == pytest.approx(4.0)


def test_straight_tolerance_decides_t_versus_y():
    # a crack ending on the convex side of a 10° kink: the cell above sees 170°,
    # a T at the default 15° tolerance and a Y at 5°
    kink = [(0, 1), (1, 1), (2, 1 + np.tan(np.radians(10)))]
    segs = [kink, [(1, 1), (1, -1)]]
    frame = box(-0.5, -1, 2.5, 3)
    centre = lambda m: int(np.flatnonzero(np.hypot(m.nodes["x"] - 1, m.nodes["y"] - 1) < 1e-9)[0])
    loose = _mosaic_from_segments(segs, frame, straight_tol=15)
    tight = _mosaic_from_segments(segs, frame, straight_tol=5)
    assert (loose.nodes["kind"][centre(loose)], loose.nodes["n"][centre(loose)]) == ("T", 2)
    assert (tight.nodes["kind"][centre(tight)], tight.nodes["n"][centre(tight)]) == ("Y", 3)


def test_topological_mode_counts_every_junction_corner():
    segs = _grid_segments(3) + [[(1.5, 1), (1.5, 2)]]
    r = _mosaic_from_segments(segs, box(0, 0, 3, 3), mode="topological").report()
    assert r.p == 1.0 and r.mode == "topological"
    assert r.n_mean == pytest.approx((4 * 4 + 2 * 3) / 6)


def test_empty_interior_reports_zeros_and_says_so():
    r = _mosaic_from_segments([], box(0, 0, 1, 1)).report()
    assert r.n_nodes == 0 and r.n_mean == 0.0 and r.v_formula == 0.0
    assert any("no interior nodes" in w for w in r.warnings)


def test_tables_written(tmp_path):
    m = _mosaic_from_segments(_grid_segments(3), box(0, 0, 3, 3))
    paths = m.write_tables(tmp_path / "t")
    header = paths[0].read_text().splitlines()[0].split(",")
    assert header[:4] == ["x", "y", "kind", "n"]
    assert len(paths[1].read_text().splitlines()) == 1 + 9


def test_tables_keep_utm_coordinates_to_the_last_digit(tmp_path):
    x0, y0 = 466003.123, 6691580.456  # an outcrop in UTM metres
    segs = [[(x0 + a, y0 + b) for a, b in seg] for seg in _grid_segments(3)]
    m = _mosaic_from_segments(segs, box(x0, y0, x0 + 3, y0 + 3))
    nodes = m.write_tables(tmp_path / "t")[0].read_text().splitlines()
    head = nodes[0].split(",")
    xy = {(float(r.split(",")[head.index("x")]), float(r.split(",")[head.index("y")])) for r in nodes[1:]}
    assert xy == {(float(x), float(y)) for x, y in zip(m.nodes["x"], m.nodes["y"])}
    assert len(xy) == len(nodes) - 1  # every node its own place (6 digits gave 10 m steps)


def test_bootstrap_brackets_the_mean():
    m = _mosaic_from_segments(_grid_segments(4) + [[(1.5, 1), (1.5, 2)]], box(0, 0, 4, 4))
    r = m.report(bootstrap=300, rng=1)
    lo, hi = r.intervals["n_mean"]
    assert lo <= r.n_mean <= hi and lo < hi
