"""Traced maps and polygon maps: exact synthetic maps, the KB11 outcrop against fractopo, bad input."""

import json

import numpy as np
import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon, box

from globalchart import MosaicInputError, MosaicTypeError, v_planar
from mosaic2d import analyze_polygons, analyze_traces, analyze_vector_file, topology_counts
from mosaic2d import _vector_io


def _grid_lines(k, overshoot=0.0):
    lo, hi = -overshoot, k + overshoot
    return ([LineString([(i, lo), (i, hi)]) for i in range(1, k)]
            + [LineString([(lo, j), (hi, j)]) for j in range(1, k)])


# -- traces -----------------------------------------------------------------------------------

def test_trace_grid_clipped_to_area_gives_x_nodes_and_frame_e_nodes():
    m = analyze_traces(_grid_lines(4, overshoot=0.7), area=box(0, 0, 4, 4))
    r = m.report()
    assert (r.n_nodes, r.n_mean, r.p) == (9, 4.0, 1.0)
    assert r.n_cells == 4 and r.v_mean == 4.0 and r.n_cells_total == 16
    assert topology_counts(m) == {"I": 0, "K": 0, "Y": 0, "X": 9, "E": 12}
    assert m.cells["area"].sum() == pytest.approx(16.0)


@pytest.mark.parametrize("area", [None, box(0, 0, 4, 4)])
def test_pieces_digitised_short_of_a_through_trace_from_both_sides_meet_in_one_x(area):
    # a 4 x 4 grid whose vertical traces are pieces stopping 0.005 short of every horizontal line
    g = 0.005
    lines = ([LineString([(0, j), (4, j)]) for j in range(5)]
             + [LineString([(i, j + g), (i, j + 1 - g)]) for i in range(5) for j in range(4)])
    m = analyze_traces(lines, area=area, snap=0.006)
    r = m.report()
    assert (r.n_nodes, r.n_mean, r.p, r.n_cells, r.v_mean) == (9, 4.0, 1.0, 4, 4.0)
    assert r.n_cells_total == 16 and topology_counts(m)["I"] == 0


def test_free_ends_are_counted_when_nothing_closes_a_cell():
    # without an area every node of an open network faces the unbounded face: its tips still count
    one = analyze_traces([LineString([(0, 0), (1, 1)])], dangles="keep")
    assert topology_counts(one)["I"] == 2
    g = 0.005  # pieces stopping short of the lines, beyond the default tolerance: nothing meets
    lines = ([LineString([(0, j), (10, j)]) for j in range(11)]
             + [LineString([(i, j + g), (i, j + 1 - g)]) for i in range(11) for j in range(10)])
    m = analyze_traces(lines, dangles="keep")
    assert topology_counts(m) == {"I": 2 * len(lines), "K": 0, "Y": 0, "X": 0, "E": 0}


def test_hole_in_the_area_is_outside_the_map():
    # a 10 x 10 grid mapped around an unmapped 2 x 2 hole: the hole's edge is frame, like the outer one
    holed = Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], [[(4, 4), (6, 4), (6, 6), (4, 6)]])
    m = analyze_traces(_grid_lines(10, overshoot=0.5), area=holed)
    r = m.report()
    assert (r.n_nodes, r.n_mean, r.p, r.n_cells, r.v_mean) == (72, 4.0, 1.0, 48, 4.0)
    assert m.cells["area"].sum() == pytest.approx(96.0)        # the hole is no cell
    on_hole = (np.abs(m.nodes["x"] - 5) <= 1) & (np.abs(m.nodes["y"] - 5) <= 1) & m.nodes["is_node"]
    assert on_hole.sum() == 8 and m.nodes["frame"][on_hole].all()


@pytest.mark.parametrize("kind", ["traces", "polygons"])
def test_area_that_misses_the_map_is_one_line(kind):
    x0, y0 = 5e5, 7e6                                          # the map in UTM metres, the area in local units
    if kind == "traces":
        lines = [shapely.affinity.translate(g, x0, y0) for g in _grid_lines(4, overshoot=0.5)]
        call = lambda: analyze_traces(lines, area=box(0, 0, 4, 4))
    else:
        cells = [box(x0 + i, y0 + j, x0 + i + 1, y0 + j + 1) for i in range(3) for j in range(3)]
        call = lambda: analyze_polygons(cells, frame=box(0, 0, 3, 3))
    with pytest.raises(MosaicInputError, match=r"overlaps no .* same coordinate system"):
        call()


