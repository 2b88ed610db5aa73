"""Hodges' mixed variational formulation of the geometrically exact intrinsic beam.

Discretization (paper eqs. 6-11, laid out point/element as in GXBeam): N elements between
N+1 points along the reference line.

Unknowns ``x`` (18 N + 6):

* root point (6): for each of the six root degrees of freedom either the support reaction
  (force on the beam, N or N m, frame ``a``) when that displacement/rotation is prescribed
  zero, or the displacement/rotation itself when it is free (then its load is zero);
* points 1..N (6 each): displacement u (m) and Rodrigues parameters theta, frame ``a``;
* elements (12 each): internal force F (N) and moment M (N m), section velocity V (m/s) and
  angular velocity Omega (rad/s), all in the deformed frame ``B``.

Residuals (18 N + 6):

* equilibrium at every point (6 each): the sum of the element end contributions and the
  point loads. For element i with C^{aB} = C(theta_bar)^T C^{ab}, theta_bar the mean of its
  end rotations, F_a = C^{aB} F, M_a = C^{aB} M, e_a = C^{aB}(e1 + gamma):

      left end:   F_a + L/2 f_in + f_left,      M_a + L/2 e_a x F_a + L/2 m_in + m_left
      right end: -F_a + L/2 f_in + f_right,    -M_a + L/2 e_a x F_a + L/2 m_in + m_right

  with the inertial loads per length f_in = -(d/dt(C^{aB} P) + omega_a x C^{aB} P),
  m_in = -(d/dt(C^{aB} H) + omega_a x C^{aB} H + C^{aB}(V x P)) and [P; H] = M_s [V; Omega]
  (paper eq. 3); f_left/right, m_left/right are the external distributed loads lumped
  consistently with the linear test functions of eq. 9.
* compatibility per element (6): u_r - u_l = L (C^{aB}(e1 + gamma) - C^{ab} e1),
  theta_r - theta_l = L Q^-1(theta_bar) C^{ab} kappa, with [gamma; kappa] = compliance [F; M];
  with structural damping (Kelvin-Voigt, stiffness-proportional, coefficient mu in s): the
  section loads are [F; M] + mu d/dt [F; M], the elastic part [F; M] = S [gamma; kappa]
  (S = compliance^-1) plus the viscous part mu S d/dt [gamma; kappa] (intrinsic B-frame
  components); F_a, M_a in the equilibrium rows (and in the arm term) are those total loads,
  the compatibility rows keep the elastic ones. A mode whose stiffness is elastic, at
  frequency w, gets the damping ratio zeta = mu w / 2 (m s^2 + mu k s + k = 0); centrifugal
  stiffness is undamped. mu = 0 (the default) is the undamped beam of the paper; the term acts
  only through the rates, so every steady state is unchanged;
* velocity per element (6): V = C^{Ba}(v_a + omega_a x u_bar + u_bar_dot),
  Omega = C^{Ba} omega_a + C^{ba} Q(theta_bar) theta_bar_dot, with v_a = v_frame + omega_a x r0
  the velocity of the undeformed reference line (r0 the element midpoint, v_frame = V a3 in
  axial flight).

The element residual is one SX Function mapped over the elements. Steady state: x_dot = 0.
The same residual R(x, x_dot) linearized gives A dx_dot + B dx = 0 for stability.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from rotornlp.beam.kinematics import curvature_inverse, rate_matrix, rotation_matrix

ROOT_CONDITIONS = {
    # True where the root displacement/rotation component (u1, u2, u3, th1, th2, th3) is zero
    "clamped": (True, True, True, True, True, True),
    # gimbal / flap hinge: rotation about a2 free, moment about a2 zero
    "pinned_flap": (True, True, True, True, False, True),
    "free": (False, False, False, False, False, False),
}

_N_ELEMENT_PARAMS = 1 + 9 + 3 + 36 + 36 + 1  # L, C^{ab}, r0 midpoint, compliance, mass, mu


def _rotation_transpose_jacobian() -> ca.Function:
    """d vec(C(theta)^T) / d theta (9x3), for d/dt C^{aB} = d/dt(C^T) C^{ab}."""
    t = ca.SX.sym("t", 3)
    return ca.Function("dCT", [t], [ca.jacobian(ca.reshape(rotation_matrix(t).T, 9, 1), t)])


_ROTATION_T_JACOBIAN = _rotation_transpose_jacobian()


def _element_function() -> ca.Function:
    """The residual of one element, written once in SX (see module docstring)."""
    sym = ca.SX.sym
    u_l, th_l, u_r, th_r = sym("u_l", 3), sym("th_l", 3), sym("u_r", 3), sym("th_r", 3)
    ud_l, thd_l, ud_r, thd_r = sym("ud_l", 3), sym("thd_l", 3), sym("ud_r", 3), sym("thd_r", 3)
    force, moment, vel, angvel = sym("F", 3), sym("M", 3), sym("V", 3), sym("W", 3)
    vel_dot, angvel_dot = sym("Vd", 3), sym("Wd", 3)
    force_dot, moment_dot = sym("Fd", 3), sym("Md", 3)
    params = sym("p", _N_ELEMENT_PARAMS)
    omega_a, v_frame = sym("omega_a", 3), sym("v_frame", 3)
    f_left, f_right, m_left, m_right = sym("fl", 3), sym("fr", 3), sym("ml", 3), sym("mr", 3)

    length = params[0]
    c_ab = ca.reshape(params[1:10], 3, 3)
    r_mid = params[10:13]
    compliance = ca.reshape(params[13:49], 6, 6)
    mass = ca.reshape(params[49:85], 6, 6)
    damping = params[85]

    theta = (th_l + th_r) / 2
    theta_dot = (thd_l + thd_r) / 2
    u_bar = (u_l + u_r) / 2
    u_bar_dot = (ud_l + ud_r) / 2

    c_theta = rotation_matrix(theta)
    c_aB = ca.mtimes(c_theta.T, c_ab)
    c_Ba = c_aB.T
    # time derivative of C^{aB} along theta_dot (exact, through CasADi directional derivative)
    c_aB_dot = ca.reshape(_ROTATION_T_JACOBIAN(theta) @ theta_dot, 3, 3) @ c_ab

    strains = ca.mtimes(compliance, ca.vertcat(force, moment))
    gamma, kappa = strains[0:3], strains[3:6]
    e1 = ca.DM([1, 0, 0])

    momenta = ca.mtimes(mass, ca.vertcat(vel, angvel))
    momenta_dot = ca.mtimes(mass, ca.vertcat(vel_dot, angvel_dot))
    lin_mom, ang_mom = momenta[0:3], momenta[3:6]
    lin_mom_dot, ang_mom_dot = momenta_dot[0:3], momenta_dot[3:6]

    p_a = c_aB @ lin_mom
    h_a = c_aB @ ang_mom
    f_inertial = -(c_aB_dot @ lin_mom + c_aB @ lin_mom_dot + ca.cross(omega_a, p_a))
    m_inertial = -(
        c_aB_dot @ ang_mom
        + c_aB @ ang_mom_dot
        + ca.cross(omega_a, h_a)
        + c_aB @ ca.cross(vel, lin_mom)
    )

    force_a = c_aB @ (force + damping * force_dot)  # elastic + viscous section loads
    moment_a = c_aB @ (moment + damping * moment_dot)
    tangent_a = c_aB @ (e1 + gamma)
    arm_moment = length / 2 * ca.cross(tangent_a, force_a)

    eq_left = ca.vertcat(
        force_a + length / 2 * f_inertial + f_left,
        moment_a + arm_moment + length / 2 * m_inertial + m_left,
    )
    eq_right = ca.vertcat(
        -force_a + length / 2 * f_inertial + f_right,
        -moment_a + arm_moment + length / 2 * m_inertial + m_right,
    )
    compat = ca.vertcat(
        u_r - u_l - length * (tangent_a - c_ab @ e1),
        th_r - th_l - length * (curvature_inverse(theta) @ c_ab @ kappa),
    )
    v_a = v_frame + ca.cross(omega_a, r_mid)
    velocity = ca.vertcat(
        vel - c_Ba @ (v_a + ca.cross(omega_a, u_bar) + u_bar_dot),
        angvel - c_Ba @ omega_a - c_ab.T @ (rate_matrix(theta) @ theta_dot),
    )
    inputs = [u_l, th_l, u_r, th_r, ud_l, thd_l, ud_r, thd_r, force, moment, vel, angvel,
              vel_dot, angvel_dot, force_dot, moment_dot, params, omega_a, v_frame, f_left,
              f_right, m_left, m_right]
    return ca.Function(
        "beam_element",
        inputs,
        [eq_left, eq_right, compat, velocity],
        ["u_l", "th_l", "u_r", "th_r", "ud_l", "thd_l", "ud_r", "thd_r", "F", "M", "V", "W",
         "Vd", "Wd", "Fd", "Md", "p", "omega_a", "v_frame", "f_left", "f_right", "m_left",
         "m_right"],
        ["eq_left", "eq_right", "compat", "velocity"],
    )


_ELEMENT = _element_function()


@dataclass
class BeamProperties:
    """Per-element data of a discretized beam (all SI; entries may be CasADi symbols).

    lengths: (N,) element lengths, m.
    orientations: N matrices C^{ab} (3x3), columns b1, b2, b3 in frame ``a``.
    midpoints: (3, N) undeformed reference-line midpoint of each element in frame ``a``, m
        (measured from the rotation axis origin; enters v_a = v_frame + omega x r0).
    compliances: N 6x6 flexibility matrices, [gamma; kappa] = C [F; M] (shear-rigid
        sections have zero shear rows/columns).
    masses: N 6x6 section mass matrices, [P; H] = M [V; Omega] (paper eq. 3).
    damping: stiffness-proportional structural damping coefficient mu, s (module docstring;
        0 = undamped).
    """

    lengths: object
    orientations: list
    midpoints: object
    compliances: list
    masses: list
    damping: float = 0.0

    @property
    def n_elements(self) -> int:
        return len(self.orientations)

    def parameter_matrix(self):
        """The (86, N) matrix of element parameters fed to the mapped element residual."""
        cols = []
        for i in range(self.n_elements):
            cols.append(
                ca.vertcat(
                    self.lengths[i],
                    ca.reshape(self.orientations[i], 9, 1),
                    self.midpoints[:, i],
                    ca.reshape(self.compliances[i], 36, 1),
                    ca.reshape(self.masses[i], 36, 1),
                    self.damping,
                )
            )
        return ca.horzcat(*cols)


@dataclass
class ExternalLoads:
    """Loads in frame ``a``: element loads lumped to the element ends, and point loads.

    f_left, f_right, m_left, m_right: (3, N) consistent nodal loads of the distributed loads
    (N, N m); point_forces, point_moments: (3, N+1). Any may be None (zero).
    """

    f_left: object = None
    f_right: object = None
    m_left: object = None
    m_right: object = None
    point_forces: object = None
    point_moments: object = None


def straight_beam_properties(
    n_elements: int,
    length: float,
    compliance,
    mass,
    root_offset: float = 0.0,
    orientation=None,
) -> BeamProperties:
    """Uniform straight beam along b1 = C^{ab} e1 from ``root_offset`` (numeric helper)."""
    c_ab = np.eye(3) if orientation is None else np.asarray(orientation, dtype=float)
    dl = length / n_elements
    centres = root_offset + dl * (np.arange(n_elements) + 0.5)
    midpoints = np.outer(c_ab[:, 0], centres)
    return BeamProperties(
        lengths=np.full(n_elements, dl),
        orientations=[c_ab] * n_elements,
        midpoints=midpoints,
        compliances=[np.asarray(compliance, dtype=float)] * n_elements,
        masses=[np.asarray(mass, dtype=float)] * n_elements,
    )


class Beam:
    """Layout and residual of an N-element intrinsic beam with a given root condition.

    Unknown vector layout (see module docstring): ``[root(6), point_1(6) ... point_N(6),
    element_1(12) ... element_N(12)]`` with element blocks ``[F, M, V, Omega]``.

    pitch_flap (root 'pinned_flap' only): kinematic pitch-flap coupling k = tan(delta3) of a
    gimbal/flap hinge with the pitch links on a shaft-fixed swashplate: the root pitch
    rotation follows the flap rotation, theta_1 = k theta_2 (Rodrigues parameters, small
    angles), and the root slot 4 stays the flap rotation. The reaction moment then does no
    work on that motion: M_1 dtheta_1 + M_2 dtheta_2 = 0, so M_2 = -k M_1 (M_1 the pitch-link
    reaction, the unknown of slot 3). k = 0 is the plain flap hinge.
    """

    def __init__(self, n_elements: int, root: str = "clamped", pitch_flap: float = 0.0):
        if root not in ROOT_CONDITIONS:
            raise ValueError(f"root condition must be one of {sorted(ROOT_CONDITIONS)}")
        if pitch_flap != 0.0 and root != "pinned_flap":
            raise ValueError("pitch_flap coupling needs the 'pinned_flap' root")
        self.pitch_flap = float(pitch_flap)
        self.n_elements = int(n_elements)
        self.root = root
        self.root_prescribed = ROOT_CONDITIONS[root]
        self.n_points = self.n_elements + 1
        self.n_states = 6 * self.n_points + 12 * self.n_elements
        self._element_map = _ELEMENT.map(self.n_elements)

    # ---- layout --------------------------------------------------------------------------
    def point_offset(self, j: int) -> int:
        return 6 * j

    def element_offset(self, i: int) -> int:
        return 6 * self.n_points + 12 * i

    def unpack(self, x) -> dict:
        """Split x into named blocks: u, theta (3, N+1); F, M, V, Omega (3, N); root_load (6)."""
        n, npts = self.n_elements, self.n_points
        root = x[0:6]
        root_disp, root_load = [], []
        for k in range(6):
            if self.root_prescribed[k]:
                root_disp.append(0)
                root_load.append(root[k])
            else:
                root_disp.append(root[k])
                root_load.append(0)
        if self.pitch_flap != 0.0:
            root_disp[3] = self.pitch_flap * root[4]
            root_load[4] = -self.pitch_flap * root[3]
        root_disp = ca.vertcat(*root_disp)
        pts = ca.reshape(x[6 : 6 * npts], 6, n)
        elems = ca.reshape(x[6 * npts : 6 * npts + 12 * n], 12, n)
        u = ca.horzcat(root_disp[0:3], pts[0:3, :])
        theta = ca.horzcat(root_disp[3:6], pts[3:6, :])
        return {
            "u": u,
            "theta": theta,
            "F": elems[0:3, :],
            "M": elems[3:6, :],
            "V": elems[6:9, :],
            "Omega": elems[9:12, :],
            "root_load": ca.vertcat(*root_load),
        }

    def element_displacement_means(self, x):
        parts = self.unpack(x)
        return (parts["u"][:, :-1] + parts["u"][:, 1:]) / 2

    # ---- residual ------------------------------------------------------------------------
    def residual(self, x, xdot, props: BeamProperties, omega_a, v_frame=(0.0, 0.0, 0.0),
                 loads: ExternalLoads | None = None):
        """R(x, x_dot): equilibrium (6 per point), compatibility and velocity (12 per element).

        omega_a: angular velocity of frame ``a`` (rad/s, 3-vector, e.g. [0, 0, Omega]);
        v_frame: velocity of the origin of ``a`` (m/s, e.g. [0, 0, V] in axial flight).
        """
        n = self.n_elements
        loads = loads or ExternalLoads()
        s, sd = self.unpack(x), self.unpack(xdot)

        def or_zero(value, cols):
            return ca.DM.zeros(3, cols) if value is None else value

        omega = ca.repmat(ca.vertcat(*[omega_a[k] for k in range(3)]), 1, n)
        vframe = ca.repmat(ca.vertcat(*[v_frame[k] for k in range(3)]), 1, n)
        out = self._element_map(
            s["u"][:, :-1], s["theta"][:, :-1], s["u"][:, 1:], s["theta"][:, 1:],
            sd["u"][:, :-1], sd["theta"][:, :-1], sd["u"][:, 1:], sd["theta"][:, 1:],
            s["F"], s["M"], s["V"], s["Omega"], sd["V"], sd["Omega"], sd["F"], sd["M"],
            props.parameter_matrix(), omega, vframe,
            or_zero(loads.f_left, n), or_zero(loads.f_right, n),
            or_zero(loads.m_left, n), or_zero(loads.m_right, n),
        )
        eq_left, eq_right, compat, velocity = out
        point_loads = ca.vertcat(
            or_zero(loads.point_forces, n + 1), or_zero(loads.point_moments, n + 1)
        )
        pad = ca.DM.zeros(6, 1)
        equilibrium = (
            ca.horzcat(eq_left, pad) + ca.horzcat(pad, eq_right) + point_loads
        )
        # the support reaction acts on the root point
        equilibrium[:, 0] = equilibrium[:, 0] + s["root_load"]
        return ca.vertcat(
            ca.reshape(equilibrium, 6 * (n + 1), 1),
            ca.reshape(ca.vertcat(compat, velocity), 12 * n, 1),
        )

    # ---- scaling -------------------------------------------------------------------------
    def scales(self, length: float, force: float, moment: float, velocity: float,
               angular_velocity: float):
        """Typical magnitudes of each unknown and each residual row (for O(1) scaling).

        Returns (x_scale, r_scale); x = x_scale * x_scaled, rows divided by r_scale.
        """
        n = self.n_elements
        root = [force if p else length for p in self.root_prescribed[:3]]
        root += [moment if p else 1.0 for p in self.root_prescribed[3:]]
        point = [length] * 3 + [1.0] * 3
        elem = [force] * 3 + [moment] * 3 + [velocity] * 3 + [angular_velocity] * 3
        x_scale = np.array(root + point * n + elem * n, dtype=float)
        eq = [force] * 3 + [moment] * 3
        rows_elem = [length] * 3 + [1.0] * 3 + [velocity] * 3 + [angular_velocity] * 3
        r_scale = np.array(eq * (n + 1) + rows_elem * n, dtype=float)
        return x_scale, r_scale

    # ---- outputs -------------------------------------------------------------------------
    def strains(self, x, props: BeamProperties) -> np.ndarray:
        """(6, N) element strains [gamma11, 2gamma12, 2gamma13, kappa1, kappa2, kappa3]."""
        parts = self.unpack(ca.DM(x))
        loads = np.vstack([np.array(parts["F"]), np.array(parts["M"])])
        return np.column_stack(
            [np.asarray(props.compliances[i], dtype=float) @ loads[:, i]
             for i in range(self.n_elements)]
        )

    def root_reaction(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Force and moment (frame ``a``) that the beam exerts on its support, N and N m."""
        load = np.array(self.unpack(ca.DM(x))["root_load"]).ravel()
        return -load[0:3], -load[3:6]
