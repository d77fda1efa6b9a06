"""Atomic file output, and bounded, pickle-free reading of files that may be hostile.

Output: write to a temporary name beside the target, then rename, so a crash or
a bad input never leaves a half-written file where the user looks. Missing
folders on the way are made as the file is written (``mkdir -p``); a file
where a folder should be is refused with one line, before any work is done.

Input: :func:`read_text_bounded` (GeoJSON, CSV, JSON), :func:`load_npz_safe`
(``.npz`` cells files) and :func:`check_image_header` (photos) refuse, with one
line naming the limit, files larger than a limit, archives that unpack to more
than they may, pickled objects, and images whose header announces more pixels
than a limit, before any of it is decoded.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from .errors import MosaicInputError

__all__ = ["atomic_path", "atomic_write_text", "atomic_write_bytes", "check_writable", "check_picture", "check_folder",
           "check_distinct", "read_text_bounded", "load_npz_safe", "check_image_header"]


def check_writable(path) -> Path:
    """Fail early, with one line, when ``path`` could not be written; make nothing.

    The rule of every output (``--json``, ``--overlay``, ``--tables``, ``--cells`` ...): missing
    folders on the way are made when the file is written (:func:`atomic_path`), as ``mkdir -p``
    would; a path on the way that is a file, or the first existing folder not writable, is refused
    here, before any work is done.
    """
    path = Path(os.path.normpath(path))  # "a/missing/../b": b, as the user means it (mkdir would stop at "..")
    if path.is_dir():
        raise MosaicInputError(f"cannot write {path}: it is a folder")
    if path.exists() and not os.access(path, os.W_OK):  # a file made read-only is kept, not renamed over
        raise MosaicInputError(f"cannot write {path}: the file is read-only; remove it or name another")
    _check_folder_on_the_way(path.parent if str(path.parent) else Path("."), f"cannot write {path}")
    return path


#: Files a ``--tables`` folder receives (a file output of the same run must not be one of them).
TABLE_FILES = ("nodes.csv", "cells.csv", "network_nodes.csv")


def check_distinct(files=(), folders=(), inputs=()) -> None:
    """Refuse, in one line and before any work, outputs of one run that would overwrite each other or an input.

    ``files``: (option, path) pairs of file outputs; ``folders``: (option, path) or (option, path,
    names) triples of folder outputs, ``names`` the files (shell patterns) the folder receives
    (default :data:`TABLE_FILES`); ``inputs``: (option, path) pairs of the files the run reads, the
    option None for the positional input. None or "-" paths are skipped. Refused: two file outputs
    on one file, a file output that is an output folder or one of the files a folder output writes,
    and any output that is an input or would write over one. Paths are compared as the files they
    reach: through symbolic links, and hard links of an existing file count as the file.

    >>> check_distinct(files=[("--json", "a.json"), ("--overlay", "a.png")], folders=[("--tables", "t")])
    >>> check_distinct(files=[("--json", "x"), ("--overlay", "./x")])
    Traceback (most recent call last):
    ...
    globalchart.errors.MosaicInputError: --json and --overlay both name x: one would overwrite the other; give each its own file
    >>> check_distinct(files=[("--json", "field.csv")], inputs=[(None, "./field.csv")])
    Traceback (most recent call last):
    ...
    globalchart.errors.MosaicInputError: --json field.csv is the input itself: it would be overwritten; name another file
    """
    import fnmatch

    given = [(opt, p) for opt, p in inputs if p is not None and str(p) != "-"]
    seen: dict = {}
    for opt, p in files:
        if p is None or str(p) == "-":
            continue
        q = _reached(p)
        if q in seen:
            raise MosaicInputError(f"{seen[q][0]} and {opt} both name {os.path.normpath(str(p))}: one would "
                                   "overwrite the other; give each its own file")
        _check_not_input(opt, p, q, given)
        seen[q] = (opt, os.path.normpath(str(p)))
    for opt, d, *names in folders:
        if d is None or str(d) == "-":
            continue
        q = _reached(d)
        names = names[0] if names else TABLE_FILES
        _check_not_input(opt, d, q, given)
        for f, (fopt, shown) in seen.items():
            if f == q:
                raise MosaicInputError(f"{fopt} and {opt} both name {d} (a file and a folder); give each its own")
            if f.parent == q and any(fnmatch.fnmatch(f.name, n) for n in names):
                raise MosaicInputError(f"{fopt} {shown} is one of the files {opt} writes into {d}; name another file")
        for iopt, i in given:
            r = _reached(i)
            if r.parent == q and any(fnmatch.fnmatch(r.name, n) for n in names):
                raise MosaicInputError(f"{opt} {d} would write {r.name} over the input {_input_name(iopt, i)}; "
                                       "name another folder")


def _reached(path) -> Path:
    """The file ``path`` reaches: "a/missing/../b" as the user means it (as :func:`check_writable`), links followed."""
    return Path(os.path.realpath(os.path.normpath(str(path))))


def _input_name(opt, path) -> str:
    return f"{opt} {path}" if opt else str(path)


def _check_not_input(opt: str, out, reached: Path, inputs) -> None:
    """Refuse output ``out`` (``reached`` its :func:`_reached`) when it is one of ``inputs``."""
    for iopt, i in inputs:
        r = _reached(i)
        if r == reached or _same_existing_file(r, reached):
            what = f"the {iopt} input" if iopt else "the input itself"
            raise MosaicInputError(f"{opt} {os.path.normpath(str(out))} is {what}: it would be overwritten; name "
                                   "another file")


def _same_existing_file(a: Path, b: Path) -> bool:
    """Two paths of one existing file (a hard link); False when either is missing."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def check_folder(path, option: str) -> Path:
    """Fail early, with one line, when folder ``path`` could not be made or written; make nothing.

    An output folder is created only when something is written into it, so a run refused later
    leaves no empty folder behind.
    """
    if str(path) == "-":
        raise MosaicInputError(f"{option} names a folder; '-' (standard output) is for --json only")
    path = Path(os.path.normpath(path))
    if path.exists() and not path.is_dir():
        raise MosaicInputError(f"cannot write {option} {path}: it is a file, not a folder")
    _check_folder_on_the_way(path, f"cannot {'write into' if path.is_dir() else 'create'} {option} folder {path}")
    return path


