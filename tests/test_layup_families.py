"""Layup families (issue 9): rules from 1, 2 or 4 design angles to every wall's plies, their
coupling pattern and signs, cross-checks between families and against the FE section, exact
derivatives, the problem file (list angles, vary: element / ply, explicit lists in the rotor)
and one-line errors for bad layup input.

Coupling signs, derived from first principles (box centred on the reference point, project
convention rotornlp/__init__.py: a positive CUS ply angle gives S[0,1] < 0, i.e. the wall's
shear-flow coupling h = R_g,eps/R_gg is positive for a positive ply). Membrane BAB form
(thinwall docstring): S[0,1] = -2 A_e ∮h / L, S[1,2] = -2 A_e ∮x3 h / L,
S[1,3] = -2 A_e ∮(-x2) h / L, S[0,2] = ∮A' x3, S[0,3] = ∮A' (-x2):

* cas_flap, theta > 0: top (x3 > 0) has h > 0, bottom (x3 < 0) h < 0, so ∮x3 h > 0 and
  S[1,2] < 0 -- a positive flap moment (top in tension) twists nose-up like tension on CUS.
* cas_lag, theta > 0: leading (x2 > 0) h > 0, trailing h < 0, so ∮(-x2) h < 0, S[1,3] > 0.
* ext_flap, |t1| > |t2|: the top is axially softer (A' falls with |theta|), S[0,2] =
  (b h / 2)(A'_top - A'_bottom) < 0, and the tension centre moves down (x3 < 0).
* ext_lag, |t1| > |t2|: leading softer, S[0,3] = (h w / 2)(A'_trailing - A'_leading) > 0, the
  tension centre moves aft (x2 < 0).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from rotornlp.blade import BladeModel, baseline_design
from rotornlp.errors import ProblemError
from rotornlp.problem import load_problem
from rotornlp.section import (
    Box,
    LayupRule,
    Material,
    blade_section_function,
    box_stiffness,
    layup_walls,
    tension_center,
)
from rotornlp.section.fe import fe_section_analysis

ROOT = Path(__file__).resolve().parents[1]
XV15 = str(ROOT / "problems" / "xv15.yaml")

AS4 = Material(E1=1.42e11, E2=9.8e9, E3=9.8e9, G12=6.0e9, G13=6.0e9, G23=4.83e9, nu12=0.42,
               nu13=0.42, nu23=0.5, density=1603.0)
D = np.radians
# XV-15-like box (0.12 x 0.045 m, 3 mm walls); 4 plies: symmetric balanced walls
WIDTH, HEIGHT, T = 0.12, 0.045, 0.003
PLIES = 4
ANGLES = {"cus": D(20.0), "cas_flap": D(20.0), "cas_lag": D(20.0),
          "ext_flap": D([30.0, 10.0]), "ext_lag": D([30.0, 10.0]),
          "ext_twist_bending": D([25.0, 10.0]), "fully_coupled": D([25.0, 10.0, -15.0, 5.0])}
# the six couplings: (row, column) of the 4x4 [extension, twist, flap, lag]
PAIRS = {"ext_twist": (0, 1), "ext_flap": (0, 2), "ext_lag": (0, 3), "twist_flap": (1, 2),
         "twist_lag": (1, 3), "flap_lag": (2, 3)}
NONZERO = {
    "cus": {"ext_twist"},
    "cas_flap": {"twist_flap"},
    "cas_lag": {"twist_lag"},
    "ext_flap": {"ext_flap"},
    "ext_lag": {"ext_lag"},
    "ext_twist_bending": {"ext_twist", "ext_flap", "twist_flap"},
    "fully_coupled": set(PAIRS),
}


def _stiffness(family, angles, plies=PLIES, wall_bending=True):
    box = Box.from_layup(WIDTH, HEIGHT, T, T, layup_walls(family, angles, plies))
    return np.asarray(box_stiffness(AS4, box, wall_bending=wall_bending))


def _normalized(s):
    d = np.sqrt(np.diag(s))
    return s / np.outer(d, d)


@pytest.mark.parametrize("family", list(NONZERO))
def test_coupling_pattern_of_each_family(family):
    """Which couplings a family creates (relative to sqrt(S_ii S_jj)): symmetry of the box
    makes the others vanish. Exactly (1e-12, round-off) in the membrane theory
    (wall_bending=False) and with the walls' own bending for every family whose walls are
    all one angle or symmetric balanced (4 plies): D16/D26 of the symmetric balanced walls
    leave a flap-twist (lag-twist) of order (t/h)^2 tan: bounded here by 1e-4 (computed
    3.3e-5). The present couplings are at least 0.05 of sqrt(S_ii S_jj) for these angles."""
    for wall_bending in (False, True):
        n = _normalized(_stiffness(family, ANGLES[family], wall_bending=wall_bending))
        for name, (i, j) in PAIRS.items():
            if name in NONZERO[family]:
                assert abs(n[i, j]) > 0.02, (family, name, n[i, j])
            else:
                small = 1e-12 if not wall_bending or family not in ("ext_flap", "ext_lag") \
                    else 1e-4
                assert abs(n[i, j]) < small, (family, name, wall_bending, n[i, j])


def test_coupling_signs_from_first_principles():
    """Signs derived in the module docstring (positive CUS -> S[0,1] < 0 is the convention)."""
    assert _stiffness("cus", D(20.0))[0, 1] < 0.0
    assert _stiffness("cus", D(-20.0))[0, 1] > 0.0
    assert _stiffness("cas_flap", D(20.0))[1, 2] < 0.0
    assert _stiffness("cas_flap", D(-20.0))[1, 2] > 0.0
    assert _stiffness("cas_lag", D(20.0))[1, 3] > 0.0
    s = _stiffness("ext_flap", D([30.0, 10.0]))  # top softer
    assert s[0, 2] < 0.0 and tension_center(s)[1] < 0.0
    assert _stiffness("ext_flap", D([10.0, 30.0]))[0, 2] > 0.0  # bottom softer
    s = _stiffness("ext_lag", D([30.0, 10.0]))  # leading softer
    assert s[0, 3] > 0.0 and tension_center(s)[0] < 0.0
    # balanced walls are even in their angle: the sign of t1, t2 does not matter
    np.testing.assert_allclose(_stiffness("ext_flap", D([-30.0, 10.0]), wall_bending=False),
                               _stiffness("ext_flap", D([30.0, -10.0]), wall_bending=False),
                               rtol=1e-12)


def test_ext_flap_membrane_coupling_matches_closed_form():
    """Independent of box_stiffness's assembly: with vertical walls at 0 deg, the membrane
    S[0,2] is (b h_m/2)(A'_top - A'_bottom) + b_0 b_2 / L, where the shear-flow vector b has no
    extension or flap entry for balanced walls (A16 = 0), so S[0,2] = (b h_m / 2) ΔA' with
    A' = A11 - A12^2/A22 of each wall (laminate.laminate_abd) and b, h_m the mid-line box."""
    from rotornlp.section import laminate_abd

    def a_prime(angle):
        pattern = [1, -1, -1, 1]
        a, _, _ = (np.asarray(m) for m in laminate_abd(AS4, [s * angle for s in pattern],
                                                      [T / 4] * 4))
        return a[0, 0] - a[0, 1] ** 2 / a[1, 1]

    b, h = WIDTH - T, HEIGHT - T
    expected = 0.5 * b * h * (a_prime(D(30.0)) - a_prime(D(10.0)))
    s = _stiffness("ext_flap", D([30.0, 10.0]), wall_bending=False)
    np.testing.assert_allclose(s[0, 2], expected, rtol=1e-12)


