"""Convex polytopes, the cut and break models, 3D Voronoi and columnar mosaics, sections."""

from .breakup import break_cells, break_model, break_probability
from .cells import Cells, concat_cells, export_cells, load_cells, save_cells
from .columnar import columnar_cells
from .cut import cut_model, random_planes
from .polytope import box, euler_characteristic, hull_counts, split, split_each
from .sections import Section, periodic_section, section, section_report
from .stats import cluster_interval, ensemble_report, mass_distribution
from .voronoi import voronoi_cells

__all__: list[str] = [
    "Cells", "concat_cells", "export_cells", "load_cells", "save_cells",
    "cut_model", "random_planes", "break_cells", "break_model", "break_probability",
    "box", "euler_characteristic", "hull_counts", "split", "split_each",
    "voronoi_cells", "columnar_cells",
    "Section", "section", "periodic_section", "section_report",
    "cluster_interval", "ensemble_report", "mass_distribution",
]
