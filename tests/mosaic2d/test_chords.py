"""Short edges between two Y's take the chord between where their outer lines meet (mosaic2d._chords)."""

import numpy as np

from mosaic2d._chords import chord_short


def _two_ys(measured_deg, b=(8.0, 3.0)):
    """Y at the origin and Y at ``b``; the edge between them measured at ``measured_deg``.

    Each Y's outer branches leave at ±120° from the edge's true direction; their fit points lie
    5 px out along them, so their lines meet exactly at the junctions.
    """
    a = np.zeros(2)
    b = np.asarray(b, float)
    phi = np.degrees(np.arctan2(*(b - a)[::-1]))
    ang, pts, node = [], [], []
    for k, (p, d) in enumerate(((a, phi), (b, phi + 180))):
        for o in (120.0, -120.0):
            t = np.radians(d + o)
            ang.append(t)
            pts.append(p + 5 * np.array([np.cos(t), np.sin(t)]))
            node.append(k)
    # the edge: branch label 0 at both ends, measured badly
    ang += [np.radians(measured_deg), np.radians(measured_deg + 180)]
    pts += [a + (1, 0), b - (1, 0)]
    node += [0, 1]
    be = np.array([1, 2, 3, 4, 0, 0])
    return np.array(ang), be, np.array(node), np.array(pts), phi


def test_the_edge_takes_the_chord_between_the_junctions():
    ang, be, bnode, pts, phi = _two_ys(measured_deg=40.0)
    out, changed = chord_short(ang, be, bnode, pts, be == 0, np.ones(2, bool), np.radians(15),
                               outer_ok=be != 0, min_chord=1.5)
    assert changed.tolist() == [False] * 4 + [True, True]
    np.testing.assert_allclose(np.degrees(out[4]) % 360, phi % 360, atol=1e-9)
    np.testing.assert_allclose(np.degrees(out[5]) % 360, (phi + 180) % 360, atol=1e-9)
    assert np.array_equal(out[:4], ang[:4])


def test_a_t_on_a_straight_crack_or_a_short_outer_branch_keeps_the_measured_edge():
    ang, be, bnode, pts, _ = _two_ys(measured_deg=40.0)
    # straighten the first junction's outer branches into one crack: a T, whose place along the
    # crack its lines do not fix
    ang_t = ang.copy()
    ang_t[1] = ang_t[0] + np.pi
    out, changed = chord_short(ang_t, be, bnode, pts, be == 0, np.ones(2, bool), np.radians(15),
                               outer_ok=be != 0, min_chord=1.5)
    assert not changed.any() and np.array_equal(out, ang_t)
    outer_ok = be != 0
    outer_ok[2] = False  # one outer branch too short to trust its line
    out, changed = chord_short(ang, be, bnode, pts, be == 0, np.ones(2, bool), np.radians(15),
                               outer_ok=outer_ok, min_chord=1.5)
    assert not changed.any()


def test_junctions_whose_lines_meet_closer_than_the_minimum_chord_are_left_alone():
    ang, be, bnode, pts, _ = _two_ys(measured_deg=40.0, b=(1.0, 0.5))
    out, changed = chord_short(ang, be, bnode, pts, be == 0, np.ones(2, bool), np.radians(15),
                               outer_ok=be != 0, min_chord=1.5)
    assert not changed.any()