@pytest.mark.parametrize("family, coupling", [("cas_flap", "twist_flap"),
                                              ("ext_flap", "ext_flap"),
                                              ("ext_lag", "ext_lag")])
def test_family_coupling_against_fe_section(family, coupling):
    """The FE section (rotornlp.section.fe, a different formulation: 2D warping over a mesh
    of the walls) on the same box: the family's coupling within 2 % (the thin-wall closed
    form differs by O(t/h) corner effects: GJ 1.9 % here) and the same sign; the couplings
    the family must not create stay below 2e-3 of sqrt(S_ii S_jj) in the FE result too
    (cas_flap: exact by symmetry; balanced walls: measured 1e-5..1e-4)."""
    plies = 1 if family == "cas_flap" else PLIES
    angles = ANGLES[family]
    box = Box.from_layup(WIDTH, HEIGHT, T, T, layup_walls(family, angles, plies))
    thin = np.asarray(box_stiffness(AS4, box))
    fe = fe_section_analysis(AS4, box, (4, plies), timoshenko=False).classical
    i, j = PAIRS[coupling]
    np.testing.assert_allclose(fe[i, j], thin[i, j], rtol=0.02)
    n = _normalized(fe)
    for name, (a, b) in PAIRS.items():
        if name != coupling:
            assert abs(n[a, b]) < 2e-3, (name, n[a, b])