def test_area_file_crs_other_than_the_maps_is_warned_and_missing_file_named(tmp_path):
    feats = [{"type": "Feature", "properties": {}, "geometry": json.loads(shapely.to_geojson(g))}
             for g in _grid_lines(4, overshoot=0.5)]
    crs = lambda code: {"type": "name", "properties": {"name": f"EPSG:{code}"}}
    traces = _write(tmp_path / "t.geojson", json.dumps({"type": "FeatureCollection", "features": feats,
                                                          "crs": crs(3067)}))
    area = _write(tmp_path / "a.geojson", json.dumps({"type": "FeatureCollection", "crs": crs(4326), "features": [
        {"type": "Feature", "properties": {}, "geometry": json.loads(shapely.to_geojson(box(0, 0, 4, 4)))}]}))
    r = analyze_vector_file(traces, area=area)
    assert r.n_nodes == 9 and any("area's CRS (EPSG:4326) is not the map's (EPSG:3067)" in w for w in r.warnings)
    with pytest.raises(MosaicInputError, match="area file .*nope.geojson does not exist"):
        analyze_vector_file(traces, area=tmp_path / "nope.geojson")


def test_trace_ending_short_of_another_is_snapped_into_a_t():
    lines = _grid_lines(3) + [LineString([(1.5, 1.0 + 4e-4), (1.5, 2.0)])]  # 0.4 mm short at y = 1
    snapped = analyze_traces(lines, area=box(0, 0, 3, 3), snap=1e-3)
    loose = analyze_traces(lines, area=box(0, 0, 3, 3), snap=1e-5, dangles="keep")
    assert snapped.counts()["T_nodes"] == 2 and topology_counts(snapped)["I"] == 0
    assert loose.counts()["T_nodes"] == 1 and topology_counts(loose)["I"] == 1
    pruned = analyze_traces(lines, area=box(0, 0, 3, 3), snap=1e-5).report()
    assert (pruned.n_nodes, pruned.n_cells, pruned.v_mean) == (4, 1, 4.0)  # the dangle does not split
    r = snapped.report()
    assert r.n_mean == pytest.approx((4 * 4 + 2 * 2) / 6) and r.p == pytest.approx(4 / 6)
    assert r.v_formula == pytest.approx(v_planar(r.n_mean, r.p))


def _geojson(path, geoms):
    feats = [{"type": "Feature", "properties": {}, "geometry": json.loads(shapely.to_geojson(g))} for g in geoms]
    crs = {"type": "name", "properties": {"name": "EPSG:3067"}}     # planar units: no lon/lat note
    return _write(path, json.dumps({"type": "FeatureCollection", "crs": crs, "features": feats}))


@pytest.mark.parametrize("traces, snap", [("grid", 3.0), ("grid", 1.0), ("inner", 1.0), ("inner", 3.0)])
def test_a_snap_merging_most_of_a_traced_map_in_its_area_is_refused(tmp_path, traces, snap):
    # a 5 x 5 grid of unit cells in its area: a tolerance as large as the cells left the area alone, as
    # one frame cell, and reported n̄ = v̄ = 0 with no word of why
    lines = _grid_lines(5) + ([LineString([(0, 0), (0, 5)]), LineString([(5, 0), (5, 5)]),
                               LineString([(0, 0), (5, 0)]), LineString([(0, 5), (5, 5)])] if traces == "grid" else [])
    f, area = _geojson(tmp_path / "t.geojson", lines), _geojson(tmp_path / "a.geojson", [box(0, 0, 5, 5)])
    assert analyze_vector_file(f, area=area, snap=0.3).n_cells == 9      # well below the cells: the grid
    with pytest.raises(MosaicInputError, match=r"merges too much of the map.*smaller --snap") as exc:
        analyze_vector_file(f, area=area, snap=snap)
    assert "\n" not in str(exc.value)


