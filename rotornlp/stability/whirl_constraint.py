"""Whirl flutter of the elastic blades as a constraint of the optimization (issue 18).

The sequential linearized stability constraint (rotornlp.stability.constraint) linearizes the
isolated-rotor eigenvalues about each optimum. With ``whirl_flutter.elastic_constraint`` it
also linearizes the eigenvalues of the coupled elastic-blade / wing system of
:mod:`rotornlp.stability.whirl_elastic` (the whirl block's altitude and rpm, the scheduled
thrust T(V)) at every airspeed V_i of the whirl block's sweep grid below the requirement and
at the requirement V_req itself (100, 120, ..., 340, 360 kt for the XV-15 file):

    Re(lambda_j(d_k; V_i)) + g_j^T (d - d_k) <= mu_max - delta,    g_j = d Re(lambda_j)/d d,

the same rows, limit and margin as the isolated-rotor modes (the ``max_modes`` largest real
parts of every system and airspeed). The requirement is a flutter speed >= V_req, i.e.
stability at every V <= V_req: rows at the grid points also hold a mode that is unstable below
V_req and stable again at it (a hump mode). g_j is the re-trimmed eigenvalue gradient of
rotornlp.stability.linearize.EigenvalueGradient, built ONCE for all airspeeds with the
extended parameter vector q = (d, V, T):

* the bilinear form w^H (lam A(z, q) + B(z, q)) v of the coupled pencil, with A and B
  assembled by ElasticWhirlModel.pencil on a blade that is a CasADi function of the free
  design: the beam's compliances, masses and twist, the autorotational inertia I_A (the
  gimbal spring (nu_beta^2 - 1) I_A Omega^2 and the rotor's disk inertia in the wing's
  stiffness) and the hub mass (the rotor mass minus the blades' distributed mass, in the
  wing's generalized mass); the same assembly as the eigen-analysis, so the form and the
  matrices agree to round-off (the ``consistency`` of each row);
* dz/dq = -(dR/dz)^-1 dR/dq of the whirl trim R(z, q) = 0 at (V_i, T(V_i)) (thrust trim:
  the collective is one of the unknowns z); the design columns are the row's gradient.
  T(V) is the fastest axial condition's trimmed thrust scaled with dynamic pressure
  (rotornlp.stability.whirl.thrust_schedule); that condition is trimmed to its C_T/sigma, so
  T does not depend on the design.

The modes are those of the whirl check: |lambda| <= 4 Omega (the sparse shift-invert solver
around i Omega), named wing beam / chord / torsion or blade flap / lag / torsion
(collective | cyclic) by their kinetic energy.

What the rows do not see, said plainly: between the grid points (20 kt apart) a narrow
instability can hide, and an airspeed at which the rotor cannot be trimmed has no row. The
verdict of a constrained optimum is therefore the full airspeed sweep with its bisection
(:func:`rotornlp.stability.whirl_elastic.elastic_whirl_flutter_check`, :meth:`verdict`); a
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
    start_state,
    thrust_of_airspeed,
)

#: the name of the coupled systems in the sequential constraint's systems and checks; a
#: system's key is (NAME, "coupled <V> kt")
NAME = "whirl_elastic"
#: the modes of the check: |lambda| <= MAX_PER_REV Omega (rotornlp.stability.whirl_elastic)
MAX_PER_REV = 4.0


def key(airspeed_kt: float) -> tuple[str, str]:
    """The systems' key of the coupled system at one airspeed (kt)."""
    return (NAME, f"coupled {airspeed_kt:g} kt")


def airspeeds_kt(data) -> list[float]:
    """The rows' airspeeds (kt): the sweep grid of the whirl block below the requirement, and
    the requirement."""
    grid = np.arange(data.sweep_min_kt, data.requirement_kt - 1e-9, data.sweep_step_kt)
    return [float(v) for v in grid] + [float(data.requirement_kt)]


