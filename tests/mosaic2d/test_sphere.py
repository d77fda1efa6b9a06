"""Spherical mosaics: exact synthetic ones (Voronoi, Platonic, Archimedean), Earth's plates, bad input."""

import itertools
import json

import numpy as np
import pytest
from scipy.spatial import ConvexHull, SphericalVoronoi
from scipy.spatial.transform import Rotation

from globalchart import MosaicInputError, angle_excess
from mosaic2d import analyze_polygons, analyze_sphere_file, cap_correction, cap_report, spherical_mosaic
from mosaic2d._sphere_io import SphereCell
from mosaic2d._spherical_geom import xyz_to_lonlat
from mosaicrun.cli import main


def _voronoi_cells(points):
    sv = SphericalVoronoi(points)
    sv.sort_vertices_of_regions()
    return [[sv.vertices[r]] for r in sv.regions]


def _random_points(n, seed, extra=()):
    p = np.random.default_rng(seed).normal(size=(n - len(extra), 3))
    p = np.vstack([p, np.asarray(extra, float).reshape(-1, 3)]) if len(extra) else p
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def _as_lonlat(cells):
    out = []
    for k, rings in enumerate(cells):
        ll = [xyz_to_lonlat(r) for r in rings]
        out.append(SphereCell(str(k), [np.vstack([r, r[:1]]) for r in ll], [False] * len(ll)))
    return out


@pytest.mark.parametrize("n, seed", [(12, 0), (50, 1), (300, 2)])
def test_spherical_voronoi_is_exact(n, seed):
    # generators at both poles and on the antimeridian: cells that contain a pole or cross ±180°
    pts = _random_points(n, seed, extra=[(0, 0, 1), (0, 0, -1), (-1, 0, 0), (-0.7, 0.01, 0.7)])
    cells = _voronoi_cells(pts)
    for m in (spherical_mosaic(cells), spherical_mosaic(_as_lonlat(cells))):
        r = m.report()
        assert (r.n_cells, r.n_nodes, r.n_edges, r.euler) == (n, 2 * n - 4, 3 * n - 6, 2)
        assert r.v_mean == pytest.approx(6 - 12 / n, abs=1e-12)
        assert r.v_formula == pytest.approx(r.v_mean, abs=1e-12)
        assert r.mu == pytest.approx(angle_excess(n, 2 * n - 4))
        assert r.extra["mu_from_areas"] == pytest.approx(r.mu, rel=1e-9)
        assert m.cells["area"].sum() == pytest.approx(4 * np.pi, rel=1e-9)
        assert not any(r.extra["defects"].values())


def _hull_faces(verts):
    """Faces of a convex polyhedron (coplanar hull triangles merged), vertices ordered round each."""
    hull = ConvexHull(verts)
    groups = {}
    for simplex, eq in zip(hull.simplices, hull.equations):
        groups.setdefault(tuple(np.round(eq, 6)), set()).update(simplex.tolist())
    faces = []
    for key, idx in groups.items():
        idx = np.array(sorted(idx))
        normal = np.array(key[:3])
        c = verts[idx].mean(axis=0)
        u = verts[idx[0]] - c
        u /= np.linalg.norm(u)
        w = np.cross(normal, u)
        ang = np.arctan2((verts[idx] - c) @ w, (verts[idx] - c) @ u)
        faces.append(idx[np.argsort(ang)])
    return faces


PHI = (1 + 5 ** 0.5) / 2
_CUBE = np.array(list(itertools.product([-1, 1], repeat=3)), float)
_OCTA = np.vstack([np.eye(3), -np.eye(3)])
_TETRA = _CUBE[[0, 3, 5, 6]]
_ICOSA = np.array([p for s in itertools.product([-1, 1], repeat=2)
                   for p in ((0, s[0], s[1] * PHI), (s[0], s[1] * PHI, 0), (s[1] * PHI, 0, s[0]))], float)
