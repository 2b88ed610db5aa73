"""SAND optimization: KKT certificate, re-analysis of the optimum, gradients vs the analysis.

The certificate is recomputed from (w, lam_g, lam_x) with fresh CasADi evaluations
(rotornlp.kkt), not read from Ipopt. The re-analysis solves the same residuals with the design
fixed by Newton from a different starting point (rigid-blade guess / design homotopy).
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
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"


@pytest.fixture(scope="module")
def ply_optimum():
    problem = load_problem(PROBLEM, overrides=PAPER + ["design.study=ply"])
    sand = SandProblem(problem)
    w0, baseline = sand.start_from_analysis()
    return problem, sand, baseline, sand.solve(w0)


def test_ply_only_optimum_has_kkt_certificate(ply_optimum):
    _, _, _, result = ply_optimum
    assert result.status == "optimal" and result.return_status == "Solve_Succeeded"
    # issue 5 gate: stationarity <= 1e-6 scaled, feasibility and complementarity <= 1e-8
    assert within(result.kkt, stationarity=1e-6, feasibility=1e-8, complementarity=1e-8)


def test_ply_optimum_is_not_worse_than_baseline(ply_optimum):
    _, _, baseline, result = ply_optimum
    assert result.objective >= baseline.objective - 1e-12


def test_reanalysis_reproduces_the_optimum(ply_optimum):
    problem, sand, _, result = ply_optimum
    analysis = solve_analysis(problem, result.design, sand.model)
    assert analysis.converged
    # the same residuals solved to 1e-10 (scaled) by Newton: objective to 1e-8 relative
    assert analysis.objective == pytest.approx(result.objective, rel=1e-8)


def test_newton_on_the_nlp_rows_matches_the_analysis_path(ply_optimum):
    """SandProblem.newton_analysis (Newton on the NLP's residual rows and Jacobian, the
    post-check's re-analysis) against rotornlp.analysis (its own graphs and scaling), both
    started 2% off the optimum's states so that Newton has to iterate. Both stop at a
    scaled residual <= 1e-10 with quadratic convergence (the last step is far below it):
    the converged states agree to 1e-9 relative (1e-10 scaled rows, conditioning of the
    beam/inflow Jacobian ~10) and F_M, eta to 1e-10."""
    problem, sand, _, result = ply_optimum
    start = {n: z * (1 + 0.02 * np.cos(np.arange(z.size))) for n, z in result.states.items()}
    ours = sand.newton_analysis(result.design, start)
    reference = solve_analysis(problem, result.design, sand.model, initial_states=start)
    assert ours.converged and reference.converged
    for name, ref in reference.conditions.items():
        mine = ours.conditions[name]
        assert mine.iterations >= 2 and ref.iterations >= 2
        scale = np.maximum(np.abs(ref.z), 1e-6 * np.max(np.abs(ref.z)))
        assert np.max(np.abs(mine.z - ref.z) / scale) < 1e-9
        assert mine.outputs["metric"] == pytest.approx(ref.outputs["metric"], abs=1e-10)
    assert ours.objective == pytest.approx(result.objective, rel=1e-8)


def test_objective_gradient_matches_nested_finite_differences(ply_optimum):
    """d objective / d ply angle of the nested analysis (central differences of converged
    analyses) equals the SAND reduced gradient at the optimum: zero (interior optimum), or
    the multiplier-weighted constraint gradient when a constraint is active."""
    problem, sand, _, result = ply_optimum
    ply = result.design.ply_angle
    active = [n for n, c in result.constraints.items() if c["active"]]
    h = 1e-4
    values = []
    for step in (-h, h):
        q = load_problem(PROBLEM, overrides=PAPER + [f"section.layup.ply_angle_deg="
                                             f"{float(np.degrees(ply + step))!r}"])
        values.append(solve_analysis(q).objective)
    gradient = (values[1] - values[0]) / (2 * h)
    # the ply-only optimum of the XV-15 problem is interior (no active constraint), so the
    # reduced gradient vanishes there
    assert active == []
    # central-difference truncation ~h^2 f''' ~ 1e-8 and Newton noise 1e-10/h ~ 1e-6; the
    # gradient at the baseline is ~1e-2 per rad, so this tells an optimum from a non-optimum
    assert abs(gradient) < 1e-4


def test_full_problem_cli_optimum_and_reanalysis(tmp_path):
    """The main job (problems/xv15.yaml as shipped: the 73 variables, section data, tip loss,
    strength everywhere, the guards, stability enforced): issue 14 asks that it ends exit 0
    "optimal" and stable, with its KKT certificate, the guards met and one equilibrium; and
    that a re-analysis of the stored design reproduces it."""
    out = tmp_path / "opt"
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM,
                          "--out", str(out),
                          "--quiet"], capture_output=True, text=True, timeout=600)
    assert "Traceback" not in run.stderr
    result = json.loads((out / "result.json").read_text())
    assert result["mode"] == "optimization"
    stability = result["stability"]
    worst = max(stability[n]["max_real_part"] for n in ("hover", "cruise"))
    assert run.returncode == 0, run.stderr
    assert result["status"] == "optimal"
    assert stability["stable"] and worst <= stability["max_real_part_limit"]
    assert stability["whirl_flutter"]["stable"]
    assert "## Aeroelastic stability" in (out / "report.md").read_text()
    assert len(result["design"]["twist_deg"]) == 12
    kkt = result["kkt"]["scaled"]
    assert kkt["stationarity"] <= 1e-6
    assert kkt["primal_infeasibility"] <= 1e-8
    assert kkt["complementarity"] <= 1e-8
    for name in ("blade_mass", "thin_wall_ratio", "box_inside_airfoil", "alpha_075_hover"):
        assert name in result["constraints"]
    # issue 14: a blade an engineer would build -- strength everywhere, the guards hold
    # (limits of problems/xv15.yaml, Ipopt's feasibility 1e-8 on scaled rows), one
    # equilibrium (re-analysis from the rigid-blade start, 1e-6 on the objective)
    for c in ("hover", "cruise"):
        assert result["constraints"][f"tsai_wu_{c}"]["value"] <= 1.0 + 1e-8
        assert "element" in result["constraints"][f"tsai_wu_{c}"]["location"]
        twist = np.abs(result["conditions"][c]["elastic_twist"]["deg"])
        assert twist.max() <= 15.0 * (1 + 1e-6)
        assert -10.0 - 1e-6 <= result["conditions"][c]["collective_deg"] <= 65.0 + 1e-6
    assert result["equilibrium"]["unique"]
    assert abs(result["equilibrium"]["difference"]) <= 1e-6
    re_out = tmp_path / "re"
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM,
                          "--analysis",
                          "--design-from", str(out / "result.json"), "--out", str(re_out),
                          "--quiet"], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    again = json.loads((re_out / "result.json").read_text())
    assert again["objective"] == pytest.approx(result["objective"], rel=1e-8)


def test_solver_failure_is_reported_not_presented(tmp_path):
    out = tmp_path / "fail"
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, *PAPER_SET,
                          "--out", str(out),
                          "--quiet", "--set", "design.study=ply",
                          "--set", "solver.ipopt.max_iter=1"],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 3
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "failed"
    assert "design" not in result and not result["conditions"]
    assert "stability" not in result  # no optimum, nothing to post-check
    assert "Traceback" not in run.stderr
