"""Elastic-blade whirl flutter (rotornlp.stability.whirl_elastic) against independent limits.

* Stiff blades (EI, GJ, EA x 1e4): the elastic model becomes the rigid gimballed rotor of
  rotornlp.stability.whirl, an independent formulation (rigid-body dynamics, finite-rotation
  strip theory, uniform momentum inflow) -- eigenvalues and flutter speed must agree to the
  differences of the two models' aerodynamics (below).
* Aerodynamics off: the coupled frequencies of the blades and a wing mode are the uncoupled
  ones where they are apart and veer (no crossing) where they cross.
* The sparse shift-invert eigensolver against the dense QZ of the same pencil.
* Reed & Bland's propeller (tests/test_stability_whirl.py) is unchanged by this module.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla
from paper_model import PAPER_PROBLEM

from rotornlp.analysis import solve_analysis
from rotornlp.blade import baseline_design
from rotornlp.model import RotorModel
from rotornlp.problem import WingMode, load_problem
from rotornlp.stability.whirl import KT, flutter_speed, thrust_schedule, xv15_whirl_model
from rotornlp.stability.whirl_elastic import (
    elastic_whirl_model,
    sparse_eigenvalues,
)
from rotornlp.stability.whirl_elastic import flutter_speed as elastic_flutter_speed


@pytest.fixture(scope="module")
def xv15():
    # the problem these limits were established on (tests/paper_model.py): the rigid-blade
    # model's thin airfoil, no tip loss, no blade structural damping -- so that the stiff-blade
    # limit compares like with like
    problem = load_problem("problems/xv15.yaml", PAPER_PROBLEM)
    model = RotorModel(problem)
    design = baseline_design(problem)
    analysis = solve_analysis(problem, design, model)
    props = model.blade.properties(design)
    rigid = xv15_whirl_model(problem, props, design)
    fast = max(problem.conditions, key=lambda c: c.airspeed)
    schedule = thrust_schedule(analysis.conditions[fast.name].outputs["thrust_N"],
                               fast.density, fast.airspeed, rigid.density)
    return problem, props, design, rigid, schedule


@pytest.fixture(scope="module")
def stiff(xv15):
    problem, props, *_ = xv15
    model = elastic_whirl_model(problem, props, stiffness_scale=1e4)
    model._build()
    return model


def _pairs(lam):
    return sorted((complex(x) for x in lam if x.imag > 1e-6), key=lambda x: x.imag)


def test_stiff_blades_reproduce_the_rigid_blade_eigenvalues(xv15, stiff):
    """300 kt, sea level: each of the rigid model's 5 modes (gimbal regressing/advancing,
    wing beam, chord, torsion) has an elastic-model eigenvalue within 3 % in frequency; the
    real parts agree to 0.1 1/s for the lightly damped wing modes and to 10 % for the two
    heavily damped gimbal modes. The two models differ in their aerodynamics only: Peters-He
    dynamic inflow (m = 0, 1) against the rigid model's frozen uniform momentum inflow
    (v_i/V ~ 1 % here), the eq. 12 non-circulatory terms (absent in the rigid model), 6
    against 2 Gauss points per element and 2.5 deg precone (neglected by the rigid model);
    the flap damping of the gimbal modes is the part that the m = 1 inflow changes most."""
    _, _, _, rigid, schedule = xv15
    v = 300 * KT
    z = stiff.trim(v, schedule(v))
    modes, _ = stiff.eigenmodes(z, v, schedule(v), named=0)
    elastic = [complex(m["real"], m["imag"]) for m in modes]
    reference = _pairs(rigid.eigenvalues(v, schedule(v)))
    assert len(reference) == 5
    for k, lam in enumerate(reference):
        match = min(elastic, key=lambda e: abs(e - lam))
        assert abs(match.imag - lam.imag) <= 0.03 * lam.imag
        heavily_damped = k in (0, 4)
        tol = 0.10 * abs(lam.real) if heavily_damped else 0.1
        assert abs(match.real - lam.real) <= tol, (lam, match)


def test_stiff_blades_reproduce_the_rigid_blade_flutter_speed(xv15, stiff):
    """Same search (sweep 380-460 kt in 40 kt steps, bisection to 2 kt) on both models: the
    flutter speeds agree to 4 % (the eigenvalue differences of the test above: the wing beam
    damping differs by up to ~0.2 1/s near 400 kt, where it decreases by ~0.02 1/s per kt
    for the rigid model... about 10 kt), and the critical mode is a wing mode in both."""
    _, _, _, rigid, schedule = xv15
    v_rigid, _ = flutter_speed(rigid, schedule, 380, 460, 40, 2.0)
    result = elastic_flutter_speed(stiff, schedule, 380, 460, 40, 2.0, criteria=("any",))
    v_elastic = result["any"].flutter_speed_kt
    assert v_rigid is not None and v_elastic is not None
    assert abs(v_elastic - v_rigid) <= 0.04 * v_rigid
    assert result["any"].critical_mode.startswith("wing")


def test_sparse_eigenvalues_match_the_dense_pencil(xv15, stiff):
    """Every eigenvalue of the dense QZ with |lambda| <= 4 Omega and Re >= -0.8 Omega is
    found by the shift-invert ARPACK solve to 1e-8 relative (both solve the same pencil)."""
    _, _, _, _, schedule = xv15
    v = 250 * KT
    z = stiff.trim(v, schedule(v))
    system = stiff.system(z, v, schedule(v))
    dense = sla.eigvals(-system.B, system.A)
    dense = dense[np.isfinite(dense)]
    omega = stiff.omega
    dense = dense[(np.abs(dense) <= 4 * omega) & (dense.real >= -0.8 * omega)]
    sparse, _ = sparse_eigenvalues(system, omega)
    assert len(dense) >= 10  # the 5 rigid-rotor pairs (gimbal and wing)
    for lam in dense:
        assert np.min(np.abs(sparse - lam)) <= 1e-8 * max(abs(lam), omega)


def _axial_wing(data, frequency_hz):
    """One pure fore-aft (X, along the shaft) hub translation mode: it couples only to the
    blades' collective motion."""
    mode = WingMode("chord_x", frequency_hz, 0.0, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), None)
    return dataclasses.replace(data, modes=(mode,))


