"""The image pipeline against exact synthetic truth, on real photos, and on bad input."""

import numpy as np
import pytest

from globalchart.errors import MosaicInputError
from mosaic2d import analyze_image, analyze_labels, analyze_mask
from mosaic2d.synthetic import breakup, lattice, poisson_lines, render, voronoi

NOISY = dict(blur=1.0, noise=0.05, texture=0.08, uneven=0.5)


def _errors(syn, px, **kw):
    img = render(syn, px_per_unit=px, line_width=3, rng=0, **kw)
    r = analyze_image(img).report(bootstrap=0)
    t = syn.truth().report()
    return r, t


@pytest.fixture(scope="module")
def vor():
    return voronoi(150, rng=3)  # 114 interior cells


def test_voronoi_clean_meets_targets(vor):
    # ~26 px per mean edge, 3 px cracks
    r, t = _errors(vor, 450)
    assert t.n_cells >= 100
    assert abs(r.n_mean - t.n_mean) <= 0.1
    assert abs(r.p - t.p) <= 0.05
    assert abs(r.n_cells - t.n_cells) <= 0.05 * t.n_cells
    # measured 0.00 (issue target 0.1) since every four-branch cluster of a Voronoi-like image is
    # split into two Y's; -0.02 before, -0.15 before clusters that are not an X were split at all
    assert abs(r.v_mean - t.v_mean) <= 0.1


def test_voronoi_noisy_meets_target(vor):
    r, t = _errors(vor, 450, **NOISY)
    assert abs(r.v_mean - t.v_mean) <= 0.2
    assert abs(r.n_mean - t.n_mean) <= 0.1


def test_breakup_is_t_dominated():
    syn = breakup(150, rng=3)
    r, t = _errors(syn, 600)
    assert t.p == 0.0
    assert abs(r.v_mean - t.v_mean) <= 0.1
    assert abs(r.n_cells - t.n_cells) <= 0.05 * t.n_cells
    # measured p = 0.016 and n̄ 0.03 high since a T-dominated image keeps a short edge's measured
    # direction (clipped to keep its cells convex) instead of the middle of that range, which
    # leaned every junction beside it towards a Y: before, p = 0.075 and n̄ 0.10 high
    assert r.p <= 0.05 and abs(r.n_mean - t.n_mean) <= 0.1


def test_poisson_lines_are_x_dominated():
    syn = poisson_lines(28, rng=3)
    r, t = _errors(syn, 700)
    assert abs(r.v_mean - t.v_mean) <= 0.1
    # many Poisson-line cells are slivers below the crack width (24 of the 126 interior cells have an
    # inradius under half the crack width at this scale; 13 of the 153 interior nodes lie within
    # 10 px of the frame, where the cracks merge with the frame line), and crossings a few pixels
    # apart interact: p and n̄ come out low, the targets are not met for lines. Measured
    # p = 0.77, n̄ = 3.51 against 0.97 and 3.95 (before junction clusters whose outer branches pair
    # into straight cracks were read as crossings: 0.65 and 3.16); node by node, see
    # test_image_topology.py
    assert r.p >= 0.74 and r.n_mean >= 3.45


@pytest.mark.parametrize("name", ["square", "hexagonal", "brick"])
def test_lattice_renders(name):
    syn = lattice(name, 6, 6)
    truth = syn.truth().report()
    r = analyze_image(render(syn, px_per_unit=40, line_width=3)).report()
    assert (r.n_mean, r.v_mean, r.p) == pytest.approx((truth.n_mean, truth.v_mean, truth.p), abs=0.02)


def test_light_cracks_and_polarity():
    syn = voronoi(40, rng=2)
    img = render(syn, px_per_unit=250, line_width=3)
    dark = analyze_image(img)
    light = analyze_image(255 - img)
    assert dark.info["segmentation"]["polarity"] == "dark"
    assert light.info["segmentation"]["polarity"] == "light"
    assert light.report().n_cells == dark.report().n_cells


@pytest.mark.parametrize("width", [15, 20])
def test_wide_cracks_are_found_either_polarity(width):
    # close-ups of mud cracks have cracks 15-20 px wide, wider than the first top-hat's 15 px window:
    # polarity was read as light and the mask came out empty ("no cracks found")
    syn = voronoi(60, rng=3)
    img = render(syn, px_per_unit=1000, line_width=width, rng=0)
    t = syn.truth().report()
    for im, pol in ((img, "dark"), (255 - img, "light")):
        res = analyze_image(im)
        r = res.report(bootstrap=0)
        assert res.info["segmentation"]["polarity"] == pol
        assert res.info["segmentation"]["crack_width"] == pytest.approx(width, rel=0.15)
        assert abs(r.n_cells - t.n_cells) <= 2 and abs(r.n_mean - t.n_mean) < 0.12


