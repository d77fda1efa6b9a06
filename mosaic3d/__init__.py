"""Convex polytopes, the cut and break models, 3D Voronoi and columnar mosaics, descriptors."""

__all__: list[str] = []
