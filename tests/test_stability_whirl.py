"""Whirl flutter model (rotornlp.stability.whirl) against classical results.

References:
* Houbolt & Reed (1962), "Propeller dynamics and aeroelastic effects", J. Aerospace Sci. 29:
  quasi-steady strip theory of a rigid propeller on a nacelle pivoted in pitch and yaw. The
  aerodynamic moments about the pivot are re-derived here by hand (below), with the
  propeller of Reed & Bland, NASA TN D-659 (1961), Table I (polar inertia 175 slug ft^2,
  pitch/yaw inertia 1375 slug ft^2, R = 6.75 ft, chord 1.458 ft, rho = 0.001496 slug/ft^3,
  pivot 0.3778 R behind the propeller, lift slope 2 pi); 3 blades of constant chord (the TN's
  planform is not at hand), its speeds and blade angles chosen here.
* Gyroscopic whirl without aerodynamics: I w^2 -/+ J Omega w - K = 0 (Reed 1966 review).
* 3 equally spaced blades in axial flow: the summed (fixed-frame) coefficients do not depend
  on the azimuth of the rotor (the 2/rev terms cancel).
"""

from __future__ import annotations

import numpy as np
import pytest
from paper_model import PAPER_PROBLEM

from rotornlp.blade import baseline_design
from rotornlp.model import RotorModel
from rotornlp.problem import load_problem
from rotornlp.stability.whirl import (
    FT,
    SLUG_FT2,
    Proprotor,
    SupportMode,
    WhirlModel,
    vacuum_whirl_frequencies,
    xv15_whirl_model,
)

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

RHO = 0.001496 * 14.593903 / FT**3  # kg/m^3
RADIUS = 6.75 * FT
CHORD = 1.458 * FT
PIVOT = 0.3778 * RADIUS
J_POLAR = 175 * SLUG_FT2
I_PIVOT = 1375 * SLUG_FT2
OMEGA, AIRSPEED = 120.0, 120.0


def reed_model(stiffness=1.0e6, density=RHO, blade_angle_075=None):
    x, w = np.polynomial.legendre.leggauss(20)
    lo = 0.2 * RADIUS
    stations = lo + (x + 1) / 2 * (RADIUS - lo)
    weights = w / 2 * (RADIUS - lo)
    beta = np.arctan(AIRSPEED / (OMEGA * stations)) + 0.06  # blade angle (rad)
    ref = np.interp(0.75 * RADIUS, stations, beta)
    rotor = Proprotor(blades=3, radius=RADIUS, omega=OMEGA, stations=stations,
                      weights=weights, chord=np.full(20, CHORD), twist=beta - ref,
                      lift_slope=2 * np.pi, cd0=0.0, polar_inertia=J_POLAR, mass=0.0,
                      diametral_inertia=0.0, gimbal=False, compressibility=False)
    modes = [SupportMode("pitch", (0, 0, 0), (0, 1, 0), I_PIVOT, stiffness),
             SupportMode("yaw", (0, 0, 0), (0, 0, 1), I_PIVOT, stiffness)]
    return WhirlModel(rotor, modes, PIVOT, density), stations, weights, beta, ref


