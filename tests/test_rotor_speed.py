"""Rotor speed as an NLP variable, the thrust trim, the shaft torque and tip Mach rows.

References (independent of this code's outputs):
* finite differences of the same residual for the exact CasADi derivatives in Omega;
* the fixed-speed analysis (Newton, a different path) at the pinned rpm for the NLP;
* dimensional analysis / momentum theory for a rigid, incompressible rotor in hover: at a
  fixed C_T/sigma every nondimensional quantity is independent of Omega, so T and Q_r scale
  as Omega^2 and the power (induced + profile) as Omega^3;
* the torque of the aerodynamic section loads about the shaft, integrated over the blade
  (the root reaction path of rotornlp.rotor is not used).
"""

from __future__ import annotations

import types

import casadi as ca
import numpy as np
import pytest
from paper_model import PAPER_PROBLEM

from rotornlp.analysis import condition_solver, solve_analysis
from rotornlp.blade import baseline_design
from rotornlp.errors import ProblemError
from rotornlp.kkt import within
from rotornlp.model import RotorModel
from rotornlp.nlp import SandProblem
from rotornlp.problem import RPM, load_problem, read_document

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"
FIXED = PAPER + ["design.study=custom", "design.free.ply_angle=false"]


def hover_document() -> dict:
    doc = read_document(PROBLEM)
    doc["airfoil"]["model"] = "thin_airfoil"  # PAPER
    doc["conditions"] = {"hover": doc["conditions"]["hover"]}
    doc["objective"]["weights"] = {"hover": 1.0}
    doc["constraints"]["alpha_075_max_deg"] = {"hover": 10.0}
    doc["constraints"]["tip_mach_max"] = {"hover": 0.75}
    placement = doc["constraints"].get("frequency_placement")
    if isinstance(placement, dict) and "conditions" in placement:
        placement["conditions"] = ["hover"]
    return doc


@pytest.fixture(scope="module")
def baseline():
    problem = load_problem(PROBLEM, PAPER)
    model = RotorModel(problem)
    analysis = solve_analysis(problem, model=model)
    assert analysis.converged
    return problem, model, analysis


@pytest.fixture(scope="module")
def pinned():
    """Hover NLP with the speed free and its bounds pinched to 600 rpm (nominal 565)."""
    problem = load_problem(hover_document(), FIXED + [
        "design.rotor_speed.free=[hover]", "design.rotor_speed.bounds_rpm.hover=[600, 600]"])
    sand = SandProblem(problem)
    w0, _ = sand.start_from_analysis()
    return sand, sand.solve(w0)


@pytest.mark.parametrize("name, metric", [("hover", "figure_of_merit"), ("cruise", "eta")])
def test_omega_derivatives_match_finite_differences(baseline, name, metric):
    """dR/dOmega and dmetric/dOmega (CasADi, exact) vs central differences at the converged
    baseline state. Step 1e-4 Omega: truncation ~(1e-4)^2 relative, round-off ~1e-16 |R| /
    1e-4 Omega; 1e-6 of the largest entry covers both with margin."""
    _, model, analysis = baseline
    cm = model.conditions[name]
    structure = model.blade.properties(analysis.design).structure
    z = ca.DM(analysis.conditions[name].z)
    omega = ca.SX.sym("omega")
    sym = cm.at_speed(omega)
    residual = sym.residual(z, structure)
    value = sym.performance(z, structure)[metric]
    f = ca.Function("f", [omega], [residual, value, ca.jacobian(residual, omega),
                                   ca.jacobian(value, omega)])
    omega0 = cm.operating.omega
    r0, m0, jr, jm = (np.array(v).ravel() for v in f(omega0))
    # at the nominal speed the symbolic copy is the built condition: residual ~ 0, same metric
    assert np.max(np.abs(r0)) < 1e-6
    assert m0[0] == pytest.approx(analysis.conditions[name].outputs["metric"], abs=1e-12)
    h = 1e-4 * omega0
    rp, mp, _, _ = (np.array(v).ravel() for v in f(omega0 + h))
    rm, mm, _, _ = (np.array(v).ravel() for v in f(omega0 - h))
    fd_r = (rp - rm) / (2 * h)
    fd_m = (mp - mm) / (2 * h)
    assert np.max(np.abs(jr)) > 1.0  # Omega is in the residual
    assert np.max(np.abs(jr - fd_r)) <= 1e-6 * np.max(np.abs(jr))
    assert abs(jm[0]) > 1e-5
    assert jm[0] == pytest.approx(fd_m[0], rel=1e-6)


