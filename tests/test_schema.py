"""The problem-file schema declared once (rotornlp.schema): the committed reference page and
JSON Schema are the generated ones, the shipped problem files pass the JSON Schema, the
bad-input corpus fails it wherever one key can tell (naming the same YAML path as the
validation), and the validation and the JSON Schema enforce the same declared bounds.

The JSON Schema sees the document as an editor's YAML language server does. PyYAML (YAML
1.1) reads ``1e-10`` (no dot) as text, YAML 1.2 as a number, and rotornlp accepts it as a
number: such strings are turned into numbers before the JSON Schema judges a document."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import jsonschema
import pytest
import yaml
from test_problem_cli import EXPECTED_PATHS

from rotornlp.errors import ProblemError
from rotornlp.problem import load_problem, read_document
from rotornlp.schema import PROBLEM, Field, MapOf, Section
from rotornlp.schema.__main__ import main
from rotornlp.schema.export import json_schema, json_schema_text, markdown

ROOT = Path(__file__).resolve().parents[1]
BAD = ROOT / "tests" / "bad_problems"
SHIPPED = sorted((ROOT / "problems").glob("*.yaml")) + [BAD / "valid_base.yaml"]
VALIDATOR = jsonschema.Draft7Validator(json_schema())
_FLOAT_TEXT = re.compile(r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*$")

# the corpus files the JSON Schema rejects: a type, a range, an unknown key, a choice, a
# required key or an empty mapping -- what one key (or one mapping's keys) can tell
SCHEMA_TELLS = {
    "bad_01_unknown_top_key.yaml", "bad_02_unknown_nested_key.yaml",
    "bad_03_missing_radius.yaml", "bad_04_text_for_number.yaml",
    "bad_05_radius_negative.yaml", "bad_06_negative_wall_thickness.yaml",
    "bad_07_ply_angle_out_of_range.yaml", "bad_12_weight_negative.yaml",
    "bad_19_altitude_outside_atmosphere.yaml", "bad_20_rpm_zero.yaml",
    "bad_22_ct_sigma_nonphysical.yaml", "bad_25_unknown_study.yaml",
    "bad_31_modulus_zero.yaml", "bad_33_mach_cap_above_one.yaml",
    "bad_34_lumped_mass_beyond_tip.yaml", "bad_36_elements_boolean.yaml",
    "bad_37_elements_fractional.yaml", "bad_38_unknown_linear_solver.yaml",
    "bad_40_no_conditions.yaml", "bad_41_section_not_mapping.yaml",
    "bad_43_top_level_list.yaml", "bad_44_empty_file.yaml",
}
# the corpus files the JSON Schema cannot judge: rules between keys, or between a key and
# what the model computes (they are valid JSON-Schema-wise; only --check refuses them)
CROSS_FIELD = {
    "bad_08_box_larger_than_airfoil.yaml": "the box against the chord and thickness tables",
    "bad_09_box_wider_than_chord.yaml": "the box against the chord table",
    "bad_10_thin_wall_ratio.yaml": "wall thickness over box height",
    "bad_11_walls_fill_box.yaml": "two walls against the box width",
    "bad_13_weights_all_zero.yaml": "a sum over the weights",
    "bad_14_weight_unknown_condition.yaml": "a weight names a condition of another block",
    "bad_15_element_list_wrong_length.yaml": "list length against blade.elements",
    "bad_16_table_not_monotone.yaml": "order of the items of r_R",
    "bad_17_table_too_short.yaml": "table span against the element midpoints",
    "bad_18_twist_not_relative_075.yaml": "the twist table interpolated at r/R 0.75",
    "bad_21_supersonic_tip.yaml": "rpm, radius, airspeed and altitude together (tip Mach)",
    "bad_23_collective_trim_with_ct_sigma.yaml": "ct_sigma against trim",
    "bad_24_efficiency_in_hover.yaml": "metric against the airspeed",
    "bad_26_free_with_preset.yaml": "design.free against design.study",
    "bad_27_missing_bounds.yaml": "bounds required by the study",
    "bad_28_baseline_outside_bounds.yaml": "bounds against the baseline",
    "bad_29_bounds_reversed.yaml": "lower against upper",
    "bad_30_explicit_layup_free_ply.yaml": "the study against the layup family",
    "bad_32_poisson_not_positive_definite.yaml": "the compliance of all moduli together",
    "bad_35_aero_span_inboard_of_root.yaml": "aero_span_r_R against root_offset_r_R",
    "bad_39_tsai_wu_element_out_of_range.yaml": "an element index against blade.elements",
    "bad_46_linear_solver_unavailable.yaml": "which libraries this Ipopt loads",
    "bad_47_rpm_bounds_reversed.yaml": "lower against upper",
}
# refused by the YAML reader itself (an editor's YAML parser flags them too), never a document
NOT_A_DOCUMENT = {
    "bad_42_yaml_syntax_error.yaml": "YAML syntax",
    "bad_45_duplicate_key.yaml": "a duplicate key (PyYAML keeps the last one silently)",
    "bad_48_duplicate_condition.yaml": "a duplicate key (PyYAML keeps the last one silently)",
    "bad_49_python_tag.yaml": "a Python tag (refused by the safe loader)",
}


def _as_editor_reads(node):
    """The document with PyYAML's float-like text (``1e-10``) as numbers (YAML 1.2)."""
    if isinstance(node, dict):
        return {k: _as_editor_reads(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_as_editor_reads(v) for v in node]
    if isinstance(node, str) and _FLOAT_TEXT.match(node):
        return float(node)
    return node


def _error_path(error) -> str:
    """Dotted YAML path of a JSON Schema error, the offending key included for unknown and
    missing keys (as rotornlp's errors name it)."""
    path = [str(p) for p in error.absolute_path]
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        known = error.schema.get("properties", {})
        path.append(next(k for k in error.instance if k not in known))
    elif error.validator == "required":
        path.append(next(k for k in error.validator_value if k not in error.instance))
    return ".".join(path)


def test_reference_page_is_generated():
    """docs/problem_file.md is `python -m rotornlp.schema --markdown` (regenerate it)."""
    assert (ROOT / "docs" / "problem_file.md").read_text() == markdown()


def test_json_schema_is_generated_and_valid():
    """docs/problem.schema.json is `python -m rotornlp.schema --json-schema`, a valid
    draft-07 schema (the YAML language server supports draft-07 and below)."""
    assert (ROOT / "docs" / "problem.schema.json").read_text() == json_schema_text()
    jsonschema.Draft7Validator.check_schema(json.loads(json_schema_text()))


def test_command_line_writes_both(capsys):
    assert main(["--markdown"]) == 0
    assert capsys.readouterr().out == markdown()
    assert main(["--json-schema"]) == 0
    assert json.loads(capsys.readouterr().out) == json_schema()


def test_xv15_names_the_schema_for_editors():
    line = "# yaml-language-server: $schema=../docs/problem.schema.json"
    assert line in (ROOT / "problems" / "xv15.yaml").read_text().splitlines()


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_problem_files_pass_the_json_schema(path):
    errors = [f"{_error_path(e)}: {e.message}" for e in
              VALIDATOR.iter_errors(_as_editor_reads(read_document(path)))]
    assert errors == []
    load_problem(path)  # and the validation (a file the JSON Schema passes but rotornlp not
    # would be a schema too weak to trust; the other way round one too strict)


def test_corpus_is_classified():
    """Every bad file is in exactly one table above (a new case must be placed)."""
    files = {p.name for p in BAD.glob("bad_*.yaml")}
    tables = [SCHEMA_TELLS, set(CROSS_FIELD), set(NOT_A_DOCUMENT)]
    assert sum(len(t) for t in tables) == len(files)
    assert set().union(*tables) == files


@pytest.mark.parametrize("name", sorted(SCHEMA_TELLS))
def test_json_schema_rejects_what_one_key_tells(name):
    """Rejected, and the best error names the path rotornlp's --check names (or its
    parent mapping for a missing/unknown key, the key itself then appended)."""
    doc = yaml.safe_load((BAD / name).read_text())
    errors = list(VALIDATOR.iter_errors(_as_editor_reads(doc)))
    assert errors, name
    expected = EXPECTED_PATHS[name]
    if expected == "<file>":  # not a mapping at the top: the root
        expected = ""
    found = _error_path(jsonschema.exceptions.best_match(errors))
    assert found == expected or found.startswith(expected + "."), (found, expected)


@pytest.mark.parametrize("name", sorted(CROSS_FIELD))
def test_json_schema_cannot_judge_cross_field_rules(name):
    """Valid for the JSON Schema (only --check refuses it: ``CROSS_FIELD`` says why)."""
    doc = yaml.safe_load((BAD / name).read_text())
    assert list(VALIDATOR.iter_errors(_as_editor_reads(doc))) == []
    with pytest.raises(ProblemError):
        load_problem(BAD / name)


@pytest.mark.parametrize("name", sorted(NOT_A_DOCUMENT))
def test_not_a_document(name):
    with pytest.raises(ProblemError) as err:
        read_document(BAD / name)
    assert err.value.path == str(BAD / name)


def _bounded_fields(spec, doc, path=()):
    """(path, Field) of every number/integer/per-element key present in ``doc`` whose
    declaration has a bound."""
    if isinstance(spec, Field):
        if spec.kind in ("number", "integer", "per_element") and spec.limits.keys() & {
                "gt", "ge", "lt", "le"}:
            yield path, spec
        return
    if not isinstance(doc, dict) or not isinstance(spec, (Section, MapOf)):
        return
    for key, value in doc.items():
        sub = spec.fields.get(key) if isinstance(spec, Section) else spec.item
        if sub is not None:
            yield from _bounded_fields(sub, value, (*path, key))


XV15_DOC = read_document(ROOT / "problems" / "xv15.yaml")
# read only with another airfoil model or only when the section lacks the coefficient: the
# validation does not see a value there, the JSON Schema still checks its range
UNREAD = (("airfoil", "c81"), ("airfoil", "section_data", "defaults"))
BOUNDED = [(p, f) for p, f in _bounded_fields(PROBLEM, XV15_DOC)
           if not any(p[:len(u)] == u for u in UNREAD)]


def _beyond(spec: Field) -> list[float]:
    """A value just outside each declared bound (on an exclusive bound: the bound itself)."""
    out = []
    step = 1 if spec.kind == "integer" else None
    for key, sign in (("gt", 0), ("ge", -1), ("lt", 0), ("le", 1)):
        bound = getattr(spec, key)
        if bound is None:
            continue
        delta = step or max(1e-6, 1e-6 * abs(bound))
        out.append(bound + sign * delta)
    return out


def test_the_bounded_keys_are_many():
    """Guard on the walk below: most of the file's numbers have declared bounds."""
    assert len(BOUNDED) > 100


@pytest.mark.parametrize(("path", "spec"), BOUNDED, ids=[".".join(p) for p, _ in BOUNDED])
def test_validation_and_json_schema_share_the_bounds(path, spec):
    """A value just beyond a declared bound: rotornlp names that key (its declared bound,
    read by the validation) and the JSON Schema rejects it at that key -- one declaration
    for both. A value of an integer key is an integer; math.nextafter of an exclusive
    bound is inside and accepted by both."""
    for value in _beyond(spec):
        doc = json.loads(json.dumps(XV15_DOC))  # deep copy
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = int(value) if spec.kind == "integer" else value
        with pytest.raises(ProblemError) as err:
            load_problem(doc, source=str(ROOT / "problems" / "xv15.yaml"))
        assert err.value.path == ".".join(path), (value, err.value)
        errors = list(VALIDATOR.iter_errors(doc))
        assert len(errors) == 1, errors
        assert _error_path(jsonschema.exceptions.best_match(errors)) == ".".join(path)
    exclusive = [(b, d) for b, d in ((spec.gt, math.inf), (spec.lt, -math.inf))
                 if b is not None and spec.kind != "integer"]
    for bound, toward in exclusive:
        doc = json.loads(json.dumps(XV15_DOC))
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = math.nextafter(bound, toward)
        assert [".".join(map(str, e.absolute_path)) for e in VALIDATOR.iter_errors(doc)] == []


def _optional_keys(spec, doc, path=()):
    """Paths of the keys present in ``doc`` whose declaration is not required."""
    if not isinstance(doc, dict) or not isinstance(spec, (Section, MapOf)):
        return
    for key, value in doc.items():
        sub = spec.fields.get(key) if isinstance(spec, Section) else spec.item
        if sub is None:
            continue
        if not sub.required:
            yield (*path, key)
        yield from _optional_keys(sub, value, (*path, key))


OPTIONAL = [p for p in _optional_keys(PROBLEM, XV15_DOC)
            if not any(p[:len(u)] == u for u in UNREAD)]


def _outcome(doc):
    try:
        load_problem(doc, source=str(ROOT / "problems" / "xv15.yaml"))
    except ProblemError as error:
        return error.path
    return "valid"


@pytest.mark.parametrize("path", OPTIONAL, ids=[".".join(p) for p in OPTIONAL])
def test_null_is_absent_for_an_optional_key(path):
    """``key: null`` on a key that is not required is the key deleted, for rotornlp and for
    the JSON Schema alike (the same outcome: valid, or the same error paths -- a rule
    between keys may still need it, e.g. one spelling of the rotor speed)."""
    nulled = json.loads(json.dumps(XV15_DOC))
    deleted = json.loads(json.dumps(XV15_DOC))
    for doc, edit in ((nulled, "null"), (deleted, "delete")):
        node = doc
        for key in path[:-1]:
            node = node[key]
        if edit == "null":
            node[path[-1]] = None
        else:
            del node[path[-1]]
    def flagged(doc):
        return sorted(".".join(map(str, e.absolute_path)) for e in VALIDATOR.iter_errors(doc))

    assert flagged(nulled) == flagged(deleted)
    assert _outcome(nulled) == _outcome(deleted)


# documents that together use every declared key: xv15.yaml and edits of it for the keys it
# leaves out (another airfoil model, an explicit layup, other unit spellings, ...)
VARIANTS = [
    [],
    ["airfoil.model=c81", "description=text"],
    ["section.layup={family: explicit, walls_deg: {top: [10, -10], bottom: [0], leading: [45],"
     " trailing: [45]}}", "design.study=custom", "design.free={twist: true}",
     "design.bounds.twist_deg={lower: -25, upper: 45}"],
    ["conditions.hover={trim: thrust, thrust_N: 30000, omega_rad_s: 59, airspeed_m_s: 0, "
     "altitude_m: 0, collective_deg: 10}", "constraints.alpha_max_deg={hover: 12}",
     "whirl_flutter.altitude_m=null", "whirl_flutter.altitude_ft=0",
     "whirl_flutter.wing.modes.beam.generalized_mass=100",
     "constraints.stability.max_real_part=0",
     "constraints.frequency_placement.conditions=[hover]",
     "solver.ipopt={tol: 1e-8, acceptable_tol: 1e-6, acceptable_iter: 5, constr_viol_tol: 1e-8,"
     " dual_inf_tol: 1, compl_inf_tol: 1e-4, max_iter: 100, max_cpu_time: 100, linear_solver: "
     "mumps, print_level: 0, mu_strategy: adaptive, mu_init: 0.1, nlp_scaling_method: "
     "gradient-based, bound_push: 0.01, bound_frac: 0.01, hessian_approximation: exact, "
     "warm_start_init_point: 'no', honor_original_bounds: 'yes'}"],
]


def _declared_fields(spec, path=""):
    if isinstance(spec, Field):
        yield path, spec
    elif isinstance(spec, Section):
        for key, sub in spec.fields.items():
            yield from _declared_fields(sub, f"{path}.{key}" if path else key)
    else:
        yield from _declared_fields(spec.item, f"{path}.<item>")


def test_every_declared_key_is_read(monkeypatch):
    """The validation looks up the declaration of every declared key (Node.field / the
    typed readers) over VARIANTS: no key is declared and then ignored. (The other way round,
    a reader of an undeclared key or of the wrong kind raises TypeError.)"""
    from rotornlp.problem_document import Node

    seen = set()
    lookup = Node.declaration

    def recording(node, key):
        found = lookup(node, key)
        seen.add(id(found))
        return found

    monkeypatch.setattr(Node, "declaration", recording)  # the readers, not the key check
    for overrides in VARIANTS:
        load_problem(ROOT / "problems" / "xv15.yaml", overrides)
    unread = [path for path, spec in _declared_fields(PROBLEM) if id(spec) not in seen]
    assert unread == []


SPELLING_CASES = [
    # (overrides, path rotornlp names): a quantity given twice, or not at all
    (["conditions.hover.omega_rad_s=59.2"], "conditions.hover.omega_rad_s"),
    (["conditions.hover.rpm=null"], "conditions.hover.rpm"),
    (["conditions.cruise.airspeed_m_s=154"], "conditions.cruise.airspeed_m_s"),
    (["conditions.cruise.altitude_ft=null"], "conditions.cruise.altitude_ft"),
    (["whirl_flutter.altitude_ft=0"], "whirl_flutter.altitude_ft"),
]


@pytest.mark.parametrize(("overrides", "path"), SPELLING_CASES,
                         ids=[o[0] for o, _ in SPELLING_CASES])
def test_one_spelling_of_a_quantity(overrides, path):
    """One of several unit spellings (Spelling of the declaration): given twice or missing,
    rotornlp names the key and the JSON Schema rejects the mapping; the other spelling
    alone is valid for both."""
    from rotornlp.problem import apply_overrides

    doc = apply_overrides(XV15_DOC, overrides)
    with pytest.raises(ProblemError) as err:
        load_problem(doc, source=str(ROOT / "problems" / "xv15.yaml"))
    assert err.value.path == path
    parent = path.rsplit(".", 1)[0]
    assert [".".join(map(str, e.absolute_path)) for e in VALIDATOR.iter_errors(doc)] == [parent]


def test_the_other_spelling_is_valid():
    from rotornlp.problem import apply_overrides

    doc = apply_overrides(XV15_DOC, ["conditions.hover.rpm=null",
                                     "conditions.hover.omega_rad_s=59.166661",
                                     "conditions.cruise.altitude_ft=null",
                                     "conditions.cruise.altitude_m=7620",
                                     "whirl_flutter.altitude_m=null",
                                     "whirl_flutter.altitude_ft=0"])
    assert list(VALIDATOR.iter_errors(doc)) == []
    problem = load_problem(doc, source=str(ROOT / "problems" / "xv15.yaml"))
    # 565 rpm = 59.1667 rad/s; 25,000 ft = 7620 m (international foot): the same conditions
    assert problem.condition("hover").rpm == pytest.approx(565.0, rel=1e-6)
    assert problem.condition("cruise").altitude == pytest.approx(7620.0, abs=1e-9)
