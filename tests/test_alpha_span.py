"""Angle-of-attack limits along the span (constraints.alpha_max_deg): the rows against an
independent evaluation, the NLP block and its worst-station report."""

from __future__ import annotations

import math

import bem_reference as bem
import numpy as np
import pytest
from test_tip_loss_bem import stiff_peters_he

from rotornlp.aero.tip_loss import prandtl_factor
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem

PROBLEM = "problems/xv15.yaml"


@pytest.mark.parametrize("name", ["hover", "cruise"])
def test_station_angles_equal_pitch_minus_inflow_angle(name):
    # stiff, unconed blade: alpha = theta(r) - atan((V + v_blade) / (Omega r)), v_blade =
    # v_disk / F. (1) With rotornlp's F the rest is independent kinematics: only the elastic
    # twist of the stiff blade remains (compliances x 1e-6: ~2e-7 rad). (2) With Prandtl's F
    # written independently (tests/bem_reference.py, no sin-phi floor): rotornlp's floor
    # eps = 1e-3 changes F by up to 1.5e-4 relative at the outermost hover station (sin phi
    # 0.04), i.e. alpha by 1.5e-4 x v_blade/(Omega r) < 3e-5 rad: 5e-5.
    ph = stiff_peters_he(name, "prandtl")
    cm = ph["model"]
    g, op = cm.geometry, cm.operating
    alpha = np.array(cm.angles_of_attack(ph["z"], ph["structure"])).ravel()
    r_R = cm.quadrature_radii
    radius = r_R * g.radius
    pitch = np.array([ph["pitch_law"](ph["collective"])(r) for r in radius])
    axial = op.airspeed + ph["lambda_disk"] * op.omega * g.radius
    independent_factor = np.array([bem.prandtl(r, g.radius, g.blades, u, op.omega * r)
                                   for r, u in zip(radius, axial, strict=True)])
    lambda_f = op.airspeed / (op.omega * g.radius)
    for factor, tolerance in ((prandtl_factor(r_R, lambda_f + ph["lambda_disk"], g.blades),
                               1e-6), (independent_factor, 5e-5)):
        v_blade = ph["lambda_disk"] * op.omega * g.radius / factor
        independent = pitch - np.arctan2(op.airspeed + v_blade, op.omega * radius)
        assert np.max(np.abs(alpha - independent)) < tolerance
    # the 0.75R value of the paper's constraint is the same function between the stations
    a075 = float(cm.angle_of_attack_at(ph["z"], ph["structure"], 0.75))
    assert min(alpha) <= a075 <= max(alpha)


def test_along_span_block_and_worst_station_report():
    # generous limits (feasible at the baseline; 25 deg is the upper bound the problem accepts
    # below 30) so that the block can be checked at the analysis start point
    problem = load_problem(PROBLEM, ["design.study=ply", "constraints.alpha_max_deg.hover=25",
                                     "constraints.alpha_max_deg.cruise=25"])
    assert problem.constraints.alpha_max["hover"] == pytest.approx(math.radians(25.0))
    sand = SandProblem(problem)
    w0, baseline = sand.start_from_analysis()
    g = np.array(sand.functions(w0)[1]).ravel()
    offset, rows = 0, {}
    for block in sand.blocks:
        k = int(np.size(block.lower))
        rows[block.name] = (g[offset:offset + k], block)
        offset += k
    for name in ("hover", "cruise"):
        values, block = rows[f"alpha_span_{name}"]
        stations = baseline.conditions[name].outputs["alpha_span"]
        assert values.size == len(stations["r_R"]) == 72  # 12 elements x 6 Gauss points
        assert np.allclose(np.degrees(values), stations["deg"], atol=1e-9)
        assert np.all(block.upper == math.radians(25.0))
    report = sand.constraint_report(w0, np.zeros(g.size))
    hover = report["alpha_span_hover"]
    worst = baseline.conditions["hover"].outputs["alpha_max_r_R"]
    assert hover["where"] == f"r/R {worst:.3f}"
    assert hover["value"] == pytest.approx(
        math.radians(baseline.conditions["hover"].outputs["alpha_max_deg"]), abs=1e-12)
    assert not hover["active"]


def test_bad_along_span_limit_is_a_one_line_error():
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "rotornlp.solve", PROBLEM, "--check", "--set",
         "constraints.alpha_max_deg.hover=45"], capture_output=True, text=True)
    assert out.returncode == 2
    assert "constraints.alpha_max_deg.hover" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    # off in the problem file (the paper's fixed-twist studies cannot meet it)
    assert load_problem(PROBLEM).constraints.alpha_max == {}
