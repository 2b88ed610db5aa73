"""The blade: design variables -> section stiffness and mass -> beam data, totals, constraints.

Design variables (paper, "Optimization Problem"), in this fixed order:
ply_angle (rad: the layup rule's k design angles, k = 1 for the paper's CUS/CAS families;
k * N with ``section.layup.vary: element``, element-major), twist (N, rad, built-in twist
of each element relative to 0.75R),
box_width, box_height (N each, outer, m), wall_thickness_horizontal,
wall_thickness_vertical (N each, m), nonstructural_mass (N, kg/m at the quarter chord):
1 + 6 N = 73 for the paper's 12 elements.

Section stage (rotornlp.section.blade_section_function, written once in SX and mapped over the
elements) gives per element the classical 4x4 stiffness S about the quarter-chord reference
(order extension, twist, flap, lag) and the 6x6 mass matrix. The beam wants the 6x6
flexibility [gamma; kappa] = C [F; M] of a shear-rigid section: C[idx, idx] = S^-1 with
idx = (0, 3, 4, 5) = (gamma11, kappa1, kappa2, kappa3) and zero transverse-shear rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from rotornlp.errors import ProblemError
from rotornlp.section import blade_section_function, blade_tsai_wu_function
from rotornlp.section.geometry import box_inside_airfoil_margins, thin_wall_ratios

DESIGN_ORDER = ("ply_angle", "twist", "box_width", "box_height", "wall_thickness_horizontal",
                "wall_thickness_vertical", "nonstructural_mass")

CLASSICAL_INDEX = (0, 3, 4, 5)


@dataclass
class BladeStructure:
    """Per-element structural data the condition needs (numeric or CasADi symbols).

    twist: (N,) built-in twist of each element relative to the collective reference, rad.
    compliances, masses: N 6x6 matrices (see rotornlp.beam.model.BeamProperties).
    damping: stiffness-proportional structural damping coefficient mu (s) of the dynamic
        residual (rotornlp.beam.model; constraints.stability.structural_damping), 0 = none.
    """

    twist: object
    compliances: list
    masses: list
    damping: float = 0.0


@dataclass
class BladeDesign:
    """Values of the 7 design-variable groups (numeric arrays or CasADi columns)."""

    ply_angle: object
    twist: object
    box_width: object
    box_height: object
    wall_thickness_horizontal: object
    wall_thickness_vertical: object
    nonstructural_mass: object

    def group(self, name: str):
        return getattr(self, name)

    def as_dict(self) -> dict:
        """Numeric design in result.json form (degrees for angles)."""
        def arr(v):
            return np.array(ca.DM(v)).ravel().tolist()
        return {
            "ply_angle_deg": ply_angle_deg(self.ply_angle),
            "twist_deg": np.degrees(arr(self.twist)).tolist(),
            "box_width_m": arr(self.box_width),
            "box_height_m": arr(self.box_height),
            "wall_thickness_horizontal_m": arr(self.wall_thickness_horizontal),
            "wall_thickness_vertical_m": arr(self.wall_thickness_vertical),
            "nonstructural_mass_kg_m": arr(self.nonstructural_mass),
        }


def ply_angle_deg(value):
    """A numeric ply_angle group in degrees for result.json: a float for one design angle
    (the historical scalar), a list for several, None for none (explicit layups)."""
    values = np.degrees(np.array(ca.DM(value), dtype=float).ravel())
    if values.size == 0:
        return None
    return float(values[0]) if values.size == 1 else values.tolist()


def ply_angle_value(values):
    """The BladeDesign form of a numeric ply_angle group (rad): float if one angle, else an
    array (size 0 for explicit layups)."""
    arr = np.array(ca.DM(values) if isinstance(values, (ca.SX, ca.MX, ca.DM)) else values,
                   dtype=float).ravel()
    return float(arr[0]) if arr.size == 1 else arr


def baseline_design(problem) -> BladeDesign:
    """The initial design of the problem file (SI numpy arrays)."""
    values = {v.name: np.array(v.initial, dtype=float) for v in problem.design.variables}
    values["ply_angle"] = ply_angle_value(values["ply_angle"])
    return BladeDesign(**{k: values[k] for k in DESIGN_ORDER})


def design_from_dict(problem, data: dict) -> BladeDesign:
    """A stored design (result.json 'design' block, degrees for angles) as a BladeDesign."""
    n = problem.n_elements

    def vec(key, scale=1.0):
        value = np.asarray(data[key], dtype=float) * scale
        if value.shape != (n,):
            raise ValueError(f"design.{key} must have {n} values")
        return value

    raw = data.get("ply_angle_deg")
    size = problem.design.variable("ply_angle").size
    ply = np.radians(np.zeros(0) if raw is None else np.atleast_1d(np.asarray(raw, float)))
    if ply.size != size:
        raise ValueError(f"design.ply_angle_deg must have {size} value(s)")
    return BladeDesign(
        ply_angle=ply_angle_value(ply),
        twist=vec("twist_deg", np.pi / 180),
        box_width=vec("box_width_m"),
        box_height=vec("box_height_m"),
        wall_thickness_horizontal=vec("wall_thickness_horizontal_m"),
        wall_thickness_vertical=vec("wall_thickness_vertical_m"),
        nonstructural_mass=vec("nonstructural_mass_kg_m"),
    )


def design_with_free(problem, base: BladeDesign, free_values) -> BladeDesign:
    """Replace the free groups of ``base`` by consecutive slices of ``free_values``."""
    values = {name: base.group(name) for name in DESIGN_ORDER}
    offset = 0
    for var in problem.design.variables:
        if not var.free:
            continue
        piece = free_values[offset: offset + var.size]
        values[var.name] = piece[0] if var.name == "ply_angle" and var.size == 1 else piece
        offset += var.size
    return BladeDesign(**values)


def free_vector(problem, design: BladeDesign) -> np.ndarray:
    """The free design variables of a numeric design, stacked in DESIGN_ORDER (SI)."""
    parts = []
    for var in problem.design.variables:
        if var.free:
            parts.append(np.array(ca.DM(design.group(var.name))).ravel())
    return np.concatenate(parts) if parts else np.zeros(0)


@dataclass
class BladeProperties:
    """Everything downstream of the section stage for one design (numeric or symbolic)."""

    structure: BladeStructure
    stiffness: list  # N 4x4 classical stiffness matrices
    mass_per_length: object  # (N,) kg/m, total distributed
    blade_mass: object  # kg, one blade
    autorotational_inertia: object  # kg m^2, one blade about the shaft


class BladeModel:
    """Maps a BladeDesign to BladeProperties through the section stage (one SX Function)."""

    def __init__(self, problem):
        self.problem = problem
        layup = problem.layup
        # the layup rule: k design angles per element -> every wall's plies (thinwall.LayupRule)
        pattern = layup.rule
        self.layup = pattern
        self.n_angles = pattern.n_angles
        self.vary_by_element = layup.vary == "element"
        self.plies_per_wall = layup.plies_per_wall or 1
        if problem.section_model == "fe" and (pattern.n_angles != 1):
            raise ProblemError("section.layup.family",
                               "section.model: fe needs a one-angle layup family")
        self.pretwist = bool(problem.pretwist_in_section)
        if problem.section_model == "fe":
            from rotornlp.section.fe import fe_blade_section_function

            # implicit-function derivatives: the practical exact-derivative route for the
            # FE section inside the NLP (rotornlp.section.fe docstring, measured)
            self.section = fe_blade_section_function(
                problem.material, pattern, self.plies_per_wall, mesh=problem.fe_mesh,
                pretwist=self.pretwist, method="implicit")
        else:
            self.section = blade_section_function(problem.material, pattern, self.plies_per_wall)
        self.section_map = self.section.map(problem.n_elements)
        # d(twist)/dr at the element midpoints (rad/m): the pretwist rate k1 of each section
        self.pretwist_operator = np.gradient(
            np.eye(problem.n_elements), np.asarray(problem.element_midpoints, dtype=float),
            axis=0)
        self.tsai_wu = blade_tsai_wu_function(problem.material, pattern, self.plies_per_wall)

    def properties(self, design: BladeDesign) -> BladeProperties:
        p = self.problem
        n = p.n_elements
        fixed_mu = np.asarray(p.fixed_mass_per_length, dtype=float)
        gyr2 = np.asarray(p.fixed_mass_gyration_x2, dtype=float)
        gyr3 = np.asarray(p.fixed_mass_gyration_x3, dtype=float)

        def row(value):
            if isinstance(value, (ca.SX, ca.MX)):
                return ca.reshape(value, 1, n) if value.numel() == n else ca.repmat(value, 1, n)
            arr = np.asarray(value, dtype=float)
            return ca.DM(np.broadcast_to(arr, (n,)).reshape(1, n))

        inputs = [
            row(design.box_width), row(design.box_height),
            row(design.wall_thickness_horizontal), row(design.wall_thickness_vertical),
            self.angle_rows(design.ply_angle), row(design.nonstructural_mass),
            row(fixed_mu), row(p.fixed_mass_x2), row(np.zeros(n)),
            row(fixed_mu * gyr3**2), row(fixed_mu * gyr2**2), row(p.box_center_x2),
        ]
        if self.pretwist:
            twist = design.twist
            if isinstance(twist, (ca.SX, ca.MX)):
                rate = ca.mtimes(ca.DM(self.pretwist_operator), ca.reshape(twist, n, 1))
            else:
                rate = self.pretwist_operator @ np.asarray(twist, dtype=float).ravel()
            inputs.append(row(rate))
        outputs = self.section_map(*inputs)
        stiffness_all, mu_row = outputs[0], outputs[1]
        mass_all = outputs[-1]
        stiffness, compliances, masses = [], [], []
        for i in range(n):
            s4 = stiffness_all[:, 4 * i: 4 * i + 4]
            stiffness.append(s4)
            c4 = ca.inv(s4) if isinstance(s4, (ca.SX, ca.MX)) else ca.DM(np.linalg.inv(
                np.array(s4)))
            comp = ca.SX.zeros(6, 6) if isinstance(c4, ca.SX) else (
                ca.MX.zeros(6, 6) if isinstance(c4, ca.MX) else ca.DM.zeros(6, 6))
            for a, ia in enumerate(CLASSICAL_INDEX):
                for b, ib in enumerate(CLASSICAL_INDEX):
                    comp[ia, ib] = c4[a, b]
            compliances.append(comp)
            masses.append(mass_all[:, 6 * i: 6 * i + 6])
        mu = ca.reshape(mu_row, n, 1)
        structure = BladeStructure(twist=design.twist, compliances=compliances, masses=masses,
                                   damping=self.problem.constraints.structural_damping)
        if not isinstance(mu, (ca.SX, ca.MX)):
            mu = np.array(mu).ravel()
        return BladeProperties(
            structure=structure,
            stiffness=stiffness,
            mass_per_length=mu,
            blade_mass=p.blade_mass(mu),
            autorotational_inertia=p.autorotational_inertia(mu),
        )

    def angle_rows(self, ply_angle):
        """The section Functions' ply_angle input for all elements: n_inputs x N (element i
        in column i). One set of k angles is repeated over the elements; with ``vary:
        element`` the k*N vector is element-major; explicit layups (k = 0) get zeros."""
        n = self.problem.n_elements
        k = self.n_angles
        rows = max(k, 1)
        if k == 0:
            return ca.DM.zeros(1, n)
        if isinstance(ply_angle, (ca.SX, ca.MX)):
            if self.vary_by_element:
                return ca.reshape(ply_angle, k, n)
            return ca.repmat(ca.reshape(ply_angle, k, 1), 1, n)
        arr = np.asarray(ca.DM(ply_angle) if isinstance(ply_angle, ca.DM) else ply_angle,
                         dtype=float).ravel()
        if self.vary_by_element:
            return ca.DM(arr.reshape(n, rows).T)
        return ca.DM(np.tile(arr.reshape(rows, 1), (1, n)))

    def element_angles(self, ply_angle, element: int):
        """The ply_angle input of one element (n_inputs x 1; scalar for one angle)."""
        k = self.n_angles
        if k == 0:
            return 0.0
        if self.vary_by_element:
            piece = ply_angle[element * k: (element + 1) * k]
        else:
            piece = ply_angle
        if isinstance(piece, (ca.SX, ca.MX, ca.DM)):
            return piece
        arr = np.asarray(piece, dtype=float).ravel()
        return float(arr[0]) if arr.size == 1 else ca.DM(arr)

    # ---- geometric constraints -------------------------------------------------------------
    def geometry_margins(self, design: BladeDesign):
        """Box-inside-airfoil margins (>= 0 inside, m) per element and corner."""
        p = self.problem
        return box_inside_airfoil_margins(
            design.box_width, design.box_height, p.box_center_x2, p.chord, p.thickness_ratio,
            clearance=p.constraints.box_clearance,
            thickness_form=p.constraints.box_thickness_form,
        )

    def thin_wall_ratios(self, design: BladeDesign):
        return thin_wall_ratios(design.box_width, design.box_height,
                                design.wall_thickness_horizontal, design.wall_thickness_vertical)
