"""Line sets of the paper's periodic 2D patterns (SI Fig. S3, 1–7), for :func:`mosaic2d.synthetic.lattice`.

Each builder takes (nx, ny, spacing, aspect) and returns (lines, width, height,
period) with period = (origin, a1, a2): a generic origin and the two lattice
vectors of one period of the pattern.
"""

from __future__ import annotations

import numpy as np

R3 = np.sqrt(3.0)
_GENERIC = (0.1234, 0.2345)  # period origin away from any vertex or edge


def _origin(a1, a2, w, h):
    a1, a2 = np.asarray(a1, float), np.asarray(a2, float)
    o = np.array([w / 2, h / 2]) + _GENERIC[0] * a1 + _GENERIC[1] * a2
    return (o, a1, a2)


def _zigzag_rows(nx, ny, a, doubled_every):
    """Hexagonal lattice from zigzag rows; with ``doubled_every`` = 2 every other row is doubled."""
    q = a  # height of the inserted quadrilaterals
    dx = R3 / 2 * a
    imax = 2 * nx + 4
    xs = np.arange(-2, imax + 1) * dx
    lines = []
    y = -2.5 * a
    rows = ny + 4
    prev_up = None  # (x, y) of the up-nodes of the previous row's top copy
    for j in range(rows):
        dbl = bool(doubled_every) and (j % doubled_every == 0)
        par = (np.arange(-2, imax + 1) + j) % 2  # 1: peak (up-node), 0: valley
        bottom = y + 0.5 * a * par
        lines.append(np.column_stack([xs, bottom]))
        top = bottom
        if dbl:
            top = bottom + q
            lines.append(np.column_stack([xs, top]))
            for x, yb in zip(xs, bottom):
                lines.append(np.array([(x, yb), (x, yb + q)]))
        if prev_up is not None:  # verticals from the previous row's peaks to this row's valleys
            for x, yp in prev_up:
                k = int(round(x / dx)) + 2
                lines.append(np.array([(x, yp), (x, bottom[k])]))
        prev_up = [(x, yt) for x, yt, p in zip(xs, top, par) if p == 1]
        y = y + (q if dbl else 0.0) + 1.5 * a
    return lines


def hexagonal(nx, ny, sp, aspect):
    lines = _zigzag_rows(nx, ny, sp, 0)
    w, h = nx * R3 * sp, ny * 1.5 * sp
    return lines, w, h, _origin((R3 * sp, 0), (R3 / 2 * sp, 1.5 * sp), w, h)


def mixed_hex_square(nx, ny, sp, aspect):
    lines = _zigzag_rows(nx, ny, sp, 2)
    w, h = nx * R3 * sp, ny * 2 * sp
    return lines, w, h, _origin((R3 * sp, 0), (0, 4 * sp), w, h)


def square(nx, ny, sp, aspect):
    w, h = nx * sp, ny * sp
    lines = [np.array([(i * sp, -sp), (i * sp, h + sp)]) for i in range(1, nx)]
    lines += [np.array([(-sp, j * sp), (w + sp, j * sp)]) for j in range(1, ny)]
    return lines, w, h, _origin((sp, 0), (0, sp), w, h)


def _three_families(nx, ny, d, offsets):
    w, h = nx * 2 * d / R3, ny * d
    rad = np.hypot(w, h)
    c = np.array([w / 2, h / 2])
    lines = []
    for k, ang in enumerate(np.radians([90.0, 210.0, 330.0])):
        n = np.array([np.cos(ang), np.sin(ang)])
        t = np.array([-n[1], n[0]])
        base = float(n @ c)
        m0 = int(np.floor((base - rad) / d)) - 1
        m1 = int(np.ceil((base + rad) / d)) + 1
        for m in range(m0, m1 + 1):
            s = (m + offsets[k]) * d
            p = n * s
            lines.append(np.array([p - 3 * rad * t, p + 3 * rad * t]))
    return lines, w, h


def triangular(nx, ny, sp, aspect):
    lines, w, h = _three_families(nx, ny, sp, (0.0, 0.0, 0.0))
    return lines, w, h, _origin((2 * sp / R3, 0), (sp / R3, sp), w, h)


def kagome(nx, ny, sp, aspect):
    lines, w, h = _three_families(nx, ny, sp, (0.0, 0.5, 0.0))
    return lines, w, h, _origin((2 * sp / R3, 0), (sp / R3, sp), w, h)


def brick(nx, ny, sp, aspect):
    hh, L = sp, aspect * sp
    w, h = nx * L, ny * hh
    lines = [np.array([(-L, m * hh), (w + L, m * hh)]) for m in range(-1, ny + 2)]
    for m in range(-1, ny + 1):
        for i in range(-1, nx + 2):
            x = (i + 0.5 * (m % 2)) * L
            lines.append(np.array([(x, m * hh), (x, (m + 1) * hh)]))
    return lines, w, h, _origin((L, 0), (L / 2, hh), w, h)


def irregular_triangular(nx, ny, sp, aspect):
    d, hh = sp, R3 / 2 * sp
    w, h = nx * d, ny * hh
    lines = [np.array([(-d, m * hh), (w + d, m * hh)]) for m in range(-1, ny + 2)]
    for m in range(-1, ny + 1):
        for i in range(-1, nx + 2):
            b = np.array([i * d, m * hh])
            for s in (-0.5, 0.5):
                lines.append(np.array([b, (b[0] + s * d, (m + 1) * hh)]))
    return lines, w, h, _origin((d, 0), (0, hh), w, h)


LATTICE_BUILDERS = {"hexagonal": hexagonal, "mixed hexagonal/square": mixed_hex_square, "square": square,
                    "hexagonal/triangular": kagome, "triangular": triangular, "brick": brick,
                    "irregular triangular": irregular_triangular}
