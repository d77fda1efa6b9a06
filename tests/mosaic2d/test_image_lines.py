"""The straight-crack reader (reader="lines") against exact synthetic truth."""

import numpy as np
import pytest

from globalchart.errors import MosaicValueError
from mosaic2d.image import analyze_image, analyze_mask
from mosaic2d.overlay import draw_overlay
from mosaic2d.synthetic import _from_lines, bricks, poisson_lines, render, square_lattice


def _errors(syn, px, **kw):
    truth = syn.truth().report()
    r = analyze_image(render(syn, px_per_unit=px, line_width=3, rng=0), **kw).report(bootstrap=0)
    return (r.n_mean - truth.n_mean, r.v_mean - truth.v_mean, r.p - truth.p,
            (r.n_cells - truth.n_cells) / truth.n_cells), r


@pytest.mark.parametrize("syn", [square_lattice(6, 5), bricks(4, 6)], ids=["square", "bricks"])
def test_lattices_exact(syn):
    """X crossings and T's of straight cracks: the lines reader gives the exact mosaic."""
    truth = syn.truth().report()
    r = analyze_image(render(syn, px_per_unit=30, line_width=3), reader="lines").report(bootstrap=0)
    assert (r.n_nodes, r.n_cells) == (truth.n_nodes, truth.n_cells)
    assert (r.n_mean, r.v_mean, r.p) == pytest.approx((truth.n_mean, truth.v_mean, truth.p), abs=1e-12)
    assert r.params["reader"] == "lines"


def test_covered_triangle_recovered():
    """Three cracks around a cell the crack width covers: the graph reader sees one node, the lines
    reader the three crossings and the cell between them."""
    # a triangle of side ~0.01 (3 px at 300 px/unit, inradius ~0.9 px < the 1.5 px half-width)
    c = np.array([0.5, 0.5])
    lines = []
    for k, ang in enumerate((10.0, 70.0, 130.0)):
        u = np.array([np.cos(np.radians(ang)), np.sin(np.radians(ang))])
        n = np.array([-u[1], u[0]])
        p0 = c + 0.003 * n
        lines.append(np.array([p0 - 2 * u, p0 + 2 * u]))
    lines += [np.array([[0.0, 0.2], [1.0, 0.2]]), np.array([[0.0, 0.8], [1.0, 0.8]]),
              np.array([[0.2, 0.0], [0.2, 1.0]]), np.array([[0.8, 0.0], [0.8, 1.0]])]
    syn = _from_lines(lines, 1.0, 1.0)
    truth = syn.truth().report()
    small = min(p.area for p in syn.polygons)
    assert small < (1.5 / 300) ** 2 * 3 * np.sqrt(3)       # the raster cannot show it
    img = render(syn, px_per_unit=300, line_width=3)
    g = analyze_image(img, reader="graph").report(bootstrap=0)
    r = analyze_image(img, reader="lines").report(bootstrap=0)
    assert g.n_cells < truth.n_cells
    assert (r.n_nodes, r.n_cells) == (truth.n_nodes, truth.n_cells)
    assert r.n_mean == pytest.approx(truth.n_mean) and r.v_mean == pytest.approx(truth.v_mean)


def test_poisson_lines_within_targets():
    """A Poisson-line draw no rule of the reader was tuned on (the bench's are seeds 3–23), at ~95 px
    per mean edge: the issue's clean targets, where the graph reader misses them."""
    syn = poisson_lines(28, rng=41)
    e, r = _errors(syn, 1400, reader="lines")
    assert abs(e[0]) <= 0.1 and abs(e[1]) <= 0.1 and abs(e[2]) <= 0.05 and abs(e[3]) <= 0.05, e
    g, _ = _errors(syn, 1400, reader="graph")
    assert abs(e[0]) < abs(g[0]) and abs(e[3]) < abs(g[3])
    assert r.extra["image"]["graph"]["lines"]["cracks"] >= 25      # of the 28 lines, some clip a corner


@pytest.mark.parametrize("seed, px", [(31, 450), (31, 700), (43, 450)])
def test_crack_running_on_to_the_frame_is_not_a_stem(seed, px):
    """Held-out draws at ~30 and ~47 px per mean edge where a shallow crossing near the frame merges two
    cracks into one band: read as a stem ending on the other crack, the draw misses the targets (p by
    0.06–0.07, or 11% of the cells); read on to the frame, it meets them."""
    e, _ = _errors(poisson_lines(28, rng=seed), px, reader="lines")
    assert abs(e[0]) <= 0.1 and abs(e[1]) <= 0.1 and abs(e[2]) <= 0.05 and abs(e[3]) <= 0.05, e


def test_reader_keeps_its_ends_where_it_placed_them():
    """Regression: the traced-map snapping once moved every trace end within the tolerance onto its
    nearest trace (right for hand-digitised maps). The reader places its ends itself (stems half a
    pixel past the crack they end on, junctions shared), and with its ends moved its n̄ at ~30 px per
    mean edge erred by 0.078 on average over these draws instead of 0.055 (the bench's figures)."""
    err = [abs(_errors(poisson_lines(28, rng=s), 450, reader="lines")[0][0]) for s in (17, 23, 31, 47, 53)]
    assert np.mean(err) <= 0.065, err


def test_overlay_draws_the_cracks():
    syn = square_lattice(3, 3)
    img = render(syn, px_per_unit=40, line_width=3)
    res = analyze_image(img, reader="lines")
    assert res.traces is not None and len(res.traces) == 4       # the 2 + 2 inner lines, whole
    out = draw_overlay(res)
    assert out.ndim == 3 and out.shape[2] == 3
    assert (out == 255).all(axis=2).any()                          # the white cracks


def test_bad_reader():
    img = render(square_lattice(3, 3), px_per_unit=40, line_width=3)
    with pytest.raises(MosaicValueError, match="reader"):
        analyze_image(img, reader="curves")
    with pytest.raises(MosaicValueError, match="outside"):
        analyze_mask(img < 128, reader="lines", outside=np.zeros(img.shape, bool))


def test_auto_reader_choice():
    """auto reads straight cracks where crossings abound, the graph elsewhere, and says which."""
    from mosaic2d.synthetic import voronoi

    lines = analyze_image(render(poisson_lines(28, rng=41), px_per_unit=700, line_width=3, rng=0))
    vor = analyze_image(render(voronoi(60, rng=2), px_per_unit=300, line_width=3, rng=0))
    assert lines.info["reader"]["chosen"] == "lines" and lines.params["reader"] == "lines"
    assert lines.info["reader"]["x_share"] >= 0.2 > vor.info["reader"]["x_share"]
    assert vor.info["reader"] == {"asked": "auto", "chosen": "graph", "x_share": vor.info["reader"]["x_share"]}
    assert vor.traces is None and lines.traces is not None


def test_auto_keeps_the_graph_reader_on_real_photos(shared_data):
    """The mud cracks (Y's) and the craquelure (T's) have almost no crossings: auto reads them junction
    by junction, as before the straight-crack reader existed."""
    for name in ("mudcrack_yellow_river.png", "craquelure_image_3.jpg"):
        res = analyze_image(shared_data / "photos" / name)
        assert res.info["reader"]["chosen"] == "graph" and res.info["reader"]["x_share"] < 0.1, name
