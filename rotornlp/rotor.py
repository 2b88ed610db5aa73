"""One flight condition of the rotor: intrinsic beam + section loads + Peters-He inflow + trim.

Unknowns of a condition, ``z = [x_beam (18N+6), a (inflow states), theta_0 (collective, rad)]``.
Residuals ``[R_beam, R_inflow, R_trim]``:

* R_beam: the intrinsic beam (rotornlp.beam.model) in the rotating frame ``a`` with
  omega_a = Omega a3 and the hub moving at V a3 (axial flight), loaded by the aerodynamic
  loads of the chosen section model (Airfoil.loads: paper eq. 12, or section data or C81 tables
  with eq. 12's non-circulatory terms) evaluated at Gauss points of each element's productive span;
* R_inflow: Peters-He m = 0 states in axial flow (rotornlp.aero.inflow), forced by the
  blade lift distribution (generalized forces tau_n^0);
* R_trim: C_T/sigma - target (``ct_sigma`` trim), C_T/sigma - T_target / (rho pi R^2
  (Omega R)^2 sigma) (``thrust`` trim: the thrust in N held whatever the rotor speed) or
  theta_0 - collective (fixed collective).

Rotor speed. ``operating.omega`` (rad/s) is a float, or a CasADi expression when the speed is
an NLP variable (:meth:`ConditionModel.at_speed`): every Omega-dependent term -- the beam's
rotating frame omega_a = Omega a3, the section velocities, the inflow normalization
lambda Omega R and lambda_f = V/(Omega R), the tau_n^0 scale rho Omega^2 R^3, the trim
targets and the coefficients C_T, C_P -- reads it, so the graph is exact in Omega.

Aerodynamics at a Gauss point xi of element i (section velocity field of a rigid-body motion
of the deformed element, consistent with the element-constant V and Omega):

    V_B(xi) = V_i + C^{Ba} omega_a x (xi - 1/2)(L b1 + u_r - u_l) + C^{Ba}(xi - 1/2)(u_r' - u_l')
    W_B(xi) = V_B(xi) + lambda(r) Omega R C^{Ba} a3      (paper eq. 13; lambda positive down)

lambda(r) is the Peters-He (disk) inflow, or with ``tip_loss='prandtl'`` the blade-local
lambda_disk / F with Prandtl's finite-blade factor F (rotornlp.aero.tip_loss; the loading
that drives the inflow states is that of the blade, not scaled by F).

The loads f_B, m_B (N/m, N m/m) are rotated to ``a`` and lumped to the element ends with the
linear test functions (weights 1 - xi and xi).

Performance (per rotor, Q blades): the root reaction gives the force and moment that each
blade exerts on the hub, taken about the rotor centre (r_root x F added):
T = Q F_hub.a3, rotor torque Q_r = -Q M_hub.a3, P = Omega Q_r,
C_T = T / (rho pi R^2 (Omega R)^2), C_P = P / (rho pi R^2 (Omega R)^3),
F_M = C_T^(3/2) / (sqrt(2) C_P) (hover), eta = T V / P (axial flight).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotornlp.aero.airfoil import angle_of_attack, section_loads
from rotornlp.aero.inflow import PetersHe
from rotornlp.aero.sections import (
    SectionCoefficients,
    loads_from_coefficients,
    section_data_loads,
)
from rotornlp.aero.tip_loss import TIP_LOSS_MODELS, blade_inflow
from rotornlp.beam.kinematics import blade_section_orientation, rotation_matrix
from rotornlp.beam.model import Beam, BeamProperties, ExternalLoads
from rotornlp.blade import BladeStructure


@dataclass
class RotorGeometry:
    """Rotor and blade layout (SI).

    element_edges: (N+1,) positions along the undeformed blade axis from the rotor centre, m
        (the beam root is element_edges[0]; precone tilts the axis toward +a3).
    aero_span: (start, end) of the productive span along the blade axis, m.
    chord: callable r/R -> chord (m), numeric (chord is not a design variable).
    twist_reference_r_R: radius where the collective pitch is defined (0.75).
    """

    blades: int
    radius: float
    precone: float
    element_edges: np.ndarray
    aero_span: tuple
    chord: object
    reference_chord: float
    twist_reference_r_R: float = 0.75

    @property
    def n_elements(self) -> int:
        return len(self.element_edges) - 1

    @property
    def solidity(self) -> float:
        return self.blades * self.reference_chord / (np.pi * self.radius)

    @property
    def element_lengths(self) -> np.ndarray:
        return np.diff(self.element_edges)

    @property
    def element_centres(self) -> np.ndarray:
        return 0.5 * (self.element_edges[1:] + self.element_edges[:-1])


AIRFOIL_MODELS = ("thin_airfoil", "section_data", "c81")


@dataclass
class Airfoil:
    """The section aerodynamics of a condition, the one place where the model is chosen.

    model ``thin_airfoil``: paper eq. 12 with lift_slope (1/rad), cd0 and the eq. 27 Mach
    correction (rotornlp.aero.airfoil); ``section_data``: the smooth c_l, c_d, c_m model of
    rotornlp.aero.sections, ``sections`` a SectionSet blended by thickness ratio; ``c81``:
    C81 tables (rotornlp.aero.c81), ``tables`` a C81Set. lift_slope is also the slope of the
    momentum-theory starting guess."""

    lift_slope: float = 5.2
    cd0: float = 0.008
    compressibility: bool = True
    mach_cap: float = 0.95
    model: str = "thin_airfoil"
    sections: object = None
    tables: object = None

    def loads(self, r_R, W2, W3, Omega1, Vdot3, Omegadot1, rho, chord, sound_speed):
        """Section loads (f1, f2, f3, m1, m2, m3) per unit span in B about the quarter chord
        at station r_R (N/m, N m/m), by the chosen model."""
        key, values = self.station_parameters(r_R)
        return self.parametric_loads(key, values, W2, W3, Omega1, Vdot3, Omegadot1, rho,
                                     chord, sound_speed)

    def station_parameters(self, r_R: float) -> tuple[tuple, list]:
        """(key, values) of the section model at station r_R: ``values`` the numbers that vary
        along the span (section data: the blended SectionCoefficients.NUMERIC fields), ``key``
        the rest. Stations with one key share one CasADi Function of the point loads
        (ConditionModel), their values an input of it."""
        if self.model == "thin_airfoil":
            return ("thin_airfoil",), []
        if self.model == "section_data":
            coeffs = self.sections.at_station(r_R)
            return (("section_data", coeffs.stall_sharpness),
                    [float(getattr(coeffs, f)) for f in SectionCoefficients.NUMERIC])
        if self.model == "c81":
            return ("c81", float(r_R)), []
        raise ValueError(f"unknown airfoil model {self.model!r}; one of {AIRFOIL_MODELS}")

    def parametric_loads(self, key: tuple, values, W2, W3, Omega1, Vdot3, Omegadot1, rho,
                         chord, sound_speed):
        """:meth:`loads` of the stations of ``key`` with their ``values`` (numbers or CasADi
        symbols; :meth:`station_parameters`)."""
        if key[0] == "thin_airfoil":
            return section_loads(
                W2, W3, Omega1, Vdot3, Omegadot1, rho, chord, self.lift_slope, self.cd0,
                sound_speed=sound_speed, mach_cap=self.mach_cap,
                compressibility=self.compressibility,
            )
        speed_of_sound = sound_speed if self.compressibility else None
        if key[0] == "section_data":
            fields = dict(zip(SectionCoefficients.NUMERIC,
                              [values[j] for j in range(len(SectionCoefficients.NUMERIC))],
                              strict=True))
            coeffs = SectionCoefficients(name="station", stall_sharpness=key[1], **fields)
            return section_data_loads(
                W2, W3, Omega1, Vdot3, Omegadot1, rho, chord, coeffs,
                sound_speed=speed_of_sound, mach_cap=self.mach_cap,
            )
        return loads_from_coefficients(
            W2, W3, Omega1, Vdot3, Omegadot1, rho, chord, speed_of_sound,
            self.tables.coefficients_at(key[1], self.lift_slope, self.mach_cap),
        )


@dataclass
class Operating:
    """A flight condition. trim: 'ct_sigma' (C_T/sigma target), 'thrust' (thrust target in N,
    ``thrust``; ``ct_sigma`` is then the same target at this omega, used for the scales and
    the starting guess) or 'collective' (fixed pitch). omega: rad/s, float or CasADi."""

    name: str
    omega: float
    airspeed: float
    density: float
    sound_speed: float
    trim: str = "ct_sigma"
    ct_sigma: float | None = None
    collective: float | None = None
    thrust: float | None = None


@dataclass
class ConditionLayout:
    n_beam: int
    n_inflow: int

    @property
    def n_states(self) -> int:
        return self.n_beam + self.n_inflow + 1

    @property
    def beam(self) -> slice:
        return slice(0, self.n_beam)

    @property
    def inflow(self) -> slice:
        return slice(self.n_beam, self.n_beam + self.n_inflow)

    @property
    def collective(self) -> int:
        return self.n_beam + self.n_inflow


def _gauss(points: int):
    xi, w = np.polynomial.legendre.leggauss(points)
    return 0.5 * (xi + 1.0), 0.5 * w


@dataclass
class _QuadraturePoint:
    element: int
    xi: float  # position within the element (0 root end, 1 tip end)
    weight: float  # length weight, m
    radius: float  # distance along the blade axis from the rotor centre, m


@dataclass
class ConditionModel:
    """The assembled steady equations of one flight condition (see module docstring)."""

    geometry: RotorGeometry
    airfoil: Airfoil
    operating: Operating
    inflow_states: int = 6
    gauss_points: int = 3
    tip_loss: str = "none"
    beam: Beam = field(init=False)
    inflow: PetersHe = field(init=False)
    layout: ConditionLayout = field(init=False)

    def __post_init__(self):
        if self.tip_loss not in TIP_LOSS_MODELS:
            raise ValueError(f"tip_loss must be one of {TIP_LOSS_MODELS}, got {self.tip_loss!r}")
        self.beam = Beam(self.geometry.n_elements, root="clamped")
        self.inflow = PetersHe(radial_states=self.inflow_states, harmonics=(0,))
        self.layout = ConditionLayout(self.beam.n_states, self.inflow.n_states)
        self._quadrature = self._build_quadrature()

    # ---- geometry ------------------------------------------------------------------------
    def _build_quadrature(self) -> list[_QuadraturePoint]:
        g = self.geometry
        xi_ref, w_ref = _gauss(self.gauss_points)
        start, end = g.aero_span
        points = []
        for i in range(g.n_elements):
            left, right = g.element_edges[i], g.element_edges[i + 1]
            lo, hi = max(left, start), min(right, end)
            if hi <= lo:
                continue
            for xr, wr in zip(xi_ref, w_ref, strict=True):
                radius = lo + xr * (hi - lo)
                points.append(
                    _QuadraturePoint(i, (radius - left) / (right - left), wr * (hi - lo), radius)
                )
        return points

    def blade_axis(self):
        beta = self.geometry.precone
        return np.array([np.cos(beta), 0.0, np.sin(beta)])

    def beam_properties(self, structure: BladeStructure, collective) -> BeamProperties:
        g = self.geometry
        axis = self.blade_axis()
        orientations = [
            blade_section_orientation(g.precone, collective + structure.twist[i])
            for i in range(g.n_elements)
        ]
        return BeamProperties(
            lengths=g.element_lengths,
            orientations=orientations,
            midpoints=np.outer(axis, g.element_centres),
            compliances=structure.compliances,
            masses=structure.masses,
            damping=structure.damping,
        )

    # ---- aerodynamics --------------------------------------------------------------------
    def _section_kinematics(self, th_l, th_r, u_l, u_r, vel, angvel, c_ab, length, xi,
                            omega_a, ud_l=None, ud_r=None):
        """Relative wind V_B, Omega_B and C^{aB} at position xi of an element (module
        docstring; SX/MX/DM). omega_a: the angular velocity of frame a; ud_l, ud_r: the end
        displacement rates (dynamic problem) or None."""
        c_aB = rotation_matrix((th_l + th_r) / 2).T @ c_ab
        c_Ba = c_aB.T
        chord_vector = length * ca.DM(self.blade_axis()) + (u_r - u_l)
        v_b = vel + c_Ba @ ca.cross(omega_a, (xi - 0.5) * chord_vector)
        if ud_l is not None:
            v_b = v_b + c_Ba @ ((xi - 0.5) * (ud_r - ud_l))
        return v_b, angvel, c_aB

    # ---- the loads of the quadrature points: one CasADi Function per section key ---------
    def _point_function(self, key: tuple, n_values: int, dynamic: bool) -> ca.Function:
        """The aerodynamics of one quadrature point as an SX Function (built once per key and
        kind, and mapped over the points of that key by :meth:`_point_loads`):

            (th_l, th_r, u_l, u_r, V, Omega, c_ab (9), a, omega_a, operating, extra,
             constants [, ud_l, ud_r, Vdot, Omegadot]) -> (f_a, m_a, wind, lambda, alpha)

        operating = [Omega R (m/s), lambda_f, rho (kg/m^3), speed of sound (m/s)];
        constants = [xi, element length (m), r/R, chord (m), section values]; extra: the
        extra inflow (stability stage). f_a, m_a: the section loads in frame a (N/m,
        N m/m); wind: W_B (m/s); lambda: the blade-local inflow; alpha: the steady angle of
        attack atan2 of W_B (rad). Called with SX arguments the Function is inlined (the
        flat graphs of the NLP and the analyses); with MX arguments it stays one node.
        Cached per (key, dynamic)."""
        cache = self.__dict__.setdefault("_point_function_cache", {})
        if (key, dynamic) not in cache:
            cache[(key, dynamic)] = self._build_point_function(key, n_values, dynamic)
        return cache[(key, dynamic)]

    def _build_point_function(self, key: tuple, n_values: int, dynamic: bool) -> ca.Function:
        """:meth:`_point_function`, built."""
        g, af = self.geometry, self.airfoil
        sym = ca.SX.sym
        th_l, th_r, u_l, u_r = sym("th_l", 3), sym("th_r", 3), sym("u_l", 3), sym("u_r", 3)
        vel, angvel, c_ab9 = sym("V", 3), sym("W", 3), sym("c_ab", 9)
        a, omega_a = sym("a", self.layout.n_inflow), sym("omega_a", 3)
        operating, extra = sym("operating", 4), sym("extra")
        constants = sym("constants", 4 + n_values)
        inputs = [th_l, th_r, u_l, u_r, vel, angvel, c_ab9, a, omega_a, operating, extra,
                  constants]
        xi, length, r_bar, chord = (constants[k] for k in range(4))
        omega_r, lambda_f, rho, sound_speed = (operating[k] for k in range(4))
        c_ab = ca.reshape(c_ab9, 3, 3)
        rates = [sym(n, 3) for n in ("ud_l", "ud_r", "Vd", "Wd")] if dynamic else None
        v_b, w_b, c_aB = self._section_kinematics(
            th_l, th_r, u_l, u_r, vel, angvel, c_ab, length, xi, omega_a,
            *(rates[:2] if dynamic else ()))
        lam = blade_inflow(self.inflow.induced_inflow(a, r_bar) + extra, r_bar, lambda_f,
                           g.blades, self.tip_loss)
        wind = v_b + lam * omega_r * (c_aB.T @ ca.DM([0, 0, 1]))
        if dynamic:
            inputs += rates
            vdot3 = rates[2][2] - (xi - 0.5) * length * rates[3][1]
            wdot1 = rates[3][0]
        else:
            vdot3, wdot1 = 0, 0
        f1, f2, f3, m1, m2, m3 = af.parametric_loads(
            key, constants[4:], wind[1], wind[2], w_b[0], vdot3, wdot1, rho, chord,
            sound_speed)
        outputs = [c_aB @ ca.vertcat(f1, f2, f3), c_aB @ ca.vertcat(m1, m2, m3), wind, lam,
                   angle_of_attack(wind[1], wind[2])]
        return ca.Function("point_loads_dynamic" if dynamic else "point_loads", inputs,
                           outputs)

    def _point_groups(self, dynamic: bool) -> list:
        """[(point indices, mapped Function, constants (n_c x n_k))]: the quadrature points
        grouped by section key (Airfoil.station_parameters), each group's Function mapped."""
        cache = self.__dict__.setdefault("_point_group_cache", {})
        if dynamic in cache:
            return cache[dynamic]
        groups: dict = {}
        for k, point in enumerate(self._quadrature):
            key, column = self._point_constants(point)
            groups.setdefault(key, []).append((k, column))
        built = []
        for key, members in groups.items():
            columns = np.array([c for _, c in members], dtype=float).T
            fn = self._point_function(key, columns.shape[0] - 4, dynamic)
            built.append(([k for k, _ in members], fn.map(len(members)), ca.DM(columns)))
        cache[dynamic] = built
        return built

    def _point_constants(self, point: _QuadraturePoint) -> tuple[tuple, list]:
        """(section key, the constants column of :meth:`_point_function`) of a point."""
        g = self.geometry
        key, values = self.airfoil.station_parameters(point.radius / g.radius)
        return key, [point.xi, g.element_lengths[point.element], self._radial(point),
                     float(g.chord(point.radius / g.radius))] + list(values)

    def _operating_column(self):
        """[Omega R, lambda_f, rho, speed of sound]: the operating input of the point
        Function (CasADi if Omega or V is)."""
        op, g = self.operating, self.geometry
        return ca.vertcat(op.omega * g.radius, op.airspeed / (op.omega * g.radius),
                          op.density, op.sound_speed)

    def _point_loads(self, parts, props, a, frame_rate=None, xdot_parts=None,
                     extra_inflow=None) -> list:
        """[f_a, m_a, wind, lambda, alpha] of every quadrature point (columns in point
        order; :meth:`_point_function`, mapped per section key)."""
        op = self.operating
        omega_a = ca.vertcat(0, 0, op.omega) if frame_rate is None else \
            ca.vertcat(*[frame_rate[k] for k in range(3)])
        operating = self._operating_column()
        c_ab = ca.horzcat(*[ca.reshape(o, 9, 1) for o in props.orientations])
        pieces, order = [], []
        for indices, fn, constants in self._point_groups(xdot_parts is not None):
            elements = [self._quadrature[k].element for k in indices]
            right = [e + 1 for e in elements]
            extra = ca.DM.zeros(1, len(indices)) if extra_inflow is None else \
                ca.horzcat(*[extra_inflow[k] for k in indices])
            args = [parts["theta"][:, elements], parts["theta"][:, right],
                    parts["u"][:, elements], parts["u"][:, right], parts["V"][:, elements],
                    parts["Omega"][:, elements], c_ab[:, elements], a, omega_a, operating,
                    extra, constants]
            if xdot_parts is not None:
                args += [xdot_parts["u"][:, elements], xdot_parts["u"][:, right],
                         xdot_parts["V"][:, elements], xdot_parts["Omega"][:, elements]]
            pieces.append(fn(*args))
            order += indices
        inverse = np.argsort(order)
        return [ca.horzcat(*[p[j] for p in pieces])[:, inverse.tolist()]
                for j in range(len(pieces[0]))]

    def _radial(self, point: _QuadraturePoint) -> float:
        """r/R of a quadrature point (projected on the disk plane)."""
        return point.radius * np.cos(self.geometry.precone) / self.geometry.radius

    def aerodynamic_loads(self, z, structure: BladeStructure, zdot=None, beam: Beam | None = None,
                          extra_inflow=None, frame_rate=None):
        """Lumped aerodynamic loads (ExternalLoads) and the per-point data (for outputs).

        zdot: time derivative of z (1/s) for the dynamic problem, None in the steady state.
        beam: the Beam whose layout x follows (default: this condition's clamped beam; the
        stability stage passes a flap-pinned one). extra_inflow: optional column, one entry
        per quadrature point (nondimensional, positive down), added to the axisymmetric
        induced inflow there (the cyclic inflow of the stability stage). frame_rate: the
        angular velocity of frame a (3-vector, frame a; default Omega a3), for a moving hub.

        Dynamic terms: the section velocity rate Vdot3 passed to eq. 12 is the rate of the
        B-frame measure number of the section velocity at the quadrature point, as the
        airfoil stage requires: for the element moving as a rigid body, V(xi) = V_i + Omega_i
        x s e1 (s = (xi - 1/2) L along b1), so Vdot3(xi) = Vdot3_i - s Omegadot2_i.
        """
        beam = beam or self.beam
        x = z[self.layout.beam]
        a = z[self.layout.inflow]
        collective = z[self.layout.collective]
        parts = beam.unpack(x)
        xdot_parts = beam.unpack(zdot[self.layout.beam]) if zdot is not None else None
        props = self.beam_properties(structure, collective)
        f_a, m_a, wind, lam, _ = self._point_loads(parts, props, a, frame_rate, xdot_parts,
                                                   extra_inflow)
        left, right = self._lumping
        loads = ExternalLoads(f_left=f_a @ left, f_right=f_a @ right,
                              m_left=m_a @ left, m_right=m_a @ right)
        samples = [{"point": point, "r_R": self._radial(point), "f_a": f_a[:, k],
                    "m_a": m_a[:, k], "wind": wind[:, k], "inflow": lam[k]}
                   for k, point in enumerate(self._quadrature)]
        return loads, props, samples

    @property
    def _lumping(self) -> tuple[ca.DM, ca.DM]:
        """(L, R): the point-to-element-end lumping matrices (n_points x n_elements), the
        linear test functions times the quadrature weights, w_k (1 - xi_k) and w_k xi_k."""
        n_k, n = len(self._quadrature), self.geometry.n_elements
        left, right = np.zeros((n_k, n)), np.zeros((n_k, n))
        for k, point in enumerate(self._quadrature):
            left[k, point.element] = point.weight * (1 - point.xi)
            right[k, point.element] = point.weight * point.xi
        return ca.DM(left), ca.DM(right)

    # ---- residual ------------------------------------------------------------------------
    def residual(self, z, structure: BladeStructure, zdot=None):
        """[R_beam; R_inflow; R_trim] (unscaled: N, N m, m, rad, m/s, rad/s; inflow; trim)."""
        op, g = self.operating, self.geometry
        loads, props, samples = self.aerodynamic_loads(z, structure, zdot)
        x = z[self.layout.beam]
        xdot = zdot[self.layout.beam] if zdot is not None else ca.DM.zeros(self.layout.n_beam)
        r_beam = self.beam.residual(
            x, xdot, props, omega_a=(0, 0, op.omega), v_frame=(0, 0, op.airspeed), loads=loads
        )
        tau = self._generalized_forces(samples)
        a = z[self.layout.inflow]
        lambda_f = op.airspeed / (op.omega * g.radius)
        r_inflow = self.inflow.steady_residual(a, tau, lambda_f)
        r_trim = self._trim_residual(self._performance_from_reaction(x), z, structure)
        return ca.vertcat(r_beam, r_inflow, r_trim)

    def _trim_residual(self, perf, z, structure: BladeStructure):
        """R_trim (module docstring): C_T/sigma - ct_sigma, C_T/sigma - T_target/(rho pi R^2
        (Omega R)^2 sigma), or theta(0.75R) - collective (rad)."""
        op, g = self.operating, self.geometry
        if op.trim == "ct_sigma":
            return perf["CT"] / g.solidity - op.ct_sigma
        if op.trim == "thrust":
            return perf["CT"] / g.solidity - op.thrust * self.trim_target_factor()
        return self.collective_at_reference(z, structure) - op.collective

    def trim_target_factor(self):
        """k in R_trim = (...) - k target: 1 for ct_sigma and collective trim, and
        1/(rho pi R^2 (Omega R)^2 sigma) (1/N) for thrust trim (CasADi if Omega is)."""
        op, g = self.operating, self.geometry
        if op.trim != "thrust":
            return 1.0
        return 1.0 / (op.density * np.pi * g.radius**2 * (op.omega * g.radius)**2 * g.solidity)

    def at_speed(self, omega) -> ConditionModel:
        """This condition at rotor speed ``omega`` (rad/s; float or CasADi expression, e.g.
        an NLP variable): a shallow copy sharing the mesh, beam, inflow and quadrature, whose
        residual and performance read ``omega`` wherever Omega appears (module docstring).
        ``scales`` and ``initial_guess`` need a numeric omega."""
        new = copy.copy(self)
        new.operating = dataclasses.replace(self.operating, omega=omega)
        return new

    def helical_tip_mach(self):
        """Helical tip Mach number sqrt((Omega R)^2 + V^2) / a (CasADi if Omega is)."""
        op, g = self.operating, self.geometry
        return ca.sqrt((op.omega * g.radius)**2 + op.airspeed**2) / op.sound_speed

    def beam_with_root(self, root: str, pitch_flap: float = 0.0) -> Beam:
        """A Beam of this condition's mesh with another root condition (same state layout);
        pitch_flap: see rotornlp.beam.model.Beam."""
        if root == self.beam.root and pitch_flap == 0.0:
            return self.beam
        cache = self.__dict__.setdefault("_root_beams", {})
        key = root if pitch_flap == 0.0 else (root, float(pitch_flap))
        if key not in cache:
            cache[key] = Beam(self.geometry.n_elements, root=root, pitch_flap=pitch_flap)
        return cache[key]

    @property
    def quadrature_radii(self) -> np.ndarray:
        """r/R (projected on the disk) of the aerodynamic quadrature points, in load order."""
        return np.array([self._radial(p) for p in self._quadrature])

    def dynamic_residual(self, z, zdot, structure: BladeStructure, root: str = "clamped",
                         root_point_moment=None, extra_inflow=None, pitch_flap: float = 0.0,
                         frame_velocity=None, frame_rate=None):
        """R(z, z_dot) of the dynamic problem (paper eq. 18), physical time t (zdot in 1/s):

            [R_beam(x, x_dot; loads(z, z_dot)); K a_dot / Omega + L^-1 [V] a - tau/2; R_trim]

        * R_beam: the intrinsic beam with its inertial terms (P, H and their rates) and the
          eq. 12 loads with the non-circulatory terms (Vdot3, Omegadot1 at each point, see
          :meth:`aerodynamic_loads`);
        * the Peters-He rows with the apparent mass, K da/d(Omega t) = K a_dot / Omega
          (PetersHe.residual with a_rate = a_dot / Omega);
        * R_trim as in :meth:`residual` (meaningful for root='clamped'; the stability stage
          holds collective and trim fixed and drops this row and the collective column).

        root: 'clamped' (collective modes) or 'pinned_flap' (cyclic modes, root rotation
        about a2 free). root_point_moment: optional 3-vector (frame a, N m) applied at the
        root point (the stability stage puts the steady hub moment there so that the steady
        state stays an equilibrium of the pinned blade). extra_inflow: see
        :meth:`aerodynamic_loads`. pitch_flap: tan(delta3) of the pinned root (Beam).
        frame_velocity, frame_rate: velocity of the rotor centre and angular velocity of the
        blade frame a (3-vectors in frame a; default V a3 and Omega a3): a moving hub (whirl
        flutter, rotornlp.stability.whirl_elastic) as base motion. The inflow parameter
        lambda_f keeps the nominal V. With zdot = 0, root='clamped' and no extras this
        equals :meth:`residual`.
        """
        op, g = self.operating, self.geometry
        beam = self.beam_with_root(root, pitch_flap)
        loads, props, samples = self.aerodynamic_loads(z, structure, zdot, beam=beam,
                                                       extra_inflow=extra_inflow,
                                                       frame_rate=frame_rate)
        if root_point_moment is not None:
            moments = ca.DM.zeros(3, g.n_elements + 1)
            moments = ca.horzcat(ca.vertcat(*[root_point_moment[k] for k in range(3)]),
                                 moments[:, 1:])
            loads.point_moments = moments
        x = z[self.layout.beam]
        xdot = zdot[self.layout.beam]
        r_beam = beam.residual(
            x, xdot, props,
            omega_a=(0, 0, op.omega) if frame_rate is None else frame_rate,
            v_frame=(0, 0, op.airspeed) if frame_velocity is None else frame_velocity,
            loads=loads,
        )
        tau = self._generalized_forces(samples)
        lambda_f = op.airspeed / (op.omega * g.radius)
        r_inflow = self.inflow.residual(z[self.layout.inflow], zdot[self.layout.inflow] / op.omega,
                                        tau, lambda_f)
        r_trim = self._trim_residual(self._performance_from_reaction(x), z, structure)
        return ca.vertcat(r_beam, r_inflow, r_trim)

    def collective_at_reference(self, z, structure: BladeStructure):
        """Blade pitch at r/R = twist_reference_r_R: theta_0 + twist interpolated there."""
        g = self.geometry
        r = g.twist_reference_r_R * g.radius
        centres = g.element_centres
        k = int(np.clip(np.searchsorted(centres, r) - 1, 0, len(centres) - 2))
        t = (r - centres[k]) / (centres[k + 1] - centres[k])
        twist = (1 - t) * structure.twist[k] + t * structure.twist[k + 1]
        return z[self.layout.collective] + twist

    def _generalized_forces(self, samples):
        """tau_n^0 from the thrust-direction aerodynamic force per unit span of each point."""
        op, g = self.operating, self.geometry
        scale = op.density * op.omega**2 * g.radius**3
        lift_bar = ca.vertcat(*[s["f_a"][2] / scale for s in samples])
        r_bar = np.array([s["r_R"] for s in samples])
        weights = np.array([s["point"].weight / g.radius for s in samples])
        return self.inflow.generalized_force(lift_bar, r_bar, weights, g.blades)

    def _performance_from_reaction(self, x):
        """Thrust, torque, power and coefficients from the root reaction (symbolic or numeric)."""
        op, g = self.operating, self.geometry
        load = self.beam.unpack(x)["root_load"]
        force_hub = -load[0:3]
        moment_hub_root = -load[3:6]
        r_root = g.element_edges[0] * ca.DM(self.blade_axis())
        moment_hub = moment_hub_root + ca.cross(r_root, force_hub)
        thrust = g.blades * force_hub[2]
        torque = -g.blades * moment_hub[2]
        power = op.omega * torque
        area = np.pi * g.radius**2
        tip_speed = op.omega * g.radius
        ct = thrust / (op.density * area * tip_speed**2)
        cp = power / (op.density * area * tip_speed**3)
        return {"thrust": thrust, "torque": torque, "power": power, "CT": ct, "CP": cp}

    def performance(self, z, structure: BladeStructure) -> dict:
        """Performance expressions: thrust_N, torque_Nm, power_W, CT, CP, CT_sigma, F_M, eta."""
        perf = self._performance_from_reaction(z[self.layout.beam])
        ct, cp = perf["CT"], perf["CP"]
        perf["CT_sigma"] = ct / self.geometry.solidity
        perf["figure_of_merit"] = ct ** 1.5 / (np.sqrt(2.0) * cp)
        perf["eta"] = perf["thrust"] * self.operating.airspeed / perf["power"]
        return perf

    def angle_of_attack_at(self, z, structure: BladeStructure, r_R: float):
        """Section angle of attack (rad) at r/R, steady state: the relative wind of
        :meth:`aerodynamic_loads` there (blade-local inflow, tip loss included), from the
        same point Function."""
        g = self.geometry
        radius = r_R * g.radius / np.cos(g.precone)
        i = int(np.clip(np.searchsorted(g.element_edges, radius) - 1, 0, g.n_elements - 1))
        point = _QuadraturePoint(i, (radius - g.element_edges[i]) / g.element_lengths[i],
                                 0.0, radius)
        key, constants = self._point_constants(point)
        fn = self._point_function(key, len(constants) - 4, False)
        parts = self.beam.unpack(z[self.layout.beam])
        props = self.beam_properties(structure, z[self.layout.collective])
        th, u = parts["theta"], parts["u"]
        return fn(th[:, i], th[:, i + 1], u[:, i], u[:, i + 1], parts["V"][:, i],
                  parts["Omega"][:, i], ca.reshape(props.orientations[i], 9, 1),
                  z[self.layout.inflow], ca.vertcat(0, 0, self.operating.omega),
                  self._operating_column(), 0.0, ca.DM(constants))[4]

    def angles_of_attack(self, z, structure: BladeStructure):
        """Section angles of attack (rad) at every aerodynamic quadrature point (the stations
        whose loads drive the beam and the inflow), in the order of :attr:`quadrature_radii`;
        a CasADi column. The along-span stall rows of rotornlp.nlp (constraints.alpha_max_deg)
        are built from it; a section-data airfoil model can supply c_l / c_l,max(M) at the
        same points in its place."""
        parts = self.beam.unpack(z[self.layout.beam])
        props = self.beam_properties(structure, z[self.layout.collective])
        return self._point_loads(parts, props, z[self.layout.inflow])[4].T

    # ---- scaling and initial guess -------------------------------------------------------
    def scales(self, blade_mass: float):
        """(z_scale, r_scale) making unknowns and residual rows O(1)."""
        op, g = self.operating, self.geometry
        tip_speed = op.omega * g.radius
        centrifugal = blade_mass * op.omega**2 * g.radius / 2
        thrust = max(op.ct_sigma or 0.05, 0.02) * g.solidity * op.density * np.pi * \
            g.radius**2 * tip_speed**2 / g.blades
        force = max(centrifugal, thrust)
        moment = thrust * g.radius / 4
        x_scale, r_scale = self.beam.scales(g.radius, force, moment, tip_speed, op.omega)
        inflow_scale = np.full(self.layout.n_inflow, 0.05)
        z_scale = np.concatenate([x_scale, inflow_scale, [0.1]])
        r_scale = np.concatenate([r_scale, np.full(self.layout.n_inflow, 1e-3), [1e-2]])
        return z_scale, r_scale

    def momentum_guess(self, structure_numeric: BladeStructure) -> tuple[float, np.ndarray]:
        """Collective and inflow states of a rigid blade from momentum + blade-element theory.

        lambda from lambda (lambda_f + lambda) = C_T / 2 (uniform), and the 0.75R section at
        alpha = 6 C_T / (sigma a) (thin blade-element estimate of the mean lift coefficient).
        """
        op, g, af = self.operating, self.geometry, self.airfoil
        lambda_f = op.airspeed / (op.omega * g.radius)
        ct = (op.ct_sigma or 0.05) * g.solidity
        lam_i = -lambda_f / 2 + np.sqrt(lambda_f**2 / 4 + ct / 2)
        alpha = 6 * ct / (g.solidity * af.lift_slope)
        phi = np.arctan((lambda_f + lam_i) / g.twist_reference_r_R)
        structure_probe = ca.DM.zeros(self.layout.n_states)
        twist_ref = float(self.collective_at_reference(structure_probe, structure_numeric))
        collective = alpha + phi - twist_ref
        if op.trim == "collective":
            collective = op.collective - twist_ref
        # uniform inflow lambda_i is the (0,1) state alone: phi_1^0 = sqrt(3)
        a0 = np.zeros(self.layout.n_inflow)
        a0[self.inflow.index("cos", 0, 1)] = lam_i / np.sqrt(3.0)
        return collective, a0

    def initial_guess(self, structure_numeric: BladeStructure) -> np.ndarray:
        """Rigid blade at the momentum-theory collective and inflow, with the internal
        loads of that rigid blade integrated from the tip (statically determinate cantilever)."""
        collective, a0 = self.momentum_guess(structure_numeric)
        g, op = self.geometry, self.operating
        n = g.n_elements
        z = np.zeros(self.layout.n_states)
        z[self.layout.inflow] = a0
        z[self.layout.collective] = collective
        props = self.beam_properties(structure_numeric, collective)
        omega = np.array([0.0, 0.0, op.omega])
        vframe = np.array([0.0, 0.0, op.airspeed])
        for i in range(n):
            c_ab = np.array(ca.DM(props.orientations[i]))
            off = self.beam.element_offset(i)
            mid = np.asarray(props.midpoints)[:, i]
            z[off + 6: off + 9] = c_ab.T @ (vframe + np.cross(omega, mid))
            z[off + 9: off + 12] = c_ab.T @ omega
        # internal loads from equilibrium, tip to root
        r0 = np.array(ca.DM(self.residual(ca.DM(z), structure_numeric))).ravel()
        eq = r0[: 6 * (n + 1)].reshape(n + 1, 6)
        force_a = np.zeros((n, 3))
        moment_a = np.zeros((n, 3))
        force_a[n - 1] = eq[n, 0:3]
        lengths = g.element_lengths
        axis = self.blade_axis()
        for j in range(n - 1, 0, -1):
            force_a[j - 1] = force_a[j] + eq[j, 0:3]
        for j in range(n, 0, -1):
            arm_right = lengths[j - 1] / 2 * np.cross(axis, force_a[j - 1])
            outboard = moment_a[j] + lengths[j] / 2 * np.cross(axis, force_a[j]) \
                if j < n else 0.0
            moment_a[j - 1] = eq[j, 3:6] + arm_right + outboard
        for i in range(n):
            c_ab = np.array(ca.DM(props.orientations[i]))
            off = self.beam.element_offset(i)
            z[off: off + 3] = c_ab.T @ force_a[i]
            z[off + 3: off + 6] = c_ab.T @ moment_a[i]
        # root reactions close the root-point equilibrium
        z[0:3] = -(force_a[0] + eq[0, 0:3])
        z[3:6] = -(moment_a[0] + lengths[0] / 2 * np.cross(axis, force_a[0]) + eq[0, 3:6])
        return z