def test_aero_off_frequencies_match_apart_and_veer_at_crossing(xv15):
    """Vacuum (density 1e-9), elastic blades, one axial hub mode of frequency f_w. Blade
    reference: the collective flap 1 frequency f_b of the same blades with the hub held
    (f_w -> 1e3 f_b). Apart (f_w = f_b/2 and 2 f_b): the coupled frequencies are f_w and f_b
    to 3 % (a two-degree-of-freedom estimate gives shifts mu r^2/(1 - r^2) with the mass
    ratio mu = Q m_b p^2 / M below 0.05 for a ~47 kg blade on a ~970 kg support, r = 1/2:
    under 2 %). Crossing (f_w = f_b): the two branches do not cross; they stay apart by more
    than 1 % of f_b (the veering gap ~sqrt(mu) f_b) and each is a mixed wing/blade mode."""
    problem, props, *_ = xv15
    data = problem.whirl_flutter

    def coupled(f_w):
        model = elastic_whirl_model(problem, props, data=_axial_wing(data, f_w),
                                    aerodynamics=False)
        # the vacuum steady state (centrifugal only) stalls at a scaled residual ~2e-7: the
        # inflow rows divide loads ~1e-9 by their 1e-9 scale (round-off); ample to linearize
        z = model.trim(100 * KT, 0.0, tol=1e-6)
        modes, _ = model.eigenmodes(z, 100 * KT, 0.0, named=None)
        return [m for m in modes if m["frequency_hz"] > 0.5]

    far = coupled(1e3 * 8.0)
    flap = [m for m in far if m["name"] == "blade flap (collective)"]
    f_b = flap[0]["frequency_hz"]
    for ratio in (0.5, 2.0):
        f_w = ratio * f_b
        modes = coupled(f_w)
        freqs = np.array([m["frequency_hz"] for m in modes])
        assert np.min(np.abs(freqs - f_w)) <= 0.03 * f_w
        assert np.min(np.abs(freqs - f_b)) <= 0.03 * f_b
    modes = coupled(f_b)
    near = sorted(m["frequency_hz"] for m in modes if abs(m["frequency_hz"] - f_b) < 0.3 * f_b)
    assert len(near) >= 2
    gaps = np.diff(near)
    assert np.min(gaps) > 0.01 * f_b