def test_pinned_speed_nlp_equals_fixed_speed_analysis(pinned):
    """NLP with the speed free, bounds [600, 600] rpm, started at the 565 rpm analysis = the
    Newton analysis with conditions.hover.rpm=600 (two paths: Ipopt on the SAND problem and
    Newton on the residual). The residuals are solved to 1e-10 (scaled), F_M agrees to 1e-9."""
    sand, opt = pinned
    assert opt.success and within(opt.kkt)
    assert opt.rotor_speeds["hover"] == pytest.approx(600 * RPM, rel=1e-14)
    problem = load_problem(hover_document(), FIXED + ["conditions.hover.rpm=600"])
    analysis = solve_analysis(problem)
    assert analysis.converged
    out = analysis.conditions["hover"].outputs
    assert opt.objective == pytest.approx(out["figure_of_merit"], abs=1e-9)
    z_nlp, z_an = opt.states["hover"], analysis.conditions["hover"].z
    assert np.max(np.abs(z_nlp - z_an) / sand.z_scales["hover"]) < 1e-6
    # outputs at the optimum speed are those of the analysis at 600 rpm
    props = sand.model.blade.properties(opt.design)
    at = sand.model.condition_outputs("hover", z_nlp, opt.design, props,
                                      omega=opt.rotor_speeds["hover"])
    assert at["rpm"] == pytest.approx(600.0, rel=1e-12)
    assert at["thrust_N"] == pytest.approx(out["thrust_N"], rel=1e-8)
    assert at["helical_tip_mach"] == pytest.approx(600 * RPM * 3.81 / 340.294, rel=1e-5)
    # the thrust of C_T/sigma 0.13 grows as Omega^2 when C_T/sigma is the trim
    assert out["thrust_N"] == pytest.approx(32929.09 * (600 / 565) ** 2, rel=1e-5)


def test_torque_row_is_the_integral_of_the_sectional_aerodynamic_torque(pinned):
    """Q_r = -Q sum_k w_k [(p_k x f_k) . a3 + m_k . a3] over the quadrature points (f, m the eq.
    12 section loads in frame a, p the deformed point position): steady rotation puts no
    torque about the shaft from the centrifugal loads, so the aerodynamic torque is the
    shaft torque. The lumping to the element ends preserves the moment of the loads about
    the shaft for straight elements; agreement to 1e-7 relative (converged residual 1e-10)."""
    sand, opt = pinned
    value = opt.constraints["shaft_torque_hover"]["value"]
    cm = sand.model.conditions["hover"].at_speed(opt.rotor_speeds["hover"])
    structure = sand.model.blade.properties(opt.design).structure
    z = ca.DM(opt.states["hover"])
    _, _, samples = cm.aerodynamic_loads(z, structure)
    parts = cm.beam.unpack(z[cm.layout.beam])
    u = np.array(parts["u"])
    edges = cm.geometry.element_edges
    axis = cm.blade_axis()
    torque = 0.0
    for s in samples:
        point = s["point"]
        i, xi = point.element, point.xi
        left = edges[i] * axis + u[:, i]
        right = edges[i + 1] * axis + u[:, i + 1]
        position = left + xi * (right - left)
        f = np.array(s["f_a"]).ravel()
        m = np.array(s["m_a"]).ravel()
        torque += point.weight * (np.cross(position, f)[2] + m[2])
    torque *= -cm.geometry.blades
    assert torque > 5000.0  # a real hover torque, N m
    assert value == pytest.approx(torque, rel=1e-7)
    assert opt.constraints["shaft_torque_hover"]["limit"] == 14688.0