def test_a_snap_as_large_as_the_cells_of_a_polygon_map_is_refused(tmp_path):
    cells = [box(i, j, i + 1, j + 1) for i in range(5) for j in range(5)]
    f = _geojson(tmp_path / "cells.geojson", cells)
    assert analyze_vector_file(f, snap=0.3).n_cells == 9
    for snap in (1.0, 3.0):                                   # collapsed to zeros without an area
        with pytest.raises(MosaicInputError, match="merges too much of the map") as exc:
            analyze_vector_file(f, snap=snap)
        # the line quotes the map the user gave, not what the snap made of it
        assert "of the map as given is 1 long" in str(exc.value) and "\n" not in str(exc.value)


def test_a_snap_dropping_a_part_of_the_map_is_warned(tmp_path):
    # the unit grid, and 20 short traces crossing the area's edge: 0.25 of each inside, which --snap 0.15
    # drops (shorter than twice it): 5 of the 45 units of trace inside the area
    stubs = ([LineString([(i + 0.5, -0.1), (i + 0.5, 0.25)]) for i in range(5)]
             + [LineString([(i + 0.5, 5.1), (i + 0.5, 4.75)]) for i in range(5)]
             + [LineString([(-0.1, j + 0.5), (0.25, j + 0.5)]) for j in range(5)]
             + [LineString([(5.1, j + 0.5), (4.75, j + 0.5)]) for j in range(5)])
    f = _geojson(tmp_path / "t.geojson", _grid_lines(5) + stubs)
    area = _geojson(tmp_path / "a.geojson", [box(0, 0, 5, 5)])
    assert not any("snapping" in w for w in analyze_vector_file(f, area=area, snap=0.05).warnings)
    r = analyze_vector_file(f, area=area, snap=0.15)
    assert r.n_cells == 9 and r.extra["vector"]["n_short_pieces_removed"] == 20
    assert r.extra["vector"]["snap_dropped_share"] == pytest.approx(5 / 45, abs=0.01)
    assert [w for w in r.warnings if "the snapping (0.15 map units) dropped 11% of the map's line work" in w]


def test_y_versus_t_decided_by_angle():
    # three cracks at 120° (a Y) and a crack meeting a straight one (a T), inside a frame
    c = (0.0, 0.0)
    ys = [LineString([c, (5 * np.cos(a), 5 * np.sin(a))]) for a in np.radians([90, 210, 330])]
    m = analyze_traces(ys, area=box(-3, -3, 3, 3))
    assert m.counts()["Y_nodes"] == 1 and m.counts()["T_nodes"] == 0
    ts = [LineString([(-5, 0), (5, 0)]), LineString([(0, 0), (0, 5)])]
    m = analyze_traces(ts, area=box(-3, -3, 3, 3))
    assert m.counts()["T_nodes"] == 1 and m.counts()["Y_nodes"] == 0
    assert topology_counts(m)["Y"] == 1


def test_duplicate_traces_and_free_ends_are_counted():
    # a grid line digitised twice (once backwards) and a short isolated trace
    lines = _grid_lines(3) + [LineString([(3, 1), (0, 1)]), LineString([(0.5, 0.5), (0.7, 0.6)])]
    m = analyze_traces(lines, area=box(0, 0, 3, 3), dangles="keep")
    assert m.params["n_duplicates_removed"] == 1
    assert topology_counts(m)["I"] == 2 and m.report().n_nodes == 4
    assert topology_counts(analyze_traces(lines, area=box(0, 0, 3, 3)))["I"] == 0  # pruned


def test_without_area_the_outer_boundary_is_the_frame():
    m = analyze_traces(_grid_lines(4, overshoot=0) + [LineString([(0, 0), (4, 0), (4, 4), (0, 4), (0, 0)])])
    assert m.report().n_nodes == 9 and m.counts()["frame_cells"] == 12


