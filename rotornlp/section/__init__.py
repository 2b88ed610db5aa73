"""Composite cross-section stage: laminate (CLT) -> thin-walled box stiffness, mass, strength.

Modules
-------
laminate   Material, plane-stress Q and Qbar, laminate A, B, D (ply 1 = outer surface, z out).
thinwall   Box/Wall, closed-form single-cell box stiffness (Berdichevsky-Armanios-Badir 1992
           plus wall bending/twisting terms), layup families, beta_14, tension centre.
mass       section mass per length, centroid, second moments, 6x6 mass matrix (paper eq. 3).
strength   stress recovery around the contour and the Tsai-Wu index.

This file adds the blade-level CasADi Functions used by the later stages (one SX graph per
element, applied with ``.map(n)``) and a summary used by the CLI ``python -m rotornlp.section``.
Units SI; stiffness order [extension gamma11, twist kappa1, flap kappa2, lag kappa3].
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from rotornlp.section.laminate import (
    Material,
    laminate_abd,
    reduced_stiffness,
    transformed_stiffness,
)
from rotornlp.section.mass import FixedMass, box_mass, mass_matrix, section_mass
from rotornlp.section.strength import (
    beam_strains_from_resultants,
    box_ply_stresses,
    box_tsai_wu,
    box_tsai_wu_labels,
    tsai_wu_index,
)
from rotornlp.section.thinwall import (
    LAYUP_FAMILIES,
    WALL_NAMES,
    Box,
    LayupRule,
    Wall,
    box_stiffness,
    enclosed_area,
    extension_twist_parameter,
    layup_walls,
    shift_reference,
    tension_center,
)

__all__ = [
    "Material", "laminate_abd", "reduced_stiffness", "transformed_stiffness",
    "Box", "Wall", "WALL_NAMES", "LAYUP_FAMILIES", "box_stiffness", "layup_walls",
    "LayupRule", "layup_rule",
    "extension_twist_parameter", "tension_center", "shift_reference", "enclosed_area",
    "FixedMass", "box_mass", "section_mass", "mass_matrix",
    "tsai_wu_index", "box_tsai_wu", "box_tsai_wu_labels", "box_ply_stresses",
    "beam_strains_from_resultants",
    "BLADE_SECTION_INPUTS", "BLADE_SECTION_OUTPUTS", "blade_layup", "blade_box",
    "blade_section_function", "blade_tsai_wu_function", "section_summary",
]

#: inputs of blade_section_function, in order (all scalars, SI)
BLADE_SECTION_INPUTS = (
    "width",                   # outer chordwise box size, m
    "height",                  # outer flapwise box size, m
    "t_horizontal",            # top and bottom wall thickness, m
    "t_vertical",              # leading and trailing wall thickness, m
    "ply_angle",               # design angle(s) theta of the layup rule, rad (k x 1)
    "nonstructural_mass",      # point mass per length at the reference point, kg/m
    "fixed_mass_per_length",   # rest-of-blade distributed mass, kg/m
    "fixed_x2",                # its centroid, chordwise from the reference point, m
    "fixed_x3",                # its centroid, flapwise, m
    "fixed_i22",               # its ∫(x3 - x3_f)^2 dm about its own centroid, kg m
    "fixed_i33",               # its ∫(x2 - x2_f)^2 dm about its own centroid, kg m
    "box_x2c",                 # box centre chordwise from the reference point, m
)

#: outputs of blade_section_function
BLADE_SECTION_OUTPUTS = (
    "stiffness",        # 4x4 [extension, twist, flap, lag] about the reference point, SI
    "mass_per_length",  # kg/m
    "x2m", "x3m",       # mass centroid from the reference point, m
    "i22", "i33", "i23", "i11",  # second moments about the reference point, kg m
    "mass_matrix",      # 6x6 [[mu I, -mu xi~], [mu xi~, I]] (paper eq. 3)
)


def layup_rule(layup, plies_per_wall: int = 1):
    """The thinwall.LayupRule of ``layup``: a rule (returned as is), a family name
    (LayupRule.family_rule with ``plies_per_wall``) or a one-angle multiplier pattern."""
    if isinstance(layup, LayupRule):
        return layup
    if isinstance(layup, str):
        return LayupRule.family_rule(layup, plies_per_wall)
    if not isinstance(layup, dict) or set(layup) != set(WALL_NAMES):
        raise ValueError(f"layup must be a LayupRule, a family name {LAYUP_FAMILIES} or a dict "
                         f"with walls {WALL_NAMES} -> lists of multipliers of ply_angle")
    return LayupRule.pattern(layup)


def blade_layup(layup, ply_angle, plies_per_wall: int = 1) -> dict:
    """Per-wall ply angles from a family name (``layup_walls``), a thinwall.LayupRule (then
    ``ply_angle`` is its k design angles) or a per-wall pattern.

    A pattern maps every wall to a list of MULTIPLIERS of ``ply_angle``, one per ply (outer to
    inner), e.g. cas_flap with two plies: {'top': [1, 1], 'bottom': [-1, -1], 'leading': [0, 0],
    'trailing': [0, 0]}; {'top': [1, -1], ...} gives a [theta, -theta] wall.
    """
    return layup_rule(layup, plies_per_wall).walls(ply_angle)


def blade_box(width, height, t_horizontal, t_vertical, ply_angle, box_x2c=0.0, layup="cus",
              plies_per_wall: int = 1) -> Box:
    """The Box of one blade element from the design variables (box centred on the chord)."""
    walls = blade_layup(layup, ply_angle, plies_per_wall)
    return Box.from_layup(width, height, t_horizontal, t_vertical, walls,
                          center=(box_x2c, 0.0))


def _angle_symbol(rule) -> ca.SX:
    """The ply_angle input: a scalar for one-angle rules, a column of max(k, 1) otherwise."""
    return ca.SX.sym("ply_angle", rule.n_inputs)


def blade_section_function(material: Material, layup="cus", plies_per_wall: int = 1,
                           wall_bending: bool = True,
                           name: str = "blade_section") -> ca.Function:
    """CasADi Function of one blade element's section properties, written once in SX.

    Inputs (scalars, SI, in this order; names in BLADE_SECTION_INPUTS): width, height,
    t_horizontal, t_vertical, ply_angle, nonstructural_mass, fixed_mass_per_length, fixed_x2,
    fixed_x3, fixed_i22, fixed_i33, box_x2c. The box is centred on the chord line (x3c = 0),
    chordwise at box_x2c from the reference point.

    Outputs (BLADE_SECTION_OUTPUTS): stiffness (4x4, N, N m, N m^2, order [extension, twist,
    flap, lag] about the reference point; thinwall.box_stiffness), mass_per_length (kg/m),
    x2m, x3m (m), i22, i33, i23, i11 (kg m), mass_matrix (6x6; mass.mass_matrix).

    ``layup`` is a family (thinwall.LAYUP_FAMILIES), a thinwall.LayupRule or a per-wall
    multiplier pattern (blade_layup). The ``ply_angle`` input is the rule's k design angles
    (k x 1; a scalar for the one-angle families; an unused scalar for k = 0, explicit lists).
    Use ``f.map(12)`` to evaluate 12 elements in one call (inputs become 1x12 rows, ply_angle
    k x 12; the stiffness output becomes 4x48, element k in columns 4k..4k+3).
    """
    rule = layup_rule(layup, plies_per_wall)
    sym = {key: ca.SX.sym(key) for key in BLADE_SECTION_INPUTS}
    sym["ply_angle"] = _angle_symbol(rule)
    box = blade_box(sym["width"], sym["height"], sym["t_horizontal"], sym["t_vertical"],
                    sym["ply_angle"], sym["box_x2c"], rule)
    stiffness = box_stiffness(material, box, wall_bending=wall_bending)
    fixed = FixedMass(sym["fixed_mass_per_length"], sym["fixed_x2"], sym["fixed_x3"],
                      sym["fixed_i22"], sym["fixed_i33"])
    props = section_mass(material, box, sym["nonstructural_mass"], fixed)
    mm = mass_matrix(props["mass_per_length"], props["x2m"], props["x3m"], props["i22"],
                     props["i33"], props["i23"])
    outputs = [stiffness] + [props[k] for k in ("mass_per_length", "x2m", "x3m", "i22", "i33",
                                                 "i23", "i11")] + [mm]
    return ca.Function(name, [sym[k] for k in BLADE_SECTION_INPUTS], outputs,
                       list(BLADE_SECTION_INPUTS), list(BLADE_SECTION_OUTPUTS))


def blade_tsai_wu_function(material: Material, layup="cus", plies_per_wall: int = 1,
                           points_per_wall: int = 3, wall_bending: bool = True,
                           name: str = "blade_tsai_wu") -> ca.Function:
    """CasADi Function (width, height, t_horizontal, t_vertical, ply_angle, box_x2c,
    beam_strains[4x1]) -> tsai_wu (column, ordered as box_tsai_wu_labels), SX.

    beam_strains = [gamma11, kappa1, kappa2, kappa3] (strength.box_tsai_wu); ply_angle: the
    layup rule's design angles (k x 1, as in blade_section_function)."""
    keys = ("width", "height", "t_horizontal", "t_vertical", "ply_angle", "box_x2c")
    rule = layup_rule(layup, plies_per_wall)
    sym = {key: ca.SX.sym(key) for key in keys}
    sym["ply_angle"] = _angle_symbol(rule)
    strains = ca.SX.sym("beam_strains", 4)
    box = blade_box(sym["width"], sym["height"], sym["t_horizontal"], sym["t_vertical"],
                    sym["ply_angle"], sym["box_x2c"], rule)
    index = box_tsai_wu(material, box, strains, points_per_wall, wall_bending)
    return ca.Function(name, [sym[k] for k in keys] + [strains], [index],
                       list(keys) + ["beam_strains"], ["tsai_wu"])