_DODECA = np.vstack([_CUBE] + [np.array(p, float) for s in itertools.product([-1, 1], repeat=2)
                               for p in [[(0, s[0] / PHI, s[1] * PHI), (s[0] / PHI, s[1] * PHI, 0),
                                          (s[1] * PHI, 0, s[0] / PHI)]]])
_CUBOCTA = np.array(sorted({tuple(np.array(p) * s) for p in itertools.permutations((1, 1, 0))
                            for s in itertools.product([-1, 1], repeat=3)}), float)
_TRUNC_OCTA = np.array(sorted({tuple(np.array(p) * s) for p in itertools.permutations((0, 1, 2))
                               for s in itertools.product([-1, 1], repeat=3)}), float)

SOLIDS = {  # name: (vertices, cells, nodes, edges, v̄, n̄)
    "tetrahedron": (_TETRA, 4, 4, 6, 3.0, 3.0),
    "cube": (_CUBE, 6, 8, 12, 4.0, 3.0),
    "octahedron": (_OCTA, 8, 6, 12, 3.0, 4.0),
    "dodecahedron": (_DODECA, 12, 20, 30, 5.0, 3.0),
    "icosahedron": (_ICOSA, 20, 12, 30, 3.0, 5.0),
    "cuboctahedron": (_CUBOCTA, 14, 12, 24, 48 / 14, 4.0),
    "truncated octahedron": (_TRUNC_OCTA, 14, 24, 36, 72 / 14, 3.0),
}


@pytest.mark.parametrize("name", list(SOLIDS))
@pytest.mark.parametrize("turn", ["axes", "random"])
def test_platonic_and_archimedean_solids(name, turn):
    verts, nc, nv, ne, v_mean, n_mean = SOLIDS[name]
    # "axes": vertices or face centres on the poles and edges along the antimeridian; "random": generic
    rot = np.eye(3) if turn == "axes" else Rotation.random(random_state=7).as_matrix()
    verts = verts @ rot.T
    faces = _hull_faces(verts)
    m = spherical_mosaic(_as_lonlat([[verts[f]] for f in faces]))
    r = m.report()
    assert (r.n_cells, r.n_nodes, r.n_edges, r.euler) == (nc, nv, ne, 2)
    assert r.v_mean == pytest.approx(v_mean, abs=1e-12) and r.n_mean == pytest.approx(n_mean, abs=1e-12)
    assert r.v_formula == pytest.approx(v_mean, abs=1e-12)
    assert m.cells["area"].sum() == pytest.approx(4 * np.pi, rel=1e-9)


def test_split_cells_are_merged_and_gaps_are_refused(tmp_path):
    pts = _random_points(30, 4, extra=[(-1, 0, 0)])
    cells = _as_lonlat(_voronoi_cells(pts))
    # split every ring into two features along its first-to-middle chord: same cell key
    feats = []
    for c in cells:
        ring = c.rings[0][:-1]
        k = len(ring) // 2
        for part in (ring[: k + 1], np.vstack([ring[k:], ring[:1]])):
            part = np.vstack([part, part[:1]])
            feats.append({"type": "Feature", "properties": {"plate": c.name},
                          "geometry": {"type": "Polygon", "coordinates": [part.tolist()]}})
    path = tmp_path / "split.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    r = analyze_sphere_file(path, cell_key="plate")
    assert (r.n_cells, r.n_nodes, r.euler) == (30, 56, 2)
    unmerged = analyze_sphere_file(path)  # each half its own cell: more cells and nodes, still a sphere
    assert unmerged.n_cells == 60 and unmerged.euler == 2
    # drop one cell: a gap, refused in one line, accepted with --partial and reported
    gap = tmp_path / "gap.geojson"
    gap.write_text(json.dumps({"type": "FeatureCollection", "features": feats[2:]}))
    with pytest.raises(MosaicInputError, match=r"cover 9\d\.\d+% of the sphere \(gaps of"):
        analyze_sphere_file(gap, cell_key="plate")
    r = analyze_sphere_file(gap, cell_key="plate", allow_partial=True)
    assert r.extra["area_mismatch_sr"] < 0 and r.euler != 2
    assert any("not 2" in w for w in r.warnings) and any("gaps of" in w for w in r.warnings)