@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-1, 11, allow_nan=False)] * 4), min_size=1, max_size=25))
# a piece of the frame just over the merge distance long (1e-6 plus rounding) between two trace ends:
# it was dropped as too short without its ends being merged, the frame ring stayed open and no cell came
@example([(0.0, 0.0, 0.0, 1.0), (1.0, 0.0, 1e-06, 0.0), (-0.5, 0.0, 0.0, 0.0)])
def test_cells_tile_the_area_for_any_segments(segs):
    lines = [LineString([(a, b), (c, d)]) for a, b, c, d in segs if np.hypot(a - c, b - d) > 1e-3]
    if not lines:
        return
    area = box(0, 0, 10, 10)
    try:
        m = analyze_traces(lines, area=area, snap=1e-6)
    except MosaicInputError as exc:  # refused only when the area misses the map (up to rounding)
        assert "overlaps no trace" in str(exc)
        assert not any(g.intersects(area.buffer(-1e-9)) for g in lines)
        return
    assert any(g.intersects(area.buffer(1e-9)) for g in lines)
    # snapping may bend the frame through trace ends by at most the tolerance
    assert m.cells["area"].sum() == pytest.approx(100.0, rel=1e-6)
    assert np.all(m.cells["v"] >= 0)


# -- polygons ---------------------------------------------------------------------------------

def test_polygon_grid_and_topological_mode():
    cells = [box(i, j, i + 1, j + 1) for i in range(4) for j in range(4)]
    r = analyze_polygons(cells, mode="topological").report()
    assert (r.n_nodes, r.n_mean, r.n_cells, r.v_mean) == (9, 4.0, 4, 4.0)
    assert r.mode == "topological"


def test_running_bond_bricks_are_t_junctions():
    bricks = [box(x + (0.5 * (j % 2)), j * 0.5, x + 1 + 0.5 * (j % 2), (j + 1) * 0.5)
              for j in range(8) for x in range(-1, 8)]
    m = analyze_polygons(bricks, frame=box(0, 0, 6, 4))
    r = m.report()
    assert r.n_irregular == r.n_nodes > 0 and r.p == 0.0 and r.n_mean == 2.0
    assert r.v_mean == 4.0 == pytest.approx(r.v_formula)
    # topological mode counts the straight side too: every brick has 6 corners
    assert analyze_polygons(bricks, frame=box(0, 0, 6, 4), mode="topological").report().v_mean == 6.0


def test_voronoi_polygons_are_y_mosaics_with_cells_matched_to_sources():
    rng = np.random.default_rng(3)
    pts = shapely.multipoints(rng.uniform(0, 10, (60, 2)))
    frame = box(0, 0, 10, 10)
    cells = shapely.get_parts(shapely.intersection(shapely.get_parts(shapely.voronoi_polygons(pts)), frame))
    m = analyze_polygons(cells, mode="topological")
    r = m.report()
    assert r.n_mean == 3.0 and r.p == 1.0
    assert m.cells["v"].size == 60 and sorted(m.cells["source"].tolist()) == list(range(60))
    # every interior cell's v is its own number of vertices
    inner = ~m.cells["frame"]
    nverts = shapely.get_num_coordinates(shapely.get_exterior_ring(cells)) - 1
    assert np.array_equal(m.cells["v"][inner], nverts[m.cells["source"][inner]])


def test_near_coincident_polygon_edges_are_noded():
    a = box(0, 0, 1, 1)
    b = Polygon([(1 + 1e-12, 0), (2, 0), (2, 1), (1 - 1e-12, 1)])  # shared edge off by rounding
    c = box(0, 1, 2, 2)
    m = analyze_polygons([a, b, c], frame=box(0, 0, 2, 2))
    assert m.params["n_gap_faces"] == 0 and m.cells["v"].size == 3
    assert m.nodes["is_node"].sum() == 4
    assert m.nodes["kind"][m.interior_nodes].tolist() == ["T"]


