"""Read fragments from files: meshes (STL, OBJ, PLY, OFF, GLB via trimesh), cells files, vertex CSVs.

Every reader returns a :class:`FragmentSet`: one point array per fragment, a name
per fragment (``file``, ``file body 2``, ``file cell 7``, ``file fragment A``)
used in every message, and for meshes how much volume the convex hull adds (a
scanned fragment that is not convex is replaced by its hull).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from globalchart.errors import MosaicInputError

__all__ = ["FragmentSet", "read_fragments", "read_mesh", "read_cells_file", "read_vertex_csv",
           "MESH_SUFFIXES"]

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".glb", ".gltf")
#: a stored coordinate is exact to half a quantum; two triangles of one face then disagree by up to a few
#: quanta (rounded vertices, products in the plane equation), so faces merge within this many quanta
QUANTA = 20.0
#: ... but a fragment whose coordinates are rounded to more than this share of its size (QUANTA quanta)
#: has no measurable faces: float32 at map coordinates (a 10 m boulder at UTM is stored 0.5 m apart)
MAX_QUANTUM_TOL = 0.1
_ID_COLUMNS = ("fragment", "id", "body", "cell")


@dataclass
class FragmentSet:
    points: list = field(default_factory=list)
    names: list = field(default_factory=list)
    hull_excess: list = field(default_factory=list)  # (hull volume − mesh volume) / mesh volume
    # False for model cells: a sliver too thin for a hull is skipped (and counted), not refused
    strict: list = field(default_factory=list)
    # the coordinates' quantum as stored (float32 meshes, decimals of text files; 0: float64)
    quantum: list = field(default_factory=list)
    # what reading the files left out, one line each (cavities)
    notes: list = field(default_factory=list)

    def extend(self, other: "FragmentSet") -> None:
        self.notes += other.notes
        self.points += other.points
        self.names += other.names
        self.hull_excess += other.hull_excess
        self.strict += other.strict or [True] * len(other.points)
        self.quantum += other.quantum or [0.0] * len(other.points)

    def tolerances(self, tol=None) -> np.ndarray:
        """The coplanarity tolerance of each fragment: ``tol`` when given, else the default raised to
        what the file's own precision needs (:data:`QUANTA` quanta of its coordinates over its size)."""
        from ._desc_tol import COPLANAR

        k = len(self.points)
        if tol is not None:
            return np.full(k, float(tol))
        quantum = np.asarray(self.quantum or [0.0] * k, float)
        size = np.array([float(np.linalg.norm(np.ptp(np.asarray(p, float).reshape(-1, 3), axis=0))) if len(p)
                         else 0.0 for p in self.points])
        with np.errstate(divide="ignore", invalid="ignore"):
            need = np.where(size > 0, QUANTA * quantum / size, 0.0)
        coarse = np.flatnonzero(need > MAX_QUANTUM_TOL)
        if coarse.size:
            i = int(coarse[0])
            raise MosaicInputError(
                f"{self.names[i]}: its coordinates are stored {quantum[i]:.3g} apart (float32 at magnitude "
                f"{float(np.max(np.abs(self.points[i]))):.3g}, or few decimals), {100 * quantum[i] / size[i]:.2g}% "
                f"of its size {size[i]:.3g}: too coarse to tell its faces apart; export it about a local origin "
                "or in double precision (or pass --tol to accept the rounding)")
        return np.maximum(COPLANAR, need)

    def polyhedra(self, *, tol=None, progress=None):
        """Hulls of all fragments: (Polyhedra, names kept, hull_excess kept, number skipped).

        ``tol``: the coplanarity tolerance; None (default) for :meth:`tolerances`' choice per
        fragment. A degenerate mesh or CSV body raises :class:`MosaicInputError` naming it; a
        degenerate model cell (a sliver) is skipped.
        """
        from .polyhedra import from_points

        strict = self.strict or [True] * len(self.points)
        tols = self.tolerances(tol)
        polys, kept = from_points(self.points, names=self.names, tol=tols, on_degenerate="skip",
                                  progress=progress)
        for i in np.flatnonzero(~kept):
            if strict[i]:
                from_points([self.points[i]], names=[self.names[i]], tol=tols[i])  # raises, naming it
        names = [n for n, k in zip(self.names, kept) if k]
        excess = [e for e, k in zip(self.hull_excess, kept) if k]
        return polys, names, excess, int((~kept).sum())