def test_cap_correction_counts_nodes_per_cell_not_the_maps_edge():
    # 64 interior squares of a grid have 81 interior nodes; per node they hold one cell's area
    # (N_C v̄ = N_N n̄), so μ̄ = Ω_C / (2π) whatever the map's size
    area = 1.0
    with_v = cap_correction([area] * 64, n_mean=4, p=1, n_nodes=81, sphere_radius=100.0, v_mean=4)
    counted = cap_correction([area] * 64, n_mean=4, p=1, n_nodes=81, sphere_radius=100.0)
    omega = area / 100.0 ** 2
    assert with_v["mu"] == pytest.approx(omega / (2 * np.pi), rel=1e-12)
    assert counted["mu"] < 0.95 * with_v["mu"]                   # the edge's nodes dilute it


def test_partial_mosaic_averages_its_interior(tmp_path):
    # a 10 x 10 patch of 1° squares: the 36 cells on its edge border the uncovered sphere and are
    # frame cells, as on a planar map; μ̄ comes from the patch's solid angles, not 4/(N_C + N_N)
    feats = [{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [
        [[i, j], [i + 1, j], [i + 1, j + 1], [i, j + 1], [i, j]]]}} for i in range(10) for j in range(10)]
    f = tmp_path / "patch.geojson"
    f.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    r = analyze_sphere_file(f, allow_partial=True)
    assert (r.n_cells, r.n_nodes, r.v_mean, r.n_mean, r.p) == (64, 81, 4.0, 4.0, 1.0)
    sr = np.radians(1.0) ** 2                                    # a 1° square near the equator
    assert r.mu == pytest.approx(sr / np.pi / 2, rel=0.01)       # Ω_C Ω_N / (π (Ω_C + Ω_N)), Ω_N = Ω_C n̄/v̄
    # the patch's outline has no node (two cells at most meet there): only the 36 cells are frame
    assert abs(r.v_formula - 4.0) < 1e-3 and r.extra["partial"] == {"frame_cells": 36, "frame_nodes": 0}
    assert any("partial mosaic: the means are over the 64 interior cells" in w for w in r.warnings)


def test_overlap_is_reported(tmp_path):
    cells = _as_lonlat(_voronoi_cells(_random_points(20, 5)))
    feats = [{"type": "Feature", "properties": {"id": k % 20},
              "geometry": {"type": "Polygon", "coordinates": [c.rings[0].tolist()]}}
             for k, c in enumerate(cells + cells[:1])]  # cell 0 twice, as a separate feature
    path = tmp_path / "overlap.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    with pytest.raises(MosaicInputError, match="overlaps of"):
        analyze_sphere_file(path)


@pytest.mark.parametrize("text, match", [
    ("AF\n 1,2\n 3,4\n 5,6\n 1,2\n", "no end marker"),
    ("AF\n 1,95\n 3,4\n 5,6\n 1,95\n*** end of line segment ***\n", "latitude 95 is out of range"),
    ("AF\n 1,2\n 3,4\n 1,2\n*** end of line segment ***\n", "fewer than 3 distinct points"),
    ("AF\n 1,2\n 3,4\n 5,6\n*** end of line segment ***\n", "neither a closed outline nor a boundary"),
    ("AF-AN\n 1,2\n 3,4\n 5,6\n*** end of line segment ***\n", "boundaries of plate AF do not close"),
    ("AF\n 1,2\n x,4\n*** end of line segment ***\n", "expected 'lon,lat'"),
    ('{"type": "Point", "coordinates": [0, 0]}', "is a Point; a spherical mosaic needs cells"),
    ('{"type": "Polygon", "coordinates": [[[0, 0], [400, 0], [0, 1], [0, 0]]]}', "longitude 400"),
    ('{"type": "Feature", "properties": {"a": 1}, "geometry": {"type": "Polygon", '
     '"coordinates": [[[0, 0], [1, 0], [0, 1], [0, 0]]]}}', "no property 'Code'"),
])
def test_bad_sphere_input_gives_one_line_and_exit_2(tmp_path, capsys, text, match):
    path = tmp_path / ("bad.geojson" if text.startswith("{") else "bad.dig")
    path.write_text(text)
    args = ["sphere", str(path)] + (["--cell-key", "Code"] if "properties" in text else [])
    assert main(args) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1


