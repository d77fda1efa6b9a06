"""Polygon maps whose shared edges do not quite match, as GIS layers hold them."""

import numpy as np
import pytest
import shapely

from mosaic2d.synthetic import voronoi
from mosaic2d.vector import analyze_polygons


def _grid(change, n=5, origin=0.0, seed=0):
    """n x n unit squares, each changed by ``change(i, j, box)`` (shrunk, grown or jittered)."""
    rng = np.random.default_rng(seed)
    return [change(rng, shapely.box(origin + i, origin + j, origin + i + 1, origin + j + 1)) for i in range(n)
            for j in range(n)]


def _jitter(eps):
    def f(rng, b):
        c = np.asarray(b.exterior.coords)[:-1]
        return shapely.Polygon(c + rng.uniform(-eps, eps, c.shape))
    return f


@pytest.mark.parametrize("name, change", [
    ("gap 5e-10", lambda rng, b: b.buffer(-5e-10, join_style="mitre")),        # under the noding's own grid
    ("gap 1e-9 at UTM", None),
    ("gap 1e-6", lambda rng, b: b.buffer(-1e-6, join_style="mitre")),
    ("overlap 1e-6", lambda rng, b: b.buffer(1e-6, join_style="mitre")),
    ("overlap 1e-4", lambda rng, b: b.buffer(1e-4, join_style="mitre")),
    ("jitter 1e-6", _jitter(1e-6)),
    ("jitter 1e-4", _jitter(1e-4)),
])
def test_a_grid_with_mismatched_shared_edges_is_the_grid(name, change):
    # 5 x 5 squares: 16 interior X nodes, 9 interior cells of 4 corners, whatever the digitising
    if change is None:   # corners written 1e-9 inside at map coordinates (GEOS buffers lose them there)
        e = 1e-9
        polys = [shapely.box(466000.0 + i + e, 466000.0 + j + e, 466001.0 + i - e, 466001.0 + j - e)
                 for i in range(5) for j in range(5)]
    else:
        polys = _grid(change)
    m = analyze_polygons(polys)
    r = m.report()
    assert (r.n_nodes, r.n_cells, r.n_mean, r.v_mean, r.p) == (16, 9, 4.0, 4.0, 1.0), name
    assert m.params["n_polygons_snapped"] > 0


def test_a_map_whose_edges_match_is_left_exactly_as_it_is():
    syn = voronoi(2000, rng=1)
    m = analyze_polygons(list(syn.polygons))
    r, t = m.report(), syn.truth().report()
    assert (r.n_nodes, r.n_cells) == (t.n_nodes, t.n_cells)
    assert r.v_mean == pytest.approx(t.v_mean, abs=1e-12) and r.n_mean == pytest.approx(t.n_mean, abs=1e-12)
    assert "n_polygons_snapped" not in m.params


def test_a_cell_inside_another_cells_hole_is_left_out_with_a_note():
    cells = [shapely.box(i, j, i + 1, j + 1) for i in range(5) for j in range(5) if (i, j) != (2, 2)]
    inner = shapely.box(2.25, 2.25, 2.75, 2.75)
    cells += [shapely.box(2, 2, 3, 3).difference(inner), inner]
    m = analyze_polygons(cells)
    r = m.report()
    assert (r.n_nodes, r.n_cells, r.v_mean) == (16, 9, 4.0)     # the island entered v̄ with v = 0: 3.6
    assert m.params["n_islands"] == 1


def test_features_without_geometry_are_counted(tmp_path):
    import json

    from mosaic2d import analyze_vector_file

    lines = [[[i, 0], [i, 5]] for i in range(6)] + [[[0, j], [5, j]] for j in range(6)]
    feats = [{"type": "Feature", "geometry": None, "properties": {}}] + [
        {"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": c}} for c in lines]
    path = tmp_path / "g.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats,
                                "crs": {"type": "name", "properties": {"name": "EPSG:3067"}}}))
    r = analyze_vector_file(path)
    assert r.extra["vector"]["repairs"]["features without geometry skipped"] == 1 and r.n_cells == 9
