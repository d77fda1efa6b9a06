"""Principal extents of cells (private; the descriptors module will supersede it).

The axes are the eigenvectors of each cell's vertex covariance, the extents the
widths of the cell along them, sorted a ≥ b ≥ c.
"""

from __future__ import annotations

import numpy as np


def principal_extents(cells) -> tuple[np.ndarray, np.ndarray]:
    """``(extents (K, 3) as a ≥ b ≥ c, axes (K, 3, 3) with axes[:, :, j] along extent j)``."""
    k = cells.n_cells
    vc = cells.vertex_cell
    nv = np.maximum(cells.v, 1).astype(float)
    mean = np.stack([np.bincount(vc, weights=cells.vertices[:, j], minlength=k) for j in range(3)], 1)
    d = cells.vertices - (mean / nv[:, None])[vc]
    cov = np.empty((k, 3, 3))
    for i in range(3):
        for j in range(i, 3):
            cov[:, i, j] = cov[:, j, i] = np.bincount(vc, weights=d[:, i] * d[:, j], minlength=k) / nv
    _, axes = np.linalg.eigh(cov)                       # ascending eigenvalues
    proj = np.einsum("mi,mij->mj", d, axes[vc])         # vertex coordinates along the axes
    starts = cells.offsets[:-1]
    width = np.maximum.reduceat(proj, starts, axis=0) - np.minimum.reduceat(proj, starts, axis=0)
    order = np.argsort(-width, axis=1)
    width = np.take_along_axis(width, order, axis=1)
    axes = np.take_along_axis(axes, order[:, None, :], axis=2)
    return width, axes
