"""Nested analysis and design (the paper's way), for comparison with SAND.

The design d is the only optimization variable; at every design the analysis R(z, d) = 0 is
solved to convergence for the states z of every flight condition, and the optimizer (scipy
SLSQP, a sequential quadratic programming method) sees only the reduced functions

    F(d) = f(d, z(d)),   G(d) = g(d, z(d))

with exactly the objective, constraints and bounds of the SAND problem: every CasADi
expression here is taken from a ``rotornlp.nlp.SandProblem`` (its w layout, its scaled
residual blocks, its constraint blocks and bounds), split into
w = [d / d_scale, z / z_scale]; nothing of the physics is written again. The residual blocks
(``residual_<condition>``) are what the analysis solves; every other block (twist reference,
mass, inertia, thin-wall, box-in-airfoil, alpha(0.75R), Tsai-Wu) is a constraint of SLSQP.

Gradients, two strategies:

* ``nested-fd`` -- forward differences of the nested analysis (the paper: ADS with forward
  differences): dF/dd_j ~ (F(d + h e_j) - F(d)) / h, one extra converged analysis per design
  variable and design (backward where d + h e_j would leave the bounds). h = 1e-6 in the
  scaled design (O(1)) units: the analysis is polished to a residual near round-off
  (~1e-14 scaled), so the truncation error h F''/2 ~ 1e-6 (F'' ~ 2 in the ply problem)
  dominates the noise ~1e-14/h ~ 1e-8.
* ``nested-exact`` -- the implicit-function theorem with the exact CasADi Jacobians: for a
  function J(d, z(d)) with R(z, d) = 0,

      dJ/dd = J_d - J_z R_z^{-1} R_d = J_d - lambda^T R_d,   R_z^T lambda = J_z^T,

  one adjoint solve (one right-hand side with the same sparse LU of R_z) per function that
  depends on the states (objective, alpha(0.75R), Tsai-Wu rows); state-independent rows
  (mass, geometry) have J_z = 0 and need none.

The analysis at a design is Newton on the SAND's own scaled residual rows, with the exact
sparse Jacobian R_z (SuperLU) and a backtracking line search on ||R||_inf, started from the
states of the last converged design (warm start), then from the starting design's states,
and finally by a continuation in the design from the last converged one (or, before any,
rotornlp.analysis.solve_analysis: rigid-blade guess and design homotopy). A trial step of
SLSQP without a converged analysis (the steady state can end at a fold: R_z turns singular)
is returned as worse than the last converged point by 1 in the objective, so SLSQP's line
search backtracks; a gradient requested there ends the run as failed.
Converged: ||R||_inf (scaled) <= solver.analysis.tol; it is then polished by at most three
more Newton steps toward 1e-13 so finite differences are not polluted by the tolerance.

Several steady states. The nested analysis follows the branch continued from the previous
design; SAND moves design and states together and may end on another solution branch of the
same equations R(z, d) = 0. On the full XV-15 problem it does: at SAND's optimal design the
nested analysis (Newton from the baseline's states) converges to a different equilibrium with
a lower objective (0.90184 against 0.90206), and the SLSQP iterates run into a fold of the
steady state (smallest singular value of R_z 3e-7, against 2.6e-4 at the baseline) where the
analysis has no solution nearby: a hidden constraint the reduced problem cannot state.

A nested optimum is ``optimal`` only if SLSQP reports success (exit mode 0) and the final
analysis converged. Its KKT check is the SAND certificate (rotornlp.kkt.certificate) of the
full point w = [d, z(d)] with multipliers reconstructed from the reduced problem: SLSQP's
constraint multipliers, bound multipliers from the reduced gradient on variables at a bound
(the projected gradient; a sign-wrong one shows as dual infeasibility), and the residual
rows' multipliers from the adjoint R_z^T lam_R = -(grad_z f + g_z^T lam_g). The certificate is
evaluated with exact CasADi derivatives whatever the strategy, so it is independent of the
finite differences. A time limit stops the run and returns the best feasible design evaluated
so far with status ``time_limit`` (never ``optimal``).
"""

from __future__ import annotations

import json
import math
import resource
import subprocess
import sys
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import minimize

from rotornlp.analysis import solve_analysis
from rotornlp.blade import BladeDesign
from rotornlp.jsonio import jsonable
from rotornlp.kkt import certificate
from rotornlp.nlp import SandProblem

STRATEGIES = ("nested-fd", "nested-exact")
POLISH_TOL = 1e-13  # scaled residual the analysis is polished toward (round-off ~1e-15)


class AnalysisFailure(RuntimeError):
    """The nested analysis did not converge at a design SLSQP asked for."""


