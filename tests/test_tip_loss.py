"""Prandtl tip loss on top of Peters-He (rotornlp.aero.tip_loss): the factor against its closed
form and limits, exact derivatives against finite differences, the switch in the problem file,
and `tip_loss: none` reproducing the stored baseline (results/couplings.json on main, the
paper's model, computed before the tip-loss code existed)."""

from __future__ import annotations

import math
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

from rotornlp.aero.tip_loss import blade_inflow, prandtl_factor
from rotornlp.analysis import solve_analysis
from rotornlp.problem import load_problem, read_document

PROBLEM = "problems/xv15.yaml"

# results/couplings.json and results/pareto.json (main, commit 4f7215f): baseline hover F_M and
# cruise eta of the paper's model (no tip loss)
STORED_FIGURE_OF_MERIT = 0.8945975633059152
STORED_ETA = 0.8868470783639171


def test_factor_equals_closed_form():
    # F = (2/pi) acos(exp(-Q(1-r)/(2 r sin phi))), sin phi = lam/sqrt(lam^2 + r^2); the
    # sin-floor eps = 1e-3 changes sin phi by eps^2/(2 sin phi) relative: < 1e-4 for
    # sin phi >= 0.07, so 2e-4 relative covers it
    for r, lam in [(0.5, 0.07), (0.9, 0.08), (0.97, 0.7), (0.995, 0.1)]:
        sin_phi = lam / math.hypot(lam, r)
        exact = 2 / math.pi * math.acos(math.exp(-3 * (1 - r) / (2 * r * sin_phi)))
        assert prandtl_factor(r, lam, 3) == pytest.approx(exact, rel=2e-4)


def test_factor_limits():
    # inboard -> 1: 1 - F = (2/pi) exp(-f) + O(exp(-3f)); f = 1.5*0.8/(0.2*0.0995) = 60
    assert 1.0 - prandtl_factor(0.2, 0.02, 3) < 1e-20
    # at the tip -> 0 like (2/pi) sqrt(2 f): r = 1 - 1e-8, sin phi = 0.0995
    f = 1.5 * 1e-8 / ((1 - 1e-8) * 0.1 / math.hypot(0.1, 1 - 1e-8))
    assert prandtl_factor(1 - 1e-8, 0.1, 3) == pytest.approx(2 / math.pi * math.sqrt(2 * f),
                                                             rel=1e-3)
    # many blades -> 1 everywhere inside the tip (1 - F ~ (2/pi) exp(-f), f grows like Q)
    assert 1.0 - prandtl_factor(0.99, 0.07, 3000) < 1e-12
    # monotone: more blades, less loss; higher inflow (larger helix angle), more loss
    assert prandtl_factor(0.95, 0.07, 4) > prandtl_factor(0.95, 0.07, 3)
    assert prandtl_factor(0.95, 0.7, 3) < prandtl_factor(0.95, 0.07, 3)
    # even in the inflow (a windmilling wake is as leaky) and finite at zero inflow
    assert prandtl_factor(0.95, -0.3, 3) == pytest.approx(prandtl_factor(0.95, 0.3, 3),
                                                          rel=1e-15)
    assert 0.0 < prandtl_factor(0.95, 0.0, 3) <= 1.0
    with pytest.raises(ValueError):
        prandtl_factor(1.0, 0.1, 3)


@pytest.mark.parametrize("lam", [0.0, -0.05, 0.07, 0.8])
def test_blade_inflow_derivatives_match_finite_differences(lam):
    # central differences with h = 1e-6: truncation ~ h^2 f''' ~ 1e-10, rounding ~ 1e-16/h
    x = ca.SX.sym("x", 2)  # (lambda_disk, lambda_f)
    expr = blade_inflow(x[0], 0.97, x[1], 3, "prandtl")
    jac = ca.Function("j", [x], [ca.jacobian(expr, x)])
    hess = ca.Function("h", [x], [ca.hessian(expr, x)[0]])
    fun = ca.Function("f", [x], [expr])
    x0 = np.array([lam, 0.3 if lam < 0 else 0.0])
    h = 1e-6
    for k in range(2):
        e = np.zeros(2)
        e[k] = h
        fd = (float(fun(x0 + e)) - float(fun(x0 - e))) / (2 * h)
        assert float(jac(x0)[k]) == pytest.approx(fd, rel=1e-6, abs=1e-8)
        fd2 = (np.array(jac(x0 + e)).ravel() - np.array(jac(x0 - e)).ravel()) / (2 * h)
        assert np.allclose(np.array(hess(x0))[:, k], fd2, rtol=1e-5, atol=1e-5)
        assert np.all(np.isfinite(np.array(hess(x0))))


