"""Speed of traced-map and spherical analysis, and how the snapping tolerance moves the counts.

Run as ``python bench/vector_speed.py`` (needs ../shared/data or samples/). Times are medians of a few
runs; each is quoted against a baseline measured in the same run on the same data (shared machines
are noisy): KB11 against shapely noding the raw traces alone, PB2002 against reading the file alone.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _data(sub: str) -> Path:
    for base in (ROOT.parent / "shared" / "data", Path("/work/shared/data"), ROOT / "samples"):
        if (base / sub).is_dir():
            return base / sub
    raise SystemExit(f"no {sub}/ data found beside the project or in samples/")


def _median_time(fn, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    import shapely

    from mosaic2d import analyze_sphere_file, analyze_traces, analyze_vector_file, topology_counts
    from mosaic2d._sphere_io import read_sphere_file
    from mosaic2d._vector_io import read_vector
    from mosaic2d.vector import read_area

    kb, pb = _data("kb11"), _data("pb2002")
    traces, area = kb / "KB11_traces.geojson", kb / "KB11_area.geojson"
    lines = read_vector(traces).lines
    t_base = _median_time(lambda: shapely.unary_union(np.asarray(lines, dtype=object)))
    t_kb = _median_time(lambda: analyze_vector_file(traces, area=area))
    dig, gj = pb / "PB2002_plates.dig.txt", pb / "PB2002_plates.geojson"
    t_read = _median_time(lambda: read_sphere_file(dig))
    t_dig = _median_time(lambda: analyze_sphere_file(dig))
    t_gj = _median_time(lambda: analyze_sphere_file(gj, cell_key="Code"))
    bnd = pb / "PB2002_boundaries.dig.txt"
    t_bnd = _median_time(lambda: analyze_sphere_file(bnd)) if bnd.exists() else float("nan")
    rows = [["KB11 traces (707 traces, area clip)", t_kb, "shapely unary_union of raw traces", t_base,
             t_kb / t_base],
            ["PB2002 plates .dig (52 cells)", t_dig, "reading the .dig file", t_read, t_dig / t_read],
            ["PB2002 plates GeoJSON --cell-key Code", t_gj, "reading the .dig file", t_read, t_gj / t_read],
            ["PB2002 boundaries .dig (229 segments)", t_bnd, "reading the .dig file", t_read, t_bnd / t_read]]
    speed = table(["analysis", "median s", "baseline", "baseline s", "ratio"], rows)
    print(speed)

    # snapping tolerance vs KB11 counts (fractopo: X 268, Y 826, I 476, E 114 at 1 mm)
    area_g = read_area(area)
    snap_rows = []
    for snap in (0.0, 1e-4, 5e-4, 1e-3, None, 2e-3, 5e-3, 1e-2, 5e-2):
        m = analyze_traces(lines, area=area_g, snap=snap, dangles="keep")
        c = topology_counts(m)
        r = analyze_traces(lines, area=area_g, snap=snap).report()
        used = m.params["snap"]
        snap_rows.append([f"{used * 1000:.3g} mm" + (" (default)" if snap is None else ""), c["X"], c["Y"],
                          c["I"], c["E"], round(r.n_mean, 3), round(r.v_mean, 3), round(r.p, 3)])
    snaps = table(["snap", "X", "Y+T", "I", "E", "n̄ (closed cells)", "v̄", "p"], snap_rows)
    print(snaps)

    # snapping distance vs the plates' counts (Bird: 52 cells, 100 nodes, 150 edges)
    sph_rows = []
    for km in (0.0, 0.1, 1.0, 5.0):
        for f, key in ((dig, None), (gj, "Code")):
            try:
                r = analyze_sphere_file(f, cell_key=key, snap_km=km, allow_partial=True)
                sph_rows.append([f.name, km, r.n_cells, r.n_nodes, r.n_edges, r.euler, round(r.v_mean, 3)])
            except Exception as exc:  # noqa: BLE001 - a bench reports what happens
                sph_rows.append([f.name, km, "error", str(exc)[:40], "", "", ""])
    sph = table(["file", "snap km", "cells", "nodes", "edges", "V−E+F", "v̄"], sph_rows)
    print(sph)

    # scaling with the number of traces: random segments in a square, analysis vs noding alone
    rng = np.random.default_rng(0)
    scale_rows = []
    for n in (250, 1000, 4000):
        xy = rng.uniform(0, 100, (n, 2))
        ang = rng.uniform(0, np.pi, n)
        half = rng.uniform(1, 8, n)[:, None]
        d = np.column_stack([np.cos(ang), np.sin(ang)]) * half
        segs = shapely.linestrings(np.stack([xy - d, xy + d], axis=1))
        box = shapely.box(0, 0, 100, 100)
        tb = _median_time(lambda: shapely.unary_union(segs), repeat=3)
        ta = _median_time(lambda: analyze_traces(segs, area=box), repeat=3)
        m = analyze_traces(segs, area=box, dangles="keep")
        junctions = int(m.nodes["is_node"].sum())
        scale_rows.append([n, junctions, ta, tb, ta / tb, 1e6 * ta / max(junctions, 1)])
    scale = table(["traces", "junctions", "analysis s", "unary_union s", "ratio", "µs per junction"],
                  scale_rows)
    print(scale)
    update_section("vector_speed", "## Traced maps and spherical mosaics (bench/vector_speed.py)\n\n"
                   + speed + "\n\nSnapping tolerance vs KB11 node counts (whole network; means over "
                   "the closed cells):\n\n" + snaps + "\n\nSnapping distance vs PB2002 counts:\n\n" + sph
                   + "\n\nScaling with random straight traces (1 to 8 long) in a 100 × 100 square: the work grows with "
                   "the number of junctions, which grows as the square of the number of traces here:\n\n"
                   + scale)


if __name__ == "__main__":
    main()
