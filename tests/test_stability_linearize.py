"""Perturbation equations of the rotor (rotornlp.stability): frequencies, frames, sensitivities.

References (independent of the code under test):
* Wright, Smith, Thresher & Wang (1982), J. Appl. Mech. 49, 197-202, Table 1: rotating uniform
  cantilever flap frequencies omega sqrt(m L^4/EI) at lambda = Omega sqrt(m L^4/EI), hub
  radius 0 (2 and 3 are used: lambda = 2 -> 4.1373, 22.6149; lambda = 3 -> 4.7973, 23.3203).
* A second-order (mass/stiffness) model written here: Hermite-cubic Euler-Bernoulli elements,
  M w_ddot + (K_EI + K_T) w = 0 with T(x) = m Omega^2 (L^2 - x^2)/2 for flap and
  K_EI + K_T - Omega^2 M for lag (the in-plane centrifugal softening).
* Rigid flapping about a hinge on the rotation axis is exactly 1/rev for any blade, and in
  the fixed frame the cyclic frequencies are the rotating ones shifted by +-Omega
  (multiblade transformation; e.g. Johnson, Rotorcraft Aeromechanics, ch. 15-16).
* Eigenvalue sensitivity: central finite differences of re-solved, re-trimmed steady states.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest
from paper_model import PAPER_PROBLEM

from rotornlp.analysis import solve_analysis
from rotornlp.beam.analysis import initial_guess
from rotornlp.blade import BladeDesign, BladeStructure, baseline_design
from rotornlp.model import RotorModel
from rotornlp.problem import load_problem
from rotornlp.rotor import Airfoil, ConditionModel, Operating, RotorGeometry
from rotornlp.stability import (
    collective_matrices,
    collective_system,
    cyclic_system,
    eigenvalue_sensitivity,
    modes,
    solve_steady_condition,
)

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

RADIUS, OMEGA = 5.0, 20.0
MASS, EI_FLAP, EI_LAG, GJ, I11 = 10.0, 2.0e5, 8.0e5, 1.0e5, 0.01
EA = 1.0e9


def uniform_condition(n, lam_rotation, root_offset=0.0):
    """A uniform blade, aerodynamics off (lift slope and drag zero), at Omega with EI_flap set
    by the rotation parameter lambda = Omega sqrt(m L^4/EI) of the span L = R - r0."""
    span = RADIUS - root_offset
    ei = MASS * span**4 * OMEGA**2 / lam_rotation**2
    geometry = RotorGeometry(
        blades=3, radius=RADIUS, precone=0.0,
        element_edges=np.linspace(root_offset, RADIUS, n + 1), aero_span=(root_offset, RADIUS),
        chord=lambda r: 0.3, reference_chord=0.3)
    airfoil = Airfoil(lift_slope=0.0, cd0=0.0, compressibility=False)
    # axial flow keeps the (uncoupled) inflow modes away from zero
    op = Operating("vacuum", OMEGA, 10.0, 1.2, 340.0, trim="collective", collective=0.0)
    cm = ConditionModel(geometry, airfoil, op, inflow_states=2, gauss_points=2)
    compliance = np.diag([1 / EA, 0, 0, 1 / GJ, 1 / ei, 1 / (4 * ei)])
    mass = np.diag([MASS, MASS, MASS, I11, 0.0, 0.0])
    structure = BladeStructure(np.zeros(n), [ca.DM(compliance)] * n, [ca.DM(mass)] * n)
    z0 = np.zeros(cm.layout.n_states)
    z0[cm.layout.beam] = initial_guess(cm.beam, cm.beam_properties(structure, 0.0),
                                       (0, 0, OMEGA), (0, 0, 10.0))
    z = solve_steady_condition(cm, structure, MASS * span, z0=z0)
    return cm, structure, z, ei, span


def beam_frequencies(system, kind):
    return np.array([m["frequency_rad_s"] if "frequency_rad_s" in m else m["imag"]
                     for m in modes(system, max_per_rev=40) if m["type"] == kind
                     and m["imag"] > 1e-6])


def hermite_frequencies(ei, span, n=40, lag=False):
    """Second-order reference: Euler-Bernoulli, Hermite cubics, consistent mass."""
    h = span / n
    size = 2 * (n + 1)
    k_mat, m_mat = np.zeros((size, size)), np.zeros((size, size))
    g, wg = np.polynomial.legendre.leggauss(6)
    for e in range(n):
        x0 = e * h
        ke = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h**2, -6 * h, 2 * h**2],
                                   [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h**2, -6 * h, 4 * h**2]])
        me = MASS * h / 420 * np.array([[156, 22 * h, 54, -13 * h],
                                        [22 * h, 4 * h**2, 13 * h, -3 * h**2],
                                        [54, 13 * h, 156, -22 * h],
                                        [-13 * h, -3 * h**2, -22 * h, 4 * h**2]])
        kg = np.zeros((4, 4))
        for s, w in zip((g + 1) / 2, wg / 2, strict=True):
            x = x0 + s * h
            tension = MASS * OMEGA**2 * (span**2 - x**2) / 2
            dn = np.array([(-6 * s + 6 * s**2) / h, 1 - 4 * s + 3 * s**2,
                           (6 * s - 6 * s**2) / h, -2 * s + 3 * s**2])
            kg += w * h * tension * np.outer(dn, dn)
        idx = slice(2 * e, 2 * e + 4)
        k_mat[idx, idx] += ke + kg - (OMEGA**2 * me if lag else 0)
        m_mat[idx, idx] += me
    k_mat, m_mat = k_mat[2:, 2:], m_mat[2:, 2:]  # cantilever root
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(m_mat, k_mat)).real)
    return np.sqrt(w2)


@pytest.fixture(scope="module")
def uniform_blade():
    out = {}
    for n in (16, 32):
        out[n] = uniform_condition(n, lam_rotation=3.0)
    return out


def test_collective_vacuum_reproduces_rotating_beam_frequencies(uniform_blade):
    """Aerodynamics off: the collective system's flap and lag frequencies, Richardson-
    extrapolated from 16 and 32 elements (the element relations are O(h^2)), match Wright
    et al. (1982) Table 1 (lambda = 3: 4.7973, 23.3203) and the Hermite second-order model
    (flap 1-2, lag 1-2) to 2e-4 relative: the intrinsic beam is extensible (the
    Euler-Bernoulli reference is not), an effect of order Omega^2 m L^2/EA = 1e-4 here
    (observed 5e-5 flap, 1.1e-4 lag), and the extrapolated mesh error of mode 2 is ~8e-5."""
    freqs = {}
    for n, (cm, structure, z, _ei, span) in uniform_blade.items():
        system = collective_system(cm, z, structure, MASS * span)
        freqs[n] = {k: beam_frequencies(system, k) for k in ("flap", "lag")}
    _, _, _, ei, span = uniform_blade[32]
    scale = np.sqrt(ei / (MASS * span**4))
    flap = (4 * freqs[32]["flap"][:2] - freqs[16]["flap"][:2]) / 3
    lag = (4 * freqs[32]["lag"][:2] - freqs[16]["lag"][:2]) / 3
    assert flap[0] / scale == pytest.approx(4.7973, rel=1e-4)
    assert flap[1] / scale == pytest.approx(23.3203, rel=2e-4)
    reference_flap = hermite_frequencies(ei, span)[:2]
    reference_lag = hermite_frequencies(4 * ei, span, lag=True)[:2]
    np.testing.assert_allclose(flap, reference_flap, rtol=2e-4)
    np.testing.assert_allclose(lag, reference_lag, rtol=2e-4)


def test_vacuum_modes_are_undamped(uniform_blade):
    """No aerodynamics, conservative gyroscopic structure: every beam eigenvalue is on the
    imaginary axis (|Re|/|lambda| below 1e-8; the eigensolver's round-off)."""
    cm, structure, z, ei, span = uniform_blade[16]
    for m in modes(collective_system(cm, z, structure, MASS * span), max_per_rev=40):
        if m["type"] != "inflow":
            assert abs(m["real"]) < 1e-8 * max(m["imag"], 1.0)


@pytest.fixture(scope="module")
def gimballed_uniform():
    return uniform_condition(10, lam_rotation=3.0, root_offset=0.1 * RADIUS)


def test_cyclic_vacuum_rigid_flap_and_frame_shift(gimballed_uniform):
    """Pinned at the gimbal on the rotation axis (rigid hub segment to r0 = 0.1 R): the first
    cyclic flap mode is rigid flapping, for a rigid body spinning about a3 and hinged about
    a2 nu^2 = (I_33 - I_11)/I_22 = 1 - i11 L / int m r^2 dr (= 1 - 1.08e-4 here; exactly 1/rev
    for a line of mass), mesh-independent since the rigid rotation is exact in the element
    relations (tolerance 3e-7, i.e. 3e-3 of the i11 term: the element-wise lumping of i11 and
    the centrifugal stretch); and the
    fixed-frame eigenvalues are the rotating ones shifted by +-i Omega (0 and 2/rev for the
    flapping)."""
    cm, structure, z, ei, span = gimballed_uniform
    rotating = cyclic_system(cm, z, structure, MASS * span, frame="rotating")
    fixed = cyclic_system(cm, z, structure, MASS * span, frame="fixed")
    rot_modes = [m for m in modes(rotating, max_per_rev=12) if m["type"] != "inflow"]
    flap = [m for m in rot_modes if m["type"] == "flap"]
    r0 = 0.1 * RADIUS
    nu = np.sqrt(1 - I11 * span / (MASS * (RADIUS**3 - r0**3) / 3))
    assert flap[0]["frequency_per_rev"] == pytest.approx(nu, abs=3e-7)
    # cos and sin copies are identical in vacuum: every rotating frequency twice
    fixed_freqs = np.array([m["imag"] for m in modes(fixed, max_per_rev=14)
                            if m["type"] != "inflow"])
    for m in rot_modes:
        if m["frequency_per_rev"] > 9:
            continue
        for shifted in (m["imag"] - OMEGA, m["imag"] + OMEGA):
            assert np.min(np.abs(fixed_freqs - abs(shifted))) < 1e-6 * OMEGA


@pytest.fixture(scope="module")
def xv15():
    problem = load_problem("problems/xv15.yaml", PAPER)
    model = RotorModel(problem)
    analysis = solve_analysis(problem, model=model)
    props = model.blade.properties(baseline_design(problem))
    return problem, model, analysis, props


def test_dynamic_residual_with_zero_rates_is_the_steady_residual(xv15):
    problem, model, analysis, props = xv15
    cm = model.conditions["hover"]
    z = ca.DM(analysis.conditions["hover"].z)
    steady = np.array(cm.residual(z, props.structure)).ravel()
    dynamic = np.array(cm.dynamic_residual(z, ca.DM.zeros(z.numel()),
                                           props.structure)).ravel()
    np.testing.assert_array_equal(steady, dynamic)


def test_fixed_frame_is_rotating_frame_shifted_with_aerodynamics(xv15):
    """XV-15 hover, cyclic system with blade aerodynamics and m = 1 Peters-He inflow: the
    two multiblade forms (rotating-frame inflow with the -K/+K coupling, fixed-frame blade
    equations with the +-Omega A couplings) are the same motion, so every fixed-frame
    eigenvalue is a rotating-frame one shifted by +-i Omega (to 1e-6 Omega: round-off of
    eigenvalues of two different matrices)."""
    problem, model, analysis, props = xv15
    cm = model.conditions["hover"]
    z = analysis.conditions["hover"].z
    mass = float(props.blade_mass)
    omega = cm.operating.omega
    rot = modes(cyclic_system(cm, z, props.structure, mass, "rotating"), max_per_rev=6)
    fixed = modes(cyclic_system(cm, z, props.structure, mass, "fixed"), max_per_rev=5)
    candidates = []
    for m in rot:
        for value in (complex(m["real"], m["imag"]), complex(m["real"], -m["imag"])):
            for shift in (-1j * omega, 1j * omega):
                candidates.append(value + shift)
    candidates = np.array(candidates)
    for m in fixed:
        value = complex(m["real"], m["imag"])
        assert np.min(np.abs(candidates - value)) < 1e-6 * omega


def test_damping_sensitivity_matches_finite_differences(xv15):
    """d lambda/d(ply angle) of the cruise collective first flap mode from left/right
    eigenvectors and CasADi dA, dB, with the re-trimmed steady state, against central
    differences (h = 1e-4 rad; truncation ~h^2 |lambda'''| and the 1e-10 Newton tolerance
    give ~1e-5 relative)."""
    problem, model, analysis, props = xv15
    cm = model.conditions["cruise"]
    base = baseline_design(problem)
    z0 = analysis.conditions["cruise"].z
    mass = float(props.blade_mass)

    def structure_of(ply):
        values = {k: base.group(k) for k in ("twist", "box_width", "box_height",
                                             "wall_thickness_horizontal",
                                             "wall_thickness_vertical", "nonstructural_mass")}
        return model.blade.properties(BladeDesign(ply_angle=ply, **values)).structure

    system = collective_system(cm, z0, props.structure, mass)
    flap = [m for m in modes(system) if m["type"] == "flap"][0]
    target = complex(flap["real"], flap["imag"])
    sens = eigenvalue_sensitivity(
        system, target,
        lambda z, p: tuple(collective_matrices(cm, z, structure_of(p[0]))),
        lambda z, p: cm.residual(z, structure_of(p[0])),
        z0, np.array([base.ply_angle]))[0]
    h = 1e-4
    values = []
    for sign in (1, -1):
        structure = structure_of(base.ply_angle + sign * h)
        z = solve_steady_condition(cm, structure, mass, z0=z0)
        lam = [complex(m["real"], m["imag"]) for m in
               modes(collective_system(cm, z, structure, mass))]
        values.append(lam[int(np.argmin(np.abs(np.array(lam) - target)))])
    fd = (values[0] - values[1]) / (2 * h)
    assert abs(sens - fd) < 1e-4 * abs(fd) + 1e-6


def test_fan_diagram_speed_change_reproduces_wright_lambda_2(uniform_blade):
    """The fan diagram's rotor-speed change (rotornlp.stability.fan.condition_at_speed,
    Newton continued from the state at the other speed): the uniform vacuum blade built for
    lambda = 3, run at 2/3 of its rotor speed, is the lambda = 2 blade of Wright et al. (1982)
    Table 1: flap 4.1373 and 22.6149 (omega sqrt(m L^4/EI)), Richardson-extrapolated from 16
    and 32 elements, 2e-4 relative (the budget of the lambda = 3 test above)."""
    from rotornlp.stability.fan import condition_at_speed

    freqs = {}
    for n, (cm, structure, z, _ei, span) in uniform_blade.items():
        slow = condition_at_speed(cm, 2.0 / 3.0 * OMEGA)
        assert slow.operating.omega == pytest.approx(2.0 / 3.0 * OMEGA, rel=1e-15)
        z_slow = solve_steady_condition(slow, structure, MASS * span, z0=z)
        freqs[n] = beam_frequencies(collective_system(slow, z_slow, structure, MASS * span),
                                    "flap")[:2]
    _, _, _, ei, span = uniform_blade[32]
    flap = (4 * freqs[32] - freqs[16]) / 3 / np.sqrt(ei / (MASS * span**4))
    assert flap[0] == pytest.approx(4.1373, rel=1e-4)
    assert flap[1] == pytest.approx(22.6149, rel=2e-4)


def test_damped_and_undamped_pencils_from_one_graph_equal_separate_builds(uniform_blade):
    """The post-check's one-graph path (the damping coefficient mu a symbol, evaluated at
    each value: collective_system / cyclic_system with ``dampings``) against one graph per
    value (a second construction): the same A and B to round-off (1e-12 of the largest
    entry), and mu does enter A (the damped and undamped A differ by more than that), so the
    comparison cannot pass on a graph that ignores the symbol."""
    cm, structure, z, _, span = uniform_blade[16]
    values = (2.0e-3, 0.0)
    for build in (collective_system, cyclic_system):
        together = build(cm, z, structure, MASS * span, dampings=values)
        apart = [build(cm, z, dataclasses.replace(structure, damping=v), MASS * span)
                 for v in values]
        for one, other in zip(together, apart, strict=True):
            for a, b in ((one.A, other.A), (one.B, other.B)):
                assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))
        change = np.max(np.abs(together[0].A - together[1].A))
        assert change > 1e-6 * np.max(np.abs(together[1].A))


