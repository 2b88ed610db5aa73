"""Whirl flutter of the ELASTIC proprotor on the wing/pylon modes, airplane mode (issue 18).

The blades are the steady-state model itself: the intrinsic beam with its eq. 12 section loads
and Peters-He inflow (rotornlp.rotor), trimmed to the required thrust at every airspeed, and
linearized by exact CasADi Jacobians about that trim. The rigid-blade model of
:mod:`rotornlp.stability.whirl` (the paper's RAPID class) stays as the cross-check.

Frames (those of rotornlp.stability.whirl): fixed X along the shaft toward flight, rotor turning
about +X at Omega; blade q at azimuth psi_q = Omega t + 2 pi q/Q, its rotating frame a_q =
(e_r, e_t, e_X), E_q = [e_r e_t e_X], E_q^T y = (y_Y c + y_Z s, -y_Y s + y_Z c, y_X).

Hub motion as base motion. Wing/pylon mode j moves the hub by Phi_j = T_j + R_j x h e_X and
tilts the shaft by R_j per unit q_j (shaft rotation eps = R q). Blade frame a_q is attached to
the tilted shaft, so the beam of blade q sees (rotornlp.rotor.ConditionModel.dynamic_residual,
frame_velocity / frame_rate; exact kinematics of a moving frame in the intrinsic equations)

    v_a = V a3 + dv_q,  dv_q = E_q^T u,   u = V e_X x eps + d_dot  (airspeed seen by the tilted
                                                                   shaft, hub velocity)
    omega_a = Omega a3 + dw_q,  dw_q = E_q^T eps_dot.

Blades (linear about the trim; the two blade models of rotornlp.stability):
* collective coordinate dz_0: the clamped blade at the root cut-out with its m = 0 inflow
  states (rotornlp.stability.linearize); it sees u_X and eps_dot_X;
* cyclic coordinates dx_c, dx_s (fixed frame, dx_q = dx_c cos psi_q + dx_s sin psi_q): the
  blade pinned in flap at the gimbal (rigid hub segment, rotornlp.stability.linearize), here
  with the gimbal spring k_b = (nu_beta^2 - 1) I_A Omega^2 per blade (the rigid model's
  K_beta = (nu_beta^2 - 1) I_d Omega^2 with I_d = Q I_A / 2) and the kinematic pitch-flap
  coupling theta_1 = tan(delta3) theta_2 at the gimbal (rotornlp.beam.model.Beam
  pitch_flap), with the m = 1 inflow states (fixed-frame form of
  rotornlp.stability.multiblade). Projections (2/Q) sum cos psi_q (.) and sin psi_q (.):
  dv -> Pc u, Ps u with Pc = [[0,1,0],[0,0,1],[0,0,0]], Ps = [[0,0,1],[0,-1,0],[0,0,0]].

Hub loads. eta_q = the load of blade q on the hub (force, moment about the rotor centre, frame
a_q): minus the root reaction of the beam (and minus the gimbal spring moment). The sums
sum_q E_q eta_q give the shaft-frame perturbation Q P0^T H0 dz_0 + Q/2 (Pc^T H dx_c + Ps^T H
dx_s) (P0 = e_3 e_X^T), and the steady thrust and torque (Q eta_0 along X). The wing equations
are those of the rigid model's support, with the blades' inertia coming from the beams:

    M_s q_ddot + C_s q_dot + K_s q = Phi^T dF + R^T dM + dQ_steady/dq q

M_s the support's generalized mass plus the hub (rotor minus distributed blade mass, ASSUMPTION:
a point mass at the centre), K_s and C_s those of rotornlp.stability.whirl.support_modes (the
uncoupled non-spinning frequencies with the whole rotor), dQ_steady/dq the steady thrust and
torque following the finite shaft rotation (the rigid model's exact kinematics, CasADi).

Not modelled: the perturbation of the inflow parameter lambda_f by the hub's axial velocity,
the root-fitting mass's m r0^2 in the gimbal inertia (~2.5 %, as in the isolated cyclic model).
Blade structural damping: the blade structure's own (BladeStructure.damping, the
stiffness-proportional term of the beam, where rotornlp has it: it enters the blade Jacobians
unchanged); the wing's modal damping is that of the whirl_flutter block.

State [dz_0, dx_c, dx_s, a^1, b^1, q, q_dot]; A s' + B s = 0, eigenvalues by the shift-invert
pencil solver (rotornlp.beam.analysis.eigenvalues).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotornlp.aero.inflow import shape_function
from rotornlp.beam.kinematics import rotation_matrix
from rotornlp.graphs import is_numeric, structure_symbols, structure_values
from rotornlp.rotor import ConditionModel, Operating
from rotornlp.stability.linearize import (
    LinearSystem,
    classify,
    cyclic_inflow,
    gimbal_condition,
    gimbal_state,
    gimbal_structure,
)
from rotornlp.stability.whirl import KT, support_modes

P0 = np.array([[0, 0, 0], [0, 0, 0], [1, 0, 0]], dtype=float)
PC = np.array([[0, 1, 0], [0, 0, 1], [0, 0, 0]], dtype=float)
PS = np.array([[0, 0, 1], [0, -1, 0], [0, 0, 0]], dtype=float)
SKEW_X = np.array([[0, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)  # e_X x (.)


def sparse_eigenvalues(system: LinearSystem, omega: float, max_per_rev: float = 4.0,
                       k: int = 60):
    """Eigenvalues and right eigenvectors (scaled unknowns) of (lambda A + B) v = 0 nearest
    sigma = i Omega: ARPACK on the shift-invert operator (-B - sigma A)^-1 A (sparse LU),
    nu = 1/(lambda - sigma). The count k grows until the farthest eigenvalue found is at
    least (max_per_rev - 0.8) Omega from sigma, so that every mode with Re >= 0 (indeed
    Re >= -0.8 Omega) and 0 <= Im <= max_per_rev Omega is among them (the dense QZ of the
    same pencil agrees, tests/test_whirl_elastic.py)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    sigma = 1j * omega
    a_sp, b_sp = sp.csc_matrix(system.A), sp.csc_matrix(system.B)
    lu = spla.splu((-b_sp - sigma * a_sp).astype(complex).tocsc())
    n = a_sp.shape[0]
    op = spla.LinearOperator((n, n), matvec=lambda v: lu.solve(a_sp @ v), dtype=complex)
    radius = (max_per_rev - 0.8) * omega
    while True:
        nu, vectors = spla.eigs(op, k=min(k, n - 2), which="LM", tol=1e-12)
        lam = sigma + 1.0 / nu
        if np.max(np.abs(lam - sigma)) >= radius or k >= n - 2:
            return lam, vectors
        k *= 2


