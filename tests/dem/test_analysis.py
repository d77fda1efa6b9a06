"""Fragments, label images, the pattern decision and one small run end to end."""

import json

import numpy as np
import pytest

from dem._exact import cloud_mosaic
from dem.fragments import fragment_labels, label_image, section_image
from dem.pattern import decide_pattern, junction_stats, survey_2d
from dem.run import run_dem
from globalchart.errors import MosaicValueError


def test_fragment_labels_are_components_by_size():
    lab = fragment_labels(7, [0, 1, 3, 4, 5], [1, 2, 4, 5, 6])
    assert lab.tolist() == [1, 1, 1, 0, 0, 0, 0]


def _grid_sample(nx, ny, cut_x=None, cut_y=None):
    """Particles on a square grid; labels from straight cuts (an exact primitive or Y mosaic)."""
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x = np.stack([ix.ravel() + 0.5, iy.ravel() + 0.5], 1).astype(float)
    return x, np.array([nx, ny], float)


def test_label_image_of_four_quadrants_is_an_x_mosaic():
    """Cuts at x = 20, 40 and y = 20, 40 in a 40×40 periodic box: four squares meeting at X junctions."""
    x, box = _grid_sample(40, 40)
    lab = (x[:, 0] > 20).astype(int) + 2 * (x[:, 1] > 20).astype(int)
    mos, img, stats, geom = survey_2d(x, box, lab, min_fragment=1)
    assert stats["junctions"]["X"] >= 1 and stats["junctions"]["Y"] == 0
    assert stats["y_share"] == 0.0
    assert decide_pattern({"plane": [stats]})[0] == "primitive"


def test_label_image_of_hexagonal_cells_is_voronoi():
    """Fragments = Voronoi cells of a triangular lattice of seeds: a honeycomb, only Y junctions, v = 6."""
    x, box = _grid_sample(60, 52)
    a = 15.0
    seeds = np.array([[(i + 0.5 * (j % 2)) * a, j * a * np.sqrt(3) / 2] for i in range(4) for j in range(4)])
    box = np.array([4 * a, 4 * a * np.sqrt(3) / 2])
    g = np.random.default_rng(0)
    pts = g.random((3500, 2)) * box  # about one point per unit area, like DEM particles
    d = pts[:, None, :] - seeds[None]
    d -= box * np.round(d / box)
    lab = np.argmin((d**2).sum(-1), axis=1)
    mos, img, stats, geom = survey_2d(pts, box, lab, min_fragment=1)
    assert stats["y_share"] > 0.8
    assert stats["v_mean"] == pytest.approx(6.0, abs=0.6)
    assert decide_pattern({"plane": [stats]})[0] == "voronoi"


def test_section_image_cuts_the_right_plane():
    g = np.random.default_rng(1)
    x = g.random((3000, 3)) * 10
    lab = (x[:, 2] > 5).astype(int)  # two slabs stacked in z
    box = np.full(3, 10.0)
    img_z = section_image(x, box, lab, axis=2, offset=2.0, min_fragment=1)
    img_x = section_image(x, box, lab, axis=0, offset=2.0, min_fragment=1)
    assert np.unique(img_z).tolist() == [1]            # a z-section lies in one slab
    assert np.unique(img_x).tolist() == [1, 2]         # an x-section crosses both


def test_decide_pattern_rules():
    y = {"junctions": {"Y": 9, "T": 1, "X": 0, "R": 0}, "n_junctions": 10}
    t = {"junctions": {"Y": 0, "T": 6, "X": 4, "R": 0}, "n_junctions": 10}
    assert decide_pattern({"x": [y], "y": [y], "z": [y]})[0] == "voronoi"
    pat, ev = decide_pattern({"x": [t], "y": [t], "z": [y]})
    assert pat == "columnar" and ev["columnar_axis"] == "z"
    assert decide_pattern({"x": [t], "y": [t], "z": [t]})[0] == "primitive"