def test_mask_input_and_labels_agree():
    syn = lattice("square", 5, 5)
    img = render(syn, px_per_unit=30, line_width=3)
    mask = img < 128
    r1 = analyze_image(mask.astype(np.uint8), mask=True).report()
    r2 = analyze_mask(mask).report()
    assert (r1.n_mean, r1.v_mean, r1.p) == (r2.n_mean, r2.v_mean, r2.p) == (4.0, 4.0, 1.0)


def _voronoi_labels(size=500):
    """A Voronoi mosaic (80 cells) and its cells filled as a label image (y up)."""
    import cv2

    syn = voronoi(80, rng=9)
    lab = np.zeros((size, size), np.int32)
    for i, poly in enumerate(syn.polygons):
        xy = np.asarray(poly.exterior.coords)
        pts = np.column_stack([xy[:, 0] * size - 0.5, (1 - xy[:, 1]) * size - 0.5])
        cv2.fillPoly(lab, [np.round(pts).astype(np.int32)], i + 1)
    return syn, lab


def test_analyze_labels_voronoi_against_truth():
    syn, lab = _voronoi_labels()
    m = analyze_labels(lab)
    r, t = m.report(), syn.truth().report()
    assert abs(r.n_cells - t.n_cells) <= 2
    assert abs(r.v_mean - t.v_mean) <= 0.25
    assert set(np.unique(m.cells["label"])) <= set(range(1, len(syn.polygons) + 1))


def test_report_has_params_and_is_reproducible(vor):
    img = render(vor, px_per_unit=200, line_width=3)
    a = analyze_image(img)
    r1, r2 = a.report(bootstrap=200, rng=5), a.report(bootstrap=200, rng=5)
    strip = lambda r: {k: v for k, v in r.to_dict().items() if k != "timings"}  # clocks differ
    assert strip(r1) == strip(r2)
    for key in ("straight_tol", "mode", "preset", "cracks", "threshold", "bootstrap", "seed", "version",
                "graph_tol"):
        assert key in r1.params
    lo, hi = r1.intervals["v_mean"]
    assert lo <= r1.v_mean <= hi
    assert r1.extra["v_difference"] == pytest.approx(abs(r1.v_mean - r1.v_formula))
    assert {"segment", "skeleton", "graph", "corners"} <= set(r1.timings)


def test_no_interior_cell_reports_zeros_and_says_so():
    img = np.full((100, 100), 200, np.uint8)
    img[:, 48:51] = 30
    img[48:51, :] = 30  # one X, four frame cells
    r = analyze_image(img).report()
    assert r.n_nodes == 1 and r.n_mean == 4.0
    assert r.n_cells == 0 and r.v_mean == 0.0
    assert any("no interior cells" in w for w in r.warnings)


@pytest.mark.parametrize("what", ["uniform", "all crack", "single crack", "tiny"])
def test_bad_images(what):
    img = np.full((100, 100), 200, np.uint8)
    if what == "all crack":
        with pytest.raises(MosaicInputError, match="crack everywhere|is crack"):
            analyze_image(np.ones((60, 60), np.uint8), mask=True)
        return
    if what == "single crack":
        img[:, 50:53] = 20
        match = "single crack"
    elif what == "tiny":
        img = img[:10, :10]
        match = "too small"
    else:
        match = "uniform|no cracks"
    with pytest.raises(MosaicInputError, match=match):
        analyze_image(img)


def test_real_mudcrack_is_y_dominated(shared_data):
    r = analyze_image(shared_data / "photos" / "mudcrack_yellow_river.png").report(bootstrap=0)
    assert r.p > 0.7 and r.v_mean > 5
    assert abs(r.v_mean - r.v_formula) < 0.5


def test_real_craquelure_is_t_dominated(shared_data):
    r = analyze_image(shared_data / "photos" / "craquelure_image_3.jpg").report(bootstrap=0)
    assert r.p < 0.5
    # 29 interior junctions since the noise floor keeps the paint's texture blobs out of the mask
    # (they used to add a dozen spurious nodes)
    assert r.n_nodes > 25 and r.n_cells >= 5
    # its overexposed corner (4.6 % of the pixels at 255, reaching the frame) is surface, no margin
    assert not any("margin" in w for w in r.warnings)


def test_analyze_labels_finds_the_outside_of_a_round_sample():
    syn, lab = _voronoi_labels()
    full = analyze_labels(lab).report()
    yy, xx = np.mgrid[:lab.shape[0], :lab.shape[1]]
    lab[(yy - 250) ** 2 + (xx - 250) ** 2 > 200 ** 2] = 0  # empty space around a disc
    m = analyze_labels(lab)
    r = m.report()
    # the fragments cut by the disc's rim are frame cells; the interior statistics hold
    assert m.counts()["frame_cells"] > 20 and r.n_cells >= 20
    assert abs(r.v_mean - full.v_mean) < 0.3 and abs(r.n_mean - full.n_mean) < 0.15