def test_families_reduce_to_each_other():
    """Cross-checks between rules: fully_coupled with equal angles is CUS; with (t, -t, 0, 0)
    cas_flap and (0, 0, t, -t) cas_lag; ext_twist_bending (t, -t) is cas_flap; vary: ply with
    all plies alike is the family itself. Exact (round-off, 1e-12 of the largest entry)."""
    t = D(17.0)

    def close(a, b):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.max(np.abs(b)))

    close(_stiffness("fully_coupled", [t] * 4), _stiffness("cus", t))
    close(_stiffness("fully_coupled", [t, -t, 0.0, 0.0]), _stiffness("cas_flap", t))
    close(_stiffness("fully_coupled", [0.0, 0.0, t, -t]), _stiffness("cas_lag", t))
    close(_stiffness("ext_twist_bending", [t, -t]), _stiffness("cas_flap", t))
    rule = LayupRule.family_rule("cus", PLIES, vary="ply")
    assert rule.n_angles == PLIES
    box = Box.from_layup(WIDTH, HEIGHT, T, T, rule.walls([t] * PLIES))
    close(np.asarray(box_stiffness(AS4, box)), _stiffness("cus", t))
    # explicit lists built from a family's lists are the family
    walls = layup_walls("ext_flap", D([30.0, 10.0]), PLIES)
    explicit = LayupRule.explicit(walls)
    assert explicit.n_angles == 0
    box = Box.from_layup(WIDTH, HEIGHT, T, T, explicit.walls(None))
    close(np.asarray(box_stiffness(AS4, box)), _stiffness("ext_flap", D([30.0, 10.0])))


def test_rule_lists_and_plies():
    """The documented ply lists (outer to inner) of each rule."""
    a, b = 0.3, 0.1
    assert layup_walls("cas_flap", a, 2) == {"top": [a, a], "leading": [0.0, 0.0],
                                             "bottom": [-a, -a], "trailing": [0.0, 0.0]}
    w = layup_walls("ext_flap", [a, b], 4)
    assert w["top"] == [a, -a, -a, a] and w["bottom"] == [b, -b, -b, b]
    assert w["leading"] == [0.0] * 4
    assert layup_walls("ext_lag", [a, b], 2)["trailing"] == [b, -b]
    w = layup_walls("fully_coupled", [0.1, 0.2, 0.3, 0.4], 1)
    assert (w["top"], w["bottom"], w["leading"], w["trailing"]) == ([0.1], [0.2], [0.3], [0.4])
    w = LayupRule.family_rule("cus", 3, vary="ply").walls([0.1, 0.2, 0.3])
    assert all(w[wall] == [0.1, 0.2, 0.3] for wall in w)
    with pytest.raises(ValueError, match="even"):
        LayupRule.family_rule("ext_lag", 3)
    with pytest.raises(ValueError, match="unbalance"):
        LayupRule.family_rule("ext_flap", 2, vary="ply")
    with pytest.raises(ValueError, match="2 angle"):
        layup_walls("ext_flap", [0.1], 2)


def test_section_function_derivative_wrt_design_angles():
    """CasADi Jacobian of the stiffness and mass outputs w.r.t. the four fully_coupled angles
    against central differences (step 1e-6 rad: truncation ~1e-12 relative, round-off
    ~1e-10; tolerance 1e-6 of the largest Jacobian entry)."""
    f = blade_section_function(AS4, LayupRule.family_rule("fully_coupled", 2))
    x0 = D(np.array([25.0, 10.0, -15.0, 5.0]))
    others = [0.12, 0.045, 0.003, 0.0025, 0.5, 2.0, 0.01, 0.0, 1e-4, 2e-3, 0.01]
    sym = ca.SX.sym("a", 4)
    out = f(*others[:4], sym, *others[4:])
    flat = ca.vertcat(ca.vec(out[0]), out[1])
    jac = ca.Function("j", [sym], [ca.jacobian(flat, sym), flat])
    exact = np.array(jac(x0)[0])
    step = 1e-6
    fd = np.zeros_like(exact)
    for k in range(4):
        e = np.zeros(4)
        e[k] = step
        fd[:, k] = (np.array(jac(x0 + e)[1]) - np.array(jac(x0 - e)[1])).ravel() / (2 * step)
    np.testing.assert_allclose(exact, fd, rtol=0, atol=1e-6 * np.max(np.abs(exact)))
    assert np.max(np.abs(exact[:16])) > 0.0