def test_self_intersecting_cells_are_refused_and_overlaps_reported():
    grid = [box(i, j, i + 1, j + 1) for i in range(6) for j in range(6)]
    bowtie = grid[:14] + [Polygon([(2, 2), (3, 3), (3, 2), (2, 3)])] + grid[15:]
    with pytest.raises(MosaicInputError, match=r"polygon 14 is not a valid cell \(Self-intersection"):
        analyze_polygons(bowtie)
    assert analyze_polygons(grid).params["overlaps"] is None
    dup = analyze_polygons(grid + [grid[14]]).params["overlaps"]
    grown = analyze_polygons(grid[:14] + [box(2, 2, 3.3, 3)] + grid[15:]).params["overlaps"]
    assert dup["pairs"] == 1 and dup["area"] == pytest.approx(1.0)
    assert grown["pairs"] == 1 and grown["area"] == pytest.approx(0.3) and grown["first"] == [14, 20]


def test_a_gap_between_polygons_makes_its_neighbours_frame():
    cells = [box(i, j, i + 1, j + 1) for i in range(3) for j in range(3) if (i, j) != (1, 1)]
    m = analyze_polygons(cells)
    assert m.params["n_gap_faces"] == 1 and m.cells["v"].size == 8
    assert m.cells["frame"].all() and m.report().n_nodes == 0


# -- files and bad input ----------------------------------------------------------------------

def _write(path, text):
    path.write_text(text)
    return path


def test_vector_file_formats_agree(tmp_path):
    lines = _grid_lines(3, overshoot=0.5)
    gj = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": json.loads(shapely.to_geojson(g))} for g in lines]}
    f_json = _write(tmp_path / "t.geojson", json.dumps(gj))
    f_wkt = _write(tmp_path / "t.wkt", "\n".join(g.wkt for g in lines))
    f_csv = _write(tmp_path / "t.csv", "x1,y1,x2,y2\n" + "\n".join(
        ",".join(map(str, np.ravel(g.coords))) for g in lines))
    f_area = _write(tmp_path / "area.wkt", box(0, 0, 3, 3).wkt)
    reports = [analyze_vector_file(f, area=f_area) for f in (f_json, f_wkt, f_csv)]
    assert {(r.n_nodes, r.n_mean, r.n_cells, r.v_mean) for r in reports} == {(4, 4.0, 1, 4.0)}
    r = analyze_vector_file(f_json, area=f_area, tables=tmp_path / "tab", overlay=tmp_path / "o.png",
                            bootstrap=50, seed=1)
    assert (tmp_path / "tab" / "nodes.csv").exists() and (tmp_path / "o.png").stat().st_size > 0
    assert r.extra["topology_counts"]["E"] == 8 and r.params["snap"] > 0 and r.params["seed"] == 1


def test_polygon_file_repairs_open_rings_and_names_them(tmp_path):
    sq = lambda x, y: [[x, y], [x + 1, y], [x + 1, y + 1], [x, y + 1]]  # open: last != first
    gj = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [sq(i, j)]}}
        for i in range(3) for j in range(3)]}
    r = analyze_vector_file(_write(tmp_path / "p.geojson", json.dumps(gj)), mode="topological")
    assert r.extra["vector"]["repairs"] == {"open rings closed": 9}
    assert any("open rings closed" in w for w in r.warnings)
    assert r.n_nodes == 4 and r.n_cells == 1


@pytest.mark.parametrize("text, match", [
    ("{not json", "invalid GeoJSON"),
    ('{"type": "FeatureCollection"}', "without a 'features' list"),
    ('{"type": "Point", "coordinates": [0, 0]}', "is a Point; expected traces"),
    ('{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 0]]]}', "2 distinct point"),
    ('{"type": "LineString", "coordinates": [[0, 0], [1, "a"]]}', "non-numeric coordinate"),
    ('{"type": "LineString", "coordinates": [[0, 0], [1e999, 1]]}', "not finite"),
    ('{"type": "GeometryCollection", "geometries": [{"type": "LineString", "coordinates": [[0, 0], [1, 1]]},'
     '{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}]}', "both traces"),
])
def test_bad_geojson_gives_one_clear_line(tmp_path, text, match):
    with pytest.raises(MosaicInputError, match=match) as info:
        analyze_vector_file(_write(tmp_path / "bad.geojson", text))
    assert "\n" not in str(info.value)