@pytest.mark.parametrize("seed", [17, 19, 23, 29, 31, 37])
def test_noisy_breakup_at_18_px_keeps_width_and_t_junctions(seed):
    # ~18 px per mean edge: blur and noise once widened the thresholded cracks to 4.6-5 px (the
    # smoothing's cut at half the peak), and close T's then read as Y's (Δv̄ up to +0.43)
    syn = breakup(150, rng=seed)
    res = analyze_image(render(syn, px_per_unit=300, line_width=3, rng=seed, **NOISY))
    assert abs(res.info["segmentation"]["crack_width"] - 3.0) <= 0.5
    r, t = res.report(bootstrap=0), syn.truth().report()
    assert abs(r.v_mean - t.v_mean) <= 0.2


def test_thin_cracks_are_read_at_twice_the_resolution():
    # 2 px cracks at ~18 px per mean edge: at their own resolution the direction fits span a few
    # pixels and Voronoi's v̄ erred by -0.08 on average (-0.16 at 12 px per edge); the balanced
    # preset now doubles the resolution below 2.5 px
    dv = []
    for seed in (17, 19, 23, 29):
        syn = breakup(150, rng=seed)
        res = analyze_image(render(syn, px_per_unit=300, line_width=2, rng=0))
        assert res.params["upsampled"] and res.info["scale"] == 2.0
        r, t = res.report(bootstrap=0), syn.truth().report()
        assert abs(r.n_mean - t.n_mean) <= 0.1 and abs(r.v_mean - t.v_mean) <= 0.1
        assert abs(r.p - t.p) <= 0.05 and abs(r.n_cells - t.n_cells) <= 0.05 * t.n_cells
        syn = voronoi(150, rng=seed)
        r, t = analyze_image(render(syn, px_per_unit=300, line_width=2, rng=0)).report(bootstrap=0), syn.truth().report()
        dv.append(r.v_mean - t.v_mean)
    assert np.mean(np.abs(dv)) <= 0.1


def test_thin_cracks_in_a_large_image_are_read_as_given_with_a_warning():
    img = render(breakup(40, rng=1), px_per_unit=150, line_width=2, rng=0)
    res = analyze_image(img, max_pixels=2 * img.size)  # room for the image, not for twice its side
    assert not res.params["upsampled"] and res.info["scale"] == 1.0
    assert any("twice the resolution" in w for w in res.warnings)


def test_a_given_crack_width_is_kept_when_thin_cracks_are_read_at_twice_the_size():
    # the docs: --crack-width overrides the measured width; at twice the size it doubles with the image
    img = render(voronoi(60, rng=4), px_per_unit=400, line_width=2, rng=0)
    res = analyze_image(img, crack_width_px=2.0)
    assert res.params["upsampled"] and res.info["segmentation"]["crack_width"] == 4.0


@pytest.fixture(scope="module")
def plain():
    syn = voronoi(150, rng=1)
    img = render(syn, px_per_unit=500, line_width=3, rng=0)
    return img, analyze_image(img).report(bootstrap=0)


@pytest.mark.parametrize("value, pad", [(0, 40), (255, 40), (0, 5)])
def test_a_uniform_margin_is_outside_the_map(plain, value, pad):
    # a scanner's margin or a padded border: its edge closes the cells as the frame does; read as
    # surface, the cracks ended on it in free tips and v̄ came out 0.37 low
    img, clean = plain
    res = analyze_image(np.pad(img, pad, constant_values=value))
    r = res.report(bootstrap=0)
    assert any("uniform margin" in w for w in res.warnings)
    assert abs(r.n_cells - clean.n_cells) <= 1 and abs(r.v_mean - clean.v_mean) < 0.05
    assert abs(r.n_nodes - clean.n_nodes) <= 2 and res.info["graph"]["free_tips"] <= 2


@pytest.mark.parametrize("nodata", [np.nan, -9999.0])
def test_no_data_pixels_are_outside_the_map(plain, nodata):
    img, clean = plain
    f = img.astype(np.float32) / 255
    f[:50, :50] = nodata                      # a GIS export's no-data corner
    res = analyze_image(f)
    r = res.report(bootstrap=0)
    assert any("no-data" in w for w in res.warnings)
    assert abs(r.n_cells - clean.n_cells) <= 2 and abs(r.v_mean - clean.v_mean) < 0.05


def test_a_single_crack_is_named_as_such():
    # one thin dark crack on a uniform ground: the polarity test leant to light and the image was
    # called crackless ("no thin dark or light lines")
    a = np.full((300, 300), 200, np.uint8)
    a[:, 148:151] = 50
    with pytest.raises(MosaicInputError, match="the cracks never meet"):
        analyze_image(a)