def _rigid_hover(rpm: float, trim: str = "ct_sigma"):
    """Hover at ``rpm``, incompressible, blade compliances x 1e-6 (rigid): (outputs, z)."""
    problem = load_problem(hover_document(), [f"conditions.hover.rpm={rpm}",
                                              "airfoil.compressibility=false",
                                              f"conditions.hover.trim={trim}"])
    model = RotorModel(problem)
    props = model.blade.properties(baseline_design(problem))
    s = props.structure
    stiff = types.SimpleNamespace(
        structure=type(s)(twist=s.twist, compliances=[c * 1e-6 for c in s.compliances],
                          masses=s.masses),
        blade_mass=props.blade_mass)
    solver, z_scale, _, _ = condition_solver(model, "hover", stiff)
    cm = model.conditions["hover"]
    z0 = cm.initial_guess(stiff.structure)
    result = solver.solve(z0 / z_scale, tol=1e-11, max_iter=50, steps=1, max_halvings=0)
    assert result.converged
    z = result.x * z_scale
    perf = {k: float(v) for k, v in cm.performance(ca.DM(z), stiff.structure).items()}
    return perf, z


def test_rigid_incompressible_hover_scales_with_omega():
    """Rigid, incompressible rotor at C_T/sigma 0.13: T, Q_r ~ Omega^2, P ~ Omega^3 (so the
    induced + profile power of momentum / blade-element theory), F_M and the collective (the
    last state) independent of Omega, 480 vs 640 rpm. The residual elastic deformation of
    the 1e-6-compliant blade changes F_M by < 1e-7; tolerance 1e-6 relative."""
    low, z_low = _rigid_hover(480.0)
    high, z_high = _rigid_hover(640.0)
    ratio = 640.0 / 480.0
    assert high["thrust"] / low["thrust"] == pytest.approx(ratio**2, rel=1e-6)
    assert high["torque"] / low["torque"] == pytest.approx(ratio**2, rel=1e-6)
    assert high["power"] / low["power"] == pytest.approx(ratio**3, rel=1e-6)
    assert high["figure_of_merit"] == pytest.approx(low["figure_of_merit"], rel=1e-6)
    assert z_high[-1] == pytest.approx(z_low[-1], abs=1e-7)
    # thrust trim at the nominal rpm is the same equation as C_T/sigma trim
    same, _ = _rigid_hover(480.0, trim="thrust")
    assert same["thrust"] == pytest.approx(low["thrust"], rel=1e-10)


def test_thrust_trim_holds_the_thrust_when_the_speed_changes():
    """trim: thrust with thrust_N given: the analysis at 600 rpm carries exactly that thrust,
    and C_T/sigma is the same thrust over rho pi R^2 (Omega R)^2 sigma."""
    doc = hover_document()
    doc["conditions"]["hover"].pop("ct_sigma")
    problem = load_problem(doc, FIXED + ["conditions.hover.trim=thrust",
                                         "conditions.hover.thrust_N=32929.09",
                                         "conditions.hover.rpm=600"])
    cond = problem.condition("hover")
    area = np.pi * 3.81**2
    assert cond.ct_sigma == pytest.approx(
        32929.09 / (cond.density * area * (600 * RPM * 3.81) ** 2 * problem.solidity), rel=1e-12)
    out = solve_analysis(problem).conditions["hover"].outputs
    assert out["thrust_N"] == pytest.approx(32929.09, rel=1e-9)


