"""The problem file: schema, safe loading, validation, units, and the typed ``Problem``.

A problem is a YAML document (see ``problems/xv15.yaml`` for the annotated reference). It is
read with ``yaml.safe_load`` only, may be edited through dotted paths (``get``, ``set_path``,
``apply_overrides``: the ``--set path=value`` of the command line), and is validated into a
frozen ``Problem`` whose numbers are all SI and whose per-element arrays are evaluated at the
element midpoints.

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

import copy
import difflib
import functools
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import yaml

from rotornlp.aero.atmosphere import MAXIMUM_ALTITUDE, MINIMUM_ALTITUDE, standard_atmosphere
from rotornlp.aero.tip_loss import TIP_LOSS_MODELS
from rotornlp.errors import ProblemError
from rotornlp.section.geometry import (
    THICKNESS_FORMS,
    box_inside_airfoil_margins,
    thin_wall_ratios,
)
from rotornlp.section.laminate import Material
from rotornlp.section.thinwall import (
    BALANCED_FAMILIES,
    FAMILY_ANGLES,
    LAYUP_VARY,
    WALL_NAMES,
    LayupRule,
)
from rotornlp.section.thinwall import LAYUP_FAMILIES as FAMILY_LAYUPS
from rotornlp.yamlio import describe_error, safe_load

# ---------------------------------------------------------------------------------------------
# units
# ---------------------------------------------------------------------------------------------
DEGREE = math.pi / 180.0  # rad
RPM = 2.0 * math.pi / 60.0  # rad/s per rev/min
KNOT = 1852.0 / 3600.0  # m/s (international nautical mile per hour)
FOOT = 0.3048  # m (international foot)

# ---------------------------------------------------------------------------------------------
# schema: the allowed keys of every mapping. LEAF is a value; "*" matches any (user-chosen)
# key, e.g. a condition name; ListOf(spec) is a list whose items follow spec.
# ---------------------------------------------------------------------------------------------
LEAF = None


@dataclass(frozen=True)
class ListOf:
    item: Any


DESIGN_GROUPS = (
    # name, YAML bound key, size ("element", 1, or "layup": Layup.design_size), SI factor
    ("ply_angle", "ply_angle_deg", "layup", DEGREE),
    ("twist", "twist_deg", "element", DEGREE),
    ("box_width", "box_width_m", "element", 1.0),
    ("box_height", "box_height_m", "element", 1.0),
    ("wall_thickness_horizontal", "wall_thickness_horizontal_m", "element", 1.0),
    ("wall_thickness_vertical", "wall_thickness_vertical_m", "element", 1.0),
    ("nonstructural_mass", "nonstructural_mass_kg_m", "element", 1.0),
)
DESIGN_NAMES = tuple(g[0] for g in DESIGN_GROUPS)
STUDY_PRESETS = {
    "ply": ("ply_angle",),
    "ply_twist": ("ply_angle", "twist"),
    "all": DESIGN_NAMES,
}
STUDIES = (*STUDY_PRESETS, "custom")
# the coupling families (thinwall.LayupRule.family_rule: k = 1, 2 or 4 design angles) +
# explicit fixed per-wall lists (k = 0)
LAYUP_FAMILIES = (*FAMILY_LAYUPS, "explicit")
METRICS = ("figure_of_merit", "axial_efficiency")
TRIM_MODES = ("ct_sigma", "thrust", "collective")
SECTION_MODELS = ("thin_wall", "fe")
AIRFOIL_MODELS = ("thin_airfoil", "section_data", "c81")
# airfoil.section_data keys (rotornlp.aero.sections.SectionCoefficients; *_deg -> rad) and
# their ranges
SECTION_KEYS = {
    "r_R": {"ge": 0.0, "le": 1.0},
    "t_c": {"gt": 0.0, "le": 0.5},
    "lift_slope": {"gt": 2.0, "le": 8.0, "unit": "per rad"},
    "alpha0_deg": {"ge": -15.0, "le": 15.0, "unit": "deg"},
    "cl_max": {"gt": 0.2, "le": 3.0},
    "cl_min": {"ge": -3.0, "lt": -0.1},
    "cl_max_mach_half": {"gt": 0.1, "le": 2.0},
    "cl_max_high_mach_ratio": {"gt": 0.0, "le": 1.0},
    "cd_min": {"gt": 0.0, "lt": 0.1},
    "alpha_cd_min_deg": {"ge": -15.0, "le": 15.0, "unit": "deg"},
    "cd_alpha2": {"ge": 0.0, "le": 10.0, "unit": "per rad^2"},
    "cd_separation": {"ge": 0.0, "le": 10.0},
    "cd90": {"gt": 0.5, "le": 3.0},
    "cm0": {"ge": -0.5, "le": 0.5},
    "cm_separated": {"ge": 0.0, "le": 2.0},
    "korn_kappa": {"gt": 0.5, "le": 1.1},
    "separation_angle_deg": {"ge": 10.0, "le": 60.0, "unit": "deg"},
    "separation_width_deg": {"gt": 0.5, "le": 20.0, "unit": "deg"},
}
FE_MESHES = ("crude", "refined")
LINEAR_SOLVERS = ("mumps", "spral", "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso")

_LINEAR_SOLVER_PROBE = """
import sys
import casadi as ca
x = ca.SX.sym("x", 2)
solver = ca.nlpsol("probe", "ipopt", {"x": x, "f": ca.sumsqr(x - 1.0), "g": x[0] + x[1]},
                   {"ipopt.linear_solver": sys.argv[1], "ipopt.print_level": 0,
                    "ipopt.sb": "yes", "print_time": False, "error_on_fail": False})
