"""The Python API (rotornlp.api): editing by dotted path, free/fix/bound, structure keys,
no rebuild on a number change, warm starts, results and their display.

Speed: the API mechanics do not depend on the inflow resolution, so these tests use the
XV-15 problem with 6 Peters-He states (--set inflow.radial_states=6) and the ply-only study:
one NLP build serves the whole module. The reference for "an updated NLP solves the same
problem" is a fresh build by the command-line job (rotornlp.run.run_optimization) of the
problem with the same overrides, not the API itself.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from paper_model import PAPER_PROBLEM

import rotornlp  # noqa: E402
from rotornlp import api  # noqa: E402
from rotornlp.errors import ProblemError  # noqa: E402
from rotornlp.problem import load_problem  # noqa: E402

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"
FAST = PAPER + ["inflow.radial_states=6", "design.study=ply"]


@pytest.fixture(scope="module")
def rotor():
    return rotornlp.load(PROBLEM, FAST)


@pytest.fixture(scope="module")
def optimum(rotor):
    return rotor.optimize()


# ---- editing -----------------------------------------------------------------------------
def test_get_and_set_by_dotted_path_in_file_units():
    rotor = rotornlp.load(PROBLEM, PAPER)
    assert rotor.get("conditions.hover.rpm") == 565
    assert rotor["section.layup.ply_angle_deg"] == 5.0
    rotor["conditions.hover.rpm"] = 500
    assert rotor.problem.condition("hover").omega == pytest.approx(500 * 2 * math.pi / 60)
    rotor.override("conditions.cruise.ct_sigma=0.05", "objective.weights.hover=0.7")
    assert rotor.problem.condition("cruise").ct_sigma == 0.05
    assert rotor.problem.objective.weights["hover"] == 0.7
    # the document of the file is not touched; get returns a copy
    value = rotor.get("conditions.hover")
    value["rpm"] = 1
    assert rotor.get("conditions.hover.rpm") == 500


def test_a_bad_edit_raises_and_leaves_the_problem_unchanged():
    rotor = rotornlp.load(PROBLEM, PAPER)
    before = rotor.document
    with pytest.raises(ProblemError) as err:
        rotor.set("conditions.hover.rmp", 500)  # typo: unknown path
    assert err.value.path == "conditions.hover.rmp" and "rpm" in err.value.message
    with pytest.raises(ProblemError) as err:
        rotor.set("conditions.hover.ct_sigma", -0.1)  # invalid value
    assert err.value.path == "conditions.hover.ct_sigma"
    assert rotor.document == before
    assert rotor.problem.condition("hover").ct_sigma == 0.13


def test_free_fix_bound_and_studies():
    rotor = rotornlp.load(PROBLEM, PAPER + ["design.study=ply"])
    rotor.free("twist")
    assert rotor.study == "ply_twist" and rotor.free_variables == ("ply_angle", "twist")
    rotor.free("box_width")
    assert rotor.study == "custom"
    assert rotor.free_variables == ("ply_angle", "twist", "box_width")
    rotor.fix("twist", "box_width")
    assert rotor.study == "ply"
    rotor.bound("ply_angle", -30, 30)
    lower, upper = rotor.bounds("ply_angle")
    assert lower[0] == pytest.approx(-30) and upper[0] == pytest.approx(30)
    assert rotor.problem.design.variable("ply_angle").lower[0] == pytest.approx(
        math.radians(-30))
    # one bound per element for a per-element group
    n = rotor.problem.n_elements
    rotor.free("box_height", lower=[0.004] * n, upper=[0.2] * n)
    assert rotor.problem.design.variable("box_height").free
    assert np.allclose(rotor.problem.design.variable("box_height").lower, 0.004)
    # fixing with a value sets the group's baseline: a twist per element (deg)
    twist = np.degrees(np.asarray(rotor.problem.twist)) * 0.5
    rotor.fix("box_height", "twist", value=None)
    rotor.fix("twist", value=twist.tolist())
    assert np.allclose(np.degrees(rotor.problem.twist), twist, atol=1e-12)
    rotor.set_design_value("ply_angle", 7.0)
    assert rotor.problem.layup.ply_angle == pytest.approx(math.radians(7.0))
    rotor.set_study("all")
    assert len(rotor.free_variables) == 7
    with pytest.raises(ProblemError):
        rotor.free("chord")
    with pytest.raises(ProblemError):
        rotor.set_study("twist_only")
    # bounds must contain the baseline of a free group (the problem file's rule)
    with pytest.raises(ProblemError):
        rotornlp.load(PROBLEM, PAPER + ["design.study=ply"]).bound("ply_angle", 10, 20)


# ---- structure keys ----------------------------------------------------------------------
@pytest.mark.parametrize("override", [
    "design.bounds.ply_angle_deg=[-30, 30]", "objective.weights.hover=0.9",
    "conditions.hover.ct_sigma=0.12", "conditions.cruise.ct_sigma=0.05",
    "constraints.blade_mass_max_kg=48", "constraints.alpha_075_max_deg.hover=9",
    "constraints.tsai_wu_max=0.8", "constraints.thin_wall_ratio_max=0.09",
    "solver.ipopt.tol=1e-9", "section.layup.ply_angle_deg=0",  # the free group's start
])
def test_numbers_do_not_change_the_nlp_structure(override):
    base = load_problem(PROBLEM, FAST)
    assert api.nlp_key(load_problem(PROBLEM, FAST + [override])) == api.nlp_key(base)


@pytest.mark.parametrize("override", [
    "design.study=ply_twist", "conditions.hover.rpm=560", "inflow.radial_states=5",
    "blade.twist.deg=[34, 30, 24, 17, 11, 7, 3.8, 1.4, 0, -1.4, -3.7, -5]",  # fixed twist
    "section.nonstructural_mass_kg_m=1.1", "constraints.box_inside_airfoil.clearance_m=0.003",
    "constraints.tsai_wu_max=null", "constraints.alpha_075_max_deg.cruise=null",
    "conditions.hover.trim=collective",
])
def test_structural_changes_change_the_nlp_key(override):
    base = load_problem(PROBLEM, FAST)
    extra = ["conditions.hover.ct_sigma=null", "conditions.hover.collective_deg=14"] \
        if "trim=" in override else []
    assert api.nlp_key(load_problem(PROBLEM, FAST + [override] + extra)) != api.nlp_key(base)


def test_model_key_ignores_design_values_but_not_targets():
    base = load_problem(PROBLEM, FAST)
    for same in ("section.layup.ply_angle_deg=-20", "section.box.width_m=0.1",
                 "objective.weights.cruise=0.1", "design.study=all"):
        assert api.model_key(load_problem(PROBLEM, FAST + [same])) == api.model_key(base)
    assert api.model_key(load_problem(PROBLEM, FAST + ["conditions.hover.ct_sigma=0.12"])) \
        != api.model_key(base)


# ---- solving -----------------------------------------------------------------------------
def test_optimum_is_certified_and_displays(optimum, tmp_path):
    assert optimum.status == "optimal" and optimum.success
    assert optimum.certified()
    assert optimum.mode == "optimization" and optimum.iterations >= 1
    # objective = sum_c K_c metric_c of the reported conditions
    assert optimum.objective == pytest.approx(
        0.5 * optimum.conditions["hover"]["figure_of_merit"]
        + 0.5 * optimum.conditions["cruise"]["eta"], rel=1e-12)
    markdown = optimum._repr_markdown_()
    assert markdown.startswith("**rotornlp optimization: xv15**")
    assert "figure of merit" in markdown and "KKT" in markdown
    page = optimum._repr_html_()
    assert page.startswith("<table>") and "axial efficiency" in page
    # Ipopt's history: one record per iteration plus the start
    assert len(optimum.history) == optimum.iterations + 1
    for method in (optimum.plot_twist, optimum.plot_elastic_twist, optimum.plot_inflow,
                   optimum.plot_convergence):
        assert method().lines
    assert all(ax.lines for ax in optimum.plot_box())
    optimum.save(tmp_path)
    for name in ("result.json", "report.md", "inflow.png", "elastic_twist.png"):
        assert (tmp_path / name).stat().st_size > 0
    loaded = rotornlp.load_result(tmp_path / "result.json")
    assert loaded.objective == optimum.objective
    assert loaded.design == optimum.design


def test_changed_numbers_reuse_the_graph_and_match_a_fresh_build(rotor, optimum, tmp_path):
    """Bound, weights, a trim target and a stall limit changed together: no NLP or solver
    build, and the optimum equals the command line's fresh build of the same problem."""
    from rotornlp.run import run_optimization

    changes = ["design.bounds.ply_angle_deg=[2, 45]", "objective.weights.hover=0.6",
               "objective.weights.cruise=0.4", "conditions.hover.ct_sigma=0.12",
               "constraints.alpha_075_max_deg.hover=9.5"]
    snapshot = rotor.document
    before = rotor.build_counts
    try:
        rotor.override(*changes)
        result = rotor.optimize()
        after = rotor.build_counts
    finally:
        rotor.set_document(snapshot)
    assert after["nlp"] == before["nlp"] and after["solver"] == before["solver"]
    assert result.timing["rebuilt"]["nlp"] == 0 and result.timing["rebuilt"]["solver"] == 0
    assert result.status == "optimal" and result.certified()
    # the new numbers are in force: the bound is active, the thrust target is met
    assert result.design["ply_angle_deg"] == pytest.approx(2.0, abs=1e-6)
    assert result.conditions["hover"]["CT_sigma"] == pytest.approx(0.12, rel=1e-9)
    assert result.objective == pytest.approx(
        0.6 * result.conditions["hover"]["figure_of_merit"]
        + 0.4 * result.conditions["cruise"]["eta"], rel=1e-12)
    _, fresh = run_optimization(load_problem(PROBLEM, FAST + changes), tmp_path, quiet=True,
                                stability=False)
    assert fresh["status"] == "optimal"
    # Ipopt tol 1e-10 on both, different scalings of the start: objectives to 1e-9
    assert result.objective == pytest.approx(fresh["objective"], rel=1e-9)
    assert result.design["ply_angle_deg"] == pytest.approx(fresh["design"]["ply_angle_deg"],
                                                           abs=1e-6)
    # the API's result has every field of the command line's result.json
    assert set(fresh) <= set(result.data)
    assert set(fresh["conditions"]["hover"]) == set(result.conditions["hover"])
    assert set(fresh["constraints"]) == set(result.constraints)


