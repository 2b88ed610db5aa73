"""The problem-file schema written out: a JSON Schema (draft-07) for editors and the reference
page (markdown), both from the one declaration ``rotornlp.schema.PROBLEM``.

JSON Schema carries what one key can tell (types, ranges, choices, required keys, unknown
keys); the rules between keys (lengths equal to blade.elements, condition names, ...) are only
in rotornlp.problem's validation and are named in the descriptions.
"""

from __future__ import annotations

import json

from rotornlp.schema import (
    BOUND_PAIR,
    KINDS,
    MODE_NAME_PATTERN,
    PROBLEM,
    Field,
    MapOf,
    Section,
    Spelling,
)

_BOUND_KEYWORDS = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum",
                   "le": "maximum"}


def _bounded(kind: str, spec: Field) -> dict:
    out: dict = {"type": kind}
    for key, keyword in _BOUND_KEYWORDS.items():
        value = getattr(spec, key)
        if value is not None:
            out[keyword] = value
    return out


def _number_list(spec: Field) -> dict:
    out = {"type": "array", "items": _bounded("number", spec)}
    if spec.length is not None:
        out["minItems"] = out["maxItems"] = spec.length
    elif spec.min_length > 1:
        out["minItems"] = spec.min_length
    return out


def _value_schema(spec: Field) -> dict:
    """JSON Schema of one Field's value (what the key alone can tell)."""
    kind = spec.kind
    if kind in ("number", "integer"):
        return _bounded(kind, spec)
    if kind == "boolean":
        return {"type": "boolean"}
    if kind == "text":
        return {"type": "string"}
    if kind == "choice":
        return {"enum": list(spec.choices)}
    if kind == "numbers":
        return _number_list(spec)
    if kind == "per_element":
        number_ = _bounded("number", spec)
        return {"anyOf": [number_, {"type": "array", "items": number_, "minItems": 1}]}
    if kind == "per_condition":
        value = _value_schema(spec.item)
        return {"anyOf": [value, {"type": "object", "additionalProperties": value}]}
    if kind == "bounds":
        return {"anyOf": [{"type": "array", "items": {"type": "number"}, "minItems": 2,
                           "maxItems": 2}, json_schema_of(BOUND_PAIR)]}
    if kind == "angles":
        angle = _bounded("number", spec)
        return {"anyOf": [angle, {"type": "array", "minItems": 1, "items": {
            "anyOf": [angle, {"type": "array", "items": angle, "minItems": 1}]}}]}
    if kind == "names":
        return {"anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}]}
    if kind == "elements":
        return {"anyOf": [{"enum": ["root", "all"]},
                          {"type": "array", "minItems": 1,
                           "items": {"type": "integer", "minimum": 0}}]}
    if kind == "mode_names":
        return {"type": "array", "minItems": 1,
                "items": {"type": "string", "pattern": MODE_NAME_PATTERN}}
    raise ValueError(f"unknown field kind {kind!r}")


def _describe(spec) -> str:
    text_ = spec.doc
    if isinstance(spec, Field):
        if spec.unit:
            text_ += f" [{spec.unit}]"
        if spec.default is not None:
            text_ += f" (default {_show(spec.default)})"
    return text_


def _spelling_schema(spelling: Spelling) -> dict:
    """Exactly one of the spelling's keys given (not null), or at most one if not required
    (on a mapping; a null Section is absent)."""
    given = [{"required": [k], "properties": {k: {"not": {"type": "null"}}}}
             for k in spelling.keys]
    if spelling.required:
        rule = {"oneOf": given}
    else:
        rule = {"not": {"anyOf": [{"allOf": [a, b]} for i, a in enumerate(given)
                                  for b in given[i + 1:]]}}
    return {"if": {"type": "object"}, "then": rule}


def _or_null(schema: dict) -> dict:
    """``schema`` or null: YAML ``null`` is the same as absent for a key not required."""
    if "anyOf" in schema:
        return {**schema, "anyOf": [*schema["anyOf"], {"type": "null"}]}
    if "enum" in schema:
        return {**schema, "enum": [*schema["enum"], None]}
    return {**schema, "type": [schema["type"], "null"]}


def json_schema_of(spec) -> dict:
    """JSON Schema (draft-07) of a declaration (null allowed where the key is optional)."""
    if isinstance(spec, Field):
        out = _value_schema(spec)
    elif isinstance(spec, Section):
        out = {"type": "object",
               "properties": {k: json_schema_of(v) for k, v in spec.fields.items()},
               "additionalProperties": False}
        required = [k for k, v in spec.fields.items() if v.required]
        if required:
            out["required"] = required
        if spec.spellings:
            out["allOf"] = [_spelling_schema(s) for s in spec.spellings]
        if spec.shorthand:
            out = {"anyOf": [{"type": "boolean"}, out]}
    elif isinstance(spec, MapOf):
        out = {"type": "object", "additionalProperties": json_schema_of(spec.item)}
        if spec.required:
            out["minProperties"] = 1
    else:
        out = {"type": "array", "items": json_schema_of(spec.item)}
        if spec.required:
            out["minItems"] = 1
    return {"description": _describe(spec), **(out if spec.required else _or_null(out))}


def json_schema() -> dict:
    """The JSON Schema of a problem file (docs/problem.schema.json)."""
    return {"$schema": "http://json-schema.org/draft-07/schema#",
            "title": "rotornlp problem file",
            **json_schema_of(PROBLEM)}


def json_schema_text() -> str:
    return json.dumps(json_schema(), indent=1) + "\n"


# ---------------------------------------------------------------------------------------------
# reference page
# ---------------------------------------------------------------------------------------------
def _show(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    if value == "":
        return "''"
    return str(value)


def _range(spec: Field) -> str:
    if spec.kind == "choice":
        return ", ".join(f"`{c}`" for c in spec.choices)
    parts = []
    for key, sign in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        value = getattr(spec, key)
        if value is not None:
            parts.append(f"{sign} {_show(float(value))}")
    if spec.length is not None:
        parts.append(f"{spec.length} values")
    elif spec.kind == "numbers" and spec.min_length > 1:
        parts.append(f">= {spec.min_length} values")
    return ", ".join(parts)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _rows(spec, path: str, out: list) -> None:
    if isinstance(spec, Field):
        item = spec.item or spec
        kind = (f"{KINDS[item.kind]}, or {{condition: {KINDS[item.kind]}}}" if spec.item
                else KINDS[spec.kind])
        need = "required" if spec.required else (
            f"`{_show(spec.default)}`" if spec.default is not None else "")
        out.append(f"| `{path}` | {kind} | {item.unit or spec.unit} | {_cell(_range(item))} | "
                   f"{need} | {_cell(spec.doc)} |")
        return
    if isinstance(spec, Section):
        if path:
            what = "mapping" + (" or true/false" if spec.shorthand else "")
            doc = spec.doc + "".join(
                f"; {s.label}: {'one' if s.required else 'at most one'} of "
                + ", ".join(f"`{k}`" for k in s.keys) for s in spec.spellings)
            out.append(f"| `{path}` | {what} | | | {'required' if spec.required else ''} | "
                       f"{_cell(doc)} |")
        for key, sub in spec.fields.items():
            _rows(sub, f"{path}.{key}" if path else key, out)
        return
    kind = "mapping of names" if isinstance(spec, MapOf) else "list"
    need = "required" if spec.required else ""
    out.append(f"| `{path}` | {kind} | | | {need} | {_cell(spec.doc)} |")
    _rows(spec.item, f"{path}.<name>" if isinstance(spec, MapOf) else f"{path}[i]", out)


_HEADER = ["| key | type | unit | range | default | description |",
           "|---|---|---|---|---|---|"]


def markdown() -> str:
    """The reference page of the problem file (docs/problem_file.md): one table per block."""
    lines = [
        "# The problem file: reference",
        "",
        "<!-- generated by `python -m rotornlp.schema --markdown > docs/problem_file.md`; "
        "do not edit -->",
        "",
        "Every key of a rotornlp problem file (YAML), from the one declaration in "
        "`rotornlp/schema/__init__.py`. `problems/xv15.yaml` is the annotated example. "
        "Units are those of the YAML value (converted to SI at load time); ranges are "
        "checked on every number; a required key has no default; `null` is the same as "
        "absent. Rules between keys (list lengths equal to `blade.elements`, condition "
        "names, the box inside the airfoil, one spelling of rotor speed, airspeed and "
        "altitude, ...) are checked by `rotornlp.problem` and are named in the "
        "descriptions. `<name>` is a name of your choice (a condition, a wing mode, an "
        "airfoil section), `[i]` an item of a list. The same declaration gives the JSON "
        "Schema `docs/problem.schema.json` for editors (see the README).",
        "",
        "## Top level",
        "",
        *_HEADER,
    ]
    blocks = []
    for key, spec in PROBLEM.fields.items():
        if isinstance(spec, Field):
            _rows(spec, key, lines)
        else:
            blocks.append((key, spec))
    lines.append("")
    for key, spec in blocks:
        lines += [f"## `{key}`", "", spec.doc[:1].upper() + spec.doc[1:] + ".", "", *_HEADER]
        _rows(spec, key, lines)
        lines.append("")
    return "\n".join(lines)
