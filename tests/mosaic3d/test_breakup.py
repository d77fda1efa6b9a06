"""The break model."""

import numpy as np
import pytest

from globalchart.errors import MosaicValueError
from mosaic3d._extents import principal_extents
from mosaic3d.breakup import break_cells, break_model, break_probability
from mosaic3d.cut import cut_model
from mosaic3d.polytope import box, euler_characteristic, hull_counts


def test_extents_and_probability_of_boxes():
    ext, axes = principal_extents(box(hi=(1, 3, 2)))
    np.testing.assert_allclose(ext[0], [3, 2, 1], atol=1e-12)
    np.testing.assert_allclose(np.abs(axes[0][:, 0]), [0, 1, 0], atol=1e-12)   # a along y
    assert break_probability(box())[0] == pytest.approx(0.0, abs=1e-12)
    assert break_probability(box(hi=(4, 2, 1)), p_scale=2.0)[0] == 1.0          # clipped


def test_breakup_invariants():
    start = cut_model(12, rng=3, keep="all")
    out = break_cells(start, generations=5, rng=4)
    assert out.n_cells > start.n_cells
    assert abs(out.volume.sum() - 1) < 1e-12 and np.all(out.volume > 0)
    assert np.all(euler_characteristic(out) == 2)
    assert np.all(out.v == 2 * out.f - 4)          # generic cuts keep polyhedra simple
    for i in np.random.default_rng(0).choice(out.n_cells, 40, replace=False):
        assert hull_counts(out.polytope(int(i))[0]) == (out.f[i], out.v[i])


def test_what_does_not_break_keeps_its_size():
    start = cut_model(12, rng=3, keep="all")
    for kwargs in ({"generations": 0}, {"p_scale": 0.0}, {"min_volume": 2.0}):
        out = break_cells(start, rng=1, **kwargs)
        np.testing.assert_array_equal(out.volume, start.volume)


def test_halves_of_a_box_with_no_spread():
    out = break_cells(box(hi=(4, 1, 1)), generations=1, spread=0.0, rng=0)
    np.testing.assert_allclose(np.sort(out.volume), [2, 2], atol=1e-12)    # cut across the long axis
    np.testing.assert_allclose(np.ptp(out.vertices[:8], axis=0), [2, 1, 1], atol=1e-12)


def test_same_seed_same_bytes_and_more_breakup_goes_cuboid():
    a = break_model(10, generations=4, rng=7, keep="all")
    b = break_model(10, generations=4, rng=7, keep="all")
    assert a.vertices.tobytes() == b.vertices.tobytes()
    cells = [break_model(15, generations=8, rng=s) for s in range(4)]
    f = np.concatenate([c.f for c in cells])
    v = np.concatenate([c.v for c in cells])
    assert 5.7 < f.mean() < 6.3 and 7.4 < v.mean() < 8.6


@pytest.mark.parametrize("kwargs, match", [({"generations": -1}, "generations"),
                                           ({"p_scale": -0.5}, "p_scale"),
                                           ({"spread": float("nan")}, "spread")])
def test_bad_parameters(kwargs, match):
    with pytest.raises(MosaicValueError, match=match):
        break_cells(box(), **kwargs)
