"""Section-data aerodynamics (rotornlp.aero.sections) against published section data, its
smoothness and exact derivatives, and the thin-airfoil path kept exactly.

Published references (shared/data/xv15_airfoils.md): Abbott & von Doenhoff, "Theory of Wing
Sections", App. IV, NACA 64-series at Re 3-9 million: lift slope 0.110-0.115 per deg, c_d,min
0.004-0.005 smooth and 0.008-0.010 with standard roughness, c_m,c/4 about -0.04 for the 64-2xx
sections, c_l,max 1.0-1.1 (6-8 %) and 1.5-1.6 (12-18 %).
"""

from __future__ import annotations

import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from rotornlp.aero.airfoil import section_loads
from rotornlp.aero.sections import (
    LOCK_OFFSET,
    coefficient_function,
    section_coefficients,
    section_data_loads,
)
from rotornlp.errors import ProblemError
from rotornlp.problem import load_problem
from rotornlp.rotor import Airfoil

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "xv15.yaml"


@pytest.fixture(scope="module")
def sections():
    problem = load_problem(PROBLEM, ["airfoil.model=section_data"])
    return {s.name: s for s in problem.airfoil.sections}


def curve(coeffs, alpha_deg, mach):
    f = coefficient_function(coeffs).map(np.size(alpha_deg))
    return [np.asarray(v).ravel() for v in f(np.radians(alpha_deg), mach)]


# ---- published section data ----------------------------------------------------------------
@pytest.mark.parametrize("name", ["64-118", "64-(1.5)12", "64-208"])
def test_lift_slope_and_zero_lift_angle(sections, name):
    # Abbott & von Doenhoff: 0.110-0.115 per deg for the 64-series at Re 3-9e6 (the scatter
    # of the published sections); the curve's slope at zero lift, M = 0
    s = sections[name]
    a0 = np.degrees(s.alpha0)
    cl = curve(s, np.array([a0 - 0.5, a0 + 0.5]), 0.0)[0]
    slope = (cl[1] - cl[0]) / 1.0
    assert 0.110 <= slope <= 0.115
    # zero-lift angle of a 64-series section of design c_l c_li: thin-airfoil theory of the
    # a = 1.0 mean line gives -c_li/(2 pi) rad; the boundary layer decambers the section, so a
    # viscous zero-lift angle lies up to ~40 % closer to zero, never beyond the theory value
    c_li = {"64-118": 0.1, "64-(1.5)12": 0.15, "64-208": 0.2}[name]
    theory = -np.degrees(c_li / (2 * np.pi))
    assert theory <= a0 <= 0.6 * theory


@pytest.mark.parametrize("name", ["64-(1.5)12", "64-208"])
def test_minimum_drag_between_smooth_and_rough(sections, name):
    # transition forced at 5 % chord (a full-scale blade): between A&vD's smooth minimum
    # (0.004) and standard roughness (0.010). The 18 % 64-118 at its lower Reynolds number
    # (2.8e6) gives 0.0103 and is not asserted against this 6-12 % range.
    alpha = np.linspace(-9, 9, 1801)
    cl, cd, _ = curve(sections[name], alpha, 0.0)
    assert 0.004 <= cd.min() <= 0.010
    # shape: the drag rises on both sides of its minimum, and at c_l ~ 1 (9 deg) it is more
    # than 20 % above it (profile drag rising with the angle, not eq. 12's constant)
    k = int(np.argmin(cd))
    assert np.all(np.diff(cd[k:]) > 0) and np.all(np.diff(cd[:k + 1]) < 0)
    assert cl[-1] > 0.9 and cd[-1] > 1.2 * cd.min()


def test_pitching_moment_of_the_64_2xx(sections):
    # about -0.04 (A&vD, 64-2xx); +-0.01 covers the Reynolds number and roughness scatter
    cm = curve(sections["64-208"], np.array([0.0, 2.0, 4.0]), 0.1)[2]
    assert np.all(np.abs(cm + 0.04) <= 0.01)


