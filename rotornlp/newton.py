"""Damped Newton solver on CasADi residuals, with sparse exact Jacobians and continuation.

Used by every analysis (beam alone, one flight condition, both conditions): the residual
R(x, s) = 0 is solved for x at the continuation parameter s = 1 (s scales the loads, or
blends from an easy problem to the real one). Each Newton step solves J dx = -R with the
CasADi sparse Jacobian factorized by SuperLU; the step is damped by a backtracking line
search on ||R||_inf of the scaled residual. If a step fails, s is advanced in smaller steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


@dataclass
class NewtonResult:
    x: np.ndarray
    converged: bool
    iterations: int
    residual_norm: float
    history: list = field(default_factory=list)
    message: str = ""


def _sparse(jac: ca.DM) -> sp.csc_matrix:
    sparsity = jac.sparsity()
    rows, cols = sparsity.get_triplet()
    return sp.csc_matrix((np.array(jac.nonzeros()), (rows, cols)), shape=jac.shape)


class NewtonSolver:
    """Solve R(x, s) = 0 for x (scaled unknowns, scaled rows), s in [0, 1] continuation.

    residual: casadi Function (x, s) -> r, already in scaled variables and rows.
    """

    def __init__(self, residual: ca.Function):
        x = ca.SX.sym("x", residual.size1_in(0))
        s = ca.SX.sym("s")
        r = residual(x, s)
        self.residual = ca.Function("r", [x, s], [r])
        self.jacobian = ca.Function("j", [x, s], [ca.jacobian(r, x)])

    @classmethod
    def from_functions(cls, residual, jacobian) -> NewtonSolver:
        """A solver on given callables: residual(x, s) -> r and jacobian(x, s) -> dr/dx
        (CasADi sparse DM), e.g. rows of an NLP's Jacobian that already exists."""
        solver = cls.__new__(cls)
        solver.residual, solver.jacobian = residual, jacobian
        return solver

    def _newton(self, x, s, tol, max_iter, callback, history):
        r = np.array(self.residual(x, s)).ravel()
        norm = np.max(np.abs(r)) if r.size else 0.0
        for it in range(max_iter + 1):
            history.append((s, it, norm))
            if callback is not None:
                callback(s, it, norm)
            if not np.isfinite(norm):
                return x, False, it, norm
            if norm <= tol:
                return x, True, it, norm
            if it == max_iter:
                break
            jac = _sparse(self.jacobian(x, s))
            try:
                dx = spla.spsolve(jac, -r)
            except RuntimeError:
                return x, False, it, norm
            if not np.all(np.isfinite(dx)):
                return x, False, it, norm
            step = 1.0
            while step > 1e-4:
                x_try = x + step * dx
                r_try = np.array(self.residual(x_try, s)).ravel()
                n_try = np.max(np.abs(r_try))
                if np.isfinite(n_try) and n_try < (1 - 1e-4 * step) * norm:
                    break
                step *= 0.5
            else:
                # accept a full step anyway once: Newton may need to climb out of a kink
                x_try = x + dx
                r_try = np.array(self.residual(x_try, s)).ravel()
                n_try = np.max(np.abs(r_try))
                if not np.isfinite(n_try) or n_try > 10 * norm:
                    return x, False, it, norm
            x, r, norm = x_try, r_try, n_try
        return x, False, max_iter, norm

    def solve(self, x0, tol: float = 1e-10, max_iter: int = 50, steps: int = 1,
              max_halvings: int = 8, callback=None) -> NewtonResult:
        """Continuation from s = 1/steps to 1; a failed increment is halved up to max_halvings."""
        x = np.array(x0, dtype=float).ravel()
        history: list = []
        s_done = 0.0
        ds = 1.0 / max(int(steps), 1)
        halvings = 0
        total_it = 0
        while s_done < 1.0 - 1e-14:
            s_next = min(1.0, s_done + ds)
            x_new, ok, it, norm = self._newton(x, s_next, tol, max_iter, callback, history)
            total_it += it
            if ok:
                x, s_done = x_new, s_next
                continue
            halvings += 1
            if halvings > max_halvings:
                return NewtonResult(x, False, total_it, norm, history,
                                    f"Newton failed at continuation s={s_next:.4g}")
            ds /= 2
        r = np.array(self.residual(x, 1.0)).ravel()
        norm = float(np.max(np.abs(r))) if r.size else 0.0
        return NewtonResult(x, norm <= tol, total_it, norm, history,
                            "converged" if norm <= tol else "not converged")
