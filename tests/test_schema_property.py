"""Property: a random edit of a valid problem gives a clean ProblemError or a valid problem
whose ``--check`` report is built -- never any other exception (a traceback for the user).

Hypothesis edits problems/xv15.yaml (the document as ``yaml.safe_load`` gives it): at a
random node of the document it replaces the value (numbers of every sign and size, NaN and
infinities, text, None, booleans, lists, mappings), deletes the entry, or adds an unknown
key; up to three edits per example. Each edited document goes through
``rotornlp.api.RotorProblem`` (the schema's validation into SI, the path ``--check`` takes) and,
when valid, ``check_report`` (the baseline blade and its limits). Bounded: 80 examples,
no deadline (a validation takes ~0.1 s and a linear-solver name is probed once)."""

from __future__ import annotations

import copy
import math
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rotornlp.errors import ProblemError
from rotornlp.problem import read_document

ROOT = Path(__file__).resolve().parents[1]
DOCUMENT = read_document(ROOT / "problems" / "xv15.yaml")


def _paths(node, prefix=()):
    """Every node's path (tuples of keys and list indexes), the root excluded."""
    out = []
    if isinstance(node, dict):
        items = node.items()
    elif isinstance(node, list):
        items = enumerate(node)
    else:
        return out
    for key, value in items:
        out.append((*prefix, key))
        out += _paths(value, (*prefix, key))
    return out


PATHS = _paths(DOCUMENT)

SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(min_value=-10**6, max_value=10**6),
    st.sampled_from([0, -1, 1, 0.0, -0.0, 1e-300, 1e300, math.nan, math.inf, -math.inf]),
    st.text(max_size=12),
    st.sampled_from(["", "cus", "ply", "hover", "mumps", "ma27", "root", "all", "yes"]),
    st.none(),
    st.booleans(),
)
VALUES = st.one_of(
    SCALARS,
    st.lists(SCALARS, max_size=14),
    st.dictionaries(st.text(max_size=8), SCALARS, max_size=3),
)
EDIT = st.tuples(st.sampled_from(PATHS), st.sampled_from(["replace", "delete", "add"]),
                 VALUES)


def _apply(doc, edit) -> None:
    path, how, value = edit
    parent = doc
    for key in path[:-1]:
        try:
            parent = parent[key]
        except (KeyError, IndexError, TypeError):
            return  # an earlier edit removed or replaced this branch
    key = path[-1]
    try:
        if how == "replace":
            parent[key] = value
        elif how == "delete":
            del parent[key]
        elif isinstance(parent, dict):
            parent["unknown_key_x"] = value
        elif isinstance(parent, list):
            parent.append(value)
    except (KeyError, IndexError, TypeError):
        return


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          derandomize=True)
@given(st.lists(EDIT, min_size=1, max_size=3))
def test_random_edits_give_a_clean_error_or_a_valid_problem(edits):
    from rotornlp.api import RotorProblem

    doc = copy.deepcopy(DOCUMENT)
    for edit in edits:
        _apply(doc, edit)
    try:
        rotor = RotorProblem(doc, "edited xv15")
        text = rotor.check_report()
    except ProblemError as exc:
        line = exc.one_line()
        assert line.startswith("error: ") and "\n" not in line
        return
    assert "valid" in text
