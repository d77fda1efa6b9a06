"""The smallest-volume box: exact on boxes, the regular tetrahedron, and against a brute force."""

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from mosaic3d import _solids, cut_model
from mosaic3d.axes import min_volume_box
from mosaic3d.polyhedra import from_cells, from_points


def _volume(q, rot):
    pr = q @ rot.T
    return float(np.prod(pr.max(0) - pr.min(0)))


def _brute_force(q, rng, *, samples=2000, starts=12):
    """Best of random rotations, then Nelder–Mead over rotation vectors from the best starts."""
    rots = Rotation.random(samples, random_state=int(rng.integers(1 << 31))).as_matrix()
    pr = np.einsum("rij,nj->rni", rots, q)
    vols = np.prod(pr.max(1) - pr.min(1), axis=1)
    best = vols.min()
    for s in np.argsort(vols)[:starts]:
        x = np.zeros(3)
        for step in (0.05, 0.005):  # restart: Nelder–Mead stalls at the kinks of the volume
            res = minimize(lambda r: _volume(q, Rotation.from_rotvec(r).as_matrix() @ rots[s]), x,
                           method="Nelder-Mead", options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 3000,
                                                          "initial_simplex": np.vstack([x, x + step * np.eye(3)])})
            x, best = res.x, min(best, res.fun)
    return best


def _flush_only(p, monkeypatch):
    """The best box with a face flush with a hull face or an edge along a box edge (no edge pairs)."""
    import mosaic3d._minbox as mb

    with monkeypatch.context() as m:
        m.setattr(mb, "edge_pair_candidates",
                  lambda x, *a, **k: (np.zeros(0, int), np.zeros(0), np.zeros((0, 3, 3))))
        return min_volume_box(p)["volume"]


@pytest.mark.parametrize("dims", [(1, 1, 1), (3, 2, 1), (5, 1, 0.2), (2, 2, 1)])
def test_boxes_and_rotated_boxes_are_exact(dims):
    rng = np.random.default_rng(1)
    pts = [_solids.box(*dims) @ _solids.rotation(rng).T + rng.normal(size=3) for _ in range(4)]
    b = min_volume_box(from_points([_solids.box(*dims)] + pts)[0])
    a = sorted(dims, reverse=True)
    assert b["lengths"] == pytest.approx(np.tile(a, (5, 1)), rel=1e-9)
    assert b["Y1"] == pytest.approx(a[2] / a[0], rel=1e-9) and b["Y2"] == pytest.approx(a[1] / a[0], rel=1e-9)


def test_regular_tetrahedron_box_is_the_cube_not_face_flush(monkeypatch):
    """Its smallest box is the cube whose face diagonals are its edges: no face is flush."""
    t = _solids.tetrahedron()  # vertices of the cube [−1, 1]³
    p, _ = from_points([t, t @ _solids.rotation(3).T * 0.5])
    b = min_volume_box(p)
    assert b["volume"] == pytest.approx([8.0, 1.0], rel=1e-9)
    assert b["Y1"] == pytest.approx(1.0, rel=1e-9) and b["Y2"] == pytest.approx(1.0, rel=1e-9)
    # the best face-flush box: height √(8/3)·… × the smallest rectangle around a face = twice the cube
    assert _flush_only(p, monkeypatch) == pytest.approx([16.0, 2.0], rel=1e-9)


