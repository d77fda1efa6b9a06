"""Volume, centroid and triangulation kernels over all cells at once (private)."""

from __future__ import annotations

import numpy as np

from ._index import owner


def fan_triangles(face_offsets) -> tuple[np.ndarray, np.ndarray]:
    """Fan triangulation of every face loop.

    Returns ``(tri, tri_face)``: ``tri`` (T, 3) positions into the flat corner
    array (corner 0, k, k + 1 of each face), ``tri_face`` (T,) the face of each.

    >>> tri, face = fan_triangles(np.array([0, 4, 7]))
    >>> tri.tolist(), face.tolist()
    ([[0, 1, 2], [0, 2, 3], [4, 5, 6]], [0, 0, 1])
    """
    face_offsets = np.asarray(face_offsets, dtype=np.int64)
    lengths = np.diff(face_offsets)
    n_tri = np.maximum(lengths - 2, 0)
    tri_face = np.repeat(np.arange(lengths.size, dtype=np.int64), n_tri)
    first = face_offsets[:-1][tri_face]
    # k-th triangle of its face: k = position in the repeat run
    run_start = np.repeat(np.cumsum(n_tri) - n_tri, n_tri)
    k = np.arange(tri_face.size, dtype=np.int64) - run_start
    tri = np.stack([first, first + k + 1, first + k + 2], axis=1)
    return tri, tri_face


def volumes_centroids(vertices, offsets, faces, face_offsets, cell_face_offsets):
    """Volume (K,) and centroid (K, 3) of every cell from its outward-oriented face loops.

    Faces hold cell-local vertex indices. Each face fan is coned to the cell's
    first vertex (not the origin), so the cancellation error scales with the
    cell, not with its distance from the origin.
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    offsets = np.asarray(offsets, dtype=np.int64)
    n_cells = offsets.size - 1
    face_cell = owner(cell_face_offsets)
    tri, tri_face = fan_triangles(face_offsets)
    cell = face_cell[tri_face]
    base = offsets[:-1][cell]
    ref = vertices[offsets[:-1]]                       # (K, 3) apex of every cone
    r = ref[cell]
    a = vertices[base + faces[tri[:, 0]]] - r
    b = vertices[base + faces[tri[:, 1]]] - r
    c = vertices[base + faces[tri[:, 2]]] - r
    six_v = np.einsum("ij,ij->i", a, np.cross(b, c))
    vol = np.bincount(cell, weights=six_v, minlength=n_cells) / 6.0
    # centroid of each tetrahedron (r, a, b, c) is r + (a + b + c) / 4
    moment = (a + b + c) * (six_v / 24.0)[:, None]
    cen = np.stack([np.bincount(cell, weights=moment[:, j], minlength=n_cells) for j in range(3)], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cen = np.where(vol[:, None] != 0, cen / vol[:, None], 0.0) + ref
    return vol, cen


def face_planes(vertices, offsets, faces, face_offsets, cell_face_offsets) -> np.ndarray:
    """(F, 4) plane ``(n, d)`` of every face (unit outward normal by Newell's method)."""
    face_cell = owner(cell_face_offsets)
    corner_face = owner(face_offsets)
    from ._index import next_in_group

    g = faces + np.asarray(offsets)[:-1][face_cell[corner_face]]
    p, q = vertices[g], vertices[g[next_in_group(face_offsets)]]
    cr = np.stack([(p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2]), (p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0]),
                   (p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1])], axis=1)
    n_faces = len(face_offsets) - 1
    normal = np.stack([np.bincount(corner_face, weights=cr[:, j], minlength=n_faces) for j in range(3)], 1)
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    centre = np.stack([np.bincount(corner_face, weights=p[:, j], minlength=n_faces) for j in range(3)], 1)
    centre /= np.diff(face_offsets)[:, None]
    return np.column_stack([normal, np.einsum("ij,ij->i", normal, centre)])
