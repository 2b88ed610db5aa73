"""Negative and positive tests of the independent KKT certificate (rotornlp.kkt, issue 14).

References:
* an analytic QP, min (x - 2)^2 + (y - 1)^2 s.t. x + y <= 2, 0 <= x, y <= 10: the KKT point
  is x = 1.5, y = 0.5 with multiplier lam_g = +1 on the active upper bound (CasADi sign:
  grad f + J^T lam_g + lam_x = 0, grad f = (-1, -1)) and lam_x = 0 -- by hand;
* the ply-only SAND optimum of the XV-15 problem (Ipopt Solve_Succeeded, certified by the
  issue-5 gate): the same certificate must reject it when the design is perturbed or the
  multipliers are zeroed or sign-flipped.
A certificate that cannot fail would pass all of them; each failure is asserted to exceed
the gate's threshold by orders of magnitude, the pass to stay below it.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pytest

from rotornlp.kkt import certificate, within


@dataclass
class _QP:
    """The analytic QP in the SandProblem interface the certificate reads."""

    lbg: np.ndarray
    ubg: np.ndarray
    g_scale: np.ndarray
    w_scale: np.ndarray

    def kkt_functions(self, w, lam_g):
        x = ca.SX.sym("x", 2)
        lam = ca.SX.sym("lam", 1)
        f = (x[0] - 2) ** 2 + (x[1] - 1) ** 2
        g = x[0] + x[1]
        fun = ca.Function("kkt", [x, lam], [ca.gradient(f, x), ca.jtimes(g, x, lam, True), g])
        return fun(w, lam_g)


QP = _QP(lbg=np.array([-np.inf]), ubg=np.array([2.0]), g_scale=np.ones(1), w_scale=np.ones(2))
LBW, UBW = np.zeros(2), np.full(2, 10.0)
W, LAM_G, LAM_X = np.array([1.5, 0.5]), np.array([1.0]), np.zeros(2)


def _residual(kkt):
    s = kkt["scaled"]
    return max(s["stationarity"], s["primal_infeasibility"], s["complementarity"],
               s["dual_infeasibility"])


def test_analytic_kkt_point_passes():
    kkt = certificate(QP, W, LAM_G, LAM_X, LBW, UBW)
    assert _residual(kkt) < 1e-14  # exact arithmetic on this QP
    assert within(kkt)


@pytest.mark.parametrize("case, w, lam_g, lam_x, measure", [
    # a feasible, interior-of-the-row perturbed point: stationarity AND complementarity fail
    ("perturbed design", W - 0.01, LAM_G, LAM_X, "stationarity"),
    ("zeroed multipliers", W, 0 * LAM_G, LAM_X, "stationarity"),
    ("sign-flipped multipliers", W, -LAM_G, LAM_X, "dual_infeasibility"),
    ("infeasible design", W + 0.01, LAM_G, LAM_X, "primal_infeasibility"),
])
def test_analytic_non_kkt_points_fail(case, w, lam_g, lam_x, measure):
    kkt = certificate(QP, w, lam_g, lam_x, LBW, UBW)
    assert not within(kkt), case
    # the gate is 1e-6 (stationarity) / 1e-8 / 1e-12: every failure is >= 1e-2
    assert kkt["scaled"][measure] >= 1e-2, case


@pytest.fixture(scope="module")
def ply_optimum():
    from rotornlp.nlp import SandProblem
    from rotornlp.problem import load_problem

    problem = load_problem("problems/xv15.yaml", overrides=["design.study=ply"])
    sand = SandProblem(problem)
    w0, _ = sand.start_from_analysis()
    result = sand.solve(w0)
    assert result.success
    lbw, ubw = sand.bounds()
    return sand, result, lbw, ubw


def test_sand_optimum_passes_and_non_kkt_points_fail(ply_optimum):
    sand, res, lbw, ubw = ply_optimum
    good = certificate(sand, res.w, res.lam_g, res.lam_x, lbw, ubw)
    assert within(good, stationarity=1e-6, feasibility=1e-8, complementarity=1e-8)
    # 1. perturbed design (the ply angle, scaled, moved by 1e-3 with the states kept): the
    #    equilibrium rows are violated by O(1e-3) scaled, far above the 1e-8 gate
    w = res.w.copy()
    w[0] += 1e-3
    bad = certificate(sand, w, res.lam_g, res.lam_x, lbw, ubw)
    assert not within(bad)
    assert bad["scaled"]["primal_infeasibility"] > 1e3 * 1e-8  # observed 9e-5
    assert bad["scaled"]["stationarity"] > 10 * 1e-6  # observed 6e-5
    # 2. zeroed multipliers: grad f alone is not zero on the states (the trim and objective
    #    rows need their multipliers): stationarity orders of magnitude above 1e-6
    bad = certificate(sand, res.w, 0 * res.lam_g, 0 * res.lam_x, lbw, ubw)
    assert not within(bad)
    assert bad["scaled"]["stationarity"] > 1e3 * 1e-6
    # 3. sign-flipped multipliers: grad f + J^T (-lam) + (-lam_x) = 2 grad f exactly up to
    #    the certified residual (5e-13 of |grad f| ~ 81), and the inequality multipliers that
    #    were nonzero now have the wrong sign (dual infeasibility above its 1e-12 gate)
    bad = certificate(sand, res.w, -res.lam_g, -res.lam_x, lbw, ubw)
    assert not within(bad)
    assert bad["scaled"]["stationarity"] == pytest.approx(
        2 * good["objective_gradient_norm"], rel=1e-9)
    assert bad["scaled"]["stationarity"] > 1e6 * 1e-6