solver(x0=[0.0, 0.0], lbg=0.0, ubg=1.0)
sys.exit(0 if solver.stats().get("return_status") == "Solve_Succeeded" else 1)
"""


@functools.cache
def linear_solver_available(name: str) -> bool:
    """Whether Ipopt (through CasADi) loads the linear solver ``name``: a two-variable
    quadratic program solved with it in a child process (once per name and process, ~1 s;
    an HSL solver or Pardiso without its library ends with Invalid_Option there, and some
    crash the process, so never in this one). MUMPS ships with every CasADi wheel."""
    if name == "mumps":
        return True
    import subprocess
    import sys

    try:
        probe = subprocess.run([sys.executable, "-c", _LINEAR_SOLVER_PROBE, name],
                               capture_output=True, timeout=60, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return probe.returncode == 0


_IPOPT_OPTIONS = {
    # option: type (float options accept ints)
    "tol": float,
    "acceptable_tol": float,
    "acceptable_iter": int,
    "constr_viol_tol": float,
    "dual_inf_tol": float,
    "compl_inf_tol": float,
    "max_iter": int,
    "max_cpu_time": float,
    "linear_solver": str,
    "print_level": int,
    "mu_strategy": str,
    "mu_init": float,
    "nlp_scaling_method": str,
    "bound_push": float,
    "bound_frac": float,
    "hessian_approximation": str,
    "warm_start_init_point": str,
    "honor_original_bounds": str,
}

SCHEMA: dict = {
    "name": LEAF,
    "description": LEAF,
    "rotor": {
        "blades": LEAF,
        "radius": LEAF,
        "precone_deg": LEAF,
        "root_offset_r_R": LEAF,
        "reference_chord": LEAF,
        "aero_span_r_R": LEAF,
    },
    "blade": {
        "elements": LEAF,
        "chord": {"r_R": LEAF, "m": LEAF},
        "thickness_ratio": {"r_R": LEAF, "t_c": LEAF},
        "twist": {"r_R": LEAF, "deg": LEAF},
    },
    "airfoil": {
        "model": LEAF,
        "lift_slope": LEAF,
        "cd0": LEAF,
        "compressibility": LEAF,
        "mach_cap": LEAF,
        "section_data": {"defaults": {k: LEAF for k in SECTION_KEYS},
                         "sections": {"*": {k: LEAF for k in SECTION_KEYS}}},
        "c81": {"tables": ListOf({"t_c": LEAF, "file": LEAF})},
    },
    "material": {
        "name": LEAF,
        **{k: LEAF for k in ("E1", "E2", "E3", "G12", "G13", "G23", "nu12", "nu13", "nu23")},
        "density": LEAF,
        "strength": {"Xt": LEAF, "Xc": LEAF, "Yt": LEAF, "Yc": LEAF, "S": LEAF},
    },
    "section": {
        "model": LEAF,
        "fe_mesh": LEAF,
        "pretwist_in_section": LEAF,
        "layup": {
            "family": LEAF,
            "ply_angle_deg": LEAF,
            "plies_per_wall": LEAF,
            "vary": LEAF,
            "walls_deg": {w: LEAF for w in WALL_NAMES},
        },
        "box": {
            "width_m": LEAF,
            "height_m": LEAF,
            "wall_thickness_horizontal_m": LEAF,
            "wall_thickness_vertical_m": LEAF,
            "center_x2_m": LEAF,
        },
        "nonstructural_mass_kg_m": LEAF,
        "fixed_mass": {
            "distributed_kg_m": LEAF,
            "x2_m": LEAF,
            "radius_of_gyration_x2_m": LEAF,
            "radius_of_gyration_x3_m": LEAF,
            "lumped": ListOf({"r_R": LEAF, "mass_kg": LEAF, "label": LEAF}),
        },
    },
    "conditions": {
        "*": {
            "ct_sigma": LEAF,
            "rpm": LEAF,
            "omega_rad_s": LEAF,
            "airspeed_kt": LEAF,
            "airspeed_m_s": LEAF,
            "altitude_ft": LEAF,
            "altitude_m": LEAF,
            "trim": LEAF,
            "collective_deg": LEAF,
            "thrust_N": LEAF,
            "metric": LEAF,
        }
    },
    "inflow": {"radial_states": LEAF, "tip_loss": LEAF},
    "objective": {"weights": {"*": LEAF}},
    "constraints": {
        "blade_mass_max_kg": LEAF,
        "autorotational_inertia_min_kg_m2": LEAF,
        "thin_wall_ratio_max": LEAF,
        "box_inside_airfoil": {"enforce": LEAF, "clearance_m": LEAF, "thickness_form": LEAF},
        "alpha_075_max_deg": {"*": LEAF},
        "alpha_max_deg": {"*": LEAF},
        "tsai_wu_max": LEAF,
        "tsai_wu_elements": LEAF,
        "stability": {"enforce": LEAF, "max_real_part": LEAF,
                      "structural_damping": {"damping_ratio": LEAF,
                                             "reference_frequency_hz": LEAF}},
        "frequency_placement": {"enforce": LEAF, "margin_per_rev": LEAF, "modes": LEAF,
                                "conditions": LEAF},
        "shaft_torque_max_N_m": LEAF,  # a number (every condition) or {condition: N m}
        "tip_mach_max": {"*": LEAF},
        # design guards (rotornlp.guards): a number / [lower, upper] for every condition,
        # or {condition: ...}
        "elastic_twist_max_deg": LEAF,
        "torsion_frequency_min_per_rev": LEAF,
        "collective_075_range_deg": LEAF,
    },
    "design": {
        "study": LEAF,
        "free": {name: LEAF for name in DESIGN_NAMES},
        "bounds": {g[1]: LEAF for g in DESIGN_GROUPS},
        "rotor_speed": {"free": LEAF, "bounds_rpm": {"*": LEAF}},
    },
    "whirl_flutter": {  # rotornlp.stability.whirl (parsed by _whirl_flutter)
        "requirement_kt": LEAF,
        "altitude_m": LEAF,
        "altitude_ft": LEAF,
        "elastic_blades": LEAF,
        "airspeed_sweep_kt": {"min": LEAF, "max": LEAF, "step": LEAF, "tolerance": LEAF},
        "rotor": {"rpm": LEAF, "mass_kg": LEAF, "delta3_deg": LEAF,
                  "gimbal_frequency_per_rev": LEAF},
        "pylon": {"nacelle_mass_kg": LEAF, "nacelle_length_m": LEAF,
                  "nacelle_cg_aft_of_ea_m": LEAF, "hub_ahead_of_ea_m": LEAF},
        "wing": {"semispan_m": LEAF,
                 "modes": {"*": {"frequency_hz": LEAF, "damping_ratio": LEAF,
                                 "hub_translation": LEAF, "shaft_rotation": LEAF,
                                 "shaft_rotation_per_semispan": LEAF,
                                 "generalized_mass": LEAF}}},
    },
    "solver": {
        "ipopt": {k: LEAF for k in _IPOPT_OPTIONS},
        "analysis": {"tol": LEAF, "max_iter": LEAF},
    },
}

# mappings that a bool may stand for (``box_inside_airfoil: true`` == ``{enforce: true}``)
_BOOL_SHORTHAND = {("constraints", "box_inside_airfoil"), ("constraints", "stability")}

# ---------------------------------------------------------------------------------------------
# dotted paths on the raw document
# ---------------------------------------------------------------------------------------------


def _join(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


def _split(path: str) -> list[str]:
    if not isinstance(path, str) or not path.strip():
        raise ProblemError("--set", "empty path")
    parts = path.strip().split(".")
    if any(p == "" for p in parts):
        raise ProblemError(path, "malformed dotted path")
    return parts


def _suggest(key: str, candidates: Iterable[str]) -> str:
    match = difflib.get_close_matches(str(key), [str(c) for c in candidates], n=1, cutoff=0.6)
    return f" (did you mean '{match[0]}'?)" if match else ""


def _schema_child(node, key):
    """The schema of ``key`` under schema ``node``; raises KeyError when not allowed."""
    if isinstance(node, ListOf):
        if isinstance(key, int) or (isinstance(key, str) and key.lstrip("-").isdigit()):
            return node.item
        raise KeyError(key)
    if isinstance(node, dict):
        if key in node:
            return node[key]
        if "*" in node:
            return node["*"]
    raise KeyError(key)


def get(doc: Mapping, path: str):
    """Value at a dotted path of the raw document, e.g. ``get(doc, "conditions.hover.rpm")``.

    Integer segments index lists (``section.fixed_mass.lumped.0.mass_kg``). A missing entry
    raises ProblemError(path, ...).
    """
    value = doc
    walked = ""
    for part in _split(path):
        walked = _join(walked, part)
        if isinstance(value, Mapping):
            if part not in value:
                raise ProblemError(walked, "no such entry" + _suggest(part, value.keys()))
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
    node, schema, walked = doc, SCHEMA, ""
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        walked = _join(walked, part)
        parent_schema = schema if isinstance(schema, dict) else {}
        try:
            # a list in the document under a leaf of the schema (a per-element list such as
            # section.box.height_m): an integer segment indexes it, as error paths print it
            if not (schema is LEAF and isinstance(node, list)):
                schema = _schema_child(schema, part)
        except KeyError:
            if schema is LEAF and not isinstance(node, (list, dict)) and part.lstrip(
                    "-").isdigit():
                raise ProblemError(walked, "the entry is a single value, not a list: set the "
                                   "whole list instead") from None
            allowed = [k for k in schema if k != "*"] if isinstance(schema, dict) else []
            raise ProblemError(walked, "unknown path" + _suggest(part, allowed)) from None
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
            if part not in parent_schema:  # a user-named entry (e.g. a condition): no typo
                raise ProblemError(walked, "no such entry" + _suggest(part, node.keys()))
            node[part] = {}
        elif isinstance(node[part], bool) and isinstance(schema, dict):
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
# atmosphere
# ---------------------------------------------------------------------------------------------
ISA_ALTITUDE_RANGE = (MINIMUM_ALTITUDE, MAXIMUM_ALTITUDE)  # m, rotornlp.aero.atmosphere


def _atmosphere(altitude: float, path: str) -> tuple[float, float, float, float]:
    """(temperature K, pressure Pa, density kg/m^3, speed of sound m/s) from the aero stage's
    ICAO standard atmosphere; an altitude outside its range is a ProblemError at ``path``."""
    low, high = ISA_ALTITUDE_RANGE
    if not low <= altitude <= high:
        raise ProblemError(
            path,
            f"altitude {altitude:.0f} m outside the standard atmosphere model "
            f"[{low:.0f}, {high:.0f}] m",
        )
    state = standard_atmosphere(altitude)
    return (
        float(state.temperature),
        float(state.pressure),
        float(state.density),
        float(state.speed_of_sound),
    )


# ---------------------------------------------------------------------------------------------
# typed result
# ---------------------------------------------------------------------------------------------


def _frozen(array) -> np.ndarray:
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Table:
    """A spanwise table: ``radius`` (m), ``r_R`` (-), ``values`` (SI); linear interpolation."""

    r_R: np.ndarray
    radius: np.ndarray
    values: np.ndarray

    def __call__(self, radius):
        """Linear interpolation at radius (m); no extrapolation (end values held)."""
        return np.interp(radius, self.radius, self.values)


@dataclass(frozen=True)
class LumpedMass:
    """A point mass on the reference line: radius (m), mass (kg)."""

    radius: float
    mass: float
    label: str = ""


@dataclass(frozen=True)
class Layup:
    """Box layup: a RULE (rotornlp.section.thinwall.LayupRule) from k design angles to every
    wall's ply list, angle(wall, ply) = sum_j multiplier[wall][ply][j] theta_j, plies of equal
    thickness (wall thickness / plies):

    * ``cus`` (k = 1, all walls +theta, extension-twist), ``cas_flap`` (1: top +theta, bottom
      -theta, vertical walls 0, flap-twist), ``cas_lag`` (1: leading +theta, trailing -theta,
      horizontal walls 0, lag-twist);
    * ``ext_flap`` (2: top balanced [+t1/-t1/-t1/+t1..], bottom the same with t2, vertical
      walls 0), ``ext_lag`` (2: the same on leading/trailing, horizontal walls 0): even
      ``plies_per_wall`` (a multiple of 4 gives symmetric balanced walls);
    * ``ext_twist_bending`` (2: top t1, bottom t2, vertical walls 0);
    * ``fully_coupled`` (4: top, bottom, leading, trailing each its own angle);
    * ``explicit`` (k = 0): ``walls`` maps top, bottom, leading, trailing to fixed ply angles
      (rad, outer to inner).

    ``ply_angle``: the baseline design angle(s), rad -- a float for k = 1 with ``vary: none``
    (the historical scalar), else a tuple: k values, or k * n_elements (``vary: element``,
    element-major: element i's k angles at [i*k, (i+1)*k)), or k * plies (``vary: ply``, the
    rule's own angles); None for explicit. ``vary``: none | element | ply."""

    family: str
    ply_angle: float | tuple[float, ...] | None
    plies_per_wall: int | None
    walls: Mapping[str, tuple[float, ...]] | None
    vary: str = "none"

    @property
    def rule(self) -> LayupRule:
        """The section rule (k = rule.n_angles design angles per element)."""
        if self.family == "explicit":
            return LayupRule.explicit(dict(self.walls))
        return LayupRule.family_rule(self.family, self.plies_per_wall or 1,
                                     "ply" if self.vary == "ply" else "none")

    @property
    def n_angles(self) -> int:
        """k: design angles per element (0 for explicit)."""
        return self.rule.n_angles

    def design_size(self, n_elements: int) -> int:
        """Size of the ply_angle design group: k, or k * n_elements with ``vary: element``."""
        return self.n_angles * (n_elements if self.vary == "element" else 1)

    def angles(self) -> np.ndarray:
        """The baseline design angles as an array (rad, size design_size)."""
        if self.ply_angle is None:
            return np.zeros(0)
        return np.atleast_1d(np.asarray(self.ply_angle, dtype=float)).copy()

    def describe(self) -> str:
        """One line for reports, e.g. 'cus 5 deg, 1 ply/wall' or 'ext_flap [-5, 5] deg, ...'."""
        if self.family == "explicit":
            return "explicit per-wall layup"
        angles = np.degrees(self.angles())
        shown = (f"{angles[0]:g}" if angles.size == 1 else
                 "[" + ", ".join(f"{a:g}" for a in angles[:8])
                 + (", ..." if angles.size > 8 else "") + "]")
        vary = "" if self.vary == "none" else f", angles vary per {self.vary}"
        return f"{self.family} {shown} deg, {self.plies_per_wall} ply/wall{vary}"


@dataclass(frozen=True)
class Airfoil:
    """Section aerodynamics. model: thin_airfoil (paper eq. 12/27: lift_slope, 1/rad
    incompressible, and cd0), section_data (``sections``: SectionCoefficients of
    rotornlp.aero.sections, blended by thickness ratio) or c81 (``c81_tables``: tuple of
    (t_c, C81Table)). compressibility: eq. 27 correction (and every Mach effect) on/off;
    mach_cap: the local Mach number is capped (smoothly, by the aero stage) at this value.
    lift_slope and cd0 are read for every model (starting guess, whirl-flutter check)."""

    lift_slope: float
    cd0: float
    compressibility: bool
    mach_cap: float
    model: str = "thin_airfoil"
    sections: tuple = ()
    c81_tables: tuple = ()


@dataclass(frozen=True)
class Condition:
    """One flight condition (axial flow), SI.

    trim ``ct_sigma``: collective is an unknown closed by C_T/sigma = ct_sigma (``collective``
    is then the initial guess or None); trim ``thrust``: closed by T = ``thrust_target`` (N),
    held when the rotor speed changes (``ct_sigma`` is the same thrust at ``omega``); trim
    ``collective``: collective (rad, at 0.75R) fixed, ct_sigma None. metric:
    ``figure_of_merit`` (C_T^1.5/(sqrt 2 C_P)) or ``axial_efficiency`` (T V / P).

    Rotor speed as a design variable (``design.rotor_speed``): ``rotor_speed_free`` and
    ``omega_bounds`` (lower, upper) in rad/s (lower == upper pins it); ``omega`` is then the
    nominal speed (the NLP's scale and start, and where ``thrust`` trim takes its default).
    """

    name: str
    metric: str
    trim: str
    ct_sigma: float | None
    collective: float | None
    omega: float  # rad/s
    airspeed: float  # m/s, axial (along +a3 inflow through the disk)
    altitude: float  # m
    temperature: float  # K
    pressure: float  # Pa
    density: float  # kg/m^3
    speed_of_sound: float  # m/s
    radius: float  # m, rotor radius (copied for the derived quantities)
    solidity: float
    thrust_target: float | None = None  # N, trim: thrust
    rotor_speed_free: bool = False
    omega_bounds: tuple[float, float] | None = None  # rad/s, when rotor_speed_free

    @property
    def rpm(self) -> float:
        return self.omega / RPM

    @property
    def tip_speed(self) -> float:
        return self.omega * self.radius

    @property
    def inflow_ratio(self) -> float:
        """lambda_f = V / (Omega R)."""
        return self.airspeed / self.tip_speed

    @property
    def tip_mach(self) -> float:
        return self.tip_speed / self.speed_of_sound

    @property
    def helical_tip_mach(self) -> float:
        return math.hypot(self.tip_speed, self.airspeed) / self.speed_of_sound

    @property
    def thrust_coefficient(self) -> float | None:
        """C_T = (C_T/sigma) sigma, rotorcraft convention T/(rho pi R^2 (Omega R)^2)."""
        return None if self.ct_sigma is None else self.ct_sigma * self.solidity

    @property
    def thrust(self) -> float | None:
        """Target rotor thrust (N): C_T rho pi R^2 (Omega R)^2 (``thrust_target`` if set)."""
        if self.thrust_target is not None:
            return self.thrust_target
        ct = self.thrust_coefficient
        if ct is None:
            return None
        return ct * self.density * math.pi * self.radius**2 * self.tip_speed**2


@dataclass(frozen=True)
class Inflow:
    """Peters-He finite-state inflow: number of axisymmetric (m = 0) radial states, and the
    finite-blade tip loss applied at the blade ('prandtl' or 'none', rotornlp.aero.tip_loss;
    'none' when the key is absent: the paper's model)."""

    radial_states: int
    tip_loss: str = "none"


@dataclass(frozen=True)
class Objective:
    """Maximize sum_c weights[c] * metric_c (paper eq. 25, K1 F_M + K2 eta)."""

    weights: Mapping[str, float]


MODE_TYPES = ("flap", "lag", "torsion", "axial")
MODE_SYSTEMS = ("collective", "cyclic")


@dataclass(frozen=True)
class FrequencyPlacement:
    """constraints.frequency_placement: keep the rotating-frame frequency of each named mode
    at least ``margin_per_rev`` away from the nearest integer per-rev, |f/Omega - n| >=
    margin, in each of ``conditions`` (rotornlp.stability.constraint). ``modes``: tuples
    (system, type, order), from names "[collective|cyclic] <flap|lag|torsion|axial> <k>"
    (system collective when omitted): the k-th mode of that type by frequency in that system
    at the start, then followed by eigenvector correlation. ``enforce``: add the linearized
    rows to the sequential stability constraint (else only reported)."""

    enforce: bool
    margin_per_rev: float
    modes: tuple[tuple[str, str, int], ...]
    conditions: tuple[str, ...]


@dataclass(frozen=True)
class WingMode:
    """One wing/pylon mode of the whirl-flutter model, per unit modal coordinate: hub
    translation (m, fixed frame X along the shaft toward flight, Z up) and shaft rotation
    (rad); uncoupled non-spinning frequency (Hz, with the rotor mass), viscous damping ratio,
    generalized mass of the support alone (kg or kg m^2; None: the rigid nacelle at the wing
    tip, m_n |T|^2 + I_n |R|^2)."""

    name: str
    frequency_hz: float
    damping_ratio: float
    hub_translation: tuple[float, float, float]
    shaft_rotation: tuple[float, float, float]
    generalized_mass: float | None


@dataclass(frozen=True)
class WhirlFlutter:
    """whirl_flutter: the wing/pylon of rotornlp.stability.whirl (SI except the speeds, kept in
    knots as the requirement is stated). Sweep from sweep_min_kt to sweep_max_kt in steps of
    sweep_step_kt, bisection to sweep_tolerance_kt; altitude (m) of the ICAO atmosphere."""

    requirement_kt: float
    altitude: float
    sweep_min_kt: float
    sweep_max_kt: float
    sweep_step_kt: float
    sweep_tolerance_kt: float
    rpm: float
    rotor_mass: float
    delta3: float
    gimbal_frequency_per_rev: float
    nacelle_mass: float
    nacelle_length: float
    nacelle_cg_aft_of_ea: float
    hub_ahead_of_ea: float
    semispan: float
    modes: tuple[WingMode, ...]
    elastic_blades: bool = False  # also the elastic-blade post-check (stability.whirl_elastic)

    @property
    def omega(self) -> float:
        return self.rpm * RPM

    @property
    def nacelle_pitch_inertia(self) -> float:
        """Rigid uniform nacelle about the wing elastic axis, m_n (L^2/12 + e^2) (kg m^2)."""
        return self.nacelle_mass * (self.nacelle_length**2 / 12 + self.nacelle_cg_aft_of_ea**2)


@dataclass(frozen=True)
class Constraints:
    """Limits, SI; None = not imposed.

    blade_mass_max (kg); autorotational_inertia_min (kg m^2, per blade, about the shaft);
    thin_wall_ratio_max (t_h/H and t_v/W, see geometry.thin_wall_ratios); box_inside_airfoil
    with skin ``box_clearance`` (m) under the airfoil envelope ``box_thickness_form`` (naca64 |
    naca4, rotornlp.section.geometry); alpha_075_max: condition -> angle of attack limit at 0.75R
    (rad); alpha_max: condition -> the same kind of limit at every aerodynamic station (rad);
    tsai_wu_max at ``tsai_wu_elements`` (element indices); stability enforced with all
    eigenvalue real parts <= stability_max_real_part (1/s); structural_damping: the
    stiffness-proportional coefficient mu (s) of the perturbation equations, mu = 2 zeta /
    (2 pi f_ref) from constraints.stability.structural_damping {damping_ratio zeta,
    reference_frequency_hz f_ref} (rotornlp.beam.model; 0 = undamped); shaft_torque_max:
    condition -> rotor shaft torque limit (N m, the torque Q_r absorbed by the rotor,
    rotornlp.rotor);
    tip_mach_max: condition -> limit on the helical tip Mach sqrt((Omega R)^2 + V^2)/a.
    """

    blade_mass_max: float | None
    autorotational_inertia_min: float | None
    thin_wall_ratio_max: float | None
    box_inside_airfoil: bool
    box_clearance: float
    alpha_075_max: Mapping[str, float]
    tsai_wu_max: float | None
    tsai_wu_elements: tuple[int, ...]
    stability_enforce: bool
    stability_max_real_part: float
    shaft_torque_max: Mapping[str, float] = field(default_factory=dict)  # N m per condition
    tip_mach_max: Mapping[str, float] = field(default_factory=dict)  # helical, per condition
    frequency_placement: FrequencyPlacement | None = None  # rotornlp.stability.constraint
    box_thickness_form: str = "naca4"  # envelope of the box-inside-airfoil check
    alpha_max: Mapping[str, float] = field(default_factory=dict)  # rad, every station
    # design guards (rotornlp.guards), per condition: |elastic twist| limit at every node
    # (rad); minimum first-torsion frequency estimate (per rev); collective pitch at 0.75R
    # range (lower, upper) (rad)
    elastic_twist_max: Mapping[str, float] = field(default_factory=dict)
    torsion_frequency_min: Mapping[str, float] = field(default_factory=dict)
    collective_075_range: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    structural_damping: float = 0.0  # s, stiffness-proportional (rotornlp.beam.model)
    structural_damping_ratio: float = 0.0  # zeta at structural_damping_frequency_hz
    structural_damping_frequency_hz: float | None = None


@dataclass(frozen=True)
class DesignVariable:
    """One design-variable group: SI baseline values, bounds (arrays of ``size``), free flag."""

    name: str
    size: int
    free: bool
    initial: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


@dataclass(frozen=True)
class Design:
    """The design variables in their fixed order (ply_angle, twist, box_width, box_height,
    wall_thickness_horizontal, wall_thickness_vertical, nonstructural_mass)."""

    study: str
    variables: tuple[DesignVariable, ...]

    @property
    def free(self) -> dict[str, bool]:
        return {v.name: v.free for v in self.variables}

    @property
    def n_design(self) -> int:
        """Number of free design variables (73 for the paper's full study, 12 elements)."""
        return sum(v.size for v in self.variables if v.free)

    def variable(self, name: str) -> DesignVariable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def free_vectors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(initial, lower, upper) of the free variables, stacked in the fixed order (SI)."""
        free = [v for v in self.variables if v.free]
        if not free:
            empty = np.zeros(0)
            return empty, empty, empty
        return tuple(np.concatenate([getattr(v, k) for v in free]) for k in ("initial", "lower", "upper"))  # type: ignore[return-value]  # noqa: E501


@dataclass(frozen=True)
class SolverOptions:
    """Ipopt options (passed through, names as Ipopt's) and the analysis Newton settings."""

    ipopt: Mapping[str, Any]
    analysis_tol: float
    analysis_max_iter: int


@dataclass(frozen=True)
class Problem:
    """A validated problem, SI units, per-element arrays at element midpoints (read-only).

    Element i spans [element_edges[i], element_edges[i+1]] (m, along the reference line from
    the centre of rotation). ``twist`` is the built-in twist relative to 0.75R (rad, nose-up
    positive); ``twist_reference_weights`` w give the twist at 0.75R interpolated from the
    element midpoints, sum_i w_i twist_i -- an NLP that frees the twist should hold this at its
    baseline value ``twist_reference_value``, or the twist and the collective pitch of every
    condition have a common free direction.
    """

    name: str
    source: str | None
    document: Mapping[str, Any] = field(repr=False)
    # rotor
    blades: int = 0
    radius: float = 0.0
    precone: float = 0.0
    root_radius: float = 0.0
    reference_chord: float = 0.0
    aero_span: tuple[float, float] = (0.0, 0.0)  # m
    # layout
    n_elements: int = 0
    element_edges: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    element_midpoints: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    element_lengths: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    element_aero_fraction: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    # blade geometry (per element)
    chord: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    thickness_ratio: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    twist: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    twist_reference_weights: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]  # noqa: E501
    chord_table: Table | None = field(default=None, repr=False)
    thickness_ratio_table: Table | None = field(default=None, repr=False)
    twist_table: Table | None = field(default=None, repr=False)
    # section (per element, SI)
    section_model: str = "thin_wall"
    fe_mesh: str = "refined"  # mesh level of the finite-element section model
    pretwist_in_section: bool = False
    layup: Layup | None = None
    box_width: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    box_height: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    wall_thickness_horizontal: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]  # noqa: E501
    wall_thickness_vertical: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]  # noqa: E501
    box_center_x2: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    nonstructural_mass: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    fixed_mass_per_length: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    fixed_mass_x2: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    fixed_mass_gyration_x2: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]  # noqa: E501
    fixed_mass_gyration_x3: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]  # noqa: E501
    lumped_masses: tuple[LumpedMass, ...] = ()
    material: Material | None = None
    material_name: str = ""
    # aero, conditions, optimization
    airfoil: Airfoil | None = None
    conditions: tuple[Condition, ...] = ()
    inflow: Inflow | None = None
    objective: Objective | None = None
    constraints: Constraints | None = None
    design: Design | None = None
    solver: SolverOptions | None = None
    whirl_flutter: WhirlFlutter | None = None  # wing/pylon data (rotornlp.stability.whirl)

    # -- derived -------------------------------------------------------------------------
    @property
    def solidity(self) -> float:
        """sigma = Q c_ref / (pi R)."""
        return self.blades * self.reference_chord / (math.pi * self.radius)

    @property
    def n_design(self) -> int:
        return self.design.n_design

    @property
    def twist_reference_value(self) -> float:
        """sum_i w_i twist_i of the baseline (rad): the interpolated twist at 0.75R."""
        return float(np.dot(self.twist_reference_weights, self.twist))

    @property
    def condition_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.conditions)

    def condition(self, name: str) -> Condition:
        for c in self.conditions:
            if c.name == name:
                return c
        raise KeyError(name)

    @property
    def fixed_mass_i22(self) -> np.ndarray:
        """Fixed mass second moment about its own centroid, int (x3 - x3_f)^2 dm (kg m)."""
        return _frozen(self.fixed_mass_per_length * self.fixed_mass_gyration_x3**2)

    @property
    def fixed_mass_i33(self) -> np.ndarray:
        """Fixed mass second moment about its own centroid, int (x2 - x2_f)^2 dm (kg m)."""
        return _frozen(self.fixed_mass_per_length * self.fixed_mass_gyration_x2**2)

    def wall_layup(self, ply_angle=None, element: int = 0) -> dict:
        """Per-wall ply-angle lists (rad, outer to inner) for rotornlp.section.thinwall.Box.

        ``ply_angle``: the k design angles of the layup rule (float for k = 1, a sequence or a
        CasADi column otherwise; default the baseline); with ``vary: element`` the whole
        k * n_elements vector (or None) and ``element`` picks the element. ``explicit``
        returns its fixed lists.
        """
        rule = self.layup.rule
        if rule.n_angles == 0:
            return rule.walls(None)
        angle = self.layup.angles() if ply_angle is None else ply_angle
        if self.layup.vary == "element":
            k = rule.n_angles
            if isinstance(angle, (ca.SX, ca.MX, ca.DM)):
                angle = angle[element * k: (element + 1) * k]
            else:
                angle = np.asarray(angle, dtype=float).ravel()[element * k: (element + 1) * k]
        return rule.walls(angle)

    def element_mass_per_length(self, box_mass_per_length, nonstructural_mass=None):
        """Total distributed mass per element (kg/m): box + nonstructural + fixed distributed.

        ``nonstructural_mass`` defaults to the baseline. Floats/numpy or CasADi columns.
        """
        nsm = self.nonstructural_mass if nonstructural_mass is None else nonstructural_mass
        return _add_columns(box_mass_per_length, nsm, self.fixed_mass_per_length)

    def blade_mass(self, mass_per_length):
        """Blade mass (kg): sum_i m_i L_i + sum_k M_k (m_i: total distributed kg/m per element,
        piecewise constant; M_k the lumped masses). Floats/numpy or CasADi column."""
        lumped = sum(m.mass for m in self.lumped_masses)
        return _dot(mass_per_length, self.element_lengths) + lumped

    def autorotational_inertia(self, mass_per_length):
        """Autorotational inertia of one blade about the shaft (kg m^2).

        I_A = cos^2(beta0) [sum_i m_i (r_{i+1}^3 - r_i^3)/3 + sum_k M_k r_k^2]: the exact
        integral of (r cos beta0)^2 dm for piecewise-constant m, r along the preconed
        reference line from the centre of rotation (distance from the shaft r cos beta0). The
        sections' own chordwise extent (x2^2 dm, < 0.1% here) is neglected.
        """
        edges = self.element_edges
        cube = (edges[1:] ** 3 - edges[:-1] ** 3) / 3.0
        lumped = sum(m.mass * m.radius**2 for m in self.lumped_masses)
        return math.cos(self.precone) ** 2 * (_dot(mass_per_length, cube) + lumped)