def test_warm_start_reduces_ipopt_iterations(rotor, optimum):
    rotor.override("objective.weights.hover=0.7", "objective.weights.cruise=0.3")
    try:
        cold = rotor.optimize()
        warm = rotor.optimize(warm_start=optimum)
        again = rotor.optimize(warm_start=warm)
    finally:
        rotor.override("objective.weights.hover=0.5", "objective.weights.cruise=0.5")
    assert cold.status == warm.status == again.status == "optimal"
    assert warm.start.startswith("warm start (primal-dual")
    assert warm.iterations < cold.iterations
    # restarting at the optimum itself: at most one iteration
    assert again.iterations <= 1
    assert warm.objective == pytest.approx(cold.objective, rel=1e-9)
    assert warm.certified()
    assert warm.timing["rebuilt"]["nlp"] == 0


def test_warm_start_from_a_stored_result_and_across_studies(rotor, optimum, tmp_path):
    optimum.save(tmp_path)
    stored = rotornlp.load_result(tmp_path / "result.json")
    again = rotor.optimize(warm_start=stored)
    assert again.start.startswith("warm start (design and states")
    assert again.status == "optimal"
    assert again.objective == pytest.approx(optimum.objective, rel=1e-9)
    # analysis: Newton from the stored states needs fewer iterations than from the rigid guess
    cold = rotor.analyze(design=stored)
    warm = rotor.analyze(design=stored, warm_start=stored)
    assert cold.status == warm.status == "converged"
    assert sum(warm.iterations.values()) < sum(cold.iterations.values())
    assert warm.objective == pytest.approx(optimum.objective, rel=1e-8)
    assert warm.plot_convergence().lines