# the box and fixed-mass calibration of problems/xv15.yaml on main at 4f7215f (4-digit envelope),
# before results/make_baseline_box.py rebuilt them for the 64-series envelope
from paper_model import MAIN_BOX_HEIGHT, MAIN_DISTRIBUTED, MAIN_LUMPED, MAIN_WALLS  # noqa: E402


def main_problem(tip_loss: str = "none"):
    """problems/xv15.yaml with main's box, calibration and envelope (the paper's model with
    ``tip_loss='none'``)."""
    doc = read_document(PROBLEM)
    box = doc["section"]["box"]
    box["height_m"] = MAIN_BOX_HEIGHT
    box["wall_thickness_horizontal_m"] = box["wall_thickness_vertical_m"] = MAIN_WALLS
    doc["section"]["fixed_mass"]["distributed_kg_m"] = MAIN_DISTRIBUTED
    doc["section"]["fixed_mass"]["lumped"][0]["mass_kg"] = MAIN_LUMPED
    doc["constraints"]["box_inside_airfoil"]["thickness_form"] = "naca4"
    doc["inflow"]["tip_loss"] = tip_loss
    doc["airfoil"]["model"] = "thin_airfoil"
    return load_problem(doc)


def test_none_reproduces_the_stored_baseline():
    # the same equations as before the switch existed: only rounding (Newton converges to a
    # scaled residual < 1e-14), so 1e-10
    res = solve_analysis(main_problem("none"))
    assert res.conditions["hover"].outputs["figure_of_merit"] == pytest.approx(
        STORED_FIGURE_OF_MERIT, abs=1e-10)
    assert res.conditions["cruise"].outputs["eta"] == pytest.approx(STORED_ETA, abs=1e-10)


def test_bad_tip_loss_key_is_a_one_line_error():
    out = subprocess.run(
        [sys.executable, "-m", "rotornlp.solve", PROBLEM, "--check", "--set",
         "inflow.tip_loss=goldstein"], capture_output=True, text=True)
    assert out.returncode == 2
    assert "inflow.tip_loss" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_dynamic_residual_carries_the_tip_loss():
    # the stability stage linearizes dynamic_residual: with zdot = 0 it must equal the steady
    # residual with the tip loss (F evaluated from the current states, not frozen), and the
    # derived condition models (gimbal hub segment, other rotor speed) keep the switch
    from rotornlp.blade import baseline_design
    from rotornlp.model import RotorModel
    from rotornlp.stability.fan import condition_at_speed
    from rotornlp.stability.linearize import gimbal_condition

    problem = load_problem(PROBLEM)
    model = RotorModel(problem)
    cm = model.conditions["hover"]
    assert cm.tip_loss == "prandtl"
    props = model.blade.properties(baseline_design(problem))
    z = ca.DM(cm.initial_guess(props.structure))
    steady = np.array(cm.residual(z, props.structure)).ravel()
    dynamic = np.array(cm.dynamic_residual(z, ca.DM.zeros(z.numel()), props.structure)).ravel()
    assert np.allclose(steady, dynamic, rtol=1e-13, atol=1e-9)
    none = RotorModel(load_problem(PROBLEM, ["inflow.tip_loss=none"])).conditions["hover"]
    steady_none = np.array(none.residual(z, props.structure)).ravel()
    assert not np.allclose(steady, steady_none)  # the switch reaches the residual
    assert gimbal_condition(cm).tip_loss == "prandtl"
    assert condition_at_speed(cm, 50.0).tip_loss == "prandtl"
