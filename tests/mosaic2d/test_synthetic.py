"""Synthetic mosaics: exact truth from geometry, the paper's periodic patterns reproduced exactly."""

from fractions import Fraction

import numpy as np
import pytest

from globalchart.reference import PATTERNS_2D
from mosaic2d.synthetic import LATTICES, breakup, lattice, poisson_lines, render, truth_from_polygons, voronoi

REF = {p.id: p for p in PATTERNS_2D}


def _per_period(syn, m):
    """Means over the nodes and cells of one period parallelogram (exact for a periodic pattern)."""
    o, a1, a2 = syn.period
    inv = np.linalg.inv(np.column_stack([a1, a2]))

    def inside(x, y):
        uv = (np.column_stack([x, y]) - o) @ inv.T
        return np.all((uv >= 0) & (uv < 1), axis=1)

    ns = inside(m.nodes["x"], m.nodes["y"]) & m.nodes["is_node"] & ~m.nodes["frame"]
    cs = inside(m.cells["cx"], m.cells["cy"]) & ~m.cells["frame"]
    n = Fraction(int(m.nodes["n"][ns].sum()), int(ns.sum()))
    v = Fraction(int(m.cells["v"][cs].sum()), int(cs.sum()))
    p = Fraction(int(m.nodes["regular"][ns].sum()), int(ns.sum()))
    return n, v, p


@pytest.mark.parametrize("name", list(LATTICES))
def test_lattices_reproduce_the_paper_exactly(name):
    syn = lattice(name, 7, 7)
    ref = REF[LATTICES[name]]
    assert _per_period(syn, syn.truth()) == (ref.n, ref.v, ref.p)


def test_voronoi_topology_is_exact():
    m = voronoi(120, rng=4).truth(mode="topological")
    r = m.report()
    assert r.p == 1.0 and r.n_mean == 3.0  # generic Voronoi vertices: three cells each
    assert r.n_cells > 60


def test_breakup_gives_t_junctions_and_cells_near_four_corners():
    r = breakup(150, rng=5).truth().report()
    assert r.p == 0.0 and r.n_mean == pytest.approx(2.0)  # every cut ends in two T's
    assert abs(r.v_mean - 4.0) < 0.2


def test_poisson_lines_are_x_nodes():
    r = poisson_lines(20, rng=6).truth(mode="topological").report()
    assert r.n_mean == 4.0 and r.p == 1.0


def test_truth_matches_the_planar_formula_in_the_interior():
    # the formula holds for infinite mosaics; a few hundred cells get close
    r = voronoi(300, rng=7).truth().report()
    assert abs(r.v_mean - r.v_formula) < 0.25


def test_truth_from_polygons_t_junction():
    sq = lambda x, y: [(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)]
    m = truth_from_polygons([sq(0, 0), sq(1, 0), [(0, 1), (1, 1), (2, 1), (2, 2), (0, 2)]])
    t = (m.nodes["kind"] == "T") & ~m.nodes["frame"]
    assert t.sum() == 1 and m.nodes["n"][t][0] == 2


def test_render_is_seeded_and_scaled():
    syn = voronoi(30, rng=1)
    a = render(syn, px_per_unit=80, noise=0.05, texture=0.1, rng=3)
    b = render(syn, px_per_unit=80, noise=0.05, texture=0.1, rng=3)
    assert a.shape == (80, 80) and a.dtype == np.uint8 and np.array_equal(a, b)
    assert not np.array_equal(a, render(syn, px_per_unit=80, noise=0.05, texture=0.1, rng=4))
