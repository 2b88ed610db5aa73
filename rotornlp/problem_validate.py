"""A problem document validated into a ``Problem`` (rotornlp.problem_types, SI units, arrays at
the element midpoints): the rotor, the element layout and the geometry tables, the airfoil,
the material, the section (layup, box, masses), then the operating blocks of
rotornlp.problem_operating.

The types, bounds, units and defaults of every key come from the declared schema
(rotornlp.schema, read through rotornlp.problem_document.Node); what is here are the rules
between keys: the tables cover the element midpoints and the twist is zero at 0.75R, the box
inside the airfoil with its walls thinner than the box, the layup family and its angles, the
positive-definite compliance of the material. The first problem found is raised as
``ProblemError(dotted_path, message)`` (document order, unknown keys first).
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np

from rotornlp import problem_operating as operating
from rotornlp.errors import ProblemError
from rotornlp.problem_document import Node, check_keys, check_range, join, to_float
from rotornlp.problem_types import Airfoil, Inflow, Layup, LumpedMass, Problem, Table, frozen
from rotornlp.schema import DEGREE, PROBLEM
from rotornlp.section.geometry import box_inside_airfoil_margins, thin_wall_ratios
from rotornlp.section.laminate import Material
from rotornlp.section.thinwall import BALANCED_FAMILIES, FAMILY_ANGLES, WALL_NAMES


def _table(node: Node, key: str, value_key: str, radius: float) -> Table:
    t = node.mapping(key)
    r_R = t.numbers("r_R")
    values = t.numbers(value_key)
    if len(values) != len(r_R):
        raise ProblemError(
            join(t.path, value_key), f"expected {len(r_R)} values (as r_R), got {len(values)}"
        )
    steps = np.diff(r_R)
    if np.any(steps <= 0.0):
        i = int(np.argmax(steps <= 0.0)) + 1
        raise ProblemError(join(join(t.path, "r_R"), i), "r_R must increase strictly")
    return Table(r_R=frozen(r_R), radius=frozen(r_R * radius), values=frozen(values))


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


def _rotor(r: Node) -> dict:
    """rotor -> blades, radius (m), precone (rad), root radius (m), reference chord (m),
    aerodynamic span r/R [start, end], solidity."""
    blades = r.integer("blades")
    radius = r.number("radius")
    precone = r.number("precone_deg") * DEGREE
    root_offset_r_R = r.number("root_offset_r_R")
    reference_chord = r.number("reference_chord")
    if reference_chord >= 0.5 * radius:
        raise ProblemError(join(r.path, "reference_chord"), "not a slender blade (c >= R/2)")
    span = r.numbers("aero_span_r_R")
    if span is None:
        span = np.array([root_offset_r_R, 1.0])
    if not span[0] < span[1]:
        raise ProblemError(join(r.path, "aero_span_r_R"), "start must be below end")
    if span[0] < root_offset_r_R - 1e-12:
        raise ProblemError(
            join(r.path, "aero_span_r_R"), "aerodynamic span starts inboard of the blade root"
        )
    return {"blades": blades, "radius": radius, "precone": precone,
            "root_offset_r_R": root_offset_r_R, "root_radius": root_offset_r_R * radius,
            "reference_chord": reference_chord, "span": span,
            "solidity": blades * reference_chord / (math.pi * radius)}


def _blade(b: Node, rotor: dict) -> dict:
    """blade -> the element layout (edges, midpoints, lengths, aerodynamic fraction) and the
    chord, thickness ratio and twist at the midpoints, with the 0.75R twist weights."""
    radius = rotor["radius"]
    n = b.integer("elements")
    edges = np.linspace(rotor["root_radius"], radius, n + 1)
    mids = 0.5 * (edges[:-1] + edges[1:])
    lengths = np.diff(edges)
    lo_aero, hi_aero = rotor["span"] * radius
    aero_fraction = np.clip(
        (np.minimum(edges[1:], hi_aero) - np.maximum(edges[:-1], lo_aero)) / lengths, 0.0, 1.0
    )
    chord_table = _table(b, "chord", "m", radius)
    chord = _interpolate_midpoints(chord_table, mids, join(b.path, "chord"), radius)
    if np.any(chord >= 0.5 * radius):
        raise ProblemError(join(b.path, "chord.m"), "chord >= R/2: not a slender blade")
    tc_table = _table(b, "thickness_ratio", "t_c", radius)
    thickness_ratio = _interpolate_midpoints(
        tc_table, mids, join(b.path, "thickness_ratio"), radius
    )
    twist_deg = _table(b, "twist", "deg", radius)
    twist_table = Table(twist_deg.r_R, twist_deg.radius, frozen(twist_deg.values * DEGREE))
    twist = _interpolate_midpoints(twist_table, mids, join(b.path, "twist"), radius)
    r075 = 0.75 * radius
    if not twist_table.radius[0] <= r075 <= twist_table.radius[-1]:
        raise ProblemError(join(b.path, "twist.r_R"), "the twist table must include r/R = 0.75")
    at_075 = float(twist_table(r075)) / DEGREE
    if abs(at_075) > 1e-6:
        raise ProblemError(
            join(b.path, "twist.deg"),
            f"twist must be relative to 0.75R (table gives {at_075:.4g} deg there, expected 0)",
        )
    weights = np.zeros(n)
    if n == 1:
        weights[0] = 1.0
    else:
        k = int(np.clip(np.searchsorted(mids, r075) - 1, 0, n - 2))
        s = (r075 - mids[k]) / (mids[k + 1] - mids[k])
        weights[k], weights[k + 1] = 1.0 - s, s
    return {"n_elements": n, "element_edges": frozen(edges), "element_midpoints": frozen(mids),
            "element_lengths": frozen(lengths), "element_aero_fraction": frozen(aero_fraction),
            "chord": frozen(chord), "thickness_ratio": frozen(thickness_ratio),
            "twist": frozen(twist), "twist_reference_weights": frozen(weights),
            "chord_table": chord_table, "thickness_ratio_table": tc_table,
            "twist_table": twist_table, "aero_span": (float(lo_aero), float(hi_aero))}


def _material(m: Node) -> Material:
    """Material in SI (Pa, kg/m^3), checked for a positive-definite compliance."""
    out: dict[str, Any] = {}
    for key in ("E1", "E2", "E3", "G12", "G13", "G23", "nu12", "nu13", "nu23", "density"):
        out[key] = m.number(key)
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
            join(m.path, "nu12"),
            "Poisson ratios too large for the moduli (compliance not positive definite)",
        )
    s = m.mapping("strength")
    out.update({k: s.number(k) for k in ("Xt", "Xc", "Yt", "Yc", "S")})
    return Material.from_dict(out, m.path)


def _layup(node: Node, n_elements: int) -> Layup:
    """section.layup: family, ply_angle_deg (a number for every design angle, or a list of the
    family's k angles; with vary: element also a list of n_elements entries, each a number
    (k = 1) or a list of k; with vary: ply a list of k or k * plies_per_wall), plies_per_wall,
    vary (none | element | ply); or family: explicit with walls_deg."""
    family = node.choice("family")
    if family != "explicit":
        if node.has("walls_deg"):
            raise ProblemError(join(node.path, "walls_deg"), "only with family: explicit")
        plies = node.integer("plies_per_wall")
        if family in BALANCED_FAMILIES and plies % 2:
            raise ProblemError(join(node.path, "plies_per_wall"),
                               f"{family} has balanced [+t/-t] walls: needs an even number of "
                               f"plies per wall (got {plies})")
        vary = node.choice("vary")
        if vary == "ply" and family in BALANCED_FAMILIES:
            raise ProblemError(join(node.path, "vary"),
                               f"vary: ply would unbalance the walls of {family} (use element "
                               "or none)")
        k = FAMILY_ANGLES[family]
        angles = _layup_angles(node, k, plies, vary, n_elements)
        if vary == "none" and k == 1:
            return Layup(family, float(angles[0]), plies, None, vary)
        return Layup(family, tuple(float(a) for a in angles), plies, None, vary)
    for key in ("ply_angle_deg", "plies_per_wall", "vary"):
        if node.has(key):
            raise ProblemError(join(node.path, key), "not with family: explicit")
    walls_node = node.mapping("walls_deg", required=True)
    walls = {wall: tuple(float(a) * DEGREE for a in walls_node.numbers(wall))
             for wall in WALL_NAMES}
    return Layup("explicit", None, None, walls)


def _layup_angles(node: Node, k: int, plies: int, vary: str, n_elements: int) -> np.ndarray:
    """section.layup.ply_angle_deg -> the baseline design angles (rad, Layup.ply_angle order)."""
    path = join(node.path, "ply_angle_deg")
    limits = node.field("ply_angle_deg", "angles").limits
    raw = node.raw("ply_angle_deg", True)

    def angle(value, where):
        v = to_float(value, where)
        check_range(v, where, **limits)
        return v * DEGREE

    per_ply = plies if vary == "ply" else 1
    if not isinstance(raw, list):
        return np.full(k * per_ply * (n_elements if vary == "element" else 1), angle(raw, path))
    if vary == "element" and len(raw) == n_elements and (k == 1 or isinstance(raw[0], list)):
        out = []
        for i, item in enumerate(raw):
            where = join(path, i)
            if k == 1:
                out.append(angle(item, where))
                continue
            if not isinstance(item, list) or len(item) != k:
                raise ProblemError(where, f"expected a list of {k} angles (deg)")
            out.extend(angle(v, join(where, j)) for j, v in enumerate(item))
        return np.array(out)
    allowed = [k] if per_ply == 1 else sorted({k, k * per_ply})
    if len(raw) not in allowed:
        extra = f" or {n_elements} per-element entries" if vary == "element" else ""
        counts = " or ".join(map(str, allowed))
        raise ProblemError(path, f"expected one number or a list of {counts} "
                                 f"angles (deg) for this layup ({k} design angle(s)"
                                 f"{', per ply' if per_ply > 1 else ''}){extra}, got "
                                 f"{len(raw)} values")
    values = np.array([angle(v, join(path, j)) for j, v in enumerate(raw)])
    if per_ply > 1 and len(raw) == k:
        values = np.repeat(values, per_ply)  # angle j of every ply: index j * plies + p
    if vary == "element":
        values = np.tile(values, n_elements)  # element-major
    return values


def _airfoil(a: Node, source: str | None) -> Airfoil:
    """The airfoil block (Airfoil): the model, its data, one-line errors naming the path."""
    model = a.choice("model")
    sections, tables = (), ()
    if model == "section_data":
        sections = _section_data(a.mapping("section_data", required=True))
    if model == "c81":
        from rotornlp.aero.c81 import C81Error, read_c81

        base = Path(source).parent if source else Path.cwd()
        t = a.mapping("c81", required=True)
        raw = t.value.get("tables") if isinstance(t.value, dict) else None
        if not isinstance(raw, list) or not raw:
            raise ProblemError(join(t.path, "tables"), "expected a list of {t_c, file}")
        items = []
        for node in t.items("tables"):
            file = base / node.text("file")
            if not file.is_file():
                raise ProblemError(join(node.path, "file"), f"no such file: {file}")
            try:
                table = read_c81(file)
            except C81Error as error:
                raise ProblemError(join(node.path, "file"), str(error)) from None
            items.append((node.number("t_c"), table))
        tables = tuple(sorted(items, key=lambda x: x[0]))
    return Airfoil(
        lift_slope=a.number("lift_slope"),
        cd0=a.number("cd0"),
        compressibility=a.boolean("compressibility"),
        mach_cap=a.number("mach_cap"),
        model=model,
        sections=sections,
        c81_tables=tables,
    )


def _section_data(node: Node) -> tuple:
    """airfoil.section_data: {defaults: {key: v}, sections: {name: {key: v}}} ->
    SectionCoefficients (each key from the section, else the defaults; all required)."""
    from rotornlp.aero.sections import SectionCoefficients

    defaults = node.mapping("defaults")
    named = node.mapping("sections")
    if not isinstance(named.value, dict) or len(named.value) < 1:
        raise ProblemError(named.path, "expected a mapping of section names to coefficients")
    out = []
    for name in named.value:
        sec = named.mapping(name)
        values = {}
        for key in sec.spec.fields:
            source_node = sec if sec.has(key) else defaults
            if not source_node.has(key):
                raise ProblemError(join(sec.path, key), "required (here or in defaults)")
            value = source_node.number(key)
            field_name = key[:-4] if key.endswith("_deg") else key
            values[field_name] = value * DEGREE if key.endswith("_deg") else value
        out.append(SectionCoefficients(name=str(name), **values))
    t_cs = [s.t_c for s in out]
    if len(set(t_cs)) != len(t_cs):
        raise ProblemError(named.path, "two sections with the same t_c (blending is by t_c)")
    return tuple(sorted(out, key=lambda s: s.t_c))


def _box(box: Node, blade: dict, radius: float, thickness_form: str) -> dict:
    """section.box per element (m): the walls thinner than the box, the box inside the
    airfoil envelope (``thickness_form``)."""
    n = blade["n_elements"]
    width = box.per_element("width_m", n)
    height = box.per_element("height_m", n)
    t_h = box.per_element("wall_thickness_horizontal_m", n)
    t_v = box.per_element("wall_thickness_vertical_m", n)
    center = box.per_element("center_x2_m", n)
    for i in range(n):
        if not 2.0 * t_h[i] < height[i]:
            raise ProblemError(
                join(box.path, f"wall_thickness_horizontal_m.{i}"),
                f"two horizontal walls ({2e3 * t_h[i]:.2f} mm) fill the box height "
                f"({1e3 * height[i]:.2f} mm)",
            )
        if not 2.0 * t_v[i] < width[i]:
            raise ProblemError(
                join(box.path, f"wall_thickness_vertical_m.{i}"),
                f"two vertical walls ({2e3 * t_v[i]:.2f} mm) fill the box width "
                f"({1e3 * width[i]:.2f} mm)",
            )
    margins = box_inside_airfoil_margins(width, height, center, blade["chord"],
                                         blade["thickness_ratio"], thickness_form=thickness_form)
    margins = np.atleast_2d(margins)
    mids = blade["element_midpoints"]
    for i in range(n):
        if np.min(margins[i]) < 0.0:
            j = int(np.argmin(margins[i]))
            key = "height_m" if j < 2 else "width_m"
            where = ("front corner", "rear corner", "leading edge", "trailing edge")[j]
            raise ProblemError(
                join(box.path, f"{key}.{i}"),
                f"box of element {i} (r/R {mids[i] / radius:.3f}) is larger than the airfoil: "
                f"{where} {-1e3 * margins[i, j]:.2f} mm outside",
            )
    return {"box_width": width, "box_height": height, "wall_thickness_horizontal": t_h,
            "wall_thickness_vertical": t_v, "box_center_x2": center}


def _thin_wall_check(box: Node, out: dict, limit: float | None, n: int) -> None:
    """The thin-walled theory's range: t_h/H and t_v/W <= limit (default 0.1)."""
    limit = 0.1 if limit is None else limit
    ratios = np.atleast_2d(thin_wall_ratios(out["box_width"], out["box_height"],
                                            out["wall_thickness_horizontal"],
                                            out["wall_thickness_vertical"]))
    for i in range(n):
        for j, key in enumerate(("wall_thickness_horizontal_m", "wall_thickness_vertical_m")):
            if ratios[i, j] > limit:
                across = "height" if j == 0 else "width"
                raise ProblemError(
                    join(box.path, f"{key}.{i}"),
                    f"thin-wall ratio {ratios[i, j]:.3f} (wall / box {across}) above "
                    f"{limit:g}: outside the thin-walled theory",
                )