def _is_symbolic(value) -> bool:
    return isinstance(value, (ca.SX, ca.MX))


def _dot(values, weights: np.ndarray):
    if _is_symbolic(values):
        return ca.dot(values, ca.DM(weights))
    return float(np.dot(np.asarray(values, dtype=float).reshape(-1), weights))


def _add_columns(*values):
    if any(_is_symbolic(v) for v in values):
        total = 0
        for v in values:
            total = total + (v if _is_symbolic(v) else ca.DM(np.asarray(v, dtype=float)))
        return total
    return sum(np.asarray(v, dtype=float) for v in values)


# ---------------------------------------------------------------------------------------------
# validation helpers
# ---------------------------------------------------------------------------------------------
_FLOAT_TEXT = re.compile(r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*$")


def _check_keys(value, schema, path: str) -> None:
    """Unknown keys and non-mapping containers, whole document, before any other check."""
    if isinstance(schema, dict):
        key = tuple(path.split(".")) if path else ()
        if isinstance(value, bool) and key in _BOOL_SHORTHAND:
            return
        if value is None:
            return
        if not isinstance(value, dict):
            what = "true/false or a mapping" if key in _BOOL_SHORTHAND else "a mapping"
            raise ProblemError(path, f"expected {what}, got {_type_name(value)}")
        allowed = [k for k in schema if k != "*"]
        for k, v in value.items():
            if not isinstance(k, str):
                raise ProblemError(_join(path, k), "keys must be strings")
            if k in schema:
                _check_keys(v, schema[k], _join(path, k))
            elif "*" in schema:
                _check_keys(v, schema["*"], _join(path, k))
            else:
                raise ProblemError(_join(path, k), "unknown key" + _suggest(k, allowed))
    elif isinstance(schema, ListOf):
        if value is None:
            return
        if not isinstance(value, list):
            raise ProblemError(path, f"expected a list, got {_type_name(value)}")
        for i, item in enumerate(value):
            _check_keys(item, schema.item, _join(path, i))


def _type_name(value) -> str:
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


def _to_float(value, path: str) -> float:
    if isinstance(value, bool) or value is None:
        raise ProblemError(path, f"expected a number, got {_type_name(value)}")
    if isinstance(value, str) and _FLOAT_TEXT.match(value):
        value = float(value)  # PyYAML reads 1e-10 (no dot) as text; accept it as a number
    if not isinstance(value, (int, float)):
        raise ProblemError(path, f"expected a number, got {_type_name(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise ProblemError(path, "must be a finite number")
    return value


def _check_range(value: float, path: str, gt=None, ge=None, lt=None, le=None, unit="") -> None:
    u = f" {unit}" if unit else ""
    shown = f"{value:g}{u}"
    if gt is not None and not value > gt:
        raise ProblemError(path, f"must be > {gt:g}{u} (got {shown})")
    if ge is not None and not value >= ge:
        raise ProblemError(path, f"must be >= {ge:g}{u} (got {shown})")
    if lt is not None and not value < lt:
        raise ProblemError(path, f"must be < {lt:g}{u} (got {shown})")
    if le is not None and not value <= le:
        raise ProblemError(path, f"must be <= {le:g}{u} (got {shown})")


class _Node:
    """A position in the raw document: value + dotted path, with typed readers."""

    def __init__(self, value, path: str = ""):
        self.value = value
        self.path = path

    def _raw(self, key, required: bool):
        present = isinstance(self.value, dict) and self.value.get(key) is not None
        if not present and required:
            raise ProblemError(_join(self.path, key), "required")
        return self.value.get(key) if present else None

    def has(self, key) -> bool:
        return isinstance(self.value, dict) and self.value.get(key) is not None

    def mapping(self, key, required: bool = True) -> _Node:
        raw = self._raw(key, required)
        return _Node(raw if raw is not None else {}, _join(self.path, key))

    def number(self, key, required=True, default=None, **limits) -> float | None:
        raw = self._raw(key, required)
        if raw is None:
            return default
        path = _join(self.path, key)
        value = _to_float(raw, path)
        _check_range(value, path, **limits)
        return value

    def integer(self, key, required=True, default=None, **limits) -> int | None:
        raw = self._raw(key, required)
        if raw is None:
            return default
        path = _join(self.path, key)
        if isinstance(raw, bool) or not isinstance(raw, int):
            if isinstance(raw, float) and raw.is_integer():
                raw = int(raw)
            else:
                raise ProblemError(path, f"expected an integer, got {_type_name(raw)}")
        _check_range(float(raw), path, **limits)
        return int(raw)

    def boolean(self, key, required=True, default=None) -> bool | None:
        raw = self._raw(key, required)
        if raw is None:
            return default
        if not isinstance(raw, bool):
            raise ProblemError(_join(self.path, key), f"expected true/false, got {_type_name(raw)}")
        return raw

    def text(self, key, required=True, default=None) -> str | None:
        raw = self._raw(key, required)
        if raw is None:
            return default
        if not isinstance(raw, str):
            raise ProblemError(_join(self.path, key), f"expected text, got {_type_name(raw)}")
        return raw

    def choice(self, key, choices, required=True, default=None) -> str | None:
        raw = self.text(key, required, default)
        if raw is None:
            return None
        if raw not in choices:
            raise ProblemError(
                _join(self.path, key),
                f"must be one of {', '.join(choices)} (got '{raw}')" + _suggest(raw, choices),
            )
        return raw

    def numbers(self, key, required=True, length=None, min_length=1, **limits) -> np.ndarray | None:
        raw = self._raw(key, required)
        if raw is None:
            return None
        path = _join(self.path, key)
        if not isinstance(raw, list):
            raise ProblemError(path, f"expected a list of numbers, got {_type_name(raw)}")
        if length is not None and len(raw) != length:
            raise ProblemError(path, f"expected {length} values, got {len(raw)}")
        if len(raw) < min_length:
            raise ProblemError(path, f"expected at least {min_length} values, got {len(raw)}")
        values = []
        for i, item in enumerate(raw):
            v = _to_float(item, _join(path, i))
            _check_range(v, _join(path, i), **limits)
            values.append(v)
        return np.array(values)

    def per_element(self, key, n: int, required=True, default=None, **limits) -> np.ndarray:
        """One number for all elements or a list of n numbers -> array (n,)."""
        raw = self._raw(key, required)
        path = _join(self.path, key)
        if raw is None:
            return np.full(n, float(default))
        if isinstance(raw, list):
            if len(raw) != n:
                raise ProblemError(
                    path, f"expected {n} values (one per element) or one number, got {len(raw)}"
                )
            return self.numbers(key, length=n, **limits)
        value = _to_float(raw, path)
        _check_range(value, path, **limits)
        return np.full(n, value)


def _suffix_choice(node: _Node, options: Mapping[str, float], label: str, required=True, **limits):
    """Exactly one of several unit spellings (e.g. airspeed_kt / airspeed_m_s) -> SI value."""
    given = [k for k in options if node.has(k)]
    if len(given) > 1:
        raise ProblemError(_join(node.path, given[1]), f"give {label} once (also {given[0]})")
    if not given:
        if required:
            raise ProblemError(
                _join(node.path, next(iter(options))),
                f"required ({label}: one of {', '.join(options)})",
            )
        return None, None
    key = given[0]
    value = node.number(key, **limits) * options[key]  # limits in the YAML unit (0-based)
    path = _join(node.path, key)
    return value, path


# ---------------------------------------------------------------------------------------------
# validation
# ---------------------------------------------------------------------------------------------


def _table(node: _Node, key: str, value_key: str, radius: float, **limits) -> Table:
    t = node.mapping(key)
    r_R = t.numbers("r_R", min_length=2, ge=0.0, le=1.0)
    values = t.numbers(value_key, min_length=2, **limits)
    if len(values) != len(r_R):
        raise ProblemError(
            _join(t.path, value_key), f"expected {len(r_R)} values (as r_R), got {len(values)}"
        )
    steps = np.diff(r_R)
    if np.any(steps <= 0.0):
        i = int(np.argmax(steps <= 0.0)) + 1
        raise ProblemError(_join(_join(t.path, "r_R"), i), "r_R must increase strictly")
    return Table(r_R=_frozen(r_R), radius=_frozen(r_R * radius), values=_frozen(values))


def _interpolate_midpoints(table: Table, midpoints: np.ndarray, path: str, radius: float):
    lo, hi = table.radius[0], table.radius[-1]
    tolerance = 1e-12 * radius
    if midpoints[0] < lo - tolerance or midpoints[-1] > hi + tolerance:
        raise ProblemError(
            path,
            f"table covers r/R {lo / radius:.4g}..{hi / radius:.4g} but the element midpoints "
            f"span {midpoints[0] / radius:.4g}..{midpoints[-1] / radius:.4g}",
        )
    return table(midpoints)


def _material(node: _Node):
    """Material dict in SI (Pa, kg/m^3), checked for a positive-definite compliance."""
    m = node
    out: dict[str, Any] = {}
    if m.has("name"):
        out["name"] = m.text("name")
    for key in ("E1", "E2", "E3", "G12", "G13", "G23"):
        out[key] = m.number(key, gt=0.0, unit="Pa")
    for key in ("nu12", "nu13", "nu23"):
        out[key] = m.number(key, gt=-1.0, lt=1.0)
    out["density"] = m.number("density", gt=0.0, unit="kg/m^3")
    e1, e2, e3 = out["E1"], out["E2"], out["E3"]
    n12, n13, n23 = out["nu12"], out["nu13"], out["nu23"]
    compliance = np.array(
        [
            [1 / e1, -n12 / e1, -n13 / e1],
            [-n12 / e1, 1 / e2, -n23 / e2],
            [-n13 / e1, -n23 / e2, 1 / e3],
        ]
    )
    if np.min(np.linalg.eigvalsh(compliance * e1)) <= 0.0:
        raise ProblemError(
            _join(m.path, "nu12"),
            "Poisson ratios too large for the moduli (compliance not positive definite)",
        )
    s = m.mapping("strength")
    out["strength"] = {k: s.number(k, gt=0.0, unit="Pa") for k in ("Xt", "Xc", "Yt", "Yc", "S")}
    return _make_material(out, m.path)


def _make_material(data: dict, path: str) -> Material:
    """rotornlp.section.laminate.Material from the checked values (strengths flattened)."""
    flat = {k: v for k, v in data.items() if k not in ("name", "strength")}
    flat.update(data["strength"])
    return Material.from_dict(flat, path)


def _layup(node: _Node, n_elements: int) -> Layup:
    """section.layup: family, ply_angle_deg (a number for every design angle, or a list of the
    family's k angles; with vary: element also a list of n_elements entries, each a number
    (k = 1) or a list of k; with vary: ply a list of k or k * plies_per_wall), plies_per_wall,
    vary (none | element | ply); or family: explicit with walls_deg."""
    family = node.choice("family", LAYUP_FAMILIES)
    if family != "explicit":
        if node.has("walls_deg"):
            raise ProblemError(_join(node.path, "walls_deg"), "only with family: explicit")
        plies = node.integer("plies_per_wall", required=False, default=1, ge=1, le=200)
        if family in BALANCED_FAMILIES and plies % 2:
            raise ProblemError(_join(node.path, "plies_per_wall"),
                               f"{family} has balanced [+t/-t] walls: needs an even number of "
                               f"plies per wall (got {plies})")
        vary = node.choice("vary", LAYUP_VARY, required=False, default="none")
        if vary == "ply" and family in BALANCED_FAMILIES:
            raise ProblemError(_join(node.path, "vary"),
                               f"vary: ply would unbalance the walls of {family} (use element "
                               "or none)")
        k = FAMILY_ANGLES[family]
        angles = _layup_angles(node, k, plies, vary, n_elements)
        if vary == "none" and k == 1:
            return Layup(family, float(angles[0]), plies, None, vary)
        return Layup(family, tuple(float(a) for a in angles), plies, None, vary)
    for key in ("ply_angle_deg", "plies_per_wall", "vary"):
        if node.has(key):
            raise ProblemError(_join(node.path, key), "not with family: explicit")
    walls_node = node.mapping("walls_deg")
    walls = {}
    for wall in WALL_NAMES:
        angles = walls_node.numbers(wall, ge=-90.0, le=90.0)
        walls[wall] = tuple(float(a) * DEGREE for a in angles)
    return Layup("explicit", None, None, walls)


def _layup_angles(node: _Node, k: int, plies: int, vary: str, n_elements: int) -> np.ndarray:
    """section.layup.ply_angle_deg -> the baseline design angles (rad, Layup.ply_angle order)."""
    path = _join(node.path, "ply_angle_deg")
    raw = node._raw("ply_angle_deg", True)

    def angle(value, where):
        v = _to_float(value, where)
        _check_range(v, where, ge=-90.0, le=90.0, unit="deg")
        return v * DEGREE

    per_ply = plies if vary == "ply" else 1
    if not isinstance(raw, list):
        return np.full(k * per_ply * (n_elements if vary == "element" else 1), angle(raw, path))
    if vary == "element" and len(raw) == n_elements and (k == 1 or isinstance(raw[0], list)):
        out = []
        for i, item in enumerate(raw):
            where = _join(path, i)
            if k == 1:
                out.append(angle(item, where))
                continue
            if not isinstance(item, list) or len(item) != k:
                raise ProblemError(where, f"expected a list of {k} angles (deg)")
            out.extend(angle(v, _join(where, j)) for j, v in enumerate(item))
        return np.array(out)
    allowed = [k] if per_ply == 1 else sorted({k, k * per_ply})
    if len(raw) not in allowed:
        extra = f" or {n_elements} per-element entries" if vary == "element" else ""
        counts = " or ".join(map(str, allowed))
        raise ProblemError(path, f"expected one number or a list of {counts} "
                                 f"angles (deg) for this layup ({k} design angle(s)"
                                 f"{', per ply' if per_ply > 1 else ''}){extra}, got "
                                 f"{len(raw)} values")
    values = np.array([angle(v, _join(path, j)) for j, v in enumerate(raw)])
    if per_ply > 1 and len(raw) == k:
        values = np.repeat(values, per_ply)  # angle j of every ply: index j * plies + p
    if vary == "element":
        values = np.tile(values, n_elements)  # element-major
    return values


def _conditions(node: _Node, radius: float, solidity: float, mach_cap: float):
    if not isinstance(node.value, dict) or not node.value:
        raise ProblemError(node.path, "at least one flight condition is required")
    out = []
    for name in node.value:
        c = node.mapping(name)
        if not isinstance(c.value, dict) or not c.value:
            raise ProblemError(c.path, "empty condition")
        omega, omega_path = _suffix_choice(
            c, {"rpm": RPM, "omega_rad_s": 1.0}, "rotor speed", gt=0.0
        )
        airspeed, _ = _suffix_choice(
            c, {"airspeed_kt": KNOT, "airspeed_m_s": 1.0}, "axial airspeed", ge=0.0
        )
        altitude, altitude_path = _suffix_choice(
            c, {"altitude_ft": FOOT, "altitude_m": 1.0}, "altitude"
        )
        temperature, pressure, density, sound = _atmosphere(altitude, altitude_path)
        trim = c.choice("trim", TRIM_MODES, required=False, default="ct_sigma")
        thrust_target = None
        if c.has("thrust_N") and trim != "thrust":
            raise ProblemError(_join(c.path, "thrust_N"), "only with trim: thrust")
        if trim == "thrust":
            # thrust held when the rotor speed changes: T = thrust_N, or by default the thrust
            # that ct_sigma gives at this condition's rpm (C_T/sigma rho pi R^2 (Omega R)^2 sigma)
            collective = c.number("collective_deg", required=False, ge=-90.0, le=90.0)
            norm = density * math.pi * radius**2 * (omega * radius) ** 2 * solidity
            if c.has("thrust_N"):
                if c.has("ct_sigma"):
                    raise ProblemError(_join(c.path, "ct_sigma"),
                                       "give ct_sigma or thrust_N with trim: thrust, not both")
                thrust_target = c.number("thrust_N", gt=0.0, unit="N")
                ct_sigma = thrust_target / norm
                if not ct_sigma < 0.3:
                    raise ProblemError(_join(c.path, "thrust_N"),
                                       f"C_T/sigma {ct_sigma:.3f} at this rpm: must be < 0.3")
            else:
                ct_sigma = c.number("ct_sigma", gt=0.0, lt=0.3)
                thrust_target = ct_sigma * norm
        elif trim == "ct_sigma":
            ct_sigma = c.number("ct_sigma", gt=0.0, lt=0.3)
            collective = c.number("collective_deg", required=False, ge=-90.0, le=90.0)
        else:
            if c.has("ct_sigma"):
                raise ProblemError(
                    _join(c.path, "ct_sigma"), "not with trim: collective (thrust is an output)"
                )
            ct_sigma = None
            collective = c.number("collective_deg", ge=-90.0, le=90.0)
        default_metric = "figure_of_merit" if airspeed == 0.0 else "axial_efficiency"
        metric = c.choice("metric", METRICS, required=False, default=default_metric)
        if metric == "axial_efficiency" and airspeed <= 0.0:
            raise ProblemError(
                _join(c.path, "metric"), "axial_efficiency needs an airspeed > 0 (eta = T V / P)"
            )
        tip = omega * radius
        helical_mach = math.hypot(tip, airspeed) / sound
        if helical_mach >= 1.0:
            raise ProblemError(
                omega_path,
                f"helical tip Mach number {helical_mach:.3f} >= 1: outside the thin-airfoil model",
            )
        out.append(
            Condition(
                name=str(name),
                metric=metric,
                trim=trim,
                ct_sigma=ct_sigma,
                collective=None if collective is None else collective * DEGREE,
                omega=omega,
                airspeed=airspeed,
                altitude=altitude,
                temperature=temperature,
                pressure=pressure,
                density=density,
                speed_of_sound=sound,
                radius=radius,
                solidity=solidity,
                thrust_target=thrust_target,
            )
        )
    return tuple(out)


def _rotor_speed(node: _Node, conditions: tuple, radius: float) -> tuple:
    """``design.rotor_speed``: {free: [condition, ...], bounds_rpm: {condition: [lo, hi]}} ->
    the conditions with rotor_speed_free and omega_bounds (rad/s) set. lo == hi pins the
    speed (an NLP variable with equal bounds); the nominal rpm need not lie inside."""
    import dataclasses

    names = tuple(c.name for c in conditions)
    raw = node.value.get("free") if isinstance(node.value, dict) else None
    free_path = _join(node.path, "free")
    if raw is None:
        free = ()
    elif isinstance(raw, str):
        free = (raw,)
    elif isinstance(raw, list) and all(isinstance(x, str) for x in raw):
        free = tuple(raw)
    else:
        raise ProblemError(free_path, "expected a list of flight condition names")
    for i, item in enumerate(free):
        if item not in names:
            raise ProblemError(_join(free_path, i), f"'{item}' is not a flight condition"
                               + _suggest(item, names))
    # bounds of conditions not in the problem are ignored (a one-condition copy of a file
    # stays valid); only the free conditions' bounds are read
    bounds_node = node.mapping("bounds_rpm", required=False)
    out = []
    for c in conditions:
        path = _join(bounds_node.path, c.name)
        if bounds_node.has(c.name):  # checked even when unused: a reversed pair is a typo
            lower, upper = bounds_node.numbers(c.name, length=2, gt=0.0)
            if lower > upper:
                raise ProblemError(path, f"lower bound {lower:g} rpm above the upper bound "
                                   f"{upper:g} rpm")
        if c.name not in free:
            out.append(c)
            continue
        if not bounds_node.has(c.name):
            raise ProblemError(path, f"required: the rotor speed of {c.name} is free")
        mach = math.hypot(upper * RPM * radius, c.airspeed) / c.speed_of_sound
        if mach >= 1.0:
            raise ProblemError(path, f"helical tip Mach number {mach:.3f} >= 1 at the upper "
                               "bound: outside the thin-airfoil model")
        out.append(dataclasses.replace(c, rotor_speed_free=True,
                                       omega_bounds=(float(lower * RPM), float(upper * RPM))))
    return tuple(out)


def _named_subset(node: _Node, names: tuple[str, ...]) -> None:
    if isinstance(node.value, dict):
        for key in node.value:
            if key not in names:
                raise ProblemError(
                    _join(node.path, key), "not a flight condition" + _suggest(key, names)
                )


def _bounds(node: _Node, key: str, factor: float, size: int) -> tuple[np.ndarray, np.ndarray]:
    """[lower, upper] (same for every element) or {lower: [...], upper: [...]} -> SI arrays."""
    path = _join(node.path, key)
    raw = node.value.get(key) if isinstance(node.value, dict) else None
    if isinstance(raw, list):
        pair = node.numbers(key, length=2)
        lower, upper = np.full(size, pair[0] * factor), np.full(size, pair[1] * factor)
    elif isinstance(raw, dict):
        b = node.mapping(key)
        for k in raw:
            if k not in ("lower", "upper"):
                raise ProblemError(_join(path, k), "unknown key" + _suggest(k, ("lower", "upper")))
        lower = b.per_element("lower", size) * factor
        upper = b.per_element("upper", size) * factor
    else:
        raise ProblemError(path, "expected [lower, upper] or {lower: ..., upper: ...}")
    for i in range(size):
        if not lower[i] < upper[i]:
            raise ProblemError(path, f"lower bound must be below the upper bound (entry {i})")
    return lower, upper


def _airfoil(a: _Node, source: str | None) -> Airfoil:
    """The airfoil block (Airfoil): the model, its data, one-line errors naming the path."""
    model = a.choice("model", AIRFOIL_MODELS, required=False, default="thin_airfoil")
    sections, tables = (), ()
    if model == "section_data":
        sections = _section_data(a.mapping("section_data"))
    if model == "c81":
        from rotornlp.aero.c81 import C81Error, read_c81

        base = Path(source).parent if source else Path.cwd()
        t = a.mapping("c81")
        raw = t.value.get("tables") if isinstance(t.value, dict) else None
        if not isinstance(raw, list) or not raw:
            raise ProblemError(_join(t.path, "tables"), "expected a list of {t_c, file}")
        items = []
        for i, item in enumerate(raw):
            node = _Node(item, _join(_join(t.path, "tables"), i))
            file = base / node.text("file")
            if not file.is_file():
                raise ProblemError(_join(node.path, "file"), f"no such file: {file}")
            try:
                table = read_c81(file)
            except C81Error as error:
                raise ProblemError(_join(node.path, "file"), str(error)) from None
            items.append((node.number("t_c", gt=0.0, le=0.5), table))
        tables = tuple(sorted(items, key=lambda x: x[0]))
    return Airfoil(
        lift_slope=a.number("lift_slope", gt=0.0, le=8.0, unit="per rad"),
        cd0=a.number("cd0", ge=0.0, lt=0.1),
        compressibility=a.boolean("compressibility", required=False, default=True),
        mach_cap=a.number("mach_cap", required=False, default=0.95, gt=0.0, lt=1.0),
        model=model,
        sections=sections,
        c81_tables=tables,
    )


def _section_data(node: _Node) -> tuple:
    """airfoil.section_data: {defaults: {key: v}, sections: {name: {key: v}}} ->
    SectionCoefficients (each key from the section, else the defaults; all required)."""
    from rotornlp.aero.sections import SectionCoefficients

    defaults = node.mapping("defaults", required=False)
    named = node.mapping("sections")
    if not isinstance(named.value, dict) or len(named.value) < 1:
        raise ProblemError(named.path, "expected a mapping of section names to coefficients")
    out = []
    for name in named.value:
        sec = named.mapping(name)
        values = {}
        for key, limits in SECTION_KEYS.items():
            source_node = sec if sec.has(key) else defaults
            if not source_node.has(key):
                raise ProblemError(_join(sec.path, key), "required (here or in defaults)")
            value = source_node.number(key, **limits)
            field_name = key[:-4] if key.endswith("_deg") else key
            values[field_name] = value * DEGREE if key.endswith("_deg") else value
        out.append(SectionCoefficients(name=str(name), **values))
    t_cs = [s.t_c for s in out]
    if len(set(t_cs)) != len(t_cs):
        raise ProblemError(named.path, "two sections with the same t_c (blending is by t_c)")
    return tuple(sorted(out, key=lambda s: s.t_c))
def _box_thickness_form(root: _Node) -> str:
    """constraints.box_inside_airfoil.thickness_form: naca64 | naca4 (default naca4, the
    envelope of earlier versions)."""
    k = root.mapping("constraints", required=False)
    raw = k.value.get("box_inside_airfoil") if isinstance(k.value, dict) else None
    if not isinstance(raw, dict):
        return "naca4"
    return k.mapping("box_inside_airfoil").choice("thickness_form", THICKNESS_FORMS,
                                                  required=False, default="naca4")


def _validate(doc: dict, source: str | None) -> Problem:
    _check_keys(doc, SCHEMA, "")
    root = _Node(doc)
    name = root.text("name")

    # -- rotor --------------------------------------------------------------------------
    r = root.mapping("rotor")
    blades = r.integer("blades", ge=1, le=12)
    radius = r.number("radius", gt=0.0, unit="m")
    precone = r.number("precone_deg", required=False, default=0.0, ge=-15.0, le=15.0) * DEGREE
    root_offset_r_R = r.number("root_offset_r_R", required=False, default=0.0, ge=0.0, lt=0.5)
    root_radius = root_offset_r_R * radius
    reference_chord = r.number("reference_chord", gt=0.0, unit="m")
    if reference_chord >= 0.5 * radius:
        raise ProblemError(_join(r.path, "reference_chord"), "not a slender blade (c >= R/2)")
    span = r.numbers("aero_span_r_R", required=False, length=2, ge=0.0, le=1.0)
    if span is None:
        span = np.array([root_offset_r_R, 1.0])
    if not span[0] < span[1]:
        raise ProblemError(_join(r.path, "aero_span_r_R"), "start must be below end")
    if span[0] < root_offset_r_R - 1e-12:
        raise ProblemError(
            _join(r.path, "aero_span_r_R"), "aerodynamic span starts inboard of the blade root"
        )
    solidity = blades * reference_chord / (math.pi * radius)

    # -- element layout and geometry tables -----------------------------------------------
    b = root.mapping("blade")
    n = b.integer("elements", ge=1, le=200)
    edges = np.linspace(root_radius, radius, n + 1)
    mids = 0.5 * (edges[:-1] + edges[1:])
    lengths = np.diff(edges)
    lo_aero, hi_aero = span * radius
    aero_fraction = np.clip(
        (np.minimum(edges[1:], hi_aero) - np.maximum(edges[:-1], lo_aero)) / lengths, 0.0, 1.0
    )

    chord_table = _table(b, "chord", "m", radius, gt=0.0)
    chord = _interpolate_midpoints(chord_table, mids, _join(b.path, "chord"), radius)
    if np.any(chord >= 0.5 * radius):
        raise ProblemError(_join(b.path, "chord.m"), "chord >= R/2: not a slender blade")
    tc_table = _table(b, "thickness_ratio", "t_c", radius, gt=0.0, le=0.5)
    thickness_ratio = _interpolate_midpoints(
        tc_table, mids, _join(b.path, "thickness_ratio"), radius
    )
    twist_node_table = _table(b, "twist", "deg", radius, ge=-90.0, le=90.0)
    twist_table = Table(
        twist_node_table.r_R, twist_node_table.radius, _frozen(twist_node_table.values * DEGREE)
    )
    twist = _interpolate_midpoints(twist_table, mids, _join(b.path, "twist"), radius)
    r075 = 0.75 * radius
    if not twist_table.radius[0] <= r075 <= twist_table.radius[-1]:
        raise ProblemError(_join(b.path, "twist.r_R"), "the twist table must include r/R = 0.75")
    at_075 = float(twist_table(r075)) / DEGREE
    if abs(at_075) > 1e-6:
        raise ProblemError(
            _join(b.path, "twist.deg"),
            f"twist must be relative to 0.75R (table gives {at_075:.4g} deg there, expected 0)",
        )
    weights = np.zeros(n)
    if n == 1:
        weights[0] = 1.0
    else:
        k = int(np.clip(np.searchsorted(mids, r075) - 1, 0, n - 2))
        s = (r075 - mids[k]) / (mids[k + 1] - mids[k])
        weights[k], weights[k + 1] = 1.0 - s, s

    # -- airfoil ---------------------------------------------------------------------------
    airfoil = _airfoil(root.mapping("airfoil"), source)

    # -- material and section --------------------------------------------------------------
    material_node = root.mapping("material")
    material = _material(material_node)
    material_name = material_node.text("name", required=False, default="")
    sec = root.mapping("section")
    section_model = sec.choice("model", SECTION_MODELS, required=False, default="thin_wall")
    pretwist = sec.boolean("pretwist_in_section", required=False, default=False)
    fe_mesh = sec.choice("fe_mesh", FE_MESHES, required=False, default="refined")
    if pretwist and section_model != "fe":
        raise ProblemError(_join(sec.path, "pretwist_in_section"),
                           "needs section.model: fe (the thin-walled theory has no pretwist)")
    layup = _layup(sec.mapping("layup"), n)
    if section_model == "fe" and (layup.n_angles != 1 or layup.vary == "ply"):
        raise ProblemError(_join(sec.path, "layup.family"),
                           "section.model: fe supports one-angle layups (cus, cas_flap, "
                           f"cas_lag; vary none or element), not {layup.family}"
                           + (" with vary: ply" if layup.vary == "ply" else ""))
    box = sec.mapping("box")
    width = box.per_element("width_m", n, gt=0.0, unit="m")
    height = box.per_element("height_m", n, gt=0.0, unit="m")
    t_h = box.per_element("wall_thickness_horizontal_m", n, gt=0.0, unit="m")
    t_v = box.per_element("wall_thickness_vertical_m", n, gt=0.0, unit="m")
    center = box.per_element("center_x2_m", n, required=False, default=0.0, unit="m")
    for i in range(n):
        if not 2.0 * t_h[i] < height[i]:
            raise ProblemError(
                _join(box.path, f"wall_thickness_horizontal_m.{i}"),
                f"two horizontal walls ({2e3 * t_h[i]:.2f} mm) fill the box height "
                f"({1e3 * height[i]:.2f} mm)",
            )
        if not 2.0 * t_v[i] < width[i]:
            raise ProblemError(
                _join(box.path, f"wall_thickness_vertical_m.{i}"),
                f"two vertical walls ({2e3 * t_v[i]:.2f} mm) fill the box width "
                f"({1e3 * width[i]:.2f} mm)",
            )
    margins = box_inside_airfoil_margins(width, height, center, chord, thickness_ratio,
                                         thickness_form=_box_thickness_form(root))
    margins = np.atleast_2d(margins)
    for i in range(n):
        if np.min(margins[i]) < 0.0:
            j = int(np.argmin(margins[i]))
            key = "height_m" if j < 2 else "width_m"
            where = ("front corner", "rear corner", "leading edge", "trailing edge")[j]
            raise ProblemError(
                _join(box.path, f"{key}.{i}"),
                f"box of element {i} (r/R {mids[i] / radius:.3f}) is larger than the airfoil: "
                f"{where} {-1e3 * margins[i, j]:.2f} mm outside",
            )
    nsm = sec.per_element("nonstructural_mass_kg_m", n, ge=0.0, unit="kg/m")
    fm = sec.mapping("fixed_mass")
    fixed = fm.per_element("distributed_kg_m", n, ge=0.0, unit="kg/m")
    fixed_x2 = fm.per_element("x2_m", n, required=False, default=0.0, unit="m")
    gyr2 = fm.per_element("radius_of_gyration_x2_m", n, required=False, default=0.0, ge=0.0)
    gyr3 = fm.per_element("radius_of_gyration_x3_m", n, required=False, default=0.0, ge=0.0)
    for i in range(n):
        if abs(fixed_x2[i]) > chord[i]:
            raise ProblemError(_join(fm.path, f"x2_m.{i}"), "centroid outside the chord")
        if gyr2[i] > chord[i]:
            raise ProblemError(
                _join(fm.path, f"radius_of_gyration_x2_m.{i}"), "larger than the chord"
            )
    lumped = []
    raw_lumped = fm.value.get("lumped") if isinstance(fm.value, dict) else None
    for i, _item in enumerate(raw_lumped or []):
        item = _Node(_item, _join(_join(fm.path, "lumped"), i))
        r_R = item.number("r_R", ge=root_offset_r_R, le=1.0)
        mass = item.number("mass_kg", ge=0.0, unit="kg")
        label = item.text("label", required=False, default="")
        lumped.append(LumpedMass(radius=r_R * radius, mass=mass, label=label))

    # -- conditions, inflow, objective, constraints -----------------------------------------
    conditions = _conditions(root.mapping("conditions"), radius, solidity, airfoil.mach_cap)
    names = tuple(c.name for c in conditions)
    inflow_node = root.mapping("inflow")
    inflow = Inflow(inflow_node.integer("radial_states", ge=1, le=30),
                    inflow_node.choice("tip_loss", TIP_LOSS_MODELS, required=False,
                                       default="none"))

    w = root.mapping("objective").mapping("weights")
    _named_subset(w, names)
    weights_by_condition = {c: w.number(c, required=False, default=0.0, ge=0.0) for c in names}
    if sum(weights_by_condition.values()) <= 0.0:
        raise ProblemError(w.path, "at least one weight must be > 0")
    objective = Objective(weights_by_condition)

    k = root.mapping("constraints", required=False)
    thin_max = k.number("thin_wall_ratio_max", required=False, gt=0.0, le=0.5)
    raw_box = k.value.get("box_inside_airfoil") if isinstance(k.value, dict) else None
    if isinstance(raw_box, bool) or raw_box is None:
        box_enforce, clearance = (True if raw_box is None else raw_box), 0.0
    else:
        bn = k.mapping("box_inside_airfoil")
        box_enforce = bn.boolean("enforce", required=False, default=True)
        clearance = bn.number("clearance_m", required=False, default=0.0, ge=0.0, unit="m")
    alpha = k.mapping("alpha_075_max_deg", required=False)
    _named_subset(alpha, names)
    alpha_max = {}
    for c in names:
        limit = alpha.number(c, required=False, gt=0.0, le=30.0, unit="deg")
        if limit is not None:
            alpha_max[c] = limit * DEGREE
    alpha_span = k.mapping("alpha_max_deg", required=False)
    _named_subset(alpha_span, names)
    alpha_span_max = {}
    for c in names:
        limit = alpha_span.number(c, required=False, gt=0.0, le=30.0, unit="deg")
        if limit is not None:
            alpha_span_max[c] = limit * DEGREE
    tsai_wu_elements = _element_indices(k, "tsai_wu_elements", n)
    raw_stab = k.value.get("stability") if isinstance(k.value, dict) else None
    damping_ratio, damping_hz = 0.0, None
    if isinstance(raw_stab, bool) or raw_stab is None:
        stab_enforce, stab_real = bool(raw_stab), 0.0
    else:
        st = k.mapping("stability")
        stab_enforce = st.boolean("enforce", required=False, default=False)
        stab_real = st.number("max_real_part", required=False, default=0.0, le=0.0)
        sd = st.mapping("structural_damping", required=False)
        if sd.has("damping_ratio") or sd.has("reference_frequency_hz"):
            damping_ratio = sd.number("damping_ratio", ge=0.0, lt=1.0)
            damping_hz = sd.number("reference_frequency_hz", gt=0.0, unit="Hz")
    # rotor speed study: shaft torque limit (one number for every condition, or per
    # condition) and helical tip Mach limits per condition
    raw_torque = k.value.get("shaft_torque_max_N_m") if isinstance(k.value, dict) else None
    if isinstance(raw_torque, dict):
        torque_node = k.mapping("shaft_torque_max_N_m")
        torque_max = {c: torque_node.number(c, gt=0.0, unit="N m")
                      for c in names if torque_node.has(c)}
    elif raw_torque is not None:
        limit = k.number("shaft_torque_max_N_m", gt=0.0, unit="N m")
        torque_max = {c: limit for c in names}
    else:
        torque_max = {}
    # (limits of conditions not in the problem are ignored: a one-condition copy stays valid)
    tip_node = k.mapping("tip_mach_max", required=False)
    tip_mach_max = {c: tip_node.number(c, gt=0.0, lt=1.0) for c in names if tip_node.has(c)}
    constraints = Constraints(
        blade_mass_max=k.number("blade_mass_max_kg", required=False, gt=0.0, unit="kg"),
        autorotational_inertia_min=k.number(
            "autorotational_inertia_min_kg_m2", required=False, ge=0.0
        ),
        thin_wall_ratio_max=thin_max,
        box_inside_airfoil=box_enforce,
        box_clearance=clearance,
        alpha_075_max=alpha_max,
        tsai_wu_max=k.number("tsai_wu_max", required=False, gt=0.0),
        tsai_wu_elements=tsai_wu_elements,
        stability_enforce=stab_enforce,
        stability_max_real_part=stab_real,
        shaft_torque_max=torque_max,
        tip_mach_max=tip_mach_max,
        frequency_placement=_frequency_placement(k, names),
        box_thickness_form=_box_thickness_form(root),
        alpha_max=alpha_span_max,
        **_guards(k, names),
        structural_damping=(2 * damping_ratio / (2 * np.pi * damping_hz)
                            if damping_hz else 0.0),
        structural_damping_ratio=damping_ratio,
        structural_damping_frequency_hz=damping_hz,
    )
    if section_model == "thin_wall":
        limit = 0.1 if thin_max is None else thin_max
        ratios = np.atleast_2d(thin_wall_ratios(width, height, t_h, t_v))
        for i in range(n):
            for j, key in enumerate(("wall_thickness_horizontal_m", "wall_thickness_vertical_m")):
                if ratios[i, j] > limit:
                    across = "height" if j == 0 else "width"
                    raise ProblemError(
                        _join(box.path, f"{key}.{i}"),
                        f"thin-wall ratio {ratios[i, j]:.3f} (wall / box {across}) above "
                        f"{limit:g}: outside the thin-walled theory",
                    )

    # -- design ------------------------------------------------------------------------------
    d = root.mapping("design")
    study = d.choice("study", STUDIES)
    if study == "custom":
        fr = d.mapping("free")
        free = {g: fr.boolean(g, required=False, default=False) for g in DESIGN_NAMES}
    else:
        if d.has("free"):
            raise ProblemError(
                _join(d.path, "free"), f"only with study: custom (study '{study}' sets it)"
            )
        free = {g: g in STUDY_PRESETS[study] for g in DESIGN_NAMES}
    if free["ply_angle"] and layup.family == "explicit":
        raise ProblemError(
            _join(d.path, "free.ply_angle" if study == "custom" else "study"),
            "a free ply angle needs a layup family with design angles (not explicit)",
        )
    baseline = {
        "ply_angle": layup.angles(),
        "twist": twist,
        "box_width": width,
        "box_height": height,
        "wall_thickness_horizontal": t_h,
        "wall_thickness_vertical": t_v,
        "nonstructural_mass": nsm,
    }
    positive = {"box_width", "box_height", "wall_thickness_horizontal", "wall_thickness_vertical"}
    bounds_node = d.mapping("bounds", required=False)
    variables = []
    for group, bound_key, size_spec, factor in DESIGN_GROUPS:
        size = n if size_spec == "element" else (
            layup.design_size(n) if size_spec == "layup" else 1)
        initial = baseline[group]
        path = _join(bounds_node.path, bound_key)
        if bounds_node.has(bound_key):
            lower, upper = _bounds(bounds_node, bound_key, factor, size)
            if group == "ply_angle" and size and (np.min(lower) < -90 * DEGREE
                                                  or np.max(upper) > 90 * DEGREE):
                raise ProblemError(path, "ply angle bounds must lie within [-90, 90] deg")
            if group in positive and np.min(lower) <= 0.0:
                raise ProblemError(path, "lower bound must be > 0")
            if group == "nonstructural_mass" and np.min(lower) < 0.0:
                raise ProblemError(path, "lower bound must be >= 0")
            if free[group]:
                outside = np.flatnonzero((initial < lower - 1e-12) | (initial > upper + 1e-12))
                if outside.size:
                    i = int(outside[0])
                    raise ProblemError(
                        path,
                        f"baseline {initial[i] / factor:.6g} (entry {i}) outside "
                        f"[{lower[i] / factor:.6g}, {upper[i] / factor:.6g}]",
                    )
        elif free[group]:
            raise ProblemError(path, f"required: {group} is a free design variable")
        else:
            lower, upper = np.full(size, -np.inf), np.full(size, np.inf)
        variables.append(
            DesignVariable(
                name=group,
                size=size,
                free=free[group],
                initial=_frozen(initial),
                lower=_frozen(lower),
                upper=_frozen(upper),
            )
        )
    design = Design(study=study, variables=tuple(variables))
    conditions = _rotor_speed(d.mapping("rotor_speed", required=False), conditions, radius)

    # -- solver ------------------------------------------------------------------------------
    s = root.mapping("solver", required=False)
    ip = s.mapping("ipopt", required=False)
    ipopt: dict[str, Any] = {}
    for key, kind in _IPOPT_OPTIONS.items():
        if not ip.has(key):
            continue
        if kind is float:
            ipopt[key] = ip.number(key, gt=0.0)
        elif kind is int:
            ipopt[key] = ip.integer(key, ge=0)
        else:
            ipopt[key] = ip.text(key)
    if "linear_solver" in ipopt and ipopt["linear_solver"] not in LINEAR_SOLVERS:
        raise ProblemError(
            _join(ip.path, "linear_solver"),
            f"unknown linear solver '{ipopt['linear_solver']}'"
            + _suggest(ipopt["linear_solver"], LINEAR_SOLVERS),
        )
    if "linear_solver" in ipopt and not linear_solver_available(ipopt["linear_solver"]):
        raise ProblemError(
            _join(ip.path, "linear_solver"),
            f"linear solver '{ipopt['linear_solver']}' is not available in this Ipopt (its "
            "library does not load; mumps always is)",
        )
    an = s.mapping("analysis", required=False)
    solver = SolverOptions(
        ipopt=ipopt,
        analysis_tol=an.number("tol", required=False, default=1e-10, gt=0.0),
        analysis_max_iter=an.integer("max_iter", required=False, default=50, ge=1),
    )

    return Problem(
        name=name,
        source=source,
        document=copy.deepcopy(doc),
        blades=blades,
        radius=radius,
        precone=precone,
        root_radius=root_radius,
        reference_chord=reference_chord,
        aero_span=(float(lo_aero), float(hi_aero)),
        n_elements=n,
        element_edges=_frozen(edges),
        element_midpoints=_frozen(mids),
        element_lengths=_frozen(lengths),
        element_aero_fraction=_frozen(aero_fraction),
        chord=_frozen(chord),
        thickness_ratio=_frozen(thickness_ratio),
        twist=_frozen(twist),
        twist_reference_weights=_frozen(weights),
        chord_table=chord_table,
        thickness_ratio_table=tc_table,
        twist_table=twist_table,
        section_model=section_model,
        fe_mesh=fe_mesh,
        pretwist_in_section=pretwist,
        layup=layup,
        box_width=_frozen(width),
        box_height=_frozen(height),
        wall_thickness_horizontal=_frozen(t_h),
        wall_thickness_vertical=_frozen(t_v),
        box_center_x2=_frozen(center),
        nonstructural_mass=_frozen(nsm),
        fixed_mass_per_length=_frozen(fixed),
        fixed_mass_x2=_frozen(fixed_x2),
        fixed_mass_gyration_x2=_frozen(gyr2),
        fixed_mass_gyration_x3=_frozen(gyr3),
        lumped_masses=tuple(lumped),
        material=material,
        material_name=material_name,
        airfoil=airfoil,
        conditions=conditions,
        inflow=inflow,
        objective=objective,
        constraints=constraints,
        design=design,
        solver=solver,
        whirl_flutter=_whirl_flutter(root),
    )


def _frequency_placement(k: _Node, names: tuple[str, ...]) -> FrequencyPlacement | None:
    """constraints.frequency_placement (FrequencyPlacement) or None when absent."""
    if not k.has("frequency_placement"):
        return None
    fp = k.mapping("frequency_placement")
    margin = fp.number("margin_per_rev", required=False, default=0.1, gt=0.0, lt=0.5)
    raw_modes = fp.value.get("modes", ["flap 1", "lag 1", "torsion 1"])
    path = _join(fp.path, "modes")
    if not isinstance(raw_modes, list) or not raw_modes:
        raise ProblemError(path, "expected a list of mode names such as 'lag 1' or "
                                 "'cyclic flap 2'")
    modes = []
    for i, item in enumerate(raw_modes):
        words = item.split() if isinstance(item, str) else []
        if len(words) == 2:
            words = ["collective", *words]
        ok = (len(words) == 3 and words[0] in MODE_SYSTEMS and words[1] in MODE_TYPES
              and words[2].isdigit() and int(words[2]) >= 1)
        if not ok:
            raise ProblemError(_join(path, i), "expected '[collective|cyclic] "
                               "<flap|lag|torsion|axial> <k>' (k = 1, 2, ...), got "
                               f"{_type_name(item)}")
        modes.append((words[0], words[1], int(words[2])))
    raw_cond = fp.value.get("conditions", list(names))
    cpath = _join(fp.path, "conditions")
    if not isinstance(raw_cond, list) or not raw_cond:
        raise ProblemError(cpath, "expected a list of condition names")
    for i, c in enumerate(raw_cond):
        if c not in names:
            raise ProblemError(_join(cpath, i), f"no condition '{c}' (conditions: "
                               f"{', '.join(names)})")
    return FrequencyPlacement(enforce=bool(fp.boolean("enforce", required=False, default=False)),
                              margin_per_rev=margin, modes=tuple(dict.fromkeys(modes)),
                              conditions=tuple(dict.fromkeys(raw_cond)))


def _vector3(node: _Node, key: str) -> tuple[float, float, float]:
    if not node.has(key):
        return (0.0, 0.0, 0.0)
    return tuple(float(v) for v in node.numbers(key, length=3))  # type: ignore[return-value]


def _whirl_flutter(root: _Node) -> WhirlFlutter | None:
    """whirl_flutter (WhirlFlutter) or None when absent (whirl flutter then not checked)."""
    if not root.has("whirl_flutter"):
        return None
    wf = root.mapping("whirl_flutter")
    altitude, alt_path = _suffix_choice(wf, {"altitude_m": 1.0, "altitude_ft": FOOT},
                                        "altitude", required=False)
    altitude = 0.0 if altitude is None else altitude
    _atmosphere(altitude, alt_path or _join(wf.path, "altitude_m"))
    requirement = wf.number("requirement_kt", gt=0.0, unit="kt")
    sw = wf.mapping("airspeed_sweep_kt")
    v_min = sw.number("min", gt=0.0, unit="kt")
    v_max = sw.number("max", gt=v_min, unit="kt")
    step = sw.number("step", gt=0.0, le=v_max - v_min, unit="kt")
    tolerance = sw.number("tolerance", required=False, default=0.5, gt=0.0, le=step, unit="kt")
    ro = wf.mapping("rotor")
    py = wf.mapping("pylon")
    wing = wf.mapping("wing")
    semispan = wing.number("semispan_m", gt=0.0, unit="m")
    modes_node = wing.mapping("modes")
    if not isinstance(modes_node.value, dict) or not modes_node.value:
        raise ProblemError(modes_node.path, "expected at least one wing mode")
    modes = []
    for name in modes_node.value:
        m = modes_node.mapping(name)
        translation = _vector3(m, "hub_translation")
        rotation = np.array(_vector3(m, "shaft_rotation")) + np.array(
            _vector3(m, "shaft_rotation_per_semispan")) / semispan
        if not any(translation) and not np.any(rotation):
            raise ProblemError(m.path, "the mode neither moves nor rotates the hub (give "
                                       "hub_translation and/or shaft_rotation)")
        modes.append(WingMode(
            name=name, frequency_hz=m.number("frequency_hz", gt=0.0, unit="Hz"),
            damping_ratio=m.number("damping_ratio", ge=0.0, lt=1.0),
            hub_translation=translation, shaft_rotation=tuple(float(v) for v in rotation),
            generalized_mass=m.number("generalized_mass", required=False, gt=0.0)))
    return WhirlFlutter(
        requirement_kt=requirement, altitude=altitude, sweep_min_kt=v_min, sweep_max_kt=v_max,
        sweep_step_kt=step, sweep_tolerance_kt=tolerance,
        rpm=ro.number("rpm", gt=0.0), rotor_mass=ro.number("mass_kg", ge=0.0, unit="kg"),
        delta3=ro.number("delta3_deg", ge=-60.0, le=60.0, unit="deg") * DEGREE,
        gimbal_frequency_per_rev=ro.number("gimbal_frequency_per_rev", ge=1.0, lt=2.0),
        nacelle_mass=py.number("nacelle_mass_kg", ge=0.0, unit="kg"),
        nacelle_length=py.number("nacelle_length_m", ge=0.0, unit="m"),
        nacelle_cg_aft_of_ea=py.number("nacelle_cg_aft_of_ea_m", unit="m"),
        hub_ahead_of_ea=py.number("hub_ahead_of_ea_m", unit="m"),
        semispan=semispan, modes=tuple(modes),
        elastic_blades=bool(wf.boolean("elastic_blades", required=False, default=False)))


def _per_condition(node: _Node, key: str, names, parse) -> dict:
    """{condition: parse(raw, path)} from one value for every condition or a mapping
    {condition: value} (conditions not in the problem ignored, as tip_mach_max)."""
    raw = node.value.get(key) if isinstance(node.value, dict) else None
    path = _join(node.path, key)
    if raw is None:
        return {}
    if isinstance(raw, dict):
        sub = node.mapping(key)
        for name in raw:
            if not isinstance(name, str):
                raise ProblemError(_join(path, name), "expected a condition name")
        return {c: parse(raw[c], _join(sub.path, c)) for c in names if c in raw}
    return {c: parse(raw, path) for c in names}


def _guards(k: _Node, names) -> dict:
    """constraints.elastic_twist_max_deg, torsion_frequency_min_per_rev,
    collective_075_range_deg (rotornlp.guards) -> Constraints fields (SI)."""

    def twist_limit(raw, path):
        value = _to_float(raw, path)
        _check_range(value, path, gt=0.0, lt=90.0)
        return value * DEGREE

    def frequency(raw, path):
        value = _to_float(raw, path)
        _check_range(value, path, gt=0.0, le=20.0)
        return value

    def pitch_range(raw, path):
        if not isinstance(raw, list) or len(raw) != 2:
            raise ProblemError(path, "expected [lower, upper] in deg")
        lower, upper = (_to_float(v, _join(path, i)) for i, v in enumerate(raw))
        for i, v in enumerate((lower, upper)):
            _check_range(v, _join(path, i), ge=-90.0, le=90.0)
        if not lower < upper:
            raise ProblemError(path, f"lower {lower:g} must be below upper {upper:g}")
        return (lower * DEGREE, upper * DEGREE)

    return {"elastic_twist_max": _per_condition(k, "elastic_twist_max_deg", names, twist_limit),
            "torsion_frequency_min": _per_condition(k, "torsion_frequency_min_per_rev", names,
                                                    frequency),
            "collective_075_range": _per_condition(k, "collective_075_range_deg", names,
                                                   pitch_range)}


def _element_indices(node: _Node, key: str, n: int) -> tuple[int, ...]:
    raw = node.value.get(key) if isinstance(node.value, dict) else None
    path = _join(node.path, key)
    if raw is None or raw == "root":
        return (0,)
    if raw == "all":
        return tuple(range(n))
    if isinstance(raw, list) and raw:
        out = []
        for i, item in enumerate(raw):
            if isinstance(item, bool) or not isinstance(item, int) or not 0 <= item < n:
                raise ProblemError(_join(path, i), f"expected an element index 0..{n - 1}")
            out.append(int(item))
        return tuple(sorted(set(out)))
    raise ProblemError(path, "expected root, all, or a list of element indices")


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
    return _validate(doc, source)