def _sparse_dm(matrix):
    """scipy CSC copy of a CasADi DM."""
    import scipy.sparse as sp

    rows, cols = matrix.sparsity().get_triplet()
    return sp.csc_matrix((np.array(matrix.nonzeros()), (rows, cols)), shape=matrix.shape)


#: a numeric blade's Functions per rotor, wing and section model (_whirl_key); the last two
_SHARED_FUNCTIONS: dict = {}


def _whirl_key(model) -> tuple:
    """What the whirl graph is built from besides the blade, airspeed and thrust (inputs):
    mesh, chord, section model, inflow, quadrature, operating constants, pitch-flap."""
    cm, g = model.cm, model.cm.geometry
    op = cm.operating
    chord = tuple(float(g.chord(r / np.cos(g.precone))) for r in cm.quadrature_radii)
    return (g.blades, float(g.radius), float(g.precone), tuple(map(float, g.element_edges)),
            tuple(map(float, g.aero_span)), float(g.reference_chord),
            float(g.twist_reference_r_R), chord, repr(cm.airfoil), cm.inflow_states,
            cm.gauss_points, cm.tip_loss, float(op.omega), float(op.density),
            float(op.sound_speed), op.trim, op.collective, float(model.pitch_flap))


def _shared_functions(model) -> dict:
    """The Functions of a numeric-blade ElasticWhirlModel with the blade (twist,
    compliances, masses, damping: rotornlp.graphs) and the gimbal spring as the last inputs,
    built once per :func:`_whirl_key` (every design of an optimization shares them)."""
    key = _whirl_key(model)
    if key not in _SHARED_FUNCTIONS:
        structure, symbols = structure_symbols(model.cm.geometry.n_elements)
        spring = ca.SX.sym("gimbal_spring")
        functions = model._build_functions(structure, spring, [*symbols, spring])
        functions.pop("pieces")
        while len(_SHARED_FUNCTIONS) >= 2:
            _SHARED_FUNCTIONS.pop(next(iter(_SHARED_FUNCTIONS)))
        _SHARED_FUNCTIONS[key] = functions
    return _SHARED_FUNCTIONS[key]


