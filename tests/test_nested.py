"""Nested strategies (rotornlp.nested) against SAND, exact implicit gradients against finite
differences, and the scaling invariance of SAND.

Independent references: the SAND optimum is certified by its own KKT residuals (rotornlp.kkt),
the nested optimizer (scipy SLSQP) sees only converged analyses; the exact reduced gradients
(adjoint of the CasADi Jacobians) are compared with central differences of converged nested
analyses whose error is shown to be O(h^2) truncation.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from paper_model import PAPER_PROBLEM, PAPER_SET

from rotornlp.analysis import solve_analysis
from rotornlp.kkt import within
from rotornlp.nested import NestedProblem
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"


@pytest.fixture(scope="module")
def ply():
    problem = load_problem(PROBLEM, overrides=PAPER + ["design.study=ply"])
    sand = SandProblem(problem)
    w0, baseline = sand.start_from_analysis()
    optimum = sand.solve(w0)
    nested = NestedProblem(sand)
    return problem, sand, baseline, optimum, nested


def test_sand_and_nested_reach_the_same_ply_optimum(ply):
    """Ply angle only: SAND (Ipopt, KKT to 1e-10), nested-exact and nested-fd (SLSQP on
    converged analyses) find the same optimum.

    Tolerances. The reduced objective is smooth with curvature k ~ 2 per (scaled unit)^2
    (gradient 0.064 at the baseline, 0.031 scaled units from the optimum), d = ply / 0.5.
    nested-exact stops at SLSQP ftol 1e-12, stationarity <= ~1e-8: ply error ~ 1e-8 / k *
    0.5 ~ 3e-9 rad -> 1e-7 rad. nested-fd: the forward difference is biased by h F''/2 =
    1e-6 (h = 1e-6 scaled), shifting the stationary point by 1e-6 / k * 0.5 ~ 2.5e-7 rad ->
    1e-5 rad (40x margin, 10x tighter than issue 5's 1e-4 rad). The objective is stationary
    there, so its error is quadratic (k/2 (2.5e-7 / 0.5)^2 ~ 1e-13): 1e-9 relative for both.
    """
    _, _, baseline, optimum, nested = ply
    assert optimum.status == "optimal"
    assert within(optimum.kkt)
    start_ply = float(baseline.design.ply_angle)
    # the optimum is not the start: the test can tell a moved design from a stuck one
    assert abs(float(optimum.design.ply_angle) - start_ply) > 1e-2
    for strategy, ply_tol in (("nested-exact", 1e-7), ("nested-fd", 1e-5)):
        result = nested.solve(strategy)
        assert result.status == "optimal" and result.success, result.message
        assert result.slsqp["status"] == 0
        assert result.objective == pytest.approx(optimum.objective, rel=1e-9)
        assert abs(float(result.design.ply_angle) - float(optimum.design.ply_angle)) < ply_tol
        # KKT check of the nested point in the SAND NLP, exact derivatives: the residual rows
        # are the converged analysis (1e-13), stationarity from SLSQP's accuracy (FD: bias
        # 1e-6 scaled)
        kkt = result.kkt["scaled"]
        assert kkt["primal_infeasibility"] < 1e-10
        assert kkt["stationarity"] < (1e-7 if strategy == "nested-exact" else 5e-6)
        if strategy == "nested-fd":
            assert result.counts["analyses_fd"] >= result.counts["fd_gradients"] >= 1
            assert result.counts["adjoint_rhs"] == 0
        else:
            assert result.counts["analyses_fd"] == 0 and result.counts["adjoint_rhs"] > 0


def test_nested_reports_failure_when_slsqp_does_not_converge(ply):
    _, _, _, _, nested = ply
    result = nested.solve("nested-exact", maxiter=1)
    assert result.status == "failed" and not result.success
    assert result.slsqp["status"] == 9  # SLSQP: iteration limit reached


def test_exact_implicit_gradients_match_finite_differences():
    """All 73 variables, at a non-optimal design (baseline + a fixed random offset of up to
    0.05 in scaled units): dF/dd and dG/dd from the adjoint of the CasADi Jacobians against
    central differences of converged nested analyses.

    Central differences err by h^2 F'''/6; with h = 1e-4 the observed worst error is ~1e-8
    absolute (gradients up to 0.4), so 1e-6 relative to each row's largest entry is a 100x
    margin. That the difference is truncation and not a wrong gradient is checked by its
    order: from h = 1e-3 to 1e-4 the error must fall by ~100 (h^2), which a wrong exact
    gradient (error independent of h) would not do (checked on every 6th variable)."""
    problem = load_problem(PROBLEM, overrides=PAPER + ["design.study=all"])
    sand = SandProblem(problem)
    nested = NestedProblem(sand)
    start = nested.start()
    rng = np.random.default_rng(5)
    d = np.clip(start.d + 0.05 * rng.uniform(-1.0, 1.0, start.d.size),
                nested.lower, nested.upper)
    grad_f, jac_g = nested.exact_gradients(d)
    exact = np.vstack([grad_f, jac_g])
    assert np.max(np.abs(grad_f)) > 1e-2  # not a stationary point
    # the nested analysis at d is the project's analysis of that design
    point = nested.analyze(d)
    design = sand.numeric_design(np.concatenate([d, point.z]))
    analysis = solve_analysis(problem, design, sand.model)
    assert analysis.converged
    assert -point.f == pytest.approx(analysis.objective, rel=1e-10)

    def central(h, columns):
        out = exact.copy()
        for j in columns:
            step = np.zeros(d.size)
            step[j] = h
            a = nested.analyze(d + step, finite_difference=True)
            b = nested.analyze(d - step, finite_difference=True)
            out[:, j] = (np.concatenate([[a.f], a.g]) - np.concatenate([[b.f], b.g])) / (2 * h)
        return out

    row_scale = np.maximum(np.max(np.abs(exact), axis=1, keepdims=True), 1e-12)
    every = range(d.size)
    sample = range(0, d.size, 6)  # the order check on every 6th variable (all groups)
    error_fine = np.abs(central(1e-4, every) - exact)
    error_coarse = np.max(np.abs(central(1e-3, sample) - exact))
    assert np.max(error_fine / row_scale) < 1e-6
    # rows that depend on the states (objective, alpha, Tsai-Wu) are the adjoint's work
    assert nested.state_dependent.size >= 3
    assert 30.0 < error_coarse / np.max(error_fine[:, list(sample)]) < 300.0


def test_sand_optimum_is_invariant_to_variable_scaling(ply):
    """The ply optimum with the ply-angle scale multiplied by 7 and every condition state's
    scale by a random factor in [0.1, 10] (log-uniform) equals the default-scaled one.

    Both are KKT points to ~1e-10 scaled stationarity; with the curvature k ~ 2 of the
    reduced objective the ply angle can move by ~1e-10 / k * 0.5 ~ 3e-11 rad (observed
    7e-11), the objective by ~1e-12: 1e-8 rad and 1e-10 relative."""
    problem, sand, _, optimum, _ = ply
    rng = np.random.default_rng(11)
    factors = {name: np.exp(rng.uniform(np.log(0.1), np.log(10.0), cm.layout.n_states))
               for name, cm in sand.model.conditions.items()}
    scaled = SandProblem(problem, sand.model, design_scale_factors={"ply_angle": 7.0},
                         state_scale_factors=factors)
    assert scaled.d_scale[0] == pytest.approx(7.0 * sand.d_scale[0])
    w0, _ = scaled.start_from_analysis()
    result = scaled.solve(w0)
    assert result.status == "optimal" and within(result.kkt)
    # the unknowns Ipopt saw really differ
    name = scaled.condition_names[0]
    lo, hi = scaled.offsets[name]
    assert np.max(np.abs(result.w[lo:hi] / optimum.w[lo:hi] - 1.0)) > 1.0
    assert result.objective == pytest.approx(optimum.objective, rel=1e-10)
    assert abs(float(result.design.ply_angle) - float(optimum.design.ply_angle)) < 1e-8


def test_cli_time_limit_reports_best_feasible_never_optimal(tmp_path):
    """A time limit shorter than the first analysis: the run stops after evaluating the
    initial design, which is feasible, so that is the best feasible design; status
    time_limit, exit 3, no 'design' block (nothing is presented as an optimum)."""
    out = tmp_path / "cap"
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, *PAPER_SET,
                          "--out", str(out),
                          "--quiet", "--set", "design.study=ply", "--strategy", "nested-fd",
                          "--time-limit", "0.001"], capture_output=True, text=True, timeout=600)
    assert run.returncode == 3, run.stderr
    result = json.loads((out / "result.json").read_text())
    assert result["strategy"] == "nested-fd"
    assert result["status"] == "time_limit"
    assert "design" not in result and not result["conditions"]
    best = result["best_feasible"]
    assert best["max_violation"] <= 1e-8
    assert best["objective"] == pytest.approx(result["baseline"]["objective"], rel=1e-10)
    assert "Traceback" not in run.stderr


@pytest.mark.parametrize("args, path", [
    (["--time-limit", "5"], "--time-limit"),
    (["--strategy", "nested-fd", "--time-limit", "0"], "--time-limit"),
    (["--strategy", "nested-exact", "--analysis"], "--strategy"),
])
def test_cli_strategy_options_refused_where_meaningless(tmp_path, args, path):
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, *PAPER_SET,
                          "--out",
                          str(tmp_path / "x"), "--quiet", *args],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}:")
    assert not (tmp_path / "x").exists()
