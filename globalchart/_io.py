"""Atomic file output: write to a temporary name beside the target, then rename.

A crash or a bad input never leaves a half-written file where the user looks.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from .errors import MosaicInputError

__all__ = ["atomic_path", "atomic_write_text", "atomic_write_bytes", "check_writable"]


def check_writable(path) -> Path:
    """Fail early, with one line, when ``path`` cannot be written (its folder missing or read-only)."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise MosaicInputError(f"cannot write {path}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise MosaicInputError(f"cannot write {path}: folder {parent} is not writable")
    if path.is_dir():
        raise MosaicInputError(f"cannot write {path}: it is a folder")
    return path


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    The temporary name keeps the suffix, so writers that pick a format by
    suffix (matplotlib, OpenCV, trimesh) still work.
    """
    path = check_writable(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent or ".")
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path, data: bytes) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())


def atomic_write_text(path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))