def houbolt_reed_moments(stations, weights, beta):
    """Hand-derived strip theory (no induced velocity, no drag): returns (K, C) with
    M_aero = -K [theta, psi] - C [theta_dot, psi_dot] about the pivot.

    Section at radius r, azimuth phi, blade angle b: U_T = Omega r + V (theta cos phi + psi sin
    phi) - a (psi_dot sin phi + theta_dot cos phi), U_P = V + r (theta_dot sin phi - psi_dot
    cos phi), pitch rate about the span Omega_1 = theta_dot cos phi + psi_dot sin phi. With
    k = rho c a0 / 2 the eq. 12 circulatory loads give thrust f_T = k (U_T sin b - U_P cos b +
    c Omega_1/2) U_T and in-plane drag f_H = k (...) U_P. Moments about the pivot of
    f_T e_X - f_H e_t at a e_X + r e_r: M_Y = r sin(phi) f_T + a cos(phi) f_H,
    M_Z = -r cos(phi) f_T + a sin(phi) f_H; averaged over the azimuth (Q blades). The steady
    torque M_x0 = -Q int r f_H tilts with the shaft (+psi M_x0, -theta M_x0); with Rodrigues
    parameters as coordinates the virtual rotation is (I + eps~/2) d eps, which takes half of
    it back. The quarter-chord moment m1 = -(rho c^3 a0/32) W2 Omega_1 about the span axis
    e_r adds <cos(phi) m1> to M_Y and <sin(phi) m1> to M_Z (W2 = U_T cos b + U_P sin b)."""
    k = 0.5 * RHO * CHORD * 2 * np.pi
    u_t, u_p = OMEGA * stations, AIRSPEED
    sb, cb = np.sin(beta), np.cos(beta)
    t_t = k * (2 * u_t * sb - u_p * cb)
    t_p = -k * u_t * cb
    t_w = k * CHORD / 2 * u_t
    h_t = k * u_p * sb
    h_p = k * (u_t * sb - 2 * u_p * cb)
    h_w = k * CHORD / 2 * u_p
    h0 = k * (u_t * sb - u_p * cb) * u_p
    m_w = -RHO * CHORD**3 * 2 * np.pi / 32 * (u_t * cb + u_p * sb)  # d m1 / d Omega_1
    q = 3
    a, r, v = PIVOT, stations, AIRSPEED
    mx0 = -q * np.sum(weights * r * h0)

    def integral(values):
        return q * np.sum(weights * values)

    # M_Y and M_Z coefficients of [theta, psi] and [theta_dot, psi_dot]
    my_q = np.array([integral(a * h_t * v / 2), integral(r * t_t * v / 2) + mx0 / 2])
    my_qd = np.array([integral(r**2 * t_p / 2 - a**2 * h_t / 2 + a * h_w / 2 + m_w / 2),
                      integral(-r * t_t * a / 2 + r * t_w / 2 - a * r * h_p / 2)])
    mz_q = np.array([integral(-r * t_t * v / 2) - mx0 / 2, integral(a * h_t * v / 2)])
    mz_qd = np.array([integral(r * t_t * a / 2 - r * t_w / 2 + a * r * h_p / 2),
                      integral(r**2 * t_p / 2 - a**2 * h_t / 2 + a * h_w / 2 + m_w / 2)])
    return -np.vstack([my_q, mz_q]), -np.vstack([my_qd, mz_qd])


def test_aerodynamic_derivatives_match_houbolt_reed_strip_theory():
    """The CasADi linearization of the finite-rotation blade-element model reproduces the
    hand-derived quasi-steady pivot moments (stiffness and damping, 2x2 each) to 1e-9
    relative to the largest entry (same quadrature; the two differ only in round-off)."""
    model, stations, weights, beta, ref = reed_model()
    c_a, k_a = model.aero_matrices(ref, 0.0, AIRSPEED)
    k_ref, c_ref = houbolt_reed_moments(stations, weights, beta)
    np.testing.assert_allclose(k_a, k_ref, atol=1e-9 * np.max(np.abs(k_ref)))
    np.testing.assert_allclose(c_a, c_ref, atol=1e-9 * np.max(np.abs(c_ref)))
    # the classical structure: equal direct terms, antisymmetric cross-coupling
    assert k_a[0, 0] == pytest.approx(k_a[1, 1], rel=1e-9)
    assert k_a[0, 1] == pytest.approx(-k_a[1, 0], rel=1e-9)


def test_vacuum_gyroscopic_whirl_frequencies():
    """Without air the two whirl modes are at sqrt(K/I + (J Omega/2I)^2) -/+ J Omega/(2I)."""
    stiffness = 2.0e6
    model, *_ = reed_model(stiffness=stiffness, density=0.0)
    mass, gyro, damping, k_s = model.structural_matrices()
    n = model.n_dof
    state = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(mass, k_s), -np.linalg.solve(mass, gyro + damping)]])
    freqs = np.sort(np.abs(np.linalg.eigvals(state).imag))[::2]
    backward, forward = vacuum_whirl_frequencies(J_POLAR, I_PIVOT, stiffness, OMEGA)
    np.testing.assert_allclose(freqs, [backward, forward], rtol=1e-12)


