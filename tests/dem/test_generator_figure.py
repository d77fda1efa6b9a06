"""The pattern generator's picture: the map's colour field from the runs' own patterns."""

import numpy as np


def _results():
    from dem.generator import flinn_coordinates, grid, strain_for_stress, stress_coordinates

    out = []
    for p in grid(dim=3, step=0.5):
        pattern = "voronoi" if p["mu1"] > 0 else "primitive"   # no columnar run anywhere
        strain = strain_for_stress(p["mu1"], p["mu2"], p["leaf"])
        sv, sd = stress_coordinates(p["mu1"], p["mu2"], p["leaf"])
        out.append({"params": {**p, "dim": 3}, "pattern": pattern, "sigma_v": sv, "sigma_d1": sd,
                    "strain": list(strain), "flinn": list(flinn_coordinates(strain))})
    return out


def test_the_map_shows_only_patterns_some_run_had():
    # a linear blend of the category codes (primitive 0, voronoi 2) painted a columnar band (1)
    # between them, where no run was columnar
    from matplotlib.collections import QuadMesh

    from dem.generator import generator_figure

    fig = generator_figure(_results())
    for ax in fig.axes[:2]:
        mesh = [c for c in ax.collections if isinstance(c, QuadMesh)]
        assert mesh
        vals = np.ma.masked_invalid(mesh[0].get_array()).compressed()
        assert vals.size and set(np.unique(vals)) <= {0.0, 2.0}
