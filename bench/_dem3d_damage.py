"""Where the broken bonds of a 3D run lie (bench/dem3d_scan.py): clustering, planarity, pictures."""

from __future__ import annotations

#: Neighbours of a broken bond whose spread measures the planarity of the damage (damage_structure).
NEIGHBOURS = 12


def damage_structure(sim, *, radius=2.5, centres=1500, rng=0) -> dict | None:
    """Where the broken bonds lie: clustering and planarity of their midpoints against a random draw.

    ``cluster``: pairs of broken-bond midpoints closer than ``radius`` over the number expected if the
    broken bonds were a random subset of all bonds (1: no clustering). ``planarity``: for up to
    ``centres`` broken bonds, the smallest eigenvalue of the separation covariance of their
    ``NEIGHBOURS`` nearest broken neighbours over its trace (0: on a plane, 1/3: a ball), median, the
    same for a random subset of the bonds of the same size (``planarity_random``), and the mean squared
    components of the local planes' normals (``normals``; 1/3 each if they point every way).
    """
    import numpy as np
    from scipy.spatial import cKDTree

    from dem._vec import minimum_image

    b = sim.bonds
    broken = np.setdiff1d(np.arange(b.n_bonds), b.id)
    if broken.size < 50 or b.id.size < 50:
        return None
    d = minimum_image(sim.x[b.all_j] - sim.x[b.all_i], sim.box)
    mid = np.mod(sim.x[b.all_i] + 0.5 * d, sim.box)
    box = np.asarray(sim.box, float)
    gen = np.random.default_rng(rng)

    def pairs(points):
        return cKDTree(points, boxsize=box).count_neighbors(cKDTree(points, boxsize=box), radius) - len(points)

    na, nb = b.n_bonds, broken.size
    expected = pairs(mid) * nb * (nb - 1) / (na * (na - 1))
    cluster = pairs(mid[broken]) / expected

    def planarity(sel):
        # the k nearest neighbours (not a radius) so that a sparse random draw has as many as the broken set
        pts = mid[sel]
        tree = cKDTree(pts, boxsize=box)
        pick = gen.choice(len(pts), size=min(centres, len(pts)), replace=False)
        _, nbrs = tree.query(pts[pick], k=NEIGHBOURS + 1)
        sep = minimum_image(pts[nbrs[:, 1:]] - pts[pick][:, None, :], box)
        w, v = np.linalg.eigh(np.einsum("cki,ckj->cij", sep, sep))
        return float(np.median(w[:, 0] / w.sum(axis=1))), np.mean(v[:, :, 0] ** 2, axis=0).round(3).tolist()

    p_b, normals = planarity(broken)
    p_r, _ = planarity(gen.choice(na, size=nb, replace=False))
    return {"cluster": round(float(cluster), 3), "planarity": round(p_b, 3), "planarity_random": round(p_r, 3),
            "normals": normals}


def draw(states, out) -> None:
    """Broken bonds (red) among the intact ones (grey) in the mid slab (±1 diameter) normal to x, y and z
    of each saved state (``--save``), one row per state: where the damage lies."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from globalchart._io import atomic_path

    fig, axes = plt.subplots(len(states), 3, figsize=(12, 4 * len(states)), squeeze=False)
    for row, (path, title) in zip(axes, states):
        z = np.load(path)
        x, box, i, j, intact = z["x"], z["box"], z["all_i"], z["all_j"], z["intact"]
        d = x[j] - x[i]
        d -= box * np.round(d / box)
        mid = np.mod(x[i] + 0.5 * d, box)
        for a, ax in enumerate(row):
            u, v = [k for k in range(3) if k != a]
            sl = np.abs(mid[:, a] - box[a] / 2) < 1.0
            ax.scatter(mid[sl & intact, u], mid[sl & intact, v], s=1.5, c="0.85", linewidths=0)
            ax.scatter(mid[sl & ~intact, u], mid[sl & ~intact, v], s=3, c="r", linewidths=0)
            ax.set_title(f"{title}: normal to {'xyz'[a]} ({100 * np.mean(~intact[sl]):.0f} % broken)", fontsize=8)
            ax.set_xlabel("xyz"[u])
            ax.set_ylabel("xyz"[v])
            ax.set_aspect("equal")
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=80)
