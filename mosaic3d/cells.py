"""The cells container: exact convex polytopes as flat arrays, and the ``.npz`` cells file.

A :class:`Cells` holds K convex cells. Cell ``i`` owns the vertices
``vertices[offsets[i]:offsets[i+1]]`` (cells never share vertex rows) and the
faces ``cell_face_offsets[i]:cell_face_offsets[i+1]``; face ``j`` is the loop
``faces[face_offsets[j]:face_offsets[j+1]]`` of vertex indices, ordered
counter-clockwise seen from outside (outward normal by the right-hand rule).
Inside a :class:`Cells` the face indices are *cell-local*; in the cells file
they index ``vertices`` directly (DESIGN.md, "Cells file").

Every face lies in one plane ``planes[face_plane[j]] = (nx, ny, nz, d)``
(``n · x = d``, orientation not implied); ``plane_boundary`` flags the planes
of the domain's boundary, so a cell is *interior* when none of its faces lies
on one (the paper's rule for the cut model).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from globalchart.errors import MosaicInputError, MosaicValueError

from ._geometry import fan_triangles, volumes_centroids
from ._index import offsets_from_counts, owner, ranges

__all__ = ["Cells", "concat_cells", "save_cells", "load_cells", "export_cells", "EXPORT_FORMATS"]

FORMAT_VERSION = 1
EXPORT_FORMATS = ("stl", "ply", "obj")
_REQUIRED = ("vertices", "offsets", "f", "v", "volume", "faces", "face_offsets", "cell_face_offsets")


@dataclass(frozen=True, eq=False)
class Cells:
    """K convex polytopes as flat arrays (see the module docstring for the layout).

    Examples
    --------
    >>> from mosaic3d.polytope import box
    >>> c = box()
    >>> c.n_cells, c.f.tolist(), c.v.tolist(), c.volume.tolist(), c.interior.tolist()
    (1, [6], [8], [1.0], [False])
    """

    vertices: np.ndarray
    offsets: np.ndarray
    faces: np.ndarray
    face_offsets: np.ndarray
    cell_face_offsets: np.ndarray
    face_plane: np.ndarray
    planes: np.ndarray
    plane_boundary: np.ndarray
    volume: np.ndarray
    realization: np.ndarray = field(default=None)

    def __post_init__(self):
        if self.realization is None:
            object.__setattr__(self, "realization", np.zeros(self.n_cells, dtype=np.int64))

    # -- counts ----------------------------------------------------------
    @property
    def n_cells(self) -> int:
        return int(self.offsets.size - 1)

    @property
    def f(self) -> np.ndarray:
        """Faces per cell, (K,) int64."""
        return np.diff(self.cell_face_offsets)

    @property
    def v(self) -> np.ndarray:
        """Vertices per cell, (K,) int64."""
        return np.diff(self.offsets)

    @cached_property
    def vertex_cell(self) -> np.ndarray:
        return owner(self.offsets)

    @cached_property
    def face_cell(self) -> np.ndarray:
        return owner(self.cell_face_offsets)

    @cached_property
    def face_boundary(self) -> np.ndarray:
        """(F,) bool: the face lies on the domain's boundary."""
        return self.plane_boundary[self.face_plane]

    @cached_property
    def interior(self) -> np.ndarray:
        """(K,) bool: no face of the cell lies on the domain's boundary."""
        hits = np.bincount(self.face_cell[self.face_boundary], minlength=self.n_cells)
        return hits == 0

    @cached_property
    def centroid(self) -> np.ndarray:
        """(K, 3) centre of mass of every cell (uniform density)."""
        return volumes_centroids(self.vertices, self.offsets, self.faces, self.face_offsets,
                                 self.cell_face_offsets)[1]

    @cached_property
    def global_faces(self) -> np.ndarray:
        """Face loops as indices into ``vertices`` (the cells-file convention)."""
        corner_cell = self.face_cell[owner(self.face_offsets)]
        return self.faces + self.offsets[:-1][corner_cell]

    # -- selection ---------------------------------------------------------
    def take(self, index) -> "Cells":
        """The cells ``index`` (int array or bool mask), in that order."""
        idx = np.asarray(index)
        if idx.dtype == bool:
            if idx.shape != (self.n_cells,):
                raise MosaicValueError(f"mask must have shape ({self.n_cells},); got {idx.shape}")
            idx = np.flatnonzero(idx)
        idx = idx.astype(np.int64, copy=False)
        nv, nf = self.v[idx], self.f[idx]
        vsel = ranges(self.offsets[idx], nv)
        fsel = ranges(self.cell_face_offsets[idx], nf)
        flen = np.diff(self.face_offsets)[fsel]
        csel = ranges(self.face_offsets[fsel], flen)
        return Cells(self.vertices[vsel], offsets_from_counts(nv), self.faces[csel],
                     offsets_from_counts(flen), offsets_from_counts(nf), self.face_plane[fsel],
                     self.planes, self.plane_boundary, self.volume[idx], self.realization[idx])

    def polytope(self, i: int) -> tuple[np.ndarray, list[np.ndarray]]:
        """Cell ``i`` as ``(vertices (v, 3), [face loop, ...])`` with local indices."""
        if not 0 <= i < self.n_cells:
            raise MosaicValueError(f"cell index must be in [0, {self.n_cells}); got {i}")
        verts = self.vertices[self.offsets[i]:self.offsets[i + 1]]
        loops = [self.faces[self.face_offsets[j]:self.face_offsets[j + 1]]
                 for j in range(self.cell_face_offsets[i], self.cell_face_offsets[i + 1])]
        return verts, loops

    def to_trimesh(self, i: int):
        """Cell ``i`` as a watertight :class:`trimesh.Trimesh` (faces fan-triangulated)."""
        import trimesh

        sub = self.take([i])
        tri, _ = fan_triangles(sub.face_offsets)
        return trimesh.Trimesh(sub.vertices, sub.faces[tri], process=False)

    def table(self) -> dict:
        """Per-cell columns (equal-length 1-D arrays, pandas-ready)."""
        c = self.centroid
        return {"f": self.f, "v": self.v, "volume": self.volume, "x": c[:, 0], "y": c[:, 1],
                "z": c[:, 2], "interior": self.interior, "realization": self.realization}

    def __repr__(self) -> str:
        return f"Cells({self.n_cells} cells, {int(self.interior.sum())} interior)"


