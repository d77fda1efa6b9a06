"""Tolerances of the shape descriptors, in one place, all relative to a polyhedron's size.

``scale`` of a polyhedron is the diagonal of its axis-aligned bounding box.

``COPLANAR``: hull triangles whose planes agree within ``COPLANAR * scale`` are one
face. It is passed to Qhull as its pre-merge centrum radius (option ``C-n``), so
Qhull itself merges them and gives every triangle of a merged face the same plane;
a vertex that then lies on fewer than three faces (inside a face or an edge of a
scanned mesh) is not a vertex of the polyhedron. Scans with millimetre noise need a
larger value (``tol=`` of :func:`mosaic3d.polyhedra.from_points`).

``FLAT``: a body whose volume is below ``FLAT * scale**3`` is degenerate (flat, a
line or a point) and is refused.
"""

COPLANAR = 1e-9
FLAT = 1e-12

__all__ = ["COPLANAR", "FLAT"]
