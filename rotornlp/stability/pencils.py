"""The perturbation pencils and the steady residual as CasADi Functions built once per blade mesh.

Every stability analysis of a condition linearizes the same equations (rotornlp.rotor's dynamic
residual) about another steady state, for another design, at another rotor speed. Building the
graph and its Jacobians with those numbers inside costs seconds each time (symbolic
differentiation of a graph of 10^5 instructions: about 2 microseconds per instruction of the
result); here they are inputs instead, so that one build serves every state, design, speed and
flight condition of a problem:

    collective:  (z, z_dot, twist, C, M, mu, operating) -> (A, B)  (linearize.collective_matrices)
    cyclic:      (z, twist, C, M, mu, operating) -> the six Jacobian blocks of the pinned blade
                                                    (multiblade._blade_jacobians)
    steady:      (z / z_s, twist, C, M, mu, operating, z_s, r_s) -> (R / r_s, dR/dz)  (Newton)

with z the condition's steady state, twist (N,) rad, C and M the N 6x6 compliance and mass
matrices column-stacked (36, N), mu the damping coefficient (s) and operating = [Omega (rad/s),
V (m/s), rho (kg/m^3), speed of sound (m/s)]. The rows and columns are those of the functions
named; the Functions are cached on the condition's RotorGeometry under the key of what they
were built from (inflow states, tip loss, quadrature, airfoil; for the cyclic system the m = 1
state count), so the conditions of one problem share them. Conditions differ in their trim
mode, whose row these Functions drop (the pencils) or read from the condition (steady: the
trim row is built per condition, ``trim`` in the key).
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from rotornlp.blade import BladeStructure


def structure_symbols(n_elements: int) -> tuple[BladeStructure, list]:
    """A BladeStructure of SX symbols (dense 6x6 compliances and masses) and the list
    [twist (N), C (36, N), M (36, N), mu] of its symbols, the Functions' inputs."""
    twist = ca.SX.sym("twist", n_elements)
    compliances = ca.SX.sym("compliance", 36, n_elements)
    masses = ca.SX.sym("mass", 36, n_elements)
    mu = ca.SX.sym("mu")
    structure = BladeStructure(
        twist=twist,
        compliances=[ca.reshape(compliances[:, i], 6, 6) for i in range(n_elements)],
        masses=[ca.reshape(masses[:, i], 6, 6) for i in range(n_elements)],
        damping=mu)
    return structure, [twist, compliances, masses, mu]


def structure_values(structure: BladeStructure, damping=None) -> list:
    """The numbers of a numeric BladeStructure in the order of :func:`structure_symbols`;
    ``damping`` replaces its damping coefficient."""
    def stacked(matrices):
        return ca.horzcat(*[ca.reshape(ca.densify(ca.DM(m)), 36, 1) for m in matrices])

    mu = structure.damping if damping is None else damping
    return [ca.DM(np.asarray(structure.twist, dtype=float).ravel()),
            stacked(structure.compliances), stacked(structure.masses), float(mu)]


def operating_values(cm) -> list:
    """[Omega, V, rho, speed of sound] of a numeric condition model."""
    op = cm.operating
    return [float(op.omega), float(op.airspeed), float(op.density), float(op.sound_speed)]


def symbolic_condition(cm):
    """(the condition with its operating point [Omega, V, rho, a] replaced by SX symbols,
    that column of symbols)."""
    operating = ca.SX.sym("operating", 4)
    new = cm.at_speed(operating[0])
    new.operating = dataclasses.replace(new.operating, airspeed=operating[1],
                                        density=operating[2], sound_speed=operating[3])
    return new, operating


def is_numeric(z, structure: BladeStructure) -> bool:
    """True when z and the structure are numbers (the cached Functions apply)."""
    if isinstance(z, (ca.SX, ca.MX)) or isinstance(structure.damping, (ca.SX, ca.MX)):
        return False
    parts = [structure.twist, *structure.compliances, *structure.masses]
    return not any(isinstance(p, (ca.SX, ca.MX)) for p in parts)


def _cache(cm) -> dict:
    return cm.geometry.__dict__.setdefault("_stability_functions", {})


