"""Planar and spherical mosaics from crack photos, traced line maps and polygon maps.

Every source ends in :func:`mosaic2d.mosaic.from_wedges`, which applies the
DESIGN.md definitions of corners, n, v and p in one place.
"""

from .corners import DEFAULT_STRAIGHT_TOL, classify_nodes, corner_mask, wedges
from .mosaic import PlanarMosaic, bootstrap_intervals, from_wedges
from .image import ImageAnalysis, analyze_image, analyze_mask
from .labels import analyze_labels
from .sphere import SphericalMosaic, analyze_sphere_file, cap_correction, cap_report, spherical_mosaic
from .vector import analyze_polygons, analyze_traces, analyze_vector_file, topology_counts

__all__ = ["DEFAULT_STRAIGHT_TOL", "classify_nodes", "corner_mask", "wedges", "PlanarMosaic",
           "bootstrap_intervals", "from_wedges",
           "ImageAnalysis", "analyze_image", "analyze_labels", "analyze_mask",
           "analyze_polygons", "analyze_traces", "analyze_vector_file", "topology_counts",
           "SphericalMosaic", "analyze_sphere_file", "cap_correction", "cap_report", "spherical_mosaic"]
