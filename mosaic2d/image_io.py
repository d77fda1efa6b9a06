"""Reading crack photographs and crack masks, with the size limit checked before decoding.

Images are arrays indexed (row, col), row 0 at the top. Geometry is (x, y) with
y up; :func:`pixel_to_xy` and :func:`xy_to_pixel` are the one place where the
two are converted (x = col, y = H − 1 − row: pixel centres at integer points).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from globalchart.errors import MosaicInputError, MosaicTypeError

__all__ = ["read_image", "read_mask", "photo_mask_line", "to_gray", "pixel_to_xy", "xy_to_pixel", "MAX_PIXELS",
           "IMAGE_SUFFIXES"]

#: Largest image (in pixels) read by default: 100 megapixels. A 12 MP photo needs well under
#: 2 GB through the pipeline; 100 MP stays below ~10 GB. Raise it with ``max_pixels``.
MAX_PIXELS = 100_000_000
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".pgm", ".ppm", ".pbm",
                  ".webp", ".jp2", ".gif")


def pixel_to_xy(rows, cols, height: int):
    """Pixel (row, col) to geometry (x, y) with y up: ``x = col``, ``y = height − 1 − row``.

    >>> x, y = pixel_to_xy([0], [3], 10)
    >>> x.tolist(), y.tolist()
    ([3.0], [9.0])
    """
    return np.asarray(cols, dtype=float), height - 1 - np.asarray(rows, dtype=float)


def xy_to_pixel(x, y, height: int):
    """Inverse of :func:`pixel_to_xy`: geometry (x, y) to fractional pixel (row, col).

    >>> r, c = xy_to_pixel([3.0], [9.0], 10)
    >>> r.tolist(), c.tolist()
    ([0.0], [3.0])
    """
    return height - 1 - np.asarray(y, dtype=float), np.asarray(x, dtype=float)


def _header(path: Path, max_pixels: int):
    """Open the header with Pillow (lazy: no pixel is decoded) and refuse oversize images."""
    from PIL import Image, UnidentifiedImageError

    # our own limit applies, with a clearer message; Pillow's global guard is lifted for this open only
    # (the caller's other uses of Pillow keep theirs)
    guard = Image.MAX_IMAGE_PIXELS
    Image.MAX_IMAGE_PIXELS = None
    try:
        img = Image.open(path)
    except UnidentifiedImageError:
        return None
    except OSError as exc:
        raise MosaicInputError(f"cannot read image {path}: {exc}") from None
    finally:
        Image.MAX_IMAGE_PIXELS = guard
    w, h = img.size
    if w * h > max_pixels:
        img.close()
        raise MosaicInputError(f"image {path.name} is {w}x{h} = {w * h / 1e6:.1f} megapixels, above the "
                               f"limit of {max_pixels / 1e6:.3g} megapixels; crop or downscale it, or "
                               "raise the limit (--max-megapixels; max_pixels in the API)")
    if w == 0 or h == 0:
        img.close()
        raise MosaicInputError(f"image {path} has zero size ({w}x{h})")
    return img


def read_image(path, *, max_pixels: int = MAX_PIXELS) -> np.ndarray:
    """Read an image file as it is shown: (H, W) or (H, W, C) array of uint8/uint16/float.

    PNG, JPEG, 8/16-bit TIFF, gray, RGB and RGBA and whatever else Pillow or
    OpenCV read. A camera's EXIF orientation is applied (the pixels are turned
    as every viewer turns them), so overlays and tables match the photo the
    user sees. The header is checked against ``max_pixels`` before any pixel
    is decoded. Truncated, empty and unreadable files raise
    :class:`~globalchart.errors.MosaicInputError`.
    """
    path = Path(path)
    if not path.exists():
        raise MosaicInputError(f"image {path} does not exist")
    if path.is_dir():
        raise MosaicInputError(f"{path} is a folder, not an image")
    if os.path.getsize(path) == 0:
        raise MosaicInputError(f"image {path} is an empty file (0 bytes)")
    img = _header(path, max_pixels)
    arr = None
    if img is not None:
        try:
            with img:
                bands = img.tag_v2.get(277, 1) if img.format == "TIFF" else 1   # SamplesPerPixel
                if bands not in (1, 2, 3, 4):
                    raise MosaicInputError(f"{path.name} has {bands} bands (a multispectral image?): export one "
                                           "band as a gray image, or three as RGB")
                turn = _orientation(img)
                if turn != 1 and img.format == "TIFF":
                    # Pillow turns a TIFF's pixels itself while loading, and gets tags 5-8 wrong (the
                    # pixels turned into the stored shape); the raw pixels, turned here, are right
                    arr = _turned(_tiff_pixels(path), turn)
                else:
                    arr = _pil_to_array(_upright(img) if turn != 1 else img)
        except (OSError, ValueError, SyntaxError) as exc:
            raise MosaicInputError(f"cannot decode image {path.name}: {exc} (truncated or damaged file?)") from None
    if arr is None and path.suffix.lower() in (".tif", ".tiff"):
        arr = _tiff_bands(path)                 # multispectral TIFFs: Pillow maps only 1-4 bands
    if arr is None:  # a format Pillow cannot open or map: let OpenCV try
        import cv2

        data = np.fromfile(str(path), dtype=np.uint8)
        level = cv2.utils.logging.getLogLevel()
        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)   # its C++ errors are not ours
        try:
            arr = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
        finally:
            cv2.utils.logging.setLogLevel(level)
        if arr is None:
            raise MosaicInputError(f"cannot read {path.name}: not an image format Pillow or OpenCV "
                                   "know (PNG, JPEG, TIFF ...), or the file is damaged")
        if arr.size > max_pixels * (arr.shape[2] if arr.ndim == 3 else 1):
            raise MosaicInputError(f"image {path.name} is above the limit of {max_pixels / 1e6:.3g} megapixels")
        if arr.ndim == 3 and arr.shape[2] >= 3:  # OpenCV gives BGR(A)
            arr = arr[..., [2, 1, 0] + list(range(3, arr.shape[2]))]
    if arr.size == 0:
        raise MosaicInputError(f"image {path} has zero size {arr.shape}")
    return arr


def _orientation(img) -> int:
    """The EXIF orientation tag (1 = as stored; 2-8 = mirrored and/or turned), 1 when absent or damaged."""
    try:
        o = int(img.getexif().get(0x0112, 1))
    except Exception:  # noqa: BLE001 - a damaged EXIF block: the pixels as stored
        return 1
    return o if o in range(1, 9) else 1


def _upright(img):
    """The image turned by its EXIF orientation tag (a phone held upright stores its pixels sideways)."""
    from PIL import ImageOps

    return ImageOps.exif_transpose(img)


def _tiff_pixels(path) -> np.ndarray:
    """The first page of a TIFF as stored (tifffile, which scikit-image depends on), samples last."""
    import tifffile

    arr = tifffile.imread(str(path), key=0)
    if arr.ndim == 3 and arr.shape[0] in (3, 4) and arr.shape[-1] not in (3, 4):
        arr = np.moveaxis(arr, 0, -1)  # planar samples
    return arr


def _tiff_bands(path) -> np.ndarray | None:
    """A TIFF Pillow could not map: gray or RGB(A) read with tifffile; other band counts refused."""
    try:
        arr = _tiff_pixels(path)
    except Exception:  # noqa: BLE001 - not a TIFF tifffile reads either: OpenCV's turn
        return None
    bands = arr.shape[2] if arr.ndim == 3 else 1
    if arr.ndim == 3 and bands not in (1, 3, 4):
        raise MosaicInputError(f"{Path(path).name} has {bands} bands (a multispectral image?): export one "
                               "band as a gray image, or three as RGB")
    return arr


def _turned(arr: np.ndarray, orientation: int) -> np.ndarray:
    """Pixels turned as EXIF orientation ``orientation`` asks (what every viewer shows).

    >>> a = np.arange(6).reshape(2, 3)
    >>> _turned(a, 6).tolist(), _turned(a, 8).tolist()
    ([[3, 0], [4, 1], [5, 2]], [[2, 5], [1, 4], [0, 3]])
    """
    t = {1: lambda a: a, 2: lambda a: a[:, ::-1], 3: lambda a: a[::-1, ::-1], 4: lambda a: a[::-1],
         5: lambda a: a.swapaxes(0, 1), 6: lambda a: np.rot90(a, -1), 7: lambda a: a[::-1, ::-1].swapaxes(0, 1),
         8: lambda a: np.rot90(a, 1)}[orientation]
    return np.ascontiguousarray(t(arr))


def _pil_to_array(img) -> np.ndarray | None:
    mode = img.mode
    if mode in ("1", "L", "P", "RGB", "RGBA", "LA", "CMYK", "YCbCr", "I;16", "I;16B", "I;16L", "I", "F"):
        if mode == "P":
            img = img.convert("RGBA" if "transparency" in img.info else "RGB")
        elif mode in ("CMYK", "YCbCr"):
            img = img.convert("RGB")
        elif mode == "LA":
            img = img.convert("RGBA")
        arr = np.asarray(img)
        if mode.startswith("I;16"):
            arr = arr.astype(np.uint16)
        return arr
    return None  # e.g. 16-bit RGB TIFF: OpenCV reads those


def to_gray(image) -> np.ndarray:
    """(H, W) float32 gray levels in [0, 1] from any (H, W[, C]) image array.

    Alpha is composited onto white (transparent areas are ground, not crack).

    >>> to_gray(np.array([[0, 255]], dtype=np.uint8)).tolist()
    [[0.0, 1.0]]
    """
    arr = np.asarray(image)
    if arr.ndim not in (2, 3) or arr.size == 0:
        raise MosaicTypeError(f"an image must be a non-empty (H, W) or (H, W, C) array; got shape {arr.shape}")
    if arr.dtype == bool:
        return arr.astype(np.float32)
    if np.issubdtype(arr.dtype, np.integer):
        scale = float(np.iinfo(arr.dtype).max) if arr.dtype.itemsize > 1 or arr.max() > 1 else 1.0
        if arr.dtype.itemsize > 2:  # 32-bit integer images: scale by the data
            scale = float(max(arr.max(), 1))
        f = arr.astype(np.float32) / np.float32(scale)
    else:
        f = arr.astype(np.float32)
        lo, hi = float(np.nanmin(f)), float(np.nanmax(f))
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise MosaicInputError("the image holds NaN or infinite values")
        if lo < 0 or hi > 1:
            f = (f - lo) / np.float32(max(hi - lo, 1e-12))
    if f.ndim == 3:
        c = f.shape[2]
        alpha = f[..., 3] if c == 4 else (f[..., 1] if c == 2 else None)
        if c >= 3:
            g = 0.299 * f[..., 0] + 0.587 * f[..., 1] + 0.114 * f[..., 2]
        else:
            g = f[..., 0]
        if alpha is not None:
            g = g * alpha + (1 - alpha)
        f = g.astype(np.float32)
    return np.ascontiguousarray(f, dtype=np.float32)


#: A "mask" is read as a label image (cells numbered or coloured one by one, as segmentation tools
#: write them), and refused, when it has at least ``min_values`` distinct values, at least ``mid_share``
#: of its pixels lie in the middle of its range (beyond ``mid_margin`` of it from either end: a binary
#: mask's JPEG ringing or soft edges stay near its two levels) and at least ``flat_share`` of neighbouring
#: pixel pairs are equal (flat patches: a photo's gray levels vary from pixel to pixel).
LABEL_MASK = {"min_values": 4, "mid_margin": 0.1, "mid_share": 0.25, "flat_share": 0.9}


def _label_image_line(g: np.ndarray, n_values: int) -> str | None:
    """The one line refusing ``g`` as a crack mask when it looks like a label image, else None."""
    t = LABEL_MASK
    if n_values < t["min_values"]:
        return None
    lo, hi = float(g.min()), float(g.max())
    m = t["mid_margin"] * (hi - lo)
    mid = float(np.mean((g > lo + m) & (g < hi - m)))
    if mid < t["mid_share"]:
        return None
    pairs = (g.shape[0] - 1) * g.shape[1] + g.shape[0] * (g.shape[1] - 1)
    flat = (np.count_nonzero(g[1:] == g[:-1]) + np.count_nonzero(g[:, 1:] == g[:, :-1])) / max(pairs, 1)
    if flat < t["flat_share"]:
        return None
    return (f"the mask holds {n_values} distinct values, {100 * mid:.0f}% of its pixels between its darkest and "
            "lightest, in flat patches: it looks like a label image (cells numbered or coloured one by one, "
            "as a segmentation tool writes them), not a binary crack mask; give a mask of two values (cracks "
            "and the rest), pass the photo without --mask (mask=False in Python), or read the labels with "
            "mosaic2d.analyze_labels in Python")


#: A "mask" is warned of as a grey photo when at least ``mid_share`` of its pixels lie in the middle of
#: its range (as :data:`LABEL_MASK`) and under ``plateau`` of them lie within ``band`` of the range from
#: its commonest level. A binary mask, JPEG'd or blurred (σ up to 1.5 px), keeps a flat background at
#: one level (39-60% of its pixels there, on a Voronoi render); a photo's texture and noise do not
#: (the bundled craquelure 12%, a noisy render 10%). A nearly binary photo (the mud-crack photo: 77%)
#: passes, and a threshold at mid-grey reads it as the segmentation would.
PHOTO_MASK = {"mid_share": 0.25, "plateau": 0.25, "band": 0.02}


def photo_mask_line(image) -> str | None:
    """The one-line warning for a grey photo given as a crack mask (:data:`PHOTO_MASK`), else None.

    >>> photo_mask_line(np.array([[0, 255, 0], [0, 255, 0]], np.uint8)) is None
    True
    """
    arr = np.asarray(image)
    g = to_gray(arr) if arr.ndim == 3 else arr.astype(np.float32)
    lo, hi = float(g.min()), float(g.max())
    if hi <= lo:
        return None
    t = PHOTO_MASK
    q = (g - lo) / (hi - lo)
    mid = float(np.mean((q > LABEL_MASK["mid_margin"]) & (q < 1 - LABEL_MASK["mid_margin"])))
    if mid < t["mid_share"]:
        return None
    hist = np.bincount(np.round(q * 255).astype(np.int64).ravel(), minlength=256)
    mode = int(np.argmax(hist))
    band = int(round(t["band"] * 255))
    flat = float(hist[max(mode - band, 0):mode + band + 1].sum()) / g.size
    if flat >= t["plateau"]:
        return None
    return (f"the mask looks like a grey photo ({100 * mid:.0f}% of its pixels mid-grey, no flat background: "
            f"{100 * flat:.0f}% at its commonest level); it was cut at mid-grey, without the photo "
            "segmentation's illumination correction and threshold: pass it without --mask (mask=False in "
            "Python) unless it is a mask")


def read_mask(path_or_array, *, max_pixels: int = MAX_PIXELS) -> np.ndarray:
    """A binary crack mask (True = crack) from a file or array: the minority value is crack.

    A mask of one value only is refused (all crack, or no crack), and so is a label image
    (cells numbered or coloured one by one: :data:`LABEL_MASK`), which a threshold would cut
    into meaningless halves.

    >>> int(read_mask(np.array([[0, 1, 0], [0, 1, 0]])).sum())
    2
    """
    arr = read_image(path_or_array, max_pixels=max_pixels) if isinstance(path_or_array, (str, Path)) \
        else np.asarray(path_or_array)
    g = to_gray(arr) if arr.ndim == 3 else np.asarray(arr, dtype=np.float32)
    vals = np.unique(g)
    if vals.size == 1:
        what = "crack everywhere (a single nonzero value)" if vals[0] > 0 else "empty (all zero: no crack pixels)"
        raise MosaicInputError(f"the mask is {what}: nothing to measure")
    if vals.size > 2:
        labels = _label_image_line(g, int(vals.size))
        if labels:
            raise MosaicInputError(labels)
        thr = 0.5 * (float(g.min()) + float(g.max()))
    else:
        thr = float(vals.mean()) if vals.size == 2 else float(vals[0]) + 1.0
    m = g > thr
    # the crack class is the minority one (cracks are thin)
    if m.mean() > 0.5:
        m = ~m
    return m
