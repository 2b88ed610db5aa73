"""Stability as a constraint of the SAND optimum (rotornlp.stability.constraint, issue 6).

References (independent of the code under test):
* the bilinear forms w^H (lambda A + B) v, built from directional derivatives of the
  residuals, against the explicit pencils (lambda A + B) of collective_matrices and
  cyclic_matrices (Jacobian matrices of the same residuals, a second formulation);
* the design gradient of the tracked eigenvalue against central finite differences of
  re-trimmed post-checks (re-analysis by Newton at d +- h, then the cyclic system and its
  eigenvalues as in stability_check);
* the constrained optimum: the post-check (a fresh eigenanalysis, not the linearization)
  and the independent KKT certificate (rotornlp.kkt) of the last NLP.
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from paper_model import MAIN_OVERRIDES, PAPER_PROBLEM, PAPER_SET

from rotornlp.analysis import solve_analysis
from rotornlp.kkt import within
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem
from rotornlp.stability import (
    collective_matrices,
    cyclic_matrices,
    cyclic_system,
    modes,
    solve_steady_condition,
)
from rotornlp.stability.constraint import ROWS, post_check
from rotornlp.stability.linearize import collective_bilinear
from rotornlp.stability.multiblade import cyclic_bilinear

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"
# the scenarios below (critical mode, rows needed) were written for the earlier problem file:
# its 4-digit-envelope box and calibration, no tip loss (tests/paper_model.py)
#: the paper's undamped perturbation equations: the ply optimum is then unstable, the case the
#: sequential method exists for (with the default structural damping it is stable)
UNDAMPED = "constraints.stability.structural_damping.damping_ratio=0"


@pytest.fixture(scope="module")
def constrained():
    """The ply-only SAND optimum, its post-check and the stability-constrained re-solve."""
    problem = load_problem(PROBLEM, overrides=PAPER + MAIN_OVERRIDES + ["design.study=ply",
                                                                        UNDAMPED])
    sand = SandProblem(problem, linear_design_rows=ROWS)
    w0, baseline = sand.start_from_analysis()
    first = sand.solve(w0)
    assert first.success
    final, info = post_check(sand, first, enforce=True)
    return problem, sand, baseline, first, final, info


def test_bilinear_forms_equal_the_explicit_pencils(constrained):
    """Collective and cyclic (rotating and fixed frame) bilinear forms at the XV-15 hover
    optimum against w^H (lambda A + B) v of the explicit matrices, random complex v,
    w and lambda: the same numbers from two formulations (round-off, 1e-12 relative; a
    missing block or a wrong sign is O(1))."""
    problem, sand, _, first, _, _ = constrained
    cm = sand.model.conditions["hover"]
    z = ca.DM(first.states["hover"])
    structure = sand.model.blade.properties(first.design).structure
    rng = np.random.default_rng(6)
    lam = complex(-0.4, 75.0)
    cases = [(collective_matrices(cm, z, structure), collective_bilinear, {}),
             (cyclic_matrices(cm, z, structure)[:2], cyclic_bilinear, {}),
             (cyclic_matrices(cm, z, structure, frame="fixed")[:2], cyclic_bilinear,
              {"frame": "fixed"})]
    for (a_mat, b_mat), form, kwargs in cases:
        a_mat, b_mat = np.array(a_mat), np.array(b_mat)
        n = a_mat.shape[0]
        v = rng.normal(size=n) + 1j * rng.normal(size=n)
        w = rng.normal(size=n) + 1j * rng.normal(size=n)
        reference = np.conj(w) @ ((lam * a_mat + b_mat) @ v)
        value = np.array(form(cm, z, structure, (lam.real, lam.imag), (v.real, v.imag),
                              (w.real, w.imag), **kwargs)).ravel()
        assert abs(complex(value[0], value[1]) - reference) < 1e-12 * abs(reference)


def test_design_gradient_matches_retrimmed_finite_differences(constrained):
    """d Re(lambda)/d(ply angle) of the critical hover cyclic lag mode at the ply-only
    optimum (the gradient the first linearized row used: bilinear form, reverse AD and the
    implicit-function state term) against a central difference of re-trimmed post-checks
    (Newton on the hover residual with its trim row at d +- h from the SAND state, the
    cyclic system, its eigenvalue nearest the tracked one), h = 5e-4 rad.

    Error budget: the real part is strongly curved -- a 1-deg ply sweep of this mode gives
    Re = +0.0449, +0.0258, +0.0056, -0.0106 1/s at -1, 0, 1, 2 deg
    (results/stability_constrained.md), a third difference of 0.005 1/s per deg^3, i.e.
    |Re'''| ~ 1e3 /rad^3 -- so the truncation error h^2 |Re'''|/6 is ~4e-5 1/s per rad; the
    round-off of the re-trimmed eigenvalues (~1e-9 1/s) over 2h adds ~1e-6. Tolerance 2e-4
    relative (2.2e-4 1/s per rad, five times the budget); a gradient without the re-trimmed
    state term dz/dd would be -2.52 here instead of -1.11."""
    problem, sand, _, first, _, info = constrained
    row = info["stability_constraint"]["history"][1]["rows"][0]
    assert (row["condition"], row["system"], row["type"]) == ("hover", "cyclic", "lag")
    gradient = row["gradient"][0]
    cm = sand.model.conditions["hover"]
    target = complex(info["stability_constraint"]["unconstrained"]["max_real_part"],
                     row["frequency_per_rev"] * cm.operating.omega)

    def real_part(ply):
        props = sand.model.blade.properties(replace(first.design, ply_angle=ply))
        mass = float(props.blade_mass)
        z = solve_steady_condition(cm, props.structure, mass, z0=first.states["hover"])
        lam = np.array([complex(m["real"], m["imag"]) for m in modes(cyclic_system(
            cm, z, props.structure, mass))])
        return lam[int(np.argmin(np.abs(lam - target)))].real

    ply, h = float(first.design.ply_angle), 5e-4
    central = (real_part(ply + h) - real_part(ply - h)) / (2 * h)
    assert abs(gradient) > 0.5  # a real design sensitivity, not round-off
    assert gradient == pytest.approx(central, rel=2e-4)


def test_constrained_ply_optimum_is_stable_with_kkt_certificate(constrained):
    """The unconstrained ply-only optimum is unstable (hover cyclic lag mode, Re > 0); the
    stability-constrained optimum is stable by the post-check (every listed real part <= 0,
    whirl flutter above 360 kt), has the KKT certificate of the issue-5 gate, and costs
    objective: below the unconstrained optimum, above the baseline."""
    problem, sand, baseline, first, final, info = constrained
    block = info["stability_constraint"]
    assert block["unconstrained"]["max_real_part"] > 0
    # certified: a fixed point of the linearization with the trust region inactive
    assert block["status"] == "optimal" and info["stable"]
    last = block["history"][-1]
    assert not last["trust_region_active"] and last["step"] <= 1e-5 and last["kkt_within"]
    check = info["stability"]
    assert check["stable"]
    assert max(check[n]["max_real_part"] for n in ("hover", "cruise")) <= 0.0
    assert check["whirl_flutter"]["flutter_speed_kt"] >= 360.0
    assert final.status == "optimal"
    assert within(final.kkt, stationarity=1e-6, feasibility=1e-8, complementarity=1e-8)
    assert baseline.objective < final.objective < first.objective
    # the re-analysis of the constrained design from scratch (no SAND states) is the same
    # equilibrium: Newton to 1e-10 scaled, objective to 1e-8 relative
    again = solve_analysis(problem, final.design, sand.model)
    assert again.objective == pytest.approx(final.objective, rel=1e-8)


def test_linearized_row_is_active_and_second_order_accurate(constrained):
    """At the end the linearized row holds with equality (its multiplier is nonzero and the
    margin is at Ipopt's tolerance): the objective pulls the ply angle back toward the
    unstable optimum, so the stability row binds. The post-check real part of the tracked
    mode differs from the row's prediction by a second-order term, small against the change
    the row produced (10 %)."""
    problem, sand, _, first, final, info = constrained
    row_report = final.constraints["linear_design"]
    assert row_report["active"] and abs(row_report["margin_scaled"]) < 1e-7
    last = info["stability_constraint"]["history"][-1]
    after = last["rows_after"][0]
    assert after["mac"] > 0.99
    change = after["real_after"] - after["real_before"]
    assert abs(after["real_after"] - after["predicted"]) < 0.1 * abs(change)
    assert after["predicted"] == pytest.approx(info["stability_constraint"]
                                               ["target_real_part"], abs=1e-8)


@pytest.mark.parametrize("args, path", [
    (["--no-stability", "--enforce-stability"], "--enforce-stability"),
    (["--enforce-stability", "--strategy", "nested-fd"], "--enforce-stability"),
    (["--enforce-stability", "--analysis"], "--enforce-stability"),
    (["--no-stability", "--analysis"], "--no-stability"),
])
def test_cli_stability_flags_refused_where_meaningless(tmp_path, args, path):
    """Contradictory or meaningless stability flags are bad input: one line, exit 2,
    nothing written (checked before any solve)."""
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, *PAPER_SET,
                          "--out",
                          str(tmp_path / "x"), "--quiet", *args],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}:")
    assert not (tmp_path / "x").exists()


# ---- frequency placement (constraints.frequency_placement) -----------------------------------
def _placement_problem(margin=0.09, modes="[torsion 1]", conditions="[hover]"):
    return load_problem(PROBLEM, overrides=PAPER + MAIN_OVERRIDES + [
        "design.study=ply", UNDAMPED, "constraints.frequency_placement.enforce=true",
        f"constraints.frequency_placement.margin_per_rev={margin}",
        f"constraints.frequency_placement.modes={modes}",
        f"constraints.frequency_placement.conditions={conditions}"])


@pytest.fixture(scope="module")
def placement(constrained):
    """The sequential method with hover collective torsion 1 placed 0.09/rev away from an
    integer, started from the stability-constrained ply optimum (stable, max Re -5.6e-4
    1/s). Whirl flutter is not checked and the stability window is 1e-4 1/s (no stability
    rows unless a mode comes within 1e-4 of the limit): the placement row alone, for speed."""
    from rotornlp.stability.constraint import Options, StabilityConstraint

    _, sand, _, _, final, _ = constrained
    problem = _placement_problem()
    sand.update(problem)
    method = StabilityConstraint(sand, Options(whirl=False, window=1e-4))
    return problem, method, method.run(final)


def test_frequency_gradients_match_retrimmed_finite_differences(constrained, placement):
    """d Im(lambda)/d(ply angle) of the hover collective torsion 1 and lag 1 modes at the
    ply-only optimum (the gradient a placement row uses: the eigenvalue gradient of the
    pencil, imaginary part, with the re-trimmed state term) against central differences of
    re-trimmed eigenanalyses (Newton on the hover residual with its trim row at d +- h, the
    collective system, the eigenvalue nearest the tracked one), h = 5e-4 rad. Error budget:
    the frequencies are smooth in the ply angle (1-deg sweep: torsion 3.080, 3.081, 3.085
    /rev and lag 1.312, 1.318, 1.320 /rev at 0, 0.9, 2 deg), curvature ~0.3 /rev per rad^2
    -> third derivative O(1-10) rad/s per rad^3, truncation h^2 |f'''|/6 < 1e-5 rad/s per
    rad; eigenvalue round-off ~1e-8 rad/s over 2h = 1e-5. Tolerance 1e-3 rad/s per rad
    absolute plus 1e-4 relative."""
    from rotornlp.stability import collective_system as build
    from rotornlp.stability import named_mode

    _, sand, _, first, _, _ = constrained
    _, method, _ = placement
    d0 = np.array([float(first.design.ply_angle)])
    props = sand.model.blade.properties(first.design)
    cm = sand.model.conditions["hover"]
    z = np.asarray(first.states["hover"])
    system = build(cm, z, props.structure, float(props.blade_mass))
    mode_list = modes(system)
    targets = [complex(m["real"], m["imag"]) for m in
               (mode_list[named_mode(mode_list, t, 1)] for t in ("torsion", "lag"))]
    values = method.gradient_function(("hover", "collective")).evaluate(system, targets, z, d0)

    def imag(ply):
        p = sand.model.blade.properties(replace(first.design, ply_angle=ply))
        mass = float(p.blade_mass)
        zz = solve_steady_condition(cm, p.structure, mass, z0=first.states["hover"])
        lam_all = np.array([complex(m["real"], m["imag"])
                            for m in modes(build(cm, zz, p.structure, mass))])
        return np.array([lam_all[int(np.argmin(np.abs(lam_all - t)))].imag for t in targets])

    h = 5e-4
    central = (imag(d0[0] + h) - imag(d0[0] - h)) / (2 * h)
    for target, (lam, grad, consistency), fd in zip(targets, values, central, strict=True):
        assert abs(lam - target) < 1e-9 * abs(target) and consistency < 1e-8
        assert abs(np.imag(grad[0])) > 1.0  # a real design sensitivity (rad/s per rad)
        assert np.imag(grad[0]) == pytest.approx(fd, rel=1e-4, abs=1e-3)


@pytest.mark.xfail(strict=True, reason="known gap (issue 14): with the fixed-point termination "
                   "test the placement run ends not_converged within its re-solve budget; "
                   "strict, so the test fails once the method reaches a certified optimum")
def test_placement_moves_a_mode_out_of_the_margin_with_kkt_certificate(constrained, placement):
    """Hover collective torsion 1 at the stability-constrained ply optimum is 3.08/rev,
    inside a 0.09/rev margin of 3/rev. With constraints.frequency_placement enforced the
    sequential method (a placement row on the side above 3) ends at a design where a fresh
    post-check (modes named by type and order, not the linearization) puts it >= 0.09/rev
    away, the isolated rotor still stable, with the issue-5 KKT certificate of the last NLP
    and the placement row active (the objective pulls the ply angle back toward the
    unconstrained optimum): the post-check value equals the row's linearized prediction,
    margin + 1e-3, to a second-order term (< 1e-3 /rev, a tenth of the distance the row moved
    the mode)."""
    from rotornlp.stability import frequency_placement_report
    from rotornlp.stability.constraint import enforced, rows_needed

    _, _, baseline, _, final, stable_info = constrained
    problem, _, run = placement
    assert enforced(problem) and rows_needed(problem) == ROWS + 1
    before = frequency_placement_report(problem, stable_info["stability"])["modes"][0]
    assert before["nearest_integer_per_rev"] == 3 and before["distance_per_rev"] < 0.09
    assert run["status"] == "optimal"
    last = run["iterate"]
    check = last.check
    assert max(check[n]["max_real_part"] for n in ("hover", "cruise")) <= 0.0
    after = check["frequency_placement"]["modes"][0]
    assert after["name"] == "collective torsion 1" and after["satisfied"]
    assert after["distance_per_rev"] >= 0.09 and after["frequency_per_rev"] > 3.0
    assert run["frequency_placement"]["satisfied"]
    assert run["frequency_placement"]["modes"][0]["mac"] > 0.99  # the same mode, tracked
    placed = last.result
    assert placed.status == "optimal"
    assert within(placed.kkt, stationarity=1e-6, feasibility=1e-8, complementarity=1e-8)
    assert placed.constraints["linear_design"]["active"]
    assert baseline.objective < placed.objective < final.objective
    row = next(r for r in run["history"][-1]["rows_after"] if r.get("kind") == "placement")
    assert row["predicted"] == pytest.approx(row["target"], abs=1e-8)  # the row is active
    assert abs(row["real_after"] - row["predicted"]) < 1e-3
    assert -row["real_after"] == pytest.approx(after["distance_per_rev"], abs=1e-12)
    assert before["distance_per_rev"] + 0.005 < after["distance_per_rev"]


# ---- honest status (issue 14) ----------------------------------------------------------------
def test_iteration_limit_is_not_converged_with_the_best_stable_design(constrained):
    """One linearized re-solve moves the unstable ply optimum to a stable design whose rows
    were linearized elsewhere (the step is ~0.45 deg, not a fixed point): stopped there by
    max_iterations = 1 the method reports not_converged, never optimal, and carries that
    stable design as the reported one."""
    from rotornlp.stability.constraint import Options

    _, sand, _, first, _, _ = constrained
    sand.update(load_problem(PROBLEM, overrides=PAPER + MAIN_OVERRIDES + ["design.study=ply",
                                                                        UNDAMPED]))
    reported, info = post_check(sand, first, enforce=True, options=Options(max_iterations=1))
    block = info["stability_constraint"]
    assert block["status"] == "not_converged"
    assert "iteration limit" in block["reason"]
    assert info["stable"] and block["reported"].startswith("the best stable design")
    assert reported is not first and reported.objective < first.objective
    assert block["history"][-1]["step"] > 1e-5  # the stop was not at a fixed point


def test_known_unstable_optimum_is_not_reported_optimal(tmp_path):
    """The ply-only SAND optimum of the undamped (paper) perturbation equations is unstable:
    hover cyclic lag, Re = +0.0078 1/s (results/stability_constrained.md). Through the
    command line without --enforce-stability it is reported with status "unstable" and exit
    3, never "optimal"."""
    import json

    out = tmp_path / "unstable"
    # the paper's problem as posed (stability a post-check, undamped): tests/paper_model.py
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, "--out", str(out),
                          "--quiet", *PAPER_SET, "--set", "design.study=ply"],
                         capture_output=True, text=True, timeout=900)
    assert "Traceback" not in run.stderr, run.stderr
    result = json.loads((out / "result.json").read_text())
    assert run.returncode == 3 and result["status"] == "unstable"
    assert result["stability"]["hover"]["max_real_part"] > 0
    assert not result["stability"]["stable"]
