"""Strength everywhere and the design guards of issue 14 (rotornlp.guards, rotornlp.nlp).

References: the Tsai-Wu rows against strength.py evaluated numerically on an independently
built Box at the converged stress resultants; the torsion-frequency estimate against the
closed form of a uniform cantilever and against an independent torsion-only finite-element
eigenproblem; the guards against the collapsed design the issue was filed on
(tests/data/collapsed_design.json: design and the states of its optimizer equilibrium).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import scipy.linalg
from paper_model import MAIN_OVERRIDES

from rotornlp.analysis import equilibrium_check, solve_analysis
from rotornlp.blade import baseline_design, design_from_dict
from rotornlp.errors import ProblemError
from rotornlp.guards import first_torsion_frequency, first_torsion_frequency_squared
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem
from rotornlp.section import Box, box_stiffness
from rotornlp.section.strength import beam_strains_from_resultants, box_tsai_wu

PROBLEM = "problems/xv15.yaml"
COLLAPSED = Path(__file__).parent / "data" / "collapsed_design.json"


@pytest.fixture(scope="module")
def sand():
    """The default problem (every guard, Tsai-Wu at every element) with the ply study (the
    same rows; fewer design columns) and its baseline start."""
    problem = load_problem(PROBLEM, overrides=["design.study=ply"])
    sand = SandProblem(problem)
    w0, analysis = sand.start_from_analysis()
    return problem, sand, w0, analysis


def _rows(sand, w, name):
    g = np.array(sand.functions(w)[1]).ravel()
    offset = 0
    for block in sand.blocks:
        k = int(np.size(block.lower))
        if block.name == name:
            return block, g[offset: offset + k]
        offset += k
    raise KeyError(name)


def test_default_problem_checks_strength_at_every_element(sand):
    problem, sandp, _, _ = sand
    assert problem.constraints.tsai_wu_elements == tuple(range(problem.n_elements))
    names = [b.name for b in sandp.blocks]
    for c in ("hover", "cruise"):
        for prefix in ("tsai_wu_", "elastic_twist_", "torsion_frequency_", "collective_075_"):
            assert prefix + c in names


def test_tsai_wu_rows_match_strength_module_at_every_element(sand):
    """Every row (element, wall, point, ply) equals strength.box_tsai_wu on a Box built here
    from the problem's numbers, with strains from box_stiffness and the converged F1, M1..M3
    of that element: the same formulas, two independent code paths -> 1e-9 relative."""
    problem, sandp, w0, analysis = sand
    for name in ("hover", "cruise"):
        block, values = _rows(sandp, w0, f"tsai_wu_{name}")
        cm = sandp.model.conditions[name]
        parts = cm.beam.unpack(ca.DM(analysis.conditions[name].z)[cm.layout.beam])
        expected = []
        for e in range(problem.n_elements):
            box = Box.from_layup(float(problem.box_width[e]), float(problem.box_height[e]),
                                 float(problem.wall_thickness_horizontal[e]),
                                 float(problem.wall_thickness_vertical[e]),
                                 problem.wall_layup(element=e),
                                 center=(float(problem.box_center_x2[e]), 0.0))
            stiffness = np.asarray(box_stiffness(problem.material, box), dtype=float)
            f = np.array(parts["F"])[:, e]
            m = np.array(parts["M"])[:, e]
            strains = beam_strains_from_resultants(stiffness, [f[0], m[0], m[1], m[2]])
            expected.append(np.asarray(box_tsai_wu(problem.material, box, strains)).ravel())
        expected = np.concatenate(expected)
        assert values.shape == expected.shape == (problem.n_elements * 12,)
        assert np.allclose(values, expected, rtol=1e-9, atol=1e-12)
        # the report names the worst row
        worst = int(np.argmax(values))
        assert block.labels[worst].startswith(f"element {worst // 12},")


def test_guard_row_jacobians_match_finite_differences(sand):
    """d(row)/dw of the Tsai-Wu and guard rows against central differences at the baseline
    start, along two random directions. Step 1e-4 in scaled w (O(1)): truncation
    O(h^2 f''') ~1e-8 per unit row; the rows' evaluation noise (~1e-13, the section stage and
    the 6x6 inverse) divided by h stays below that (measured: the error grows as h shrinks
    below 1e-5) -> agreement to 1e-6 relative, 1e-8 absolute."""
    _, sandp, w0, _ = sand
    rng = np.random.default_rng(14)
    names = ("tsai_wu_hover", "elastic_twist_cruise", "torsion_frequency_hover",
             "torsion_frequency_cruise", "collective_075_cruise")
    offset, picks = 0, []
    for block in sandp.blocks:
        k = int(np.size(block.lower))
        if block.name in names:
            picks.extend(range(offset, offset + k))
        offset += k
    jac = ca.Function("guard_jacobian", [sandp.w_sym, sandp.p_sym],
                      [ca.jacobian(sandp.g, sandp.w_sym)])
    J = np.array(jac(w0, sandp.parameter_values))[picks]
    h = 1e-4
    for _ in range(2):
        v = rng.standard_normal(sandp.n_w)
        v /= np.linalg.norm(v)
        gp = np.array(sandp.functions(w0 + h * v)[1]).ravel()[picks]
        gm = np.array(sandp.functions(w0 - h * v)[1]).ravel()[picks]
        fd = (gp - gm) / (2 * h)
        assert np.allclose(J @ v, fd, rtol=1e-6, atol=1e-8)


def test_torsion_frequency_uniform_cantilever_closed_form():
    """Uniform cantilever, k elements: the static-deflection Rayleigh quotient is exactly
    omega^2 = (5/2) GJ / (I_p L^2) (+ Omega^2 (i33 - i22)/I_p with the propeller moment at
    zero pitch), 0.66 % above the exact (pi/2)^2 = 2.467: 3-point Gauss is exact here."""
    gj, i22, i33, length, n = 2.0e4, 0.01, 0.05, 3.0, 6
    comp = np.zeros((6, 6))
    comp[3, 3] = 1.0 / gj
    mass = np.zeros((6, 6))
    mass[3, 3], mass[4, 4], mass[5, 5] = i22 + i33, i22, i33
    lengths = np.full(n, length / n)
    w2 = first_torsion_frequency_squared([ca.DM(comp)] * n, [ca.DM(mass)] * n, lengths, 0.0,
                                         np.zeros(n))
    assert w2 == pytest.approx(2.5 * gj / ((i22 + i33) * length**2), rel=1e-12)
    omega = 50.0
    w2r = first_torsion_frequency_squared([ca.DM(comp)] * n, [ca.DM(mass)] * n, lengths,
                                          omega, np.zeros(n))
    assert w2r - w2 == pytest.approx(omega**2 * (i33 - i22) / (i22 + i33), rel=1e-12)
    exact = np.pi / 2 * np.sqrt(gj / (i22 + i33)) / length
    assert np.sqrt(w2) / exact == pytest.approx(np.sqrt(2.5) / (np.pi / 2), rel=1e-12)


def test_torsion_frequency_baseline_against_finite_elements():
    """The baseline blade (tapered: GJ 46,000 -> 530 N m^2): the estimate is an upper bound of
    the torsion-only eigenvalue (linear FE, 40 sub-elements per element, the same GJ = 1/C44
    and I_p; converged to < 0.1 %) and within 5 % of it (Rayleigh with the static shape)."""
    problem = load_problem(PROBLEM)
    from rotornlp.model import RotorModel

    model = RotorModel(problem)
    structure = model.blade.properties(baseline_design(problem)).structure
    lengths = model.geometry.element_lengths
    gj = [1.0 / float(c[3, 3]) for c in structure.compliances]
    polar = [float(m[3, 3]) for m in structure.masses]
    sub = 40
    n = len(lengths) * sub
    K, M = np.zeros((n + 1, n + 1)), np.zeros((n + 1, n + 1))
    for e, length in enumerate(lengths):
        h = length / sub
        for k in range(sub):
            i = e * sub + k
            K[i:i + 2, i:i + 2] += gj[e] / h * np.array([[1, -1], [-1, 1]])
            M[i:i + 2, i:i + 2] += polar[e] * h / 6 * np.array([[2, 1], [1, 2]])
    fe = np.sqrt(scipy.linalg.eigh(K[1:, 1:], M[1:, 1:], eigvals_only=True)[0])
    estimate = first_torsion_frequency(structure.compliances, structure.masses, lengths, 0.0,
                                       np.zeros(len(lengths)))
    assert fe <= estimate <= 1.05 * fe


@pytest.fixture(scope="module")
def collapsed():
    # the collapsed design and its states were computed on the problem file of that time
    # (thin airfoil, no tip loss, its fixed-mass calibration: tests/paper_model.py), with the
    # guards of today's file on
    problem = load_problem(PROBLEM, overrides=MAIN_OVERRIDES)
    data = json.loads(COLLAPSED.read_text())
    return problem, data


def test_collapsed_design_violates_the_guards(collapsed):
    """The issue's design at its optimizer equilibrium: the torsion-frequency estimate is
    ~1/rev (< 2.5), the elastic twist is -146 deg (Rodrigues component beyond 2 tan(7.5 deg))
    and the collective 153 deg (> 65): each guard row is violated."""
    problem, data = collapsed
    full = SandProblem(problem)
    design = design_from_dict(problem, data["design"])
    w = np.zeros(full.n_w)
    from rotornlp.blade import free_vector

    w[: full.n_design] = free_vector(problem, design) / full.d_scale
    for name in full.condition_names:
        lo, hi = full.offsets[name]
        w[lo:hi] = np.asarray(data["states"][name]) / full.z_scales[name]
    report = full.constraint_report(w, np.zeros(full.lbg.size))
    for c in ("hover", "cruise"):
        # the estimate (f/rev)^2 below 2 (~1/rev), far under the file's limit
        assert report[f"torsion_frequency_{c}"]["value"] < 2.0
        assert report[f"torsion_frequency_{c}"]["margin_scaled"] < 0.0
        assert report[f"elastic_twist_{c}"]["margin_scaled"] < -1.0
        assert report[f"collective_075_{c}"]["margin_scaled"] < -0.9  # > 65 + 50 deg
    # the residuals hold there: it is the design's equilibrium, not a bad state
    _, res = _rows(full, w, "residual_hover")
    assert np.max(np.abs(res)) < 1e-8


def test_collapsed_design_has_a_second_equilibrium(collapsed):
    """From the rigid-blade start Newton reaches another hover steady state (collective
    ~120 deg instead of 153 deg): equilibrium_check says not unique."""
    problem, data = collapsed
    check = equilibrium_check(problem, design_from_dict(problem, data["design"]),
                              data["objective"])
    assert check["converged"] and not check["unique"]
    assert abs(check["difference"]) > 1e-5


def test_equilibrium_check_of_the_baseline_is_unique():
    problem = load_problem(PROBLEM)
    analysis = solve_analysis(problem)
    check = equilibrium_check(problem, analysis.design, analysis.objective)
    # the same residuals from the same guess: the same Newton iterate to round-off
    assert check["unique"] and abs(check["difference"]) < 1e-12


@pytest.mark.parametrize("override, path", [
    ("constraints.elastic_twist_max_deg=-5", "constraints.elastic_twist_max_deg"),
    ("constraints.elastic_twist_max_deg=abc", "constraints.elastic_twist_max_deg"),
    ("constraints.elastic_twist_max_deg={hover: 200}", "constraints.elastic_twist_max_deg.hover"),
    ("constraints.torsion_frequency_min_per_rev=0", "constraints.torsion_frequency_min_per_rev"),
    ("constraints.collective_075_range_deg=[60, 10]", "constraints.collective_075_range_deg"),
    ("constraints.collective_075_range_deg=[0, 1, 2]", "constraints.collective_075_range_deg"),
    ("constraints.collective_075_range_deg={cruise: [0, x]}",
     "constraints.collective_075_range_deg.cruise.1"),
])
def test_bad_guard_values_are_one_line_errors(override, path):
    with pytest.raises(ProblemError) as info:
        load_problem(PROBLEM, overrides=[override])
    assert info.value.path == path
    assert "\n" not in info.value.one_line()


def test_bad_guard_value_on_the_command_line_exits_2():
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, "--check", "--set",
                          "constraints.torsion_frequency_min_per_rev=-3"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr.strip().count("\n") == 0
    assert "constraints.torsion_frequency_min_per_rev" in run.stderr
    assert "Traceback" not in run.stderr


def test_rigid_start_goes_with_design_from():
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, "--analysis",
                          "--rigid-start"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr.strip() == "error: --rigid-start: goes with --analysis --design-from"
