"""Rotor condition model: trim, performance bookkeeping, rigid-blade BEMT cross-check, signs.

References are independent of rotornlp's own output: an annular blade-element/momentum
calculation written here, momentum-theory bounds, and force/moment balance identities.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from paper_model import PAPER_PROBLEM
from scipy.optimize import brentq

from rotornlp.analysis import solve_analysis, solve_condition
from rotornlp.blade import BladeStructure, baseline_design
from rotornlp.model import RotorModel
from rotornlp.problem import load_problem, read_document

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"


@pytest.fixture(scope="module")
def baseline():
    problem = load_problem(PROBLEM, PAPER)
    model = RotorModel(problem)
    return problem, model, solve_analysis(problem, model=model)


def test_baseline_converges_and_meets_thrust(baseline):
    problem, _, result = baseline
    assert result.converged
    for name, sol in result.conditions.items():
        target = problem.condition(name).ct_sigma
        # thrust target met to 1e-8 relative (issue requirement); Newton tol is 1e-10 scaled
        assert abs(sol.outputs["CT_sigma"] / target - 1.0) < 1e-8
        assert sol.residual_norm < 1e-9


def test_thrust_near_published_magnitude(baseline):
    # xv15.md: thrust about 32.9 kN (hover) and 3.43 kN (cruise) per rotor from C_T/sigma
    _, _, result = baseline
    assert result.conditions["hover"].outputs["thrust_N"] == pytest.approx(32.9e3, rel=2e-3)
    assert result.conditions["cruise"].outputs["thrust_N"] == pytest.approx(3.43e3, rel=2e-3)


def test_figure_of_merit_below_ideal_and_eta_below_one(baseline):
    # momentum theory: F_M <= 1 / (1 + profile fraction) < 1; eta < 1 (energy)
    _, _, result = baseline
    hover = result.conditions["hover"].outputs
    cruise = result.conditions["cruise"].outputs
    ct = hover["CT"]
    ideal_induced = ct**1.5 / np.sqrt(2.0)
    profile = 0.0892 * 0.008 / 8.0  # sigma c_d0 / 8, uniform-chord estimate
    assert hover["figure_of_merit"] < ideal_induced / (ideal_induced + 0.8 * profile)
    assert 0.5 < hover["figure_of_merit"]
    assert 0.5 < cruise["eta"] < 1.0


def _aero_totals(model, name, z, design):
    """Thrust and torque from the aerodynamic loads at the quadrature points (deformed
    positions), independent of the beam's root reaction."""
    cm = model.conditions[name]
    props = model.blade.properties(design)
    loads, beam_props, samples = cm.aerodynamic_loads(ca.DM(z), props.structure)
    parts = cm.beam.unpack(ca.DM(z)[cm.layout.beam])
    u = np.array(parts["u"])
    axis = cm.blade_axis()
    edges = cm.geometry.element_edges
    thrust = torque = 0.0
    for s in samples:
        p = s["point"]
        i = p.element
        r_l = edges[i] * axis + u[:, i]
        r_r = edges[i + 1] * axis + u[:, i + 1]
        position = (1 - p.xi) * r_l + p.xi * r_r
        f = np.array(s["f_a"]).ravel() * p.weight
        m = np.array(s["m_a"]).ravel() * p.weight
        thrust += f[2]
        torque += -(np.cross(position, f)[2] + m[2])
    blades = cm.geometry.blades
    return blades * thrust, blades * torque


@pytest.mark.parametrize("name", ["hover", "cruise"])
def test_root_reaction_equals_integral_of_aero_loads(baseline, name):
    _, model, result = baseline
    sol = result.conditions[name]
    thrust, torque = _aero_totals(model, name, sol.z, result.design)
    # steady state in the rotating frame: centrifugal loads pass through the shaft axis and
    # Coriolis loads vanish, so the hub loads are the aerodynamic totals. Thrust is an exact
    # identity of the assembled equilibrium; the torque agrees to the discretization of the
    # element moment arm L(e1 + gamma)/2 (strains ~1e-3), hence 1e-3.
    assert sol.outputs["thrust_N"] == pytest.approx(thrust, rel=1e-9)
    assert sol.outputs["torque_Nm"] == pytest.approx(torque, rel=1e-3)


def test_elastic_twist_sign_follows_ply_angle():
    # paper: +5 deg CUS (S14 < 0) twists the blade nose-up under centrifugal force; negative
    # ply angles nose-down.
    tips = {}
    for ply in (5.0, -20.0):
        problem = load_problem(PROBLEM, overrides=PAPER + [f"section.layup.ply_angle_deg={ply}"])
        result = solve_analysis(problem)
        assert result.converged
        tips[ply] = {n: s.outputs["tip_elastic_twist_deg"] for n, s in result.conditions.items()}
    for name in ("hover", "cruise"):
        assert tips[5.0][name] > 0.5
        assert tips[-20.0][name] < -2.0