@dataclass
class ElasticWhirlModel:
    """Elastic gimballed proprotor on wing/pylon modes (module docstring).

    cm: the whirl condition (sea level, airplane-mode rpm, trim='thrust') whose airspeed and
    thrust are CasADi symbols (``speed``, ``thrust``); structure: the blade (numeric
    BladeStructure); blade_mass: distributed + lumped blade mass (kg) for the scales;
    autorotational_inertia: I_A of one blade (kg m^2); data: rotornlp.problem.WhirlFlutter."""

    cm: ConditionModel
    speed: ca.SX
    thrust: ca.SX
    structure: object
    blade_mass: float
    autorotational_inertia: float
    data: object
    aerodynamics: bool = True
    info: dict = field(default_factory=dict)
    #: the design symbol p when the blade (structure, masses, I_A) is a CasADi function of it
    #: (rotornlp.stability.whirl_constraint); every Function then takes p as its last input
    parameters: object = None

    def __post_init__(self):
        d = self.data
        self.omega = float(self.cm.operating.omega)
        self.pitch_flap = float(np.tan(d.delta3))
        self.gimbal_spring = (d.gimbal_frequency_per_rev**2 - 1.0) * \
            self.autorotational_inertia * self.omega**2
        distributed = sum(m[0, 0] * length for m, length in
                          zip(self.structure.masses, self.cm.geometry.element_lengths,
                              strict=True))
        if self.parameters is None:
            distributed = float(distributed)
        self.hub_mass = d.rotor_mass - self.cm.geometry.blades * distributed
        i_d = self.cm.geometry.blades * self.autorotational_inertia / 2
        self.modes = support_modes(d, rotor_mass=d.rotor_mass, rotor_disk_inertia=i_d)
        self._functions = None

    # ---- symbolic pieces ----------------------------------------------------------------
    def _frame(self, dv, dw):
        op = self.cm.operating
        return ca.vertcat(0, 0, op.airspeed) + dv, ca.vertcat(0, 0, op.omega) + dw

    def _collective_pieces(self, z, dv, dw, structure):
        cm = self.cm
        n = cm.layout.n_states
        keep = [i for i in range(n) if i != cm.layout.collective]
        dz = ca.SX.sym("dz0", n - 1)
        dzd = ca.SX.sym("dz0d", n - 1)
        full, full_d = ca.SX.zeros(n, 1), ca.SX.zeros(n, 1)
        full[keep] = dz
        full_d[keep] = dzd
        v_a, w_a = self._frame(dv, dw)
        r = cm.dynamic_residual(z + full, full_d, structure, frame_velocity=v_a,
                                frame_rate=w_a)[keep]
        load = cm.beam.unpack((z + full)[cm.layout.beam])["root_load"]
        r_root = cm.geometry.element_edges[0] * ca.DM(cm.blade_axis())
        force = -load[0:3]
        hub = ca.vertcat(force, -load[3:6] + ca.cross(r_root, force))
        return r, hub, dz, dzd

    def _cyclic_pieces(self, z, dv, dw, inflow1, structure, gimbal_spring):
        cm = self.cm
        cm_g = gimbal_condition(cm)
        struct_g = gimbal_structure(structure)
        z_g, hub_moment = gimbal_state(cm, cm_g, z, structure)
        pinned = cm_g.beam_with_root("pinned_flap", self.pitch_flap)
        n_b, n_z = cm_g.layout.n_beam, cm_g.layout.n_states
        n_q = len(cm_g.quadrature_radii)
        dx, dxd = ca.SX.sym("dx", n_b), ca.SX.sym("dxd", n_b)
        lam = ca.SX.sym("lam", n_q)
        pad = ca.SX.zeros(n_z - n_b, 1)
        z_pert = z_g + ca.vertcat(dx, pad)
        z_rate = ca.vertcat(dxd, pad)
        k = self.pitch_flap
        spring = gimbal_spring * dx[4]  # dx[4]: the gimbal flap rotation theta_2
        moment = ca.vertcat(0, hub_moment[1] + k * z_g[3] - spring, 0)
        v_a, w_a = self._frame(dv, dw)
        r = cm_g.dynamic_residual(z_pert, z_rate, struct_g, root="pinned_flap",
                                  root_point_moment=moment, extra_inflow=lam,
                                  pitch_flap=k, frame_velocity=v_a, frame_rate=w_a)[:n_b]
        _, _, samples = cm_g.aerodynamic_loads(z_pert, struct_g, z_rate, beam=pinned,
                                               extra_inflow=lam, frame_rate=w_a)
        op, g = cm.operating, cm.geometry
        scale = op.density * op.omega**2 * g.radius**3
        lift = ca.vertcat(*[s["f_a"][2] / scale for s in samples])
        r_k = np.array([s["r_R"] for s in samples])
        w_k = np.array([s["point"].weight / g.radius for s in samples])
        tau = inflow1.multiblade_generalized_force(0 * lift, lift, lift, r_k, w_k, g.blades)
        tau_c = tau[inflow1.indices("cos", 1)]
        load = pinned.unpack(z_pert[:n_b])["root_load"]
        hub = ca.vertcat(-load[0:3], -(load[3:6] + moment))
        phi = np.array([[shape_function(n, 1, rk) for n in inflow1.radial_indices(1)]
                        for rk in r_k])
        return r, tau_c, hub, (dx, dxd, lam), phi, (cm_g, struct_g, pinned)

    def _build(self):
        """CasADi Functions of the steady state z, airspeed and thrust: the steady residual and
        every Jacobian of the coupled system. For a numeric blade they come from
        :func:`_shared_functions` (built once per rotor, wing and section model, the blade an
        input) bound to this blade's numbers; for a symbolic one (``parameters``) they are
        built here with the design symbol p an input."""
        if self.parameters is None and is_numeric(self.structure):
            shared = _shared_functions(self)
            values = [*structure_values(self.structure), self.gimbal_spring]

            def bind(fn):
                return lambda *args: fn(*args, *values)

            cm_g = gimbal_condition(self.cm)
            pieces = (cm_g, gimbal_structure(self.structure),
                      cm_g.beam_with_root("pinned_flap", self.pitch_flap))
            bound = {k: bind(shared[k]) for k in ("matrices", "newton", "inflow_damping")}
            self._functions = {**shared, "pieces": pieces, **bound}
            return
        extra = [] if self.parameters is None else [self.parameters]
        self._functions = self._build_functions(self.structure, self.gimbal_spring, extra)

    def _build_functions(self, structure, gimbal_spring, extra) -> dict:
        """The Functions of :meth:`_build` for the blade ``structure`` and gimbal spring (N m
        per rad), numbers or symbols; ``extra``: the symbols among them, inputs after
        (z, airspeed, thrust)."""
        cm = self.cm
        z = ca.SX.sym("z", cm.layout.n_states)
        dv, dw = ca.SX.sym("dv", 3), ca.SX.sym("dw", 3)
        inflow1 = cyclic_inflow(cm)
        r0, hub0, dz, dzd = self._collective_pieces(z, dv, dw, structure)
        rc, tau, hubc, (dx, dxd, lam), phi, pieces = self._cyclic_pieces(
            z, dv, dw, inflow1, structure, gimbal_spring)
        pars = [self.speed, self.thrust] + list(extra)
        zero = [dz, dzd, dx, dxd, lam, dv, dw]
        jac = ca.jacobian
        outs = [jac(r0, dzd), jac(r0, dz), jac(r0, dv), jac(r0, dw), jac(hub0, dz), hub0,
                jac(rc, dxd), jac(rc, dx), jac(rc, lam), jac(rc, dv), jac(rc, dw),
                jac(tau, dxd), jac(tau, dx), jac(tau, lam), jac(tau, dv), jac(tau, dw),
                jac(hubc, dx)]
        names = ["a0", "b0", "gv0", "gw0", "h0", "hub0", "a", "b", "bl", "gv", "gw",
                 "td", "tx", "tl", "tv", "tw", "h"]
        outs = [ca.substitute(o, ca.vertcat(*zero), ca.DM.zeros(ca.vertcat(*zero).numel()))
                for o in outs]
        matrices = ca.Function("whirl_elastic_jacobians", [z] + pars, outs)
        # the trim's Newton Function (a numeric blade only: a symbolic one is never trimmed)
        steady_r = cm.residual(z, structure) if self.parameters is None else None
        newton = None if steady_r is None else ca.Function(
            "whirl_newton", [z] + pars, [steady_r, ca.jacobian(steady_r, z)])
        lambda_f = cm.operating.airspeed / (cm.operating.omega * cm.geometry.radius)
        a_full = ca.vertcat(z[cm.layout.inflow],
                            ca.DM.zeros(inflow1.n_states - cm.layout.n_inflow))
        cos1 = inflow1.indices("cos", 1)
        damping = inflow1.damping_matrix(a_full, lambda_f)[cos1, cos1]
        inflow_d = ca.Function("whirl_inflow_damping", [z] + pars, [damping])
        k1 = inflow1.apparent_mass()[np.ix_(cos1, cos1)]
        return {"matrices": matrices, "names": names, "newton": newton,
                "inflow_damping": inflow_d, "k1": np.array(k1), "phi": phi,
                "pieces": pieces, "n_beam_cyclic": dx.numel(),
                "n_collective": dz.numel(), "n_inflow1": len(cos1)}

    # ---- trim ---------------------------------------------------------------------------
    def trim(self, airspeed, thrust, z0=None, tol=1e-10, max_iter=40):
        """Steady state z (numeric) at airspeed (m/s) with the required thrust (N): Newton on
        the scaled steady residual (exact sparse Jacobian, step halving on the residual
        norm), from z0 or the momentum guess. Raises RuntimeError if it does not converge."""
        import scipy.sparse as sp
        import scipy.sparse.linalg as spla

        if self._functions is None:
            self._build()
        numeric = self.numeric_condition(airspeed, thrust)
        z_scale, r_scale = numeric.scales(self.blade_mass)
        newton = self._functions["newton"]
        x = (numeric.initial_guess(self.structure) if z0 is None else np.asarray(z0)) / z_scale

        def evaluate(xs):
            r, jac = newton(xs * z_scale, airspeed, thrust)
            return np.array(r).ravel() / r_scale, jac

        r, jac = evaluate(x)
        norm = np.linalg.norm(r, np.inf)
        for _ in range(max_iter):
            if norm < tol:
                return x * z_scale
            j = sp.csc_matrix(jac.tocsc() if hasattr(jac, "tocsc") else _sparse_dm(jac))
            j = sp.diags(1 / r_scale) @ j @ sp.diags(z_scale)
            step = spla.spsolve(j.tocsc(), -r)
            alpha = 1.0
            while alpha > 1e-3:
                r_new, jac_new = evaluate(x + alpha * step)
                norm_new = np.linalg.norm(r_new, np.inf)
                if np.isfinite(norm_new) and norm_new < max(norm, tol) * (1 - 1e-4 * alpha) \
                        or norm_new < tol:
                    break
                alpha /= 2
            x, r, jac, norm = x + alpha * step, r_new, jac_new, norm_new
        if norm < tol:
            return x * z_scale
        raise RuntimeError(f"whirl trim at {airspeed / KT:.1f} kt did not converge "
                           f"(residual {norm:.2e})")

    def numeric_condition(self, airspeed, thrust) -> ConditionModel:
        """The whirl condition at a numeric airspeed and thrust (scales, guesses)."""
        op = self.cm.operating
        g = self.cm.geometry
        ct_sigma = thrust / (op.density * np.pi * g.radius**2 * (op.omega * g.radius)**2 *
                             g.solidity)
        new = dataclasses.replace(op, airspeed=float(airspeed), thrust=float(thrust),
                                  ct_sigma=float(ct_sigma))
        return ConditionModel(g, self.cm.airfoil, new, inflow_states=self.cm.inflow_states,
                              gauss_points=self.cm.gauss_points, tip_loss=self.cm.tip_loss)

    # ---- the coupled system -------------------------------------------------------------
    def _wing(self):
        """(Phi (3, n_w) hub translation, R (3, n_w) shaft rotation, M_s, C_s, K_s) of the
        support with the hub mass (the blades' inertia is in the beams). Phi, R numeric; the
        matrices DM, or SX for a symbolic blade (the hub mass and the rotor's disk inertia
        in the stiffness depend on the blade)."""
        h = self.data.hub_ahead_of_ea
        arm = np.array([h, 0.0, 0.0])
        rot = np.column_stack([np.asarray(m.rotation, dtype=float) for m in self.modes])
        phi = np.column_stack([np.asarray(m.translation, dtype=float) +
                               np.cross(np.asarray(m.rotation, dtype=float), arm)
                               for m in self.modes])

        def diagonal(values):
            return ca.diag(ca.vertcat(*values))

        mass = diagonal([m.mass for m in self.modes]) + self.hub_mass * ca.DM(phi.T @ phi)
        damping = diagonal([m.damping for m in self.modes])
        stiffness = diagonal([m.stiffness for m in self.modes])
        return phi, rot, mass, damping, stiffness

    def _steady_load_stiffness(self, force, moment):
        """-d/dq of the generalized forces of the steady hub force and moment (fixed with the
        tilting shaft; shaft frame components ``force``, ``moment``) at q = 0: the rigid
        model's exact kinematics (finite rotation C(eps), pivot h behind the hub). Linear in
        (force, moment)."""
        n_w = len(self.modes)
        q = ca.SX.sym("q", n_w)
        _, rot, *_ = self._wing()
        trans = np.column_stack([np.asarray(m.translation, dtype=float) for m in self.modes])
        eps = ca.DM(rot) @ q
        c_eps = rotation_matrix(eps).T
        hub = ca.DM(trans) @ q + (c_eps - ca.DM.eye(3)) @ ca.DM([self.data.hub_ahead_of_ea,
                                                                  0, 0])
        c_vec = ca.reshape(c_eps, 9, 1)
        jac_c = ca.jacobian(c_vec, q)
        columns = []
        for i in range(n_w):
            d_frame = ca.reshape(jac_c[:, i], 3, 3) @ c_eps.T
            columns.append(ca.vertcat(d_frame[2, 1], d_frame[0, 2], d_frame[1, 0]))
        gen = ca.jacobian(hub, q).T @ (c_eps @ ca.DM(force)) + \
            ca.horzcat(*columns).T @ (c_eps @ ca.DM(moment))
        return -np.array(ca.Function("k_steady", [q], [ca.jacobian(gen, q)])(np.zeros(n_w)))

    def _sizes(self):
        f = self._functions
        n_w = len(self.modes)
        nb, n0, n1 = f["n_beam_cyclic"], f["n_collective"], f["n_inflow1"]
        sizes = [n0, nb, nb, n1, n1, n_w, n_w]
        cuts = np.concatenate([[0], np.cumsum(sizes)])
        return [slice(int(cuts[i]), int(cuts[i + 1])) for i in range(7)]

    def _assemble(self, m, d11, airspeed):
        """(A, B, steady hub load) of the coupled system A s' + B s = 0 (unscaled) from the
        blade Jacobian blocks ``m`` (names of :meth:`_build`) and the m = 1 inflow damping
        d11 at the airspeed (m/s, a number or a symbol): DM, or SX when the blocks are
        symbolic (the same
        assembly for the eigen-analysis and for the eigenvalue gradient of
        rotornlp.stability.whirl_constraint). The steady load is the Q blades' hub force
        and moment (6-vector, shaft frame)."""
        f = self._functions
        mt = ca.mtimes
        omega, blades = self.omega, self.cm.geometry.blades
        phi_l, k1 = ca.DM(f["phi"]), ca.DM(f["k1"])
        phi_w, rot, m_s, c_s, k_s = self._wing()
        n_w = phi_w.shape[1]
        u_q = SKEW_X @ rot  # u = airspeed u_q q + u_qd q_dot (airspeed a number or a symbol)
        u_qd = phi_w
        sl = self._sizes()
        n = sl[-1].stop
        symbolic = isinstance(d11, ca.SX) or any(isinstance(v, ca.SX) for v in m.values())
        empty = ca.SX if symbolic else ca.DM
        a_mat, b_mat = empty(n, n), empty(n, n)
        c0, cc, cs, ia, ib, iq, iqd = sl
        # collective blade
        a_mat[c0, c0] = m["a0"]
        b_mat[c0, c0] = m["b0"]
        b_mat[c0, iq] = airspeed * mt(m["gv0"], ca.DM(P0 @ u_q))
        b_mat[c0, iqd] = mt(m["gv0"], ca.DM(P0 @ u_qd)) + mt(m["gw0"], ca.DM(P0 @ rot))
        # cyclic blades, fixed frame
        for row, own, other, sign, proj, inflow in ((cc, cc, cs, 1.0, PC, ia),
                                                    (cs, cs, cc, -1.0, PS, ib)):
            a_mat[row, own] = m["a"]
            b_mat[row, own] = m["b"]
            b_mat[row, other] = sign * omega * m["a"]
            b_mat[row, inflow] = mt(m["bl"], phi_l)
            b_mat[row, iq] = airspeed * mt(m["gv"], ca.DM(proj @ u_q))
            b_mat[row, iqd] = mt(m["gv"], ca.DM(proj @ u_qd)) + mt(m["gw"], ca.DM(proj @ rot))
        for row, own, other, sign, proj in ((ia, cc, cs, 1.0, PC), (ib, cs, cc, -1.0, PS)):
            a_mat[row, own] = -0.5 * m["td"]
            a_mat[row, row] = k1 / omega
            b_mat[row, own] = -0.5 * m["tx"]
            b_mat[row, other] = -0.5 * sign * omega * m["td"]
            b_mat[row, row] = d11 - 0.5 * mt(m["tl"], phi_l)
            b_mat[row, iq] = -0.5 * airspeed * mt(m["tv"], ca.DM(proj @ u_q))
            b_mat[row, iqd] = -0.5 * (mt(m["tv"], ca.DM(proj @ u_qd)) +
                                      mt(m["tw"], ca.DM(proj @ rot)))
        # wing: q' = q_dot; M q_dot' + C q_dot + K q - Q_hub = 0
        a_mat[iq, iq] = ca.DM.eye(n_w)
        b_mat[iq, iqd] = -ca.DM.eye(n_w)
        a_mat[iqd, iqd] = m_s
        b_mat[iqd, iqd] = c_s
        hub_steady = m["hub0"] * blades
        if "k_thrust" not in f:  # the steady-load stiffness is linear in thrust and torque
            f["k_thrust"] = ca.DM(self._steady_load_stiffness([1.0, 0, 0], [0, 0, 0]))
            f["k_torque"] = ca.DM(self._steady_load_stiffness([0, 0, 0], [1.0, 0, 0]))
        b_mat[iqd, iq] = k_s + hub_steady[2] * f["k_thrust"] + hub_steady[5] * f["k_torque"]
        gen = np.vstack([phi_w, rot]).T  # (n_w, 6): Phi^T dF + R^T dM
        p0, pc, ps = (np.kron(np.eye(2), p.T) for p in (P0, PC, PS))
        b_mat[iqd, c0] = -blades * mt(ca.DM(gen @ p0), m["h0"])
        b_mat[iqd, cc] = -blades / 2 * mt(ca.DM(gen @ pc), m["h"])
        b_mat[iqd, cs] = -blades / 2 * mt(ca.DM(gen @ ps), m["h"])
        return a_mat, b_mat, hub_steady

    def matrices(self, z, airspeed, thrust):
        """(A, B, layout) of the coupled system at the trimmed state z (unscaled, numpy)."""
        if self._functions is None:
            self._build()
        f = self._functions
        m = dict(zip(f["names"], f["matrices"](z, airspeed, thrust), strict=True))
        d11 = f["inflow_damping"](z, airspeed, thrust)
        a_mat, b_mat, hub_steady = self._assemble(m, d11, airspeed)
        hub_steady = np.array(hub_steady).ravel()
        layout = {"slices": dict(zip(["collective", "cyclic_c", "cyclic_s", "inflow_a",
                                      "inflow_b", "q", "q_dot"], self._sizes(), strict=True)),
                  "thrust_N": float(hub_steady[2]), "torque_on_hub_Nm": float(hub_steady[5])}
        return np.array(a_mat.full()), np.array(b_mat.full()), layout

    def pencil(self, z, airspeed, thrust, p=None):
        """(A, B) of the coupled system as CasADi expressions of the steady state z (symbol)
        and, for a symbolic blade, of the design p (default the symbol ``parameters``) at
        the airspeed (m/s) and thrust (N), numbers or symbols: the matrices of
        :meth:`matrices`, for the eigenvalue gradient."""
        if self._functions is None:
            self._build()
        f = self._functions
        extra = [] if self.parameters is None else [self.parameters if p is None else p]
        m = dict(zip(f["names"], f["matrices"](z, airspeed, thrust, *extra), strict=True))
        d11 = f["inflow_damping"](z, airspeed, thrust, *extra)
        a_mat, b_mat, _ = self._assemble(m, d11, airspeed)
        if extra and p is not None:  # the wing's hub mass and disk inertia: in parameters
            a_mat, b_mat = ca.substitute([a_mat, b_mat], [self.parameters], [p])
        return a_mat, b_mat

    def system(self, z, airspeed, thrust) -> LinearSystem:
        """The coupled system, scaled (columns: the conditions' unknown scales, 0.01 per
        wing coordinate; rows: the residual scales, the generalized stiffness x 0.01)."""
        a_mat, b_mat, layout = self.matrices(z, airspeed, thrust)
        sl = layout["slices"]
        numeric = self.numeric_condition(airspeed, thrust)
        z_scale, r_scale = numeric.scales(self.blade_mass)
        keep = np.array([i for i in range(len(z_scale)) if i != numeric.layout.collective])
        cm_g, struct_g, pinned = self._functions["pieces"]
        zg_scale, rg_scale = cm_g.scales(self.blade_mass)
        nb = self._functions["n_beam_cyclic"]
        xg = zg_scale[:nb].copy()
        xg[4] = 1.0
        n_w, n1 = len(self.modes), self._functions["n_inflow1"]
        k_rows = np.array([m_.stiffness for m_ in self.modes]) * 0.01
        scale = np.concatenate([z_scale[keep], xg, xg, np.full(2 * n1, 0.05),
                                np.full(n_w, 0.01), np.full(n_w, 0.01 * self.omega)])
        rows = np.concatenate([r_scale[keep], rg_scale[:nb], rg_scale[:nb], np.full(2 * n1, 1e-3),
                               np.full(n_w, 0.01 * self.omega), k_rows])
        a_s = a_mat * scale[None, :] / rows[:, None]
        b_s = b_mat * scale[None, :] / rows[:, None]
        props = numeric.beam_properties(self.structure, float(z[numeric.layout.collective]))
        props_g = cm_g.beam_properties(struct_g, float(z[numeric.layout.collective]))
        blocks = [("beam", slice(0, numeric.layout.n_beam), (numeric.beam, props)),
                  ("inflow", slice(numeric.layout.n_beam, sl["collective"].stop), None),
                  ("beam", sl["cyclic_c"], (pinned, props_g)),
                  ("beam", sl["cyclic_s"], (pinned, props_g)),
                  ("inflow", slice(sl["inflow_a"].start, sl["inflow_b"].stop), None)]
        return LinearSystem(a_s, b_s, scale, blocks, self.omega, self.cm.geometry.radius,
                            name="whirl_elastic", frame="fixed", rows=rows, info=layout)

    def eigenmodes(self, z, airspeed, thrust, max_per_rev=4.0, named: int | None = None,
                   include_shapes: bool = False):
        """Eigenvalues with |lambda| <= max_per_rev Omega (fixed frame; complex pairs once),
        sorted by frequency. The ``named`` least-stable ones (all if None) carry the name of
        :meth:`name_mode` from their eigenvector (inverse iteration on lambda A + B); the
        others are named None. ``include_shapes``: also "shape", the unit eigenvector of the
        scaled system (for tracking a mode by correlation). Returns (modes, system)."""
        system = self.system(z, airspeed, thrust)
        lam, vectors = sparse_eigenvalues(system, self.omega, max_per_rev)
        keep = (np.abs(lam) <= max_per_rev * self.omega) & \
            (lam.imag >= -1e-9 * np.maximum(1.0, np.abs(lam)))
        lam, vectors = lam[keep], vectors[:, keep]
        out = [{"real": float(v.real), "imag": float(abs(v.imag)),
                "frequency_hz": float(abs(v.imag) / (2 * np.pi)),
                "damping_ratio": float(-v.real / abs(v)) if abs(v) else 0.0, "name": None}
               for v in lam]
        order = sorted(range(len(out)), key=lambda k: -out[k]["real"])
        for k in order[: len(out) if named is None else named]:
            out[k]["name"] = self.name_mode(system, vectors[:, k] * system.scale)
        if include_shapes:
            for k, mode in enumerate(out):
                mode["shape"] = vectors[:, k] / np.linalg.norm(vectors[:, k])
        return sorted(out, key=lambda m_: m_["imag"]), system

    def name_mode(self, system, vector) -> str:
        """Name of a mode from its (unscaled) eigenvector: the larger kinetic-energy share of
        the wing modes (M_j |q_j|^2, M_j the support with the whole rotor moving with the hub,
        as in support_modes) and of the blades' motion relative to the shaft (sum over the
        elements of m_i L_i |u_bar_i|^2, times Q for the collective and Q/2 for each cyclic
        coordinate; the gimbal tilt counts as blade motion): 'wing beam / chord / torsion' or
        'blade flap / lag / torsion (collective | cyclic)'."""
        sl = system.info["slices"]
        q = np.abs(vector[sl["q"]]) ** 2
        wing = q * np.array([m_.stiffness / (2 * np.pi * f)**2 for m_, f in
                             zip(self.modes, [mm.frequency_hz for mm in self.data.modes],
                                 strict=True)])
        masses = np.array([float(m_[0, 0]) for m_ in self.structure.masses])
        lengths = self.cm.geometry.element_lengths
        blades = self.cm.geometry.blades
        blade = {}
        for kind, s_, extra in system.blocks:
            if kind != "beam":
                continue
            u = np.array(extra[0].unpack(ca.DM(np.abs(vector[s_])))["u"])
            u_bar = 0.5 * (u[:, 1:] + u[:, :-1])[:, -len(masses):]
            factor = blades if s_.start == 0 else blades / 2
            blade[s_.start] = factor * float(np.sum(masses * lengths * np.sum(u_bar**2, 0)))
        if np.max(wing) >= sum(blade.values()):
            return "wing " + self.modes[int(np.argmax(wing))].name.removeprefix("wing_")
        kind = classify(system, vector)
        coordinate = "collective" if max(blade, key=blade.get) == 0 else "cyclic"
        return f"blade {kind} ({coordinate})"


