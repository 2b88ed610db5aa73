"""The one JSON sanitizer of the package (result.json, sweep.json, the API's Result.data).

``jsonable(value)``: a copy that ``json.dumps`` writes as standard JSON -- mappings to dicts
with string keys, tuples/lists/NumPy arrays to lists, NumPy scalars to Python ones, and every
non-finite float (nan, +-inf, which standard JSON cannot hold) to None (null). A failed
solve's NaN residual is therefore null in result.json, and read back as None.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np


def jsonable(value):
    """JSON-safe copy: numpy to Python, non-finite floats to None (see the module)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value