def test_zero_damping_whirl_boundary_from_the_characteristic_equation():
    """Isotropic pivot, no structural damping: a 2x2 block [[a, b], [-b, a]] acting on
    (theta, psi) is multiplication by a - i b on zeta = theta + i psi, so the characteristic
    equation is I s^2 + (D - i (J Omega + d)) s + K + k - i e = 0 with the hand-derived
    direct and cross damping D, d and stiffness k, e. At neutral stability s = i w:
    w = e/D and K_crit = I w^2 - (J Omega + d) w - k. The model's eigenvalues change sign
    there: Re > 0 just below K_crit, Re < 0 just above (1 % either side)."""
    model, stations, weights, beta, ref = reed_model()
    k_ref, c_ref = houbolt_reed_moments(stations, weights, beta)
    w = k_ref[0, 1] / c_ref[0, 0]
    k_crit = I_PIVOT * w**2 - (J_POLAR * OMEGA + c_ref[0, 1]) * w - k_ref[0, 0]
    assert k_crit > 0
    for factor, sign in ((0.99, 1), (1.01, -1)):
        m, *_ = reed_model(stiffness=factor * k_crit)
        mass, gyro, damping, k_s = m.structural_matrices()
        c_a, k_a = m.aero_matrices(ref, 0.0, AIRSPEED)
        state = np.block([[np.zeros((2, 2)), np.eye(2)],
                          [-np.linalg.solve(mass, k_s + k_a),
                           -np.linalg.solve(mass, gyro + c_a)]])
        assert sign * np.max(np.linalg.eigvals(state).real) > 0


def test_three_bladed_coefficients_are_time_invariant():
    """XV-15 model (gimbal, delta-3, wing modes): the aerodynamic matrices at two rotor
    azimuths agree to round-off (1e-9 of the largest entry)."""
    problem = load_problem("problems/xv15.yaml", PAPER)
    model = RotorModel(problem)
    design = baseline_design(problem)
    whirl = xv15_whirl_model(problem, model.blade.properties(design), design)
    collective, v_i = whirl.trim(8000.0, 150.0)
    c0, k0 = whirl.aero_matrices(collective, v_i, 150.0, azimuth=0.0)
    c1, k1 = whirl.aero_matrices(collective, v_i, 150.0, azimuth=0.7)
    np.testing.assert_allclose(k1, k0, atol=1e-9 * np.max(np.abs(k0)))
    np.testing.assert_allclose(c1, c0, atol=1e-9 * np.max(np.abs(c0)))
    # steady in-plane hub loads vanish by symmetry (only the thrust works on the fore-aft
    # chord mode): gimbal rows and the pitch/heave rows are zero
    steady = whirl.info["steady_generalized_forces"]
    assert np.all(np.abs(steady[[0, 1, 2, 4]]) < 1e-9 * 8000.0)
    assert steady[3] == pytest.approx(8000.0, rel=1e-9)


def test_shared_aero_function_takes_the_twist_of_each_design():
    """The aerodynamic Function is built once per rotor and support geometry with the twist an
    input (WhirlModel._cached_aero_function): a second design with another twist (the
    baseline's plus 4 deg at the tip, linear in span) gets the same matrices as a Function
    built for it with its twist inside (1e-12 of the largest entry), and they differ from
    the first design's by far more (the twist does enter)."""
    import dataclasses

    import casadi as ca

    problem = load_problem("problems/xv15.yaml", PAPER)
    model = RotorModel(problem)
    design = baseline_design(problem)
    whirl = xv15_whirl_model(problem, model.blade.properties(design), design)
    collective, v_i = whirl.trim(8000.0, 150.0)
    c_first, k_first = whirl.aero_matrices(collective, v_i, 150.0)
    stations = np.asarray(whirl.rotor.stations)
    extra = np.radians(4.0) * stations / stations[-1]
    other = dataclasses.replace(whirl, rotor=dataclasses.replace(
        whirl.rotor, twist=np.asarray(whirl.rotor.twist) + extra), info={})
    c_shared, k_shared = other.aero_matrices(collective, v_i, 150.0)
    n = other.n_dof
    q, qd, t = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("t")
    forces = other.generalized_aero_forces(q, qd, t, collective, v_i, 150.0)
    own = ca.Function("own", [q, qd, t], [ca.jacobian(forces, qd), ca.jacobian(forces, q)])
    c_own, k_own = (-np.array(m) for m in own(np.zeros(n), np.zeros(n), 0.0))
    np.testing.assert_allclose(k_shared, k_own, atol=1e-12 * np.max(np.abs(k_own)))
    np.testing.assert_allclose(c_shared, c_own, atol=1e-12 * np.max(np.abs(c_own)))
    assert np.max(np.abs(k_shared - k_first)) > 1e-3 * np.max(np.abs(k_first))