class _TimeLimit(Exception):
    """Raised inside an evaluation once the time limit is exceeded."""


@dataclass
class NestedResult:
    """Outcome of a nested optimization (fields as OptimizationResult where they overlap).

    status: "optimal" | "failed" | "time_limit"; w: the full SAND point [d, z(d)] (scaled) of
    the final design; best_feasible: {"d", "objective", "max_violation", "time_s"} of the best
    feasible design seen (None if none); counts: analyses (main / finite-difference), Newton
    iterations, adjoint right-hand sides, SLSQP iterations and evaluations."""

    strategy: str
    status: str
    success: bool
    slsqp: dict
    d: np.ndarray
    w: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    objective: float
    design: BladeDesign
    states: dict
    kkt: dict
    constraints: dict
    counts: dict
    timing: dict
    best_feasible: dict | None = None
    message: str = ""
    history: list = field(default_factory=list)


def _csc(matrix: ca.DM) -> sp.csc_matrix:
    rows, cols = matrix.sparsity().get_triplet()
    return sp.csc_matrix((np.array(matrix.nonzeros(), dtype=float).ravel(), (rows, cols)),
                         shape=matrix.shape)


@dataclass
class _Point:
    d: np.ndarray
    z: np.ndarray
    f: float
    g: np.ndarray
    residual_norm: float
    newton_iterations: int


