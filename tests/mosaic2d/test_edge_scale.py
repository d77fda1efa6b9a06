"""The mean edge in crack widths: measured on the image against the exact geometry, and the warning."""

import numpy as np
import pytest

from mosaic2d._edge_scale import EDGE_WIDTHS_OK, PIXEL_LENGTH
from mosaic2d.image import analyze_image
from mosaic2d.synthetic import breakup, render, voronoi


def exact_mean_edge(syn) -> float:
    """Network length over edge count from the exact polygons, the frame included (mosaic units)."""
    n_edges = syn.truth().nodes["n_branches"].sum() / 2
    return (sum(p.length for p in syn.polygons) + 2 * (syn.width + syn.height)) / 2 / n_edges


def test_digital_line_length_per_pixel():
    # an 8-connected line at angle θ has one pixel per max(|cos θ|, |sin θ|) of length
    th = np.linspace(0, np.pi / 2, 200001)
    assert PIXEL_LENGTH == pytest.approx(np.mean(1 / np.maximum(np.cos(th), np.sin(th))), rel=1e-6)


@pytest.mark.parametrize("make", [voronoi, breakup])
@pytest.mark.parametrize("px", [300, 700])
def test_mean_edge_of_the_image_is_the_geometry_s(make, px):
    syn = make(150, rng=5)
    res = analyze_image(render(syn, px_per_unit=px, line_width=3, rng=0))
    seg = res.info["segmentation"]
    assert seg["mean_edge_px"] == pytest.approx(exact_mean_edge(syn) * px, rel=0.03)
    assert seg["mean_edge_widths"] == pytest.approx(seg["mean_edge_px"] / seg["crack_width"], rel=1e-3)
    short = [w for w in res.warnings if "edges are short" in w]
    # 18 px per edge with 3 px cracks is 6 widths: warned; 42 px is 14: not
    assert bool(short) == (seg["mean_edge_widths"] < EDGE_WIDTHS_OK) == (px == 300)
    if short:   # 3 px cracks are as thin as a raster draws them: more pixels help
        assert "higher resolution" in short[0] and f"{seg['mean_edge_widths']:.1f} crack widths" in short[0]


def test_wide_cracks_are_not_told_to_get_more_pixels():
    # the same mosaic drawn at 700 px per unit with 8 px cracks: ~5 widths per edge, a property of the
    # scene (the cracks are wide), which a finer raster would not change
    syn = voronoi(150, rng=5)
    res = analyze_image(render(syn, px_per_unit=700, line_width=8, rng=0))
    short = [w for w in res.warnings if "edges are short" in w]
    assert res.info["segmentation"]["crack_width"] > 4 and len(short) == 1
    assert "higher resolution" not in short[0]


def test_a_dithered_palette_image_is_said_not_to_be_a_crack_map(tmp_path):
    # the mud photo saved as a web-palette GIF with dithering: tens of thousands of "junctions" a
    # pixel apart; the report must not pass that off as a mosaic with a mild note
    from pathlib import Path

    from PIL import Image

    from mosaic2d import analyze_image

    photo = Path(__file__).resolve().parents[2] / "samples" / "mudcrack_yellow_river.png"
    gif = tmp_path / "d.gif"
    Image.open(photo).convert("RGB").convert("P", palette=Image.WEB, dither=Image.FLOYDSTEINBERG).save(gif)
    rep = analyze_image(gif).report(bootstrap=0)
    assert any("dithered" in w for w in rep.warnings)
    assert not any("dithered" in w for w in analyze_image(photo).report(bootstrap=0).warnings)
