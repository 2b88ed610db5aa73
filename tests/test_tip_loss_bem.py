"""Peters–He (+ Prandtl tip loss) against an independent blade-element/momentum calculation
(tests/bem_reference.py: annular momentum with swirl and Prandtl's factor, brentq per annulus,
no rotornlp aerodynamics) for the stiff XV-15 blade (compliances x 1e-6, precone 0, the same
chord, built-in twist and thin-airfoil section), hover (C_T/sigma 0.13) and airplane-mode
cruise (300 kt, 458 rpm, 25,000 ft, Omega R / V = 1.19), both trimmed to rotornlp's thrust.

results/make_tip_loss_bem.py runs the same cases (finer annuli) and writes the numbers and the
spanwise inflow figure (results/tip_loss_bem.{json,md,png}).
"""

from __future__ import annotations

import math

import bem_reference as bem
import numpy as np
import pytest

from rotornlp.analysis import solve_condition
from rotornlp.blade import baseline_design
from rotornlp.model import RotorModel
from rotornlp.problem import load_problem
from rotornlp.rotor import BladeStructure

PROBLEM = "problems/xv15.yaml"


def stiff_peters_he(name: str, tip_loss: str, problem_path: str = PROBLEM) -> dict:
    """rotornlp's steady state of condition ``name`` for the stiff, unconed baseline blade:
    outputs, the condition model, the pitch law theta(r) and the disk inflow at its points."""
    # the BEM reference has the thin-airfoil section (lift slope, c_d0 of the problem file)
    problem = load_problem(problem_path, ["airfoil.model=thin_airfoil",
                                          f"inflow.tip_loss={tip_loss}", "rotor.precone_deg=0"])
    model = RotorModel(problem)
    design = baseline_design(problem)
    props = model.blade.properties(design)
    props.structure = BladeStructure(
        twist=props.structure.twist, masses=props.structure.masses,
        compliances=[c * 1e-6 for c in props.structure.compliances])
    sol = solve_condition(model, name, design, props)
    assert sol.converged
    cm = model.conditions[name]
    collective = float(sol.z[cm.layout.collective])
    edges, twist = cm.geometry.element_edges, np.asarray(design.twist)

    def pitch_law(theta0):
        def pitch(r):
            i = int(np.clip(np.searchsorted(edges, r) - 1, 0, len(twist) - 1))
            return theta0 + twist[i]
        return pitch

    r_R = cm.quadrature_radii
    a = np.asarray(sol.z[cm.layout.inflow]).ravel()
    return {"outputs": sol.outputs, "model": cm, "collective": collective, "z": sol.z,
            "structure": props.structure,
            "pitch_law": pitch_law, "r_R": r_R,
            "lambda_disk": np.asarray(cm.inflow.induced_inflow(a, r_R))}


def bem_case(ph: dict, tip_loss: bool, swirl: bool, momentum: str = "mean",
             annuli: int = 100) -> dict:
    """The BEM rotor of the same blade trimmed to the Peters–He thrust; metric F_M or eta."""
    cm = ph["model"]
    g, op, af = cm.geometry, cm.operating, cm.airfoil

    def rotor_of(theta0):
        return bem.Rotor(g.blades, g.radius, g.aero_span[0],
                         lambda r: float(g.chord(r / g.radius)), ph["pitch_law"](theta0),
                         af.lift_slope, af.cd0)

    flight = bem.Flight(op.omega, op.airspeed, op.density, op.sound_speed)
    thrust = ph["outputs"]["thrust_N"]
    theta0, sol = bem.trim_collective(rotor_of, flight, thrust,
                                      (ph["collective"] - 0.04, ph["collective"] + 0.04),
                                      tip_loss=tip_loss, swirl=swirl, momentum=momentum,
                                      annuli=annuli)
    area, tip_speed = math.pi * g.radius**2, op.omega * g.radius
    ct = thrust / (op.density * area * tip_speed**2)
    cp = sol["power"] / (op.density * area * tip_speed**3)
    if op.airspeed > 0:
        metric = thrust * op.airspeed / sol["power"]
    else:
        metric = ct**1.5 / (math.sqrt(2.0) * cp)
    return {"metric": metric, "CT": ct, "CP": cp, "collective": theta0, "solution": sol,
            "tip_speed": tip_speed}


def metric_of(ph: dict) -> float:
    out = ph["outputs"]
    return out["figure_of_merit"] if "figure_of_merit" in out else out["eta"]


@pytest.fixture(scope="module")
def cases():
    return {(n, t): stiff_peters_he(n, t) for n in ("hover", "cruise")
            for t in ("none", "prandtl")}