@pytest.mark.parametrize("override, path", [
    ("design.rotor_speed.bounds_rpm.hover=[650, 500]", "design.rotor_speed.bounds_rpm.hover"),
    ("constraints.shaft_torque_max_N_m=0", "constraints.shaft_torque_max_N_m"),
    ("constraints.shaft_torque_max_N_m={hover: -1}", "constraints.shaft_torque_max_N_m.hover"),
    ("design.rotor_speed.free=[hovr]", "design.rotor_speed.free.0"),
    ("constraints.tip_mach_max.hover=1.2", "constraints.tip_mach_max.hover"),
    ("design.rotor_speed.bounds_rpm.hover=[500, 1000]", "design.rotor_speed.bounds_rpm.hover"),
])
def test_bad_rotor_speed_input_is_one_line_problem_error(override, path):
    overrides = [override]
    if not override.startswith("design.rotor_speed.free"):
        overrides.insert(0, "design.rotor_speed.free=[hover]")
    with pytest.raises(ProblemError) as info:
        load_problem(PROBLEM, overrides)
    assert info.value.path == path
    assert "\n" not in info.value.one_line() and path in info.value.one_line()


def test_free_speed_needs_bounds():
    doc = read_document(PROBLEM)
    doc["airfoil"]["model"] = "thin_airfoil"  # PAPER
    doc["design"]["rotor_speed"] = {"free": ["cruise"]}
    with pytest.raises(ProblemError) as info:
        load_problem(doc)
    assert info.value.path == "design.rotor_speed.bounds_rpm.cruise"


def test_fixed_speed_graph_has_no_speed_unknowns(baseline):
    """With every speed fixed the NLP has no extra unknowns; the torque rows are real rows,
    the (constant) tip Mach rows start checks."""
    problem, model, _ = baseline
    sand = SandProblem(load_problem(PROBLEM, PAPER + ["design.study=ply"]), model)
    assert sand.n_w == sand.n_design + sum(m.layout.n_states for m in model.conditions.values())
    assert {b.name for b in sand.blocks} >= {"shaft_torque_hover", "shaft_torque_cruise"}
    assert {b.name for b in sand.constant_blocks} >= {"tip_mach_hover", "tip_mach_cruise"}


def test_thrust_trim_nlp_holds_the_thrust_target_and_updates_it(pinned):
    """Speed free with trim: thrust (hover, [540, 620] rpm): the optimum carries the nominal
    thrust C_T/sigma 0.13 at 565 rpm = 32,929 N (whatever its rpm) and a KKT certificate;
    a new thrust target through SandProblem.update (an NLP parameter, no rebuild) is met
    exactly at the new optimum. With the thrust held, a lower rpm raises C_T/sigma and so
    F_M (momentum + blade-element theory, constant c_d0) until the alpha limit: the
    optimum is at the lower bound or on the alpha(0.75R) row."""
    sand_fixed, _ = pinned
    with pytest.raises(ValueError, match="rotor speeds"):
        sand_fixed.update(load_problem(hover_document(), FIXED))
    over = FIXED + ["conditions.hover.trim=thrust", "design.rotor_speed.free=[hover]",
                    "design.rotor_speed.bounds_rpm.hover=[540, 620]"]
    problem = load_problem(hover_document(), over)
    target = problem.condition("hover").thrust_target
    assert target == pytest.approx(32929.09, rel=1e-5)
    sand = SandProblem(problem)
    w0, start = sand.start_from_analysis()
    opt = sand.solve(w0)
    assert opt.success and within(opt.kkt)
    props = sand.model.blade.properties(opt.design)
    out = sand.model.condition_outputs("hover", opt.states["hover"], opt.design, props,
                                       omega=opt.rotor_speeds["hover"])
    assert out["thrust_N"] == pytest.approx(target, rel=1e-9)
    # slower and better than the 565 rpm start (the baseline F_M of the problem file)
    assert out["rpm"] < 565.0
    assert out["figure_of_merit"] > start.conditions["hover"].outputs["figure_of_merit"]
    doc = hover_document()
    doc["conditions"]["hover"].pop("ct_sigma")
    sand.update(load_problem(doc, over + ["conditions.hover.thrust_N=30000"]))
    again = sand.solve(w0)
    assert again.success and within(again.kkt)
    out = sand.model.condition_outputs("hover", again.states["hover"], again.design, props,
                                       omega=again.rotor_speeds["hover"])
    assert out["thrust_N"] == pytest.approx(30000.0, rel=1e-9)


