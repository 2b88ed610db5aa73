"""The problem file: safe loading, overrides, validation into the typed ``Problem`` (SI).

A problem is a YAML document (see ``problems/xv15.yaml`` for the annotated reference and
docs/problem_file.md for every key). It is read with ``yaml.safe_load`` only, may be edited
through dotted paths (``get``, ``set_path``, ``apply_overrides``: the ``--set path=value`` of
the command line), and is validated into a frozen ``Problem`` whose numbers are all SI and
whose per-element arrays are evaluated at the element midpoints.

The parts: rotornlp.schema declares every key once (type, unit, bounds, default, doc; the
JSON Schema and the reference page come from it); rotornlp.problem_document holds the raw
document (reading, dotted paths, allowed keys) and the readers that take each key's type and
bounds from that declaration; rotornlp.problem_validate and rotornlp.problem_operating hold
the rules between keys; rotornlp.problem_types the dataclasses. This module is the facade:
``load_problem`` and the public names of all of them.

Units. Inside the package everything is SI (m, kg, s, N, rad). In the YAML a key says its unit
by its suffix and is converted at load time:

    *_deg -> rad (x pi/180)          rpm, *_rpm -> rad/s (x 2 pi / 60)
    *_kt  -> m/s (x 1852/3600)       *_ft -> m (x 0.3048)
    *_r_R -> m (x rotor radius)      *_m, *_kg, *_kg_m, *_m_s, ... are already SI

Tables are ``{r_R: [...], <value key>: [...]}`` with the abscissa r/R (dimensionless) and the
value unit named by its key (``m``, ``t_c``, ``deg``).

Element layout. The beam runs along the (preconed) reference line from the root cutout
r = root_offset_r_R R to the tip r = R in ``blade.elements`` equal elements; r is the distance
along the reference line from the centre of rotation, the precone pivot being at the centre
(a point at r sits at r b1, b1 = cos(beta0) a1 + sin(beta0) a3). Every per-element quantity is
one value per element, at its midpoint (tables are interpolated linearly there). Per-element
YAML fields accept a single number (same for all elements) or a list of ``elements`` numbers.

Errors. Every validation failure raises ``rotornlp.errors.ProblemError(dotted_path, message)``
for the first problem found (document order, unknown keys first).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

from rotornlp.errors import ProblemError
from rotornlp.problem_document import apply_overrides, get, read_document, set_path
from rotornlp.problem_operating import ISA_ALTITUDE_RANGE, linear_solver_available
from rotornlp.problem_types import (
    Airfoil,
    Condition,
    Constraints,
    Design,
    DesignVariable,
    FrequencyPlacement,
    Inflow,
    Layup,
    LumpedMass,
    Objective,
    Problem,
    SolverOptions,
    Table,
    WhirlFlutter,
    WingMode,
)
from rotornlp.problem_validate import validate
from rotornlp.schema import (
    AIRFOIL_MODELS,
    DEGREE,
    DESIGN_GROUPS,
    DESIGN_NAMES,
    FE_MESHES,
    FOOT,
    KNOT,
    LAYUP_FAMILIES,
    LINEAR_SOLVERS,
    METRICS,
    MODE_SYSTEMS,
    MODE_TYPES,
    PROBLEM,
    RPM,
    SECTION_KEYS,
    SECTION_MODELS,
    STUDIES,
    STUDY_PRESETS,
    TRIM_MODES,
)

__all__ = [
    # the document and its validation
    "load_problem", "read_document", "get", "set_path", "apply_overrides", "ProblemError",
    "PROBLEM", "linear_solver_available", "ISA_ALTITUDE_RANGE",
    # the validated problem
    "Problem", "Airfoil", "Condition", "Constraints", "Design", "DesignVariable",
    "FrequencyPlacement", "Inflow", "Layup", "LumpedMass", "Objective", "SolverOptions",
    "Table", "WhirlFlutter", "WingMode",
    # units and vocabularies
    "DEGREE", "RPM", "KNOT", "FOOT", "DESIGN_GROUPS", "DESIGN_NAMES", "STUDY_PRESETS",
    "STUDIES", "LAYUP_FAMILIES", "METRICS", "TRIM_MODES", "SECTION_MODELS", "AIRFOIL_MODELS",
    "SECTION_KEYS", "FE_MESHES", "LINEAR_SOLVERS", "MODE_TYPES", "MODE_SYSTEMS",
]


def load_problem(path_or_dict, overrides: Iterable[str] = (), source: str | None = None
                 ) -> Problem:
    """Read (``yaml.safe_load``), override (``path=value``), validate -> ``Problem`` (SI).

    ``path_or_dict``: a file path or an already-parsed document (it is not modified);
    ``source``: the file a document came from (files it names, e.g. C81 tables, are relative
    to its folder; default: the path given, or the working folder for a document).
    Raises ProblemError(dotted_path, message) on any bad input.
    """
    if isinstance(path_or_dict, (str, Path)):
        source = str(path_or_dict)
        doc = read_document(path_or_dict)
    elif isinstance(path_or_dict, Mapping):
        doc = dict(path_or_dict)
    else:
        kind = type(path_or_dict).__name__
        raise ProblemError("", f"expected a file path or a mapping, got {kind}")
    doc = apply_overrides(doc, overrides)
    return validate(doc, source)