@pytest.mark.parametrize("name", ["hover", "cruise"])
def test_tip_loss_off_agrees_with_bem_without_swirl(cases, name):
    # Same loading, two momentum theories: Peters–He (linearized actuator disk, one global mass
    # flow) and the annular momentum balance. Their inflow differs by < ~10 % over the span
    # except at root and tip; induced power is stationary at uniform inflow, so F_M/eta differ
    # to second order, (0.1)^2 / 2 ~ 0.005 of the metric.
    ph = cases[(name, "none")]
    ref = bem_case(ph, tip_loss=False, swirl=False)
    assert metric_of(ph) == pytest.approx(ref["metric"], abs=0.005)


def test_hover_momentum_limit(cases):
    # Momentum theory: for a given thrust the induced power is least for uniform inflow,
    # C_Pi >= C_T^1.5/sqrt(2) (kappa >= 1). The profile power is taken from the BEM's own
    # drag integral at the same thrust (the two models' W^2 differ by the induced velocity
    # squared, ~0.5 % of W^2 at 0.75R, i.e. 1e-3 of kappa): kappa >= 1 - 0.002.
    ph = cases[("hover", "none")]
    ref = bem_case(ph, tip_loss=False, swirl=False)
    sol, cm = ref["solution"], ph["model"]
    op, g = cm.operating, cm.geometry
    ct = ref["CT"]
    ideal = ct**1.5 / math.sqrt(2.0)
    chord = np.array([float(g.chord(r / g.radius)) for r in sol["r"]])
    w2 = (op.omega * sol["r"])**2 + sol["v_blade"]**2
    dr = (g.radius - g.aero_span[0]) / sol["r"].size
    profile_torque = np.sum(0.5 * g.blades * op.density * w2 * chord * cm.airfoil.cd0 *
                            np.cos(np.arctan2(sol["v_blade"], op.omega * sol["r"])) *
                            sol["r"]) * dr
    cp0 = op.omega * profile_torque / (op.density * math.pi * g.radius**2 *
                                       ref["tip_speed"]**3)
    for cp in (ph["outputs"]["CP"], ref["CP"]):
        kappa = (cp - cp0) / ideal
        assert 1.0 - 0.002 <= kappa < 1.10


def test_hover_tip_loss_increment(cases):
    # Loss of F_M from Prandtl's factor. Peters–He + lambda/F is the annulus-mean momentum
    # form (bem_reference momentum='mean'); the two must agree to the tip-off agreement above
    # (0.005). Independent estimate: Prandtl's effective radius B = 1 - sqrt(2 C_T)/Q
    # (Leishman, Principles of Helicopter Aerodynamics, eq. 3.139) raises uniform-inflow induced
    # power by 1/B; it ignores the non-uniform tip inflow, so +-35 %.
    off, on = cases[("hover", "none")], cases[("hover", "prandtl")]
    drop_ph = metric_of(off) - metric_of(on)
    drop_bem = (bem_case(off, False, False)["metric"] - bem_case(on, True, False)["metric"])
    assert drop_ph == pytest.approx(drop_bem, abs=0.005)
    ct = on["outputs"]["CT"]
    fm = metric_of(off)
    b_factor = 1.0 - math.sqrt(2.0 * ct) / 3
    induced = ct**1.5 / math.sqrt(2.0)
    cp_off = induced / fm
    estimate = fm - induced / (cp_off + induced * (1.0 / b_factor - 1.0))
    assert drop_ph == pytest.approx(estimate, rel=0.35)
    # the textbook form dT = 4 pi r rho F v_b^2 (mass flow at the blade velocity) loses less,
    # (F v_b^2 vs F^2 v_b^2 at the tip)
    drop_blade = (bem_case(off, False, False)["metric"]
                  - bem_case(on, True, False, momentum="blade")["metric"])
    assert 0.0 < drop_blade < drop_ph


def test_cruise_tip_loss_increment_and_swirl(cases):
    # Cruise (Omega R/V = 1.19): the tip-loss drop of eta from Peters–He and from the BEM
    # (same form) agree to 0.005 (as tip-off); the data file's BEM lost 0.015-0.02.
    off, on = cases[("cruise", "none")], cases[("cruise", "prandtl")]
    drop_ph = metric_of(off) - metric_of(on)
    drop_bem = bem_case(off, False, False)["metric"] - bem_case(on, True, False)["metric"]
    assert drop_ph == pytest.approx(drop_bem, abs=0.005)
    assert 0.01 < drop_ph < 0.03
    # Swirl, which Peters–He lacks, is a loss (the rotational kinetic energy left in the wake):
    # the BEM with swirl is below the one without. Its size is reported, not asserted
    # (results/tip_loss_bem.md); the bound 0.03 is the swirl energy of the far wake
    # ~ (w_m / V)^2 at w_m ~ 0.1 V, generous for this lightly loaded propeller.
    swirl_loss = (bem_case(on, True, False)["metric"] - bem_case(on, True, True)["metric"])
    assert 0.0 < swirl_loss < 0.03
