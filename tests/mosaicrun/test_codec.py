"""The store's encoding at the extremes: exact round trips, refusals, one text per value."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mosaicrun._codec import EncodeError, canonical_json, decode_json, roundtrip
from mosaicrun._demo_tasks import line_mosaic
from mosaicrun.sweep import plan_tasks, run_tasks, task_seed

EXTREME_FLOATS = [0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1.7976931348623157e308, 0.1 + 0.2,
                  math.pi, float("inf"), float("-inf")]


def test_floats_and_ints_come_back_bit_for_bit():
    back = roundtrip({"f": EXTREME_FLOATS, "nan": float("nan"), "big": 2**70, "neg": -(2**63)})
    assert [math.copysign(1, x) for x in back["f"]] == [math.copysign(1, x) for x in EXTREME_FLOATS]
    assert back["f"] == EXTREME_FLOATS and math.isnan(back["nan"])
    assert back["big"] == 2**70 and back["neg"] == -(2**63)


@pytest.mark.parametrize("array", [
    np.array([]), np.zeros((0, 3)), np.array(7.5), np.arange(6, dtype=">i4").reshape(2, 3),
    np.asfortranarray(np.arange(6.0).reshape(2, 3)), np.array([1 + 2j, np.nan]), np.array([True, False]),
    np.array(["αβ", "x"]), np.zeros(3, dtype=[("x", "<f8"), ("n", "<i2")]),
    np.array([np.nan, -0.0, np.inf, 5e-324]),
], ids=lambda a: f"{a.dtype}{a.shape}")
def test_arrays_come_back_with_dtype_shape_and_bits(array):
    back = roundtrip({"a": array})["a"]
    assert back.dtype == array.dtype and back.shape == array.shape
    assert back.tobytes() == np.ascontiguousarray(array).tobytes()


def test_equal_values_have_one_text():
    a = {"b": [1, 2.0], "a": np.arange(3), "c": {"y": None, "x": "é"}}
    b = {"c": {"x": "é", "y": None}, "a": np.arange(3), "b": (np.int64(1), np.float32(2.0))}
    assert canonical_json(a) == canonical_json(b)
    assert canonical_json(np.asfortranarray(np.eye(3))) == canonical_json(np.eye(3))


@pytest.mark.parametrize("value, message", [
    ({"x": {1, 2}}, r"value\['x'\]: values of type set cannot be stored"),
    ({"x": np.array([None])}, "object arrays cannot be stored"),
    ({(1, 2): 3}, "is not a string"),
    ({"__ndarray__": 1}, "is reserved"),
    ({"x": object()}, "values of type object cannot"),
])
def test_unstorable_values_are_named(value, message):
    with pytest.raises(EncodeError, match=message):
        canonical_json(value)


def test_parameters_must_be_finite():
    with pytest.raises(EncodeError, match="Out of range float"):
        canonical_json({"p": float("inf")}, allow_nan=False)


json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**80), 2**80) | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=20)


@settings(max_examples=150, deadline=None)
@given(json_values)
def test_any_json_value_round_trips_to_the_same_text(value):
    text = canonical_json(value)
    assert canonical_json(decode_json(text)) == text
    assert decode_json(text) == value or value != value


def test_seeds_at_the_extremes():
    # root seeds beyond 64 bits, and task seeds always non-negative 63-bit integers
    for root in (0, 1, 2**63 - 1, 2**64 + 5, 2**200):
        s = task_seed(root, '{"x":1}')
        assert 0 <= s < 2**63
    _, tasks = plan_tasks(line_mosaic, [{"lines": 3, "trials": 1}], seed=2**100)
    assert 0 <= tasks[0].seed < 2**63
    res = run_tasks(line_mosaic, [{"lines": 1, "trials": 1}, {"lines": 2, "trials": 1}], seed=2**64,
                    progress=False)
    assert res.results[0]["crossings"].tolist() == [0] and res.results[1]["cells"][0] in (3, 4)


def test_one_task_and_many_tasks_plan_quickly_and_uniquely():
    _, tasks = plan_tasks(line_mosaic, [{"lines": 3, "trials": 1}] * 5000, seed=0)
    assert len({t.seed for t in tasks}) == len({t.key for t in tasks}) == 5000