class NestedProblem:
    """The reduced problem min F(d) s.t. G(d) of a SandProblem (see module docstring).

    ``d`` is always the scaled design w[:n_design] of the SandProblem; ``z`` the scaled states
    w[n_design:]."""

    def __init__(self, sand: SandProblem, fd_step: float = 1e-6):
        t0 = time.perf_counter()
        self.sand = sand
        self.problem = sand.problem
        self.fd_step = float(fd_step)
        self.n_d = sand.n_design
        self.n_z = sand.n_w - sand.n_design
        # rows of sand.g: residual blocks (solved by the analysis) and the rest (constraints)
        residual_rows, other_rows, offset = [], [], 0
        self.other_blocks = []
        for block in sand.blocks:
            k = int(np.size(block.lower))
            rows = list(range(offset, offset + k))
            offset += k
            if block.name.startswith("residual_"):
                residual_rows += rows
            else:
                other_rows += rows
                self.other_blocks.append(block)
        self.residual_rows = np.array(residual_rows, dtype=int)
        self.other_rows = np.array(other_rows, dtype=int)
        if self.residual_rows.size != self.n_z:
            raise ValueError("the residual rows of the SAND problem do not match its states")
        self.refresh_bounds()
        # (d, z) Functions from the SAND expressions of w
        # (d, z, p) Functions from the SAND expressions of (w, p); p: the SAND's NLP
        # parameters (weights, trim targets, limits), read at every call
        d = ca.SX.sym("d", self.n_d)
        z = ca.SX.sym("z", self.n_z)
        p_sym = getattr(sand, "p_sym", None)
        if p_sym is None:
            p_sym = ca.SX.sym("p", 0)
        p = ca.SX.sym("p", p_sym.numel())
        g_all = sand.g
        residual = ca.vertcat(*[g_all[int(i)] for i in self.residual_rows])
        other = (ca.vertcat(*[g_all[int(i)] for i in self.other_rows]) if self.other_rows.size
                 else ca.SX.zeros(0))
        f_dz, r_dz, g_dz = ca.Function("split", [sand.w_sym, p_sym],
                                       [sand.f, residual, other])(ca.vertcat(d, z), p)
        self._residual = ca.Function("nested_residual", [d, z, p], [r_dz])
        self._residual_jacobian = ca.Function("nested_residual_jacobian", [d, z, p],
                                              [r_dz, ca.jacobian(r_dz, z)])
        self._outputs = ca.Function("nested_outputs", [d, z, p], [f_dz, g_dz])
        outputs = ca.vertcat(f_dz, g_dz)
        self._sensitivities = ca.Function(
            "nested_sensitivities", [d, z, p],
            [ca.jacobian(outputs, d), ca.jacobian(outputs, z), ca.jacobian(r_dz, d),
             ca.jacobian(r_dz, z)])
        # rows of [f; g] that depend on the states (need an adjoint solve)
        jz = ca.jacobian(outputs, z).sparsity()
        self.state_dependent = np.unique(np.array(jz.get_triplet()[0], dtype=int))
        self.tol = self.problem.solver.analysis_tol
        self.max_iter = self.problem.solver.analysis_max_iter
        self._cache: dict = {}
        self._warm: np.ndarray | None = None
        self._warm_d: np.ndarray | None = None
        self.start_analysis = None  # AnalysisResult of the initial design, once started
        self._start_z: np.ndarray | None = None
        self.reset_counts()
        self.build_time = time.perf_counter() - t0

    def refresh_bounds(self):
        """Take the SAND problem's current row bounds and design bounds (they are solve-time
        inputs there, e.g. after SandProblem.update); the SLSQP rows follow: equalities
        g = b, inequalities c(d) >= 0 from each finite bound."""
        self.lbg = self.sand.lbg[self.other_rows]
        self.ubg = self.sand.ubg[self.other_rows]
        self.lbw, self.ubw = self.sand.bounds()
        self.lower, self.upper = self.lbw[: self.n_d], self.ubw[: self.n_d]
        eq = np.isfinite(self.lbg) & np.isfinite(self.ubg) & (self.lbg == self.ubg)
        self.eq_rows = np.where(eq)[0]
        self.upper_rows = np.where(~eq & np.isfinite(self.ubg))[0]
        self.lower_rows = np.where(~eq & np.isfinite(self.lbg))[0]

    # ---- numeric evaluations at the SAND's current parameters ------------------------------
    def _parameters(self):
        return np.asarray(getattr(self.sand, "parameter_values", np.zeros(0)), dtype=float)

    def residual_function(self, d, z):
        """Scaled residual rows R(z, d) of every condition (SAND rows)."""
        return self._residual(d, z, self._parameters())

    def residual_jacobian(self, d, z):
        """(R, dR/dz), scaled."""
        return self._residual_jacobian(d, z, self._parameters())

    def outputs(self, d, z):
        """(f, g): the SAND objective -(K1 F_M + K2 eta) and its non-residual rows."""
        return self._outputs(d, z, self._parameters())

    def sensitivities(self, d, z):
        """(d[f; g]/dd, d[f; g]/dz, dR/dd, dR/dz), exact sparse CasADi Jacobians."""
        return self._sensitivities(d, z, self._parameters())

    # ---- counters --------------------------------------------------------------------------
    def reset_counts(self):
        self.counts = {"analyses": 0, "analyses_fd": 0, "newton_iterations": 0,
                       "analysis_fallbacks": 0, "analysis_failures": 0, "adjoint_rhs": 0,
                       "exact_gradients": 0, "fd_gradients": 0}

    # ---- the analysis ----------------------------------------------------------------------
    def _newton(self, d, z0):
        z = np.array(z0, dtype=float)
        r = np.array(self.residual_function(d, z)).ravel()
        norm = float(np.max(np.abs(r)))
        iterations, polish = 0, 0
        while True:
            if not np.isfinite(norm):
                return z, norm, iterations, False
            if norm <= self.tol:
                if norm <= POLISH_TOL or polish >= 3:
                    return z, norm, iterations, True
                polish += 1
            if iterations >= self.max_iter:
                return z, norm, iterations, norm <= self.tol
            r_dm, jac = self.residual_jacobian(d, z)
            r = np.array(r_dm).ravel()
            try:
                dz = spla.splu(_csc(jac)).solve(-r)
            except RuntimeError:
                return z, norm, iterations, norm <= self.tol
            iterations += 1
            step = 1.0
            while True:
                z_try = z + step * dz
                r_try = np.array(self.residual_function(d, z_try)).ravel()
                n_try = float(np.max(np.abs(r_try)))
                if np.isfinite(n_try) and n_try < (1 - 1e-4 * step) * norm:
                    break
                step *= 0.5
                if step < 1e-4:
                    # no decrease: converged to round-off, or stuck
                    return z, norm, iterations, norm <= self.tol
            z, norm = z_try, n_try

    def analyze(self, d, finite_difference: bool = False) -> _Point:
        """Converged states z(d) (scaled) and the reduced functions at scaled design d.

        Newton from the last converged design's states, then from the starting design's,
        then a continuation in the design from the last converged design (d moved in steps,
        halved on failure) or, before any design converged, rotornlp.analysis.solve_analysis.
        AnalysisFailure if none converges."""
        d = np.asarray(d, dtype=float).ravel()
        key = d.tobytes()
        if key in self._cache:
            return self._cache[key]
        self.counts["analyses_fd" if finite_difference else "analyses"] += 1
        z, norm, ok = None, math.inf, False
        for z0 in [s for s in (self._warm, self._start_z) if s is not None]:
            z, norm, it, ok = self._newton(d, z0)
            self.counts["newton_iterations"] += it
            if ok:
                break
        if not ok and self._warm is not None:
            self.counts["analysis_fallbacks"] += 1
            z, norm, ok = self._continuation(self._warm_d, self._warm, d)
        elif not ok:
            self.counts["analysis_fallbacks"] += 1
            design = self.sand.numeric_design(np.concatenate([d, np.zeros(self.n_z)]))
            analysis = solve_analysis(self.problem, design, self.sand.model)
            if analysis.converged:
                z0 = np.concatenate([analysis.conditions[n].z / self.sand.z_scales[n]
                                     for n in self.sand.condition_names])
                z, norm, it, ok = self._newton(d, z0)
                self.counts["newton_iterations"] += it
        if not ok:
            raise AnalysisFailure(f"the analysis did not converge at the design "
                                  f"d = {np.array2string(d, precision=6)} "
                                  f"(||R||_inf = {norm:.3e})")
        f, g = (np.array(v).ravel() for v in self.outputs(d, z))
        point = _Point(d.copy(), z, float(f[0]), g, norm, 0)
        if not finite_difference:
            self._warm, self._warm_d = z, d.copy()
        if len(self._cache) > 4 * (self.n_d + 2):
            self._cache.clear()
        self._cache[key] = point
        return point

    def _continuation(self, d_from, z_from, d_to, steps: int = 4, max_halvings: int = 4):
        """Newton along d(s) = d_from + s (d_to - d_from), s: 0 -> 1."""
        z, s_done, ds, halvings, norm = np.array(z_from), 0.0, 1.0 / steps, 0, math.inf
        while s_done < 1.0 - 1e-14:
            s_next = min(1.0, s_done + ds)
            z_new, norm, it, ok = self._newton(d_from + s_next * (d_to - d_from), z)
            self.counts["newton_iterations"] += it
            if ok:
                z, s_done = z_new, s_next
                continue
            halvings += 1
            if halvings > max_halvings:
                return z, norm, False
            ds /= 2
        return z, norm, True

    def start(self, d0=None) -> _Point:
        """Analysis of the starting design (default: the problem's initial design)."""
        if d0 is None:
            w0, self.start_analysis = self.sand.start_from_analysis()
            self._start_z = w0[self.n_d:]
            self._warm, self._warm_d = self._start_z, w0[: self.n_d]
            d0 = w0[: self.n_d]
        return self.analyze(d0)

    # ---- reduced functions -----------------------------------------------------------------
    def violation(self, g) -> float:
        """Largest violation of the (scaled) constraint rows g."""
        g = np.asarray(g, dtype=float)
        if g.size == 0:
            return 0.0
        return float(max(np.max(np.maximum(self.lbg - g, 0.0)),
                         np.max(np.maximum(g - self.ubg, 0.0))))

    def exact_gradients(self, d) -> tuple[np.ndarray, np.ndarray]:
        """(dF/dd, dG/dd) by the implicit-function theorem (module docstring), scaled units."""
        p = self.analyze(d)
        out_d, out_z, r_d, r_z = self.sensitivities(p.d, p.z)
        total = np.array(out_d, dtype=float)
        rows = self.state_dependent
        if rows.size:
            lu = spla.splu(_csc(r_z))
            out_z = _csc(out_z)[rows, :].toarray()
            adjoint = lu.solve(out_z.T, trans="T")  # R_z^T lambda = J_z^T, one rhs per row
            self.counts["adjoint_rhs"] += rows.size
            total[rows, :] -= (_csc(r_d).T @ adjoint).T
        self.counts["exact_gradients"] += 1
        return total[0, :], total[1:, :]

    def fd_gradients(self, d) -> tuple[np.ndarray, np.ndarray]:
        """(dF/dd, dG/dd) by forward differences of converged analyses (step fd_step)."""
        p = self.analyze(d)
        base = np.concatenate([[p.f], p.g])
        total = np.zeros((base.size, self.n_d))
        for j in range(self.n_d):
            h = self.fd_step
            if p.d[j] + h > self.upper[j]:
                h = -h
            dj = p.d.copy()
            dj[j] += h
            q = self.analyze(dj, finite_difference=True)
            total[:, j] = (np.concatenate([[q.f], q.g]) - base) / h
        self.counts["fd_gradients"] += 1
        return total[0, :], total[1:, :]

    # ---- SLSQP -----------------------------------------------------------------------------
    def slsqp_rows(self, g):
        """SLSQP's constraint rows of the scaled g: (inequalities >= 0: ubg - g on the
        upper rows, g - lbg on the lower rows; equalities g - lbg = 0)."""
        return (np.concatenate([self.ubg[self.upper_rows] - g[self.upper_rows],
                                g[self.lower_rows] - self.lbg[self.lower_rows]]),
                g[self.eq_rows] - self.lbg[self.eq_rows])

    def solve(self, strategy: str = "nested-exact", d0=None, time_limit: float | None = None,
              maxiter: int = 1000, ftol: float = 1e-12, feasibility_tol: float = 1e-8,
              progress=None) -> NestedResult:
        """Nested optimization from d0 (default: the problem's initial design).

        ftol is SLSQP's accuracy target (objective change, constraint violation sum, and
        gradient of the Lagrangian); ``progress(iteration, objective, violation, seconds)`` is
        called at every SLSQP iteration."""
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown nested strategy {strategy!r} (known: {STRATEGIES})")
        t0 = time.perf_counter()
        self.reset_counts()
        self.refresh_bounds()
        self._cache.clear()
        start = self.start(d0)
        t_start = time.perf_counter()
        deadline = None if time_limit is None else t0 + float(time_limit)
        method = self.exact_gradients if strategy == "nested-exact" else self.fd_gradients
        run = _SlsqpRun(self, start, method, deadline, feasibility_tol, t0, progress)
        status, message, slsqp, final_d, multipliers = self._minimize(run, maxiter, ftol,
                                                                       time_limit)
        t_solve = time.perf_counter()
        try:
            final = self.analyze(final_d)
        except AnalysisFailure as exc:
            final_d = run.best_or_start()
            final = self.analyze(final_d)
            status, message = "failed", str(exc)
        timing = {"build_s": self.sand.build_time + self.build_time,
                  "start_s": t_start - t0, "solve_s": t_solve - t_start}
        return self._nested_result(strategy, status, message, slsqp, final, multipliers, run,
                                   timing, t0)

    def _minimize(self, run: _SlsqpRun, maxiter: int, ftol: float, time_limit):
        """SLSQP on the reduced problem of ``run``: (status, message, the SLSQP summary, the
        final design, the SLSQP multipliers or None). A time limit or a failed analysis at an
        accepted step ends the run with the best feasible design so far (else the start)."""
        bounds = list(zip(self.lower, self.upper, strict=True))
        message, slsqp, final_d = "", {}, run.start.d
        try:
            run.evaluate(run.start.d)
            res = minimize(run.fun, run.start.d, jac=run.jac, method="SLSQP", bounds=bounds,
                           constraints=run.constraints(),
                           options={"maxiter": int(maxiter), "ftol": float(ftol)},
                           callback=run.callback)
            slsqp = {"status": int(res.status), "message": str(res.message),
                     "success": bool(res.success), "iterations": int(res.nit),
                     "function_evaluations": int(res.nfev),
                     "gradient_evaluations": int(res.njev)}
            final_d = np.asarray(res.x, dtype=float)
            multipliers = np.asarray(getattr(res, "multipliers", np.zeros(0)), dtype=float)
            status = "optimal" if res.success else "failed"
            if not res.success:
                message = f"SLSQP: {res.message} (exit mode {res.status})"
        except _TimeLimit:
            status = "time_limit"
            multipliers = None
            slsqp = {"status": None, "message": "stopped by the time limit", "success": False,
                     "iterations": len(run.history)}
            message = (f"time limit of {time_limit:g} s reached after {len(run.history)} SLSQP "
                       "iterations; the best feasible design so far is reported, not an optimum")
            final_d = run.best_or_start()
        except AnalysisFailure as exc:
            status, multipliers = "failed", None
            slsqp = {"status": None, "message": str(exc), "success": False,
                     "iterations": len(run.history)}
            message = str(exc)
            final_d = run.best_or_start()
        return status, message, slsqp, final_d, multipliers

    def _nested_result(self, strategy, status, message, slsqp, final: _Point, multipliers,
                       run: _SlsqpRun, timing: dict, t0: float) -> NestedResult:
        """NestedResult at the final converged point: the full SAND point with reconstructed
        multipliers, its KKT certificate, design, states and constraint report."""
        w, lam_g, lam_x = self.full_point(final, multipliers)
        kkt = certificate(self.sand, w, lam_g, lam_x, self.lbw, self.ubw)
        kkt["multipliers"] = ("SLSQP constraint multipliers; bound and residual-row multipliers "
                              "reconstructed (projected reduced gradient, adjoint)"
                              if multipliers is not None else "none (no SLSQP result)")
        design = self.sand.numeric_design(w)
        states = {name: w[lo:hi] * self.sand.z_scales[name]
                  for name, (lo, hi) in self.sand.offsets.items()}
        best = run.best
        if best is not None:
            best = {k: v for k, v in best.items() if k != "f"}
        return NestedResult(
            strategy=strategy, status=status, success=status == "optimal", slsqp=slsqp,
            d=final.d, w=w, lam_g=lam_g, lam_x=lam_x, objective=-final.f, design=design,
            states=states, kkt=kkt, constraints=self.sand.constraint_report(w, lam_g),
            counts=dict(self.counts), best_feasible=best, message=message,
            history=run.history,
            timing={**timing, "total_s": time.perf_counter() - t0})

    def full_point(self, point: _Point, multipliers=None):
        """(w, lam_g, lam_x) of the SAND NLP at a converged nested point (module docstring)."""
        sand = self.sand
        w = np.concatenate([point.d, point.z])
        lam_other = np.zeros(self.other_rows.size)
        if multipliers is not None and multipliers.size:
            # SLSQP: L = f - sum mult_i c_i, equalities first, then c = ub - g, c = g - lb
            meq = self.eq_rows.size
            n_up = self.upper_rows.size
            lam_other[self.eq_rows] -= multipliers[:meq]
            lam_other[self.upper_rows] += multipliers[meq: meq + n_up]
            lam_other[self.lower_rows] -= multipliers[meq + n_up:]
        out_d, out_z, r_d, r_z = self.sensitivities(point.d, point.z)
        out_d, out_z = _csc(out_d).toarray(), _csc(out_z)
        r_d, r_z = _csc(r_d), _csc(r_z)
        weights = np.concatenate([[1.0], lam_other])
        # residual rows: R_z^T lam_R = -(grad_z f + g_z^T lam_g)
        lam_r = spla.splu(r_z).solve(-(out_z.T @ weights), trans="T")
        reduced = out_d.T @ weights + r_d.T @ lam_r
        lam_d = np.zeros(self.n_d)
        at_bound = (np.abs(point.d - self.lower) <= 1e-9) | (np.abs(point.d - self.upper) <= 1e-9)
        lam_d[at_bound] = -reduced[at_bound]
        lam_g = np.zeros(sand.g.numel())
        lam_g[self.residual_rows] = lam_r
        lam_g[self.other_rows] = lam_other
        lam_x = np.concatenate([lam_d, np.zeros(self.n_z)])
        return w, lam_g, lam_x


