"""The tolerances of the polytope engine, in one place, all relative to a cell's size.

A vertex whose signed distance to a cutting plane is within ``PLANE * scale``
(``scale`` = the largest extent of the cell's bounding box) is taken to lie *on*
the plane: it goes to both parts, and no new vertex is made next to it. This is
what keeps planes through vertices, along edges or nearly parallel to a face from
making duplicate vertices, zero-length edges or cells of negative volume.

``PLANE`` is ~500 ulp: far above the rounding error of ``n · x - d`` for points
in a cell of that size, and small enough that a sliver 1e-12 of its parent
(a slab 1e-12 thin) is still cut off as its own cell. The volume an on-plane
vertex moves from one part to the other is below ``PLANE * scale * area``,
so the parts' volumes sum to the parent to ~1e-13 relative.

``COPLANAR`` is the tolerance used by checks that merge hull facets into faces
(tests, :func:`mosaic3d.polytope.hull_counts`).
"""

PLANE = 1e-13
PLANE_FINE = 1e-15
SLIVER = 1e-13
COPLANAR = 1e-9

__all__ = ["PLANE", "PLANE_FINE", "SLIVER", "COPLANAR"]
