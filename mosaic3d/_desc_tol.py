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

``BOX_TIE``, ``BOX_Y_TIE``: which of the enclosing boxes gives Y1, Y2. Boxes within ``BOX_TIE``
(relative) of the smallest volume are ties, and of those the most isotropic one is taken: the
largest Y1 = c/a, and among the boxes whose Y1 is within ``BOX_Y_TIE`` of that largest one the
largest Y2 = b/a. Exact ties are structural (the optimum sits where two rectangles around a
projection have the same area, as around a right triangle the one on the legs and the one on the
hypotenuse), and rounding the vertices splits them by ~(rounding / size) × (size / c): about
10⁻⁷ for float32 coordinates, enough to flip Y1 by up to 0.04 on ~1 % of the cut-model cells
with a tie of 10⁻⁹. ``BOX_TIE`` = 10⁻⁴ keeps the choice the same under vertex perturbations up to
~10⁻⁶ of the size (tested on perturbed copies of cut-model cells); the returned box is then at
most 10⁻⁴ larger than the smallest.
"""

COPLANAR = 1e-9
FLAT = 1e-12
BOX_TIE = 1e-4
BOX_Y_TIE = 1e-4

__all__ = ["COPLANAR", "FLAT", "BOX_TIE", "BOX_Y_TIE"]