def test_too_few_junctions_are_no_evidence():
    """Columnar walls seen side on: strips whose cracks meet once or twice; their Y share is noise."""
    y = {"junctions": {"Y": 9, "T": 1, "X": 0, "R": 0}, "n_junctions": 10}
    t = {"junctions": {"Y": 0, "T": 6, "X": 4, "R": 0}, "n_junctions": 10}
    strip = {"junctions": {"Y": 1, "T": 1, "X": 0, "R": 0}, "n_junctions": 2}
    pat, ev = decide_pattern({"x": [strip], "y": [t], "z": [y]})
    assert pat == "columnar" and ev["columnar_axis"] == "z" and "ambiguous" not in ev
    assert ev["y_share"]["x"] == 0.5 and ev["too_few_junctions"] == {"x": 2}
    # pooled over the orientation's sections, enough junctions count again
    assert decide_pattern({"x": [strip] * 3, "y": [t], "z": [y]})[1]["y_planes"] == ["x", "z"]
    pat, ev = decide_pattern({"x": [strip], "y": [strip], "z": [strip]})
    assert pat is None and "fewer than 5" in ev["undecided"]


def test_small_run_reports_planar_mosaic(tmp_path):
    res = run_dem(400, dim=2, strain=(0.005, 0.005), steps=2500, rng=3, bootstrap=50)
    r = res.report
    assert r.kind == "planar" and r.pattern in ("primitive", "voronoi")
    assert 0 < r.extra["broken_fraction"] < 1
    assert r.n_cells > 0 and r.v_mean > 0
    assert r.params["seed"] == 3 and "version" in r.params
    h = r.extra["history"]
    assert len(h["t"]) == len(h["broken_fraction"])
    assert h["broken_fraction"][-1] == pytest.approx(r.extra["broken_fraction"], abs=1e-6)
    json.loads(r.to_json())


def test_same_seed_same_report():
    a = run_dem(150, dim=2, strain=(0.006, 0.006), steps=800, rng=5, bootstrap=20).report.to_dict()
    b = run_dem(150, dim=2, strain=(0.006, 0.006), steps=800, rng=5, bootstrap=20).report.to_dict()
    a.pop("timings"), b.pop("timings")
    assert a == b


def test_bad_strain_and_particles():
    with pytest.raises(MosaicValueError, match="invert the box"):
        run_dem(50, dim=2, strain=(-1.2, 0.0), steps=10)
    with pytest.raises(MosaicValueError, match="a 2D run needs at least 10 particles; got 0"):
        run_dem(0, dim=2)


@pytest.mark.parametrize("kind", ["voronoi", "primitive"])
def test_sections_classify_exact_3d_mosaics(kind):
    from dem.pattern import section_survey

    pts, box, lab = cloud_mosaic(kind, 0)
    pattern, evidence = decide_pattern(section_survey(pts, box, lab, sections=2, min_fragment=1))
    assert pattern == kind, evidence


def test_sections_of_columns_are_columnar():
    """Prisms: Voronoi cells in (x, y), cut into tall slabs along z — Y only on the sections normal to z."""
    from dem.pattern import section_survey

    pts, box, lab = cloud_mosaic("columnar", 3)
    pattern, evidence = decide_pattern(section_survey(pts, box, lab, sections=2, min_fragment=1))
    assert pattern == "columnar" and evidence["columnar_axis"] == "z", evidence


