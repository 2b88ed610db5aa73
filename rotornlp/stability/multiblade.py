"""Multiblade coordinates of the isolated rotor (paper eqs. 21-23): the cyclic system.

Blade q of Q evenly spaced identical blades (azimuth psi_q) moves as (paper eq. 21)

    dx_q = dx_0 + dx_c cos(psi_q) + dx_s sin(psi_q)      (no differential mode for odd Q)

and the inflow is lambda(r, psi) = sum phi_n^0 a_n^0 + sum phi_n^1 (a_n^1 cos psi + b_n^1 sin
psi). In axial flow the rotor is axisymmetric, so collective and cyclic coordinates decouple;
the collective system is :func:`rotornlp.stability.linearize.collective_system`.

Rotating-frame form (the paper's, psi_q = 2 pi q/Q constant): each blade's linearized equations
A_b dx_q' + B_b dx_q + B_lambda lambda_q = 0 (cantilever-> pinned-at-gimbal blade, see
linearize), projected on cos psi_q and sin psi_q, give two copies of the blade equations,
forced by the m = 1 inflow at the quadrature points, Phi1 a^1 and Phi1 b^1
(Phi1[k, n] = phi_n^1(r_k)). The m = 1 Peters-He rows in the rotating frame
(rotornlp.aero.inflow) are

    K/Omega a^1_dot + D a^1 - K b^1 = 1/2 tau^1c,   K/Omega b^1_dot + D b^1 + K a^1 = 1/2 tau^1s

with tau^1c_n = (Q/(2 pi)) int Lbar_c phi_n^1 dr (PetersHe.multiblade_generalized_force),
Lbar_c the cos coefficient of the blades' lift per span (linearized: J_x dx_c + J_xdot dx_c' +
J_lambda Phi1 a^1). The state is [dx_c, dx_s, a^1, b^1].

Fixed-frame form (psi_q = Omega t + 2 pi q/Q): the cyclic coordinates are then the
non-rotating ones; dx_q' = (dx_c' + Omega dx_s) cos psi_q + (dx_s' - Omega dx_c) sin psi_q adds
+-Omega A_b couplings, and the inflow states are the fixed-frame ones (no -K/+K coupling).
Both forms describe the same motion: the fixed-frame eigenvalues are the rotating-frame ones
shifted by +-i Omega (tested).
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from rotornlp.aero.inflow import shape_function
from rotornlp.blade import BladeStructure
from rotornlp.graphs import (
    cache_key,
    cache_of,
    is_numeric,
    operating_values,
    structure_symbols,
    structure_values,
    symbolic_condition,
)
from rotornlp.rotor import ConditionModel
from rotornlp.stability.linearize import (
    LinearSystem,
    cyclic_inflow,
    evaluate_at,
    gimbal_condition,
    gimbal_state,
    gimbal_structure,
)


def _blade_residuals(cm: ConditionModel, z, structure: BladeStructure, inflow1, damping=None):
    """The pinned (gimbal) blade about the mapped steady state as functions of the perturbation
    (dx, dx_dot, extra inflow at the quadrature points): beam rows and the cos m = 1
    generalized force. Returns (r_beam, tau_c, (dx, dxd, lam), phi, pieces); the perturbation
    symbols are SX, z and structure numeric or symbolic. damping: a symbol (or value) for the
    structural damping coefficient of the perturbation equations instead of the structure's
    (the steady state does not depend on it)."""
    cm_g = gimbal_condition(cm)
    struct_g = gimbal_structure(structure)
    struct_dyn = struct_g if damping is None else dataclasses.replace(struct_g, damping=damping)
    z_g, hub_moment = gimbal_state(cm, cm_g, z, structure)
    pinned = cm_g.beam_with_root("pinned_flap")
    n_b = cm_g.layout.n_beam
    n_z = cm_g.layout.n_states
    n_q = len(cm_g.quadrature_radii)
    dx = ca.SX.sym("dx", n_b)
    dxd = ca.SX.sym("dxd", n_b)
    lam = ca.SX.sym("lam", n_q)
    pad = ca.SX.zeros(n_z - n_b, 1)
    z_pert = z_g + ca.vertcat(dx, pad)
    z_rate = ca.vertcat(dxd, pad)
    moment = ca.vertcat(0, hub_moment[1], 0)
    r = cm_g.dynamic_residual(z_pert, z_rate, struct_dyn, root="pinned_flap",
                              root_point_moment=moment, extra_inflow=lam)
    r_beam = r[:n_b]
    _, _, samples = cm_g.aerodynamic_loads(z_pert, struct_g, z_rate, beam=pinned,
                                           extra_inflow=lam)
    op, g = cm.operating, cm.geometry
    scale = op.density * op.omega**2 * g.radius**3
    lift = ca.vertcat(*[s["f_a"][2] / scale for s in samples])
    r_k = np.array([s["r_R"] for s in samples])
    w_k = np.array([s["point"].weight / g.radius for s in samples])
    tau = inflow1.multiblade_generalized_force(0 * lift, lift, lift, r_k, w_k, g.blades)
    tau_c = tau[inflow1.indices("cos", 1)]
    return r_beam, tau_c, (dx, dxd, lam), _cyclic_shapes(inflow1, r_k), \
        (cm_g, struct_g, z_g, pinned)


def _cyclic_shapes(inflow1, r_k) -> np.ndarray:
    """Phi (n_points, n_m1): the m = 1 shape functions phi_n^1 at the quadrature points r_k
    (r/R), the extra inflow of the points per cyclic inflow state."""
    return np.array([[shape_function(n, 1, rk) for n in inflow1.radial_indices(1)]
                     for rk in r_k])


def cyclic_function(cm, inflow1) -> ca.Function:
    """(z, twist, C, M, mu, operating, perturbation) -> the six blade blocks of the cyclic
    system at the perturbation (zero: the linearization; _blade_residuals on the symbolic
    state, structure and operating point)."""
    key = cache_key(cm, "cyclic", tuple(inflow1.radial_counts.items()))
    cache = cache_of(cm)
    if key not in cache:
        symbolic, operating = symbolic_condition(cm)
        structure, symbols = structure_symbols(cm.geometry.n_elements)
        z = ca.SX.sym("z", cm.layout.n_states)
        r_beam, tau_c, (dx, dxd, lam), _, _ = _blade_residuals(symbolic, z, structure, inflow1)
        exprs = [ca.jacobian(r_beam, dxd), ca.jacobian(r_beam, dx), ca.jacobian(r_beam, lam),
                 ca.jacobian(tau_c, dxd), ca.jacobian(tau_c, dx), ca.jacobian(tau_c, lam)]
        # the perturbation stays an input (evaluated at zero): cheaper than substituting
        cache[key] = ca.Function("cyclic_blocks_cached",
                                 [z, *symbols, operating, ca.vertcat(dx, dxd, lam)], exprs)
    return cache[key]


def cyclic_blocks(cm, z, structure: BladeStructure, inflow1, dampings) -> list:
    """[six blade blocks] of the cyclic system at the numeric z, one list per damping value
    (None: the structure's own)."""
    fn = cyclic_function(cm, inflow1)
    operating = operating_values(cm)
    zero = ca.DM.zeros(fn.size1_in(fn.n_in() - 1))
    return [list(fn(ca.DM(z), *structure_values(structure, mu), operating, zero))
            for mu in dampings]


def _blade_jacobians(cm: ConditionModel, z, structure: BladeStructure, inflow1, dampings=None):
    """Jacobians of :func:`_blade_residuals` with respect to the beam state, its rate and the
    extra inflow, at zero perturbation. dampings: a sequence of damping coefficients mu (s)
    (numeric z): a list of Jacobian sets, one per value, from one graph with mu a symbol."""
    if is_numeric(structure, z):  # the Function built once per mesh (rotornlp.graphs)
        blocks = cyclic_blocks(cm, z, structure, inflow1, dampings or [None])
        phi, pieces = _numeric_pieces(cm, z, structure, inflow1)
        return (blocks if dampings is not None else blocks[0]), phi, pieces
    mu = None if dampings is None else ca.SX.sym("mu")
    r_beam, tau_c, (dx, dxd, lam), phi, pieces = _blade_residuals(cm, z, structure, inflow1,
                                                                  damping=mu)
    exprs = [ca.jacobian(r_beam, dxd), ca.jacobian(r_beam, dx), ca.jacobian(r_beam, lam),
             ca.jacobian(tau_c, dxd), ca.jacobian(tau_c, dx), ca.jacobian(tau_c, lam)]
    zero = [ca.DM.zeros(dx.numel()), ca.DM.zeros(dxd.numel()), ca.DM.zeros(lam.numel())]
    if mu is None:
        return evaluate_at(exprs, [dx, dxd, lam], zero), phi, pieces
    jacobians = ca.Function("cyclic_blade_jacobians", [dx, dxd, lam, mu], exprs)
    return [list(jacobians(*zero, float(value))) for value in dampings], phi, pieces


def _numeric_pieces(cm: ConditionModel, z, structure: BladeStructure, inflow1):
    """(phi, pieces) of :func:`_blade_residuals` for a numeric state, without its graph."""
    cm_g = gimbal_condition(cm)
    z_g, _ = gimbal_state(cm, cm_g, ca.DM(z), structure)
    pinned = cm_g.beam_with_root("pinned_flap")
    phi = _cyclic_shapes(inflow1, cm_g.quadrature_radii)
    return phi, (cm_g, gimbal_structure(structure), z_g, pinned)


def _inflow_blocks(cm: ConditionModel, z, inflow1):
    """(K1, D_cc, D_cs, D_sc, D_ss) of the m = 1 Peters-He rows about the steady m = 0
    inflow of ``z`` (numeric -> DM, symbolic -> SX)."""
    op, g = cm.operating, cm.geometry
    cos1, sin1 = inflow1.indices("cos", 1), inflow1.indices("sin", 1)
    a_full = ca.vertcat(z[cm.layout.inflow], ca.DM.zeros(inflow1.n_states - cm.layout.n_inflow))
    lambda_f = op.airspeed / (op.omega * g.radius)
    damping = inflow1.damping_matrix(a_full, lambda_f)
    damping = ca.DM(damping) if isinstance(damping, np.ndarray) else damping
    k1 = ca.DM(inflow1.apparent_mass()[np.ix_(cos1, cos1)])
    return (k1, damping[cos1, cos1], damping[cos1, sin1], damping[sin1, cos1],
            damping[sin1, sin1])


def cyclic_matrices(cm: ConditionModel, z, structure: BladeStructure, frame: str = "rotating",
                    radial_states_m1: int | None = None, dampings=None):
    """(A, B, info) of the cyclic system, unscaled, state [dx_c, dx_s, a^1, b^1] (module
    docstring). Numeric z/structure -> DM; symbolic -> SX. info: the gimbal model pieces.
    dampings: a sequence of damping coefficients mu (s) with a numeric z: a list of
    (A, B, info), one per value, from one graph (:func:`_blade_jacobians`)."""
    if frame not in ("rotating", "fixed"):
        raise ValueError("frame must be 'rotating' or 'fixed'")
    inflow1 = cyclic_inflow(cm, radial_states_m1)
    blocks, phi, pieces = _blade_jacobians(cm, z, structure, inflow1, dampings)
    inflow_blocks = _inflow_blocks(cm, z, inflow1)
    if dampings is None:
        return _assemble_cyclic(cm, blocks, phi, pieces, inflow_blocks, inflow1, frame)
    return [_assemble_cyclic(cm, b, phi, pieces, inflow_blocks, inflow1, frame)
            for b in blocks]


def _assemble_cyclic(cm: ConditionModel, blade_blocks, phi, pieces, inflow_blocks, inflow1,
                     frame: str):
    """(A, B, info) of the cyclic system from the blade Jacobians and the m = 1 inflow blocks
    (:func:`cyclic_matrices`)."""
    a_bb, b_bb, b_bl, t_d, t_x, t_l = blade_blocks
    omega = cm.operating.omega
    phi = ca.DM(phi)
    k1, d_cc, d_cs, d_sc, d_ss = inflow_blocks
    n_b, n1 = a_bb.shape[0], k1.shape[0]
    zb = ca.DM.zeros(n_b, n_b)
    zbi = ca.DM.zeros(n_b, n1)
    zib = ca.DM.zeros(n1, n_b)
    zii = ca.DM.zeros(n1, n1)
    b_lphi = ca.mtimes(b_bl, phi)
    t_lphi = ca.mtimes(t_l, phi)
    a_mat = ca.blockcat([
        [a_bb, zb, zbi, zbi],
        [zb, a_bb, zbi, zbi],
        [-0.5 * t_d, zib, k1 / omega, zii],
        [zib, -0.5 * t_d, zii, k1 / omega],
    ])
    if frame == "rotating":
        b_mat = ca.blockcat([
            [b_bb, zb, b_lphi, zbi],
            [zb, b_bb, zbi, b_lphi],
            [-0.5 * t_x, zib, d_cc - 0.5 * t_lphi, d_cs],
            [zib, -0.5 * t_x, d_sc, d_ss - 0.5 * t_lphi],
        ])
    else:
        b_mat = ca.blockcat([
            [b_bb, omega * a_bb, b_lphi, zbi],
            [-omega * a_bb, b_bb, zbi, b_lphi],
            [-0.5 * t_x, -0.5 * omega * t_d, d_cc - 0.5 * t_lphi, zii],
            [0.5 * omega * t_d, -0.5 * t_x, zii, d_ss - 0.5 * t_lphi],
        ])
    return a_mat, b_mat, {"pieces": pieces, "inflow": inflow1, "n_beam": n_b, "n_inflow": n1}


def cyclic_system(cm: ConditionModel, z, structure: BladeStructure, blade_mass: float,
                  frame: str = "rotating", radial_states_m1: int | None = None,
                  dampings=None):
    """Cyclic perturbation system (scaled) of a converged condition state ``z`` (numeric).
    dampings: a sequence of damping coefficients mu (s): a list of systems, one per value,
    from one graph (:func:`cyclic_matrices`)."""
    if dampings is None:
        pencils = [cyclic_matrices(cm, ca.DM(z), structure, frame, radial_states_m1)]
        structures = [structure]
    else:
        pencils = cyclic_matrices(cm, ca.DM(z), structure, frame, radial_states_m1, dampings)
        structures = [dataclasses.replace(structure, damping=float(v)) for v in dampings]
    hub_moment = None
    systems = []
    for (a_mat, b_mat, info), struct in zip(pencils, structures, strict=True):
        a_mat, b_mat = np.array(a_mat), np.array(b_mat)
        cm_g, _, z_g, pinned = info["pieces"]
        struct_g = gimbal_structure(struct)
        n_b, n1 = info["n_beam"], info["n_inflow"]
        z_scale, r_scale = cm_g.scales(blade_mass)
        x_scale = z_scale[:n_b].copy()
        x_scale[4] = 1.0  # the gimbal flap rotation (rad) replaces the root flap moment
        r_beam = r_scale[:n_b]
        scale = np.concatenate([x_scale, x_scale, np.full(2 * n1, 0.05)])
        rows = np.concatenate([r_beam, r_beam, np.full(2 * n1, 1e-3)])
        a_mat = a_mat * scale[None, :] / rows[:, None]
        b_mat = b_mat * scale[None, :] / rows[:, None]
        props = cm_g.beam_properties(struct_g, float(z[cm.layout.collective]))
        blocks = [("beam", slice(0, n_b), (pinned, props)),
                  ("beam", slice(n_b, 2 * n_b), (pinned, props)),
                  ("inflow", slice(2 * n_b, 2 * n_b + 2 * n1), None)]
        if hub_moment is None:
            hub_moment = float(np.array(ca.DM(
                gimbal_state(cm, cm_g, ca.DM(z), structure)[1]))[1, 0])
        systems.append(LinearSystem(a_mat, b_mat, scale, blocks, cm.operating.omega,
                                    cm.geometry.radius, name="cyclic", frame=frame, rows=rows,
                                    info={"hub_moment_a2_Nm": hub_moment}))
    return systems[0] if dampings is None else systems


def _complex_scale(lam, vector):
    """(lam * v) as (real, imag) for lam = (lr, li), v = (vr, vi)."""
    (lr, li), (vr, vi) = lam, vector
    return lr * vr - li * vi, lr * vi + li * vr


def cyclic_bilinear(cm: ConditionModel, z, structure: BladeStructure, lam, v, w,
                    frame: str = "rotating", radial_states_m1: int | None = None):
    """w^H (lam A + B) v of the cyclic pencil of :func:`cyclic_matrices` (unscaled), computed
    without forming A and B: the blade rows are directional derivatives of the pinned-blade
    residual and of the cos m = 1 generalized force (forward AD), the inflow rows the K1 and
    D blocks. With v = [v_c, v_s, v_a, v_b] (rotating frame)

        (lam A + B) v = [ J_r(v_c, lam v_c, Phi v_a);  J_r(v_s, lam v_s, Phi v_b);
                          -1/2 J_t(v_c, lam v_c, Phi v_a) + (lam K1/Omega + D_cc) v_a + D_cs v_b;
                          -1/2 J_t(v_s, lam v_s, Phi v_b) + D_sc v_a + (lam K1/Omega + D_ss) v_b ]

    J_r(dx, dx_dot, dlambda), J_t(...) the derivatives of the beam rows and of tau^1c in that
    direction; the fixed frame adds +Omega v_s / -Omega v_c to the rates and drops D_cs, D_sc
    (the +-Omega A and +-Omega t_d couplings of cyclic_matrices). lam = (real, imag), v and w
    = (real, imag) vectors; z and structure numeric or CasADi symbols. Returns the 2-vector
    [Re, Im] (DM or SX). Cheap enough to be differentiated with respect to z and the design
    (rotornlp.stability.constraint), where the explicit matrices are not."""
    if frame not in ("rotating", "fixed"):
        raise ValueError("frame must be 'rotating' or 'fixed'")
    inflow1 = cyclic_inflow(cm, radial_states_m1)
    r_beam, tau_c, (dx, dxd, lam_q), phi, _ = _blade_residuals(cm, z, structure, inflow1)
    k1, d_cc, d_cs, d_sc, d_ss = _inflow_blocks(cm, z, inflow1)
    omega = cm.operating.omega
    n_b, n1 = dx.numel(), k1.shape[0]
    phi = ca.DM(phi)

    def split(vector):
        re, im = (ca.vertcat(part) if isinstance(part, (ca.SX, ca.MX)) else
                  ca.DM(np.asarray(part, dtype=float)) for part in vector)
        cuts = [0, n_b, 2 * n_b, 2 * n_b + n1, 2 * n_b + 2 * n1]
        return [(re[cuts[i]:cuts[i + 1]], im[cuts[i]:cuts[i + 1]]) for i in range(4)]

    vc, vs, va, vb = split(v)
    wc, ws, wa, wb = split(w)
    rate_c, rate_s = _complex_scale(lam, vc), _complex_scale(lam, vs)
    if frame == "fixed":
        rate_c = (rate_c[0] + omega * vs[0], rate_c[1] + omega * vs[1])
        rate_s = (rate_s[0] - omega * vc[0], rate_s[1] - omega * vc[1])
    perturbation = ca.vertcat(dx, dxd, lam_q)
    zero = ca.DM.zeros(perturbation.numel())

    def directional(expr, disp, rate, inflow):
        dirs = ca.horzcat(ca.vertcat(disp[0], rate[0], phi @ inflow[0]),
                          ca.vertcat(disp[1], rate[1], phi @ inflow[1]))
        return ca.jtimes(expr, perturbation, dirs)

    y_c = directional(r_beam, vc, rate_c, va)
    y_s = directional(r_beam, vs, rate_s, vb)
    t_c = directional(tau_c, vc, rate_c, va)
    t_s = directional(tau_c, vs, rate_s, vb)
    lva, lvb = _complex_scale(lam, va), _complex_scale(lam, vb)
    y_a = [-0.5 * t_c[:, k] + k1 @ lva[k] / omega + d_cc @ va[k] for k in (0, 1)]
    y_b = [-0.5 * t_s[:, k] + k1 @ lvb[k] / omega + d_ss @ vb[k] for k in (0, 1)]
    if frame == "rotating":
        y_a = [y_a[k] + d_cs @ vb[k] for k in (0, 1)]
        y_b = [y_b[k] + d_sc @ va[k] for k in (0, 1)]
    real = imag = 0
    for (wr, wi), yr, yi in ((wc, y_c[:, 0], y_c[:, 1]), (ws, y_s[:, 0], y_s[:, 1]),
                             (wa, y_a[0], y_a[1]), (wb, y_b[0], y_b[1])):
        real = real + ca.dot(wr, yr) + ca.dot(wi, yi)
        imag = imag + ca.dot(wr, yi) - ca.dot(wi, yr)
    return evaluate_at([ca.vertcat(real, imag)], [perturbation], [zero])[0]


def benchmark_gradient() -> dict:
    """Design gradient of the least-damped hover cyclic eigenvalue of the XV-15 ply-only
    baseline: explicit symbolic pencils (linearize.eigenvalue_sensitivity: cyclic_matrices on
    a symbolic state and design, Jacobians of w^H (lam A + B) v) against the bilinear form
    (EigenvalueGradient: directional derivatives, reverse AD), first call (with its Function
    build) and a second call (evaluation only), and the agreement of the two gradients."""
    import time
    from pathlib import Path

    from rotornlp.analysis import solve_analysis
    from rotornlp.blade import baseline_design, design_with_free, free_vector
    from rotornlp.model import RotorModel
    from rotornlp.problem import load_problem
    from rotornlp.stability.linearize import EigenvalueGradient, eigenvalue_sensitivity, modes

    problem = load_problem(Path(__file__).resolve().parents[2] / "problems" / "xv15.yaml",
                           ["design.study=ply"])
    model = RotorModel(problem)
    base = baseline_design(problem)
    analysis = solve_analysis(problem, base, model)
    props = model.blade.properties(base)
    cm = model.conditions["hover"]
    z = analysis.conditions["hover"].z
    system = cyclic_system(cm, z, props.structure, float(props.blade_mass))
    worst = max(modes(system), key=lambda m: m["real"])
    target = complex(worst["real"], worst["imag"])
    d0 = free_vector(problem, base)

    def structure(p):
        return model.blade.properties(design_with_free(problem, base, p)).structure

    t0 = time.perf_counter()
    explicit = eigenvalue_sensitivity(
        system, target, lambda zz, pp: tuple(cyclic_matrices(cm, zz, structure(pp))[:2]),
        lambda zz, pp: cm.residual(zz, structure(pp)), z, d0)
    t1 = time.perf_counter()
    gradient = EigenvalueGradient(
        lambda zz, pp, lam, v, w: cyclic_bilinear(cm, zz, structure(pp), lam, v, w),
        lambda zz, pp: cm.residual(zz, structure(pp)), len(z), len(d0))
    _, first, _ = gradient(system, target, z, d0)
    t2 = time.perf_counter()
    _, second, _ = gradient(system, target, z, d0)
    t3 = time.perf_counter()
    return {"explicit pencils (s)": t1 - t0, "bilinear form, first call (s)": t2 - t1,
            "bilinear form, evaluation (s)": t3 - t2,
            "explicit / bilinear first": (t1 - t0) / (t2 - t1),
            "explicit / bilinear evaluation": (t1 - t0) / (t3 - t2),
            "max relative difference of the gradients": float(
                np.max(np.abs(first - explicit)) / np.max(np.abs(explicit))),
            "identical second call": bool(np.array_equal(first, second))}
