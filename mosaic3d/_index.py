"""Index helpers for ragged (offset-indexed) arrays, all vectorized."""

from __future__ import annotations

import numpy as np


def ranges(starts, lengths) -> np.ndarray:
    """Concatenated ``arange(s, s + l)`` for every (s, l), without a Python loop.

    >>> ranges(np.array([5, 0]), np.array([2, 3])).tolist()
    [5, 6, 0, 1, 2]
    """
    starts = np.asarray(starts, dtype=np.int64)
    lengths = np.asarray(lengths, dtype=np.int64)
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    ends = np.cumsum(lengths)
    shift = np.repeat(starts - (ends - lengths), lengths)
    return np.arange(total, dtype=np.int64) + shift


def offsets_from_counts(counts) -> np.ndarray:
    """``[0, c0, c0 + c1, ...]`` as int64.

    >>> offsets_from_counts([2, 0, 3]).tolist()
    [0, 2, 2, 5]
    """
    counts = np.asarray(counts, dtype=np.int64)
    out = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts, out=out[1:])
    return out


def owner(offsets) -> np.ndarray:
    """For offsets of K groups, the group index of every element.

    >>> owner(np.array([0, 2, 2, 5])).tolist()
    [0, 0, 2, 2, 2]
    """
    offsets = np.asarray(offsets, dtype=np.int64)
    return np.repeat(np.arange(offsets.size - 1, dtype=np.int64), np.diff(offsets))


def next_in_group(offsets) -> np.ndarray:
    """Index of the cyclically next element in the same group (face loops).

    >>> next_in_group(np.array([0, 3, 5])).tolist()
    [1, 2, 0, 4, 3]
    """
    offsets = np.asarray(offsets, dtype=np.int64)
    lengths = np.diff(offsets)
    start = np.repeat(offsets[:-1], lengths)
    length = np.repeat(lengths, lengths)
    i = np.arange(offsets[-1], dtype=np.int64)
    return start + (i - start + 1) % length
