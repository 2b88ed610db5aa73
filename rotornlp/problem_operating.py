"""The operating blocks of a problem file, validated into rotornlp.problem_types: the flight
conditions (with the ICAO atmosphere), the rotor speed as a design variable, the objective,
the constraints and design guards, the design variables, the solver options and the
whirl-flutter support.

The types, bounds, units and defaults of every key come from the declared schema
(rotornlp.schema, through the readers of rotornlp.problem_document.Node); what is here are
the rules between keys: one spelling of rotor speed/airspeed/altitude, the trim that decides
which of ct_sigma/thrust/collective is given, condition names referenced elsewhere, bounds
around the baseline, the helical tip Mach below 1.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from rotornlp.aero.atmosphere import MAXIMUM_ALTITUDE, MINIMUM_ALTITUDE, standard_atmosphere
from rotornlp.errors import ProblemError
from rotornlp.problem_document import (
    Node,
    check_keys,
    check_range,
    join,
    suffix_choice,
    suggest,
    to_float,
    type_name,
)
from rotornlp.problem_types import (
    Condition,
    Constraints,
    Design,
    DesignVariable,
    FrequencyPlacement,
    Layup,
    Objective,
    SolverOptions,
    WhirlFlutter,
    WingMode,
    frozen,
)
from rotornlp.schema import (
    BOUND_PAIR,
    DEGREE,
    DESIGN_GROUPS,
    DESIGN_NAMES,
    MODE_SYSTEMS,
    MODE_TYPES,
    RPM,
    STUDY_PRESETS,
    declared,
)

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


ISA_ALTITUDE_RANGE = (MINIMUM_ALTITUDE, MAXIMUM_ALTITUDE)  # m, rotornlp.aero.atmosphere


def atmosphere(altitude: float, path: str) -> tuple[float, float, float, float]:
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
# flight conditions
# ---------------------------------------------------------------------------------------------
def conditions(node: Node, radius: float, solidity: float) -> tuple[Condition, ...]:
    """conditions: {name: condition} -> Condition tuple (document order), at least one."""
    if not isinstance(node.value, dict) or not node.value:
        raise ProblemError(node.path, "at least one flight condition is required")
    return tuple(_condition(node.mapping(name), str(name), radius, solidity)
                 for name in node.value)


def _condition(c: Node, name: str, radius: float, solidity: float) -> Condition:
    if not isinstance(c.value, dict) or not c.value:
        raise ProblemError(c.path, "empty condition")
    omega, omega_path = suffix_choice(c, "rotor speed")
    airspeed, _ = suffix_choice(c, "axial airspeed")
    altitude, altitude_path = suffix_choice(c, "altitude")
    temperature, pressure, density, sound = atmosphere(altitude, altitude_path)
    trim = c.choice("trim")
    thrust_target = None
    if c.has("thrust_N") and trim != "thrust":
        raise ProblemError(join(c.path, "thrust_N"), "only with trim: thrust")
    if trim == "thrust":
        # thrust held when the rotor speed changes: T = thrust_N, or by default the thrust
        # that ct_sigma gives at this condition's rpm (C_T/sigma rho pi R^2 (Omega R)^2 sigma)
        collective = c.number("collective_deg")
        norm = density * math.pi * radius**2 * (omega * radius) ** 2 * solidity
        if c.has("thrust_N"):
            if c.has("ct_sigma"):
                raise ProblemError(join(c.path, "ct_sigma"),
                                   "give ct_sigma or thrust_N with trim: thrust, not both")
            thrust_target = c.number("thrust_N", required=True)
            ct_sigma = thrust_target / norm
            limit = c.field("ct_sigma").lt  # the declared range of ct_sigma
            if not ct_sigma < limit:
                raise ProblemError(join(c.path, "thrust_N"),
                                   f"C_T/sigma {ct_sigma:.3f} at this rpm: must be < {limit:g}")
        else:
            ct_sigma = c.number("ct_sigma", required=True)
            thrust_target = ct_sigma * norm
    elif trim == "ct_sigma":
        ct_sigma = c.number("ct_sigma", required=True)
        collective = c.number("collective_deg")
    else:
        if c.has("ct_sigma"):
            raise ProblemError(
                join(c.path, "ct_sigma"), "not with trim: collective (thrust is an output)"
            )
        ct_sigma = None
        collective = c.number("collective_deg", required=True)
    default_metric = "figure_of_merit" if airspeed == 0.0 else "axial_efficiency"
    metric = c.choice("metric", default=default_metric)
    if metric == "axial_efficiency" and airspeed <= 0.0:
        raise ProblemError(
            join(c.path, "metric"), "axial_efficiency needs an airspeed > 0 (eta = T V / P)"
        )
    helical_mach = math.hypot(omega * radius, airspeed) / sound
    if helical_mach >= 1.0:
        raise ProblemError(
            omega_path,
            f"helical tip Mach number {helical_mach:.3f} >= 1: outside the thin-airfoil model",
        )
    return Condition(
        name=name, metric=metric, trim=trim, ct_sigma=ct_sigma,
        collective=None if collective is None else collective * DEGREE,
        omega=omega, airspeed=airspeed, altitude=altitude, temperature=temperature,
        pressure=pressure, density=density, speed_of_sound=sound, radius=radius,
        solidity=solidity, thrust_target=thrust_target,
    )


def rotor_speed(node: Node, conditions: tuple, radius: float) -> tuple:
    """``design.rotor_speed``: {free: [condition, ...], bounds_rpm: {condition: [lo, hi]}} ->
    the conditions with rotor_speed_free and omega_bounds (rad/s) set. lo == hi pins the
    speed (an NLP variable with equal bounds); the nominal rpm need not lie inside."""
    names = tuple(c.name for c in conditions)
    node.field("free", "names")
    raw = node.value.get("free") if isinstance(node.value, dict) else None
    free_path = join(node.path, "free")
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
            raise ProblemError(join(free_path, i), f"'{item}' is not a flight condition"
                               + suggest(item, names))
    # bounds of conditions not in the problem are ignored (a one-condition copy of a file
    # stays valid); only the free conditions' bounds are read
    bounds_node = node.mapping("bounds_rpm")
    out = []
    for c in conditions:
        path = join(bounds_node.path, c.name)
        if bounds_node.has(c.name):  # checked even when unused: a reversed pair is a typo
            lower, upper = bounds_node.numbers(c.name)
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


def named_subset(node: Node, names: tuple[str, ...]) -> None:
    """Every key of the mapping at ``node`` is a flight condition."""
    if isinstance(node.value, dict):
        for key in node.value:
            if key not in names:
                raise ProblemError(
                    join(node.path, key), "not a flight condition" + suggest(key, names)
                )


def objective(w: Node, names: tuple[str, ...]) -> Objective:
    """objective.weights: {condition: weight} (absent: 0), at least one > 0."""
    named_subset(w, names)
    weights = {c: w.number(c) for c in names}
    if sum(weights.values()) <= 0.0:
        raise ProblemError(w.path, "at least one weight must be > 0")
    return Objective(weights)


# ---------------------------------------------------------------------------------------------
# constraints
# ---------------------------------------------------------------------------------------------
def box_thickness_form(k: Node) -> str:
    """constraints.box_inside_airfoil.thickness_form: naca64 | naca4 (default naca4, the
    envelope of earlier versions); ``k`` the constraints node."""
    raw = k.value.get("box_inside_airfoil") if isinstance(k.value, dict) else None
    if not isinstance(raw, dict):
        return "naca4"
    return k.mapping("box_inside_airfoil").choice("thickness_form")


def _per_condition_limits(node: Node, key: str, names, factor: float = 1.0) -> dict:
    """{condition: limit * factor} of a mapping of per-condition limits (``node.key``)."""
    limits = node.mapping(key)
    out = {}
    for c in names:
        limit = limits.number(c)
        if limit is not None:
            out[c] = limit * factor
    return out


def constraints(k: Node, names: tuple[str, ...], n: int) -> Constraints:
    """constraints (Constraints, SI); ``names`` the conditions, ``n`` the elements."""
    raw_box = k.value.get("box_inside_airfoil") if isinstance(k.value, dict) else None
    if isinstance(raw_box, bool) or raw_box is None:
        box_enforce, clearance = (True if raw_box is None else raw_box), 0.0
    else:
        bn = k.mapping("box_inside_airfoil")
        box_enforce, clearance = bn.boolean("enforce"), bn.number("clearance_m")
    named_subset(k.mapping("alpha_075_max_deg"), names)
    named_subset(k.mapping("alpha_max_deg"), names)
    raw_stab = k.value.get("stability") if isinstance(k.value, dict) else None
    damping_ratio, damping_hz = 0.0, None
    if isinstance(raw_stab, bool) or raw_stab is None:
        stab_enforce, stab_real = bool(raw_stab), 0.0
    else:
        st = k.mapping("stability")
        stab_enforce, stab_real = st.boolean("enforce"), st.number("max_real_part")
        sd = st.mapping("structural_damping")
        if sd.has("damping_ratio") or sd.has("reference_frequency_hz"):
            damping_ratio = sd.number("damping_ratio", required=True)
            damping_hz = sd.number("reference_frequency_hz", required=True)
    return Constraints(
        blade_mass_max=k.number("blade_mass_max_kg"),
        autorotational_inertia_min=k.number("autorotational_inertia_min_kg_m2"),
        thin_wall_ratio_max=k.number("thin_wall_ratio_max"),
        box_inside_airfoil=box_enforce,
        box_clearance=clearance,
        alpha_075_max=_per_condition_limits(k, "alpha_075_max_deg", names, DEGREE),
        tsai_wu_max=k.number("tsai_wu_max"),
        tsai_wu_elements=_element_indices(k, "tsai_wu_elements", n),
        stability_enforce=stab_enforce,
        stability_max_real_part=stab_real,
        # limits of conditions not in the problem are ignored: a one-condition copy of a
        # file stays valid
        shaft_torque_max=_per_condition(k, "shaft_torque_max_N_m", names),
        tip_mach_max=_per_condition_limits(k, "tip_mach_max", names),
        frequency_placement=_frequency_placement(k, names),
        box_thickness_form=box_thickness_form(k),
        alpha_max=_per_condition_limits(k, "alpha_max_deg", names, DEGREE),
        elastic_twist_max=_per_condition(k, "elastic_twist_max_deg", names, DEGREE),
        torsion_frequency_min=_per_condition(k, "torsion_frequency_min_per_rev", names),
        collective_075_range=_per_condition(k, "collective_075_range_deg", names, DEGREE),
        structural_damping=(2 * damping_ratio / (2 * np.pi * damping_hz)
                            if damping_hz else 0.0),
        structural_damping_ratio=damping_ratio,
        structural_damping_frequency_hz=damping_hz,
    )


def _per_condition(node: Node, key: str, names, factor: float = 1.0) -> dict:
    """{condition: value * factor} from one value for every condition or a mapping
    {condition: value} (conditions not in the problem ignored, as tip_mach_max); a value
    is a number or, for a declared [lower, upper] item, a pair with lower < upper."""
    raw = node.value.get(key) if isinstance(node.value, dict) else None
    path = join(node.path, key)
    item = node.field(key, "per_condition").item

    def parse(value, where):
        if item.kind == "number":
            number = to_float(value, where)
            check_range(number, where, **item.limits)
            return number * factor
        if not isinstance(value, list) or len(value) != item.length:
            raise ProblemError(where, f"expected [lower, upper] in {node.field(key).unit}")
        lower, upper = (to_float(v, join(where, i)) for i, v in enumerate(value))
        for i, v in enumerate((lower, upper)):
            check_range(v, join(where, i), **item.limits)
        if not lower < upper:
            raise ProblemError(where, f"lower {lower:g} must be below upper {upper:g}")
        return (lower * factor, upper * factor)

    if raw is None:
        return {}
    if isinstance(raw, dict):
        for name in raw:
            if not isinstance(name, str):
                raise ProblemError(join(path, name), "expected a condition name")
        return {c: parse(raw[c], join(path, c)) for c in names if raw.get(c) is not None}
    return {c: parse(raw, path) for c in names}


def _element_indices(node: Node, key: str, n: int) -> tuple[int, ...]:
    default = node.field(key, "elements").default
    raw = node.value.get(key) if isinstance(node.value, dict) else None
    path = join(node.path, key)
    if raw is None:
        raw = default
    if raw == "root":
        return (0,)
    if raw == "all":
        return tuple(range(n))
    if isinstance(raw, list) and raw:
        out = []
        for i, item in enumerate(raw):
            if isinstance(item, bool) or not isinstance(item, int) or not 0 <= item < n:
                raise ProblemError(join(path, i), f"expected an element index 0..{n - 1}")
            out.append(int(item))
        return tuple(sorted(set(out)))
    raise ProblemError(path, "expected root, all, or a list of element indices")


def _frequency_placement(k: Node, names: tuple[str, ...]) -> FrequencyPlacement | None:
    """constraints.frequency_placement (FrequencyPlacement) or None when absent."""
    if not k.has("frequency_placement"):
        return None
    fp = k.mapping("frequency_placement")
    default_modes = fp.field("modes", "mode_names").default
    raw_modes = fp.value.get("modes")  # null: absent, the declared default
    if raw_modes is None:
        raw_modes = list(default_modes)
    path = join(fp.path, "modes")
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
            raise ProblemError(join(path, i), "expected '[collective|cyclic] "
                               "<flap|lag|torsion|axial> <k>' (k = 1, 2, ...), got "
                               f"{type_name(item)}")
        modes.append((words[0], words[1], int(words[2])))
    raw_cond = fp.value.get("conditions") if fp.field("conditions", "names") else None
    if raw_cond is None:
        raw_cond = list(names)
    cpath = join(fp.path, "conditions")
    if not isinstance(raw_cond, list) or not raw_cond:
        raise ProblemError(cpath, "expected a list of condition names")
    for i, c in enumerate(raw_cond):
        if c not in names:
            raise ProblemError(join(cpath, i), f"no condition '{c}' (conditions: "
                               f"{', '.join(names)})")
    return FrequencyPlacement(enforce=bool(fp.boolean("enforce")),
                              margin_per_rev=fp.number("margin_per_rev"),
                              modes=tuple(dict.fromkeys(modes)),
                              conditions=tuple(dict.fromkeys(raw_cond)))


# ---------------------------------------------------------------------------------------------
# design variables, solver, whirl flutter
# ---------------------------------------------------------------------------------------------
def _bounds(node: Node, key: str, factor: float, size: int) -> tuple[np.ndarray, np.ndarray]:
    """[lower, upper] (same for every element) or {lower: [...], upper: [...]} -> SI arrays."""
    path = join(node.path, key)
    raw = node.value.get(key) if isinstance(node.value, dict) else None
    if isinstance(raw, list):
        pair = node.numbers(key, length=2)
        lower, upper = np.full(size, pair[0] * factor), np.full(size, pair[1] * factor)
    elif isinstance(raw, dict):
        check_keys(raw, BOUND_PAIR, path)
        b = Node(raw, path, BOUND_PAIR)
        lower = b.per_element("lower", size) * factor
        upper = b.per_element("upper", size) * factor
    else:
        raise ProblemError(path, "expected [lower, upper] or {lower: ..., upper: ...}")
    for i in range(size):
        if not lower[i] < upper[i]:
            raise ProblemError(path, f"lower bound must be below the upper bound (entry {i})")
    return lower, upper


def _free_groups(d: Node, study: str, layup: Layup) -> dict[str, bool]:
    if study == "custom":
        fr = d.mapping("free", required=True)
        free = {g: fr.boolean(g) for g in DESIGN_NAMES}
    else:
        if d.has("free"):
            raise ProblemError(
                join(d.path, "free"), f"only with study: custom (study '{study}' sets it)"
            )
        free = {g: g in STUDY_PRESETS[study] for g in DESIGN_NAMES}
    if free["ply_angle"] and layup.family == "explicit":
        raise ProblemError(
            join(d.path, "free.ply_angle" if study == "custom" else "study"),
            "a free ply angle needs a layup family with design angles (not explicit)",
        )
    return free


def design(d: Node, layup: Layup, baseline: dict, n: int) -> Design:
    """design: the study, the free groups and their bounds around the ``baseline`` (SI
    arrays by group name) -> Design."""
    study = d.choice("study")
    free = _free_groups(d, study, layup)
    positive = {"box_width", "box_height", "wall_thickness_horizontal", "wall_thickness_vertical"}
    bounds_node = d.mapping("bounds")
    angle = declared("section.layup.ply_angle_deg")
    ply_range = (angle.ge, angle.le)  # the declared range of a ply angle (deg)
    variables = []
    for group, bound_key, size_spec, factor in DESIGN_GROUPS:
        size = n if size_spec == "element" else (
            layup.design_size(n) if size_spec == "layup" else 1)
        initial = baseline[group]
        path = join(bounds_node.path, bound_key)
        if bounds_node.has(bound_key):
            lower, upper = _bounds(bounds_node, bound_key, factor, size)
            if group == "ply_angle" and size and (np.min(lower) < ply_range[0] * DEGREE
                                                  or np.max(upper) > ply_range[1] * DEGREE):
                raise ProblemError(path, f"ply angle bounds must lie within [{ply_range[0]:g}, "
                                         f"{ply_range[1]:g}] deg")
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
        variables.append(DesignVariable(name=group, size=size, free=free[group],
                                        initial=frozen(initial), lower=frozen(lower),
                                        upper=frozen(upper)))
    return Design(study=study, variables=tuple(variables))


def solver(s: Node) -> SolverOptions:
    """solver: the Ipopt options given (passed through) and the analysis Newton settings."""
    ip = s.mapping("ipopt")
    readers = {"number": ip.number, "integer": ip.integer, "text": ip.text,
               "choice": ip.choice}
    ipopt = {key: readers[spec.kind](key) for key, spec in ip.spec.fields.items()
             if ip.has(key)}
    if "linear_solver" in ipopt and not linear_solver_available(ipopt["linear_solver"]):
        raise ProblemError(
            join(ip.path, "linear_solver"),
            f"linear solver '{ipopt['linear_solver']}' is not available in this Ipopt (its "
            "library does not load; mumps always is)",
        )
    an = s.mapping("analysis")
    return SolverOptions(ipopt=ipopt, analysis_tol=an.number("tol"),
                         analysis_max_iter=an.integer("max_iter"))


def _vector3(node: Node, key: str) -> tuple[float, float, float]:
    if not node.has(key):
        return (0.0, 0.0, 0.0)
    return tuple(float(v) for v in node.numbers(key))  # type: ignore[return-value]


def whirl_flutter(root: Node) -> WhirlFlutter | None:
    """whirl_flutter (WhirlFlutter) or None when absent (whirl flutter then not checked)."""
    if not root.has("whirl_flutter"):
        return None
    wf = root.mapping("whirl_flutter")
    altitude, alt_path = suffix_choice(wf, "altitude")
    altitude = 0.0 if altitude is None else altitude
    atmosphere(altitude, alt_path or join(wf.path, "altitude_m"))
    requirement = wf.number("requirement_kt")
    sw = wf.mapping("airspeed_sweep_kt")
    v_min = sw.number("min")
    v_max = sw.number("max", gt=v_min)
    step = sw.number("step", le=v_max - v_min)
    tolerance = sw.number("tolerance", le=step)
    ro, py, wing = wf.mapping("rotor"), wf.mapping("pylon"), wf.mapping("wing")
    semispan = wing.number("semispan_m")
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
            name=name, frequency_hz=m.number("frequency_hz"),
            damping_ratio=m.number("damping_ratio"),
            hub_translation=translation, shaft_rotation=tuple(float(v) for v in rotation),
            generalized_mass=m.number("generalized_mass")))
    return WhirlFlutter(
        requirement_kt=requirement, altitude=altitude, sweep_min_kt=v_min,
        sweep_max_kt=v_max, sweep_step_kt=step, sweep_tolerance_kt=tolerance,
        rpm=ro.number("rpm"), rotor_mass=ro.number("mass_kg"),
        delta3=ro.number("delta3_deg") * DEGREE,
        gimbal_frequency_per_rev=ro.number("gimbal_frequency_per_rev"),
        nacelle_mass=py.number("nacelle_mass_kg"),
        nacelle_length=py.number("nacelle_length_m"),
        nacelle_cg_aft_of_ea=py.number("nacelle_cg_aft_of_ea_m"),
        hub_ahead_of_ea=py.number("hub_ahead_of_ea_m"),
        semispan=semispan, modes=tuple(modes),
        elastic_blades=bool(wf.boolean("elastic_blades") or wf.boolean("elastic_constraint")),
        elastic_constraint=bool(wf.boolean("elastic_constraint")))
