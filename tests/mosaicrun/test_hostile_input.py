"""A corpus of hostile files: each is refused with one line and exit 2, and nothing is written."""

import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from mosaicrun.cli import main


def _png_announcing(path, width, height):
    """A small valid PNG whose header is rewritten to announce width × height (a decompression bomb)."""
    Image.fromarray(np.zeros((8, 8), np.uint8)).save(path)
    data = bytearray(path.read_bytes())
    ihdr = data[12:29]                                   # b"IHDR" + 13 bytes of header fields
    ihdr[4:12] = struct.pack(">II", width, height)
    data[12:29] = ihdr
    data[29:33] = struct.pack(">I", zlib.crc32(bytes(ihdr)) & 0xFFFFFFFF)
    path.write_bytes(bytes(data))


def _corpus(d):
    _png_announcing(d / "bomb.png", 200_000, 200_000)
    good = d / "good.png"
    Image.fromarray((np.random.default_rng(0).random((64, 64)) * 255).astype(np.uint8)).save(good)
    (d / "truncated.png").write_bytes(good.read_bytes()[:100])
    np.savez(d / "evil.npz", vertices=np.array([{"run": "code"}], dtype=object), offsets=np.array([0, 1]))
    (d / "garbage.stl").write_bytes(b"solid x\nfacet normal 0 0 nan\nendsolid")
    (d / "field.csv").write_text("m,f,v\n1.0,6,8\n-2.0,6,8\n")
    (d / "unknown.csv").write_text("m,colour\n1,red\n")
    (d / "plates.dig.txt").write_text("AA\n0,0\n10,0\n0,200\n*** end of line segment ***\n")
    (d / "nan.geojson").write_text('{"type": "FeatureCollection", "features": [{"type": "Feature", '
                                   '"geometry": {"type": "LineString", "coordinates": [[0, 0], [NaN, 1]]}}]}')
    (d / "big.geojson").write_text('{"type": "FeatureCollection", "features": []}' + " " * 4096)
    (d / "report.json").write_text('{"kind": "planar", "n_mean": 3}' + " " * 4096)


CASES = [
    (["analyze", "bomb.png"], "pixels"),
    (["analyze", "truncated.png"], "truncated.png"),
    (["descriptors", "--cells", "evil.npz"], "evil.npz"),
    (["descriptors", "garbage.stl"], "garbage.stl"),
    (["fit", "field.csv"], "field.csv"),
    (["fit", "unknown.csv"], "colour"),
    (["sphere", "plates.dig.txt"], "plates.dig.txt"),
    (["analyze", "nan.geojson"], "nan.geojson"),
]


@pytest.mark.parametrize("argv,match", CASES, ids=lambda c: c if isinstance(c, str) else c[-1])
def test_refused_with_one_line(tmp_path, monkeypatch, capsys, argv, match):
    _corpus(tmp_path)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    before = sorted(p.name for p in tmp_path.iterdir())
    code = main(argv + ["--json", str(out / "r.json")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and match in err and "Traceback" not in err, err
    assert list(out.iterdir()) == [] and sorted(p.name for p in tmp_path.iterdir()) == before


def test_size_limits_are_named(tmp_path, monkeypatch, capsys):
    _corpus(tmp_path)
    import globalchart._io as gio
    import mosaic2d._vector_io as vio

    monkeypatch.setattr(vio, "MAX_BYTES", 1024)
    assert main(["analyze", str(tmp_path / "big.geojson")]) == 2
    assert "limit" in capsys.readouterr().err
    monkeypatch.setattr(gio, "MAX_TABLE_BYTES", 1024)
    assert main(["chart", str(tmp_path / "report.json"), "--out", str(tmp_path / "c.png")]) == 2
    assert "limit" in capsys.readouterr().err and not (tmp_path / "c.png").exists()
