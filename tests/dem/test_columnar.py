"""Tension in two directions cracks a small 3D sample along vertical walls: the crack maps of its sections
see them (junctions on the horizontal sections), the 3D fragments do not (the sample stays one piece)."""

from dem.run import run_dem
from dem.sample import prepare_sample


def test_two_direction_tension_cracks_vertical_walls():
    sample = prepare_sample(600, dim=3, rng=1)
    rep = run_dem(sample, strain=(0.01, 0.01, -0.003), steps=16000, rng=1).report
    junctions = {a: sum(r["n_junctions"] for r in rows) for a, rows in rep.extra["sections"].items()}
    # the cracks are walls normal to the stretched axes: they cut the sections normal to z into cells and
    # those normal to x and y into strips, whose cracks rarely meet (per orientation, under half as many)
    assert junctions["z"] > 2 * max(junctions["x"], junctions["y"]), junctions
    assert rep.extra["fragments"] <= 2 and rep.extra["fragment_pattern"] is None  # one piece in 3D
    assert rep.pattern == "columnar" and rep.extra["pattern_evidence"]["columnar_axis"] == "z"
