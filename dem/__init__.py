"""The bonded-particle discrete element model and the pattern generator."""

__all__: list[str] = []