def test_bad_csv_wkt_suffix_and_size_limit(tmp_path, monkeypatch):
    with pytest.raises(MosaicInputError, match="line 2: expected four numbers"):
        analyze_vector_file(_write(tmp_path / "s.csv", "x1,y1,x2,y2\n0,0,1\n"))
    with pytest.raises(MosaicInputError, match="line 1 is not WKT"):
        analyze_vector_file(_write(tmp_path / "s.wkt", "LINESTRING (0 0, 1\nLINESTRING (0 0, 1 1)\n"))
    with pytest.raises(MosaicInputError, match="unknown vector format '.shp'"):
        analyze_vector_file(_write(tmp_path / "s.shp", ""))
    monkeypatch.setattr(_vector_io, "MAX_BYTES", 10)
    with pytest.raises(MosaicInputError, match="over the 0 MiB limit"):
        analyze_vector_file(_write(tmp_path / "big.wkt", "LINESTRING (0 0, 1 1)"))


def test_wrong_types_from_the_api():
    with pytest.raises(MosaicTypeError, match="traces must be LineString"):
        analyze_traces([box(0, 0, 1, 1)])
    with pytest.raises(MosaicTypeError, match="polygons must be Polygon"):
        analyze_polygons([LineString([(0, 0), (1, 1)])])
    with pytest.raises(MosaicTypeError, match="area must be a Polygon"):
        analyze_traces([LineString([(0, 0), (1, 1)])], area=LineString([(0, 0), (1, 1)]))


# -- real data ----------------------------------------------------------------------------------

def test_kb11_reproduces_fractopo_node_counts(shared_data, tmp_path):
    kb = shared_data / "kb11"
    r = analyze_vector_file(kb / "KB11_traces.geojson", area=kb / "KB11_area.geojson", tables=tmp_path)
    kinds = [line.split(",")[2] for line in (tmp_path / "network_nodes.csv").read_text().splitlines()[1:]]
    assert kinds.count("I") == 476
    topo = r.extra["topology_counts"]
    published = {"X": 268, "Y": 826, "I": 476, "E": 114}  # fractopo, Y lumping Y and T
    for key, value in published.items():
        assert abs(topo[key] - value) <= 0.01 * value, (key, topo[key], value)
    # fractopo's 2070 branches (data README); n_branches is the closed mosaic's, frame pieces included
    assert abs(r.extra["vector"]["n_network_branches"] - 2070) <= 0.01 * 2070
    # the report splits fractopo's Y into Y and T by angle; 4-branch T junctions come from X's side
    nc = r.extra["network_node_counts"]
    assert nc["Y_nodes"] > 0 and nc["T_nodes"] > 0
    assert nc["Y_nodes"] + nc["T_nodes"] + nc["X_nodes"] + nc["R_nodes"] == topo["Y"] + topo["X"]
    assert nc["I_nodes"] == topo["I"] and nc["frame_nodes"] == topo["E"]
    # the means are over the closed cells (dangling branches pruned): inside the admissible domain
    assert r.extra["node_counts"]["I_nodes"] == 0 and r.extra["vector"]["n_dangling_branches_pruned"] > 0
    assert 0 < r.p < 1 and abs(r.v_mean - r.v_formula) < 0.5
    assert r.params["snap_default"] is True and r.params["snap"] > 0
    assert sum(r.extra["cell_areas"]) < 1237.91  # interior cells lie inside the 1237.9 m² area


def test_a_user_snap_that_moves_the_means_is_noted(tmp_path):
    # KB11 (bundled): 5 cm joins trace ends to their neighbours and moves n̄ 2.34 → 2.41 while it drops
    # only 0.1 % of the line work, under the dropped-line-work warning; the default says nothing
    from pathlib import Path

    kb = Path(__file__).resolve().parents[2] / "samples" / "kb11"
    traces, area = kb / "KB11_traces.geojson", kb / "KB11_area.geojson"
    default = analyze_vector_file(traces, area=area)
    assert not any("snapping tolerance" in w for w in default.warnings)
    r = analyze_vector_file(traces, area=area, snap=0.05)
    note = [w for w in r.warnings if "snapping tolerance (0.05 map units) moves n̄" in w]
    assert len(note) == 1 and f"{default.n_mean:.3f} → {r.n_mean:.3f}" in note[0]
    assert r.n_mean - default.n_mean > 0.05
