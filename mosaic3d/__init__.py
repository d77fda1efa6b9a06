"""Convex polytopes, the cut and break models, 3D Voronoi and columnar mosaics, descriptors."""

from .cells import Cells, concat_cells, export_cells, load_cells, save_cells
from .breakup import break_cells, break_model, break_probability
from .cut import cut_model, random_planes
from .polytope import box, euler_characteristic, hull_counts, split, split_each

__all__: list[str] = [
    "Cells", "concat_cells", "export_cells", "load_cells", "save_cells",
    "cut_model", "random_planes", "break_cells", "break_model", "break_probability",
    "box", "euler_characteristic", "hull_counts", "split", "split_each",
]