def section_summary(material: Material, box: Box, nonstructural_mass: float = 0.0,
                    fixed=None, loads=None, points_per_wall: int = 3,
                    wall_bending: bool = True) -> dict:
    """Numeric summary (plain Python floats/lists, SI) used by the CLI.

    ``loads`` = {axial_force (N), torque, flap_moment, lag_moment (N m)} adds beam_strains,
    tsai_wu_max and its location (needs the material strengths).
    """
    stiffness = np.asarray(box_stiffness(material, box, wall_bending=wall_bending))
    props = section_mass(material, box, nonstructural_mass, fixed)
    x2t, x3t = tension_center(stiffness)
    result = {
        "model": "thin_wall",
        "stiffness_order": ["extension", "twist", "flap", "lag"],
        "stiffness_4x4": stiffness.tolist(),
        "EA": float(stiffness[0, 0]),
        "GJ": float(stiffness[1, 1]),
        "EI_flap": float(stiffness[2, 2]),
        "EI_lag": float(stiffness[3, 3]),
        "S_ext_twist": float(stiffness[0, 1]),
        "beta_14": float(extension_twist_parameter(stiffness)),
        "S_flap_twist": float(stiffness[1, 2]),
        "S_lag_twist": float(stiffness[1, 3]),
        "S_ext_flap": float(stiffness[0, 2]),
        "S_ext_lag": float(stiffness[0, 3]),
        "S_flap_lag": float(stiffness[2, 3]),
        "tension_center": [float(x2t), float(x3t)],
        "enclosed_area": float(enclosed_area(box)),
        "mass_per_length": float(props["mass_per_length"]),
        "mass_centroid": [float(props["x2m"]), float(props["x3m"])],
        "i22": float(props["i22"]), "i33": float(props["i33"]), "i23": float(props["i23"]),
        "i11": float(props["i11"]),
    }
    if loads is not None:
        resultants = [loads["axial_force"], loads["torque"], loads["flap_moment"],
                      loads["lag_moment"]]
        strains = beam_strains_from_resultants(stiffness, resultants)
        index = np.asarray(box_tsai_wu(material, box, strains, points_per_wall, wall_bending))
        labels = box_tsai_wu_labels(box, points_per_wall)
        worst = int(np.argmax(index))
        result["beam_strains"] = [float(v) for v in strains]
        result["tsai_wu_max"] = float(index[worst])
        result["tsai_wu_location"] = {"wall": labels[worst][0], "point": labels[worst][1],
                                      "ply": labels[worst][2],
                                      "points_per_wall": int(points_per_wall)}
    return result