def test_pitch_flap_root_kinematics():
    """Beam(pitch_flap=k) with the pinned root: theta_1 = k theta_2 and the reaction moment
    does no work on that motion, M_2 = -k M_1 (so M_1 dtheta_1 + M_2 dtheta_2 = 0)."""
    import casadi as ca

    from rotornlp.beam.model import Beam

    k = np.tan(np.radians(-15.0))
    beam = Beam(3, root="pinned_flap", pitch_flap=k)
    x = np.zeros(beam.n_states)
    x[3], x[4] = 7.0, 0.02  # root slots: reaction M_1 (N m), flap rotation theta_2 (rad)
    parts = beam.unpack(ca.DM(x))
    theta = np.array(parts["theta"])[:, 0]
    load = np.array(parts["root_load"]).ravel()
    assert theta[0] == pytest.approx(k * 0.02, rel=1e-15)
    assert load[4] == pytest.approx(-k * 7.0, rel=1e-15)
    assert load[3] * theta[0] + load[4] * theta[1] == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError):
        Beam(3, root="clamped", pitch_flap=k)


def test_axial_frame_velocity_is_an_airspeed_change(xv15):
    """The hub moving at dv along the shaft is the same flight at V + dv for the blade: the
    beam rows of dynamic_residual with frame_velocity = (0, 0, V + dv) equal those of the
    condition flown at V + dv (to round-off; the inflow rows keep the nominal lambda_f by
    design and are not compared)."""
    import casadi as ca

    problem, props, *_ = xv15
    model = elastic_whirl_model(problem, props)
    v, dv, thrust = 250 * KT, 3.0, 2.0e4
    base = model.numeric_condition(v, thrust)
    moved = model.numeric_condition(v + dv, thrust)
    z = base.initial_guess(model.structure)
    zdot = np.zeros_like(z)
    n_beam = base.layout.n_beam
    r_frame = np.array(base.dynamic_residual(ca.DM(z), ca.DM(zdot), model.structure,
                                             frame_velocity=(0, 0, v + dv))).ravel()
    r_speed = np.array(moved.dynamic_residual(ca.DM(z), ca.DM(zdot),
                                              model.structure)).ravel()
    scale = np.max(np.abs(r_speed[:n_beam]))
    np.testing.assert_allclose(r_frame[:n_beam], r_speed[:n_beam], atol=1e-12 * scale)


def test_shared_functions_take_the_blade_of_each_design(xv15):
    """The whirl Functions of a numeric blade are built once per rotor, wing and section model
    with the blade an input (rotornlp.stability.whirl_elastic._shared_functions): a second
    design (ply angle +5 deg, its own compliances, masses and autorotational inertia) trims to
    the same state (1e-9 of each unknown's scale) and gets the same coupled matrices (1e-10
    of the largest entry) as a model whose graphs are built with that blade inside
    (rotornlp.graphs.built_per_call), and they differ from the first design's (the blade does
    enter)."""
    from rotornlp.graphs import built_per_call

    problem, props, design, *_ = xv15
    model = RotorModel(problem)
    other = dataclasses.replace(design, ply_angle=np.asarray(design.ply_angle)
                                + np.radians(5.0))
    props_other = model.blade.properties(other)
    airspeed, thrust = 300 * KT, 8000.0
    first = elastic_whirl_model(problem, props)
    z_first = first.trim(airspeed, thrust)
    shared = elastic_whirl_model(problem, props_other)
    z_shared = shared.trim(airspeed, thrust, z0=z_first)
    a_shared, b_shared, _ = shared.matrices(z_shared, airspeed, thrust)
    with built_per_call():
        own = elastic_whirl_model(problem, props_other)
        z_own = own.trim(airspeed, thrust, z0=z_first)
        a_own, b_own, _ = own.matrices(z_own, airspeed, thrust)
    z_scale, _ = shared.numeric_condition(airspeed, thrust).scales(shared.blade_mass)
    assert np.max(np.abs(z_shared - z_own) / z_scale) < 1e-9
    for a, b in ((a_shared, a_own), (b_shared, b_own)):
        assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))
    assert np.max(np.abs(z_shared - z_first) / z_scale) > 1e-4