def _check_folder_on_the_way(folder: Path, lead: str) -> None:
    """``folder``, or its nearest existing ancestor, is a writable folder (missing ones can be made)."""
    base = folder
    while not os.path.lexists(base) and base.parent != base:
        base = base.parent
    if not base.is_dir():
        what = "a broken link" if base.is_symlink() and not base.exists() else "a file"
        raise MosaicInputError(f"{lead}: {base} is {what}, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise MosaicInputError(f"{lead}: folder {base} is not writable")


def _make_folders(folder: Path) -> list[Path]:
    """Make ``folder`` and its missing parents; the ones made, outermost first."""
    made = []
    base = folder
    while not os.path.lexists(base) and base.parent != base:
        made.append(base)
        base = base.parent
    folder.mkdir(parents=True, exist_ok=True)
    return made[::-1]


#: picture formats every plotted overlay and chart can be saved in (matplotlib's raster and vector ones)
PICTURE_SUFFIXES = (".png", ".jpg", ".jpeg", ".svg", ".pdf")


def check_picture(path, option: str = "--overlay", suffixes=PICTURE_SUFFIXES) -> Path:
    """:func:`check_writable`, and the suffix one of ``suffixes``: one line before any work is done."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise MosaicInputError(f"{option} must end in {', '.join(suffixes[:-1])} or {suffixes[-1]}; got {str(path)!r}")
    return check_writable(path)


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    Missing folders on the way to ``path`` are made first (and removed again if the write fails);
    a file on the way is refused (:func:`check_writable`). The temporary name keeps the suffix,
    so writers that pick a format by suffix (matplotlib, OpenCV, trimesh) still work.
    """
    path = check_writable(path)
    made = _make_folders(path.parent) if str(path.parent) else []   # missing folders: made, as mkdir -p
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent or ".")
    except BaseException:
        _remove_empty(made)
        raise
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp makes the file private (0600); the result should get the mode any new file of the
        # user's gets (or keep the one of the file it replaces), so collaborators can read reports
        os.chmod(tmp, _mode_for(path))
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        _remove_empty(made)   # a failed write leaves no folder it made behind
        raise