# ---------------------------------------------------------------------------------------------
# benchmark: SAND vs nested in one run (registered in rotornlp.bench as "nested")
# ---------------------------------------------------------------------------------------------

BENCH_PROBLEM = "problems/xv15.yaml"
BENCH_STUDIES = ("ply", "ply_twist", "all")


class _SlsqpRun:
    """The reduced functions SLSQP calls in one nested solve and their bookkeeping: the time
    limit (checked at every analysis and gradient), the last converged point, the best
    feasible design (violation <= feasibility_tol) and the per-iteration history."""

    def __init__(self, nested: NestedProblem, start: _Point, gradient_method, deadline,
                 feasibility_tol: float, t0: float, progress=None):
        self.nested, self.start = nested, start
        self.gradient_method = gradient_method
        self.deadline, self.feasibility_tol, self.t0 = deadline, feasibility_tol, t0
        self.progress = progress
        self.history: list = []
        self.best: dict | None = None
        self.last = start
        self._gradient_cache: dict = {}

    def best_or_start(self) -> np.ndarray:
        return self.best["d"] if self.best is not None else self.start.d

    def check_time(self):
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise _TimeLimit()

    def evaluate(self, d) -> _Point:
        nested = self.nested
        try:
            p = nested.analyze(d)
        except AnalysisFailure:
            # a trial step SLSQP proposed has no converged analysis: report it as worse
            # than the last converged point by 1 (the objective is O(1)) so the line
            # search backtracks; a gradient there (an accepted step) fails the run
            nested.counts["analysis_failures"] += 1
            self.check_time()
            return _Point(np.asarray(d, dtype=float), self.last.z, self.last.f + 1.0,
                          self.last.g, math.inf, 0)
        self.last = p
        violation = nested.violation(p.g)
        if violation <= self.feasibility_tol and (self.best is None or p.f < self.best["f"]):
            self.best = {"d": p.d.copy(), "f": p.f, "objective": -p.f,
                         "max_violation": violation, "time_s": time.perf_counter() - self.t0}
        self.check_time()
        return p

    def gradient(self, d):
        """(dF/dd, dG/dd) of the strategy, cached for the last design."""
        self.check_time()
        key = np.asarray(d, dtype=float).tobytes()
        if key not in self._gradient_cache:
            self._gradient_cache.clear()
            self._gradient_cache[key] = self.gradient_method(d)
        return self._gradient_cache[key]

    def fun(self, d):
        return self.evaluate(d).f

    def jac(self, d):
        return self.gradient(d)[0]

    def ineq(self, d):
        return self.nested.slsqp_rows(self.evaluate(d).g)[0]

    def ineq_jac(self, d):
        jg = self.gradient(d)[1]
        return np.vstack([-jg[self.nested.upper_rows], jg[self.nested.lower_rows]])

    def eq(self, d):
        return self.nested.slsqp_rows(self.evaluate(d).g)[1]

    def eq_jac(self, d):
        return self.gradient(d)[1][self.nested.eq_rows]

    def constraints(self) -> list:
        nested = self.nested
        out = []
        if nested.upper_rows.size + nested.lower_rows.size:
            out.append({"type": "ineq", "fun": self.ineq, "jac": self.ineq_jac})
        if nested.eq_rows.size:
            out.append({"type": "eq", "fun": self.eq, "jac": self.eq_jac})
        return out

    def callback(self, intermediate_result):
        # SLSQP calls this with the iterate of the new major iteration (cached analysis)
        nested = self.nested
        p = self.evaluate(intermediate_result.x)
        failed = not np.isfinite(p.residual_norm)
        record = {"iteration": len(self.history) + 1,
                  "objective": math.nan if failed else -p.f,
                  "max_violation": math.nan if failed else nested.violation(p.g),
                  "seconds": time.perf_counter() - self.t0,
                  "analyses": nested.counts["analyses"] + nested.counts["analyses_fd"]}
        self.history.append(record)
        if self.progress is not None:
            self.progress(record["iteration"], record["objective"], record["max_violation"],
                          record["seconds"])