def test_cap_correction_tends_to_planar_on_a_large_sphere():
    from shapely import get_parts, intersection, multipoints, voronoi_polygons
    from shapely.geometry import box

    pts = multipoints(np.random.default_rng(0).uniform(0, 100, (200, 2)))
    polys = get_parts(intersection(get_parts(voronoi_polygons(pts)), box(0, 0, 100, 100)))
    m = analyze_polygons(polys, mode="topological")
    far = cap_report(m, sphere_radius=1e6)
    near = cap_report(m, sphere_radius=80.0)
    f, n = far.extra["sphere_cap"], near.extra["sphere_cap"]
    assert f["v_formula_planar"] == pytest.approx(far.v_formula)
    assert f["v_formula_spherical"] == pytest.approx(f["v_formula_planar"], rel=1e-6)
    assert 0 < n["mu"] and n["v_formula_spherical"] < n["v_formula_planar"]
    assert n["fraction_of_sphere"] == pytest.approx(np.sum(m.cells["area"][~m.cells["frame"]])
                                                    / (4 * np.pi * 80.0 ** 2))
    # the whole sphere in equal cells gives the counts' μ exactly
    c = cap_correction(np.full(6, 4 * np.pi / 6), n_mean=3, p=1, n_nodes=8, sphere_radius=1)
    assert c["mu"] == pytest.approx(angle_excess(6, 8)) and c["v_formula_spherical"] == pytest.approx(4)


# -- Earth's plates --------------------------------------------------------------------------------

PUBLISHED = {"n_cells": 52, "n_nodes": 100, "n_edges": 150, "euler": 2}


@pytest.mark.parametrize("name, key", [("PB2002_plates.dig.txt", None), ("PB2002_plates.geojson", "Code")])
def test_pb2002_plates(shared_data, tmp_path, name, key, capsys):
    out = tmp_path / "plates.json"
    args = ["sphere", str(shared_data / "pb2002" / name), "--json", str(out), "--overlay",
            str(tmp_path / "plates.png")] + (["--cell-key", key] if key else [])
    assert main(args) == 0
    r = json.loads(out.read_text())
    assert {k: r[k] for k in PUBLISHED} == PUBLISHED
    assert round(r["v_mean"], 3) == 5.769 and round(r["mu"], 4) == 0.0263
    assert round(r["v_formula"], 3) == 5.769 and r["p"] == 1.0 and r["n_mean"] == 3.0
    assert abs(r["area_mismatch_sr"]) < 1e-9
    # the Molucca Sea spike is found and reported as removed, not silently absorbed
    ms = [s for s in r["spikes_removed"] if s["cell"] == "MS"]
    assert any(abs(s["lon"] - 126.43) < 0.01 and abs(s["lat"] - 1.71) < 0.01 for s in ms)
    assert any("spike removed from cell MS" in w for w in r["warnings"])
    assert (tmp_path / "plates.png").stat().st_size > 10_000
    assert "note: zero-width spike removed from cell MS" in capsys.readouterr().err


def test_pb2002_boundaries_file_builds_the_same_plates(shared_data):
    r = analyze_sphere_file(shared_data / "pb2002" / "PB2002_boundaries.dig.txt")
    assert (r.n_cells, r.n_nodes, r.n_edges, r.euler) == (52, 100, 150, 2)
    assert round(r.v_mean, 3) == 5.769 and round(r.mu, 4) == 0.0263


