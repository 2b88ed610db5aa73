"""Whirl flutter of a rigid-blade (gimballed) proprotor on a flexible wing/pylon, airplane mode.

Model (the paper used RAPID, a rigid-blade program; this is the same class of model, in the
spirit of Johnson, NASA TN D-7677, 1974):

Fixed frame: X along the undeflected shaft in the thrust (flight) direction, the rotor turning
about +X at Omega; blade q at azimuth psi_q = Omega t + 2 pi q/Q from +Y toward +Z, with
e_r = (0, cos psi, sin psi) (span), e_t = (0, -sin psi, cos psi) (direction of motion); e_r, e_t,
e_X are the a1, a2, a3 of rotornlp's rotating frame for that blade. Precone is neglected.

Generalized coordinates q: the gimbal tilt beta = (0, beta_Y, beta_Z) of the rotor disk
relative to the shaft (if ``gimbal``), then the support modes. Support mode j moves the hub by
a translation T_j and rotates the shaft by R_j per unit q_j about a pivot a distance
``pivot_offset`` h behind the hub (the wing elastic axis / the nacelle pivot):

    eps = sum R_j q_j,   d = sum T_j q_j + (C(eps) - I)(h e_X)

with C(eps) the finite rotation of Rodrigues parameters eps (rotornlp.beam.kinematics; the
support rotations are parametrized that way -- it fixes how the steady rotor torque enters
at second order). Blade q: shaft rotation, then flap about the shaft-frame e_t by
b_q = beta . e_t (the pitch links on the shaft-fixed swashplate cancel the yoke rotation about
the blade axis), then pitch-flap coupling dtheta = tan(delta3) b_q (flap up is b_q < 0, so
delta3 > 0 is flap-up/pitch-down), then the blade pitch theta_0 + twist(r) about e_r.

Aerodynamics: quasi-steady strip theory with rotornlp's thin-airfoil section loads (paper
eq. 12, circulatory terms including the 3/4-chord pitch-rate term, profile drag, eq. 27 Mach
correction; the non-circulatory terms Vdot3, Omegadot1 are set to zero) whatever
``airfoil.model`` says: the whirl-flutter check is a linear, attached-flow model (the
section-data model's linear range has the fitted slope instead of airfoil.lift_slope), relative wind
W = (V + v_i) e_X + (velocity of the section), v_i the uniform momentum-theory induced
velocity of the trimmed thrust (held constant: no dynamic inflow). The generalized forces are
the virtual work of the section forces and moments, sum over blades and radial stations of
F . dx/dq + m1 b1 . dphi/dq, all written exactly (finite rotations) in CasADi and linearized
by exact Jacobians at q = 0. With Q >= 3 blades the summed coefficients are time-invariant
(tested).

Inertia: the rotor is a rigid symmetric body (rigid blades, Q >= 3): mass m_r at the hub,
polar moment J, diametral moment I_d = J/2 for thin blades; disk tilt gamma = eps + beta,

    rotor:  m_r d_ddot . dd/dq + (I_d gamma_ddot + J Omega gamma_dot x e_X) . dgamma/dq
    gimbal: spring K_beta |beta|^2/2, K_beta = (nu_beta^2 - 1) I_d Omega^2 (nu_beta: gimbal
            flap frequency per rev in the rotating frame)
    support: generalized masses, stiffnesses and viscous damping of the modes (without the
            rotor, whose inertia is added above).

Equations M q_ddot + (C_s + G + C_a) q_dot + (K_s + K_beta + K_a) q = 0, eigenvalues of the
first-order form. Trim: at each airspeed the collective gives the required thrust (default:
the cruise condition's thrust scaled with dynamic pressure, a drag-like law), found by
bisection on the steady strip-theory thrust.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from rotornlp.aero.airfoil import section_loads
from rotornlp.beam.kinematics import rotation_matrix, tilde

KT = 0.514444
LB = 0.45359237
INCH = 0.0254
FT = 0.3048
SLUG_FT2 = 14.593903 * FT**2


@dataclass
class SupportMode:
    """One support (wing/pylon) mode: per unit modal coordinate, hub translation (m, fixed
    frame) and shaft rotation (rad) about the pivot; generalized mass without the rotor
    (kg or kg m^2), stiffness (N/m or N m/rad), viscous damping (N s/m or N m s/rad)."""

    name: str
    translation: tuple
    rotation: tuple
    mass: float
    stiffness: float
    damping: float = 0.0


@dataclass
class Proprotor:
    """Rigid-blade proprotor (SI). stations, weights: radial quadrature of the productive span
    (m); chord, twist: arrays at the stations (m; rad, relative to the collective reference);
    polar_inertia J (kg m^2, the whole rotor), mass m_r (kg); gimbal_frequency_per_rev (rotating
    frame, 1.0 = free gimbal); delta3 (rad)."""

    blades: int
    radius: float
    omega: float
    stations: np.ndarray
    weights: np.ndarray
    chord: np.ndarray
    twist: np.ndarray
    lift_slope: float
    cd0: float
    polar_inertia: float
    mass: float
    diametral_inertia: float | None = None
    gimbal: bool = True
    gimbal_frequency_per_rev: float = 1.0
    delta3: float = 0.0
    compressibility: bool = True
    mach_cap: float = 0.95

    @property
    def disk_inertia(self) -> float:
        return self.polar_inertia / 2 if self.diametral_inertia is None \
            else self.diametral_inertia


#: the aerodynamic Functions of WhirlModel, one per rotor and support geometry
#: (WhirlModel._graph_key); a process-wide cache (a few per problem, ~1 MB each)
_AERO_FUNCTIONS: dict = {}


@dataclass
class WhirlModel:
    rotor: Proprotor
    modes: list
    pivot_offset: float
    density: float
    sound_speed: float | None = None
    info: dict = field(default_factory=dict)

    @property
    def n_gimbal(self) -> int:
        return 2 if self.rotor.gimbal else 0

    @property
    def n_dof(self) -> int:
        return self.n_gimbal + len(self.modes)

    # ---- kinematics and aerodynamic generalized forces -------------------------------------
    def _support(self, q):
        rot = ca.DM.zeros(3, 1)
        trans = ca.DM.zeros(3, 1)
        for j, mode in enumerate(self.modes):
            qj = q[self.n_gimbal + j]
            rot = rot + ca.DM(mode.rotation) * qj
            trans = trans + ca.DM(mode.translation) * qj
        c_eps = rotation_matrix(rot).T  # active rotation
        hub = trans + (c_eps - ca.DM.eye(3)) @ ca.DM([self.pivot_offset, 0, 0])
        return c_eps, hub

    def generalized_aero_forces(self, q, qdot, t, collective, induced_velocity, airspeed,
                                twist=None):
        """Q_aero(q, q_dot, t) (N or N m per coordinate), CasADi expression. ``twist``: the
        built-in twist at the stations (rad; default the rotor's), e.g. a symbol."""
        rotor = self.rotor
        twist = rotor.twist if twist is None else twist
        omega = rotor.omega
        c_eps, hub = self._support(q)
        beta = ca.vertcat(0, q[0], q[1]) if rotor.gimbal else ca.DM.zeros(3, 1)
        e_x = ca.DM([1, 0, 0])
        total = 0
        for blade in range(rotor.blades):
            psi = omega * t + 2 * np.pi * blade / rotor.blades
            e_r = ca.vertcat(0, ca.cos(psi), ca.sin(psi))
            e_t = ca.vertcat(0, -ca.sin(psi), ca.cos(psi))
            flap = ca.dot(beta, e_t)
            c_flap = rotation_matrix(flap * e_t).T
            pitch_axis = c_flap @ e_r
            c_delta3 = rotation_matrix(np.tan(rotor.delta3) * flap * pitch_axis).T
            c_blade = c_eps @ c_delta3 @ c_flap
            for k, r in enumerate(rotor.stations):
                theta = collective + twist[k]
                b1 = c_blade @ e_r
                b2 = c_blade @ (ca.cos(theta) * e_t + ca.sin(theta) * e_x)
                b3 = c_blade @ (-ca.sin(theta) * e_t + ca.cos(theta) * e_x)
                x = hub + r * b1
                frame = ca.horzcat(b1, b2, b3)
                vel = ca.jtimes(x, q, qdot) + ca.jacobian(x, t)
                frame_vec = ca.reshape(frame, 9, 1)
                frame_dot = ca.reshape(ca.jtimes(frame_vec, q, qdot) + ca.jacobian(frame_vec, t),
                                       3, 3)
                spin = frame_dot @ frame.T
                omega_vec = ca.vertcat(spin[2, 1], spin[0, 2], spin[1, 0])
                wind = (airspeed + induced_velocity) * e_x + vel
                f1, f2, f3, m1, m2, m3 = section_loads(
                    ca.dot(wind, b2), ca.dot(wind, b3), ca.dot(omega_vec, b1), 0.0, 0.0,
                    self.density, float(rotor.chord[k]), rotor.lift_slope, rotor.cd0,
                    sound_speed=self.sound_speed if rotor.compressibility else None,
                    mach_cap=rotor.mach_cap, compressibility=rotor.compressibility)
                force = f2 * b2 + f3 * b3
                moment = m1 * b1
                jac_x = ca.jacobian(x, q)
                # virtual rotation per coordinate: axial(d frame/dq_i frame^T)
                jac_frame = ca.jacobian(frame_vec, q)
                columns = []
                for i in range(q.numel()):
                    d_frame = ca.reshape(jac_frame[:, i], 3, 3) @ frame.T
                    columns.append(ca.vertcat(d_frame[2, 1], d_frame[0, 2], d_frame[1, 0]))
                jac_phi = ca.horzcat(*columns)
                total = total + rotor.weights[k] * (jac_x.T @ force + jac_phi.T @ moment)
        return total

    def steady_thrust(self, collective, induced_velocity, airspeed) -> float:
        """Rotor thrust (N, +X) at q = 0 from the same strip theory."""
        rotor = self.rotor
        thrust = 0.0
        for k, r in enumerate(rotor.stations):
            theta = collective + rotor.twist[k]
            w2 = rotor.omega * r * np.cos(theta) + (airspeed + induced_velocity) * np.sin(theta)
            w3 = -rotor.omega * r * np.sin(theta) + (airspeed + induced_velocity) * np.cos(theta)
            _, f2, f3, *_ = section_loads(
                w2, w3, 0.0, 0.0, 0.0, self.density, float(rotor.chord[k]), rotor.lift_slope,
                rotor.cd0, sound_speed=self.sound_speed if rotor.compressibility else None,
                mach_cap=rotor.mach_cap, compressibility=rotor.compressibility)
            thrust += rotor.weights[k] * (f2 * np.sin(theta) + f3 * np.cos(theta))
        return rotor.blades * float(thrust)

    def trim(self, thrust, airspeed, bracket=(-0.5, 1.6)):
        """(collective, induced velocity) for the required thrust (N): momentum theory
        v_i = -V/2 + sqrt(V^2/4 + T/(2 rho A)) and bisection on the collective."""
        area = np.pi * self.rotor.radius**2
        v_i = -airspeed / 2 + np.sqrt(airspeed**2 / 4 + max(thrust, 0.0) /
                                      (2 * self.density * area))
        collective = brentq(lambda c: self.steady_thrust(c, v_i, airspeed) - thrust,
                            *bracket, xtol=1e-12)
        return collective, v_i

    # ---- matrices --------------------------------------------------------------------------
    def structural_matrices(self):
        """(M, G, C_s, K_s): inertia, gyroscopic, support damping and stiffness (+ gimbal)."""
        rotor = self.rotor
        n, ng = self.n_dof, self.n_gimbal
        phi_gamma = np.zeros((3, n))
        phi_hub = np.zeros((3, n))
        if rotor.gimbal:
            phi_gamma[1, 0] = phi_gamma[2, 1] = 1.0
        mass = np.zeros((n, n))
        damping = np.zeros((n, n))
        stiffness = np.zeros((n, n))
        arm = np.array([self.pivot_offset, 0.0, 0.0])
        for j, mode in enumerate(self.modes):
            col = ng + j
            rot = np.asarray(mode.rotation, dtype=float)
            phi_gamma[:, col] = rot
            phi_hub[:, col] = np.asarray(mode.translation, dtype=float) + np.cross(rot, arm)
            mass[col, col] += mode.mass
            damping[col, col] += mode.damping
            stiffness[col, col] += mode.stiffness
        i_d = rotor.disk_inertia
        mass += rotor.mass * phi_hub.T @ phi_hub + i_d * phi_gamma.T @ phi_gamma
        skew = -np.array(ca.DM(tilde(ca.DM([1, 0, 0]))))  # S v = v x e_X
        gyro = rotor.polar_inertia * rotor.omega * phi_gamma.T @ skew @ phi_gamma
        if rotor.gimbal:
            k_beta = (rotor.gimbal_frequency_per_rev**2 - 1.0) * i_d * rotor.omega**2
            stiffness[0, 0] += k_beta
            stiffness[1, 1] += k_beta
        return mass, gyro, damping, stiffness

    def aero_matrices(self, collective, induced_velocity, airspeed, azimuth=0.0):
        """(C_a, K_a) = -(dQ_aero/dq_dot, dQ_aero/dq) at q = 0, reference azimuth Omega t."""
        n = self.n_dof
        if "_aero_function" not in self.__dict__:
            self._aero_function = self._cached_aero_function()
        q0, c_a, k_a = self._aero_function(np.zeros(n), np.zeros(n), azimuth / self.rotor.omega,
                                           [collective, induced_velocity, airspeed],
                                           np.asarray(self.rotor.twist, dtype=float))
        self.info["steady_generalized_forces"] = np.array(q0).ravel()
        return -np.array(c_a), -np.array(k_a)

    def _graph_key(self) -> tuple:
        """Everything the aerodynamic graph is built from except the twist (an input)."""
        r = self.rotor
        arrays = tuple(tuple(np.asarray(v, dtype=float).ravel()) for v in
                       (r.stations, r.weights, r.chord))
        modes = tuple((tuple(np.asarray(m.rotation, dtype=float)),
                       tuple(np.asarray(m.translation, dtype=float))) for m in self.modes)
        return (r.blades, float(r.omega), arrays, float(r.lift_slope), float(r.cd0), r.gimbal,
                float(r.delta3), r.compressibility, float(r.mach_cap), modes,
                float(self.pivot_offset), float(self.density),
                None if self.sound_speed is None else float(self.sound_speed))

    def _cached_aero_function(self) -> ca.Function:
        """(q, q_dot, t, [collective, v_i, V], twist) -> (Q_aero, dQ/dq_dot, dQ/dq), built
        once per rotor and support geometry (_AERO_FUNCTIONS) and shared by every design of
        it: the twist, the one design quantity in the graph, is an input."""
        key = self._graph_key()
        if key not in _AERO_FUNCTIONS:
            n = self.n_dof
            q = ca.SX.sym("q", n)
            qd = ca.SX.sym("qd", n)
            t = ca.SX.sym("t")
            trim = ca.SX.sym("trim", 3)  # collective, induced velocity, airspeed
            twist = ca.SX.sym("twist", len(np.asarray(self.rotor.stations)))
            forces = self.generalized_aero_forces(q, qd, t, trim[0], trim[1], trim[2], twist)
            _AERO_FUNCTIONS[key] = ca.Function(
                "whirl_aero", [q, qd, t, trim, twist],
                [forces, ca.jacobian(forces, qd), ca.jacobian(forces, q)])
        return _AERO_FUNCTIONS[key]

    def state_matrix(self, airspeed, thrust):
        """First-order state matrix [q; q_dot]' = S [q; q_dot] at an airspeed and thrust."""
        collective, v_i = self.trim(thrust, airspeed)
        mass, gyro, c_s, k_s = self.structural_matrices()
        c_a, k_a = self.aero_matrices(collective, v_i, airspeed)
        n = self.n_dof
        m_inv = np.linalg.inv(mass)
        top = np.hstack([np.zeros((n, n)), np.eye(n)])
        bottom = np.hstack([-m_inv @ (k_s + k_a), -m_inv @ (gyro + c_s + c_a)])
        self.info.update({"collective": collective, "induced_velocity": v_i})
        return np.vstack([top, bottom])

    def eigenvalues(self, airspeed, thrust):
        lam = np.linalg.eigvals(self.state_matrix(airspeed, thrust))
        return lam[np.argsort(-lam.real)]


def vacuum_whirl_frequencies(polar_inertia, pitch_inertia, stiffness, omega):
    """Backward and forward whirl frequencies (rad/s) of a rigid spinning rotor on an
    isotropic pitch/yaw pivot without aerodynamics (Reed 1966 review; Bielawa, ch. 10):
    I w^2 -/+ J Omega w - K = 0, w = sqrt(K/I + (J Omega/2I)^2) -/+ J Omega/(2I)."""
    half = polar_inertia * omega / (2 * pitch_inertia)
    root = np.sqrt(stiffness / pitch_inertia + half**2)
    return root - half, root + half


# ---------------------------------------------------------------------------------------------
# the wing/pylon model from the problem file's whirl_flutter block (rotornlp.problem.WhirlFlutter:
# the XV-15 data of problems/xv15.yaml with their sources)
def support_modes(data, rotor_mass=None, rotor_disk_inertia=0.0):
    """SupportModes from the wing modes of ``data`` (rotornlp.problem.WhirlFlutter).

    Mode j moves the hub by T_j and rotates the shaft by R_j about the pivot h =
    data.hub_ahead_of_ea behind the hub. Generalized mass of the support alone: the given
    one, or the rigid nacelle at the wing tip m_n |T|^2 + I_n |R|^2 (I_n = m_n (L^2/12 + e^2),
    ASSUMPTION: tip-mass modes). The rotor's share, m_r |T + R x h e_X|^2 + I_d |R|^2, is
    added by the model; the stiffness puts each uncoupled non-spinning mode, rotor included,
    at its published frequency, K = (m_s + m_rotor) (2 pi f)^2, and the viscous damping is
    2 zeta (m_s + m_rotor) (2 pi f)."""
    m_n = data.nacelle_mass
    m_r = data.rotor_mass if rotor_mass is None else rotor_mass
    i_nacelle = data.nacelle_pitch_inertia
    arm = np.array([data.hub_ahead_of_ea, 0.0, 0.0])
    out = []
    for mode in data.modes:
        trans = np.asarray(mode.hub_translation, dtype=float)
        rot = np.asarray(mode.shaft_rotation, dtype=float)
        m_support = mode.generalized_mass if mode.generalized_mass is not None else \
            m_n * float(trans @ trans) + i_nacelle * float(rot @ rot)
        hub = trans + np.cross(rot, arm)
        m_rotor = m_r * float(hub @ hub) + rotor_disk_inertia * float(rot @ rot)
        w = 2 * np.pi * mode.frequency_hz
        total = m_support + m_rotor
        out.append(SupportMode(f"wing_{mode.name}", tuple(trans), tuple(rot), m_support,
                               total * w**2, 2 * mode.damping_ratio * total * w))
    return out


def xv15_whirl_model(problem, blade_props, design, data=None, gauss_points=2):
    """WhirlModel of the problem's rotor with the design's blade (twist; mass through the
    polar inertia J = Q I_A), on the wing/pylon of ``data`` (default: the problem's
    whirl_flutter block, rotornlp.problem.WhirlFlutter), ICAO atmosphere at its altitude."""
    from rotornlp.aero.atmosphere import standard_atmosphere

    data = data if data is not None else problem.whirl_flutter
    if data is None:
        raise ValueError("the problem has no whirl_flutter block")
    atm = standard_atmosphere(data.altitude)
    edges = np.asarray(problem.element_edges, dtype=float)
    start, end = problem.aero_span
    xi, w = np.polynomial.legendre.leggauss(gauss_points)
    stations, weights, twist = [], [], []
    design_twist = np.asarray(ca.DM(design.twist)).ravel()
    for i in range(len(edges) - 1):
        lo, hi = max(edges[i], start), min(edges[i + 1], end)
        if hi <= lo:
            continue
        for x_k, w_k in zip(xi, w, strict=True):
            stations.append(lo + (x_k + 1) / 2 * (hi - lo))
            weights.append(w_k / 2 * (hi - lo))
            twist.append(design_twist[i])
    stations = np.array(stations)
    table = problem.chord_table
    chord = np.interp(stations / problem.radius, np.asarray(table.r_R, dtype=float),
                      np.asarray(table.values, dtype=float))
    polar = problem.blades * float(blade_props.autorotational_inertia)
    omega = data.rpm * 2 * np.pi / 60
    a = problem.airfoil
    rotor = Proprotor(
        blades=problem.blades, radius=problem.radius, omega=omega, stations=stations,
        weights=np.array(weights), chord=chord, twist=np.array(twist),
        lift_slope=a.lift_slope, cd0=a.cd0, polar_inertia=polar,
        mass=data.rotor_mass, gimbal=True,
        gimbal_frequency_per_rev=data.gimbal_frequency_per_rev,
        delta3=data.delta3, compressibility=a.compressibility,
        mach_cap=a.mach_cap,
    )
    modes = support_modes(data, rotor_mass=rotor.mass, rotor_disk_inertia=rotor.disk_inertia)
    return WhirlModel(rotor, modes, data.hub_ahead_of_ea, atm.density,
                      atm.speed_of_sound)


def thrust_schedule(reference_thrust, reference_density, reference_airspeed, density):
    """Required thrust T(V) = T_ref (rho V^2)/(rho_ref V_ref^2): the cruise thrust scaled with
    dynamic pressure (a constant drag coefficient; ASSUMPTION, documented)."""
    def thrust(airspeed):
        return reference_thrust * density * airspeed**2 / (reference_density *
                                                           reference_airspeed**2)
    return thrust


def flutter_speed(model: WhirlModel, thrust_of_airspeed, v_min_kt=100.0, v_max_kt=600.0,
                  step_kt=20.0, tol_kt=0.5):
    """Lowest airspeed (kt) at which an eigenvalue crosses into Re > 0 (sweep, then
    bisection); None if stable over [v_min, v_max]. Also returns the sweep."""
    def growth(v_kt):
        return float(np.max(model.eigenvalues(v_kt * KT, thrust_of_airspeed(v_kt * KT)).real))

    speeds = np.arange(v_min_kt, v_max_kt + 1e-9, step_kt)
    values = []
    for k, v in enumerate(speeds):
        values.append(growth(v))
        if values[-1] > 0:
            if k == 0:
                return float(v), list(zip(speeds[:1], values, strict=True))
            lo, hi = speeds[k - 1], v
            while hi - lo > tol_kt:
                mid = 0.5 * (lo + hi)
                if growth(mid) > 0:
                    hi = mid
                else:
                    lo = mid
            return float(0.5 * (lo + hi)), list(zip(speeds[: k + 1], values, strict=True))
    return None, list(zip(speeds, values, strict=True))
