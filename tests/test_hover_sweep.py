"""Hover C_T/sigma sweep (results/make_hover_sweep.py) against independent references.

References, none of them rotornlp output:

* Blade-element profile power of a constant c_d0 in hover (e.g. Leishman, Principles of
  Helicopter Aerodynamics, 2nd ed., sec. 3.3): dC_P0 = (1/2) sigma(x) c_d0 x^3 dx with the local
  solidity sigma(x) = Q c(x) / (pi R), i.e. C_P0 = Q c_d0 / (2 pi R) int c(x) x^3 dx over the
  aerodynamic span (here with the drag along the relative wind, an extra sqrt(1 + lambda^2/x^2)).
  rotornlp's profile power is isolated as C_P(c_d0) - C_P(c_d0 = 0) at the same thrust.
* Momentum theory: the induced power of an actuator disk is at least the ideal
  C_T^1.5 / sqrt(2) (kappa >= 1), so F_M <= C_T^1.5/sqrt(2) / (C_T^1.5/sqrt(2) + C_P0), and
  as C_T -> 0 the profile term dominates and F_M falls like C_T^1.5.
* The test data file: F_M = C_T^1.5 / (sqrt(2) C_P) must hold for every tabulated row to the
  printed rounding (a transcription check of results/data/xv15_hover_test.csv).
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CD0 = 0.008  # paper Table 1 (problems/xv15.yaml airfoil.cd0)
OARF_RPM = 587.0  # the OARF test tip speed, 768 ft/s with R = 12.5 ft


def _load_script():
    spec = importlib.util.spec_from_file_location(
        "make_hover_sweep", ROOT / "results" / "make_hover_sweep.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def script():
    return _load_script()


@pytest.fixture(scope="module")
def points(script):
    """rotornlp hover at three C_T/sigma with the paper's c_d0 and with c_d0 = 0."""
    doc = script.hover_only_document()
    # the checks below are of the paper's model (constant c_d0 = CD0): thin airfoil
    doc["airfoil"]["model"] = "thin_airfoil"
    out = {}
    for ct_sigma in (0.04, 0.08, 0.16):
        out[ct_sigma] = (script.hover_point(ct_sigma, OARF_RPM, document=doc),
                         script.hover_point(ct_sigma, OARF_RPM, ["airfoil.cd0=0.0"],
                                            document=doc))
    return out


def test_blade_element_profile_power_reference_is_sigma_cd0_over_8(script):
    # the reference itself: uniform chord from the centre gives sigma c_d0 / 8 exactly
    chord = 0.356
    sigma = 3 * chord / (math.pi * 3.81)
    value = script.profile_power_coefficient(CD0, chord_r_R=(0.0, 1.0),
                                             chord_m=(chord, chord), root_r_R=0.0)
    assert value == pytest.approx(sigma * CD0 / 8.0, rel=1e-8)


@pytest.mark.parametrize("ct_sigma", [0.04, 0.08, 0.16])
def test_profile_power_matches_blade_element_integral(points, script, ct_sigma):
    with_drag, without = points[ct_sigma]
    assert with_drag["converged"] and without["converged"]
    # both trimmed to the same thrust (Newton trim to 1e-10)
    assert with_drag["CT"] == pytest.approx(without["CT"], rel=1e-9)
    profile = with_drag["CP"] - without["CP"]
    lam = math.sqrt(with_drag["CT"] / 2.0)  # uniform momentum inflow, for the W factor
    reference = script.profile_power_coefficient(CD0, inflow_ratio=lam)
    # 2%: what the reference leaves out is second order: the axial component of the drag,
    # D sin(phi), removes thrust that extra collective must restore (+ induced power about
    # 1.5 (c_d0/c_l) phi C_Pi, ~1% of C_P0 at C_T/sigma 0.16, less below), the non-uniform
    # inflow in W (the uniform-lambda factor itself is only +0.7% at 0.16), and the small
    # change of elastic twist with the drag loads (observed: +0.4% to +0.9%). A drag term
    # off by 5%, drag applied with W^2 along the chord, or a lost r^3 weighting would fail.
    assert profile == pytest.approx(reference, rel=0.02)


def test_figure_of_merit_follows_modified_momentum_theory(points, script):
    """F_M = C_T^1.5/sqrt(2) / (kappa C_T^1.5/sqrt(2) + C_P0) with the blade-element C_P0.

    kappa is rotornlp's own induced-power factor from the c_d0 = 0 run (not independent); what
    is checked is that the drop of F_M at low thrust is the momentum-theory profile-power
    effect with the independent C_P0, that kappa >= 1 and that F_M stays under the kappa = 1
    bound."""
    merits = []
    for ct_sigma in (0.04, 0.08, 0.16):
        with_drag, without = points[ct_sigma]
        ct = with_drag["CT"]
        ideal = ct**1.5 / math.sqrt(2.0)
        kappa = without["CP"] / ideal
        # kappa >= 1 (actuator-disk minimum induced power, momentum theory); 0.2% allowance
        # for the 6-state Peters-He truncation of the inflow
        assert kappa >= 0.998
        profile = script.profile_power_coefficient(CD0, inflow_ratio=math.sqrt(ct / 2.0))
        expected = script.momentum_figure_of_merit(ct, profile, kappa=kappa)
        # 2% on C_P0 (see the profile-power test) moves F_M by 0.02 C_P0/C_P <= 0.7%
        # (C_P0/C_P = 0.36 at C_T/sigma 0.04, 0.07 at 0.16)
        assert with_drag["figure_of_merit"] == pytest.approx(expected, rel=0.008)
        bound = script.momentum_figure_of_merit(ct, script.profile_power_coefficient(CD0))
        assert with_drag["figure_of_merit"] <= bound
        merits.append(with_drag["figure_of_merit"])
    # profile power dominating at low thrust: F_M rises with C_T/sigma, steeply at first
    # (momentum theory with kappa = 1: +0.199 from 0.04 to 0.08, +0.104 from 0.08 to 0.16)
    assert merits[0] < merits[1] < merits[2]
    assert merits[1] - merits[0] > merits[2] - merits[1]


def test_test_data_figure_of_merit_consistent_with_ct_and_cp(script):
    rows = script.read_test_data()
    assert {(r["facility"], r["run"]) for r in rows} >= {("OARF", "14"), ("OARF", "15"),
                                                        ("WADC", "3")}
    checked = 0
    for row in rows:
        ct, cp, fm = row["CT"], row["CP"], row["FM"]
        if ct <= 0:
            continue  # F_M of negative thrust is undefined
        computed = ct**1.5 / (math.sqrt(2.0) * cp)
        # rounding of the printed values: C_T and C_P to 1e-6 (half a unit), F_M to 1e-4
        tolerance = computed * (1.5 * 0.5e-6 / ct + 0.5e-6 / cp) + 0.5e-4
        assert abs(fm - computed) <= tolerance, row
        checked += 1
    assert checked >= 50
