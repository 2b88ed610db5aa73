"""The problem-file schema, declared once: every key with its type, unit, bounds, default and a
one-line doc.

From this one declaration (``PROBLEM``) come

* the validation of ``rotornlp.problem`` (its readers take type, bounds, unit and default
  from here: ``rotornlp.problem_document._Node``); the rules between keys (lengths equal to
  ``blade.elements``, condition names, the box inside the airfoil, ...) stay code, in
  ``rotornlp.problem_validate`` and ``rotornlp.problem_operating``;
* the allowed keys (unknown keys, ``--set`` paths);
* the reference page of the problem file (``python -m rotornlp.schema --markdown``, committed
  as docs/problem_file.md) and a JSON Schema (draft-07, ``python -m rotornlp.schema
  --json-schema``, committed as docs/problem.schema.json) for the YAML language servers of
  editors: completion, hover docs and inline errors for what one key can tell (types,
  ranges, choices, unknown keys); both written by rotornlp.schema.export.

Units: a key names its unit by its suffix (``*_deg``, ``*_m``, ``*_kt``, ...); ``unit`` below is
the unit of the value as written in the YAML (converted to SI at load time).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from rotornlp.aero.atmosphere import MAXIMUM_ALTITUDE, MINIMUM_ALTITUDE
from rotornlp.aero.tip_loss import TIP_LOSS_MODELS
from rotornlp.section.geometry import THICKNESS_FORMS
from rotornlp.section.thinwall import LAYUP_FAMILIES as FAMILY_LAYUPS
from rotornlp.section.thinwall import LAYUP_VARY, WALL_NAMES

# ---------------------------------------------------------------------------------------------
# units (YAML unit -> SI factor)
# ---------------------------------------------------------------------------------------------
DEGREE = math.pi / 180.0  # rad
RPM = 2.0 * math.pi / 60.0  # rad/s per rev/min
KNOT = 1852.0 / 3600.0  # m/s (international nautical mile per hour)
FOOT = 0.3048  # m (international foot)

# ---------------------------------------------------------------------------------------------
# vocabularies
# ---------------------------------------------------------------------------------------------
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
FE_MESHES = ("crude", "refined")
LINEAR_SOLVERS = ("mumps", "spral", "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso")
MODE_TYPES = ("flap", "lag", "torsion", "axial")
MODE_SYSTEMS = ("collective", "cyclic")
# a frequency_placement mode name, "[collective|cyclic] <flap|lag|torsion|axial> <k>"
MODE_NAME_PATTERN = (r"^\s*((collective|cyclic)\s+)?(flap|lag|torsion|axial)\s+0*[1-9][0-9]*"
                     r"\s*$")

# ---------------------------------------------------------------------------------------------
# the declarations
# ---------------------------------------------------------------------------------------------
#: value types of a Field: what the YAML value is (JSON Schema in _value_schema)
KINDS = {
    "number": "number",
    "integer": "integer",
    "boolean": "true/false",
    "text": "text",
    "choice": "choice",
    "numbers": "list of numbers",
    "per_element": "number or list (one per element)",
    "per_condition": "for every condition, or {condition: value}",
    "bounds": "[lower, upper] or {lower, upper}",
    "angles": "number, list, or list of lists",
    "names": "list of condition names",
    "elements": "root, all, or list of element indices",
    "mode_names": "list of mode names",
}


@dataclass(frozen=True)
class Field:
    """One key whose value is read as a whole: ``kind`` (KINDS), the unit of the YAML value,
    bounds (gt/ge/lt/le, in that unit, on each number), default (None: none), required
    (absent or null is an error), choices, list length; ``item`` the Field of each value of
    a per_condition key. A required field has no default."""

    kind: str
    doc: str
    unit: str = ""
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    default: Any = None
    required: bool = False
    choices: tuple = ()
    length: int | None = None
    min_length: int = 1
    item: Field | None = None
    note: str = ""  # why the bounds, appended to a range error

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"unknown field kind {self.kind!r}")
        if self.required and self.default is not None:
            raise ValueError(f"a required field has no default ({self.doc!r})")

    @property
    def limits(self) -> dict:
        """The bounds and unit as keyword arguments of the range check."""
        out = {k: getattr(self, k) for k in ("gt", "ge", "lt", "le")
               if getattr(self, k) is not None}
        if self.unit:
            out["unit"] = self.unit
        if self.note:
            out["note"] = self.note
        return out


@dataclass(frozen=True)
class Spelling:
    """One quantity a Section may give in one of several units: exactly one of ``keys``
    (at most one when not required), each key with its factor to SI."""

    label: str
    keys: dict
    required: bool = True


@dataclass(frozen=True)
class Section:
    """A mapping of fixed keys. ``shorthand``: true/false may stand for it (``{enforce: ...}``);
    ``spellings``: quantities given by one of several keys (Spelling)."""

    doc: str
    fields: dict
    required: bool = True
    shorthand: bool = False
    spellings: tuple = ()

    def spelling(self, label: str) -> Spelling:
        return next(s for s in self.spellings if s.label == label)


@dataclass(frozen=True)
class MapOf:
    """A mapping of user-chosen names (condition names, wing modes, airfoil sections)."""

    doc: str
    item: Any
    required: bool = True


@dataclass(frozen=True)
class ListOf:
    """A list whose items follow ``item``."""

    doc: str
    item: Any
    required: bool = False


# Field constructors: a key is required unless it has a default or says required=False
def number(doc, unit="", *, required=None, default=None, **bounds) -> Field:
    return Field("number", doc, unit, default=default,
                 required=default is None if required is None else required, **bounds)


def integer(doc, *, required=None, default=None, **bounds) -> Field:
    return Field("integer", doc, default=default,
                 required=default is None if required is None else required, **bounds)


def boolean(doc, *, required=None, default=None) -> Field:
    return Field("boolean", doc, default=default,
                 required=default is None if required is None else required)


def text(doc, *, required=None, default=None) -> Field:
    return Field("text", doc, default=default,
                 required=default is None if required is None else required)


def choice(choices, doc, *, required=None, default=None) -> Field:
    return Field("choice", doc, default=default, choices=tuple(choices),
                 required=default is None if required is None else required)


def numbers(doc, unit="", *, required=True, length=None, min_length=1, **bounds) -> Field:
    return Field("numbers", doc, unit, required=required, length=length, min_length=min_length,
                 **bounds)


def per_element(doc, unit="", *, required=None, default=None, **bounds) -> Field:
    return Field("per_element", doc, unit, default=default,
                 required=default is None if required is None else required, **bounds)


def optional(kind, doc, unit="", **rest) -> Field:
    return Field(kind, doc, unit, required=False, **rest)


#: the mapping form of design bounds, {lower: ..., upper: ...} (a number or one per entry)
BOUND_PAIR = Section("per-entry bounds", {
    "lower": per_element("lower bound (one number or one per entry)"),
    "upper": per_element("upper bound (one number or one per entry)"),
})


def _table(value_key: str, doc: str, unit: str, **bounds) -> Section:
    return Section(doc, {
        "r_R": numbers("abscissa r/R, strictly increasing", min_length=2, ge=0.0, le=1.0),
        value_key: numbers(f"values at r_R ({unit or 'dimensionless'}), as many as r_R", unit,
                           min_length=2, **bounds),
    })


#: airfoil.section_data coefficients (rotornlp.aero.sections.SectionCoefficients; *_deg ->
#: rad), each given in the section or in ``defaults``
SECTION_KEYS = {
    "r_R": optional("number", "radial station of the section (documentary; blending is by t_c)",
                    ge=0.0, le=1.0),
    "t_c": optional("number", "thickness ratio t/c of the section", gt=0.0, le=0.5),
    "lift_slope": optional("number", "lift-curve slope", "per rad", gt=2.0, le=8.0),
    "alpha0_deg": optional("number", "zero-lift angle", "deg", ge=-15.0, le=15.0),
    "cl_max": optional("number", "maximum lift coefficient at low Mach", gt=0.2, le=3.0),
    "cl_min": optional("number", "minimum (negative stall) lift coefficient", ge=-3.0, lt=-0.1),
    "cl_max_mach_half": optional("number", "maximum lift coefficient at Mach 0.5", gt=0.1,
                                 le=2.0),
    "cl_max_high_mach_ratio": optional("number", "cl_max at high Mach over cl_max at Mach 0.5",
                                       gt=0.0, le=1.0),
    "cd_min": optional("number", "minimum drag coefficient", gt=0.0, lt=0.1),
    "alpha_cd_min_deg": optional("number", "angle of minimum drag", "deg", ge=-15.0, le=15.0),
    "cd_alpha2": optional("number", "quadratic drag rise below stall", "per rad^2", ge=0.0,
                          le=10.0),
    "cd_separation": optional("number", "drag rise coefficient past separation", ge=0.0,
                              le=10.0),
    "cd90": optional("number", "drag coefficient at 90 deg (flat plate)", gt=0.5, le=3.0),
    "cm0": optional("number", "pitching moment coefficient about the quarter chord", ge=-0.5,
                    le=0.5),
    "cm_separated": optional("number", "pitching moment amplitude of separated flow", ge=0.0,
                             le=2.0),
    "korn_kappa": optional("number", "Korn technology factor of the drag-divergence Mach",
                           gt=0.5, le=1.1),
    "separation_angle_deg": optional("number", "angle where the flow separates", "deg",
                                     ge=10.0, le=60.0),
    "separation_width_deg": optional("number", "width of the smooth separation blend", "deg",
                                     gt=0.5, le=20.0),
}

#: solver.ipopt options passed through to Ipopt (names as Ipopt's): float > 0, int >= 0, text
_IPOPT_FLOAT = ("tol", "acceptable_tol", "constr_viol_tol", "dual_inf_tol", "compl_inf_tol",
                "max_cpu_time", "mu_init", "bound_push", "bound_frac")
_IPOPT_INT = ("acceptable_iter", "max_iter", "print_level")
_IPOPT_TEXT = ("mu_strategy", "nlp_scaling_method", "hessian_approximation",
               "warm_start_init_point", "honor_original_bounds")
_IPOPT_ORDER = ("tol", "acceptable_tol", "acceptable_iter", "constr_viol_tol", "dual_inf_tol",
                "compl_inf_tol", "max_iter", "max_cpu_time", "linear_solver", "print_level",
                "mu_strategy", "mu_init", "nlp_scaling_method", "bound_push", "bound_frac",
                "hessian_approximation", "warm_start_init_point", "honor_original_bounds")


def _ipopt_field(key: str) -> Field:
    if key == "linear_solver":
        return optional("choice", "Ipopt linear solver (must load in this Ipopt; mumps always "
                        "does)", choices=LINEAR_SOLVERS)
    if key in _IPOPT_FLOAT:
        return optional("number", f"Ipopt option {key}", gt=0.0)
    if key in _IPOPT_INT:
        return optional("integer", f"Ipopt option {key}", ge=0)
    return optional("text", f"Ipopt option {key} (checked by Ipopt)")


_ATMOSPHERE = (f"outside the standard atmosphere model [{MINIMUM_ALTITUDE:.0f}, "
               f"{MAXIMUM_ALTITUDE:.0f}] m")


def _condition() -> Section:
    return Section("one flight condition (axial flow)", {
        "ct_sigma": optional("number", "thrust coefficient over solidity C_T/sigma (trim "
                             "ct_sigma; or thrust with trim: thrust)", gt=0.0, lt=0.3),
        "rpm": optional("number", "rotor speed (or omega_rad_s)", "rpm", gt=0.0),
        "omega_rad_s": optional("number", "rotor speed (or rpm)", "rad/s", gt=0.0),
        "airspeed_kt": optional("number", "axial airspeed (or airspeed_m_s)", "kt", ge=0.0),
        "airspeed_m_s": optional("number", "axial airspeed (or airspeed_kt)", "m/s", ge=0.0),
        "altitude_ft": optional("number", "altitude in the ICAO atmosphere (or altitude_m)",
                                "ft", ge=MINIMUM_ALTITUDE / FOOT, le=MAXIMUM_ALTITUDE / FOOT,
                                note=_ATMOSPHERE),
        "altitude_m": optional("number", "altitude in the ICAO atmosphere (or altitude_ft)",
                               "m", ge=MINIMUM_ALTITUDE, le=MAXIMUM_ALTITUDE, note=_ATMOSPHERE),
        "trim": choice(TRIM_MODES, "what closes the trim: C_T/sigma, a thrust, or a fixed "
                       "collective", default="ct_sigma"),
        "collective_deg": optional("number", "collective pitch at 0.75R (fixed with trim: "
                                   "collective, else the initial guess)", "deg", ge=-90.0,
                                   le=90.0),
        "thrust_N": optional("number", "rotor thrust target (trim: thrust; default the thrust "
                             "of ct_sigma at this rpm)", "N", gt=0.0),
        "metric": optional("choice", "the performance metric of the condition (default "
                           "figure_of_merit in hover, axial_efficiency with airspeed)",
                           choices=METRICS),
    }, spellings=(Spelling("rotor speed", {"rpm": RPM, "omega_rad_s": 1.0}),
                  Spelling("axial airspeed", {"airspeed_kt": KNOT, "airspeed_m_s": 1.0}),
                  Spelling("altitude", {"altitude_ft": FOOT, "altitude_m": 1.0})))


def _constraints() -> Section:
    return Section("limits of the design (each absent = not imposed)", {
        "blade_mass_max_kg": optional("number", "blade mass limit (one blade)", "kg", gt=0.0),
        "autorotational_inertia_min_kg_m2": optional(
            "number", "minimum autorotational inertia of one blade about the shaft", "kg m^2",
            ge=0.0),
        "thin_wall_ratio_max": optional("number", "limit on t_h/H and t_v/W (thin_wall model "
                                        "also checks the baseline against it, default 0.1)",
                                        gt=0.0, le=0.5),
        "box_inside_airfoil": Section("the box inside the airfoil envelope (true/false or a "
                                      "mapping; default true)", {
            "enforce": boolean("impose the box-inside-airfoil constraint", default=True),
            "clearance_m": number("skin clearance between box and envelope", "m", default=0.0,
                                  ge=0.0),
            "thickness_form": choice(THICKNESS_FORMS, "thickness envelope of the airfoil",
                                     default="naca4"),
        }, required=False, shorthand=True),
        "alpha_075_max_deg": MapOf("angle-of-attack limit at 0.75R per condition",
                                   optional("number", "limit", "deg", gt=0.0, le=30.0),
                                   required=False),
        "alpha_max_deg": MapOf("angle-of-attack limit at every aerodynamic station per "
                               "condition", optional("number", "limit", "deg", gt=0.0, le=30.0),
                               required=False),
        "tsai_wu_max": optional("number", "Tsai-Wu failure index limit", gt=0.0),
        "tsai_wu_elements": optional("elements", "elements where the Tsai-Wu index is "
                                     "imposed", default="root"),
        "stability": Section("aeroelastic stability (true/false or a mapping; default false)", {
            "enforce": boolean("impose stability in the optimization (else a post-check)",
                               default=False),
            "max_real_part": number("limit on every eigenvalue real part", "1/s", default=0.0,
                                    le=0.0),
            "structural_damping": Section("stiffness-proportional structural damping mu = 2 "
                                          "zeta / (2 pi f_ref); absent: undamped", {
                "damping_ratio": optional("number", "damping ratio zeta at f_ref (with "
                                          "reference_frequency_hz)", ge=0.0, lt=1.0),
                "reference_frequency_hz": optional("number", "reference frequency f_ref (with "
                                                   "damping_ratio)", "Hz", gt=0.0),
            }, required=False),
        }, required=False, shorthand=True),
        "frequency_placement": Section("keep mode frequencies away from integer per-rev", {
            "enforce": boolean("add the rows to the sequential stability constraint (else "
                               "only reported)", default=False),
            "margin_per_rev": number("minimum |f/Omega - n|", "per rev", default=0.1, gt=0.0,
                                     lt=0.5),
            "modes": optional("mode_names", "modes '[collective|cyclic] <flap|lag|torsion|"
                              "axial> <k>'", default=("flap 1", "lag 1", "torsion 1")),
            "conditions": optional("names", "conditions where it applies (default all)"),
        }, required=False),
        "shaft_torque_max_N_m": optional("per_condition", "rotor shaft torque limit", "N m",
                                         item=optional("number", "limit", "N m", gt=0.0)),
        "tip_mach_max": MapOf("helical tip Mach limit sqrt((Omega R)^2 + V^2)/a per condition",
                              optional("number", "limit", gt=0.0, lt=1.0), required=False),
        "elastic_twist_max_deg": optional(
            "per_condition", "limit on |elastic twist| at every node (design guard)", "deg",
            item=optional("number", "limit", gt=0.0, lt=90.0)),
        "torsion_frequency_min_per_rev": optional(
            "per_condition", "minimum first-torsion frequency estimate (design guard)",
            "per rev", item=optional("number", "limit", gt=0.0, le=20.0)),
        "collective_075_range_deg": optional(
            "per_condition", "collective pitch range at 0.75R [lower, upper] (design guard)",
            "deg", item=numbers("[lower, upper]", length=2, ge=-90.0, le=90.0)),
    }, required=False)


def _whirl_flutter() -> Section:
    mode = Section("one wing/pylon mode, per unit modal coordinate", {
        "frequency_hz": number("uncoupled non-spinning frequency (with the rotor mass)", "Hz",
                               gt=0.0),
        "damping_ratio": number("viscous damping ratio", ge=0.0, lt=1.0),
        "hub_translation": numbers("hub translation [X, Y, Z] (X along the shaft toward "
                                   "flight, Z up)", "m", required=False, length=3),
        "shaft_rotation": numbers("shaft rotation [X, Y, Z]", "rad", required=False, length=3),
        "shaft_rotation_per_semispan": numbers("shaft rotation times the semispan", "rad m",
                                               required=False, length=3),
        "generalized_mass": optional("number", "generalized mass of the support alone "
                                     "(default the rigid nacelle at the wing tip)",
                                     "kg or kg m^2", gt=0.0),
    })
    return Section("the wing/pylon of the whirl-flutter check (absent: not checked)", {
        "requirement_kt": number("required whirl-flutter-free airspeed", "kt", gt=0.0),
        "altitude_m": optional("number", "altitude of the check (or altitude_ft; default 0)",
                               "m", ge=MINIMUM_ALTITUDE, le=MAXIMUM_ALTITUDE, note=_ATMOSPHERE),
        "altitude_ft": optional("number", "altitude of the check (or altitude_m)", "ft",
                                ge=MINIMUM_ALTITUDE / FOOT, le=MAXIMUM_ALTITUDE / FOOT,
                                note=_ATMOSPHERE),
        "elastic_blades": boolean("also the elastic-blade post-check", default=False),
        "elastic_constraint": boolean(
            "with constraints.stability.enforce: the elastic-blade modes at the sweep's "
            "airspeeds up to the requirement are linearized rows of the sequential stability "
            "constraint (implies the elastic-blade post-check)", default=False),
        "airspeed_sweep_kt": Section("the airspeed sweep of the check", {
            "min": number("first airspeed", "kt", gt=0.0),
            "max": number("last airspeed (> min)", "kt", gt=0.0),
            "step": number("airspeed step (<= max - min)", "kt", gt=0.0),
            "tolerance": number("bisection tolerance of the flutter speed (<= step)", "kt",
                                default=0.5, gt=0.0),
        }),
        "rotor": Section("the rotor on the pylon", {
            "rpm": number("rotor speed of the check", "rpm", gt=0.0),
            "mass_kg": number("rotor mass", "kg", ge=0.0),
            "delta3_deg": number("pitch-flap coupling angle delta3", "deg", ge=-60.0, le=60.0),
            "gimbal_frequency_per_rev": number("gimbal flap frequency", "per rev", ge=1.0,
                                               lt=2.0),
        }),
        "pylon": Section("the nacelle, a rigid uniform body", {
            "nacelle_mass_kg": number("nacelle mass", "kg", ge=0.0),
            "nacelle_length_m": number("nacelle length", "m", ge=0.0),
            "nacelle_cg_aft_of_ea_m": number("nacelle centre of gravity aft of the wing "
                                             "elastic axis", "m"),
            "hub_ahead_of_ea_m": number("hub ahead of the wing elastic axis", "m"),
        }),
        "wing": Section("the wing", {
            "semispan_m": number("wing semispan", "m", gt=0.0),
            "modes": MapOf("the wing/pylon modes by name (at least one)", mode),
        }),
    }, required=False, spellings=(Spelling("altitude", {"altitude_m": 1.0, "altitude_ft": FOOT},
                                           required=False),))


def _design() -> Section:
    return Section("the design variables", {
        "study": choice(STUDIES, "which groups are free: a preset or custom (design.free)"),
        "free": Section("free flags per group (required with study: custom, only then)", {
            name: boolean(f"{name} is free", default=False) for name in DESIGN_NAMES
        }, required=False),
        "bounds": Section("bounds of the groups, in the key's unit (required for a free "
                          "group)", {
            key: optional("bounds", f"bounds of {name}", _unit_of(key))
            for name, key, _, _ in DESIGN_GROUPS
        }, required=False),
        "rotor_speed": Section("rotor speed as a design variable", {
            "free": optional("names", "conditions whose rotor speed is free"),
            "bounds_rpm": MapOf("rotor-speed bounds [lower, upper] per condition (lower == "
                                "upper pins it)", numbers("[lower, upper]", "rpm", length=2,
                                                          gt=0.0), required=False),
        }, required=False),
    })


def _unit_of(key: str) -> str:
    for suffix, unit in (("_deg", "deg"), ("_kg_m", "kg/m"), ("_m", "m")):
        if key.endswith(suffix):
            return unit
    return ""


def _section() -> Section:
    return Section("the structural section: a composite box beam", {
        "model": choice(SECTION_MODELS, "closed-form thin-walled box or finite-element "
                        "section", default="thin_wall"),
        "fe_mesh": choice(FE_MESHES, "mesh level of the finite-element section",
                          default="refined"),
        "pretwist_in_section": boolean("pretwist in the section stiffness (needs model: fe)",
                                       default=False),
        "layup": Section("the box layup: a coupling family and its design angles", {
            "family": choice(LAYUP_FAMILIES, "layup rule from k design angles to the walls' "
                             "plies (explicit: fixed lists)"),
            "ply_angle_deg": optional("angles", "baseline design angle(s): a number, k, or "
                                      "per element / per ply (not with explicit)", "deg",
                                      ge=-90.0, le=90.0),
            "plies_per_wall": optional("integer", "plies in every wall (even for balanced "
                                       "families; not with explicit)", default=1, ge=1,
                                       le=200),
            "vary": optional("choice", "how the design angles vary (not with explicit)",
                             choices=LAYUP_VARY, default="none"),
            "walls_deg": Section("fixed ply angles per wall, outer to inner (only with "
                                 "explicit)", {
                wall: numbers(f"{wall} wall ply angles", "deg", ge=-90.0, le=90.0)
                for wall in WALL_NAMES
            }, required=False),
        }),
        "box": Section("the box per element", {
            "width_m": per_element("box width W", "m", gt=0.0),
            "height_m": per_element("box height H", "m", gt=0.0),
            "wall_thickness_horizontal_m": per_element("top/bottom wall thickness t_h", "m",
                                                       gt=0.0),
            "wall_thickness_vertical_m": per_element("leading/trailing wall thickness t_v",
                                                     "m", gt=0.0),
            "center_x2_m": per_element("box centre from the quarter chord, + toward the leading "
                                       "edge", "m",
                                       default=0.0),
        }),
        "nonstructural_mass_kg_m": per_element("nonstructural mass (a design group)", "kg/m",
                                               ge=0.0),
        "fixed_mass": Section("fixed (non-design) mass of the blade", {
            "distributed_kg_m": per_element("distributed fixed mass", "kg/m", ge=0.0),
            "x2_m": per_element("its chordwise centroid from the quarter chord, + toward the "
                                "leading edge (|x2| <= chord)", "m",
                                default=0.0),
            "radius_of_gyration_x2_m": per_element("chordwise radius of gyration (<= chord)",
                                                   "m", default=0.0, ge=0.0),
            "radius_of_gyration_x3_m": per_element("flapwise radius of gyration", "m",
                                                   default=0.0, ge=0.0),
            "lumped": ListOf("point masses on the reference line", Section("a point mass", {
                "r_R": number("radial position r/R (from the root cutout to 1)", ge=0.0,
                              le=1.0),
                "mass_kg": number("mass", "kg", ge=0.0),
                "label": text("what it is", default=""),
            })),
        }),
    })


def _airfoil() -> Section:
    sections = {k: v for k, v in SECTION_KEYS.items()}
    return Section("section aerodynamics", {
        "model": choice(AIRFOIL_MODELS, "thin airfoil (the paper's), fitted section "
                        "coefficients, or C81 tables", default="thin_airfoil"),
        "lift_slope": number("incompressible lift-curve slope (every model: starting guess, "
                             "whirl flutter)", "per rad", gt=0.0, le=8.0),
        "cd0": number("profile drag coefficient of the thin airfoil", ge=0.0, lt=0.1),
        "compressibility": boolean("Mach corrections on/off", default=True),
        "mach_cap": number("local Mach number cap (smooth)", default=0.95, gt=0.0, lt=1.0),
        "section_data": Section("section coefficients (model: section_data), blended by t_c", {
            "defaults": Section("coefficients shared by every section", sections,
                                required=False),
            "sections": MapOf("named sections, each coefficient here or in defaults",
                              Section("one airfoil section", sections)),
        }, required=False),
        "c81": Section("C81 tables (model: c81)", {
            "tables": ListOf("one table per thickness ratio", Section("a C81 table", {
                "t_c": number("thickness ratio of the table", gt=0.0, le=0.5),
                "file": text("C81 file, relative to the problem file"),
            }), required=True),
        }, required=False),
    })


PROBLEM = Section("a rotornlp problem file", {
    "name": text("name of the problem"),
    "description": optional("text", "free text"),
    "rotor": Section("the rotor", {
        "blades": integer("number of blades Q", ge=1, le=12),
        "radius": number("rotor radius R", "m", gt=0.0),
        "precone_deg": number("precone beta0", "deg", default=0.0, ge=-15.0, le=15.0),
        "root_offset_r_R": number("root cutout r/R where the beam starts", default=0.0,
                                  ge=0.0, lt=0.5),
        "reference_chord": number("reference chord of the solidity (< R/2)", "m", gt=0.0),
        "aero_span_r_R": numbers("aerodynamic span [start, end] r/R (default [root offset, "
                                 "1])", required=False, length=2, ge=0.0, le=1.0),
    }),
    "blade": Section("the blade layout and geometry tables", {
        "elements": integer("number of equal beam elements", ge=1, le=200),
        "chord": _table("m", "chord table", "m", gt=0.0),
        "thickness_ratio": _table("t_c", "thickness ratio table", "", gt=0.0, le=0.5),
        "twist": _table("deg", "built-in twist table, zero at r/R 0.75", "deg", ge=-90.0,
                        le=90.0),
    }),
    "airfoil": _airfoil(),
    "material": Section("the composite ply material (orthotropic)", {
        "name": optional("text", "material name"),
        **{k: number(f"modulus {k}", "Pa", gt=0.0) for k in ("E1", "E2", "E3")},
        **{k: number(f"shear modulus {k}", "Pa", gt=0.0) for k in ("G12", "G13", "G23")},
        **{k: number(f"Poisson ratio {k}", gt=-1.0, lt=1.0) for k in ("nu12", "nu13", "nu23")},
        "density": number("density", "kg/m^3", gt=0.0),
        "strength": Section("ply strengths", {
            "Xt": number("longitudinal tensile strength", "Pa", gt=0.0),
            "Xc": number("longitudinal compressive strength", "Pa", gt=0.0),
            "Yt": number("transverse tensile strength", "Pa", gt=0.0),
            "Yc": number("transverse compressive strength", "Pa", gt=0.0),
            "S": number("in-plane shear strength", "Pa", gt=0.0),
        }),
    }),
    "section": _section(),
    "conditions": MapOf("the flight conditions by name (at least one)", _condition()),
    "inflow": Section("Peters-He finite-state inflow", {
        "radial_states": integer("number of axisymmetric radial states", ge=1, le=30),
        "tip_loss": choice(TIP_LOSS_MODELS, "finite-blade tip loss at the blade",
                           default="none"),
    }),
    "objective": Section("maximize sum_c weights[c] metric_c", {
        "weights": MapOf("weight per condition (absent: 0; at least one > 0)",
                         number("weight", default=0.0, ge=0.0)),
    }),
    "constraints": _constraints(),
    "design": _design(),
    "whirl_flutter": _whirl_flutter(),
    "solver": Section("solver settings", {
        "ipopt": Section("Ipopt options passed through", {
            key: _ipopt_field(key) for key in _IPOPT_ORDER}, required=False),
        "analysis": Section("Newton settings of the analysis", {
            "tol": number("Newton residual tolerance", default=1e-10, gt=0.0),
            "max_iter": integer("Newton iteration limit", default=50, ge=1),
        }, required=False),
    }, required=False),
})


def child(spec, key):
    """The declaration of ``key`` under ``spec`` (a Section, MapOf or ListOf); KeyError when
    the key is not allowed there."""
    if isinstance(spec, ListOf):
        if isinstance(key, int) or (isinstance(key, str) and key.lstrip("-").isdigit()):
            return spec.item
        raise KeyError(key)
    if isinstance(spec, Section) and key in spec.fields:
        return spec.fields[key]
    if isinstance(spec, MapOf):
        return spec.item
    raise KeyError(key)


def declared(path: str):
    """The declaration at a dotted path of fixed keys, e.g. ``declared("rotor.radius")``."""
    spec = PROBLEM
    for key in path.split("."):
        spec = child(spec, key)
    return spec


def allowed_keys(spec) -> list[str]:
    """The fixed keys of a Section (none for a MapOf or a Field)."""
    return list(spec.fields) if isinstance(spec, Section) else []



__all__ = ["PROBLEM", "BOUND_PAIR", "SECTION_KEYS", "Field", "Section", "MapOf", "ListOf",
           "Spelling",
           "child", "declared", "allowed_keys", "KINDS"]