def read_fragments(path) -> FragmentSet:
    """Fragments of one file, by its suffix (.npz cells file, .csv vertices, else a mesh)."""
    path = Path(path)
    if path.is_dir():
        raise MosaicInputError(f"{path} is a folder; give the files in it (e.g. {path}/*.stl)")
    if not path.is_file():
        raise MosaicInputError(f"cannot read {path}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".npz":
        return read_cells_file(path)
    if suffix == ".csv":
        return read_vertex_csv(path)
    if suffix in MESH_SUFFIXES:
        return read_mesh(path)
    raise MosaicInputError(f"{path}: unknown file type {suffix!r}; give a mesh "
                           f"({', '.join(MESH_SUFFIXES)}), a cells file (.npz) or a vertex CSV (.csv)")


def read_mesh(path) -> FragmentSet:
    """Every connected body of a mesh file is a fragment; it must be closed (watertight)."""
    import trimesh

    from globalchart._io import MAX_MESH_BYTES

    path = Path(path)
    if path.is_file() and path.stat().st_size > MAX_MESH_BYTES:
        raise MosaicInputError(f"mesh {path} is {path.stat().st_size / 2**20:.0f} MiB, over the limit of "
                               f"{MAX_MESH_BYTES // 2**20} MiB; split it into smaller files")
    _check_binary_stl(path)
    try:
        loaded = trimesh.load(str(path), process=False)
    except ImportError:  # trimesh reached for an optional decoder: what it read was no mesh it knows
        raise MosaicInputError(f"cannot read mesh {path}: the file is damaged or truncated") from None
    except Exception as exc:  # trimesh raises many kinds for a broken file
        raise MosaicInputError(f"cannot read mesh {path}: {exc} (damaged or truncated?)") from None
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump()] if loaded.geometry else []
    else:
        meshes = [loaded]
    meshes = [m for m in meshes if isinstance(m, trimesh.Trimesh)]
    if not meshes or all(len(m.faces) == 0 for m in meshes):
        raise MosaicInputError(f"{path}: the mesh holds no triangles (empty or truncated)")
    out = FragmentSet()
    bodies = []
    for m in meshes:
        if not np.isfinite(m.vertices).all():
            raise MosaicInputError(f"{path}: the mesh has NaN or infinite vertex coordinates")
        m = trimesh.Trimesh(m.vertices, m.faces, process=True)  # merges duplicate vertices
        bodies += _bodies(np.asarray(m.vertices, float), np.asarray(m.faces)) if len(m.faces) else []
    if not bodies:
        raise MosaicInputError(f"{path}: the mesh is empty (no triangles)")
    many = len(bodies) > 1
    cavity = _cavities(bodies) if many else set()
    if cavity:
        one = len(cavity) == 1
        out.notes.append(f"{path.name}: {len(cavity)} bod{'y' if one else 'ies'} "
                         f"({', '.join(str(i) for i in sorted(cavity))}) {'lies' if one else 'lie'} inside "
                         "another body of the mesh (a cavity's inner shell, as CT scans give): left out, "
                         "not counted as fragments")
    for i, body in enumerate(bodies):
        if i in cavity:
            continue
        name = f"{path.name} body {i}" if many else path.name
        verts, faces = body
        if not _closed(faces):
            if _edge_uses(faces).max(initial=0) > 2:
                raise MosaicInputError(f"{name} is not one closed surface: edges shared by more than two "
                                       "triangles (bodies touching along a face or an edge); give touching "
                                       "fragments as separate meshes or files")
            raise MosaicInputError(f"{name} is an open surface (not watertight); close the scan's holes "
                                   "or give its vertices as a CSV to use their convex hull")
        pts = verts[np.unique(faces)]
        # volumes about the body's own centre: about the origin, map coordinates (UTM, 5e6 m) cancel
        # away the digits of a metre-sized fragment's volume
        centre = pts.mean(axis=0)
        vol = abs(_mesh_volume(verts - centre, faces))
        excess = 0.0
        if vol > 0:
            try:
                from scipy.spatial import ConvexHull, QhullError

                excess = max(ConvexHull(pts - centre).volume - vol, 0.0) / vol
            except (QhullError, ValueError):
                excess = 0.0  # degenerate: from_points names it
        out.points.append(pts)
        out.names.append(name)
        out.hull_excess.append(excess)
        out.quantum.append(coordinate_quantum(pts))
    return out