def _bemt(geometry, airfoil, op, pitch_of_r, n_annuli=400):
    """Independent annular blade-element/momentum theory for a rigid blade in axial flow.

    Per annulus: dT = Q/2 rho W^2 c (c_l cos phi - c_d sin phi) dr and momentum
    dT = 4 pi rho r (V + v) v dr; c_l = a0/sqrt(1-M^2) (theta - phi), c_d = c_d0, W^2 =
    (Omega r)^2 + (V + v)^2; no tip loss (Peters-He with finite states has none either).
    """
    R, Q = geometry.radius, geometry.blades
    r_lo, r_hi = geometry.aero_span
    edges = np.linspace(r_lo, r_hi, n_annuli + 1)
    thrust = torque = gross = 0.0
    for r in 0.5 * (edges[1:] + edges[:-1]):
        dr = (r_hi - r_lo) / n_annuli
        c = geometry.chord(r / R)
        theta = pitch_of_r(r)

        def loads(v, r=r, c=c, theta=theta):
            ut, up = op.omega * r, op.airspeed + v
            w2 = ut**2 + up**2
            phi = np.arctan2(up, ut)
            mach = np.sqrt(w2) / op.sound_speed
            cl = airfoil.lift_slope / np.sqrt(1 - mach**2) * (theta - phi)
            dt = 0.5 * Q * op.density * w2 * c * (cl * np.cos(phi) - airfoil.cd0 * np.sin(phi))
            dq = 0.5 * Q * op.density * w2 * c * (cl * np.sin(phi) + airfoil.cd0 *
                                                   np.cos(phi)) * r
            return dt, dq

        def balance(v, r=r):
            return loads(v)[0] - 4 * np.pi * op.density * r * (op.airspeed + v) * v

        lower = -0.45 * op.airspeed if op.airspeed > 0 else 1e-9
        v = brentq(balance, lower, 60.0)
        dt, dq = loads(v)
        thrust += dt * dr
        torque += dq * dr
        gross += abs(dt) * dr
    return thrust, torque, gross


@pytest.mark.parametrize("name", ["hover", "cruise"])
def test_stiff_blade_agrees_with_bemt(name):
    doc = read_document(PROBLEM)
    doc["airfoil"]["model"] = "thin_airfoil"  # PAPER
    cond = doc["conditions"][name]
    cond.pop("ct_sigma")
    cond["trim"] = "collective"
    cond["collective_deg"] = 12.0 if name == "hover" else 51.0
    doc["inflow"]["tip_loss"] = "none"  # the BEMT below has no tip loss
    problem = load_problem(doc)
    model = RotorModel(problem)
    design = baseline_design(problem)
    props = model.blade.properties(design)
    stiff = BladeStructure(twist=props.structure.twist,
                           compliances=[c * 1e-6 for c in props.structure.compliances],
                           masses=props.structure.masses)
    props.structure = stiff
    sol = solve_condition(model, name, design, props)
    assert sol.converged
    cm = model.conditions[name]
    collective = float(sol.z[cm.layout.collective])
    edges = cm.geometry.element_edges
    twist = np.asarray(design.twist)

    def pitch(r):
        i = int(np.clip(np.searchsorted(edges, r) - 1, 0, len(twist) - 1))
        return collective + twist[i]

    thrust, torque, gross = _bemt(cm.geometry, cm.airfoil, cm.operating, pitch)
    # Peters-He (global wake, finite states) vs annular momentum (local): the two induced
    # velocity distributions differ by a few percent near the root and the tip. In cruise the
    # inboard sections carry negative thrust (windmilling), so the net thrust is a small
    # difference of large parts; the error is measured against the gross loading int |dT|.
    # Hover: 3% of the gross loading. Cruise: the section angle of attack (~2.5 deg) is a
    # small difference of pitch and inflow angle, and 1 m/s of induced velocity moves the
    # inflow angle at 0.75R by U_t/W^2 = 0.18 deg, i.e. ~7% of the thrust; the two inflow
    # models differ by ~0.5 m/s, so 6% of the gross loading there.
    tolerance = 0.03 if name == "hover" else 0.06
    assert abs(sol.outputs["thrust_N"] - thrust) < tolerance * gross
    # the cruise torque is ~ lift x sin(phi), phi ~ 45 deg: it follows the lift difference
    assert sol.outputs["torque_Nm"] == pytest.approx(torque, rel=0.04 if name == "hover"
                                                     else 0.06)


def test_condition_residual_jacobian_matches_finite_differences(baseline):
    problem, model, result = baseline
    cm = model.conditions["hover"]
    props = model.blade.properties(result.design)
    z = ca.SX.sym("z", cm.layout.n_states)
    r = cm.residual(z, props.structure)
    fun = ca.Function("r", [z], [r])
    jac = ca.Function("j", [z], [ca.jacobian(r, z)])
    z0 = result.conditions["hover"].z
    rng = np.random.default_rng(3)
    direction = rng.normal(size=z0.size) * np.maximum(np.abs(z0), 1e-3) * 1e-6
    exact = np.array(jac(z0)) @ direction
    fd = (np.array(fun(z0 + direction)) - np.array(fun(z0 - direction))).ravel() / 2
    scale = np.maximum(np.abs(exact), 1e-6 * np.max(np.abs(exact)))
    # central differences with relative step 1e-6: truncation ~1e-12 relative, round-off
    # ~1e-10 relative to the largest entries
    assert np.max(np.abs(exact - fd) / scale) < 1e-4