def _remove_empty(folders: list[Path]) -> None:
    for d in reversed(folders):
        with contextlib.suppress(OSError):   # not empty: another output went there meanwhile
            d.rmdir()


def _mode_for(path: Path) -> int:
    """Permission bits for a file written at ``path``: those of the file it replaces, else 0666 less the umask."""
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask


def atomic_write_bytes(path, data: bytes) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())


def atomic_write_text(path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def _existing_file(path, what: str) -> Path:
    path = Path(path)
    if not path.exists():
        raise MosaicInputError(f"{what} {path} does not exist")
    if not path.is_file():
        raise MosaicInputError(f"{what} {path} is not a regular file")
    return path


def _mib(n: int) -> str:
    return f"{n / 2**20:.1f} MiB" if n >= 2**20 else f"{n} bytes"


#: Limits of what a reader loads (bytes); every message names the limit it hit.
MAX_TABLE_BYTES = 256 * 2**20   # CSV tables, GeoJSON, report JSON
MAX_MESH_BYTES = 1024 * 2**20   # STL / OBJ / PLY meshes


def read_text_bounded(path, *, max_bytes: int, what: str = "input file") -> str:
    """The UTF-8 text of ``path``, refusing files over ``max_bytes`` before reading them.

    At most ``max_bytes + 1`` bytes are ever read, so a file that grows while it is
    read (or lies about its size) is refused too. A leading byte-order mark is dropped.

    Examples
    --------
    >>> import tempfile, os
    >>> fd, name = tempfile.mkstemp(suffix=".csv"); os.close(fd)
    >>> _ = Path(name).write_text("a,b\\n1,2\\n")
    >>> read_text_bounded(name, max_bytes=100, what="CSV table").splitlines()
    ['a,b', '1,2']
    >>> read_text_bounded(name, max_bytes=4, what="CSV table")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    globalchart.errors.MosaicInputError: CSV table ... is 8 bytes, over the limit of 4 bytes; ...
    """
    path = _existing_file(path, what)
    limit = (f"over the limit of {_mib(max_bytes)}; raise the limit if the file is genuine, "
             "or pass a smaller file")
    size = path.stat().st_size
    if size > max_bytes:
        raise MosaicInputError(f"{what} {path} is {_mib(size)}, {limit}")
    with open(path, "rb") as fh:
        raw = fh.read(max_bytes + 1)
    if len(raw) > max_bytes:
        raise MosaicInputError(f"{what} {path} grew past {_mib(max_bytes)} while being read, {limit}")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MosaicInputError(f"{what} {path} is not UTF-8 text (bad byte at offset {exc.start})") from None


def load_npz_safe(path, *, max_bytes: int, what: str = ".npz file") -> dict:
    """The arrays of an ``.npz`` archive, checked before anything is unpacked.

    Refuses an archive over ``max_bytes`` on disk or unpacking to more than
    ``max_bytes`` (zip bombs), members that are not ``.npy`` arrays, object arrays
    (``allow_pickle=False``: loading never runs code), and array headers that
    announce more data than the member holds. Returns ``{name: ndarray}``.

    Examples
    --------
    >>> import tempfile, os, numpy as np
    >>> fd, name = tempfile.mkstemp(suffix=".npz"); os.close(fd)
    >>> np.savez(name, f=np.arange(3))
    >>> load_npz_safe(name, max_bytes=10_000)
    {'f': array([0, 1, 2])}
    """
    import zipfile

    import numpy as np

    path = _existing_file(path, what)
    size = path.stat().st_size
    if size > max_bytes:
        raise MosaicInputError(f"{what} {path} is {_mib(size)}, over the limit of {_mib(max_bytes)}")
    fmt = np.lib.format
    out = {}
    try:
        with zipfile.ZipFile(path) as zf:
            infos = zf.infolist()
            total = sum(i.file_size for i in infos)
            if total > max_bytes:
                raise MosaicInputError(f"{what} {path} unpacks to {_mib(total)}, over the limit of "
                                       f"{_mib(max_bytes)}")
            for info in infos:
                if not info.filename.endswith(".npy"):
                    raise MosaicInputError(f"{what} {path} holds {info.filename!r}, which is not a .npy array")
                with zf.open(info) as fh:
                    version = fmt.read_magic(fh)
                    reader = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
                    shape, _, dtype = reader(fh)
                    if dtype.hasobject:
                        raise MosaicInputError(f"{what} {path}: array {info.filename[:-4]!r} holds Python "
                                               "objects, which are refused (they would need pickle)")
                    nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize if shape else dtype.itemsize
                    if nbytes > info.file_size:
                        raise MosaicInputError(f"{what} {path}: array {info.filename[:-4]!r} announces "
                                               f"{_mib(nbytes)} but holds {_mib(info.file_size)}")
                with zf.open(info) as fh:
                    out[info.filename[:-4]] = fmt.read_array(fh, allow_pickle=False)
    except MosaicInputError:
        raise
    except (zipfile.BadZipFile, zipfile.LargeZipFile, ValueError, EOFError, OSError, NotImplementedError) as exc:
        raise MosaicInputError(f"{what} {path} is not a readable .npz archive: "
                               f"{' '.join(str(exc).split()) or type(exc).__name__}") from None
    return out


def check_image_header(path, *, max_pixels: int, what: str = "image") -> tuple[int, int]:
    """``(width, height)`` from an image's header, refusing more than ``max_pixels`` before decoding.

    Only the header is read (Pillow opens lazily), so a decompression bomb, a small
    file announcing a huge image, costs nothing. Raises :class:`MosaicInputError`
    for files Pillow cannot identify.

    Examples
    --------
    >>> import tempfile, os, numpy as np
    >>> from PIL import Image
    >>> fd, name = tempfile.mkstemp(suffix=".png"); os.close(fd)
    >>> Image.fromarray(np.zeros((30, 40), np.uint8)).save(name)
    >>> check_image_header(name, max_pixels=10_000)
    (40, 30)
    >>> check_image_header(name, max_pixels=1000)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    globalchart.errors.MosaicInputError: image ... announces 40 × 30 = 1,200 pixels, over the limit of 1,000; ...
    """
    import warnings

    from PIL import Image, UnidentifiedImageError

    path = _existing_file(path, what)
    try:
        with warnings.catch_warnings():
            # Pillow's own bomb guard warns or raises at a fixed size; ours is the limit here.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                width, height = im.size
    except Image.DecompressionBombError as exc:
        raise MosaicInputError(f"{what} {path} announces too many pixels ({exc}); refused before decoding") from None
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        raise MosaicInputError(f"{what} {path} is not an image that can be read "
                               f"({' '.join(str(exc).split()) or type(exc).__name__})") from None
    pixels = int(width) * int(height)
    if pixels > max_pixels:
        raise MosaicInputError(f"{what} {path} announces {width} × {height} = {pixels:,} pixels, over the limit "
                               f"of {max_pixels:,}; refused before decoding (raise the limit if it is genuine)")
    return int(width), int(height)
