"""Descriptors on exact solids, invariances, and brute-force checks on random hulls."""

import numpy as np
import pytest

from globalchart.errors import MosaicInputError, MosaicValueError
from mosaic3d import _solids
from mosaic3d.descriptors import angles, describe
from mosaic3d.polyhedra import from_points

KNOWN = [  # name, points, f, v, e, S, U, H, simple
    ("cube", _solids.cube(), 6, 8, 12, 6, 8, 12, True),
    ("box", _solids.box(3, 2, 1), 6, 8, 12, 6, 8, 12, True),
    ("tetrahedron", _solids.tetrahedron(), 4, 4, 6, 4, 4, 6, True),
    ("prism", _solids.prism(1.0), 5, 6, 9, 5, 6, 9, True),
    ("octahedron", _solids.octahedron(), 8, 6, 12, 8, 6, 12, False),
]


@pytest.mark.parametrize("name,pts,f,v,e,S,U,H,simple", KNOWN, ids=[k[0] for k in KNOWN])
def test_known_solids(name, pts, f, v, e, S, U, H, simple):
    rot = _solids.rotation(1)
    p, _ = from_points([pts, pts @ rot.T + [5, -2, 1]])
    t = describe(p)
    for row in range(2):  # the same numbers after a rigid motion
        assert (t["f"][row], t["v"][row], t["edges"][row]) == (f, v, e)
        assert (t["S"][row], t["U"][row], t["H"][row], t["poincare"][row]) == (S, U, H, 2)
        assert bool(t["simple"][row]) is simple
    for key in ("volume", "Y1", "Y2", "y1", "y2", "alpha", "beta", "l1", "l3", "P", "I1"):
        assert t[key][1] == pytest.approx(t[key][0], rel=1e-9, abs=1e-12), key
    assert t["class"][0] == t["class"][1]


def test_box_mass_axes_and_shadow():
    t = describe(from_points([_solids.box(4, 2, 1) + 7])[0], density=2.5)
    assert t["volume"][0] == pytest.approx(8.0)
    assert t["mass"][0] == pytest.approx(20.0)
    assert [t["cx"][0], t["cy"][0], t["cz"][0]] == pytest.approx([9, 8, 7.5])
    assert [t["box_a"][0], t["box_b"][0], t["box_c"][0]] == pytest.approx([4, 2, 1])
    assert (t["Y1"][0], t["Y2"][0]) == pytest.approx((0.25, 0.5))
    assert t["P"][0] == pytest.approx(2.0)
    # principal lengths of the equivalent ellipsoid: λ = side²/12 → 2√(5λ) = side·√(5/3)
    assert [t["l1"][0], t["l2"][0], t["l3"][0]] == pytest.approx(np.array([4, 2, 1]) * np.sqrt(5 / 3))
    assert [t["I1"][0], t["I3"][0]] == pytest.approx([20 * (4 + 1) / 12, 20 * (16 + 4) / 12])


def test_cube_geological_axes():
    # along the body diagonal the cube's shadow is a regular hexagon of side √(2/3)
    t = describe(from_points([_solids.cube()])[0], descriptors=["y1", "y2"])
    assert t["a"][0] == pytest.approx(np.sqrt(3))
    assert t["b"][0] == pytest.approx(2 * np.sqrt(2 / 3))
    assert t["c"][0] == pytest.approx(np.sqrt(2))


def test_angles_of_regular_solids():
    p, _ = from_points([_solids.cube(), _solids.tetrahedron()])
    a = angles(p)
    cube_a = a["alpha"][a["alpha_cell"] == 0]
    tet_a = a["alpha"][a["alpha_cell"] == 1]
    assert len(cube_a) == 12 and np.allclose(np.degrees(cube_a), 90)
    assert len(tet_a) == 6 and np.allclose(np.cos(tet_a), 1 / 3)
    assert np.allclose(np.degrees(a["beta"][a["beta_cell"] == 0]), 90)
    assert np.allclose(np.degrees(a["beta"][a["beta_cell"] == 1]), 60)


def test_scanned_cube_merges_coplanar_triangles():
    pts = _solids.tessellated_cube(4, noise=1e-7, rng=3)
    p, _ = from_points([pts], tol=1e-5)
    assert (p.n_faces[0], p.n_vertices[0]) == (6, 8)
    assert describe(p, descriptors=["volume"])["volume"][0] == pytest.approx(1.0, abs=1e-5)


