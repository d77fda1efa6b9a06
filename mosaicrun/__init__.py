"""Orchestration: the ``mosaic`` command and the sweep runner. Nothing imports this package."""
