"""The package's errors: every arm raises a subclass of :class:`MosaicError`.

The ``mosaic`` command turns any :class:`MosaicError` into one line on stderr
and exit status 2, so messages must say what was wrong and what to do.
"""

__all__ = ["MosaicError", "MosaicValueError", "MosaicInputError", "MosaicTypeError"]


class MosaicError(Exception):
    """Base class of every error the toolkit raises on purpose."""


class MosaicValueError(MosaicError, ValueError):
    """A value outside the domain of a formula or an option."""


class MosaicTypeError(MosaicError, TypeError):
    """An argument of the wrong type or shape."""


class MosaicInputError(MosaicError, ValueError):
    """An input file that cannot be read or does not hold a usable mosaic."""
