"""The analysis path: design fixed, each flight condition's steady state by Newton.

For every condition the residual R(z) = [R_beam; R_inflow; R_trim] of rotornlp.rotor is
scaled (unknowns and rows O(1), ConditionModel.scales), started from the rigid-blade,
momentum-theory guess (ConditionModel.initial_guess) and solved by the damped Newton method of
rotornlp.newton with exact sparse Jacobians; if the direct solve fails, the aerodynamic and
inertial loads are ramped (continuation) from a fraction of their value. Converged means the
scaled residual max-norm is below ``solver.analysis.tol``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotornlp.blade import DESIGN_ORDER, BladeDesign, baseline_design
from rotornlp.graphs import is_numeric, steady_newton
from rotornlp.model import RotorModel
from rotornlp.newton import NewtonSolver


@dataclass
class ConditionSolution:
    name: str
    z: np.ndarray
    converged: bool
    iterations: int
    residual_norm: float  # scaled, max-norm
    residual_norm_unscaled: float
    outputs: dict = field(default_factory=dict)
    message: str = ""


@dataclass
class AnalysisResult:
    design: BladeDesign
    conditions: dict
    blade: dict
    objective: float | None
    converged: bool
    timing: dict


def condition_solver(model: RotorModel, name: str, blade_props, homotopy=None):
    """(NewtonSolver, z_scale, r_scale, residual Function) for one condition and a numeric
    design. With ``homotopy = (start_design, target_design)`` the continuation parameter s
    moves the design along d(s) = d_start + s (d_target - d_start) (the residual at s = 1 is
    the target's); otherwise s is unused."""
    cm = model.conditions[name]
    z_scale, r_scale = cm.scales(float(blade_props.blade_mass))
    if homotopy is None and is_numeric(blade_props.structure):  # built once per mesh (graphs)
        solver, residual = steady_newton(cm, blade_props.structure, z_scale, r_scale)
        return solver, z_scale, r_scale, residual
    z = ca.SX.sym("z", cm.layout.n_states)
    s = ca.SX.sym("s")
    if homotopy is not None:
        start, target = homotopy
        blended = BladeDesign(**{
            k: start.group(k) + s * (ca.DM(np.asarray(target.group(k), dtype=float)) -
                                     ca.DM(np.asarray(start.group(k), dtype=float)))
            for k in DESIGN_ORDER})
        structure = model.blade.properties(blended).structure
        residual_s = ca.Function("condition_residual_s", [z, s],
                                 [cm.residual(z, structure)])
    else:
        residual_s = ca.Function("condition_residual_s", [z, s],
                                 [cm.residual(z, blade_props.structure)])
    residual = ca.Function("condition_residual", [z], [residual_s(z, 1.0)])
    zs = ca.SX.sym("zs", cm.layout.n_states)
    scaled = residual_s(zs * z_scale, s) / r_scale
    solver = NewtonSolver(ca.Function("scaled_residual", [zs, s], [scaled]))
    return solver, z_scale, r_scale, residual


def solve_condition(model: RotorModel, name: str, design: BladeDesign, blade_props=None,
                    z0=None, callback=None) -> ConditionSolution:
    """Newton from the rigid-blade momentum guess; if that fails and the design is not the
    baseline, a homotopy in the design from the converged baseline to ``design``."""
    problem = model.problem
    if blade_props is None:
        blade_props = model.blade.properties(design)
    cm = model.conditions[name]
    solver, z_scale, r_scale, residual = condition_solver(model, name, blade_props)
    if z0 is None:
        z0 = cm.initial_guess(blade_props.structure)
    tol = problem.solver.analysis_tol
    max_iter = problem.solver.analysis_max_iter
    result = solver.solve(np.asarray(z0) / z_scale, tol=tol, max_iter=max_iter, steps=1,
                          max_halvings=0, callback=callback)
    base = baseline_design(problem)
    if not result.converged and not _same_design(base, design):
        start = solve_condition(model, name, base, callback=callback)
        if start.converged:
            solver, z_scale, r_scale, residual = condition_solver(
                model, name, blade_props, homotopy=(base, design))
            result = solver.solve(start.z / z_scale, tol=tol, max_iter=max_iter, steps=8,
                                  max_halvings=6, callback=callback)
    z = result.x * z_scale
    unscaled = float(np.max(np.abs(np.array(residual(z)))))
    sol = ConditionSolution(name, z, result.converged, result.iterations, result.residual_norm,
                            unscaled, message=result.message)
    if sol.converged:
        sol.outputs = model.condition_outputs(name, z, design, blade_props)
    return sol


def _same_design(a: BladeDesign, b: BladeDesign) -> bool:
    return all(np.allclose(np.asarray(a.group(k), dtype=float),
                           np.asarray(b.group(k), dtype=float), rtol=0, atol=0)
               for k in DESIGN_ORDER)


def blade_summary(model: RotorModel, blade_props) -> dict:
    p = model.problem
    stiff = [np.array(ca.DM(s)) for s in blade_props.stiffness]
    beta = [s[0, 1] / np.sqrt(s[0, 0] * s[1, 1]) for s in stiff]
    return {
        "mass_kg": float(blade_props.blade_mass),
        "autorotational_inertia_kg_m2": float(blade_props.autorotational_inertia),
        "r_R": (np.asarray(p.element_midpoints) / p.radius).tolist(),
        "EA_N": [float(s[0, 0]) for s in stiff],
        "GJ_Nm2": [float(s[1, 1]) for s in stiff],
        "EI_flap_Nm2": [float(s[2, 2]) for s in stiff],
        "EI_lag_Nm2": [float(s[3, 3]) for s in stiff],
        "S14_Nm": [float(s[0, 1]) for s in stiff],
        "beta_14": [float(b) for b in beta],
        "mass_per_length_kg_m": np.asarray(blade_props.mass_per_length, dtype=float).tolist(),
    }


def solve_analysis(problem, design: BladeDesign | None = None, model: RotorModel | None = None,
                   callback=None, initial_states: dict | None = None) -> AnalysisResult:
    """Steady state of every condition of ``problem`` at ``design`` (default: the baseline).

    ``initial_states`` (condition -> z) replaces the rigid-blade momentum guess, e.g. the
    states stored with an optimum: a strongly coupled blade may have several steady states,
    and Newton from the stored one confirms that very equilibrium."""
    t0 = time.perf_counter()
    model = model or RotorModel(problem)
    design = design or baseline_design(problem)
    blade_props = model.blade.properties(design)
    t_build = time.perf_counter()
    conditions = {}
    for name in model.conditions:
        cb = (lambda s, it, norm, _n=name: callback(_n, it, norm)) if callback else None
        z0 = None
        if initial_states and name in initial_states:
            z0 = np.asarray(initial_states[name], dtype=float)
            if z0.shape != (model.conditions[name].layout.n_states,):
                z0 = None
        conditions[name] = solve_condition(model, name, design, blade_props, z0=z0,
                                           callback=cb)
    converged = all(c.converged for c in conditions.values())
    objective = None
    if converged:
        weights = problem.objective.weights
        objective = float(sum(float(weights.get(n, 0.0)) * c.outputs["metric"]
                              for n, c in conditions.items()))
    t_end = time.perf_counter()
    return AnalysisResult(
        design=design,
        conditions=conditions,
        blade=blade_summary(model, blade_props),
        objective=objective,
        converged=converged,
        timing={"build_s": t_build - t0, "solve_s": t_end - t_build, "total_s": t_end - t0},
    )


#: default tolerance of equilibrium_check on the objective (absolute; the objective is
#: O(1), and both states are Newton-converged to solver.analysis.tol ~1e-10, so two solves
#: of one equilibrium agree to ~1e-9)
EQUILIBRIUM_TOLERANCE = 1e-6


def equilibrium_check(problem, design: BladeDesign, objective: float,
                      model: RotorModel | None = None,
                      tolerance: float = EQUILIBRIUM_TOLERANCE, analysis=None) -> dict:
    """One equilibrium: re-analyse ``design`` from the rigid-blade momentum guess (no stored
    states) and compare its objective with ``objective`` (that of the optimum's states).

    A strongly coupled blade can have several steady states (issue 14: a torsional hinge gave
    a second hover equilibrium 2.3e-4 below the optimum's); the optimizer's one is then not
    the one the rotor reaches from rest. Returns {objective_rigid_start, objective,
    difference, tolerance, converged, unique}; ``unique`` is False also when Newton from the
    rigid start does not converge. Per condition the collective (deg) of the re-analysis.
    ``analysis``: that re-analysis when the caller has it (a converged Newton solve from
    the rigid-blade guess of every condition, e.g. on the SAND NLP's own rows: api.py),
    else :func:`solve_analysis` here."""
    if analysis is None or not analysis.converged:
        analysis = solve_analysis(problem, design, model)
    out = {"objective": float(objective), "tolerance": float(tolerance),
           "converged": bool(analysis.converged), "objective_rigid_start": None,
           "difference": None, "unique": False,
           "collective_deg_rigid_start": {n: c.outputs.get("collective_deg") if c.outputs
                                          else None for n, c in analysis.conditions.items()}}
    if analysis.converged:
        difference = float(analysis.objective) - float(objective)
        out.update(objective_rigid_start=float(analysis.objective), difference=difference,
                   unique=bool(abs(difference) <= tolerance))
    return out