@pytest.mark.parametrize("name, low, high", [("64-208", 1.0, 1.1), ("64-(1.5)12", 1.5, 1.6),
                                             ("64-118", 1.5, 1.6)])
def test_maximum_lift_at_low_mach(sections, name, low, high):
    # A&vD: 1.0-1.1 for 6-8 %, 1.5-1.6 for 12-18 % (smooth, Re 6e6)
    # on the stall plateau, before the flat-plate blend (|alpha - alpha0| <= 21 deg)
    alpha = np.degrees(sections[name].alpha0) + np.linspace(-21, 21, 4201)
    cl = curve(sections[name], alpha, 0.0)[0]
    assert low <= cl.max() <= high
    # it falls with Mach number (shock-induced separation) and never rises
    peaks = [curve(sections[name], alpha, m)[0].max() for m in (0.0, 0.3, 0.5, 0.7)]
    assert np.all(np.diff(peaks) < 0)


@pytest.mark.parametrize("name", ["64-(1.5)12", "64-208"])
def test_drag_divergence_mach_follows_korn(sections, name):
    # M_dd defined by d c_d / d M = 0.1 at fixed angle; Korn: M_dd = kappa - t/c - c_l/10.
    # Tolerance 0.005: the smooth (M - M_crit)_+ and the change of c_l with M along the
    # fixed angle (Prandtl-Glauert) shift the point by ~1e-3 (sections.py docstring)
    s = sections[name]
    alpha, mach = ca.SX.sym("a"), ca.SX.sym("M")
    cl, cd, _, _ = section_coefficients(s, alpha, mach)
    f = ca.Function("f", [alpha, mach], [cl, ca.jacobian(cd, mach)])
    for alpha_deg in (0.0, 2.0):
        a = np.radians(alpha_deg)
        lo, hi = 0.5, 0.94
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if float(f(a, mid)[1]) < 0.1 else (lo, mid)
        m_dd = 0.5 * (lo + hi)
        korn = s.korn_kappa - s.t_c - float(f(a, m_dd)[0]) / 10.0
        assert m_dd == pytest.approx(korn, abs=0.005)
        # Lock: at M_crit = M_dd - 0.108 the rise is negligible (< 1e-4)
        cd_crit = float(ca.Function("g", [alpha, mach], [cd])(a, m_dd - LOCK_OFFSET))
        cd_low = float(ca.Function("g", [alpha, mach], [cd])(a, 0.3))
        assert cd_crit - cd_low < 1e-4


# ---- smoothness and finiteness --------------------------------------------------------------
def _second_derivatives(coeffs):
    alpha, mach = ca.SX.sym("a"), ca.SX.sym("M")
    cl, cd, cm, _ = section_coefficients(coeffs, alpha, mach)
    out = []
    for c in (cl, cd, cm):
        h, _ = ca.hessian(c, ca.vertcat(alpha, mach))
        out += [h[0, 0], h[1, 1], h[0, 1]]
    return ca.Function("h", [alpha, mach], [ca.vertcat(cl, cd, cm, *out)])


def test_finite_with_derivatives_everywhere(sections):
    # alpha -180..180 deg, M 0..1.2: values, first and second derivatives finite
    for s in sections.values():
        f = _second_derivatives(s).map(181 * 25)
        a, m = np.meshgrid(np.radians(np.linspace(-180, 180, 181)), np.linspace(0, 1.2, 25))
        values = np.asarray(f(a.ravel(), m.ravel()))
        assert np.all(np.isfinite(values)), s.name


@pytest.mark.parametrize("mach", [0.2, 0.6, 0.8])
def test_second_derivatives_continuous_in_angle(sections, mach):
    # C2: the largest jump of d2c/dalpha2 between neighbouring samples halves when the spacing
    # halves (a jump in f'' would stay); dense over -180..180 deg through the stall and the
    # flat-plate blend
    s = sections["64-(1.5)12"]
    f = _second_derivatives(s)
    jumps = []
    for n in (20001, 40001):
        alpha = np.radians(np.linspace(-180, 180, n))
        v = np.asarray(f.map(n)(alpha, mach))
        jumps.append(np.max(np.abs(np.diff(v[3:, :], axis=1)), axis=1))
    ratio = jumps[1] / np.maximum(jumps[0], 1e-300)
    assert np.all(ratio < 0.6), ratio