def coordinate_quantum(pts) -> float:
    """The spacing the coordinates were stored at: float32's (STL, most PLY and GLB files) or the
    last decimal written (OBJ, OFF, CSV files of measured values), 0 when nothing was rounded.

    Values with at most two decimals (a unit cube, 0.25, hand-typed corners) are taken as exact, not
    as rounded; so are three decimals that are all eighths (0.125); other three-decimal values are
    millimetres of metres (photogrammetry's usual export), rounded to 1e-3.

    >>> coordinate_quantum(np.float32([[0.1, 0.2, 0.3]]).astype(float)) > 0
    True
    >>> coordinate_quantum(np.array([[0.123457, 1.5, 2.0]]))
    1e-06
    >>> coordinate_quantum(np.array([[0.125, 1.0, 0.0]])), coordinate_quantum(np.array([[np.pi, np.e, 0.3]]))
    (0.0, 0.0)
    >>> coordinate_quantum(np.array([[0.464, -0.39, 0.213]]))
    0.001
    """
    p = np.asarray(pts, dtype=float)
    if p.size == 0:
        return 0.0
    ulp = 4 * np.spacing(np.abs(p))
    decimals = next((d for d in range(13) if np.all(np.abs(np.round(p, d) - p) <= ulp)), None)
    if decimals is not None and decimals <= 2:
        return 0.0
    if decimals == 3:
        eighths = np.all(np.abs(np.round(p * 8) - p * 8) <= 8 * ulp)
        return 0.0 if eighths else 1e-3
    if np.array_equal(p.astype(np.float32).astype(float), p):
        return float(np.max(np.abs(p))) * float(np.finfo(np.float32).eps)
    return 10.0 ** -decimals if decimals is not None else 0.0


def _check_binary_stl(path: Path) -> None:
    """A binary STL is 84 bytes of header and count, then 50 bytes a triangle: a shorter file is cut."""
    if path.suffix.lower() != ".stl":
        return
    with open(path, "rb") as fh:
        head = fh.read(84)
    start = path.read_bytes()[:512]
    if head[:5].lower() == b"solid" and all(32 <= c < 127 or c in b"\t\r\n" for c in start):
        return  # ASCII STL (a binary header may start with "solid" too, but not be text throughout)
    size = path.stat().st_size
    if size < 84:
        raise MosaicInputError(f"{path}: a binary STL needs 84 bytes of header, the file has {size}: truncated")
    count = int.from_bytes(head[80:84], "little")
    if size < 84 + 50 * count:
        raise MosaicInputError(f"{path}: the header announces {count} triangles ({84 + 50 * count} bytes), the "
                               f"file has {size} bytes: truncated")


def _bodies(verts, faces) -> list:
    """Connected pieces of a triangle mesh, as (vertices, faces) pairs (faces index ``verts``)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]]])
    g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(len(verts), len(verts)))
    _, comp = connected_components(g, directed=False)
    fcomp = comp[faces[:, 0]]
    return [(verts, faces[fcomp == c]) for c in np.unique(fcomp)]


def _cavities(bodies) -> set:
    """Bodies lying inside another body's convex hull: inner shells of cavities, not fragments."""
    from scipy.spatial import ConvexHull, QhullError

    pts = [v[np.unique(f)] for v, f in bodies]
    hulls = []
    for p in pts:
        try:
            hulls.append(ConvexHull(p - p.mean(axis=0)))
        except (QhullError, ValueError):
            hulls.append(None)
    inside = set()
    for i, p in enumerate(pts):
        for j, h in enumerate(hulls):
            if i == j or h is None or j in inside:
                continue
            q = p - pts[j].mean(axis=0)
            size = float(np.linalg.norm(np.ptp(pts[j], axis=0)))
            if np.all(q @ h.equations[:, :3].T + h.equations[:, 3] < -1e-9 * size):
                inside.add(i)
                break
    return inside


