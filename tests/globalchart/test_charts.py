"""The charts: reports land where the paper's figures would put them."""

import numpy as np
import pytest

from globalchart import planar_report, polyhedral_report
from globalchart.charts import chart_figure, panels_for, save_chart
from globalchart.errors import MosaicValueError


def _points(ax):
    """(x, y) of every single-point line on an axes (report markers)."""
    out = []
    for line in ax.get_lines():
        x, y = line.get_data()
        if len(x) == 1:
            out.append((float(x[0]), float(y[0])))
    return out


def test_reports_placed_on_the_right_panels(tmp_path):
    mud = planar_report([3] * 9 + [2], [True] * 9 + [False], [6, 5, 6, 6], mode="geometric",
                        label="mud", intervals={"n_mean": [2.8, 3.0], "v_mean": [5.2, 6.1]})
    cut = polyhedral_report([6, 6, 7], [8, 8, 10], label="cut")
    assert panels_for([mud]) == ["symbolic2d"]
    assert panels_for([mud, cut]) == ["symbolic2d", "euler"]
    fig = chart_figure([mud, cut])
    ax2d, axe = fig.axes
    assert (pytest.approx(mud.n_mean), pytest.approx(mud.v_mean)) in _points(ax2d)
    assert (pytest.approx(cut.f_mean), pytest.approx(cut.v_mean)) in _points(axe)
    assert (pytest.approx(cut.f_mean), pytest.approx(cut.v_mean)) not in _points(ax2d)
    labels = [t.get_text() for t in ax2d.texts]
    assert "mud" in labels
    save_chart(fig, tmp_path / "c.svg")
    assert (tmp_path / "c.svg").read_text().lstrip().startswith("<?xml")


def test_reference_charts_draw_all_rows(tmp_path):
    fig = chart_figure([])
    assert [a.get_title() for a in fig.axes] == ["2D symbolic plane", "3D symbolic plane", "Euler plane"]
    path = save_chart(fig, tmp_path / "ref.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_suffix_leaves_no_file(tmp_path):
    with pytest.raises(MosaicValueError, match=".png or .svg"):
        save_chart(chart_figure([]), tmp_path / "c.jpg")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("empty", [polyhedral_report([], [], label="lone cube"),
                                   planar_report([], [], [], mode="geometric", label="lone cube")],
                         ids=["3d", "2d"])
def test_empty_mosaics_are_left_off_with_a_note_not_drawn_at_the_origin(empty):
    from globalchart.charts import ChartWarning

    cut = polyhedral_report([6, 6, 7], [8, 8, 10], label="cut")
    with pytest.warns(ChartWarning, match="lone cube: no interior .*left off the chart"):
        fig = chart_figure([empty, cut])
    assert fig._mosaic_placed == {1} and set(fig._mosaic_skipped) == {0}
    for ax in fig.axes:
        assert (0.0, 0.0) not in _points(ax)
        assert ax.get_xlim()[0] > 1 and ax.get_ylim()[0] > 2     # the axes did not grow to the origin
