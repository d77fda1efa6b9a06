"""The convexity prior for edges too short to measure (mosaic2d._convex) against exact truth."""

import numpy as np
import pytest

from mosaic2d import analyze_image
from mosaic2d.synthetic import _from_lines, render

PX = 100  # pixels per unit; cracks 3 px wide


def _interior(syn, convex=True):
    res = analyze_image(render(syn, px_per_unit=PX, line_width=3, rng=0), convex=convex)
    n = res.mosaic.nodes
    i = n["is_node"] & ~n["frame"]
    return sorted(n["n"][i].tolist()), res


def _truth(syn):
    t = syn.truth().nodes
    i = t["is_node"] & ~t["frame"]
    return sorted(t["n"][i].tolist())


def _ray(p, deg, length=2.0):
    d = np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg))])
    return np.array([p, p + length * d])


def _two_ys(length_px, psi, corners):
    """Y's at A and B, ``length_px`` apart along ``psi`` degrees, with outer branches to the frame.

    ``corners`` = (s1, s2, s3, s4): at A the outer branches leave at psi + s1 and psi − s2, at B at
    psi + 180 + s3 and psi + 180 − s4 (the corners between each outer branch and the edge AB).
    """
    u = np.array([np.cos(np.radians(psi)), np.sin(np.radians(psi))])
    c = np.array([0.503, 0.498])
    a, b = c - 0.5 * length_px / PX * u, c + 0.5 * length_px / PX * u
    s1, s2, s3, s4 = corners
    lines = [np.array([a, b]), _ray(a, psi + s1), _ray(a, psi - s2), _ray(b, psi + 180 + s3),
             _ray(b, psi + 180 - s4)]
    return _from_lines(lines, 1, 1)


# every corner under 165° (two Y's), no cell a sliver (the two outer branches on each side of AB
# diverge by 40-90°), and opposite branches of the blob 25° from straight (not an X); with the
# edge's direction measured on its own 4 of these 24 renders came out as a T and a Y
@pytest.mark.parametrize("corners", [(140, 105, 115, 130), (135, 110, 110, 135)])
@pytest.mark.parametrize("length_px", [1.0, 2.0, 3.0])
@pytest.mark.parametrize("psi", [0, 38, 64, 90])
def test_two_ys_a_pixel_or_two_apart_are_two_ys(corners, length_px, psi):
    syn = _two_ys(length_px, psi, corners)
    assert _truth(syn) == [3, 3]
    n, res = _interior(syn)
    assert n == [3, 3]
    assert res.params["convex"] is True


@pytest.mark.parametrize("alpha, phi", [(90, 0), (90, 30), (60, 10), (75, 47)])
def test_a_straight_x_stays_one_node_of_four_corners(alpha, phi):
    p = np.array([0.503, 0.4983])
    syn = _from_lines([np.array([p - 2 * np.array([np.cos(np.radians(t)), np.sin(np.radians(t))]),
                                 p + 2 * np.array([np.cos(np.radians(t)), np.sin(np.radians(t))])])
                       for t in (phi, phi + alpha)], 1, 1)
    assert _truth(syn) == [4]
    assert _interior(syn)[0] == [4]
    assert _interior(syn, convex=False)[0] == [4]


@pytest.mark.parametrize("gap_px", [1.0, 4.0, 7.0])
@pytest.mark.parametrize("phi", [0, 27, 90])
def test_two_ts_on_one_crack_are_left_as_they_are(gap_px, phi):
    # one crack, a stem on each side gap_px apart along it: four branches of which a pair is straight
    u = np.array([np.cos(np.radians(phi)), np.sin(np.radians(phi))])
    v = np.array([-u[1], u[0]])
    c = np.array([0.503, 0.4983])
    a, b = c - 0.5 * gap_px / PX * u, c + 0.5 * gap_px / PX * u
    syn = _from_lines([np.array([c - 2 * u, a, b, c + 2 * u]), np.array([a, a + 2 * v]), np.array([b, b - 2 * v])],
                      1, 1)
    assert _truth(syn) == [2, 2]
    on, res = _interior(syn)
    off, _ = _interior(syn, convex=False)
    assert on == off
    if gap_px > 3:  # beyond the crack width the two T's are resolved
        assert on == [2, 2]


def _ends(spec):
    """Branch-end arrays from {node: [(label, degrees), ...]}."""
    rows = [(lab, node, np.radians(deg)) for node, br in spec.items() for lab, deg in br]
    lab, node, ang = (np.array(x) for x in zip(*rows))
    return ang, lab, node


def test_the_stem_of_a_t_goes_on_through_the_other_end():
    from mosaic2d._convex import convex_short

    # A (node 0): a T on the crack 0°/180°, its stem (label 1) measured at 120° (a 1 px edge); B (node
    # 1) at the stem's other end has outer branches at 80° (the stem's crack going on) and 200°
    ang, lab, node = _ends({0: [(1, 120.0), (2, 0.0), (3, 180.0)], 1: [(1, 300.0), (4, 80.0), (5, 200.0)]})
    out, k = convex_short(ang, lab, node, lab == 1, np.ones(2, bool), np.radians(15))
    assert k == 1
    assert np.allclose(np.degrees(out[lab == 1]) % 360, [80.0, 260.0])
    # neither of B's outer branches on the stem's side within 45° of the measurement: left alone
    ang, lab, node = _ends({0: [(1, 120.0), (2, 0.0), (3, 180.0)], 1: [(1, 300.0), (4, 20.0), (5, 230.0)]})
    out, k = convex_short(ang, lab, node, lab == 1, np.ones(2, bool), np.radians(15))
    assert k == 0 and np.array_equal(out, ang)


def test_the_short_edge_takes_the_middle_of_the_convex_range():
    from mosaic2d._convex import convex_short

    # outer branches at A: 150°, 270° → the edge within [−30°, 90°]; at B (edge back): 30°, 270° →
    # the edge within [−90°, 30°]; both: [−30°, 30°], middle 0°. Measured at 70° it made a T at B.
    ang, lab, node = _ends({0: [(1, 70.0), (2, 150.0), (3, 270.0)], 1: [(1, 250.0), (4, 30.0), (5, 270.0)]})
    out, k = convex_short(ang, lab, node, lab == 1, np.ones(2, bool), np.radians(15))
    assert k == 1
    assert np.allclose(np.degrees(out[lab == 1]) % 360, [0.0, 180.0], atol=1e-9)
    # not short: untouched; on the frame: untouched
    assert convex_short(ang, lab, node, np.zeros(lab.size, bool), np.ones(2, bool), np.radians(15))[1] == 0
    assert convex_short(ang, lab, node, lab == 1, np.array([True, False]), np.radians(15))[1] == 0