# ---------------------------------------------------------------------------------------------
def elastic_whirl_model(problem, blade_props, data=None, aerodynamics: bool = True,
                        stiffness_scale: float = 1.0, gauss_points: int | None = None,
                        blade_damping: float | None = None,
                        parameters=None) -> ElasticWhirlModel:
    """ElasticWhirlModel of the problem's rotor with the design's blade (blade_props of
    rotornlp.blade.BladeModel.properties) on the wing/pylon of ``data`` (default: the
    problem's whirl_flutter block), ICAO atmosphere at its altitude, its rpm.

    stiffness_scale: the blade's compliances divided by it (the stiff-blade limit test).
    aerodynamics=False: density 1e-9 of the standard one and a fixed collective (the
    structural frequencies; the loads are ~1e-9 of the real ones). blade_damping: the
    stiffness-proportional structural damping mu (s) of the blade (BladeStructure.damping,
    constraints.stability.structural_damping where rotornlp has it); None keeps the
    design's. parameters: the design symbol p of a symbolic blade_props (CasADi functions
    of p; the model's Functions then take p, for the eigenvalue gradient of
    rotornlp.stability.whirl_constraint)."""
    from rotornlp.aero.atmosphere import standard_atmosphere
    from rotornlp.model import GAUSS_POINTS, rotor_airfoil, rotor_geometry
    from rotornlp.rotor import BladeStructure

    data = data if data is not None else problem.whirl_flutter
    if data is None:
        raise ValueError("the problem has no whirl_flutter block")
    atm = standard_atmosphere(data.altitude)
    speed, thrust = ca.SX.sym("airspeed"), ca.SX.sym("thrust")
    operating = Operating(
        name="whirl", omega=data.rpm * 2 * np.pi / 60, airspeed=speed,
        density=atm.density if aerodynamics else 1e-9 * atm.density,
        sound_speed=atm.speed_of_sound, trim="thrust" if aerodynamics else "collective",
        thrust=thrust, collective=None if aerodynamics else 0.3)
    # the steady state's own section aerodynamics (airfoil.model and its data) and tip loss
    cm = ConditionModel(rotor_geometry(problem), rotor_airfoil(problem), operating,
                        inflow_states=problem.inflow.radial_states,
                        gauss_points=gauss_points or GAUSS_POINTS,
                        tip_loss=problem.inflow.tip_loss)
    s = blade_props.structure
    changes = {"compliances": [c / stiffness_scale for c in s.compliances]} if parameters \
        is not None else {"twist": np.asarray(ca.DM(s.twist)).ravel(),
                          "compliances": [ca.DM(c) / stiffness_scale for c in s.compliances],
                          "masses": [ca.DM(m) for m in s.masses]}
    if blade_damping is not None:
        if "damping" not in {f.name for f in dataclasses.fields(BladeStructure)}:
            raise NotImplementedError("this rotornlp has no blade structural damping "
                                      "(BladeStructure.damping)")
        changes["damping"] = float(blade_damping)
    structure = dataclasses.replace(s, **changes)
    number = float if parameters is None else (lambda x: x)
    return ElasticWhirlModel(cm, speed, thrust, structure, number(blade_props.blade_mass),
                             number(blade_props.autorotational_inertia), data,
                             aerodynamics=aerodynamics, parameters=parameters)