def test_update_refuses_structural_changes(rotor, optimum):
    sand = rotor.sand()
    with pytest.raises(ValueError, match="free design variables"):
        sand.update(load_problem(PROBLEM, PAPER + ["inflow.radial_states=6",
                                                   "design.study=ply_twist"]))
    with pytest.raises(ValueError, match="fixed design variable"):
        sand.update(load_problem(PROBLEM, FAST + ["section.nonstructural_mass_kg_m=1.2"]))
    with pytest.raises(ValueError, match="constraint"):
        sand.update(load_problem(PROBLEM, FAST + ["constraints.tsai_wu_max=null"]))
    assert rotor.sand() is sand  # still the one built, unchanged problem
    assert sand.problem is rotor.problem


def test_structure_change_rebuilds(rotor, optimum):
    counts = rotor.build_counts
    other = rotor.copy()
    other.set_study("ply_twist")
    sand = other.sand()
    assert other.build_counts["nlp"] == 1 and sand.n_design == 1 + rotor.problem.n_elements
    assert rotor.build_counts == counts


def test_a_failed_solve_is_reported_not_presented(rotor, optimum):
    snapshot = rotor.document
    try:
        rotor.override("solver.ipopt.max_iter=1")  # an Ipopt option: another cached solver
        failed = rotor.optimize()
    finally:
        rotor.set_document(snapshot)
    assert failed.status == "failed" and not failed.success and not failed.certified()
    assert "design" not in failed.data and failed.conditions == {}
    assert "not an optimum" in failed.message
    assert "failed" in failed._repr_markdown_()
    with pytest.raises(ValueError):
        failed.plot_elastic_twist()
    assert failed.timing["rebuilt"]["nlp"] == 0