def _fixed_mass(fm: Node, blade: dict, rotor: dict) -> dict:
    """section.fixed_mass: distributed (kg/m, its centroid and radii of gyration, m) and the
    lumped masses (inside the blade)."""
    n, chord = blade["n_elements"], blade["chord"]
    fixed = fm.per_element("distributed_kg_m", n)
    fixed_x2 = fm.per_element("x2_m", n)
    gyr2 = fm.per_element("radius_of_gyration_x2_m", n)
    gyr3 = fm.per_element("radius_of_gyration_x3_m", n)
    for i in range(n):
        if abs(fixed_x2[i]) > chord[i]:
            raise ProblemError(join(fm.path, f"x2_m.{i}"), "centroid outside the chord")
        if gyr2[i] > chord[i]:
            raise ProblemError(
                join(fm.path, f"radius_of_gyration_x2_m.{i}"), "larger than the chord"
            )
    lumped = []
    for item in fm.items("lumped"):
        r_R = item.number("r_R", ge=rotor["root_offset_r_R"])  # from the root cutout
        lumped.append(LumpedMass(radius=r_R * rotor["radius"], mass=item.number("mass_kg"),
                                 label=item.text("label")))
    return {"fixed_mass_per_length": frozen(fixed), "fixed_mass_x2": frozen(fixed_x2),
            "fixed_mass_gyration_x2": frozen(gyr2), "fixed_mass_gyration_x3": frozen(gyr3),
            "lumped_masses": tuple(lumped)}