def test_pb2002_naive_reading_shows_the_false_junctions(shared_data):
    # without spike removal (the ring read as written) MS adds two false junctions: the trap is real
    from mosaic2d._sphere_io import read_dig
    from mosaic2d._spherical_geom import clean_ring

    cells = read_dig(shared_data / "pb2002" / "PB2002_plates.dig.txt")
    ms = next(c for c in cells if c.name == "MS")
    ring = ms.rings[0]
    ids = np.unique(np.round(ring, 6), axis=0, return_inverse=True)[1].ravel()
    _, _, n_spike, tips = clean_ring(ids[:-1])
    assert n_spike == 4 and len(tips) == 2


def _split_cube():
    """The cube with its top face halved along x = 0: two T nodes on the side faces' straight edges."""
    c = lambda *p: np.array(p, float)
    top_w = [c(-1, -1, 1), c(0, -1, 1), c(0, 1, 1), c(-1, 1, 1)]
    top_e = [c(0, -1, 1), c(1, -1, 1), c(1, 1, 1), c(0, 1, 1)]
    faces = [top_w, top_e]
    for f in ([0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4]):
        faces.append([_CUBE[i] for i in f])  # sides lack the midpoints: noding must insert them
    return [[np.array(f)] for f in faces]


def test_t_nodes_on_the_sphere_topological_and_geometric():
    cells = _split_cube()
    topo = spherical_mosaic(cells).report()
    assert (topo.n_cells, topo.n_nodes, topo.n_edges, topo.euler) == (7, 10, 15, 2)
    assert topo.n_mean == 3.0 and topo.p == 1.0 and topo.v_mean == pytest.approx(30 / 7)
    assert topo.v_formula == pytest.approx(30 / 7)
    geo = spherical_mosaic(cells, mode="geometric").report()
    assert geo.mode == "geometric" and geo.n_irregular == 2
    assert geo.n_mean == pytest.approx(2.8) and geo.p == pytest.approx(0.8) and geo.v_mean == 4.0
    assert geo.v_formula == pytest.approx(4.0)  # the spherical formula holds with T nodes too


@pytest.mark.parametrize("name", ["cube", "icosahedron", "truncated octahedron"])
def test_geometric_mode_agrees_on_solids(name):
    verts = SOLIDS[name][0] @ Rotation.random(random_state=3).as_matrix().T
    cells = [[verts[f]] for f in _hull_faces(verts)]
    a = spherical_mosaic(cells, mode="geometric").report()
    b = spherical_mosaic(cells).report()
    assert (a.n_mean, a.v_mean, a.p) == (b.n_mean, b.v_mean, b.p)


def test_open_rings_are_closed_and_counted_and_limits_named(tmp_path, monkeypatch):
    from mosaic2d import _sphere_io

    cells = _as_lonlat(_voronoi_cells(_random_points(16, 8)))
    feats = [{"type": "Feature", "properties": {"id": k},
              "geometry": {"type": "Polygon", "coordinates": [c.rings[0][:-1].tolist()]}}  # open rings
             for k, c in enumerate(cells)]
    path = tmp_path / "open.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    r = analyze_sphere_file(path)
    assert (r.n_cells, r.n_nodes, r.euler) == (16, 28, 2)
    assert r.extra["cleaning"]["open rings closed"] == 16
    assert any("16 open rings closed" in w for w in r.warnings)
    monkeypatch.setattr(_sphere_io, "MAX_VERTICES", 50)
    with pytest.raises(MosaicInputError, match="more than 50 vertices"):
        analyze_sphere_file(path)