def wanted(problem) -> bool:
    """Whether the problem asks for the elastic whirl rows: whirl_flutter.elastic_constraint
    (the rows are used by the sequential constraint, i.e. with constraints.stability.enforce)."""
    return bool(problem.whirl_flutter is not None and problem.whirl_flutter.elastic_constraint)


@dataclass
class _AtAirspeed:
    """The shared EigenvalueGradient at one airspeed: q = (d, V, T), the design columns."""

    gradient: EigenvalueGradient
    extra: np.ndarray
    n_design: int

    def evaluate(self, system, targets, z, design):
        values = self.gradient.evaluate(system, targets, z, np.concatenate([design, self.extra]))
        return [(lam, grad[: self.n_design], consistency) for lam, grad, consistency in values]


@dataclass
class ElasticWhirlRows:
    """The coupled elastic-blade / wing modes at the rows' airspeeds: evaluation at a design
    and the eigenvalue gradient with respect to the free design (module docstring).
    problem: rotornlp.problem.Problem; model: its rotornlp.model.RotorModel; base: the design
    whose fixed groups the free vector completes (SandProblem.base)."""

    problem: object
    model: object
    base: object
    airspeeds: list | None = None  # kt; default airspeeds_kt(the whirl block)

    def __post_init__(self):
        self.data = self.problem.whirl_flutter
        if self.data is None:
            raise ValueError("whirl_flutter.elastic_constraint needs a whirl_flutter block")
        self.airspeeds_kt = [float(v) for v in self.airspeeds] if self.airspeeds else \
            airspeeds_kt(self.data)
        self.thrusts = None  # N at each airspeed (the schedule does not depend on the design)
        self._gradient = None

    def evaluate(self, design, analysis):
        """(entries, check) at a numeric design and its steady-state analysis. entries:
        {key(V): (scaled coupled LinearSystem, modes, trimmed z)} for every rows' airspeed V
        at which the rotor trims (the trim warm-started along the airspeeds; modes with
        |lambda| <= 4 Omega, Im >= 0: real, imag, frequency_per_rev, type = the mode's name,
        shape = the unit scaled eigenvector). check: {requirement_kt, airspeeds_kt,
        by_airspeed [{airspeed_kt, max_real_part, mode}], untrimmed_kt, max_real_part,
        critical_mode, critical_airspeed_kt, stable (max Re <= the stability limit and every
        airspeed trimmed)}."""
        props = self.model.blade.properties(design)
        whirl = elastic_whirl_model(self.problem, props, self.data)
        schedule = thrust_of_airspeed(self.problem, analysis, float(whirl.cm.operating.density))
        thrusts = [float(schedule(v * KT)) for v in self.airspeeds_kt]
        if self.thrusts is not None and not np.allclose(thrusts, self.thrusts, rtol=1e-9):
            raise RuntimeError("the scheduled whirl thrust changed with the design: the "
                               "gradient assumes it does not (module docstring)")
        self.thrusts = thrusts
        entries, by_airspeed, untrimmed = {}, [], []
        z = start_state(self.problem, analysis)
        for v, thrust in zip(self.airspeeds_kt, thrusts, strict=True):
            try:
                z = whirl.trim(v * KT, thrust, z)
            except RuntimeError:  # no trim here (said in the check; the sweep is the verdict)
                untrimmed.append(v)
                z = start_state(self.problem, analysis)
                continue
            listed, system = whirl.eigenmodes(z, v * KT, thrust, MAX_PER_REV,
                                              include_shapes=True)
            modes = [{"real": m["real"], "imag": m["imag"],
                      "frequency_per_rev": m["imag"] / whirl.omega, "type": m["name"],
                      "shape": m["shape"]} for m in listed]
            entries[key(v)] = (system, modes, z)
            worst = max(modes, key=lambda m: m["real"])
            by_airspeed.append({"airspeed_kt": v, "max_real_part": worst["real"],
                                "mode": worst["type"]})
        if not by_airspeed:
            raise RuntimeError("elastic whirl rows: the rotor trims at none of the airspeeds "
                               f"{self.airspeeds_kt[0]:g}-{self.airspeeds_kt[-1]:g} kt")
        critical = max(by_airspeed, key=lambda e: e["max_real_part"])
        limit = self.problem.constraints.stability_max_real_part
        check = {"requirement_kt": self.data.requirement_kt, "airspeeds_kt": self.airspeeds_kt,
                 "by_airspeed": by_airspeed, "untrimmed_kt": untrimmed,
                 "max_real_part": critical["max_real_part"], "critical_mode": critical["mode"],
                 "critical_airspeed_kt": critical["airspeed_kt"],
                 "stable": bool(critical["max_real_part"] <= limit and not untrimmed),
                 "model": "elastic blades on the wing modes at the rows' airspeeds "
                          "(rotornlp.stability.whirl_constraint)"}
        return entries, check

    def _build(self) -> EigenvalueGradient:
        """One EigenvalueGradient for every airspeed, q = (d, V, T) (module docstring)."""
        n = self.problem.design.n_design
        p = ca.SX.sym("p", n)
        props = self.model.blade.properties(design_with_free(self.problem, self.base, p))
        whirl = elastic_whirl_model(self.problem, props, self.data, parameters=p)
        cm = whirl.cm

        def bilinear(z, q, lam, v, w):
            a_mat, b_mat = whirl.pencil(z, q[n], q[n + 1], q[:n])
            (lr, li), (vr, vi), (wr, wi) = lam, v, w
            a_vr, a_vi = ca.mtimes(a_mat, vr), ca.mtimes(a_mat, vi)
            y_re = lr * a_vr - li * a_vi + ca.mtimes(b_mat, vr)
            y_im = lr * a_vi + li * a_vr + ca.mtimes(b_mat, vi)
            return ca.vertcat(ca.dot(wr, y_re) + ca.dot(wi, y_im),
                              ca.dot(wr, y_im) - ca.dot(wi, y_re))

        def residual(z, q):
            r = cm.residual(z, whirl.structure)
            return ca.substitute([r], [whirl.speed, whirl.thrust, whirl.parameters],
                                 [q[n], q[n + 1], q[:n]])[0]

        return EigenvalueGradient(bilinear, residual, cm.layout.n_states, n + 2)

    def gradient(self, system_key) -> _AtAirspeed:
        """The eigenvalue gradient of the coupled system of ``system_key`` (key(V)) with
        respect to the free design (the shared Functions are built on the first call, after
        an :meth:`evaluate` has fixed the thrusts)."""
        if self.thrusts is None:
            raise RuntimeError("ElasticWhirlRows.gradient before evaluate")
        if self._gradient is None:
            self._gradient = self._build()
        v = next(a for a in self.airspeeds_kt if key(a) == tuple(system_key))
        thrust = self.thrusts[self.airspeeds_kt.index(v)]
        return _AtAirspeed(self._gradient, np.array([v * KT, thrust]),
                           self.problem.design.n_design)

    def verdict(self, design, analysis) -> dict:
        """The full airspeed sweep of the elastic model (the problem's whirl_flutter block):
        the honest verdict of a design whose rows are met."""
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
    requirement = problem.whirl_flutter.requirement_kt
    rows = ElasticWhirlRows(problem, model, base, airspeeds=[requirement])

    def at(deg):
        design = design_with_free(problem, base, np.array([np.radians(deg)]))
        entries, _ = rows.evaluate(design, solve_analysis(problem, design, model))
        return design, entries[key(requirement)]

    design, (system, modes, z) = at(ply_deg)
    worst = max(modes, key=lambda m: m["real"])
    target = complex(worst["real"], worst["imag"])
    d0 = free_vector(problem, design)
    t0 = time.perf_counter()
    _, first, _ = rows.gradient(key(requirement)).evaluate(system, [target], z, d0)[0]
    t1 = time.perf_counter()
    rows.gradient(key(requirement)).evaluate(system, [target], z, d0)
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
