"""Overlay pictures in the style of the paper's SI figures (Fig. S4): the photo with the network on it.

Cracks (the skeleton) are drawn as white lines, mosaic nodes as red circles with
their nodal degree n in red, cell degrees v in blue at the cell centres; cells
touching the frame (excluded from the means) are greyed; free crack tips are
small orange circles, frame nodes small grey ones.
"""

from __future__ import annotations

import numpy as np

__all__ = ["draw_overlay", "save_overlay"]

RED = (220, 20, 20)
BLUE = (20, 60, 230)
WHITE = (255, 255, 255)
ORANGE = (255, 150, 0)
GREY = (150, 150, 150)


def _text(img, s, xy, scale, colour, thick):
    import cv2

    font = cv2.FONT_HERSHEY_SIMPLEX
    (tw, th), _ = cv2.getTextSize(s, font, scale, thick)
    org = (int(round(xy[0] - tw / 2)), int(round(xy[1] + th / 2)))
    cv2.putText(img, s, org, font, scale, WHITE, thick + 2, cv2.LINE_AA)
    cv2.putText(img, s, org, font, scale, colour, thick, cv2.LINE_AA)


def _working(analysis, x, y):
    """Table coordinates on the raster the overlay is drawn from (the analysis' working image)."""
    to = getattr(analysis, "working_xy", None)
    return to(x, y) if to is not None else (np.asarray(x, dtype=float), np.asarray(y, dtype=float))


def draw_overlay(analysis, image=None, *, target_side: int = 1400, max_side: int = 4000) -> np.ndarray:
    """The overlay as an (H', W', 3) uint8 RGB array.

    Parameters
    ----------
    analysis : mosaic2d.image.ImageAnalysis
    image : (H, W[, C]) ndarray, optional
        Background; default the analysis' gray image (or the crack mask).
    target_side : int
        Small images are enlarged so that their longer side is about this many
        pixels (room for the numbers); large ones are reduced to ``max_side``.
    """
    import cv2

    from .image_io import to_gray

    lab = analysis.labels
    H, W = lab.shape
    if image is not None:
        g = to_gray(image)
        if g.shape != (H, W):
            g = cv2.resize(g, (W, H), interpolation=cv2.INTER_AREA)
    elif analysis.gray is not None:
        g = analysis.gray
    else:
        g = np.where(analysis.mask, 0.25, 0.85).astype(np.float32)
    f = float(np.clip(target_side / max(H, W), min(1.0, max_side / max(H, W)), 8.0))
    size = (max(1, int(round(W * f))), max(1, int(round(H * f))))
    base = np.clip(g * 255, 0, 255).astype(np.uint8)
    rgb = np.repeat(base[..., None], 3, axis=2)
    mos = analysis.mosaic
    frame_cells = np.flatnonzero(mos.cells["frame"]) + 1
    grey = np.isin(lab, frame_cells)
    rgb[grey] = (0.4 * rgb[grey] + 0.6 * 190).astype(np.uint8)
    rgb = cv2.resize(rgb, size, interpolation=cv2.INTER_NEAREST if f >= 1 else cv2.INTER_AREA)
    lw = max(1, int(round(f * 0.6)))
    if analysis.traces is not None:
        # the straight-crack reader: the cracks it fitted, which are what it measured
        for tr in analysis.traces:
            pts = np.column_stack([(tr[:, 0] + 0.5) * f, (H - 0.5 - tr[:, 1]) * f])
            cv2.polylines(rgb, [np.round(pts).astype(np.int32)], False, WHITE, lw, cv2.LINE_AA)
    else:
        sk = cv2.resize(analysis.graph.skel.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST)
        if lw > 1:
            sk = cv2.dilate(sk, np.ones((lw, lw), np.uint8))
        rgb[sk > 0] = WHITE
    area = mos.cells.get("area", np.array([100.0]))
    inner = ~mos.cells["frame"]
    # cell areas are in the input image's pixels, the picture is drawn from the working raster
    typical = float(np.sqrt(np.median(area[inner]) if inner.any() else np.median(area))) * f \
        * float(getattr(analysis, "scale", 1.0) or 1.0)
    # numbers sized for the picture, smaller where cells are small (they must not hide the network)
    scale = float(np.clip(min(max(size) / 1400.0, typical / 60.0), 0.35, 1.4))
    thick = max(1, int(round(scale * 2)))
    rad = max(3, int(round(scale * 9)))
    nodes = mos.nodes
    nx, ny = _working(analysis, nodes["x"], nodes["y"])
    # pixel centres: pixel c covers [c, c + 1) of the raster, its centre at (c + 0.5)·f in the picture
    px, py = (nx + 0.5) * f, (H - 0.5 - ny) * f
    shift = lambda v: (int(round(v[0])), int(round(v[1])))
    for i in np.flatnonzero(nodes["kind"] == "I"):
        cv2.circle(rgb, shift((px[i], py[i])), max(2, rad // 2), ORANGE, thick, cv2.LINE_AA)
    for i in np.flatnonzero(nodes["is_node"] & nodes["frame"]):
        cv2.circle(rgb, shift((px[i], py[i])), max(2, rad // 2), GREY, max(1, thick - 1), cv2.LINE_AA)
    inn = np.flatnonzero(nodes["is_node"] & ~nodes["frame"])
    for i in inn:
        cv2.circle(rgb, shift((px[i], py[i])), rad, RED, thick, cv2.LINE_AA)
    for i in inn:
        _text(rgb, str(int(nodes["n"][i])), (px[i] + 1.6 * rad, py[i] - 1.6 * rad), 0.9 * scale, RED, thick)
    cx, cy = mos.cells.get("cx"), mos.cells.get("cy")
    if cx is not None and cy is not None:
        cx, cy = _working(analysis, cx, cy)
    if cx is not None:
        for k in np.flatnonzero(inner):
            _text(rgb, str(int(mos.cells["v"][k])), ((cx[k] + 0.5) * f, (H - 0.5 - cy[k]) * f), 1.1 * scale, BLUE,
                  thick)
    return rgb


def save_overlay(analysis, path, image=None, **kw) -> None:
    """Write :func:`draw_overlay` to ``path`` (PNG or JPEG), atomically."""
    import cv2

    from globalchart._io import atomic_path
    from globalchart.errors import MosaicInputError

    rgb = draw_overlay(analysis, image, **kw)
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
            raise MosaicInputError(f"cannot write overlay {path}: use a .png or .jpg name")