@pytest.mark.parametrize("alpha_deg", [2.0, 12.0])
def test_second_derivatives_continuous_in_mach(sections, alpha_deg):
    # across the drag rise (Korn/Lock) and the Mach cap: M 0..1.2
    s = sections["64-208"]
    f = _second_derivatives(s)
    jumps = []
    for n in (12001, 24001):
        mach = np.linspace(0.0, 1.2, n)
        v = np.asarray(f.map(n)(np.radians(alpha_deg), mach))
        jumps.append(np.max(np.abs(np.diff(v[3:, :], axis=1)), axis=1))
    ratio = jumps[1] / np.maximum(jumps[0], 1e-300)
    assert np.all(ratio < 0.6), ratio


# ---- loads: derivatives, limits ---------------------------------------------------------------
RHO, CHORD, SOUND = 1.225, 0.3556, 340.3

POINTS = [  # W2, W3, Omega1, Vdot3, Omegadot1: attached, near stall, post-stall, high Mach,
    (150.0, -15.0, 0.4, 2.0, 3.0),  # reverse flow
    (120.0, -25.0, -0.3, -1.0, 2.0),
    (60.0, -40.0, 0.2, 0.5, -1.0),
    (290.0, -8.0, 0.1, 0.0, 0.0),
    (-80.0, 10.0, 0.0, 1.0, 0.0),
]


def _loads_function(coeffs):
    x = ca.SX.sym("x", 5)
    out = ca.vertcat(*section_data_loads(x[0], x[1], x[2], x[3], x[4], RHO, CHORD, coeffs,
                                         sound_speed=SOUND))
    return x, out


@pytest.mark.parametrize("point", POINTS)
def test_load_jacobian_and_hessian_against_finite_differences(sections, point):
    x, out = _loads_function(sections["64-(1.5)12"])
    jac = ca.Function("j", [x], [out, ca.jacobian(out, x)])
    weights = np.array([1.0, -0.7, 0.3, 0.0, 0.0, 0.5])  # a scalar combination for the Hessian
    scalar = ca.dot(ca.DM(weights), out)
    hess = ca.Function("h", [x], [ca.gradient(scalar, x), ca.hessian(scalar, x)[0]])
    x0 = np.array(point)
    value, exact = (np.asarray(v) for v in jac(x0))
    grad0, h_exact = (np.asarray(v) for v in hess(x0))
    step = 1e-5 * np.maximum(1.0, np.abs(x0))
    for k in range(5):
        up, down = x0.copy(), x0.copy()
        up[k] += step[k]
        down[k] -= step[k]
        fd = (np.asarray(jac(up)[0]) - np.asarray(jac(down)[0])).ravel() / (2 * step[k])
        # central differences: truncation ~ step^2 f''' and round-off ~ eps |f| / step
        scale = np.max(np.abs(value)) / step[k] * 1e-13 + 1e-6 * np.max(np.abs(exact[:, k]))
        assert np.allclose(exact[:, k], fd, atol=scale + 1e-9, rtol=1e-6)
        fd_h = (np.asarray(hess(up)[0]) - np.asarray(hess(down)[0])).ravel() / (2 * step[k])
        h_scale = np.max(np.abs(grad0)) / step[k] * 1e-13 + 1e-6 * np.max(np.abs(h_exact))
        assert np.allclose(h_exact[:, k], fd_h, atol=h_scale + 1e-9, rtol=1e-5)