def concat_cells(parts, *, shared_planes: bool = False) -> "Cells":
    """Join containers.

    Each part keeps its own plane table (plane indices are shifted), unless
    ``shared_planes``: then all parts index the first part's table.
    """
    parts = list(parts)
    if not parts:
        raise MosaicValueError("concat_cells needs at least one Cells")
    cat = np.concatenate
    if shared_planes:
        return Cells(cat([p.vertices for p in parts]), offsets_from_counts(cat([p.v for p in parts])),
                     cat([p.faces for p in parts]),
                     offsets_from_counts(cat([np.diff(p.face_offsets) for p in parts])),
                     offsets_from_counts(cat([p.f for p in parts])), cat([p.face_plane for p in parts]),
                     parts[0].planes, parts[0].plane_boundary, cat([p.volume for p in parts]),
                     cat([p.realization for p in parts]))
    shift = np.cumsum([0] + [p.planes.shape[0] for p in parts[:-1]])
    return Cells(cat([p.vertices for p in parts]), offsets_from_counts(cat([p.v for p in parts])),
                 cat([p.faces for p in parts]),
                 offsets_from_counts(cat([np.diff(p.face_offsets) for p in parts])),
                 offsets_from_counts(cat([p.f for p in parts])),
                 cat([p.face_plane + s for p, s in zip(parts, shift)]),
                 cat([p.planes for p in parts]), cat([p.plane_boundary for p in parts]),
                 cat([p.volume for p in parts]), cat([p.realization for p in parts]))