def _key(cm, kind: str, *extra) -> tuple:
    return (kind, cm.inflow.radial_counts[0], cm.tip_loss, cm.gauss_points, id(cm.airfoil),
            *extra)


def collective_function(cm) -> ca.Function:
    """(z, z_dot, twist, C, M, mu, operating) -> (A, B) of the collective system (module
    docstring; linearize.collective_pencil on the symbolic structure and operating point)."""
    from rotornlp.stability.linearize import collective_pencil

    key = _key(cm, "collective")
    cache = _cache(cm)
    if key not in cache:
        symbolic, operating = symbolic_condition(cm)
        structure, symbols = structure_symbols(cm.geometry.n_elements)
        cache[key] = collective_pencil(symbolic, structure, [*symbols, operating])
    return cache[key]


def collective_pencils(cm, z, structure: BladeStructure, dampings) -> list:
    """[(A, B)] of the collective system at the numeric z, one per damping value (None: the
    structure's own)."""
    fn = collective_function(cm)
    operating = operating_values(cm)
    zero = ca.DM.zeros(cm.layout.n_states)
    return [tuple(fn(ca.DM(z), zero, *structure_values(structure, mu), operating))
            for mu in dampings]


def cyclic_function(cm, inflow1) -> ca.Function:
    """(z, twist, C, M, mu, operating) -> the six blade blocks of the cyclic system
    (multiblade._blade_residuals on the symbolic state, structure and operating point)."""
    from rotornlp.stability.multiblade import _blade_residuals

    key = _key(cm, "cyclic", tuple(inflow1.radial_counts.items()))
    cache = _cache(cm)
    if key not in cache:
        symbolic, operating = symbolic_condition(cm)
        structure, symbols = structure_symbols(cm.geometry.n_elements)
        z = ca.SX.sym("z", cm.layout.n_states)
        r_beam, tau_c, (dx, dxd, lam), _, _ = _blade_residuals(symbolic, z, structure, inflow1)
        exprs = [ca.jacobian(r_beam, dxd), ca.jacobian(r_beam, dx), ca.jacobian(r_beam, lam),
                 ca.jacobian(tau_c, dxd), ca.jacobian(tau_c, dx), ca.jacobian(tau_c, lam)]
        zero = ca.vertcat(dx, dxd, lam)
        exprs = ca.substitute(exprs, [zero], [ca.DM.zeros(zero.numel())])
        cache[key] = ca.Function("cyclic_blocks_cached", [z, *symbols, operating], exprs)
    return cache[key]


def cyclic_blocks(cm, z, structure: BladeStructure, inflow1, dampings) -> list:
    """[six blade blocks] of the cyclic system at the numeric z, one list per damping value
    (None: the structure's own)."""
    fn = cyclic_function(cm, inflow1)
    operating = operating_values(cm)
    return [list(fn(ca.DM(z), *structure_values(structure, mu), operating))
            for mu in dampings]


def steady_function(cm) -> ca.Function:
    """(x, s, twist, C, M, mu, operating, z_scale, r_scale) -> (R(x z_s) / r_s, its Jacobian
    in x): the steady residual of the condition in scaled unknowns and rows (Newton; s the
    unused continuation parameter)."""
    op = cm.operating
    key = _key(cm, "steady", op.trim, op.ct_sigma, op.collective, op.thrust)
    cache = _cache(cm)
    if key not in cache:
        symbolic, operating = symbolic_condition(cm)
        structure, symbols = structure_symbols(cm.geometry.n_elements)
        n = cm.layout.n_states
        x, s = ca.SX.sym("x", n), ca.SX.sym("s")
        z_scale, r_scale = ca.SX.sym("z_scale", n), ca.SX.sym("r_scale", n)
        r = symbolic.residual(x * z_scale, structure) / r_scale
        inputs = [x, s, *symbols, operating, z_scale, r_scale]
        cache[key] = (ca.Function("steady_cached", inputs, [r]),
                      ca.Function("steady_jacobian_cached", inputs, [ca.jacobian(r, x)]))
    return cache[key]
