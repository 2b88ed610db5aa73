"""Whirl flutter of the elastic blades as a constraint of the optimization (issue 18).

The sequential linearized stability constraint (rotornlp.stability.constraint) linearizes the
isolated-rotor eigenvalues about each optimum. With ``whirl_flutter.elastic_constraint`` it
also linearizes the eigenvalues of the coupled elastic-blade / wing system of
:mod:`rotornlp.stability.whirl_elastic` at the requirement airspeed V_req (the whirl block's
altitude and rpm, the scheduled thrust T(V_req)):

    Re(lambda_j(d_k; V_req)) + g_j^T (d - d_k) <= mu_max - delta,    g_j = d Re(lambda_j)/d d,

the same rows, limit and margin as the isolated-rotor modes. g_j is the re-trimmed eigenvalue
gradient of rotornlp.stability.linearize.EigenvalueGradient:

* the bilinear form w^H (lam A(z, d) + B(z, d)) v of the coupled pencil, with A and B
  assembled by ElasticWhirlModel.pencil on a blade that is a CasADi function of the free
  design: the beam's compliances, masses and twist, the autorotational inertia I_A (the
  gimbal spring (nu_beta^2 - 1) I_A Omega^2 and the rotor's disk inertia in the wing's
  stiffness) and the hub mass (the rotor mass minus the blades' distributed mass, in the
  wing's generalized mass); the same assembly as the eigen-analysis, so the form and the
  matrices agree to round-off (the ``consistency`` of each row);
* dz/dd = -(dR/dz)^-1 dR/dd of the whirl trim R(z, d) = 0 at (V_req, T(V_req)) (thrust
  trim: the collective is one of the unknowns z). T(V_req) is the fastest axial condition's
  trimmed thrust scaled with dynamic pressure (rotornlp.stability.whirl.thrust_schedule);
  that condition is trimmed to its C_T/sigma, so T does not depend on the design.

The modes are those of the whirl check: |lambda| <= 4 Omega (the sparse shift-invert solver
around i Omega), named wing beam / chord / torsion or blade flap / lag / torsion
(collective | cyclic) by their kinetic energy.

What the rows do not see, said plainly: the requirement is a flutter speed >= V_req, and the
rows impose stability AT V_req only. A mode that is unstable below V_req and stable again at
it (a hump mode) is missed, so a constrained optimum is judged by the full airspeed sweep of
:func:`rotornlp.stability.whirl_elastic.elastic_whirl_flutter_check` (:meth:`verdict`); a
sweep that fails makes the status "unstable", whatever the rows say.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from rotornlp.blade import design_with_free
from rotornlp.stability.linearize import EigenvalueGradient
from rotornlp.stability.whirl import KT
from rotornlp.stability.whirl_elastic import (
    elastic_whirl_flutter_check,
    elastic_whirl_model,
    sparse_eigenvalues,
    start_state,
    thrust_of_airspeed,
)

#: the key of the coupled system in the sequential constraint's systems and checks
KEY = ("whirl_elastic", "coupled")
#: the modes of the check: |lambda| <= MAX_PER_REV Omega (rotornlp.stability.whirl_elastic)
MAX_PER_REV = 4.0


def wanted(problem) -> bool:
    """Whether the problem asks for the elastic whirl rows: whirl_flutter.elastic_constraint
    (the rows are used by the sequential constraint, i.e. with constraints.stability.enforce)."""
    return bool(problem.whirl_flutter is not None and problem.whirl_flutter.elastic_constraint)


@dataclass
class ElasticWhirlRows:
    """The coupled elastic-blade / wing modes at the requirement airspeed: evaluation at a
    design and the eigenvalue gradient with respect to the free design (module docstring).
    problem: rotornlp.problem.Problem; model: its rotornlp.model.RotorModel; base: the design
    whose fixed groups the free vector completes (SandProblem.base)."""

    problem: object
    model: object
    base: object

    def __post_init__(self):
        self.data = self.problem.whirl_flutter
        if self.data is None:
            raise ValueError("whirl_flutter.elastic_constraint needs a whirl_flutter block")
        self.airspeed = float(self.data.requirement_kt * KT)
        self.thrust = None
        self._gradient = None
        self._symbolic = None

    def evaluate(self, design, analysis):
        """(system, modes, z, check) at a numeric design and its steady-state analysis: the
        trim z at V_req, the scaled coupled LinearSystem, its modes (|lambda| <= 4 Omega,
        Im >= 0: real, imag, frequency_per_rev, type = the mode's name, shape = the unit
        scaled eigenvector) and the check entry {airspeed_kt, thrust_N, max_real_part,
        critical_mode, stable (max Re <= the stability limit)}."""
        props = self.model.blade.properties(design)
        whirl = elastic_whirl_model(self.problem, props, self.data)
        thrust = float(thrust_of_airspeed(self.problem, analysis,
                                          float(whirl.cm.operating.density))(self.airspeed))
        if self.thrust is not None and abs(thrust - self.thrust) > 1e-9 * abs(self.thrust):
            raise RuntimeError("the scheduled whirl thrust changed with the design: the "
                               "gradient assumes it does not (module docstring)")
        self.thrust = thrust
        z = whirl.trim(self.airspeed, thrust, start_state(self.problem, analysis))
        system = whirl.system(z, self.airspeed, thrust)
        lam, vectors = sparse_eigenvalues(system, whirl.omega, MAX_PER_REV)
        keep = (np.abs(lam) <= MAX_PER_REV * whirl.omega) & \
            (lam.imag >= -1e-9 * np.maximum(1.0, np.abs(lam)))
        modes = []
        for value, vector in zip(lam[keep], vectors[:, keep].T, strict=True):
            modes.append({"real": float(value.real), "imag": float(abs(value.imag)),
                          "frequency_per_rev": float(abs(value.imag) / whirl.omega),
                          "type": whirl.name_mode(system, vector * system.scale),
                          "shape": vector / np.linalg.norm(vector)})
        worst = max(modes, key=lambda m: m["real"])
        limit = self.problem.constraints.stability_max_real_part
        check = {"airspeed_kt": self.data.requirement_kt, "thrust_N": thrust,
                 "max_real_part": worst["real"], "critical_mode": worst["type"],
                 "stable": bool(worst["real"] <= limit),
                 "model": "elastic blades on the wing modes at the requirement airspeed "
                          "(rotornlp.stability.whirl_constraint)"}
        return system, modes, z, check

    def _symbolic_model(self):
        """The whirl model on a blade that is a CasADi function of the free design p."""
        if self._symbolic is None:
            p = ca.SX.sym("p", self.problem.design.n_design)
            props = self.model.blade.properties(design_with_free(self.problem, self.base, p))
            self._symbolic = elastic_whirl_model(self.problem, props, self.data, parameters=p)
        return self._symbolic

    def gradient(self) -> EigenvalueGradient:
        """The EigenvalueGradient of the coupled pencil at V_req (built on the first call,
        after an :meth:`evaluate` has fixed the thrust)."""
        if self._gradient is None:
            if self.thrust is None:
                raise RuntimeError("ElasticWhirlRows.gradient before evaluate")
            whirl = self._symbolic_model()
            cm = whirl.cm
            speed, thrust = self.airspeed, self.thrust

            def bilinear(z, p, lam, v, w):
                a_mat, b_mat = whirl.pencil(z, speed, thrust, p)
                (lr, li), (vr, vi), (wr, wi) = lam, v, w
                a_vr, a_vi = ca.mtimes(a_mat, vr), ca.mtimes(a_mat, vi)
                y_re = lr * a_vr - li * a_vi + ca.mtimes(b_mat, vr)
                y_im = lr * a_vi + li * a_vr + ca.mtimes(b_mat, vi)
                return ca.vertcat(ca.dot(wr, y_re) + ca.dot(wi, y_im),
                                  ca.dot(wr, y_im) - ca.dot(wi, y_re))

            def residual(z, p):
                r = cm.residual(z, whirl.structure)
                return ca.substitute([r], [whirl.speed, whirl.thrust, whirl.parameters],
                                     [ca.SX(speed), ca.SX(thrust), p])[0]

            self._gradient = EigenvalueGradient(bilinear, residual, cm.layout.n_states,
                                                self.problem.design.n_design)
        return self._gradient

    def verdict(self, design, analysis) -> dict:
        """The full airspeed sweep of the elastic model (the problem's whirl_flutter block):
        the honest verdict of a design whose rows are met at V_req."""
        props = self.model.blade.properties(design)
        return elastic_whirl_flutter_check(self.problem, props, analysis, self.data)


def benchmark_gradient(ply_deg: float = 8.5, step_deg: float = 0.0125) -> dict:
    """Cost of one elastic whirl row of the XV-15 ply-only problem at 360 kt: the exact
    re-trimmed gradient (first call with its graph build, then a second call at the same
    point) against a central finite difference (two re-analysed, re-trimmed, eigen-solved
    designs per free variable), the per-variable cost of the latter times the 73 variables
    of the main job, and the agreement of the two gradients (least-damped mode). The exact
    gradient is measured on the one-variable problem only (its reverse-mode cost grows little
    with the number of variables, its graph build more; not measured at 73)."""
    import time

    from rotornlp.analysis import solve_analysis
    from rotornlp.blade import baseline_design, free_vector
    from rotornlp.model import RotorModel
    from rotornlp.problem import load_problem

    problem = load_problem("problems/xv15.yaml", ["design.study=ply"])
    model = RotorModel(problem)
    base = baseline_design(problem)
    rows = ElasticWhirlRows(problem, model, base)

    def at(deg):
        design = design_with_free(problem, base, np.array([np.radians(deg)]))
        return design, rows.evaluate(design, solve_analysis(problem, design, model))

    design, (system, modes, z, _) = at(ply_deg)
    worst = max(modes, key=lambda m: m["real"])
    target = complex(worst["real"], worst["imag"])
    d0 = free_vector(problem, design)
    t0 = time.perf_counter()
    _, first, _ = rows.gradient().evaluate(system, [target], z, d0)[0]
    t1 = time.perf_counter()
    rows.gradient().evaluate(system, [target], z, d0)
    t2 = time.perf_counter()
    sides = [at(ply_deg + s * step_deg)[1][1] for s in (1, -1)]
    t3 = time.perf_counter()
    found = [max(side, key=lambda m: abs(np.vdot(m["shape"], worst["shape"]))) for side in sides]
    fd = (found[0]["real"] - found[1]["real"]) / (2 * np.radians(step_deg))
    per_variable = t3 - t2
    return {"mode": worst["type"], "exact gradient, first call with its build (s)": t1 - t0,
            "exact gradient, second call (s)": t2 - t1,
            "central difference, one variable (s)": per_variable,
            "central difference, 73 variables (s, projected from one)": 73 * per_variable,
            "projected 73-variable difference / exact second call (1 variable)":
                73 * per_variable / (t2 - t1),
            "relative difference of d Re / d ply": float(abs(fd - first[0].real) /
                                                         abs(first[0].real))}