@dataclass
class FlutterResult:
    """Flutter speed (kt, None if stable over the sweep), its critical mode, the sweep
    [(V_kt, max real part, name of that mode)] and the modes at the flutter speed."""

    flutter_speed_kt: float | None
    critical_mode: str | None
    sweep: list
    modes_at_flutter: list = field(default_factory=list)
    #: the first swept airspeed (kt) at which the rotor cannot be trimmed to the scheduled
    #: thrust (the sweep ends there; None: trimmed over the whole sweep)
    trim_limit_kt: float | None = None


def growth(model: ElasticWhirlModel, airspeed_kt, thrust_of_airspeed, z0=None,
           max_per_rev=4.0):
    """At airspeed_kt with the scheduled thrust: {criterion: (max real part, that mode)} for
    'any' (every mode) and 'wing' (the modes named after a wing mode), the modes, and the
    trimmed z."""
    v = airspeed_kt * KT
    thrust = thrust_of_airspeed(v)
    z = model.trim(v, thrust, z0)
    mode_list, _ = model.eigenmodes(z, v, thrust, max_per_rev, named=None)
    out = {}
    for criterion, subset in (("any", mode_list),
                              ("wing", [m_ for m_ in mode_list if m_["name"].startswith("wing")])):
        worst = max(subset, key=lambda m_: m_["real"]) if subset else \
            {"real": -np.inf, "name": None}
        out[criterion] = (worst["real"], worst)
    return out, mode_list, z


