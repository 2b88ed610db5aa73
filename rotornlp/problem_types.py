"""The validated problem as frozen dataclasses, SI units (rotornlp.problem builds them from a
problem file): the rotor and its element layout, the section, the flight conditions, the
objective, the constraints, the design variables, the solver options, the whirl-flutter
support. Per-element arrays are at the element midpoints and read-only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from rotornlp.schema import RPM
from rotornlp.section.laminate import Material
from rotornlp.section.thinwall import LayupRule


def frozen(array) -> np.ndarray:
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
    #: the elastic-blade modes at the sweep's airspeeds up to the requirement as linearized rows
    #: of the sequential stability constraint (stability.whirl_constraint; with enforce)
    elastic_constraint: bool = False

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
        return frozen(self.fixed_mass_per_length * self.fixed_mass_gyration_x3**2)

    @property
    def fixed_mass_i33(self) -> np.ndarray:
        """Fixed mass second moment about its own centroid, int (x2 - x2_f)^2 dm (kg m)."""
        return frozen(self.fixed_mass_per_length * self.fixed_mass_gyration_x2**2)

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
