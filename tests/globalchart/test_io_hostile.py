"""Bounded, pickle-free readers of globalchart._io against hostile files."""

import io
import struct
import zipfile
import zlib

import numpy as np
import pytest

from globalchart._io import check_image_header, load_npz_safe, read_text_bounded
from globalchart.errors import MosaicInputError


def test_text_within_limit_is_read_and_bom_dropped(tmp_path):
    p = tmp_path / "t.csv"
    p.write_bytes(b"\xef\xbb\xbfx,y\n1,2\n")
    assert read_text_bounded(p, max_bytes=11, what="CSV table") == "x,y\n1,2\n"


def test_text_over_limit_is_refused_with_the_limit_named(tmp_path):
    p = tmp_path / "big.geojson"
    p.write_bytes(b" " * 3 * 2**20)
    with pytest.raises(MosaicInputError, match=r"GeoJSON map .*big.geojson is 3.0 MiB, over the limit of 1.0 MiB"):
        read_text_bounded(p, max_bytes=2**20, what="GeoJSON map")


@pytest.mark.parametrize("case, message", [("binary", "not UTF-8 text"), ("missing", "does not exist"),
                                           ("folder", "not a regular file")])
def test_text_that_is_not_text_or_not_there(tmp_path, case, message):
    p = tmp_path / "x.csv"
    if case == "binary":
        p.write_bytes(b"ok\xff\xfe")
    elif case == "folder":
        p.mkdir()
    with pytest.raises(MosaicInputError, match=message):
        read_text_bounded(p, max_bytes=100)


def test_npz_round_trip(tmp_path):
    p = tmp_path / "cells.npz"
    np.savez(p, vertices=np.random.default_rng(0).random((5, 3)), offsets=np.array([0, 5]))
    out = load_npz_safe(p, max_bytes=10_000)
    assert sorted(out) == ["offsets", "vertices"] and out["vertices"].shape == (5, 3)


class Boom:
    """Unpickling this would create a file: the proof that loading ran code."""

    target = None

    def __reduce__(self):
        return (open, (str(self.target), "w"))


def test_npz_with_a_pickled_object_is_refused_without_running_it(tmp_path):
    Boom.target = tmp_path / "pwned"
    p = tmp_path / "evil.npz"
    np.savez(p, f=np.array([Boom()], dtype=object))  # np.savez pickles object arrays
    with pytest.raises(MosaicInputError, match="holds Python objects"):
        load_npz_safe(p, max_bytes=10_000)
    assert not Boom.target.exists()


def test_npz_zip_bomb_is_refused_before_unpacking(tmp_path):
    p = tmp_path / "bomb.npz"
    np.savez_compressed(p, f=np.zeros(2**22))  # 32 MiB of zeros in a few tens of KiB
    assert p.stat().st_size < 2**20
    with pytest.raises(MosaicInputError, match=r"unpacks to 32.0 MiB, over the limit of 1.0 MiB"):
        load_npz_safe(p, max_bytes=2**20)


def test_npz_header_announcing_more_than_it_holds(tmp_path):
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": (10**9,)})
    p = tmp_path / "liar.npz"
    with zipfile.ZipFile(p, "w") as zf:
        zf.writestr("f.npy", buf.getvalue() + b"\0" * 64)
    with pytest.raises(MosaicInputError, match=r"array 'f' announces 7629.4 MiB but holds"):
        load_npz_safe(p, max_bytes=10**6)


@pytest.mark.parametrize("content, message", [(b"not a zip at all", "not a readable .npz archive"),
                                              ("member", "which is not a .npy array")])
def test_npz_that_is_not_an_archive_of_arrays(tmp_path, content, message):
    p = tmp_path / "x.npz"
    if content == "member":
        with zipfile.ZipFile(p, "w") as zf:
            zf.writestr("../../etc/passwd", b"root")
    else:
        p.write_bytes(content)
    with pytest.raises(MosaicInputError, match=message):
        load_npz_safe(p, max_bytes=10_000)


def png_header_only(width, height) -> bytes:
    """A PNG announcing ``width × height`` with a few bytes of pixel data: a bomb's shape."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64))
            + chunk(b"IEND", b""))


def test_image_header_within_limit(tmp_path):
    from PIL import Image

    p = tmp_path / "ok.png"
    Image.fromarray(np.zeros((12, 34), np.uint8)).save(p)
    assert check_image_header(p, max_pixels=12 * 34) == (34, 12)


@pytest.mark.parametrize("size, message", [((20_000, 5_000), r"announces 20000 × 5000 = 100,000,000 pixels, "
                                                             r"over the limit of 1,000,000"),
                                           ((100_000, 100_000), "announces too many pixels")])
def test_decompression_bombs_are_refused_from_the_header(tmp_path, size, message):
    p = tmp_path / "bomb.png"
    p.write_bytes(png_header_only(*size))  # ~80 bytes: decoding would fail, only the header is read
    with pytest.raises(MosaicInputError, match=message):
        check_image_header(p, max_pixels=10**6)


def test_a_file_that_is_not_an_image(tmp_path):
    p = tmp_path / "photo.jpg"
    p.write_bytes(b"<html>not an image</html>")
    with pytest.raises(MosaicInputError, match="is not an image that can be read"):
        check_image_header(p, max_pixels=10**6)