def test_api_optimum_reports_the_outputs_at_the_optimum_rpm():
    """rotornlp.load(...).optimize() with a free hover speed: result.json gives the optimum
    rpm and the condition outputs there (F_M equal to the objective, hover weight 1), the
    stability post-check runs at the optimum rpm (checked against an independent route: the
    problem file with that rpm fixed, the optimum design, Newton from the rigid-blade guess,
    a fresh eigenanalysis); the nested strategies refuse."""
    import rotornlp

    rp = rotornlp.load(hover_document(), FIXED + ["design.rotor_speed.free=[hover]",
                                                  "design.rotor_speed.bounds_rpm.hover=[520, 600]"])
    result = rp.optimize(stability=True)
    # the status follows the post-check (asserted below): with the 64-series box of the problem
    # file (lower lag stiffness) the weakly damped cyclic lag mode (~1.1/rev, no structural
    # damping) has a small positive real part at this optimum; with the earlier 4-digit box
    # it was stable. Either way the Ipopt solve itself must have converged.
    assert result["status"] in ("optimal", "unstable")
    rpm = result["rotor_speed_rpm"]["hover"]
    assert 520.0 <= rpm <= 600.0
    hover = result["conditions"]["hover"]
    assert hover["rpm"] == pytest.approx(rpm, rel=1e-12)
    assert hover["figure_of_merit"] == pytest.approx(result["objective"], rel=1e-10)
    stability = result["stability"]
    assert isinstance(stability, dict), stability
    assert stability["rotor_speed_rpm"]["hover"] == pytest.approx(rpm, rel=1e-12)
    assert result["status"] == ("optimal" if stability["stable"] else "unstable")

    from rotornlp.blade import design_from_dict
    from rotornlp.stability import stability_check

    fixed = load_problem(hover_document(), FIXED + [f"conditions.hover.rpm={rpm!r}"])
    independent = stability_check(fixed, design_from_dict(fixed, result["design"]), whirl=False)
    # the same equilibrium and eigenproblem by two routes: Newton converges both to 1e-10,
    # so the eigenvalues agree far below 1e-6 1/s (Re) and 1e-6 rad/s (Im)
    for system in ("collective", "cyclic"):
        ours = sorted((m["real"], m["imag"]) for m in stability["hover"][system])
        theirs = sorted((m["real"], m["imag"]) for m in independent["hover"][system])
        assert len(ours) == len(theirs) > 0
        assert np.allclose(ours, theirs, atol=1e-6, rtol=0)
    with pytest.raises(ProblemError) as info:
        rp.optimize(strategy="nested-fd")
    assert info.value.path == "design.rotor_speed.free"


def test_fixed_speed_above_the_tip_mach_limit_is_bad_input_not_a_solver_failure():
    """800 rpm fixed in hover: helical tip Mach 800 * 2 pi / 60 * 3.81 / 340.3 = 0.938 > 0.75,
    which no free design variable can change -> one-line ProblemError naming the limit's path
    (exit 2 in the CLI), raised before Ipopt is built or run."""
    problem = load_problem(hover_document(), ["design.study=ply", "conditions.hover.rpm=800"])
    sand = SandProblem(problem)
    with pytest.raises(ProblemError) as info:
        sand.solve(np.zeros(sand.n_w))
    assert info.value.path == "constraints.tip_mach_max.hover"
    assert "0.93" in info.value.one_line() and "\n" not in info.value.one_line()
