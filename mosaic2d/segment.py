"""Crack segmentation: polarity, illumination correction, threshold, morphology scaled to crack width.

The crack contrast image is a morphological top-hat (black top-hat for dark
cracks): a closing (or opening) with a window wider than the cracks estimates the
ground, so uneven light cancels out. The top-hat is thresholded either globally
(Otsu) or locally (Otsu per tile, interpolated) — local when the global threshold
would leave parts of the image with much lower crack contrast than others. Every
decision is returned in ``info`` and ends up in the report's ``params``.
"""

from __future__ import annotations

import numpy as np

from globalchart._checks import check_choice
from globalchart.errors import MosaicInputError

__all__ = ["segment", "crack_width", "POLARITIES", "THRESHOLDS", "SEG_TOL"]

POLARITIES = ("auto", "dark", "light")
THRESHOLDS = ("auto", "global", "local")

#: Segmentation tolerances, in one place (fractions of the gray range or of crack width).
SEG_TOL = {
    "min_contrast": 0.04,     # top-hat 99.5th percentile below this (of the gray range): no cracks
    "max_crack_fraction": 0.6,  # more crack than this: not a crack image
    "local_spread": 0.35,     # tile thresholds varying more than this (relative): local threshold
    "speck_area": 2.0,        # crack specks smaller than this × w² are noise ...
    "speck_len": 10.0,        # ... and so are isolated blobs no longer than this × w (stains, dust)
    "hysteresis": 0.75,       # faint crack pixels above this × threshold are kept where they join
                              # strong ones (hysteresis: bridges the faint stretches of thin cracks)
    "hole_area": 1.5,         # holes in the crack mask smaller than this × w² are merged into the crack
    "noise_floor": 4.0,       # no threshold below the ground's median top-hat + this × its robust σ
                              # (from the lower half): Otsu splits the ground's noise where cracks are sparse
    "denoise": 0.02,          # pixel noise above this (of the gray range) is smoothed before the top-hat ...
    "half_max": 0.7,          # ... and then the threshold is at least this × the cracks' typical peak:
                              # the smoothing, on top of an image blur of about 1 px, lowers a 3 px
                              # crack's peak to 0.71 of its contrast, whose half is at 0.7 of the
                              # peak (a cut at half the peak widened such cracks to 4.6–5 px)
    "denoise_sigma": 1.0,     # ... by a Gaussian of this σ in pixels (the closing of a noisy ground picks
                              # its noise maxima, and the top-hat of the ground then rivals faint cracks)
}


def _otsu(values: np.ndarray) -> float:
    """Otsu threshold of float values (256 bins over their range)."""
    lo, hi = float(values.min()), float(values.max())
    if hi <= lo:
        return lo
    hist, edges = np.histogram(values, bins=256, range=(lo, hi))
    centres = 0.5 * (edges[:-1] + edges[1:])
    w0 = np.cumsum(hist).astype(float)
    w1 = w0[-1] - w0
    m = np.cumsum(hist * centres)
    mu0 = m / np.maximum(w0, 1)
    mu1 = (m[-1] - m) / np.maximum(w1, 1)
    between = w0 * w1 * (mu0 - mu1) ** 2
    return float(centres[int(np.argmax(between[:-1]))])


def crack_width(mask: np.ndarray, *, cc=None) -> float:
    """Typical crack width in pixels: twice the distance-transform value along crack ridges, minus 1.

    Only the largest crack pieces (together half of the crack area) are measured, so
    that specks and stains do not pull the width down.

    >>> m = np.zeros((20, 20), bool); m[:, 8:11] = True
    >>> crack_width(m)
    3.0
    """
    import cv2

    m = np.ascontiguousarray(mask, dtype=np.uint8)
    if not m.any():
        return 0.0
    n, lab, stats = cc if cc is not None else cv2.connectedComponentsWithStats(m, connectivity=8)[:3]
    area = stats[1:, cv2.CC_STAT_AREA]
    order = np.argsort(area)[::-1]
    upto = int(np.searchsorted(np.cumsum(area[order]), 0.5 * area.sum())) + 1
    big = np.zeros(n, bool)
    big[order[:upto] + 1] = True
    dt = cv2.distanceTransform(np.pad(m, 1, constant_values=0), cv2.DIST_L2, 5)[1:-1, 1:-1]
    rr, rc = np.nonzero((dt >= cv2.dilate(dt, np.ones((3, 3), np.uint8))) & (m > 0))
    on_big = big[lab[rr, rc]]  # labels looked up on the ridge only, not over the whole image
    vals = dt[rr[on_big], rc[on_big]]
    if vals.size == 0:
        vals = dt[m > 0]
    return float(max(1.0, 2.0 * np.median(vals) - 1.0))