def _mesh_volume(verts, faces) -> float:
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _edge_uses(faces) -> np.ndarray:
    """How many triangles use each distinct edge."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0, return_counts=True)[1]


def _closed(faces) -> bool:
    """Every edge of the triangles shared by exactly two of them (a closed surface)."""
    if len(faces) < 4:
        return False
    return bool((_edge_uses(faces) == 2).all())


def read_cells_file(path) -> FragmentSet:
    """A cells file (DESIGN.md): ``vertices`` (M, 3) and ``offsets`` (K + 1) suffice."""
    import zipfile

    path = Path(path)
    if path.is_file() and not zipfile.is_zipfile(path):  # numpy would read it as a pickle and say so
        raise MosaicInputError(f"{path} is not a cells file: not a .npz (zip) archive")
    try:
        with np.load(path, allow_pickle=False) as data:
            if "vertices" not in data.files or "offsets" not in data.files:
                raise MosaicInputError(f"{path} is not a cells file: it needs 'vertices' and 'offsets' "
                                       f"arrays; it has {', '.join(data.files) or 'none'}")
            verts = np.asarray(data["vertices"])
            off = np.asarray(data["offsets"])
    except MosaicInputError:
        raise
    except (OSError, ValueError, EOFError) as exc:
        raise MosaicInputError(f"cannot read cells file {path}: {exc}") from None
    if verts.ndim != 2 or verts.shape[1] != 3 or not np.issubdtype(verts.dtype, np.number):
        raise MosaicInputError(f"{path}: 'vertices' must be an (M, 3) numeric array; got shape {verts.shape}")
    if off.ndim == 1 and off.size == 1 and np.issubdtype(off.dtype, np.integer) and off[0] == 0 == len(verts):
        raise MosaicInputError(f"{path} holds no cells (a run that kept none)")
    if off.ndim != 1 or off.size < 2 or not np.issubdtype(off.dtype, np.integer):
        raise MosaicInputError(f"{path}: 'offsets' must be a 1-D integer array of K + 1 ≥ 2 entries")
    if off[0] != 0 or off[-1] != len(verts) or (np.diff(off) < 0).any():
        raise MosaicInputError(f"{path}: 'offsets' must rise from 0 to the number of vertices ({len(verts)})")
    verts = verts.astype(float)
    bad = np.flatnonzero(~np.isfinite(verts).all(axis=1))
    if bad.size:
        cells = np.unique(np.searchsorted(off, bad, side="right") - 1)
        raise MosaicInputError(f"{path}: cell {cells[0]} has NaN or infinite vertex coordinates"
                               + (f" (and {cells.size - 1} more cells)" if cells.size > 1 else ""))
    out = FragmentSet()
    for i in range(off.size - 1):
        out.points.append(verts[off[i]:off[i + 1]])
        out.names.append(f"{path.name} cell {i}")
        out.hull_excess.append(0.0)
        out.strict.append(False)
    return out


def read_vertex_csv(path) -> FragmentSet:
    """A CSV with a header ``x,y,z`` and optionally a fragment id column (fragment/id/body/cell)."""
    import io

    from globalchart._io import MAX_TABLE_BYTES, read_text_bounded

    path = Path(path)
    text = read_text_bounded(path, max_bytes=MAX_TABLE_BYTES, what="vertex CSV")
    reader = csv.reader(io.StringIO(text, newline=""))
    rows, lines = [], []                      # the physical line of each row, blank lines left out
    for r in reader:
        if any(c.strip() for c in r):
            rows.append(r)
            lines.append(reader.line_num)
    if not rows:
        raise MosaicInputError(f"{path}: the CSV is empty; expected a header x,y,z[,fragment]")
    header = [h.strip().lower() for h in rows[0]]
    missing = [c for c in ("x", "y", "z") if c not in header]
    if missing:
        sep = " (the file seems to separate its columns with ';': use ',')" if ";" in ",".join(header) else ""
        raise MosaicInputError(f"{path}: the header must name columns x, y, z (and optionally "
                               f"{'/'.join(_ID_COLUMNS)}); got {','.join(header)}{sep}")
    idcol = next((header.index(c) for c in _ID_COLUMNS if c in header), None)
    unknown = [h for h in header if h not in ("x", "y", "z") + _ID_COLUMNS]
    if unknown:
        raise MosaicInputError(f"{path}: unknown column {unknown[0]!r}; expected x, y, z and "
                               f"optionally one of {', '.join(_ID_COLUMNS)}")
    cols = [header.index(c) for c in ("x", "y", "z")]
    ids, pts = [], []
    for lineno, row in zip(lines[1:], rows[1:]):
        if len(row) < len(header):
            raise MosaicInputError(f"{path} row {lineno}: expected {len(header)} values, got {len(row)}")
        try:
            xyz = [float(row[c]) for c in cols]
        except ValueError:
            raise MosaicInputError(f"{path} row {lineno}: x, y, z must be numbers; got "
                                   f"{', '.join(row[c] for c in cols)}") from None
        if not np.isfinite(xyz).all():
            raise MosaicInputError(f"{path} row {lineno}: NaN or infinite coordinate")
        pts.append(xyz)
        ids.append(row[idcol].strip() if idcol is not None else "")
    if not pts:
        raise MosaicInputError(f"{path}: no vertex rows after the header")
    pts = np.asarray(pts)
    ids = np.asarray(ids)
    out = FragmentSet()
    order = list(dict.fromkeys(ids.tolist()))
    for fid in order:
        out.points.append(pts[ids == fid])
        out.names.append(f"{path.name} fragment {fid}" if idcol is not None else path.name)
        out.hull_excess.append(0.0)
    return out
