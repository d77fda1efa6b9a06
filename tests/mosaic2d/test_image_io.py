"""Reading images: formats, bit depths, channels, and refusing what cannot be read."""

import numpy as np
import pytest
from PIL import Image

from globalchart.errors import MosaicInputError
from mosaic2d.image_io import read_image, to_gray


def test_formats_and_depths(tmp_path):
    g = (np.arange(64 * 48) % 251).reshape(48, 64).astype(np.uint8)
    Image.fromarray(g).save(tmp_path / "a.png")
    Image.fromarray(g).save(tmp_path / "a.jpg", quality=95)
    Image.fromarray((g.astype(np.uint16) * 257)).save(tmp_path / "a16.tif")
    rgba = np.dstack([g, g, g, np.full_like(g, 255)])
    Image.fromarray(rgba, "RGBA").save(tmp_path / "a_rgba.png")
    for name in ("a.png", "a.jpg", "a16.tif", "a_rgba.png"):
        arr = read_image(tmp_path / name)
        gray = to_gray(arr)
        assert gray.shape == (48, 64) and gray.dtype == np.float32
        assert np.abs(gray - g / 255.0).max() < 0.05, name
    assert read_image(tmp_path / "a16.tif").dtype == np.uint16


def test_size_limit_is_checked_from_the_header(tmp_path):
    Image.new("L", (3000, 2000), 0).save(tmp_path / "big.png")
    with pytest.raises(MosaicInputError, match="6.0 megapixels, above the limit of 5"):
        read_image(tmp_path / "big.png", max_pixels=5_000_000)


@pytest.mark.parametrize("raw,match", [(b"", "empty file"), (b"hello", "not an image format"),
                                       (b"\x89PNG\r\n\x1a\n" + b"\0" * 30, "cannot")])
def test_unreadable(tmp_path, raw, match):
    p = tmp_path / "x.png"
    p.write_bytes(raw)
    with pytest.raises(MosaicInputError, match=match):
        read_image(p)