def test_problem_file_lists_bounds_and_vary():
    """YAML: one number for every angle, a list of k, vary: element (k x N, element-major),
    vary: ply (k x plies); the ply_angle design group and its bounds follow."""
    p = load_problem(XV15, ["section.layup.family=ext_flap", "section.layup.plies_per_wall=4",
                            "section.layup.ply_angle_deg=[-5, 5]"])
    var = p.design.variable("ply_angle")
    assert var.size == 2 and np.allclose(np.degrees(var.initial), [-5.0, 5.0])
    assert np.allclose(np.degrees(var.lower), -45.0)
    p = load_problem(XV15, ["section.layup.family=fully_coupled"])  # 5 deg everywhere = CUS
    assert np.allclose(np.degrees(p.design.variable("ply_angle").initial), [5.0] * 4)
    p = load_problem(XV15, ["section.layup.vary=element"])
    assert p.design.variable("ply_angle").size == p.n_elements
    p = load_problem(XV15, ["section.layup.family=ext_twist_bending",
                            "section.layup.vary=element", "section.layup.ply_angle_deg=[1, 2]"])
    initial = np.degrees(p.design.variable("ply_angle").initial)
    assert initial.size == 2 * p.n_elements
    assert np.allclose(initial[:4], [1.0, 2.0, 1.0, 2.0])  # element-major
    p = load_problem(XV15, ["section.layup.vary=ply", "section.layup.plies_per_wall=3"])
    assert p.design.variable("ply_angle").size == 3
    assert p.wall_layup([0.1, 0.2, 0.3])["bottom"] == [0.1, 0.2, 0.3]


@pytest.mark.parametrize("overrides, path", [
    (["section.layup.family=ext_flap", "section.layup.plies_per_wall=2",
      "section.layup.ply_angle_deg=[1, 2, 3]"], "section.layup.ply_angle_deg"),
    (["section.layup.family=ext_lag"], "section.layup.plies_per_wall"),
    (["section.layup.family=ext_flap", "section.layup.plies_per_wall=2",
      "section.layup.vary=ply"], "section.layup.vary"),
    (["section.layup.vary=sometimes"], "section.layup.vary"),
    (["section.layup.family=fully_coupled", "section.layup.ply_angle_deg=[1, 2, 3, 95]"],
     "section.layup.ply_angle_deg.3"),
    (["section.layup.family=ext_flap", "section.layup.plies_per_wall=2", "section.model=fe"],
     "section.layup.family"),
])
def test_bad_layup_input_names_the_path(overrides, path):
    with pytest.raises(ProblemError) as info:
        load_problem(XV15, overrides)
    assert info.value.path == path


def test_bad_layup_input_check_cli_exit_2():
    """`python -m rotornlp.solve --check` as a user runs it: one line on stderr naming the
    path, exit status 2, no traceback."""
    for overrides, path in [
        (["section.layup.family=ext_flap", "section.layup.ply_angle_deg=[1, 2, 3]",
          "section.layup.plies_per_wall=2"], "section.layup.ply_angle_deg"),
        (["section.layup.family=ext_flap"], "section.layup.plies_per_wall"),
    ]:
        cmd = [sys.executable, "-m", "rotornlp.solve", XV15, "--check"]
        for o in overrides:
            cmd += ["--set", o]
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=ROOT)
        assert run.returncode == 2, run.stderr
        lines = run.stderr.strip().splitlines()
        assert len(lines) == 1 and path in lines[0] and "Traceback" not in run.stderr


def _blade_stiffness(problem, design=None):
    model = BladeModel(problem)
    props = model.properties(design or baseline_design(problem))
    return [np.asarray(s) for s in props.stiffness]


def test_rotor_accepts_explicit_lists_and_per_element_angles():
    """The blade stage: explicit per-wall lists give the family's stiffness in every element;
    vary: element gives element i the stiffness of a uniform blade at element i's angles."""
    family = load_problem(XV15, ["section.layup.family=ext_flap",
                                 "section.layup.plies_per_wall=4",
                                 "section.layup.ply_angle_deg=[30, 10]"])
    walls = {w: [float(np.degrees(a)) for a in v]
             for w, v in layup_walls("ext_flap", D([30.0, 10.0]), 4).items()}
    explicit = load_problem(XV15, ["section.layup.family=explicit",
                                   "section.layup.ply_angle_deg=null",
                                   "section.layup.plies_per_wall=null",
                                   f"section.layup.walls_deg={walls}",
                                   "design.study=custom", "design.free={twist: true}"])
    for a, b in zip(_blade_stiffness(explicit), _blade_stiffness(family), strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.max(np.abs(b)))
    per_element = load_problem(XV15, ["section.layup.vary=element"])
    n = per_element.n_elements
    angles = D(np.linspace(-20.0, 15.0, n))
    design = baseline_design(per_element)
    design.ply_angle = angles
    got = _blade_stiffness(per_element, design)
    for i in (0, n // 2, n - 1):
        angle_deg = float(np.degrees(angles[i]))
        uniform = load_problem(XV15, [f"section.layup.ply_angle_deg={angle_deg!r}"])
        want = _blade_stiffness(uniform)[i]
        np.testing.assert_allclose(got[i], want, rtol=0, atol=1e-12 * np.max(np.abs(want)))