def flutter_speed(model: ElasticWhirlModel, thrust_of_airspeed, v_min_kt=100.0,
                  v_max_kt=600.0, step_kt=20.0, tol_kt=0.5, criteria=("any", "wing"),
                  z_start=None):
    """Lowest airspeed (kt) where an eigenvalue crosses into Re > 0: the search of
    rotornlp.stability.whirl.flutter_speed (sweep, then bisection), the trim warm-started
    along the sweep. Two criteria: 'any' mode (the stability boundary), and 'wing' -- the
    modes named after a wing mode (whirl flutter proper; a rotor-alone blade instability,
    e.g. the regressive lag mode without structural damping, is the 'any' boundary).
    Returns {criterion: FlutterResult}; the sweep rows are (V_kt, growth, mode name).
    z_start: the first trim's starting point (e.g. a converged state of another condition,
    same layout); default the momentum guess. A swept speed at which the trim does not
    converge (the rotor cannot produce the scheduled thrust) ends the sweep there: the
    results' ``trim_limit_kt`` (an error at the first speed)."""
    speeds = np.arange(v_min_kt, v_max_kt + 1e-9, step_kt)
    sweeps = {c: [] for c in criteria}
    results, states = {}, {}
    z = None if z_start is None else np.asarray(z_start, dtype=float)
    trim_limit = None
    for k, v in enumerate(speeds):
        try:
            values, mode_list, z = growth(model, v, thrust_of_airspeed, z)
        except RuntimeError:  # no trim at this speed (e.g. drag rise): the sweep ends here
            if k == 0:
                raise
            trim_limit = float(v)
            break
        states[float(v)] = z
        for c in criteria:
            if c in results:
                continue
            g, worst = values[c]
            sweeps[c].append((float(v), float(g), worst["name"]))
            if g <= 0:
                continue
            if k == 0:
                results[c] = FlutterResult(float(v), worst["name"], sweeps[c], mode_list)
                continue
            lo, hi, z_lo, last = speeds[k - 1], v, states[float(speeds[k - 1])], \
                (worst, mode_list)
            while hi - lo > tol_kt:
                mid = 0.5 * (lo + hi)
                v_mid, l_mid, z_mid = growth(model, mid, thrust_of_airspeed, z_lo)
                if v_mid[c][0] > 0:
                    hi, last = mid, (v_mid[c][1], l_mid)
                else:
                    lo, z_lo = mid, z_mid
            results[c] = FlutterResult(float(0.5 * (lo + hi)), last[0]["name"], sweeps[c],
                                       last[1])
        if len(results) == len(criteria):
            break
    for c in criteria:
        results.setdefault(c, FlutterResult(None, None, sweeps[c]))
        results[c].trim_limit_kt = trim_limit
    return results


