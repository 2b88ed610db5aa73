"""NACA 64-series envelope (rotornlp.section.geometry) against the tabulated ordinates, the
baseline box rule, and the fixed-mass calibration of problems/xv15.yaml."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from rotornlp.blade import BladeModel, baseline_design
from rotornlp.problem import load_problem
from rotornlp.section.geometry import (
    NACA64_ORDINATES,
    NACA64_STATIONS,
    airfoil_half_thickness,
    baseline_box,
    box_inside_airfoil_margins,
)

PROBLEM = "problems/xv15.yaml"
X = np.asarray(NACA64_STATIONS) / 100.0

# the earlier problem file (main at 4f7215f): box heights and walls built by the rule with the
# 4-digit envelope
MAIN_BOX_HEIGHT = [0.0940, 0.0721, 0.0616, 0.0557, 0.0498, 0.0439, 0.0397, 0.0355, 0.0314,
                   0.0273, 0.0233, 0.0192]
MAIN_WALLS = [0.00752, 0.00577, 0.00493, 0.00446, 0.00398, 0.00351, 0.00318, 0.00284, 0.00251,
              0.00218, 0.00186, 0.00154]


@pytest.mark.parametrize("ratio", sorted(NACA64_ORDINATES))
def test_naca64_envelope_matches_the_tables(ratio):
    # least-squares fit of 8 terms to 26 points: residual 0.0024 t at most (measured 0.0019-
    # 0.0024); 0.0025 t is 0.1 mm for t/c 0.12 on the 0.356 m chord, 5 % of the skin clearance
    table = np.asarray(NACA64_ORDINATES[ratio]) / 100.0
    fit = airfoil_half_thickness(X, 1.0, np.full(X.size, ratio), "naca64")
    assert np.max(np.abs(fit - table)) < 0.0025 * ratio
    # and it is the 64-series, not the 4-digit form: at the box front face (x = 0.10) the
    # 4-digit form is 21 % thicker
    assert airfoil_half_thickness(0.10, 1.0, ratio, "naca4") > 1.15 * table[7]


def test_naca64_thickness_scaling_between_tables():
    # The normalized shape y/t changes slowly with t/c, so interpolating it linearly between
    # tables is accurate: 64-010 from 64-009 and 64-012 (independent check, plain linear
    # interpolation of the tables themselves) misses the 64-010 table by < 1e-3 t ...
    y09, y10, y12 = (np.asarray(NACA64_ORDINATES[t]) / 100.0 / t for t in (0.09, 0.10, 0.12))
    w = (0.10 - 0.09) / (0.12 - 0.09)
    assert np.max(np.abs((1 - w) * y09 + w * y12 - y10)) < 1e-3
    # ... and the envelope at a t/c between tables lies between the bracketing normalized forms
    mid = airfoil_half_thickness(X[1:], 1.0, np.full(X.size - 1, 0.135), "naca64") / 0.135
    lo = airfoil_half_thickness(X[1:], 1.0, np.full(X.size - 1, 0.12), "naca64") / 0.12
    hi = airfoil_half_thickness(X[1:], 1.0, np.full(X.size - 1, 0.15), "naca64") / 0.15
    assert np.all(mid >= np.minimum(lo, hi) - 1e-12) and np.all(mid <= np.maximum(lo, hi) + 1e-12)


@pytest.mark.parametrize("ratio", [0.0876, 0.12, 0.20, 0.32])
def test_naca64_envelope_concave_over_the_spar_region(ratio):
    # corner checks suffice only where y_t is concave (module docstring)
    x = np.linspace(0.02, 0.65, 400)
    y = airfoil_half_thickness(x, 1.0, np.full(x.size, ratio), "naca64")
    assert np.all(np.diff(y, 2) < 0.0)


def test_margins_are_differentiable_in_the_box_size():
    # exact derivatives of the naca64 margins vs central differences (h = 1e-7 m on mm-size
    # margins: truncation ~ h^2 y''' ~ 1e-12)
    p = load_problem(PROBLEM)
    w, h = ca.SX.sym("w", 12), ca.SX.sym("h", 12)
    margins = box_inside_airfoil_margins(w, h, 0.0, p.chord, p.thickness_ratio, clearance=0.002,
                                         thickness_form="naca64")
    fun = ca.Function("m", [w, h], [ca.vec(margins)])
    jac = ca.Function("j", [w, h], [ca.jacobian(ca.vec(margins), w)])
    w0, h0 = np.asarray(p.box_width), np.asarray(p.box_height)
    e = np.zeros(12)
    e[8] = 1e-7
    fd = (np.array(fun(w0 + e, h0)) - np.array(fun(w0 - e, h0))).ravel() / 2e-7
    assert np.allclose(np.array(jac(w0, h0))[:, 8], fd, rtol=1e-6, atol=1e-8)


def test_rule_with_naca4_reproduces_the_earlier_box():
    p = load_problem(PROBLEM)
    old = baseline_box(p.chord, p.thickness_ratio, 0.002, "naca4")
    assert np.allclose(old["height_m"], MAIN_BOX_HEIGHT, atol=1e-12)
    assert np.allclose(old["wall_thickness_m"], MAIN_WALLS, atol=1e-12)
    assert np.allclose(old["width_m"], p.box_width, atol=1e-12)
    # that box violates the 64-series skin allowance at every element
    m64 = box_inside_airfoil_margins(old["width_m"], old["height_m"], 0.0, p.chord,
                                     p.thickness_ratio, clearance=0.002, thickness_form="naca64")
    assert np.all(m64[:, 0] < 0.0)


def test_problem_box_is_the_rule_with_naca64():
    p = load_problem(PROBLEM)
    assert p.constraints.box_thickness_form == "naca64"
    rule = baseline_box(p.chord, p.thickness_ratio, p.constraints.box_clearance, "naca64")
    assert np.allclose(p.box_width, rule["width_m"], atol=1e-12)
    assert np.allclose(p.box_height, rule["height_m"], atol=1e-12)
    assert np.allclose(p.wall_thickness_horizontal, rule["wall_thickness_m"], atol=1e-12)
    assert np.allclose(p.wall_thickness_vertical, rule["wall_thickness_m"], atol=1e-12)
    # inside the allowance: H = 0.95 H_max - d (floor, 0 <= d < 0.1 mm) leaves the front
    # corners (H_max - H)/2 = (1/0.95 - 1) H/2 + d/(2 0.95) beyond the 2 mm
    front = rule["margins"][:, 0]
    height = rule["height_m"]
    spare = (1.0 / 0.95 - 1.0) * height / 2.0
    assert np.all(front >= spare - 1e-12)
    assert np.all(front < spare + 1e-4 / (2 * 0.95))


def test_calibrated_baseline_meets_paper_table_1():
    # distributed masses written to 1e-5 kg/m over 3.48 m and the lumped mass to 1e-4 kg:
    # mass within 2e-4 kg, inertia within 1e-4 kg m^2 (M r^2 with r = 0.33 m)
    p = load_problem(PROBLEM)
    props = BladeModel(p).properties(baseline_design(p))
    assert float(props.blade_mass) == pytest.approx(47.48, abs=2e-4)
    assert float(props.autorotational_inertia) == pytest.approx(109.89, abs=1e-4)