def test_demo_step_writes_reports_and_pictures(tmp_path, samples):
    from globalchart import read_report
    from mosaicrun.commands import sphere

    if not (samples / "pb2002" / "PB2002_plates.dig.txt").exists():
        pytest.skip("samples/pb2002 missing")
    reports, pictures = sphere.demo(tmp_path)
    plates = read_report(reports[0])
    assert (plates.n_cells, plates.n_nodes, plates.n_edges) == (52, 100, 150)
    assert all(p.stat().st_size > 10_000 for p in pictures)
    if len(reports) > 1:
        assert read_report(reports[1]).extra["topology_counts"]["X"] == 268


def test_cli_planar_map_on_a_sphere(tmp_path):
    import shapely
    from shapely.geometry import box

    pts = shapely.multipoints(np.random.default_rng(1).uniform(0, 10, (80, 2)))
    polys = shapely.get_parts(shapely.intersection(shapely.get_parts(shapely.voronoi_polygons(pts)),
                                                   box(0, 0, 10, 10)))
    f = tmp_path / "cells.geojson"
    f.write_text(json.dumps({"type": "FeatureCollection", "crs": {"type": "name", "properties": {
        "name": "urn:ogc:def:crs:OGC:1.3:CRS84"}}, "features": [
        {"type": "Feature", "properties": {}, "geometry": json.loads(shapely.to_geojson(p))} for p in polys]}))
    out = tmp_path / "r.json"
    assert main(["sphere", str(f), "--sphere-radius", "20", "--mode", "topological", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    cap = r["sphere_cap"]
    assert r["kind"] == "planar" and cap["sphere_radius"] == 20.0 and cap["mu"] > 0
    assert cap["v_formula_planar"] == pytest.approx(r["v_formula"])
    assert cap["v_formula_spherical"] < cap["v_formula_planar"]
    assert any("lon/lat degrees distort" in w for w in r["warnings"])
    assert main(["sphere", str(f), "--sphere-radius", "20", "--cell-key", "x"]) == 2


def test_a_cell_with_a_hole_round_the_pole():
    # the cube's top face (round the north pole) as an annulus with a hole, and the hole as its own cell
    faces = _hull_faces(_CUBE)
    top = next(f for f in faces if _CUBE[f][:, 2].min() > 0)
    ring = lambda xyz: np.vstack([xyz_to_lonlat(xyz), xyz_to_lonlat(xyz[:1])])
    inner = _CUBE[top] * [0.5, 0.5, 1.0]
    cells = [SphereCell(str(k), [ring(_CUBE[f])], [False]) for k, f in enumerate(faces) if f is not top]
    cells.append(SphereCell("annulus", [ring(_CUBE[top]), ring(inner[::-1])], [False, True]))
    cells.append(SphereCell("hole", [ring(inner)], [False]))
    m = spherical_mosaic(cells)
    assert m.cells["area"].sum() == pytest.approx(4 * np.pi, rel=1e-9)
    area = dict(zip(m.cells["name"], m.cells["area"]))
    assert area["annulus"] + area["hole"] == pytest.approx(4 * np.pi / 6, rel=1e-9)
    assert 0 < area["hole"] < area["annulus"]
    r = m.report()
    assert r.n_nodes == 8 and m.defects["cells without nodes"] == 1  # the hole touches one cell only
    assert any("cells without nodes" in w for w in r.warnings)


@pytest.mark.parametrize("case", ["overlay format", "cap refuses the map"])
def test_cli_sphere_refusals_write_nothing(tmp_path, samples, capsys, case):
    outs = [tmp_path / "r.json", tmp_path / "t"]
    if case == "overlay format":
        args = ["sphere", str(samples / "pb2002" / "PB2002_plates.dig.txt"), "--overlay", str(tmp_path / "x.txt")]
    else:  # one crack, no cell: the cap correction has nothing to correct
        f = tmp_path / "one.geojson"
        f.write_text('{"type": "LineString", "coordinates": [[0, 0], [1, 1]]}')
        outs.append(tmp_path / "o.png")
        args = ["sphere", str(f), "--sphere-radius", "10", "--overlay", str(outs[-1])]
    assert main(args + ["--json", str(outs[0]), "--tables", str(outs[1])]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mosaic: error:") and "\n" not in err
    assert not any(p.exists() for p in outs)


def test_pieces_split_at_the_antimeridian_are_pointed_out_whatever_their_property(tmp_path, shared_data):
    # Bird's plates with their code under another name: KE and BR, cut at lon 180, are two cells each
    # unless --cell-key names the property; the hint once knew only 'Code', 'name' and 'id'
    d = json.loads((shared_data / "pb2002" / "PB2002_plates.geojson").read_text())
    for f in d["features"]:
        f["properties"] = {"PLATE": f["properties"]["Code"]}
    path = tmp_path / "renamed.geojson"
    path.write_text(json.dumps(d))
    r = analyze_sphere_file(path)
    assert r.n_cells == 54 and any("--cell-key PLATE" in w for w in r.warnings)
    assert analyze_sphere_file(path, cell_key="PLATE").n_cells == 52
    # a solid whose edges merely lie along lon 180 (no two faces share a property) gets no hint
    verts, *_ = SOLIDS["octahedron"]
    faces = _hull_faces(verts)
    octa = tmp_path / "octa.geojson"
    octa.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"face": k}, "geometry": {"type": "Polygon",
         "coordinates": [np.vstack([c.rings[0]]).tolist()]}}
        for k, c in enumerate(_as_lonlat([[verts[f]] for f in faces]))]}))
    assert not any("cell-key" in w for w in analyze_sphere_file(octa).warnings)


