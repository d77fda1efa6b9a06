"""Input checks shared by the public functions (one place, one message style)."""

from __future__ import annotations

from typing import Iterable

import numpy as np

from .errors import MosaicTypeError, MosaicValueError


def as_float_array(x, name: str, *, nonnegative: bool = True) -> np.ndarray:
    """Return ``x`` as a float64 array; raise on non-numeric, non-finite or negative values."""
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise MosaicTypeError(f"{name} must be numeric, got {type(x).__name__} {x!r:.60}") from None
    if not np.all(np.isfinite(arr)):
        raise MosaicValueError(f"{name} must be finite, got {_first_bad(arr, ~np.isfinite(arr))}")
    if nonnegative and np.any(arr < 0):
        raise MosaicValueError(f"{name} must be non-negative, got {_first_bad(arr, arr < 0)}")
    return arr


def check_choice(value, choices: Iterable[str], name: str) -> str:
    """Check a string option against a closed set; the error lists the valid choices."""
    choices = tuple(choices)
    if value not in choices:
        raise MosaicValueError(f"{name} must be one of {', '.join(map(repr, choices))}; got {value!r}")
    return value


def _first_bad(arr: np.ndarray, mask: np.ndarray) -> str:
    bad = np.atleast_1d(arr)[np.atleast_1d(mask)]
    more = f" (and {bad.size - 1} more)" if bad.size > 1 else ""
    return f"{bad[0]!r}{more}"


def scalar_or_array(x: np.ndarray):
    """Give 0-d results back as Python floats, arrays as arrays."""
    return float(x) if np.ndim(x) == 0 else x