def thrust_of_airspeed(problem, analysis, density):
    """The required-thrust law of rotornlp.stability.whirl_flutter_check: the fastest axial
    condition's trimmed thrust scaled with dynamic pressure."""
    from rotornlp.stability.whirl import thrust_schedule

    fast = max(problem.conditions, key=lambda c: c.airspeed)
    thrust = analysis.conditions[fast.name].outputs["thrust_N"]
    return thrust_schedule(thrust, fast.density, fast.airspeed, density)


def start_state(problem, analysis):
    """The fastest axial condition's converged state: the first whirl trim starts there (the
    momentum guess fails for some optimized twists)."""
    fast = max(problem.conditions, key=lambda c: c.airspeed)
    return np.asarray(analysis.conditions[fast.name].z, dtype=float)


def elastic_whirl_flutter_check(problem, blade_props, analysis, data=None,
                                stiffness_scale: float = 1.0, v_min_kt=None, step_kt=None,
                                tol_kt=None) -> dict:
    """The post-check entry of the elastic model (rotornlp.stability.stability_check's
    ``whirl_flutter_elastic``): the stability boundary (any mode) and the whirl-flutter
    speed (wing modes), critical modes, sweeps, requirement met (on the boundary: honest,
    whatever mode limits it). Sweep settings default to the whirl_flutter block's."""
    data = data if data is not None else problem.whirl_flutter
    if data is None:
        return {"flutter_speed_kt": None, "requirement_kt": None, "stable": True,
                "note": "no whirl_flutter block in the problem: whirl flutter not checked"}
    model = elastic_whirl_model(problem, blade_props, data, stiffness_scale=stiffness_scale)
    schedule = thrust_of_airspeed(problem, analysis, float(model.cm.operating.density))
    results = flutter_speed(model, schedule, v_min_kt=v_min_kt or data.sweep_min_kt,
                            v_max_kt=data.sweep_max_kt, step_kt=step_kt or data.sweep_step_kt,
                            tol_kt=tol_kt or data.sweep_tolerance_kt,
                            z_start=start_state(problem, analysis))
    speed = results["any"].flutter_speed_kt
    whirl = results["wing"].flutter_speed_kt
    trim_limit = results["any"].trim_limit_kt
    # stable: no boundary below the requirement, and (without a boundary) trimmed up to it
    stable = (speed >= data.requirement_kt if speed is not None else
              trim_limit is None or trim_limit > data.requirement_kt)
    return {
        "flutter_speed_kt": speed, "critical_mode": results["any"].critical_mode,
        "whirl_flutter_speed_kt": whirl, "whirl_critical_mode": results["wing"].critical_mode,
        "requirement_kt": data.requirement_kt, "trim_limit_kt": trim_limit,
        "stable": bool(stable),
        "sweep": [{"airspeed_kt": v, "max_real_part": g, "mode": name}
                  for v, g, name in results["any"].sweep],
        "sweep_wing_modes": [{"airspeed_kt": v, "max_real_part": g, "mode": name}
                             for v, g, name in results["wing"].sweep],
        "model": "elastic blades (intrinsic beam, eq. 12 loads, Peters-He m = 0, 1) on 3 wing "
                 "modes (rotornlp.stability.whirl_elastic)",
    }


def rigid_critical_mode(model, flutter_speed_kt, thrust_of_airspeed, above_kt=0.5) -> str:
    """Name of the least-stable mode of the rigid-blade model (rotornlp.stability.whirl) just
    above its flutter speed: the larger kinetic-energy share of the wing modes (generalized
    mass with the rotor, as in :meth:`ElasticWhirlModel.name_mode`) and of the gimbal tilt
    (I_d |beta|^2): 'wing beam / chord / torsion' or 'gimbal'."""
    v = (flutter_speed_kt + above_kt) * KT
    state = model.state_matrix(v, thrust_of_airspeed(v))
    lam, vecs = np.linalg.eig(state)
    k = int(np.argmax(lam.real))
    q = np.abs(vecs[: model.n_dof, k]) ** 2
    mass, *_ = model.structural_matrices()
    energy = np.diag(mass) * q
    ng = model.n_gimbal
    gimbal = float(np.sum(energy[:ng]))
    j = int(np.argmax(energy[ng:]))
    return "gimbal" if gimbal > energy[ng + j] else \
        "wing " + model.modes[j].name.removeprefix("wing_")
