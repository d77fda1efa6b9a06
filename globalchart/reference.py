"""Reference mosaics of the paper, as data.

Values are exact where the geometry makes them exact (:class:`fractions.Fraction`);
the Poisson–Voronoi and Poisson–Delaunay rows carry the exact closed forms as
floats and keep the paper's printed (rounded) figures in ``printed``.

Sources: main text and SI of Domokos, Jerolmack, Kun & Török, PNAS 117 (2020),
"Plato's cube and the natural geometry of fragmentation": SI Fig. S3 (2D
patterns 1–12), SI Sec. 2 (natural points), SI Table S3 (3D mosaics).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction as F
from typing import Optional, Union

__all__ = [
    "Mosaic2D",
    "Mosaic3D",
    "Natural2D",
    "PATTERNS_2D",
    "NATURAL_2D",
    "TABLE_3D",
    "ATTRACTORS_2D",
    "ATTRACTORS_3D",
    "PV_F",
    "PV_V",
    "row_3d",
]

Number = Union[int, F, float]

#: Poisson–Voronoi cell in 3D, exactly (Schneider & Weil 2008): f̄ = 2 + 48π²/35, v̄ = 96π²/35.
PV_F = 2 + 48 * math.pi**2 / 35
PV_V = 96 * math.pi**2 / 35


@dataclass(frozen=True)
class Mosaic2D:
    """A planar reference pattern with its exact [n̄, v̄, p]."""

    id: int
    name: str
    n: Number
    v: Number
    p: Number
    kind: str  # "periodic" | "random"
    construction: str


@dataclass(frozen=True)
class Natural2D:
    """A natural mosaic the paper measured; ``None`` where the paper gives no figure."""

    name: str
    n: Optional[float]
    v: Optional[float]
    p: Optional[float] = None
    v_formula: Optional[float] = None
    surface: str = "planar"
    source: str = ""


@dataclass(frozen=True)
class Mosaic3D:
    """A row of SI Table S3: nodal degree n̄, vertex degree v̄, faces f̄ and the printed h̄."""

    id: str
    name: str
    n: Number
    v: Number
    f: Number
    h_printed: float
    printed: dict = field(default_factory=dict)  # the paper's rounded figures where we store exact ones
    note: str = ""


PATTERNS_2D: tuple[Mosaic2D, ...] = (
    Mosaic2D(1, "hexagonal", 3, 6, 1, "periodic", "regular hexagonal lattice {6,3}"),
    Mosaic2D(2, "mixed hexagonal/square", F(10, 3), 5, 1, "periodic",
             "hexagonal lattice with a row of quadrilaterals inserted along every other "
             "zigzag row of edges: per period 2 cells (6+4 corners), 3 nodes (degrees 3, 3, 4)"),
    Mosaic2D(3, "square", 4, 4, 1, "periodic", "square lattice {4,4}"),
    Mosaic2D(4, "hexagonal/triangular", 4, 4, 1, "periodic",
             "trihexagonal (kagome) tiling 3.6.3.6: one hexagon and two triangles per node pair"),
    Mosaic2D(5, "triangular", 6, 3, 1, "periodic", "triangular lattice {3,6}"),
    Mosaic2D(6, "brick", 2, 4, 0, "periodic", "running-bond brick wall: every node a T junction"),
    Mosaic2D(7, "irregular triangular", 3, 3, 0, "periodic",
             "strips of alternating triangles, each strip shifted by half an edge: every node "
             "has three corners and lies on the straight side of a fourth cell"),
    Mosaic2D(8, "irregular primitive", 2, 4, 0, "random",
             "binary breakup, limit of many local bisections (2D break model)"),
    Mosaic2D(10, "regular primitive", 4, 4, 1, "random", "Poisson lines (2D cut model)"),
    Mosaic2D(11, "Poisson-Voronoi", 3, 6, 1, "random", "Voronoi tessellation of Poisson points"),
    Mosaic2D(12, "Poisson-Delaunay", 6, 3, 1, "random", "Delaunay triangulation of Poisson points"),
)
# Pattern 9 of the paper (moderately irregular primitive) is one sample of the break
# model at a low break probability: it has no exact value, only v̄ = 4 with 2 < n̄ < 4.

NATURAL_2D: tuple[Natural2D, ...] = (
    Natural2D("tectonic plates", 3.0, 300 / 52, p=1.0, v_formula=300 / 52, surface="spherical",
              source="Bird (2003): 52 plates, 100 triple junctions, 150 boundaries; SI Sec. 2.3"),
    Natural2D("dolomite outcrop, Hármashatárhegy", 2.76, 4.19,
              source="SI Sec. 2.2, Fig. S4"),
    Natural2D("Martian polygons", None, 4.85, v_formula=4.92,
              source="SI Fig. S5 (n̄ not printed)"),
)

_T = F(1, 3)


def _r(i, name, n, v, f, h, **kw) -> Mosaic3D:
    return Mosaic3D(str(i), name, n, v, f, h, **kw)


_HONEYCOMBS = (
    _r(1, "cubic", 8, 8, 6, 4.00),
    _r(2, "rectified cubic", 6, 9, 11, 3.60),
    _r(3, "truncated cubic", 5, 15, 11, 3.75),
    _r(4, "cantellated cubic", 5, 12, F(58, 5), 3.53),
    _r(5, "cantitruncated cubic", 4, F(96, 5), F(58, 5), 3.31),
    _r(6, "runcitruncated cubic", 5, 15, 11, 3.75),
    _r(7, "alternated cubic", 14, F(14, 3), F(16, 3), 3.50),
    _r(8, "cantic cubic", 5, 15, 11, 3.75),
    _r(9, "runcic cubic", 5, 10, 10, 3.33),
    _r(10, "runcicantic cubic", 4, 24, 14, 3.43),
    _r(11, "bitruncated cubic", 4, 24, 14, 3.43),
    _r(12, "omnitruncated cubic", 4, 24, 14, 3.43),
    _r(13, "quarter cubic", 8, 8, 6, 4.00),
    _r(14, "truncated/bitruncated square prismatic", 6, 12, 8, 4.00),
    _r(15, "snub square prismatic", 10, F(20, 3), F(16, 3), 4.00),
    _r(16, "triangular prismatic", 12, 6, 5, 4.00),
    _r(17, "hexagonal prismatic", 6, 12, 8, 4.00),
    _r(18, "trihexagonal prismatic", 8, 8, 6, 4.00),
    _r(19, "truncated hexagonal prismatic", 6, 12, 8, 4.00),
    _r(20, "rhombi-hexagonal prismatic", 8, 8, 6, 4.00),
    _r(21, "snub-hexagonal prismatic", 10, F(20, 3), F(16, 3), 4.00),
    _r(22, "truncated trihexagonal prismatic", 6, 12, 8, 4.00),
    _r(23, "elongated triangular prismatic", 10, F(20, 3), F(16, 3), 4.00),
    _r(24, "gyrated alternated cubic", 14, F(14, 3), F(16, 3), 3.50),
    _r(25, "gyroelongated alternated cubic", 13, F(26, 5), F(26, 5), 3.71),
    _r(26, "elongated alternated cubic", 13, F(26, 5), F(26, 5), 3.71),
    _r(27, "gyrated triangular prismatic", 12, 6, 5, 4.00),
    _r(28, "gyroelongated triangular prismatic", 10, F(20, 3), F(16, 3), 4.00),
    _r(29, "Poisson-Voronoi", 4, PV_V, PV_F, 3.49,
       printed={"v": 27.07, "f": 15.51},
       note="exact f̄ = 2 + 48π²/35 ≈ 15.535 and v̄ = 96π²/35 ≈ 27.07 (simple cells: v̄ = 2f̄ − 4); "
            "the printed f̄ = 15.51 is a rounding slip that breaks the simple bound"),
    _r(30, "primitive", 8, 8, 6, 4.00, note="Poisson hyperplanes"),
)

_DUALS = (
    _r("1'", "dual of cubic", 8, 8, 6, 4.00),
    _r("2'", "dual of rectified cubic", 9, 6, 8, 3.60),
    _r("3'", "dual of truncated cubic", 15, 5, 5, 3.75),
    _r("4'", "dual of cantellated cubic", 12, 5, 6, 3.53),
    _r("5'", "dual of cantitruncated cubic", F(96, 5), 4, 4, 3.31),
    _r("6'", "dual of runcitruncated cubic", 15, 5, 5, 3.75),
    _r("7'", "dual of alternated cubic", F(14, 3), 14, 12, 3.50),
    _r("8'", "dual of cantic cubic", 15, 5, 5, 3.75),
    _r("9'", "dual of runcic cubic", 10, 5, 6, 3.33),
    _r("10'", "dual of runcicantic cubic", 24, 4, 4, 3.43),
    _r("11'", "dual of bitruncated cubic", 24, 4, 4, 3.43),
    _r("12'", "dual of omnitruncated cubic", 24, 4, 4, 3.43),
    _r("13'", "dual of quarter cubic", 8, 8, 6, 4.00),
    _r("14'", "dual of truncated/bitruncated square prismatic", 12, 6, 5, 4.00),
    _r("15'", "dual of snub square prismatic", F(20, 3), 10, 7, 4.00),
    _r("16'", "dual of triangular prismatic", 6, 12, 8, 4.00),
    _r("17'", "dual of hexagonal prismatic", 12, 6, 5, 4.00),
    _r("18'", "dual of trihexagonal prismatic", 8, 8, 6, 4.00),
    _r("19'", "dual of truncated hexagonal prismatic", 12, 6, 5, 4.00),
    _r("20'", "dual of rhombi-hexagonal prismatic", 8, 8, 6, 4.00),
    _r("21'", "dual of snub-hexagonal prismatic", F(20, 3), 10, 7, 4.00),
    _r("22'", "dual of truncated trihexagonal prismatic", 12, 6, 5, 4.00),
    _r("23'", "dual of elongated triangular prismatic", F(20, 3), 10, 7, 4.00),
    _r("24'", "dual of gyrated alternated cubic", F(14, 3), 14, 12, 3.50),
    _r("25'", "dual of gyroelongated alternated cubic", F(26, 5), 13, 10, 3.71),
    _r("26'", "dual of elongated alternated cubic", F(26, 5), 13, 10, 3.71),
    _r("27'", "dual of gyrated triangular prismatic", 6, 12, 8, 4.00),
    _r("28'", "dual of gyroelongated triangular prismatic", F(20, 3), 10, 7, 4.00),
    _r("29'", "Poisson-Delaunay", PV_V, 4, 4, 3.49, printed={"n": 27.07},
       note="dual of Poisson-Voronoi: n̄ = 96π²/35 exactly"),
    _r("30'", "primitive (self-dual)", 8, 8, 6, 4.00),
)

#: SI Table S3 in the paper's order: the 28 uniform honeycombs, Poisson–Voronoi and
#: primitive (ids 1–30), then their duals (ids 1'–30').
TABLE_3D: tuple[Mosaic3D, ...] = _HONEYCOMBS + _DUALS

#: 2D attractors: the Platonic line v̄ = 4 (from irregular [2, 4] to regular [4, 4]) and Voronoi.
ATTRACTORS_2D = {
    "platonic": {"segment": ((2.0, 4.0), (4.0, 4.0))},
    "voronoi": {"point": (3.0, 6.0)},
}

#: 3D attractors in the Euler plane [f̄, v̄] and the symbolic plane [n̄, v̄].
ATTRACTORS_3D = {
    "primitive": {"euler": (6.0, 8.0), "symbolic": (8.0, 8.0)},
    "columnar": {"euler": (8.0, 12.0), "symbolic": (6.0, 12.0)},
    "voronoi": {"euler": (PV_F, PV_V), "symbolic": (4.0, PV_V)},
}


def row_3d(id_or_name: str) -> Mosaic3D:
    """Look up a row of the 3D table by id ("5", "5'") or exact name.

    >>> row_3d("5").v
    Fraction(96, 5)
    """
    key = str(id_or_name)
    for row in TABLE_3D:
        if row.id == key or row.name == key:
            return row
    from .errors import MosaicValueError

    raise MosaicValueError(f"no 3D reference mosaic with id or name {key!r}; ids run 1..30 and 1'..30'")
