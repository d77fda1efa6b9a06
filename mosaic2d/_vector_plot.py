"""Overlay picture of a vector map: branches, cells shaded by v, nodes coloured by kind."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_vector_overlay"]

KIND_COLOURS = {"X": "tab:red", "Y": "tab:blue", "T": "tab:orange", "R": "tab:purple", "I": "black"}


def plot_vector_overlay(mosaic, geometry: dict, path, *, title: str = "") -> None:
    """Draw the noded map with its nodes by kind and write it to ``path`` (PNG/SVG, atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import shapely
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.patches import Polygon as MplPolygon

    from globalchart._io import atomic_path

    ox, oy = geometry["origin"]
    fig, ax = plt.subplots(figsize=(8, 8), dpi=120)
    cells = geometry["cells"]
    if cells.size:
        patches = [MplPolygon(shapely.get_coordinates(shapely.get_exterior_ring(c)) + [ox, oy], closed=True)
                   for c in cells]
        v = mosaic.cells["v"].astype(float)
        pc = PatchCollection(patches, cmap="viridis", alpha=0.35, edgecolor="none")
        pc.set_array(np.where(mosaic.cells["frame"], np.nan, v))
        ax.add_collection(pc)
        fig.colorbar(pc, ax=ax, shrink=0.7, label="cell degree v (interior cells)")
    if "network_branches" in geometry and geometry.get("n_pruned"):
        segs = [shapely.get_coordinates(b) + [ox, oy] for b in geometry["network_branches"]]
        ax.add_collection(LineCollection(segs, colors="0.6", linewidths=0.5, linestyles="dotted"))
    segs = [shapely.get_coordinates(b) + [ox, oy] for b in geometry["branches"]]
    ax.add_collection(LineCollection(segs, colors="0.2", linewidths=0.6))
    kind, frame = mosaic.nodes["kind"], mosaic.nodes["frame"]
    x, y = mosaic.nodes["x"], mosaic.nodes["y"]
    for k, colour in KIND_COLOURS.items():
        sel = (kind == k) & ~frame
        if sel.any():
            ax.scatter(x[sel], y[sel], s=8, color=colour, label=f"{k} ({int(sel.sum())})", zorder=3)
    net = geometry.get("network")
    if net is not None and geometry.get("n_pruned"):  # free ends live on the pruned branches
        sel = (net.nodes["kind"] == "I") & ~net.nodes["frame"]
        ax.scatter(net.nodes["x"][sel], net.nodes["y"][sel], s=5, color="black",
                   label=f"I, free end of the network ({int(sel.sum())})", zorder=3)
    sel = frame & mosaic.nodes["is_node"]
    if sel.any():
        ax.scatter(x[sel], y[sel], s=10, marker="s", facecolor="none", edgecolor="tab:green",
                   label=f"E, frame ({int(sel.sum())})", zorder=3)
    ax.set_aspect("equal")
    ax.autoscale_view()
    # below the map, never on it (the map fills its axes, whatever its shape)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3, fontsize=8, markerscale=1.5,
              title="nodes of the closed mosaic" if net is not None and geometry.get("n_pruned") else None,
              title_fontsize=8, frameon=False)
    ax.ticklabel_format(useOffset=False, style="plain")   # map coordinates as they are, not +6.691e6
    head = title or "vector map"
    if net is not None and geometry.get("n_pruned"):  # the counts fracture-network tools compare
        from .vector import topology_counts

        topo = topology_counts(net)
        head += "\nwhole network by branches (as fractopo): " + ", ".join(f"{k} {v}" for k, v in topo.items())
    ax.set_title(head, fontsize=10)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, bbox_inches="tight")
    plt.close(fig)