def test_crack_maps_read_columns_that_one_base_ties_together():
    """Voronoi prisms along z whose bonds across the cracks survive only in a base layer: one 3D
    fragment (the fragment sections see nothing), but every section away from the base is cut by the
    cracks, and the crack maps read columnar with the Y junctions normal to z."""
    from scipy.spatial import cKDTree

    from dem.fragments import fragment_labels
    from dem.pattern import crack_survey, section_survey

    g = np.random.default_rng(3)
    L = 16.0
    pts = g.random((4000, 3)) * L
    seeds = g.random((10, 2)) * L
    d = pts[:, None, :2] - seeds[None]
    d -= L * np.round(d / L)
    col = np.argmin((d**2).sum(-1), 1)
    pairs = cKDTree(pts, boxsize=L).query_pairs(1.2, output_type="ndarray")
    base = (pts[pairs[:, 0], 2] < 1.5) & (pts[pairs[:, 1], 2] < 1.5)
    i, j = pairs[(col[pairs[:, 0]] == col[pairs[:, 1]]) | base].T
    box = np.full(3, L)
    labels = fragment_labels(len(pts), i, j)
    sizes = np.bincount(labels)
    assert np.sum(sizes >= 8) == 1 and sizes.max() > 0.95 * len(pts)  # one piece in 3D (and loose points)
    sv = section_survey(pts, box, labels, sections=2)
    assert all(r["n_junctions"] == 0 for rows in sv.values() for r in rows)
    pattern, evidence = decide_pattern(crack_survey(pts, box, i, j, sections=2))
    assert pattern == "columnar" and evidence["columnar_axis"] == "z", evidence
    assert evidence["y_share"]["z"] > max(evidence["y_share"]["x"], evidence["y_share"]["y"]) + 0.15
    # with every crack bridged (all pairs intact) no section is cut
    i2, j2 = pairs.T
    assert all(r["n_junctions"] == 0 for rows in crack_survey(pts, box, i2, j2, sections=2).values() for r in rows)


def test_3d_run_reports_both_readings():
    """A small 3D run: the crack maps decide by default, the fragments' reading is kept, and the other way
    round with reading="fragments"; both read the same simulation."""
    from dem.sample import prepare_sample

    sample = prepare_sample(500, dim=3, rng=2)
    a = run_dem(sample, strain=(0.01, 0.01, 0.01), steps=4000, rng=1).report
    b = run_dem(sample, strain=(0.01, 0.01, 0.01), steps=4000, rng=1, reading="fragments").report
    assert a.extra["broken_fraction"] == b.extra["broken_fraction"] > 0.1
    assert a.params["reading"] == "cracks" and b.params["reading"] == "fragments"
    assert a.pattern == a.extra["crack_pattern"] == b.extra["crack_pattern"]
    assert a.extra["fragment_pattern"] == b.extra["fragment_pattern"]
    assert b.pattern == decide_pattern(b.extra["sections"])[0] and a.pattern == decide_pattern(a.extra["sections"])[0]
    assert a.extra["sections"] == b.extra["crack_sections"] and b.extra["sections"] == a.extra["fragment_sections"]
    with pytest.raises(MosaicValueError, match="reading must be one of"):
        run_dem(sample, strain=(0.01, 0.01, 0.01), steps=10, reading="bonds")


def test_junction_marks_show_what_the_counts_count():
    # two Y's a pixel apart are one X seen through the raster: the overlay's marks and the report's
    # junction counts must say the same (the overlay drew two Y's where the JSON counted one X)
    from mosaic2d import from_wedges

    from dem.pattern import junction_marks

    xy = [(0.0, 0.0), (1.0, 0.0), (30.0, 0.0), (60.0, 0.0)]
    ang = np.radians([0, 120, 240])
    m = from_wedges(xy, np.repeat(np.arange(4), 3), np.tile(ang, 4), np.arange(12) % 6, n_cells=6)
    stats = junction_stats(m, merge_px=2.0)
    marks = junction_marks(m, merge_px=2.0)
    assert stats["junctions"] == {"Y": 2, "T": 0, "X": 1, "R": 0} and stats["y_pairs_as_x"] == 1
    assert {k: int(np.sum(marks["kind"] == k)) for k in "YTXR"} == stats["junctions"]
    x = marks["x"][marks["kind"] == "X"]
    assert x.tolist() == [0.5]


def test_a_3d_run_without_a_mosaic_keeps_its_crack_maps_evidence():
    # barely strained: nothing to read; the crack maps' junction counts that say so stay in the report
    from dem.run import run_dem

    res = run_dem(300, dim=3, strain=(0.002, 0.002, 0.002), steps=3200, rng=1)
    ex = res.report.extra
    assert ex["no_mosaic"] and res.report.pattern is None
    assert set(ex["crack_sections"]) == {"x", "y", "z"} and "undecided" in ex["crack_pattern_evidence"]
