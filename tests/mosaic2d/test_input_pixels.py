"""The mosaic of a photo is in the photo's own pixels, whatever resolution it was analysed at."""

import numpy as np
import pytest

from mosaic2d.image import analyze_image
from mosaic2d.synthetic import render, voronoi


@pytest.fixture(scope="module")
def big():
    # 2400 x 2400 = 5.8 MP: the fast preset (4 MP) reads it at 0.83 of its size, balanced as it is
    return render(voronoi(60, rng=2), px_per_unit=2400, line_width=5, rng=0)


def _table_figures(res):
    m = res.mosaic
    inner = ~m.cells["frame"]
    return m.nodes["x"], m.nodes["y"], m.cells["area"], float(m.cells["area"][inner].sum())


def test_downsampled_analysis_reports_the_photos_pixels(big):
    fast, bal = analyze_image(big, preset="fast"), analyze_image(big, preset="balanced")
    assert fast.scale < 0.9 and bal.scale == 1.0
    H, W = big.shape
    for res in (fast, bal):
        x, y, area, _ = _table_figures(res)
        # within the photo's pixels (a working pixel centre lies up to half a pixel past the input's)
        assert -0.5 <= x.min() and x.max() <= W - 0.5 and -0.5 <= y.min() and y.max() <= H - 0.5
        assert x.max() > 0.99 * (W - 1)                    # frame nodes reach the photo's edge
        assert area.sum() == pytest.approx(H * W, rel=0.03)  # cells and cracks tile the photo
    # the same cells at either resolution: areas and node positions agree in the photo's pixels
    assert _table_figures(fast)[3] == pytest.approx(_table_figures(bal)[3], rel=0.02)
    from scipy.spatial import cKDTree

    pf = np.column_stack(_table_figures(fast)[:2])
    pb = np.column_stack(_table_figures(bal)[:2])
    assert np.median(cKDTree(pb).query(pf)[0]) < 1.5
    assert fast.mosaic.params["working_scale"] == pytest.approx(fast.scale)
    assert sum(p.area for p in fast.polygons()) == pytest.approx(sum(p.area for p in bal.polygons()), rel=0.02)
    assert fast.info["segmentation"]["mean_edge_px"] == pytest.approx(bal.info["segmentation"]["mean_edge_px"],
                                                                       rel=0.03)


def test_thin_cracks_read_at_twice_the_size_report_the_photos_pixels():
    img = render(voronoi(60, rng=4), px_per_unit=700, line_width=2, rng=0)
    res = analyze_image(img)                             # 2 px cracks: read at twice the resolution
    assert res.scale == 2.0 and res.params["upsampled"]
    x, y, area, _ = _table_figures(res)
    H, W = img.shape
    assert -0.5 <= x.min() and x.max() <= W - 0.5 and y.max() <= H - 0.5 and x.max() > 0.99 * (W - 1)
    assert area.sum() == pytest.approx(H * W, rel=0.03)
    r = res.report(bootstrap=0)
    assert sum(r.extra["cell_areas"]) == pytest.approx(float(area[~res.mosaic.cells["frame"]].sum()))
    # the overlay finds each node where the working raster has it: to_working inverts the tables
    xw, yw = res.working_xy(x, y)
    assert xw.max() <= res.labels.shape[1] - 1 + 1e-9 and xw.max() > 0.99 * (res.labels.shape[1] - 1)