def _peak_rss_mb() -> float:
    """Peak resident set size of this process so far (MB; ru_maxrss is KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def bench_case(strategy: str, study: str, time_limit: float | None = None,
               problem_path: str = BENCH_PROBLEM) -> dict:
    """One benchmark case, meant to run in a fresh process (see ``benchmark_nested``):
    wall time from loading the problem to the certified result, evaluations, objective,
    the process's peak RSS and (nested) the objective history against wall time."""
    from rotornlp.problem import load_problem

    rss_imports = _peak_rss_mb()
    t0 = time.perf_counter()
    problem = load_problem(problem_path, overrides=[f"design.study={study}"])
    sand = SandProblem(problem)
    out = {"strategy": strategy, "study": study, "n_design": sand.n_design}
    if strategy == "sand":
        w0, _ = sand.start_from_analysis()
        solvers = []
        make_solver = sand.solver

        def capture(options=None):  # keep the nlpsol to read Ipopt's evaluation counts
            solvers.append(make_solver(options))
            return solvers[-1]

        sand.solver = capture
        result = sand.solve(w0)
        stats = solvers[-1].stats()
        evaluations = {key: int(stats.get(f"n_call_nlp_{key}", -1))
                       for key in ("f", "g", "grad_f", "jac_g", "hess_l")}
        out.update(status=result.status, objective=result.objective,
                   iterations=result.iterations, evaluations=evaluations,
                   kkt_stationarity=result.kkt["scaled"]["stationarity"],
                   ipopt_s=result.timing["solve_s"], solver_setup_s=result.timing["setup_s"],
                   ply_angle=float(result.design.ply_angle), history=[])
    else:
        nested = NestedProblem(sand)
        offset = time.perf_counter() - t0
        result = nested.solve(strategy, time_limit=time_limit)
        out.update(status=result.status, objective=result.objective,
                   iterations=result.slsqp.get("iterations"), evaluations=result.counts,
                   kkt_stationarity=result.kkt["scaled"]["stationarity"],
                   ply_angle=float(result.design.ply_angle),
                   best_feasible_objective=(result.best_feasible or {}).get("objective"),
                   history=[[offset + h["seconds"], jsonable(h["objective"]),
                             jsonable(h["max_violation"])] for h in result.history])
    out["wall_s"] = time.perf_counter() - t0
    out["peak_rss_mb"] = _peak_rss_mb()
    out["rss_after_imports_mb"] = rss_imports
    return out


