"""The tolerances of the polytope engine, in one place, all relative to a cell's size.

A vertex whose signed distance to a cutting plane is within ``PLANE * scale``
(``scale`` = the largest extent of the cell's bounding box) is taken to lie *on*
the plane: it goes to both parts, and no new vertex is made next to it. This is
what keeps planes through vertices, along edges or nearly parallel to a face from
making duplicate vertices, zero-length edges or cells of negative volume. A cell
splits only if it has a vertex strictly (beyond the tolerance) on each side, so a
part thinner than ``PLANE * scale`` everywhere is never made.

``PLANE`` is ~500 ulp: far above the rounding error of ``n · x - d`` for points
in a cell of that size, and small enough that a sliver 1e-12 of its parent
(a slab 1e-12 thin) is still cut off as its own cell. The volume an on-plane
vertex moves from one part to the other is below ``PLANE * scale * area``,
so the parts' volumes sum to the parent to ~1e-13 relative.

Where a face is nearly parallel to the plane, snapping can leave the face and the
cap sharing a chain of edges (vertices on only two faces); :mod:`._repair` prunes
those vertices so every part is a valid polytope (each vertex on ≥ 3 faces, each
face ≥ 3 vertices, every edge on exactly two faces, V − E + F = 2). A split whose
parts still fail that check is redone for that cell with ``PLANE_FINE`` (100×
finer: consistent faces at the price of edges ~1e-15 × scale long).

``SLIVER``: a part whose volume is below ``SLIVER × scale × (cap area)`` — whose
mean thickness across the cut is below ``SLIVER × scale`` — is merged back, i.e.
that cell is left whole (its sibling would be the parent). Such a part is at the
level of the volume that snapping moves (above), so neither its volume nor its
sign is resolved. Resolved parts are kept as valid polytopes of their own, however
small their volume: a 1e-12 slab, a corner tetrahedron 1e-6 deep (volume ~1e-19).
The same happens, as a last resort, to a cell whose parts are still invalid after
the fine retry (not met in our stress runs).

``COPLANAR`` is the tolerance used by checks that merge hull facets into faces
(tests, :func:`mosaic3d.polytope.hull_counts`).
"""

PLANE = 1e-13
PLANE_FINE = 1e-15
SLIVER = 1e-13
COPLANAR = 1e-9

__all__ = ["PLANE", "PLANE_FINE", "SLIVER", "COPLANAR"]
