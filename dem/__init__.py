"""The bonded-particle discrete element model and the pattern generator.

``prepare_sample`` → ``Simulation`` (or ``run_dem`` end to end) → fragments →
crack mosaic (2D) / sections (3D) → pattern. See docs/dem.md.
"""

from .bonds import BondModel, Bonds, bond_energy, bond_forces
from .contacts import ContactModel, contact_forces
from .fragments import fragment_labels, fragment_sizes, label_image, section_image
from .generator import grid, run_point, strain_for_stress
from .lammps import fragments_from_dump, read_lammps_dump, write_lammps
from .neighbors import NeighborList
from .pattern import PATTERNS, crack_survey, decide_pattern, section_survey, survey_2d
from .run import DEMResult, run_dem
from .sample import Sample, lattice_sample, prepare_sample
from .simulation import DEMConfig, Simulation

__all__ = [
    "BondModel", "Bonds", "bond_energy", "bond_forces", "ContactModel", "contact_forces",
    "fragment_labels", "fragment_sizes", "label_image", "section_image", "grid", "run_point",
    "strain_for_stress", "fragments_from_dump", "read_lammps_dump", "write_lammps", "NeighborList",
    "PATTERNS", "crack_survey", "decide_pattern", "section_survey", "survey_2d", "DEMResult", "run_dem", "Sample",
    "lattice_sample", "prepare_sample", "DEMConfig", "Simulation",
]