def _run_case_subprocess(strategy, study, time_limit) -> dict:
    code = ("import json, sys; from rotornlp.nested import bench_case; "
            f"print('RESULT ' + json.dumps(bench_case({strategy!r}, {study!r}, "
            f"{time_limit!r})))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    for line in run.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[len("RESULT "):])
    raise RuntimeError(f"benchmark case {strategy}/{study} failed: {run.stderr[-2000:]}")


def time_to_reach(case: dict, target: float, rel: float = 1e-6,
                  feasibility_tol: float = 1e-8) -> float | None:
    """Wall time (s, from loading the problem) at which a nested run first had a feasible
    iterate within ``rel`` of ``target`` (the SAND objective); None if never."""
    for seconds, objective, violation in case["history"]:
        if (objective is not None and violation is not None and violation <= feasibility_tol
                and objective >= target - rel * abs(target)):
            return seconds
    return None


def run_benchmark(studies=BENCH_STUDIES, time_limit: float = 900.0, repeats: int = 3) -> dict:
    """Every (study, strategy) case, each in a fresh process, run one after the other; the
    nested strategies are capped at ``time_limit`` seconds on the full problem only. Every
    case except the (long) nested runs on the full problem is run ``repeats`` times,
    interleaved, and the run with the least wall time is kept (the least disturbed by other
    load; the work is deterministic)."""
    cases = {}
    for study in studies:
        for round_ in range(max(int(repeats), 1)):
            for strategy in ("sand", "nested-exact", "nested-fd"):
                if study == "all" and strategy != "sand" and round_ > 0:
                    continue
                cap = time_limit if study == "all" and strategy != "sand" else None
                case = _run_case_subprocess(strategy, study, cap)
                key = f"{study}/{strategy}"
                case["runs"] = cases.get(key, {}).get("runs", 0) + 1
                if key not in cases or case["wall_s"] < cases[key]["wall_s"]:
                    cases[key] = case
                else:
                    cases[key]["runs"] = case["runs"]
    return cases


def summarize(cases: dict, time_limit: float = 900.0) -> dict:
    """The printable table of ``run_benchmark``'s cases (see benchmark_nested)."""
    out: dict = {}
    studies = list(dict.fromkeys(key.split("/")[0] for key in cases))
    for study in studies:
        sand = cases[f"{study}/sand"]
        for strategy in ("sand", "nested-exact", "nested-fd"):
            case = cases[f"{study}/{strategy}"]
            tag = f"{study}/{strategy}"
            out[f"{tag}: status"] = case["status"]
            out[f"{tag}: objective"] = case["objective"]
            if case["status"] != "optimal" and case.get("best_feasible_objective") is not None:
                out[f"{tag}: best feasible objective"] = case["best_feasible_objective"]
            out[f"{tag}: wall s (best of {case.get('runs', 1)})"] = case["wall_s"]
            out[f"{tag}: peak RSS MB"] = case["peak_rss_mb"]
            ev = case["evaluations"]
            if strategy == "sand":
                out[f"{tag}: Ipopt iterations"] = case["iterations"]
                out[f"{tag}: Ipopt s (solver setup s)"] = (
                    f"{case['ipopt_s']:.3g} ({case['solver_setup_s']:.3g})")
                out[f"{tag}: Ipopt f/g/grad_f/jac_g/hess_l evals"] = "/".join(
                    str(ev[k]) for k in ("f", "g", "grad_f", "jac_g", "hess_l"))
            else:
                out[f"{tag}: SLSQP iterations"] = case["iterations"]
                out[f"{tag}: analyses (main + FD)"] = f"{ev['analyses']} + {ev['analyses_fd']}"
                out[f"{tag}: Newton iterations"] = ev["newton_iterations"]
                out[f"{tag}: adjoint right-hand sides"] = ev["adjoint_rhs"]
                out[f"{tag}: failed trial analyses"] = ev["analysis_failures"]
                reached = time_to_reach(case, sand["objective"])
                out[f"{tag}: s to SAND objective (1e-6 rel)"] = (
                    "never" if reached is None else reached)
            out[f"{tag}: KKT stationarity (scaled)"] = case["kkt_stationarity"]
        out[f"{study}: RSS after imports MB"] = sand["rss_after_imports_mb"]
        for strategy in ("nested-exact", "nested-fd"):
            case = cases[f"{study}/{strategy}"]
            ratio = case["wall_s"] / sand["wall_s"]
            capped = case["status"] == "time_limit"
            out[f"{study}: {strategy} / sand wall time"] = (
                f">= {ratio:.4g} (capped at {time_limit:g} s)" if capped else ratio)
            out[f"{study}: {strategy} / sand peak RSS"] = (
                case["peak_rss_mb"] / sand["peak_rss_mb"])
    return out


def benchmark_nested(studies=BENCH_STUDIES, time_limit: float = 900.0,
                     repeats: int = 3) -> dict:
    """SAND vs nested-exact vs nested-fd on the same problems, each case in a fresh process.

    Memory: peak RSS of the case's own process (getrusage(RUSAGE_SELF).ru_maxrss read at its
    end, MB), which counts CasADi's C++ allocations (tracemalloc would see only Python's);
    the RSS after imports is printed so the increment can be read. Wall time: from loading
    the YAML to the certified result, graph build and the analysis of the initial design
    included for every strategy. The nested strategies are capped at ``time_limit`` seconds
    on the full problem (then the ratio is a lower bound and the objective the best feasible
    one at the cap). Best of ``repeats`` runs except the nested ones on the full problem
    (run_benchmark)."""
    return summarize(run_benchmark(studies, time_limit, repeats), time_limit)