def test_truncated_jpeg(tmp_path):
    g = (np.random.default_rng(0).uniform(0, 255, (200, 200))).astype(np.uint8)
    Image.fromarray(g).save(tmp_path / "a.jpg")
    data = (tmp_path / "a.jpg").read_bytes()
    (tmp_path / "t.jpg").write_bytes(data[: len(data) // 3])
    with pytest.raises(MosaicInputError, match="truncated|damaged|cannot"):
        read_image(tmp_path / "t.jpg")



def test_pillows_global_guard_is_restored(tmp_path):
    from PIL import Image

    from mosaic2d.image_io import read_image

    p = tmp_path / "small.png"
    Image.fromarray(np.zeros((10, 10), np.uint8)).save(p)
    before = Image.MAX_IMAGE_PIXELS
    assert before is not None
    read_image(p)
    assert Image.MAX_IMAGE_PIXELS == before


@pytest.mark.parametrize("orientation, turn", [(6, lambda a: np.rot90(a, -1)), (8, lambda a: np.rot90(a, 1)),
                                               (3, lambda a: np.rot90(a, 2)), (2, lambda a: a[:, ::-1]), (1, None)])
def test_a_cameras_orientation_tag_is_applied(tmp_path, orientation, turn):
    # a phone held upright stores its pixels sideways with tag 6 or 8; every viewer turns them back,
    # and so must the reader, or the overlay comes out sideways (EXIF: 6 = turned 90° clockwise to view)
    g = np.zeros((30, 50), np.uint8)
    g[:10, :20] = 255                                  # a corner patch shows the turn
    img = Image.fromarray(g)
    exif = img.getexif()
    exif[0x0112] = orientation
    img.save(tmp_path / "phone.jpg", exif=exif, quality=100, subsampling=0)
    arr = read_image(tmp_path / "phone.jpg")
    want = g if turn is None else turn(g)
    assert arr.shape == want.shape
    assert np.abs(arr.astype(int) - want).max() < 40   # JPEG ringing at the patch's edge only


@pytest.mark.parametrize("orientation", range(1, 9))
def test_tiff_orientation_tags_turn_the_pixels_as_for_other_formats(tmp_path, orientation):
    # Pillow turns a TIFF itself while loading and got tags 5-8 wrong: pixels turned, shape stored
    tifffile = pytest.importorskip("tifffile")
    from PIL import ImageOps

    a = np.zeros((30, 50), np.uint8)
    a[:10, :20], a[25:, 45:] = 255, 128
    img = Image.fromarray(a)
    exif = img.getexif()
    exif[0x0112] = orientation
    img.save(tmp_path / "o.png", exif=exif)
    with Image.open(tmp_path / "o.png") as im:
        want = np.asarray(ImageOps.exif_transpose(im))   # Pillow's PNG reading is right: the yardstick
    tifffile.imwrite(tmp_path / "o.tif", a, extratags=[(274, "H", 1, orientation, True)])
    assert np.array_equal(read_image(tmp_path / "o.png"), want)
    got = read_image(tmp_path / "o.tif")
    assert got.shape == want.shape and np.array_equal(got, want)


def test_a_multispectral_tiff_is_one_line(tmp_path):
    tifffile = pytest.importorskip("tifffile")
    g = (np.arange(40 * 50) % 251).reshape(40, 50).astype(np.uint8)
    tifffile.imwrite(tmp_path / "ms5.tif", np.dstack([g] * 5), photometric="minisblack", planarconfig="contig")
    with pytest.raises(MosaicInputError, match="has 5 bands"):
        read_image(tmp_path / "ms5.tif")


def _voronoi_labels():
    from skimage.measure import label

    from mosaic2d.synthetic import render, voronoi

    img = render(voronoi(60, rng=11), px_per_unit=260, line_width=3)
    return img, label(img > 128, connectivity=1).astype(np.uint16)   # cells 1..N, cracks 0


@pytest.mark.parametrize("kind", ["zero cracks", "touching", "coloured"])
def test_a_label_image_given_as_a_mask_is_named(tmp_path, kind):
    from skimage.color import label2rgb
    from skimage.segmentation import expand_labels

    from mosaic2d.image_io import read_mask

    _, lab = _voronoi_labels()
    if kind == "touching":          # a segmentation tool's cells filling the image, no crack pixels
        lab = expand_labels(lab, 3).astype(np.uint16)
    path = tmp_path / "labels.png"
    if kind == "coloured":          # cells painted one colour each
        Image.fromarray((255 * label2rgb(lab, bg_label=0)).astype(np.uint8)).save(path)
    else:
        Image.fromarray(lab).save(path)
    with pytest.raises(MosaicInputError, match=r"looks like a label image .* not a binary crack mask.*"
                                               r"without --mask") as exc:
        read_mask(path)
    assert "\n" not in str(exc.value) and "distinct values" in str(exc.value)


def test_binary_masks_with_artefacts_are_still_masks(tmp_path):
    from mosaic2d.image_io import read_mask

    img, _ = _voronoi_labels()
    crack = img < 128
    Image.fromarray(crack.astype(np.uint8) * 255).save(tmp_path / "m.jpg", quality=60)    # JPEG ringing
    soft = np.clip(255 * (1 - crack) + np.random.default_rng(0).normal(0, 20, crack.shape), 0, 255)
    for arr in (read_image(tmp_path / "m.jpg"), soft.astype(np.uint8), crack.astype(np.uint16) * 1000):
        m = read_mask(arr)
        assert abs(int(m.sum()) - int(crack.sum())) < 0.1 * crack.sum()


def test_every_suffix_a_folder_reads_is_read(tmp_path):
    # what a folder picks up (IMAGE_SUFFIXES) is what read_image reads alone
    from mosaic2d.image_io import IMAGE_SUFFIXES

    g = (np.arange(40 * 50) % 251).reshape(40, 50).astype(np.uint8)
    for suffix in IMAGE_SUFFIXES:
        path = tmp_path / f"a{suffix}"
        try:
            Image.fromarray(g if suffix != ".pbm" else (g > 128).astype(np.uint8) * 255).save(path)
        except (KeyError, OSError):          # no writer for it here (e.g. JPEG 2000 without openjpeg)
            continue
        assert to_gray(read_image(path)).shape == (40, 50), suffix
    assert ".gif" in IMAGE_SUFFIXES


def test_a_grey_photo_given_as_a_mask_is_warned_of_and_masks_are_not(tmp_path, shared_data):
    import cv2

    from mosaic2d.image_io import photo_mask_line
    from mosaic2d.synthetic import render, voronoi

    photo = read_image(shared_data / "photos" / "craquelure_image_3.jpg")
    line = photo_mask_line(photo)
    assert line and "\n" not in line and "without --mask" in line
    syn = voronoi(60, rng=11)
    noisy = render(syn, px_per_unit=260, line_width=3, rng=1, blur=1.0, noise=0.05, texture=0.08, uneven=0.5)
    assert photo_mask_line(noisy)
    from mosaic2d.image import analyze_image

    assert any("grey photo" in w for w in analyze_image(noisy, mask=True).warnings)
    assert not any("grey photo" in w for w in analyze_image(noisy).warnings)
    crack = (render(syn, px_per_unit=260, line_width=3) < 128).astype(np.float32)
    noisy_mask = np.clip(255 * (1 - crack) + np.random.default_rng(0).normal(0, 20, crack.shape), 0, 255)
    for sigma in (0.0, 0.7, 1.5):    # soft-edged and JPEG'd masks keep their flat background
        soft = cv2.GaussianBlur(crack, (0, 0), sigma) if sigma else crack
        Image.fromarray((255 * soft).astype(np.uint8)).save(tmp_path / "m.jpg", quality=30)
        assert photo_mask_line(read_image(tmp_path / "m.jpg")) is None, sigma
    assert photo_mask_line(noisy_mask.astype(np.uint8)) is None
    # the nearly binary mud-crack photo is read as the mask it almost is
    assert photo_mask_line(read_image(shared_data / "photos" / "mudcrack_yellow_river.png")) is None
