"""Canonical, pickle-free encoding of task parameters and results.

Every value that crosses the store is turned into canonical JSON: keys sorted,
no spaces, floats written by ``repr`` (so they read back bit for bit), numpy
scalars as plain numbers, tuples as lists. A numpy array becomes
``{"__ndarray__": "<base64 of its .npy bytes>"}`` and is read back with
``allow_pickle=False``, so a store file can never run code. Object arrays are
refused. A result that went through :func:`roundtrip` is exactly what a later
run reads back from the store, which is why the runner hands every result
through it, computed or reused.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json

import numpy as np

ARRAY_TAG = "__ndarray__"


class EncodeError(TypeError):
    """A value the store cannot hold (the message names its place in the value)."""


def _plain(obj, where: str):
    """``obj`` as JSON-able Python built-ins, arrays tagged; raise :class:`EncodeError` otherwise."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj)
    if isinstance(obj, np.generic):
        if isinstance(obj, np.bool_):
            return bool(obj)
        if isinstance(obj, np.integer):
            return int(obj)
        if isinstance(obj, np.floating):
            return float(obj)
        raise EncodeError(f"{where}: numpy scalar of type {obj.dtype} cannot be stored")
    if isinstance(obj, np.ndarray):
        if obj.dtype.hasobject:
            raise EncodeError(f"{where}: object arrays cannot be stored (they need pickle)")
        buf = io.BytesIO()
        # C order and explicit byte order, so equal arrays give equal bytes.
        # (not np.ascontiguousarray, which turns a 0-d array into a 1-d one)
        np.lib.format.write_array(buf, obj if obj.flags.c_contiguous else obj.copy(order="C"),
                                  allow_pickle=False)
        return {ARRAY_TAG: base64.b64encode(buf.getvalue()).decode("ascii")}
    if isinstance(obj, dict):
        out = {}
        for key, value in obj.items():
            if not isinstance(key, str):
                if isinstance(key, (bool, float)) or not isinstance(key, (int, np.integer)):
                    raise EncodeError(f"{where}: dict key {key!r} is not a string")
                key = str(int(key))
            if key == ARRAY_TAG:
                raise EncodeError(f"{where}: the key {ARRAY_TAG!r} is reserved")
            out[key] = _plain(value, f"{where}[{key!r}]")
        return out
    if isinstance(obj, (list, tuple)):
        return [_plain(v, f"{where}[{i}]") for i, v in enumerate(obj)]
    raise EncodeError(f"{where}: values of type {type(obj).__name__} cannot be stored "
                      "(use numbers, strings, lists, dicts or numpy arrays)")


def canonical_json(obj, *, where: str = "value", allow_nan: bool = True) -> str:
    """The one text of ``obj``: sorted keys, no spaces, arrays tagged.

    Examples
    --------
    >>> canonical_json({"b": (1, 2.5), "a": np.float64(0.1)})
    '{"a":0.1,"b":[1,2.5]}'
    """
    plain = _plain(obj, where)
    try:
        return json.dumps(plain, sort_keys=True, separators=(",", ":"), ensure_ascii=False,
                          allow_nan=allow_nan)
    except ValueError as exc:  # NaN or infinity with allow_nan=False
        raise EncodeError(f"{where}: {exc}") from None


def _restore(obj):
    if isinstance(obj, dict):
        if len(obj) == 1 and ARRAY_TAG in obj:
            raw = base64.b64decode(obj[ARRAY_TAG].encode("ascii"), validate=True)
            return np.lib.format.read_array(io.BytesIO(raw), allow_pickle=False)
        return {k: _restore(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_restore(v) for v in obj]
    return obj


def decode_json(text: str):
    """Inverse of :func:`canonical_json` (arrays come back as numpy arrays).

    Examples
    --------
    >>> decode_json(canonical_json({"x": np.arange(3)}))["x"]
    array([0, 1, 2])
    """
    return _restore(json.loads(text))


def roundtrip(obj, *, where: str = "value"):
    """``obj`` exactly as the store would give it back (tuples become lists, and so on)."""
    return decode_json(canonical_json(obj, where=where))


def digest(text: str) -> str:
    """SHA-256 hex digest of ``text`` (UTF-8)."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()