def test_random_hulls_euler_volume_and_faces_convex():
    rng = np.random.default_rng(7)
    pts = [_solids.random_hull(int(n), rng) for n in rng.integers(5, 40, 60)]
    p, _ = from_points(pts)
    t = describe(p, descriptors=["edges", "volume", "S"])
    assert np.array_equal(t["v"] - t["edges"] + t["f"], np.full(60, 2))
    from scipy.spatial import ConvexHull

    assert t["volume"] == pytest.approx([ConvexHull(q).volume for q in pts], rel=1e-12)
    assert np.array_equal(t["poincare"], np.full(60, 2))


def _brute_equilibria(verts, g):
    """S from the H-representation (foot inside the polytope), U from all vertex pairs."""
    from scipy.spatial import ConvexHull

    h = ConvexHull(verts)
    eq = np.unique(np.round(h.equations, 9), axis=0)
    n, d = eq[:, :3], -eq[:, 3]
    foot = g - (n @ g - d)[:, None] * n
    inside = (foot @ n.T - d[None, :] <= 1e-7).all(axis=1)  # rounding of the planes ~1e-9
    vx = verts[h.vertices]
    u = 0
    for pnt in vx:
        others = vx[(vx != pnt).any(axis=1)]
        u += bool(((others - pnt) @ (pnt - g) < 0).all())
    return int(inside.sum()), u


def _sampled_extrema(verts, g, n=120000, k=6):
    """Equilibria found by sampling directions d from G (independent of the face structure).

    Stable points: local minima of the radial distance r(d) from G to the surface (a smooth
    function on each face). Unstable points: local maxima of the support function
    h(d) = max (x − G)·d, whose gradient on the sphere is the tangential part of x(d) − G
    (smooth peaks at the vertices' directions, no ridge artefacts).
    """
    from scipy.spatial import ConvexHull, cKDTree

    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = np.pi * (1 + 5 ** 0.5) * i
    d = np.column_stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z])
    eq = ConvexHull(verts).equations
    cos = d @ eq[:, :3].T
    gap = -(eq[:, 3] + eq[:, :3] @ g)  # distance from G to each facet plane (> 0)
    r = np.where(cos > 1e-12, gap[None, :] / np.where(cos > 1e-12, cos, 1), np.inf).min(axis=1)
    h = ((verts - g) @ d.T).max(axis=0)
    nb = cKDTree(d).query(d, k + 1)[1][:, 1:]
    return int((r[:, None] < r[nb]).all(axis=1).sum()), int((h[:, None] > h[nb]).all(axis=1).sum())


def test_equilibria_against_brute_force_and_direction_sampling():
    rng = np.random.default_rng(11)
    pts = [_solids.random_hull(int(n), rng) for n in (6, 8, 9, 10, 12, 7)]
    p, _ = from_points(pts)
    t = describe(p, descriptors=["S", "U", "center"])
    for c, q in enumerate(pts):
        g = np.array([t["cx"][c], t["cy"][c], t["cz"][c]])
        assert _brute_equilibria(q, g) == (t["S"][c], t["U"][c])
        assert _sampled_extrema(q, g) == (t["S"][c], t["U"][c])


def test_poincare_hopf_for_moved_centres_and_no_vertex_saddles():
    # non-simple solids and random hulls with the centre moved around inside them. Vertex
    # saddles cannot occur on a convex body: the signs of (q − p)·(p − G) over the edges pq
    # of a vertex are a linear function on a convex polygon's corners, so they change at
    # most twice around it. The count must agree.
    from mosaic3d.equilibria import equilibria

    rng = np.random.default_rng(5)
    for pts in (_solids.octahedron(), _solids.pyramid(0.2), _solids.random_hull(30, 1)):
        p, _ = from_points([pts] * 300)
        w = rng.dirichlet(np.ones(len(pts)), 300)
        g = w @ pts  # random interior points
        eq = equilibria(p, g)
        assert np.array_equal(eq["poincare"], np.full(300, 2))
        assert not eq["H_vertex"].any()
        assert len(np.unique(eq["S"])) > 1  # the moved centres do change the counts


def test_min_box_never_worse_than_rotation_sampling():
    from mosaic3d.axes import min_volume_box

    rng = np.random.default_rng(2)
    pts = [_solids.random_hull(int(n), rng) * [3, 1.5, 1] for n in (6, 10, 20)]
    p, _ = from_points(pts)
    box = min_volume_box(p)
    rots = np.array([_solids.rotation(rng) for _ in range(4000)])
    for c, q in enumerate(pts):
        proj = np.einsum("rij,nj->rni", rots, q)
        brute = np.prod(proj.max(1) - proj.min(1), axis=1).min()
        assert box["volume"][c] <= brute * (1 + 1e-12)
        assert box["volume"][c] > brute * 0.9  # the sampled optimum is close
        # the box axes are orthonormal and the box contains the points
        ax = box["axes"][c]
        assert np.allclose(ax @ ax.T, np.eye(3), atol=1e-9)
        ext = (q @ ax.T).max(0) - (q @ ax.T).min(0)
        assert ext == pytest.approx(box["lengths"][c])


