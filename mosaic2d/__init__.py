"""Planar and spherical mosaics from crack photos, traced line maps and polygon maps."""

__all__: list[str] = []
