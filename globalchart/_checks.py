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


#: Bootstrap resamples: a 95 % percentile interval reads its 2.5 % and 97.5 % points, which fewer than
#: MIN_BOOTSTRAP resamples do not have (one resample gave an "interval" not containing the estimate);
#: more than MAX_BOOTSTRAP change the interval's digits no more than its width and fill the memory.
MIN_BOOTSTRAP = 20
MAX_BOOTSTRAP = 1_000_000


def check_bootstrap(n, name: str = "bootstrap") -> int:
    """A number of bootstrap resamples: 0 (no intervals) or MIN_BOOTSTRAP .. MAX_BOOTSTRAP.

    >>> check_bootstrap(0), check_bootstrap(1000)
    (0, 1000)
    """
    try:
        k = int(n)
    except (TypeError, ValueError):
        raise MosaicTypeError(f"{name} must be a whole number of resamples, got {n!r:.40}") from None
    if k != n or k < 0:
        raise MosaicValueError(f"{name} must be a whole number ≥ 0, got {n!r:.40}")
    if 0 < k < MIN_BOOTSTRAP:
        raise MosaicValueError(f"{name} = {k}: a 95 % interval needs at least {MIN_BOOTSTRAP} resamples (its "
                               "2.5 % and 97.5 % points; 1000 is usual), or 0 for no intervals")
    if k > MAX_BOOTSTRAP:
        raise MosaicValueError(f"{name} = {k}: at most {MAX_BOOTSTRAP:,} resamples (more do not sharpen a "
                               "95 % interval and fill the memory)")
    return k


def _first_bad(arr: np.ndarray, mask: np.ndarray) -> str:
    bad = np.atleast_1d(arr)[np.atleast_1d(mask)]
    more = f" (and {bad.size - 1} more)" if bad.size > 1 else ""
    return f"{bad[0]!r}{more}"


def scalar_or_array(x: np.ndarray):
    """Give 0-d results back as Python floats, arrays as arrays."""
    return float(x) if np.ndim(x) == 0 else x