def test_min_projected_area_against_sampling():
    from scipy.spatial import ConvexHull

    from mosaic3d.axes import min_projected_area

    rng = np.random.default_rng(4)
    q = _solids.random_hull(15, rng) * [2, 1, 0.5]
    P = min_projected_area(from_points([q])[0])[0]
    dirs = rng.standard_normal((3000, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    best = np.inf
    for u in dirs:
        e1 = np.cross(u, [1, 0, 0] if abs(u[0]) < 0.9 else [0, 1, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        best = min(best, ConvexHull(np.column_stack([q @ e1, q @ e2])).volume)
    assert P <= best * (1 + 1e-12)
    assert P > best * 0.97


def test_class_keys_match_graph_isomorphism():
    import networkx as nx

    from mosaic3d.combinatorics import class_histogram, class_keys, weinberg_codes

    rng = np.random.default_rng(0)
    p, _ = from_points([_solids.random_hull(int(n), rng) for n in rng.integers(5, 9, 80)])
    keys = class_keys(p)
    codes = weinberg_codes(p)
    assert all(len(c) == 2 * e for c, e in zip(codes, p.n_edges))
    graphs = []
    for i in range(len(p)):
        sel = p.corner_cell == i
        graphs.append(nx.Graph(list(zip(p.corners[sel], p.head[sel]))))
    for i in range(len(p)):
        for j in range(i + 1, len(p)):
            if (p.n_faces[i], p.n_vertices[i]) == (p.n_faces[j], p.n_vertices[j]):
                assert (keys[i] == keys[j]) == nx.is_isomorphic(graphs[i], graphs[j])
    hist = class_histogram(keys, p.n_faces)
    assert sum(hist.values()) == int((p.n_faces <= 8).sum())
    # cube, box and the mirror image of a random hull share their keys
    q = _solids.random_hull(9, 1)
    k2 = class_keys(from_points([_solids.cube(), _solids.box(1, 2, 3), q, q * [-1, 1, 1]])[0])
    assert k2[0] == k2[1] and k2[2] == k2[3]


def test_jitter_reduces_equilibria_and_is_reproducible():
    from mosaic3d.equilibria import equilibria, jittered_equilibria

    rng = np.random.default_rng(9)
    p, _ = from_points([_solids.random_hull(int(n), rng) for n in rng.integers(8, 20, 40)])
    exact = equilibria(p)
    j0 = jittered_equilibria(p, 0.0, trials=10, rng=1)
    assert np.array_equal(j0["S"], exact["S"]) and np.array_equal(j0["U"], exact["U"])
    small = jittered_equilibria(p, 0.02, trials=60, rng=1)
    big = jittered_equilibria(p, 0.2, trials=60, rng=1)
    assert (small["S"] <= exact["S"]).all() and (big["S"] <= exact["S"]).all()
    assert big["S"].sum() < small["S"].sum() <= exact["S"].sum()
    assert big["U"].sum() < small["U"].sum() <= exact["U"].sum()
    again = jittered_equilibria(p, 0.2, trials=60, rng=1)
    assert np.array_equal(again["S"], big["S"]) and np.array_equal(again["U"], big["U"])


@pytest.mark.parametrize("pts,match", [
    (np.zeros((0, 3)), "no points"),
    (np.ones((5, 3)), "single point"),
    (np.outer(np.arange(5.0), [1, 2, 3]), "line"),
    (np.column_stack([np.random.default_rng(0).random((9, 2)), np.zeros(9)]), "flat"),
    (np.vstack([_solids.cube(), [[np.nan, 0, 0]]]), "NaN"),
])
def test_degenerate_bodies_are_named(pts, match):
    with pytest.raises(MosaicInputError, match=f"body 7 .*{match}"):
        from_points([_solids.cube()] * 7 + [pts], names=[f"body {i}" for i in range(8)])
    p, kept = from_points([_solids.cube(), pts], on_degenerate="skip")
    assert len(p) == 1 and kept.tolist() == [True, False]


def test_unknown_descriptor_lists_choices():
    with pytest.raises(MosaicValueError, match="unknown descriptor 'Q'.*choose from f, v"):
        describe(from_points([_solids.cube()])[0], descriptors=["S", "Q"])


def test_cut_model_cells_exact_faces_agree_with_recomputed_hulls():
    from mosaic3d import cut_model
    from mosaic3d.polyhedra import from_cells

    cells = cut_model(12, rng=3)
    exact = from_cells(cells)
    hull, kept = from_points(cells.vertices, cells.offsets)
    assert kept.all()
    a = describe(exact, descriptors=["S", "U", "H", "y1", "y2", "volume", "class", "simple", "alpha"])
    b = describe(hull, descriptors=["S", "U", "H", "y1", "y2", "volume", "class", "simple", "alpha"])
    for key in ("f", "v", "S", "U", "H", "class", "simple"):
        assert np.array_equal(a[key], b[key]), key
    for key in ("y1", "y2", "volume", "alpha"):
        assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-15), key
    assert a["volume"] == pytest.approx(cells.volume, rel=1e-9)
    assert a["simple"].all() and np.array_equal(a["v"], 2 * a["f"] - 4)  # cut cells are simple


def test_class_counts_of_simple_polyhedra_in_the_cut_model():
    # simple polyhedra with f = 4, 5, 6, 7, 8 faces come in 1, 1, 2, 5, 14 combinatorial classes
    # (duals of the simplicial ones); cut-model cells are simple, so no more may appear
    from collections import Counter

    from mosaic3d import concat_cells, cut_model
    from mosaic3d.combinatorics import class_histogram, class_keys
    from mosaic3d.polyhedra import from_cells

    rng = np.random.default_rng(0)
    p = from_cells(concat_cells([cut_model(30, rng=rng) for _ in range(3)]))
    hist = class_histogram(class_keys(p), p.n_faces)
    per_f = Counter(int(k.split(".")[0]) for k in hist)
    assert [per_f[f] for f in (4, 5, 6, 7)] == [1, 1, 2, 5]
    assert 10 <= per_f[8] <= 14


def test_invariants_on_random_bodies_hypothesis():
    from hypothesis import given, settings
    from hypothesis import strategies as st

    @settings(max_examples=25, deadline=None)
    @given(st.integers(5, 40), st.integers(0, 2**32 - 1), st.floats(0.2, 5.0))
    def check(n, seed, stretch):
        rng = np.random.default_rng(seed)
        q = _solids.random_hull(n, rng) * [stretch, 1, 1 / stretch]
        rot = _solids.rotation(rng)
        p, _ = from_points([q, q @ rot.T * 2.0 + 3.0])
        t = describe(p, descriptors=["edges", "S", "U", "y1", "y2", "volume", "class", "P"])
        assert np.array_equal(t["v"] - t["edges"] + t["f"], [2, 2])     # Euler
        assert np.array_equal(t["poincare"], [2, 2])                     # Poincaré–Hopf
        assert t["S"][0] == t["S"][1] and t["U"][0] == t["U"][1]        # similarity invariance
        assert t["class"][0] == t["class"][1]
        assert t["volume"][1] == pytest.approx(8 * t["volume"][0], rel=1e-9)
        assert t["P"][1] == pytest.approx(4 * t["P"][0], rel=1e-9)
        assert (t["y1"] == pytest.approx(t["y1"][::-1], rel=1e-9)) and (0 < t["y1"][0] <= t["y2"][0] <= 1)

    check()


def test_sample_descriptors_is_seeded_and_takes_all_when_few():
    from mosaic3d import cut_model
    from mosaic3d.descriptors import MEAN_DESCRIPTORS, descriptor_means, sample_descriptors

    cells = cut_model(15, rng=2)
    a, b = (sample_descriptors(cells, 10, rng=np.random.default_rng(4)) for _ in range(2))
    assert len(a["cell"]) == 10 and np.all(np.diff(a["cell"]) > 0)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert "class" not in a and "class" not in MEAN_DESCRIPTORS
    full = sample_descriptors(cells, 10 * cells.n_cells, rng=0)
    assert np.array_equal(full["cell"], np.arange(cells.n_cells))
    np.testing.assert_array_equal(full["f"], cells.f)
    m = descriptor_means(full)
    assert "cell" not in m and m["f"] == pytest.approx(cells.f.mean())
    # alpha_all, beta_all: over every edge and corner, as angles() gives them
    from mosaic3d.polyhedra import from_cells

    ang = angles(from_cells(cells))
    assert m["alpha_all"] == pytest.approx(np.degrees(ang["alpha"]).mean(), rel=1e-12)
    assert m["beta_all"] == pytest.approx(np.degrees(ang["beta"]).mean(), rel=1e-12)
    with pytest.raises(MosaicValueError, match="≥ 0"):
        sample_descriptors(cells, -1)
