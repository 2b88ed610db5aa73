"""CasADi Functions of a flight condition built once per blade mesh, with the state, the design
and the operating point as inputs.

A steady analysis, a re-analysis for a finite difference, a point of a rotor-speed sweep and a
stability linearization all evaluate the same equations (rotornlp.rotor) with other numbers.
Building a graph and its Jacobian with those numbers inside costs seconds each time (symbolic
differentiation of a graph of 10^5 instructions: about 2 microseconds per instruction of the
result); here they are inputs instead, so that one build serves every state, design, speed
and flight condition of a problem:

    steady: (x, s, twist, C, M, mu, operating, z_s, r_s) -> R(x z_s) / r_s  and its Jacobian in x

with twist (N,) rad, C and M the N 6x6 compliance and mass matrices column-stacked (36, N),
mu the damping coefficient (s), operating = [Omega (rad/s), V (m/s), rho (kg/m^3), speed of
sound (m/s), trim target (C_T/sigma, N or rad by the trim mode)] and z_s, r_s the scales of
the unknowns and rows (ConditionModel.scales); s is the continuation parameter of
rotornlp.newton (unused). The Functions are cached on the condition's RotorGeometry (shared by
the conditions of a problem) under the key of what they were built from: inflow states, tip
loss, quadrature, airfoil and, for the steady residual, the trim mode. rotornlp.stability
builds the perturbation pencils the same way (linearize.collective_function,
multiblade.cyclic_function).
"""

from __future__ import annotations

import contextlib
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


#: the Operating field that holds the trim target of each trim mode (rotornlp.rotor)
TRIM_TARGET = {"ct_sigma": "ct_sigma", "thrust": "thrust", "collective": "collective"}


def operating_values(cm) -> list:
    """[Omega, V, rho, speed of sound, trim target] of a numeric condition model (the target:
    C_T/sigma, thrust (N) or collective (rad) by its trim mode)."""
    op = cm.operating
    target = getattr(op, TRIM_TARGET[op.trim])
    return [float(op.omega), float(op.airspeed), float(op.density), float(op.sound_speed),
            float(target or 0.0)]


def symbolic_condition(cm):
    """(the condition with its operating point [Omega, V, rho, a, trim target] replaced by SX
    symbols, that column of symbols)."""
    operating = ca.SX.sym("operating", 5)
    new = cm.at_speed(operating[0])
    new.operating = dataclasses.replace(
        new.operating, airspeed=operating[1], density=operating[2], sound_speed=operating[3],
        **{TRIM_TARGET[cm.operating.trim]: operating[4]})
    return new, operating


_CACHE_ENABLED = [True]


@contextlib.contextmanager
def built_per_call():
    """Inside this block the analyses and linearizations build their graphs with the numbers
    inside, as before these Functions existed: the reference construction that tests and
    rotornlp.bench compare them with."""
    _CACHE_ENABLED.append(False)
    try:
        yield
    finally:
        _CACHE_ENABLED.pop()


def is_numeric(structure: BladeStructure, z=None) -> bool:
    """True when the structure (and z, if given) are numbers, i.e. the cached Functions apply
    (and :func:`built_per_call` is not active)."""
    if not _CACHE_ENABLED[-1]:
        return False
    if isinstance(z, (ca.SX, ca.MX)) or isinstance(structure.damping, (ca.SX, ca.MX)):
        return False
    parts = [structure.twist, *structure.compliances, *structure.masses]
    return not any(isinstance(p, (ca.SX, ca.MX)) for p in parts)


def cache_of(cm) -> dict:
    """The Function cache of a condition's mesh (a dict on its RotorGeometry)."""
    return cm.geometry.__dict__.setdefault("_stability_functions", {})


def cache_key(cm, kind: str, *extra) -> tuple:
    """The key of a cached Function: its kind, what the condition's graph is built from
    besides the numbers that are inputs, and ``extra``."""
    return (kind, cm.inflow.radial_counts[0], cm.tip_loss, cm.gauss_points, id(cm.airfoil),
            *extra)


def steady_function(cm) -> ca.Function:
    """(x, s, twist, C, M, mu, operating, z_scale, r_scale) -> (R(x z_s) / r_s, its Jacobian
    in x): the steady residual of the condition in scaled unknowns and rows (Newton; s the
    unused continuation parameter)."""
    op = cm.operating
    key = cache_key(cm, "steady", op.trim)
    cache = cache_of(cm)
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


def steady_newton(cm, structure: BladeStructure, z_scale, r_scale):
    """(NewtonSolver on the scaled steady residual, the unscaled residual z -> R(z)) of a
    numeric condition and structure from the cached :func:`steady_function`."""
    from rotornlp.newton import NewtonSolver

    residual, jacobian = steady_function(cm)
    values = (*structure_values(structure), operating_values(cm))
    args = (*values, np.asarray(z_scale, dtype=float), np.asarray(r_scale, dtype=float))
    ones = np.ones(cm.layout.n_states)
    solver = NewtonSolver.from_functions(lambda x, s: residual(x, s, *args),
                                         lambda x, s: jacobian(x, s, *args))
    return solver, lambda z: residual(z, 1.0, *values, ones, ones)