def _section(sec: Node, root: Node, blade: dict, rotor: dict) -> tuple[dict, Node]:
    """section -> the Problem fields of the section (model, layup, box, masses) and the box
    node (for the thin-wall check once the constraints are read)."""
    n = blade["n_elements"]
    section_model = sec.choice("model")
    pretwist = sec.boolean("pretwist_in_section")
    fe_mesh = sec.choice("fe_mesh")
    if pretwist and section_model != "fe":
        raise ProblemError(join(sec.path, "pretwist_in_section"),
                           "needs section.model: fe (the thin-walled theory has no pretwist)")
    layup = _layup(sec.mapping("layup"), n)
    if section_model == "fe" and (layup.n_angles != 1 or layup.vary == "ply"):
        raise ProblemError(join(sec.path, "layup.family"),
                           "section.model: fe supports one-angle layups (cus, cas_flap, "
                           f"cas_lag; vary none or element), not {layup.family}"
                           + (" with vary: ply" if layup.vary == "ply" else ""))
    box = sec.mapping("box")
    form = operating.box_thickness_form(root.mapping("constraints"))
    out = _box(box, blade, rotor["radius"], form)
    out["nonstructural_mass"] = sec.per_element("nonstructural_mass_kg_m", n)
    out.update(_fixed_mass(sec.mapping("fixed_mass"), blade, rotor))
    out.update(section_model=section_model, fe_mesh=fe_mesh, pretwist_in_section=pretwist,
               layup=layup)
    return out, box


