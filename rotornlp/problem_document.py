"""The raw problem document: safe reading, dotted paths (``get``, ``set_path``,
``apply_overrides``: the ``--set path=value`` of the command line), the allowed keys, and the
typed readers whose types, bounds, units and defaults come from the declared schema
(``rotornlp.schema.PROBLEM``).

Every failure raises ``rotornlp.errors.ProblemError(dotted_path, message)``: one line naming
the YAML path and what is wrong.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import yaml

from rotornlp.errors import ProblemError
from rotornlp.schema import PROBLEM, Field, ListOf, MapOf, Section, allowed_keys, child
from rotornlp.yamlio import describe_error, safe_load

# ---------------------------------------------------------------------------------------------
# dotted paths on the raw document
# ---------------------------------------------------------------------------------------------


def join(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


def _split(path: str) -> list[str]:
    if not isinstance(path, str) or not path.strip():
        raise ProblemError("--set", "empty path")
    parts = path.strip().split(".")
    if any(p == "" for p in parts):
        raise ProblemError(path, "malformed dotted path")
    return parts


def suggest(key: str, candidates: Iterable[str]) -> str:
    match = difflib.get_close_matches(str(key), [str(c) for c in candidates], n=1, cutoff=0.6)
    return f" (did you mean '{match[0]}'?)" if match else ""


def get(doc: Mapping, path: str):
    """Value at a dotted path of the raw document, e.g. ``get(doc, "conditions.hover.rpm")``.

    Integer segments index lists (``section.fixed_mass.lumped.0.mass_kg``). A missing entry
    raises ProblemError(path, ...).
    """
    value = doc
    walked = ""
    for part in _split(path):
        walked = join(walked, part)
        if isinstance(value, Mapping):
            if part not in value:
                raise ProblemError(walked, "no such entry" + suggest(part, value.keys()))
            value = value[part]
        elif isinstance(value, list):
            try:
                value = value[int(part)]
            except (ValueError, IndexError):
                raise ProblemError(walked, f"no such list index (list has {len(value)})") from None
        else:
            raise ProblemError(walked, "no such entry (parent is not a mapping or list)")
    return value


def set_path(doc: dict, path: str, value) -> None:
    """Set the value at a dotted path of the raw document, in place.

    An existing entry is replaced. A missing one is created (with any missing parent mappings)
    only if the schema allows that key there; under a mapping of user-chosen names (conditions,
    weights) only as the last segment (``conditions.climb={...}``), so a misspelt name in the
    middle of a path is an error. An unknown path raises ProblemError naming the first unknown
    segment, with the closest key when there is one. ``None`` (YAML
    ``null``) stands for "absent" for optional fields.
    """
    parts = _split(path)
    node, schema, walked = doc, PROBLEM, ""
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        walked = join(walked, part)
        fixed_keys = allowed_keys(schema)
        try:
            # a list in the document under a leaf of the schema (a per-element list such as
            # section.box.height_m): an integer segment indexes it, as error paths print it
            if not (isinstance(schema, Field) and isinstance(node, list)):
                schema = child(schema, part)
        except KeyError:
            if isinstance(schema, Field) and not isinstance(node, (list, dict)) and part.lstrip(
                    "-").isdigit():
                raise ProblemError(walked, "the entry is a single value, not a list: set the "
                                   "whole list instead") from None
            raise ProblemError(walked, "unknown path" + suggest(part, fixed_keys)) from None
        if isinstance(node, list):
            try:
                index = int(part)
                node[index]  # noqa: B018 -- bounds check
            except (ValueError, IndexError):
                raise ProblemError(walked, f"no such list index (list has {len(node)})") from None
            if last:
                node[index] = value
                return
            node = node[index]
            continue
        if not isinstance(node, dict):
            raise ProblemError(walked, "parent is not a mapping")
        if last:
            node[part] = value
            return
        if part not in node or node[part] is None:
            if isinstance(schema, ListOf):
                raise ProblemError(walked, "no such list")
            if part not in fixed_keys:  # a user-named entry (e.g. a condition): no typo
                raise ProblemError(walked, "no such entry" + suggest(part, node.keys()))
            node[part] = {}
        elif isinstance(node[part], bool) and isinstance(schema, Section):
            node[part] = {"enforce": node[part]}
        node = node[part]


def apply_overrides(doc: Mapping, overrides: Iterable[str] = ()) -> dict:
    """A deep copy of ``doc`` with ``path=value`` overrides applied in order.

    The value is parsed with ``yaml.safe_load`` (``0.10`` -> float, ``[1, 2]`` -> list,
    ``null`` -> None, ``true`` -> bool). Unknown paths raise ProblemError.
    """
    new = copy.deepcopy(dict(doc))
    for item in overrides:
        if not isinstance(item, str) or "=" not in item:
            raise ProblemError("--set", f"expected path=value, got {item!r}")
        path, text = item.split("=", 1)
        try:
            value = safe_load(text)
        except yaml.YAMLError:
            raise ProblemError(path.strip(), f"cannot parse value {text!r}") from None
        set_path(new, path.strip(), value)
    return new


def read_document(path: str | Path) -> dict:
    """Read a problem file with ``yaml.safe_load``; I/O and YAML errors become ProblemError."""
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ProblemError(name, f"cannot read file ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise ProblemError(name, "file is not UTF-8 text") from None
    try:
        doc = safe_load(text)  # refuses duplicate keys (rotornlp.yamlio)
    except yaml.YAMLError as exc:
        raise ProblemError(name, describe_error(exc)) from None
    if doc is None:
        raise ProblemError(name, "empty problem file")
    if not isinstance(doc, dict):
        raise ProblemError(name, f"top level must be a mapping, got {type(doc).__name__}")
    return doc


# ---------------------------------------------------------------------------------------------
# validation helpers
# ---------------------------------------------------------------------------------------------
_FLOAT_TEXT = re.compile(r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*$")


def check_keys(value, spec, path: str = "") -> None:
    """Unknown keys and non-mapping containers, whole document, before any other check."""
    if isinstance(spec, (Section, MapOf)):
        shorthand = isinstance(spec, Section) and spec.shorthand
        if value is None or (shorthand and isinstance(value, bool)):
            return
        if not isinstance(value, dict):
            what = "true/false or a mapping" if shorthand else "a mapping"
            raise ProblemError(path, f"expected {what}, got {type_name(value)}")
        for k, v in value.items():
            if not isinstance(k, str):
                raise ProblemError(join(path, k), "keys must be strings")
            try:
                sub = child(spec, k)
            except KeyError:
                raise ProblemError(join(path, k), "unknown key"
                                   + suggest(k, allowed_keys(spec))) from None
            check_keys(v, sub, join(path, k))
    elif isinstance(spec, ListOf):
        if value is None:
            return
        if not isinstance(value, list):
            raise ProblemError(path, f"expected a list, got {type_name(value)}")
        for i, item in enumerate(value):
            check_keys(item, spec.item, join(path, i))


def type_name(value) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, str):
        return f"text '{value}'"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, (int, float)):
        return f"the number {value:g}"
    return type(value).__name__


def to_float(value, path: str) -> float:
    if isinstance(value, bool) or value is None:
        raise ProblemError(path, f"expected a number, got {type_name(value)}")
    if isinstance(value, str) and _FLOAT_TEXT.match(value):
        value = float(value)  # PyYAML reads 1e-10 (no dot) as text; accept it as a number
    if not isinstance(value, (int, float)):
        raise ProblemError(path, f"expected a number, got {type_name(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise ProblemError(path, "must be a finite number")
    return value


def check_range(value: float, path: str, gt=None, ge=None, lt=None, le=None, unit="",
                note="") -> None:
    """gt < value, ge <= value, value < lt, value <= le, else ProblemError at ``path`` (the
    bounds in the YAML ``unit``; ``note`` says why, after the numbers)."""
    u = f" {unit}" if unit else ""
    why = f": {note}" if note else ""
    for bound, sign, ok in ((gt, ">", lambda b: value > b), (ge, ">=", lambda b: value >= b),
                            (lt, "<", lambda b: value < b), (le, "<=", lambda b: value <= b)):
        if bound is not None and not ok(bound):
            raise ProblemError(path, f"must be {sign} {bound:g}{u} (got {value:g}{u}){why}")


class Node:
    """A position in the raw document: value, dotted path and its declaration (``spec``,
    rotornlp.schema), with typed readers. A reader takes the kind, bounds, unit, default and
    whether the key is required from the declaration of ``key``; keyword arguments override
    them where another key decides (e.g. ``airspeed_sweep_kt.max`` > ``min``)."""

    def __init__(self, value, path: str = "", spec=PROBLEM):
        self.value = value
        self.path = path
        self.spec = spec

    def declaration(self, key):
        """The declaration (rotornlp.schema) of ``key`` under this node: every reader looks
        its key up here."""
        return child(self.spec, key)

    def field(self, key, *kinds) -> Field:
        """The declaration of ``key`` (a Field of one of ``kinds``): a reader of the wrong
        kind or an undeclared key is a programming error, never the user's."""
        spec = self.declaration(key)
        if not isinstance(spec, Field) or (kinds and spec.kind not in kinds):
            raise TypeError(f"{join(self.path, key)} is declared {spec!r}, read as {kinds}")
        return spec

    def raw(self, key, required: bool):
        present = isinstance(self.value, dict) and self.value.get(key) is not None
        if not present and required:
            raise ProblemError(join(self.path, key), "required")
        return self.value.get(key) if present else None

    def _read(self, key, kinds, required, default, limits):
        """(raw value or None, its path, default, bounds) of a declared key."""
        spec = self.field(key, *kinds)
        raw = self.raw(key, spec.required if required is None else required)
        bounds = {**spec.limits, **limits}
        return raw, join(self.path, key), spec.default if default is None else default, bounds

    def has(self, key) -> bool:
        return isinstance(self.value, dict) and self.value.get(key) is not None

    def mapping(self, key, required: bool | None = None) -> Node:
        spec = self.declaration(key)
        raw = self.raw(key, spec.required if required is None else required)
        return Node(raw if raw is not None else {}, join(self.path, key), spec)

    def items(self, key) -> list[Node]:
        """The items of a declared list (ListOf) as nodes; absent: none."""
        spec = self.declaration(key)
        raw = self.raw(key, spec.required)
        return [Node(item, join(join(self.path, key), i), spec.item)
                for i, item in enumerate(raw or [])]

    def number(self, key, required=None, default=None, **limits) -> float | None:
        raw, path, default, bounds = self._read(key, ("number",), required, default, limits)
        if raw is None:
            return default
        value = to_float(raw, path)
        check_range(value, path, **bounds)
        return value

    def integer(self, key, required=None, default=None, **limits) -> int | None:
        raw, path, default, bounds = self._read(key, ("integer",), required, default, limits)
        if raw is None:
            return default
        if isinstance(raw, bool) or not isinstance(raw, int):
            if isinstance(raw, float) and raw.is_integer():
                raw = int(raw)
            else:
                raise ProblemError(path, f"expected an integer, got {type_name(raw)}")
        check_range(float(raw), path, **bounds)
        return int(raw)

    def boolean(self, key, required=None, default=None) -> bool | None:
        raw, path, default, _ = self._read(key, ("boolean",), required, default, {})
        if raw is None:
            return default
        if not isinstance(raw, bool):
            raise ProblemError(path, f"expected true/false, got {type_name(raw)}")
        return raw

    def text(self, key, required=None, default=None) -> str | None:
        raw, path, default, _ = self._read(key, ("text", "choice"), required, default, {})
        if raw is None:
            return default
        if not isinstance(raw, str):
            raise ProblemError(path, f"expected text, got {type_name(raw)}")
        return raw

    def choice(self, key, required=None, default=None) -> str | None:
        choices = self.field(key, "choice").choices
        raw = self.text(key, required, default)
        if raw is None:
            return None
        if raw not in choices:
            raise ProblemError(
                join(self.path, key),
                f"must be one of {', '.join(choices)} (got '{raw}')" + suggest(raw, choices),
            )
        return raw

    def numbers(self, key, required=None, length=None, **limits) -> np.ndarray | None:
        raw, path, _, bounds = self._read(key, ("numbers", "per_element", "bounds"), required, None,
                                          limits)
        if raw is None:
            return None
        spec = self.field(key)
        length = spec.length if length is None else length
        if not isinstance(raw, list):
            raise ProblemError(path, f"expected a list of numbers, got {type_name(raw)}")
        if length is not None and len(raw) != length:
            raise ProblemError(path, f"expected {length} values, got {len(raw)}")
        if len(raw) < spec.min_length:
            raise ProblemError(path, f"expected at least {spec.min_length} values, got "
                                     f"{len(raw)}")
        values = []
        for i, item in enumerate(raw):
            v = to_float(item, join(path, i))
            check_range(v, join(path, i), **bounds)
            values.append(v)
        return np.array(values)

    def per_element(self, key, n: int, required=None, default=None, **limits) -> np.ndarray:
        """One number for all elements or a list of n numbers -> array (n,)."""
        raw, path, default, bounds = self._read(key, ("per_element",), required, default,
                                                limits)
        if raw is None:
            return np.full(n, float(default))
        if isinstance(raw, list):
            if len(raw) != n:
                raise ProblemError(
                    path, f"expected {n} values (one per element) or one number, got {len(raw)}"
                )
            return self.numbers(key, length=n, **limits)
        value = to_float(raw, path)
        check_range(value, path, **bounds)
        return np.full(n, value)


def suffix_choice(node: Node, label: str):
    """The quantity ``label`` of the node's Section given in one of several units (a Spelling
    of rotornlp.schema, e.g. airspeed_kt / airspeed_m_s): exactly one key (at most one when
    not required) -> (SI value, its path), or (None, None) when absent and not required. The
    bounds are each key's own (in its YAML unit)."""
    spelling = node.spec.spelling(label)
    options = spelling.keys
    given = [k for k in options if node.has(k)]
    if len(given) > 1:
        raise ProblemError(join(node.path, given[1]), f"give {label} once (also {given[0]})")
    if not given:
        if spelling.required:
            raise ProblemError(
                join(node.path, next(iter(options))),
                f"required ({label}: one of {', '.join(options)})",
            )
        return None, None
    key = given[0]
    return node.number(key, required=True) * options[key], join(node.path, key)