def _tophat(gray: np.ndarray, polarity: str, size: int) -> np.ndarray:
    """Black (dark cracks) or white top-hat, on 8 bits (OpenCV's fast path), kept as uint8 (0–255).

    Thresholds are then taken on the 8-bit scale: no float copy of the full image is made.
    """
    import cv2

    g8 = gray if gray.dtype == np.uint8 else np.clip(gray * 255 + 0.5, 0, 255).astype(np.uint8)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
    op = cv2.MORPH_BLACKHAT if polarity == "dark" else cv2.MORPH_TOPHAT
    return cv2.morphologyEx(g8, op, k, borderType=cv2.BORDER_REPLICATE)


def _sample(a: np.ndarray, n: int = 1_000_000) -> np.ndarray:
    """A regular subsample of about n values (quantiles and Otsu need no more)."""
    flat = a.ravel()
    return flat[:: max(1, flat.size // n)]


def _window(gray: np.ndarray) -> int:
    """Top-hat window for a first look: wider than the cracks, whatever their width.

    A top-hat sees only what is narrower than its window: 15 px finds cracks up to ~12 px
    wide, and a close-up of mud cracks has 20 px ones, which a 15 px window misses (both
    polarity and the first mask fail). The crack response (top-hat above its noise floor, the
    larger of the two polarities) grows with the window while the window is narrower than
    the cracks and then levels off: the first window past which it less than doubles is taken
    (15 for thin cracks, as before; 20 px cracks give 20 to 70 times more at 31 than at 15,
    a textured ground or a real photo 0.8 to 1.1 times).
    """
    import cv2

    half = gray.size > 2_000_000
    small = cv2.resize(gray, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA) if half else gray
    limit = 2 * (min(gray.shape) // 4) + 1
    sizes = [k for k in (15, 31, 63) if k <= limit] or [15]

    def response(k):
        k = max(3, (k // 2) | 1) if half else k      # the same window on the half-size image
        out = 0.0
        for pol in ("dark", "light"):
            t = _sample(_tophat(small, pol, k)).astype(np.float32)
            out = max(out, float(np.maximum(t - _noise_floor(t), 0).mean()))
        return out

    pick, prev = sizes[-1], response(sizes[0])
    for k, nxt in zip(sizes, sizes[1:]):       # lazily: thin cracks stop after two windows
        r = response(nxt)
        if r < 2.0 * prev:                     # cracks wider than the window: many times more
            pick = k
            break
        prev = r
    return pick


def _polarity(gray: np.ndarray, window: int = 15) -> str:
    """Dark cracks leave a long dark tail below the typical ground level; light ones a bright tail.

    Both are measured after taking out what is not cracks: the tail on the image
    minus its smooth background (uneven light skews the raw histogram far more than
    sparse cracks do), the top-hat response above each top-hat's own noise floor
    (a noisy ground gives both top-hats the same large mean), on a denoised copy
    when the image is noisy.
    """
    import cv2

    small = gray if gray.size <= 2_000_000 else cv2.resize(gray, None, fx=0.5, fy=0.5,
                                                           interpolation=cv2.INTER_AREA)
    if _pixel_noise(small) / 255.0 > SEG_TOL["denoise"]:
        small = cv2.GaussianBlur(small, (0, 0), SEG_TOL["denoise_sigma"])
    k = window if small is gray else max(15, window // 2 | 1)
    dark = _sample(_tophat(small, "dark", k)).astype(np.float32)
    light = _sample(_tophat(small, "light", k)).astype(np.float32)
    # the crack phase is a tail of the gray histogram on its side of the ground level, and it
    # carries most of the top-hat response (the other top-hat only sees narrow cell corners)
    b = max(25, int(round(25 * k / 15)))
    flat = small.astype(np.float32) - cv2.blur(small, (b, b)).astype(np.float32)
    q1, med, q99 = np.percentile(_sample(flat, 250_000), [1, 50, 99]) / 255.0
    tail = (med - q1) - (q99 - med)
    excess = float(np.maximum(dark - _noise_floor(dark), 0).mean() - np.maximum(light - _noise_floor(light), 0).mean())
    return "dark" if tail + excess / 255.0 >= 0 else "light"


def _noise_floor(values: np.ndarray) -> float:
    """Median + SEG_TOL['noise_floor'] robust standard deviations of top-hat values.

    The ground dominates any crack image, so the median and the spread below it
    (median − 16th percentile, one σ of a normal ground, untouched by the cracks'
    upper tail) measure the ground's noise and texture left by the top-hat; a
    threshold below this floor would segment noise (where cracks are sparse, Otsu
    splits the ground itself).

    >>> v = np.concatenate([np.random.default_rng(0).normal(10, 2, 10_000), np.full(1_000, 200.0)])
    >>> 17 < _noise_floor(v) < 19.5
    True
    """
    v = values[:: max(1, values.size // 250_000)]  # two quantiles need no more
    med, lo = np.percentile(v, [50, 15.87])
    return float(med + SEG_TOL["noise_floor"] * (med - lo))


def _crack_peak(t: np.ndarray, thr: float) -> float:
    """Typical top-hat value on the crack centrelines: the median of local maxima above ``thr``."""
    import cv2

    h, w = t.shape
    r0, c0 = max(0, h // 2 - 1024), max(0, w // 2 - 1024)
    crop = np.ascontiguousarray(t[r0:r0 + 2048, c0:c0 + 2048])
    ridge = (crop > thr) & (crop >= cv2.dilate(crop, np.ones((3, 3), np.uint8)))
    return float(np.median(crop[ridge])) if ridge.any() else 0.0


def _pixel_noise(g8: np.ndarray) -> float:
    """Robust σ of pixel noise (gray levels): MAD of the image minus its 3×3 median, on a central crop."""
    import cv2

    h, w = g8.shape
    r0, c0 = max(0, h // 2 - 512), max(0, w // 2 - 512)
    crop = np.ascontiguousarray(g8[r0:r0 + 1024, c0:c0 + 1024])
    d = crop.astype(np.int16) - cv2.medianBlur(crop, 3).astype(np.int16)
    # the difference to a 3×3 median keeps about 0.6 of white noise's σ (hence / 0.6)
    return float(1.4826 * np.median(np.abs(d)) / 0.6)


def _local_threshold(t: np.ndarray, tiles: int, floor: float = 0.0) -> tuple[np.ndarray, float]:
    """Otsu per tile, never below ``floor``, interpolated bilinearly; returns (threshold map, spread).

    The floor is the whole image's (:func:`_noise_floor`): a tile's own would rise where
    small cells fill the top-hat window, and drop the cracks there.
    """
    import cv2

    h, w = t.shape
    ty, tx = min(tiles, max(1, h // 32)), min(tiles, max(1, w // 32))
    thr = np.zeros((ty, tx), np.float32)
    ys = np.linspace(0, h, ty + 1).astype(int)
    xs = np.linspace(0, w, tx + 1).astype(int)
    for i in range(ty):
        for j in range(tx):
            thr[i, j] = max(_otsu(_sample(t[ys[i]:ys[i + 1], xs[j]:xs[j + 1]], 20_000)), floor)
    spread = float(thr.std() / max(thr.mean(), 1e-9))
    return cv2.resize(thr, (w, h), interpolation=cv2.INTER_LINEAR), spread


def segment(gray, *, cracks: str = "auto", threshold: str = "auto", width_hint: float | None = None):
    """Crack mask of a gray image (:func:`_segment`); with ``cracks="auto"``, a polarity that finds no
    crack at all is tried the other way round before giving up (a lone thin crack on a uniform ground
    skews the polarity test towards light)."""
    try:
        return _segment(gray, cracks=cracks, threshold=threshold, width_hint=width_hint)
    except MosaicInputError as exc:
        if cracks != "auto" or not str(exc).startswith("no cracks"):
            raise
        first = exc
    for other in ("dark", "light"):
        try:
            mask, info = _segment(gray, cracks=other, threshold=threshold, width_hint=width_hint)
        except MosaicInputError:
            continue
        info["polarity_retried"] = True
        return mask, info
    raise first


def _segment(gray, *, cracks: str = "auto", threshold: str = "auto", width_hint: float | None = None):
    """Crack mask of a gray image.

    Parameters
    ----------
    gray : (H, W) ndarray of float in [0, 1]
    cracks : {"auto", "dark", "light"}
        Polarity of the cracks; "auto" decides from the image.
    threshold : {"auto", "global", "local"}
    width_hint : float, optional
        Expected crack width in pixels (else measured).

    Returns
    -------
    mask : (H, W) ndarray of bool, True on cracks
    info : dict
        ``polarity``, ``threshold`` (method used), ``threshold_spread``, ``crack_width``,
        ``tophat_size``, ``specks_removed``, ``holes_filled`` (small cells merged into the cracks)
        and ``hole_area_px``.

    Examples
    --------
    >>> g = np.ones((60, 60), np.float32); g[:, 29:32] = 0.2; g[29:32, :] = 0.2
    >>> m, info = segment(g)
    >>> info["polarity"], int(m[:, 30].sum()), info["crack_width"]
    ('dark', 60, 3.0)
    """
    import cv2

    check_choice(cracks, POLARITIES, "cracks")
    check_choice(threshold, THRESHOLDS, "threshold")
    g = np.ascontiguousarray(gray, dtype=np.float32)
    lo, hi = np.percentile(_sample(g), [0.5, 99.5])
    rng_ = float(hi - lo)
    if rng_ <= 1e-6:
        if float(g.max() - g.min()) <= 1e-6:
            raise MosaicInputError("the image is uniform: no cracks to find")
        raise MosaicInputError("almost nothing in the image differs from its ground (under 0.5 % of the "
                               "pixels): too little crack for a mosaic (a single short crack?)")
    # stretch to 8 bits with saturation (addWeighted saturates; convertScaleAbs would fold negatives)
    g8 = cv2.addWeighted(g, 255.0 / rng_, g, 0.0, -255.0 * float(lo) / rng_, dtype=cv2.CV_8U)
    window = _window(g8) if width_hint is None else int(2 * round(2 * width_hint + 2) + 1)
    polarity = _polarity(g8, window) if cracks == "auto" else cracks
    noise = _pixel_noise(g8) / 255.0
    smooth = SEG_TOL["denoise_sigma"] if noise > SEG_TOL["denoise"] else 0.0
    if smooth:
        g8 = cv2.GaussianBlur(g8, (0, 0), smooth)
    # window wider than the widest cracks: a first top-hat gives a rough mask, whose widest
    # cracks size the final window
    size = window if width_hint is None else int(2 * round(2 * width_hint + 2) + 1)
    if width_hint is None:
        # the rough mask needs no full resolution on large images: half size, widths doubled
        half = g8.size > 2_000_000
        small = cv2.resize(g8, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA) if half else g8
        t = _tophat(small, polarity, max(9, (size // 2) | 1) if half else size)
        ts = _sample(t)
        if float(np.percentile(ts, 99.5)) < 255 * SEG_TOL["min_contrast"]:
            raise MosaicInputError("no cracks found: the image has no thin dark or light lines "
                                   "(a uniform or smooth image?)")
        w95 = _width_quantile(t > _otsu(ts), 0.95) * (2.0 if half else 1.0)
        # the final window follows the cracks' widths (the first look's may be wider: textured ground)
        first = size
        size = max(15, min(int(2 * round(1.5 * w95 + 2) + 1), 2 * (min(g.shape) // 4) + 1))
        if half or size != first:
            t = _tophat(g8, polarity, size)
    else:
        t = _tophat(g8, polarity, size)
    if float(np.percentile(_sample(t), 99.5)) < 255 * SEG_TOL["min_contrast"]:
        raise MosaicInputError("no cracks found: the image has no thin dark or light lines "
                               "(a uniform or smooth image?)")
    ts = _sample(t)
    floor = _noise_floor(ts)
    thr_g = max(_otsu(ts), floor)
    if smooth:
        # smoothing widens the cracks' profile and lowers Otsu's cut on it: cut where a thin
        # crack's own edge lies, at SEG_TOL["half_max"] of the typical peak, instead
        thr_g = max(thr_g, SEG_TOL["half_max"] * _crack_peak(t, thr_g))
    thr_map, spread = _local_threshold(t, 8, floor)
    method = threshold
    if threshold == "auto":
        method = "local" if spread > SEG_TOL["local_spread"] else "global"
    # t is integer: t > thr exactly when t > floor(thr), so the maps can be uint8 too
    if method == "local":
        strong = t > thr_map.astype(np.uint8)
        weak = t > (SEG_TOL["hysteresis"] * thr_map).astype(np.uint8)
    else:
        strong = t > np.uint8(min(255, int(np.floor(thr_g))))
        weak = t > np.uint8(min(255, int(np.floor(SEG_TOL["hysteresis"] * thr_g))))
    mask, cc = _hysteresis(strong, weak)
    frac = float(mask.mean())
    if frac > SEG_TOL["max_crack_fraction"]:
        raise MosaicInputError(f"{100 * frac:.0f}% of the image segments as crack: not a crack image "
                               "(or the wrong --cracks polarity)")
    if not mask.any():
        raise MosaicInputError("no cracks found after thresholding")
    w = crack_width(mask, cc=cc) if width_hint is None else float(width_hint)
    mask, specks, holes, hole_px = clean_mask(mask, w, cc=cc)
    if not mask.any():
        raise MosaicInputError("no cracks left after removing specks smaller than the crack width")
    info = {"polarity": polarity, "threshold": method, "threshold_spread": round(spread, 4),
            "threshold_value": round(float(thr_g) / 255, 5), "crack_width": round(w, 3), "tophat_size": size,
            "pixel_noise": round(noise, 5), "denoise_sigma": smooth,
            "specks_removed": specks, "holes_filled": holes, "hole_area_px": hole_px,
            "crack_fraction": round(float(mask.mean()), 5)}
    return mask, info


def _hysteresis(strong: np.ndarray, weak: np.ndarray):
    """Weak pixels connected (8-neighbours) to a strong one; also the kept pieces' labels and stats."""
    import cv2

    # the weak threshold is below the strong one: weak already holds every strong pixel
    n, lab, stats, _ = cv2.connectedComponentsWithStats(np.ascontiguousarray(weak).view(np.uint8), connectivity=8)
    keep = np.bincount(lab[strong], minlength=n) > 0
    keep[0] = False
    stats = stats.copy()
    stats[~keep, cv2.CC_STAT_AREA] = 0  # pieces left out count as nothing
    mask = keep[lab]
    lab[~mask] = 0
    return mask, (n, lab, stats)


def _width_quantile(mask: np.ndarray, q: float) -> float:
    import cv2

    m = np.ascontiguousarray(mask, dtype=np.uint8)
    if not m.any():
        return 1.0
    dt = cv2.distanceTransform(m, cv2.DIST_L2, 5)
    ridge = (dt >= cv2.dilate(dt, np.ones((3, 3), np.uint8))) & (m > 0)
    vals = dt[ridge]
    return float(max(1.0, 2 * np.quantile(vals, q) - 1)) if vals.size else 1.0


def clean_mask(mask: np.ndarray, width: float, *, cc=None):
    """Remove crack specks (< SEG_TOL['speck_area'] w², or shorter than SEG_TOL['speck_len'] w)
    and fill holes (< SEG_TOL['hole_area'] w²).

    Filled holes are cells too small to be real at this crack width: they are merged
    into the crack network, and counted.

    Returns
    -------
    mask, n_specks, n_holes, hole_area_px
    """
    import cv2

    m = np.ascontiguousarray(mask, dtype=np.uint8)
    speck_px = max(3, int(SEG_TOL["speck_area"] * width * width))
    hole_px = max(2, int(SEG_TOL["hole_area"] * width * width))
    n, lab, stats = cc if cc is not None else cv2.connectedComponentsWithStats(m, connectivity=8)[:3]
    extent = np.maximum(stats[1:, cv2.CC_STAT_WIDTH], stats[1:, cv2.CC_STAT_HEIGHT])
    area = stats[1:, cv2.CC_STAT_AREA]
    small = np.flatnonzero((area > 0) & ((area < speck_px) | (extent < SEG_TOL["speck_len"] * width))) + 1
    keep = np.ones(n, bool)
    keep[small] = False
    keep[0] = False
    m = keep[lab].astype(np.uint8)
    n2, lab2, stats2, _ = cv2.connectedComponentsWithStats(1 - m, connectivity=4)
    holes = stats2[1:, cv2.CC_STAT_AREA] < hole_px
    # a hole touching the image edge is not enclosed: leave it
    x, y = stats2[1:, cv2.CC_STAT_LEFT], stats2[1:, cv2.CC_STAT_TOP]
    ww, hh = stats2[1:, cv2.CC_STAT_WIDTH], stats2[1:, cv2.CC_STAT_HEIGHT]
    inner = (x > 0) & (y > 0) & (x + ww < m.shape[1]) & (y + hh < m.shape[0])
    fill = np.zeros(n2, bool)
    fill[1:] = holes & inner
    out = (m > 0) | fill[lab2]
    return out, int(small.size), int(fill.sum()), hole_px