def validate(doc: dict, source: str | None) -> Problem:
    """The problem document ``doc`` (from ``source``, for the files it names) -> Problem."""
    check_keys(doc, PROBLEM, "")
    root = Node(doc)
    name = root.text("name")
    root.text("description")  # free text, only checked to be text
    rotor = _rotor(root.mapping("rotor"))
    blade = _blade(root.mapping("blade"), rotor)
    airfoil = _airfoil(root.mapping("airfoil"), source)
    material_node = root.mapping("material")
    material = _material(material_node)
    material_name = material_node.text("name", default="")
    section, box = _section(root.mapping("section"), root, blade, rotor)
    n, radius = blade["n_elements"], rotor["radius"]

    conditions = operating.conditions(root.mapping("conditions"), radius, rotor["solidity"])
    names = tuple(c.name for c in conditions)
    inflow_node = root.mapping("inflow")
    inflow = Inflow(inflow_node.integer("radial_states"), inflow_node.choice("tip_loss"))
    objective = operating.objective(root.mapping("objective").mapping("weights"), names)
    constraints = operating.constraints(root.mapping("constraints"), names, n)
    if section["section_model"] == "thin_wall":
        _thin_wall_check(box, section, constraints.thin_wall_ratio_max, n)
    baseline = {"ply_angle": section["layup"].angles(), "twist": blade["twist"],
                **{g: section[g] for g in ("box_width", "box_height",
                                           "wall_thickness_horizontal",
                                           "wall_thickness_vertical", "nonstructural_mass")}}
    design = operating.design(root.mapping("design"), section["layup"], baseline, n)
    d = root.mapping("design")
    conditions = operating.rotor_speed(d.mapping("rotor_speed"), conditions, radius)
    solver = operating.solver(root.mapping("solver"))
    for key in ("box_width", "box_height", "wall_thickness_horizontal",
                "wall_thickness_vertical", "box_center_x2", "nonstructural_mass"):
        section[key] = frozen(section[key])
    return Problem(
        name=name, source=source, document=copy.deepcopy(doc),
        blades=rotor["blades"], radius=radius, precone=rotor["precone"],
        root_radius=rotor["root_radius"], reference_chord=rotor["reference_chord"],
        **blade, **section, material=material, material_name=material_name, airfoil=airfoil,
        conditions=conditions, inflow=inflow, objective=objective, constraints=constraints,
        design=design, solver=solver, whirl_flutter=operating.whirl_flutter(root),
    )
