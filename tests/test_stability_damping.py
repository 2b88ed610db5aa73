"""Structural damping of the perturbation equations (constraints.stability.structural_damping,
rotornlp.beam.model) and the full-spectrum stability verdict (issue 14).

References:
* Stiffness-proportional (Kelvin-Voigt) damping C = mu K of an undamped linear system
  M x'' + K x = 0 keeps the undamped mode shapes (classical proportional damping, e.g.
  Meirovitch, Fundamentals of Vibrations, 2001, sec. 7.16): each mode of undamped frequency
  w_n gets lambda = -mu w_n^2 / 2 +- i w_n sqrt(1 - (mu w_n / 2)^2), zeta_n = mu w_n / 2.
  The discrete intrinsic beam without rotation or preload is such a system, so the relation
  holds to round-off for every discrete mode.
* tests/data/undamped_baseline_stability.json: the baseline block of results/stability.json
  as results/make_stability.py wrote it before the damping input existed (frozen there when
  results/stability.json was regenerated with the damping): the baseline's undamped
  eigenvalues, which damping_ratio: 0 must reproduce.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from paper_model import PAPER_PROBLEM

from rotornlp.beam import Beam, solve_steady, straight_beam_properties
from rotornlp.beam.analysis import default_scales, eigenvalues, linearize
from rotornlp.problem import load_problem
from rotornlp.stability import stability_check

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "xv15.yaml"


def _cantilever_spectrum(mu: float, n: int = 8):
    """Oscillatory eigenvalues (imag > 0, by frequency) of a non-rotating uniform cantilever
    (EI = m = L = 1, stiff axial, shear-rigid) with structural damping mu (s)."""
    compliance = np.diag([1e-7, 0.0, 0.0, 1.0, 1.0, 0.5])
    mass = np.diag([1.0, 1.0, 1.0, 2e-3, 1e-3, 1e-3])
    beam = Beam(n)
    props = dataclasses.replace(straight_beam_properties(n, 1.0, compliance, mass), damping=mu)
    state = solve_steady(beam, props)
    a_mat, b_mat = linearize(beam, props, state.x)
    x_scale, r_scale = default_scales(beam, props, (0, 0, 0))
    lam, _ = eigenvalues(a_mat * x_scale[None, :] / r_scale[:, None],
                         b_mat * x_scale[None, :] / r_scale[:, None])
    lam = lam[lam.imag > 1e-9]
    return lam[np.argsort(lam.imag)]


def test_stiffness_proportional_damping_gives_zeta_mu_omega_over_2():
    undamped = _cantilever_spectrum(0.0)[:6]
    assert np.max(np.abs(undamped.real)) < 1e-9 * np.max(np.abs(undamped))  # neutral
    omega = undamped.imag
    mu = 0.02  # zeta from 0.035 (first flap) to ~0.6 (sixth bending mode)
    damped = _cantilever_spectrum(mu)
    expected = -mu * omega**2 / 2 + 1j * omega * np.sqrt(1 - (mu * omega / 2) ** 2)
    for value in expected:
        nearest = damped[np.argmin(np.abs(damped - value))]
        # proportional damping is exact for the discrete system: round-off of the eigensolve
        assert abs(nearest - value) < 1e-8 * abs(value)


def test_damping_input_parsed_and_zero_means_none():
    problem = load_problem(PROBLEM)
    c = problem.constraints
    assert c.structural_damping_ratio == 0.01
    assert c.structural_damping == pytest.approx(2 * 0.01 / (2 * np.pi * 9.417), rel=1e-12)
    bare = load_problem(PROBLEM, ["constraints.stability.structural_damping.damping_ratio=0"])
    assert bare.constraints.structural_damping == 0.0


@pytest.fixture(scope="module")
def baseline_checks():
    damped = stability_check(load_problem(PROBLEM), whirl=False)
    bare = stability_check(load_problem(
        PROBLEM, ["constraints.stability.structural_damping.damping_ratio=0"]), whirl=False)
    # the paper's model, undamped: the problem results/stability.json was computed on
    paper = stability_check(load_problem(PROBLEM, PAPER_PROBLEM), whirl=False)
    return damped, bare, paper


def test_zero_damping_reproduces_the_undamped_eigenvalues(baseline_checks):
    _, _, bare = baseline_checks
    reference = json.loads((ROOT / "tests" / "data" / "undamped_baseline_stability.json")
                           .read_text())
    reference = reference["baseline"]["stability"]
    for condition in ("hover", "cruise"):
        for system in ("collective", "cyclic"):
            old = reference[condition][system]
            new = bare[condition][system]
            assert len(new) == len(old)
            for a, b in zip(old, new, strict=True):
                # same equations and eigensolver: round-off of the QZ/LU (|lambda| <= 8/rev)
                scale = abs(complex(a["real"], a["imag"]))
                assert abs(complex(a["real"], a["imag"]) - complex(b["real"], b["imag"])) \
                    < 1e-7 * scale + 1e-9
                assert a["type"] == b["type"]
    # the undamped baseline is the defect of issue 14: hover cyclic lag at +0.0019 1/s
    assert bare["hover"]["max_real_part_listed"] == pytest.approx(0.00187, abs=5e-5)
    assert not bare["stable"]
    # the verdict covers the whole spectrum: undamped, the stiff modes above 8/rev are
    # neutral to the eigensolver's accuracy (|Re|/|lambda| <= 1e-6, either sign), taken as 0
    for condition in ("hover", "cruise"):
        above = bare[condition]["spectrum_above_limit"]
        assert above["cyclic"]["numerically_neutral"] > 0
        assert abs(above["cyclic"]["max_relative_real_part_above_limit"]) <= 1e-6
    assert bare["hover"]["max_real_part"] == bare["hover"]["max_real_part_listed"]
    assert bare["cruise"]["max_real_part"] == 0.0  # listed modes all damped, the rest neutral


def test_default_damping_makes_the_baseline_stable_in_both_conditions(baseline_checks):
    damped, bare, _ = baseline_checks
    for condition in ("hover", "cruise"):
        entry = damped[condition]
        # every finite eigenvalue, the ones above 8/rev and the unresolved ones included
        assert entry["max_real_part"] < 0
        assert entry["max_real_part"] >= entry["max_real_part_listed"]
        lag = max((m for m in entry["cyclic"] if m["type"] == "lag"), key=lambda m: m["real"])
        # about 1 % x f/f_ref on the elastic part of the lag stiffness: between 0.3 % and 1.3 %
        assert 0.003 < lag["damping_ratio"] < 0.013
        undamped = entry["without_structural_damping"]
        assert undamped["max_real_part_listed"] == pytest.approx(
            bare[condition]["max_real_part_listed"], abs=1e-9)
    assert damped["stable"]
    assert not damped["stable_without_structural_damping"]


def test_unresolved_modes_are_flagged_and_counted(baseline_checks):
    damped, _, _ = baseline_checks
    hover = damped["hover"]
    coll = {(m["type"], round(m["frequency_per_rev"], 1)): m for m in hover["collective"]}
    # the first lag/flap/torsion cantilever modes have no node, the second flap mode one
    first = [m for m in hover["collective"] if m["type"] != "inflow"]
    assert first[0]["nodes"] == 0 and first[0]["resolved"]
    assert any(m["type"] == "flap" and m["nodes"] == 1 and m["resolved"] for m in coll.values())
    unresolved = hover["unresolved"]
    assert unresolved["count"] == len(unresolved["modes"]) > 0
    assert all(m["nodes"] > 12 / 4 for m in unresolved["modes"])
    # they count in the verdict: the largest real part covers them
    assert hover["max_real_part"] >= unresolved["max_real_part"]


def test_damped_eigenvalue_gradient_matches_retrimmed_finite_differences():
    """The design gradient the stability rows use (linearize.EigenvalueGradient: bilinear
    form of the damped pencil, reverse AD, re-trimmed state by the implicit function
    theorem) of the least-damped hover cyclic mode, ply + twist study at the baseline, with
    the default structural damping, against central differences of re-trimmed
    eigenanalyses (Newton on the hover residual with its trim row at d +- h e_k, the damped
    cyclic system, its eigenvalue nearest the tracked one), for the ply angle and the
    twist of element 6.

    Error budget: h = 1e-4 (rad); the truncation error h^2 |Re'''|/6 with |Re'''| ~ 1e3
    /rad^3 (the ply sweep of results/stability_constrained.md) is ~2e-6 1/s per rad, the
    Newton/eigensolve noise (~1e-9 1/s) over 2h ~5e-6; tolerance 1e-3 relative + 1e-4
    absolute (1/s per rad) against gradients of order 0.1-10."""
    from rotornlp.analysis import solve_analysis
    from rotornlp.blade import baseline_design, design_with_free, free_vector
    from rotornlp.model import RotorModel
    from rotornlp.stability import cyclic_system, modes, solve_steady_condition
    from rotornlp.stability.linearize import EigenvalueGradient
    from rotornlp.stability.multiblade import cyclic_bilinear

    problem = load_problem(PROBLEM, ["design.study=ply_twist"])
    model = RotorModel(problem)
    base = baseline_design(problem)
    analysis = solve_analysis(problem, base, model)
    cm = model.conditions["hover"]
    z0 = analysis.conditions["hover"].z
    d0 = free_vector(problem, base)

    def structure(p):
        return model.blade.properties(design_with_free(problem, base, p)).structure

    props = model.blade.properties(base)
    system = cyclic_system(cm, z0, props.structure, float(props.blade_mass))
    worst = max(modes(system), key=lambda m: m["real"])
    target = complex(worst["real"], worst["imag"])
    gradient = EigenvalueGradient(
        lambda zz, pp, lam, v, w: cyclic_bilinear(cm, zz, structure(pp), lam, v, w),
        lambda zz, pp: cm.residual(zz, structure(pp)), len(z0), len(d0))
    lam, grad, consistency = gradient(system, target, z0, d0)
    assert consistency < 1e-8 and abs(lam - target) < 1e-9 * abs(target)

    def real_part(p):
        props_p = model.blade.properties(design_with_free(problem, base, p))
        mass = float(props_p.blade_mass)
        z = solve_steady_condition(cm, props_p.structure, mass, z0=z0)
        values = np.array([complex(m["real"], m["imag"]) for m in modes(cyclic_system(
            cm, z, props_p.structure, mass))])
        return values[int(np.argmin(np.abs(values - target)))].real

    h = 1e-4
    for k in (0, 7):  # the ply angle; the twist of element 6 (after the ply angle)
        step = np.zeros_like(d0)
        step[k] = h
        central = (real_part(d0 + step) - real_part(d0 - step)) / (2 * h)
        assert abs(central) > 1e-2  # a real design sensitivity
        assert grad[k].real == pytest.approx(central, rel=1e-3, abs=1e-4)