def test_dense_voronoi_keeps_edges_shorter_than_the_snapping_distance():
    # snapping mends vertices two cells wrote apart; a short edge (a dense Voronoi map on Earth has
    # dozens under the default 1 km) is two vertices joined by a segment, and stays an edge
    from mosaic2d.sphere import DEFAULT_SNAP_KM, EARTH_RADIUS_KM

    n = 4000
    cells = _voronoi_cells(_random_points(n, 7))
    km = [EARTH_RADIUS_KM * np.linalg.norm(np.diff(np.vstack([r[0], r[0][:1]]), axis=0), axis=1) for r in cells]
    assert np.sum(np.concatenate(km) < DEFAULT_SNAP_KM) >= 20  # both cells list each short edge
    for m in (spherical_mosaic(cells), spherical_mosaic(_as_lonlat(cells))):
        r = m.report()
        assert (r.n_cells, r.n_nodes, r.n_edges, r.euler) == (n, 2 * n - 4, 3 * n - 6, 2)
        assert r.n_mean == 3.0 and r.extra["cleaning"]["vertices merged by snapping"] == 0


def test_a_copy_of_a_node_a_few_metres_off_still_merges_without_collapsing_a_short_edge():
    # one cell wrote its copy of a node 10 m off, at the end of an edge under 1 km: the copy joins its
    # node, and the node stays apart from the edge's other end (they merged before)
    from mosaic2d.sphere import EARTH_RADIUS_KM

    n = 4000
    cells = _voronoi_cells(_random_points(n, 7))
    moved = 0
    for rings in cells:
        r = rings[0]
        for k in range(len(r)):
            a, b = r[k], r[(k + 1) % len(r)]
            if EARTH_RADIUS_KM * np.linalg.norm(a - b) < 1.0:
                t = (a - b) - np.dot(a - b, a) * a
                r[k] = a + 0.010 / EARTH_RADIUS_KM * t / np.linalg.norm(t)
                r[k] /= np.linalg.norm(r[k])
                moved += 1
                break
        if moved == 5:
            break
    assert moved == 5
    r = spherical_mosaic(cells).report()
    assert (r.n_cells, r.n_nodes, r.n_edges, r.euler) == (n, 2 * n - 4, 3 * n - 6, 2)
    assert r.extra["cleaning"]["vertices merged by snapping"] == 5