def test_never_worse_than_a_brute_force_over_rotations(monkeypatch):
    rng = np.random.default_rng(7)
    pts = [_solids.random_hull(int(n), rng) * rng.uniform(0.3, 1.0, 3) for n in (5, 6, 8, 12, 20, 40)]
    cells = from_cells(cut_model(12, rng=4))
    pts += [cells.cell_vertices(i) for i in range(0, len(cells), max(1, len(cells) // 6))][:6]
    p, _ = from_points(pts)
    b = min_volume_box(p)
    flush = _flush_only(p, monkeypatch)
    not_flush = 0
    for c, q in enumerate(pts):
        brute = _brute_force(q, rng)
        assert b["volume"][c] <= brute * (1 + 1e-9)
        not_flush += flush[c] > brute * (1 + 1e-6)
        ax = b["axes"][c]  # a real box: orthonormal axes, the points inside, the volume its sides' product
        assert np.allclose(ax @ ax.T, np.eye(3), atol=1e-9)
        assert (q @ ax.T).max(0) - (q @ ax.T).min(0) == pytest.approx(b["lengths"][c], rel=1e-12)
    assert not_flush >= 3  # the optimum is often not face-flush: the edge–edge family matters


def test_ties_are_broken_towards_the_most_isotropic_box():
    """A right prism over the right triangle with legs 3 and 1: the rectangle on the legs (3 × 1)
    and the one on the hypotenuse (√10 × 3/√10) have the same area, so two boxes of volume 6
    (height 2); the one with the larger Y1 = c/a is returned, whatever the position."""
    tri = np.array([[0, 0], [3, 0], [0, 1]], float)
    prism = np.vstack([np.column_stack([tri, np.zeros(3)]), np.column_stack([tri, np.full(3, 2.0)])])
    rng = np.random.default_rng(11)
    pts = [prism] + [prism @ _solids.rotation(rng).T + rng.normal(size=3) for _ in range(6)]
    b = min_volume_box(from_points(pts)[0])
    assert b["volume"] == pytest.approx(6.0, rel=1e-9)
    assert b["Y1"] == pytest.approx(1 / 3, rel=1e-7) and b["Y2"] == pytest.approx(2 / 3, rel=1e-7)


# cut-model cells whose smallest box is a structural tie of two differently shaped boxes: their float32
# copies (and 1e-6 perturbations) chose the other one with a tie of 1e-9, Y1 off by up to 0.04
TIED_CELLS = [
    # cut_model(50, rng=3) cell 1819
    np.array([[0.221475373361, 0.775387165442, 0.728728343378],
               [0.186316467924, 0.783814832459, 0.74920088143],
               [0.197894879843, 0.797654223378, 0.657162488732],
               [0.236433109951, 0.792683645231, 0.678390883317],
               [0.227160706994, 0.791813882286, 0.701358695951],
               [0.192530627112, 0.792650469544, 0.731618316773],
               [0.172307576303, 0.757878458338, 0.652863765695],
               [0.164778060448, 0.751026964355, 0.761260076892],
               [0.159421778668, 0.608213792487, 0.680178527084],
               [0.158862544763, 0.67351476223, 0.763701470417],
               [0.178511752364, 0.593958286204, 0.693375932879],
               [0.226523913407, 0.764564881557, 0.725666487982],
               [0.250349786093, 0.725910717788, 0.700833206693],
               [0.212404722109, 0.58705554669, 0.712621167975],
               [0.169057522812, 0.655710398983, 0.757569858651], [0.1991430613, 0.591235788202, 0.724042329412]]),
    # cut_model(50, rng=3) cell 5668
    np.array([[0.301664530212, 0.109242085462, 0.270594077873],
               [0.306755618982, 0.056504968582, 0.159579798288],
               [0.339414343535, 0.08670314927, 0.200638398288], [0.26361522781, 0.133067830097, 0.238356590849],
               [0.304780312658, 0.058556595388, 0.155906444221],
               [0.310135638401, 0.105317522204, 0.149810081333],
               [0.287127518419, 0.064902166427, 0.189163416784], [0.30346192528, 0.05473079415, 0.158037594171]]),
    # cut_model(50, rng=3) cell 2222
    np.array([[0.658459750987, 0.020192275385, 0.311931483648],
               [0.734112265334, 0.199899107192, 0.373739702955],
               [0.646437276863, 0.081728890946, 0.289323347413],
               [0.667689014946, 0.186448658195, 0.298988935982],
               [0.667752082397, 0.240772339128, 0.337594734845],
               [0.632158565557, 0.075594750999, 0.328700298122], [0.64601352777, 0.18619374727, 0.365232871696],
               [0.71919466704, 0.236153734096, 0.384818653916],
               [0.706592564853, 0.239837989978, 0.375061297409],
               [0.71524991855, 0.237680087945, 0.385132282795]]),
]


@pytest.mark.parametrize("x", TIED_CELLS, ids=["cell1819", "cell5668", "cell2222"])
def test_tied_boxes_give_the_same_y1_y2_under_rounding_and_perturbation(x):
    x = np.asarray(x)
    rng = np.random.default_rng(0)
    size = np.linalg.norm(np.ptp(x, axis=0))
    copies = [x, x.astype(np.float32).astype(float), x[rng.permutation(len(x))] @ _solids.rotation(2).T]
    copies += [x + rng.uniform(-1, 1, x.shape) * 1e-6 * size for _ in range(6)]
    b = min_volume_box(from_points(copies, tol=1e-5)[0])
    assert np.ptp(b["Y1"]) < 2e-4 and np.ptp(b["Y2"]) < 2e-4, (b["Y1"], b["Y2"])
    assert np.all(b["volume"] <= b["volume"][0] * (1 + 1e-4 + 1e-5))   # ties within BOX_TIE of the smallest