def test_a_voronoi_image_reads_no_crossing_and_a_line_image_keeps_them():
    # two Y's closer than ~3 px share one pixel cluster and pass the X test; in an image where T's
    # and four-branch clusters are both rare every such cluster is two Y's (a Voronoi has no X)
    res = analyze_image(render(voronoi(150, rng=3), px_per_unit=300, line_width=3, rng=0))
    nodes = res.mosaic.nodes
    inner = nodes["is_node"] & ~nodes["frame"]
    # (clusters of five or more, three vertices within a crack width, are left alone: one here)
    assert res.info["graph"]["y_pairs"] and not np.any(nodes["n_branches"][inner] == 4)
    lines = analyze_image(render(poisson_lines(28, rng=3), px_per_unit=700, line_width=3, rng=0),
                          reader="graph")
    ln = lines.mosaic.nodes
    assert not lines.info["graph"]["y_pairs"]
    assert np.mean(ln["n_branches"][ln["is_node"] & ~ln["frame"]] >= 4) > 0.3


@pytest.mark.parametrize("make", [voronoi, breakup])
def test_most_draws_meet_the_clean_targets_at_18_px_per_edge(make):
    # issue 3's clean targets at ~18 px per mean edge (300 px/unit), over twelve draws: measured
    # 10 of 12 (Voronoi) and 11 of 12 (breakup); 9 and 8 before the priors for coarse images
    met = 0
    for seed in (1, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37):
        r, t = _errors(make(150, rng=seed), 300)
        met += (abs(r.n_mean - t.n_mean) <= 0.1 and abs(r.v_mean - t.v_mean) <= 0.1
                and abs(r.p - t.p) <= 0.05 and abs(r.n_cells - t.n_cells) <= 0.05 * t.n_cells)
    assert met >= 10


def test_a_margin_is_no_evidence_for_the_prior_on_close_junctions(plain):
    # cracks ending on a margin's edge are T's whatever the mosaic: counted, a Voronoi-like photo
    # with a border read as half T's and lost its Y-pair prior
    img, _ = plain
    clean = analyze_image(img).info["graph"]
    padded = analyze_image(np.pad(img, 40, constant_values=0)).info["graph"]
    assert padded["t_share_resolved"] <= 0.25 and padded["t_rare"] == clean["t_rare"]
    assert padded["y_pairs"] == clean["y_pairs"]


@pytest.mark.parametrize("fill", [0, 255])
def test_a_rotated_photo_s_fill_is_outside_the_map(fill):
    # a deskewed photo gets four fill triangles at its corners, not one margin region: read as
    # surface, every crack ended on them in a free tip and v̄ came out ~1 low without a word
    from PIL import Image

    img = render(voronoi(150, rng=1), px_per_unit=500, line_width=3, rng=0)
    rot = np.asarray(Image.fromarray(img).rotate(30, expand=True, fillcolor=fill, resample=Image.NEAREST))
    res = analyze_image(rot)
    r = res.report(bootstrap=0)
    straight = analyze_image(img).report(bootstrap=0)
    assert any("uniform margin" in w for w in res.warnings)
    assert res.info["graph"]["free_tips"] <= 2
    assert abs(r.v_mean - straight.v_mean) < 0.2 and r.n_cells >= 0.6 * straight.n_cells


def test_transparent_pixels_are_outside_the_map(plain):
    img, clean = plain
    rgba = np.dstack([img] * 3 + [np.full(img.shape, 255, np.uint8)])
    rgba[:60, :, 3] = 0                                  # a cut-out: the top strip transparent
    res = analyze_image(rgba)
    r = res.report(bootstrap=0)
    cropped = analyze_image(img[60:]).report(bootstrap=0)
    assert any("transparent" in w for w in res.warnings) and res.info["graph"]["free_tips"] <= 2
    assert abs(r.n_cells - cropped.n_cells) <= 2 and abs(r.v_mean - cropped.v_mean) < 0.1
    with pytest.raises(MosaicInputError, match="transparent"):
        analyze_image(np.dstack([img] * 3 + [np.zeros(img.shape, np.uint8)]))


@pytest.mark.parametrize("reader", ["graph", "lines"])
def test_cells_of_fewer_than_three_corners_are_noted_by_either_reader(shared_data, reader):
    # the straight-crack reader left the note out: 4 of the craquelure's 6 interior cells have v = 2
    res = analyze_image(shared_data / "photos" / "craquelure_image_3.jpg", reader=reader)
    m = res.mosaic
    k = int(np.sum(m.cells["v"][m.interior_cells] < 3))
    notes = [w for w in res.warnings if "fewer than 3 corners" in w]
    assert (notes == [f"{k} interior cell(s) have fewer than 3 corners (curved or incomplete cracks)"]) if k \
        else not notes
    if reader == "lines":
        assert k > 0
