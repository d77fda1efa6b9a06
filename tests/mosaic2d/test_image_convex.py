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
