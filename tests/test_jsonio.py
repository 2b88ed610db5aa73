"""rotornlp.jsonio.jsonable: the one JSON sanitizer (result.json, sweep.json, Result.data)."""

from __future__ import annotations

import json
import math

import numpy as np

from rotornlp.jsonio import jsonable


def test_standard_json_with_non_finite_values_as_null():
    value = {"a": np.array([1.0, np.nan, np.inf]), 2: (np.float64(-math.inf), np.int64(3)),
             "flag": np.bool_(True), "text": "x", "none": None}
    clean = jsonable(value)
    # allow_nan=False: json.dumps raises on nan/inf, so this passes only for standard JSON
    text = json.dumps(clean, allow_nan=False)
    assert json.loads(text) == {"a": [1.0, None, None], "2": [None, 3], "flag": True,
                                "text": "x", "none": None}
    assert type(clean["2"][1]) is int and type(clean["a"][0]) is float


def test_finite_numbers_unchanged():
    x = np.linspace(-1.0, 1.0, 7) * 1e-300
    assert jsonable(x) == x.tolist()  # bit for bit: no rounding