def test_cached_functions_equal_a_graph_per_speed_and_design():
    """The analysis and stability Functions built once per mesh (rotornlp.graphs: state,
    design, damping and operating point as inputs) against graphs built with the numbers
    inside (the reference construction, rotornlp.graphs.built_per_call), on the XV-15 hover
    condition with its section data and tip loss, at 0.8 times its rpm and for a second
    design (ply angle +5 deg) at its rpm: the same steady state (1e-9 of each unknown's scale;
    Newton's tolerance is 1e-10 on the scaled rows) and the same collective and cyclic
    pencils, damped and undamped (1e-10 of the largest entry). The speed and the design do
    enter (the two states differ by far more), so the comparison cannot pass on a Function
    that ignores its inputs."""
    from rotornlp.graphs import built_per_call
    from rotornlp.stability.fan import condition_at_speed
    from rotornlp.stability.multiblade import cyclic_matrices

    problem = load_problem("problems/xv15.yaml")
    model = RotorModel(problem)
    base = baseline_design(problem)
    cm = model.conditions["hover"]
    z0 = solve_analysis(problem, base, model).conditions["hover"].z
    states = []
    for factor, dply in ((0.8, 0.0), (1.0, np.radians(5.0))):
        design = dataclasses.replace(base, ply_angle=np.asarray(base.ply_angle) + dply)
        props = model.blade.properties(design)
        structure, mass = props.structure, float(props.blade_mass)
        separate = condition_at_speed(cm, factor * cm.operating.omega)
        z_scale, _ = separate.scales(mass)
        dampings = (2.0e-3, 0.0)

        def pencils(z, separate=separate, structure=structure, dampings=dampings):
            return [*collective_matrices(separate, z, structure, dampings),
                    *[m[:2] for m in cyclic_matrices(separate, z, structure,
                                                     dampings=dampings)]]

        z_cached = solve_steady_condition(separate, structure, mass, z0=z0)
        cached = pencils(z_cached)
        with built_per_call():
            z_apart = solve_steady_condition(separate, structure, mass, z0=z0)
            apart = pencils(z_cached)
        assert np.max(np.abs(z_cached - z_apart) / z_scale) < 1e-9
        for one, other in zip(cached, apart, strict=True):
            for a, b in zip(one, other, strict=True):
                a, b = np.array(ca.DM(a)), np.array(ca.DM(b))
                assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))
        states.append(z_cached / z_scale)
    assert np.max(np.abs(states[0] - states[1])) > 1e-2