def save_cells(cells: Cells, path) -> Path:
    """Write ``cells`` to ``path`` (.npz) in the DESIGN.md format, atomically.

    Keys: ``vertices`` (M, 3), ``offsets`` (K+1,), ``f``, ``v`` (K,), ``volume`` (K,),
    ``faces`` (flat, indices into ``vertices``), ``face_offsets`` (F+1,),
    ``cell_face_offsets`` (K+1,), plus ``face_plane`` (F,), ``planes`` (P, 4),
    ``plane_boundary`` (P,), ``interior`` (K,), ``realization`` (K,), ``format_version``.
    """
    from globalchart._io import atomic_path

    path = Path(path)
    if path.suffix != ".npz":
        raise MosaicValueError(f"a cells file must end in .npz; got {path.name!r}")
    arrays = dict(vertices=cells.vertices, offsets=cells.offsets, f=cells.f, v=cells.v,
                  volume=cells.volume, faces=cells.global_faces, face_offsets=cells.face_offsets,
                  cell_face_offsets=cells.cell_face_offsets, face_plane=cells.face_plane,
                  planes=cells.planes, plane_boundary=cells.plane_boundary, interior=cells.interior,
                  realization=cells.realization, format_version=np.int64(FORMAT_VERSION))
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
    return path


def load_cells(path) -> Cells:
    """Read a cells file written by :func:`save_cells` (``allow_pickle=False``)."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError) as exc:
        raise MosaicInputError(f"cannot read cells file {path}: {exc}") from None
    missing = [k for k in _REQUIRED if k not in arrays]
    if missing:
        raise MosaicInputError(f"{path} is not a cells file: missing {', '.join(missing)}")
    off = arrays["offsets"].astype(np.int64)
    fo = arrays["face_offsets"].astype(np.int64)
    cfo = arrays["cell_face_offsets"].astype(np.int64)
    verts = arrays["vertices"].astype(np.float64)
    gfaces = arrays["faces"].astype(np.int64)
    k = off.size - 1
    if (verts.ndim != 2 or verts.shape[1] != 3 or off[-1] != len(verts) or cfo.size != k + 1
            or fo[-1] != gfaces.size or cfo[-1] != fo.size - 1 or arrays["volume"].shape != (k,)):
        raise MosaicInputError(f"{path}: inconsistent array sizes (not written by save_cells?)")
    corner_cell = owner(cfo)[owner(fo)]
    faces = gfaces - off[:-1][corner_cell]
    if faces.size and (faces.min() < 0 or (faces >= np.diff(off)[corner_cell]).any()):
        raise MosaicInputError(f"{path}: a face refers to a vertex of another cell")
    n_faces = fo.size - 1
    face_plane = arrays.get("face_plane", np.arange(n_faces)).astype(np.int64)
    planes = arrays.get("planes")
    if planes is None:  # a file from elsewhere: give every face its own plane
        planes = np.zeros((n_faces, 4))
    boundary = arrays.get("plane_boundary", np.zeros(len(planes), dtype=bool)).astype(bool)
    return Cells(verts, off, faces, fo, cfo, face_plane, planes.astype(np.float64), boundary,
                 arrays["volume"].astype(np.float64),
                 arrays.get("realization", np.zeros(k, dtype=np.int64)).astype(np.int64))


def export_cells(cells: Cells, out_dir, *, indices=None, fmt: str = "stl", prefix: str = "cell") -> list[Path]:
    """Write cells as mesh files ``out_dir/{prefix}_{i:06d}.{fmt}`` through trimesh.

    Parameters
    ----------
    cells : Cells
    out_dir : path-like
        Folder, made (parents too) when the first mesh is written.
    indices : array_like of int, optional
        Which cells (default all).
    fmt : {"stl", "ply", "obj"}
    """
    from globalchart._io import atomic_path, check_folder

    if fmt not in EXPORT_FORMATS:
        raise MosaicValueError(f"export format must be one of {EXPORT_FORMATS}; got {fmt!r}")
    out_dir = check_folder(out_dir, "export")
    idx = np.arange(cells.n_cells) if indices is None else np.asarray(indices, dtype=np.int64)
    written = []
    for i in idx.tolist():
        path = out_dir / f"{prefix}_{i:06d}.{fmt}"
        with atomic_path(path) as tmp:
            cells.to_trimesh(i).export(str(tmp), file_type=fmt)
        written.append(path)
    return written