def test_linear_range_reduces_to_eq_12(sections):
    # a section with no stall (c_l,max huge), alpha0 = 0, constant drag, no moment: the loads
    # are eq. 12's, to O(alpha^2) relative (c_l = a alpha_e against a sin(alpha_e) W_e/W)
    import dataclasses

    s = dataclasses.replace(sections["64-(1.5)12"], alpha0=0.0, cl_max=50.0, cl_min=-50.0,
                            cd_alpha2=0.0, cd_separation=0.0, alpha_cd_min=0.0, cm0=0.0,
                            korn_kappa=5.0)
    for alpha_deg in (1.0, 3.0, 6.0):
        w2, w3 = 150 * np.cos(np.radians(alpha_deg)), -150 * np.sin(np.radians(alpha_deg))
        new = np.array([float(v) for v in section_data_loads(
            w2, w3, 0.0, 0.0, 0.0, RHO, CHORD, s, sound_speed=SOUND)])
        old = np.array(section_loads(w2, w3, 0.0, 0.0, 0.0, RHO, CHORD, s.lift_slope, s.cd_min,
                                     sound_speed=SOUND))
        a = np.radians(alpha_deg)
        assert new[2] == pytest.approx(old[2], rel=a**2 / 3 + 1e-6)  # normal force
        assert new[1] == pytest.approx(old[1], rel=a**2 / 3 + 1e-6, abs=1e-9)


def test_thin_airfoil_path_is_the_paper_model():
    af = Airfoil(lift_slope=5.2, cd0=0.008, compressibility=True, mach_cap=0.95)
    rng = np.random.default_rng(3)
    for _ in range(20):
        w2, w3, om, vd, od = rng.normal(size=5) * [100, 20, 1, 5, 5] + [150, 0, 0, 0, 0]
        chord = 0.3556
        a = np.array(af.loads(0.7, w2, w3, om, vd, od, RHO, chord, SOUND), dtype=float)
        b = np.array(section_loads(w2, w3, om, vd, od, RHO, chord, 5.2, 0.008,
                                   sound_speed=SOUND, mach_cap=0.95), dtype=float)
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12)


def test_spanwise_blend_by_thickness(sections):
    problem = load_problem(PROBLEM, ["airfoil.model=section_data"])
    from rotornlp.model import rotor_airfoil

    af = rotor_airfoil(problem)
    tip, s12 = sections["64-208"], sections["64-(1.5)12"]
    mid = af.sections.at_station(0.9)  # t/c 0.10, half way between 0.12 and 0.08
    assert mid.t_c == pytest.approx(0.10, abs=1e-12)
    assert mid.cd_min == pytest.approx(0.5 * (tip.cd_min + s12.cd_min), rel=1e-12)
    assert af.sections.at_station(0.8).cm0 == pytest.approx(s12.cm0, rel=1e-12)


# ---- problem file ------------------------------------------------------------------------------
def test_bad_airfoil_input_names_the_path():
    with pytest.raises(ProblemError, match=r"airfoil\.model.*one of thin_airfoil"):
        load_problem(PROBLEM, ["airfoil.model=thin"])
    with pytest.raises(ProblemError, match=r"airfoil\.section_data\.sections\.64-208\.cd_min"):
        load_problem(PROBLEM, ["airfoil.model=section_data",
                               "airfoil.section_data.sections.64-208.cd_min=-0.1"])


# ---- the rotor --------------------------------------------------------------------------------
def test_paper_model_setting_reproduces_the_stored_baseline(tmp_path):
    # reference: results/pareto.json (baseline F_M and eta of the stored studies, written on
    # main before the section-data model existed), not a re-run of this code. The paper's
    # model is the thin airfoil AND no tip loss, on the baseline box of that time (4-digit
    # envelope, its calibration): rotornlp.paper_model, one switch of the command line
    from rotornlp.solve import main

    stored = json.loads((ROOT / "results" / "pareto.json").read_text())["baseline"]
    out = tmp_path / "paper"
    assert main([str(PROBLEM), "--paper-model", "--analysis", "--quiet", "--out",
                 str(out)]) == 0
    conditions = json.loads((out / "result.json").read_text())["conditions"]
    assert conditions["hover"]["figure_of_merit"] == pytest.approx(stored["figure_of_merit"],
                                                                   abs=1e-8)
    assert conditions["cruise"]["eta"] == pytest.approx(stored["eta"], abs=1e-8)
