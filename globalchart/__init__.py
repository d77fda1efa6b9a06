"""The shared global chart of convex mosaics: formulas, reference mosaics, reports, charts.

Imports no other arm. ``charts`` (matplotlib) is imported only when used.
"""

__version__ = "0.1.0"

from . import formulas, reference
from .attractors import attractor
from .errors import MosaicError, MosaicInputError, MosaicTypeError, MosaicValueError
from .formulas import (admissible_2d, angle_excess, angle_excess_from_areas, harmonic_degree,
                       in_band_3d, in_domain_2d, is_simple, is_simplicial, n_planar, p_planar,
                       v_planar, v_spherical, within_euler_bounds)
from .report import (Report, empty_reason, histogram, planar_report, polyhedral_report, read_report,
                     spherical_report, write_report)

__all__ = [
    "__version__", "formulas", "reference", "attractor",
    "MosaicError", "MosaicInputError", "MosaicTypeError", "MosaicValueError",
    "admissible_2d", "angle_excess", "angle_excess_from_areas", "harmonic_degree", "in_band_3d",
    "in_domain_2d", "is_simple", "is_simplicial", "n_planar", "p_planar", "v_planar", "v_spherical",
    "within_euler_bounds",
    "Report", "empty_reason", "histogram", "planar_report", "polyhedral_report", "read_report", "spherical_report",
    "write_report",
]
