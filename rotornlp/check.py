"""The ``--check`` text: the baseline blade of a validated problem, nothing solved.

Per element: the box (rotornlp.section.Box from the layup), its classical 4x4 stiffness
[extension, twist, flap, lag] about the quarter-chord reference (N, N m^2, N m), the
extension-twist parameter beta_14 = S14 / sqrt(S11 S44) = S[0,1] / sqrt(S[0,0] S[1,1]), the
mass per length of the box walls and of the whole section (box + nonstructural + fixed
distributed mass, kg/m); the blade totals (mass, autorotational inertia, box-inside-airfoil
margin, thin-wall ratio) against the problem's limits; the conditions and the free design
variables.

Printed by ``python -m rotornlp.solve --check`` and ``RotorProblem.check_report()``. Reads a
rotornlp.problem.Problem and the section stage only, so the API and the command line both
import it from here.
"""

from __future__ import annotations

import math

import numpy as np

from rotornlp.problem import Problem
from rotornlp.section import (
    Box,
    FixedMass,
    box_stiffness,
    extension_twist_parameter,
    section_mass,
)
from rotornlp.section.geometry import box_inside_airfoil_margins, thin_wall_ratios


def baseline_sections(problem: Problem) -> list[dict]:
    """Per-element baseline section data (SI) from rotornlp.section: the Box, its 4x4
    stiffness [extension, twist, flap, lag] about the reference point, beta_14, and the
    section mass properties (box + nonstructural + fixed mass)."""
    out = []
    for i in range(problem.n_elements):
        walls = problem.wall_layup(element=i)
        box = Box.from_layup(
            float(problem.box_width[i]),
            float(problem.box_height[i]),
            float(problem.wall_thickness_horizontal[i]),
            float(problem.wall_thickness_vertical[i]),
            walls,
            center=(float(problem.box_center_x2[i]), 0.0),
        )
        stiffness = np.asarray(box_stiffness(problem.material, box), dtype=float)
        fixed = FixedMass(
            mass_per_length=float(problem.fixed_mass_per_length[i]),
            x2=float(problem.fixed_mass_x2[i]),
            x3=0.0,
            i22=float(problem.fixed_mass_i22[i]),
            i33=float(problem.fixed_mass_i33[i]),
        )
        box_only = section_mass(problem.material, box)
        total = section_mass(problem.material, box, float(problem.nonstructural_mass[i]), fixed)
        out.append(
            {
                "box": box,
                "stiffness": stiffness,
                "beta_14": float(extension_twist_parameter(stiffness)),
                "box_mass_per_length": float(box_only["mass_per_length"]),
                "mass": total,
            }
        )
    return out


def _verdict(ok: bool) -> str:
    return "pass" if ok else "FAIL"


def check_report(problem: Problem) -> str:
    """The ``--check`` text: baseline blade per element and totals against the limits."""
    sections = baseline_sections(problem)
    return "\n".join(_element_lines(problem, sections) + _total_lines(problem, sections)
                     + _condition_lines(problem))


def _element_lines(problem: Problem, sections: list[dict]) -> list[str]:
    """The rotor line and the per-element table of the baseline blade."""
    n = problem.n_elements
    radius = problem.radius
    lines = []
    add = lines.append
    add(f"problem {problem.name}: valid ({problem.source or 'in memory'})")
    layup = problem.layup
    if layup.family == "explicit":
        layup_text = "explicit per-wall layup"
    else:
        layup_text = layup.describe()
    add(
        f"rotor: {problem.blades} blades, R = {radius:g} m, sigma = {problem.solidity:.4f}, "
        f"precone {math.degrees(problem.precone):g} deg; {n} elements from r/R "
        f"{problem.root_radius / radius:.4f}, L = {problem.element_lengths[0]:.4f} m; "
        f"layup {layup_text}; material {problem.material_name or 'unnamed'}"
    )
    add("")
    add("baseline blade (element midpoints)")
    add(
        f"{'el':>2} {'r/R':>6} {'chord':>6} {'t/c':>6} {'twist':>6} {'W':>6} {'H':>6} "
        f"{'t_h':>5} {'t_v':>5} {'m_box':>6} {'m':>6} {'EA':>9} {'GJ':>9} {'EI_flap':>9} "
        f"{'EI_lag':>9} {'S14':>10} {'beta14':>7}"
    )
    add(
        f"{'':>2} {'':>6} {'m':>6} {'':>6} {'deg':>6} {'mm':>6} {'mm':>6} {'mm':>5} {'mm':>5} "
        f"{'kg/m':>6} {'kg/m':>6} {'N':>9} {'N m^2':>9} {'N m^2':>9} {'N m^2':>9} "
        f"{'N m':>10} {'':>7}"
    )
    mass_per_length = np.zeros(n)
    for i, sec in enumerate(sections):
        s = sec["stiffness"]
        mass_per_length[i] = sec["mass"]["mass_per_length"]
        add(
            f"{i:>2} {problem.element_midpoints[i] / radius:6.4f} {problem.chord[i]:6.4f} "
            f"{problem.thickness_ratio[i]:6.4f} {math.degrees(problem.twist[i]):6.2f} "
            f"{1e3 * problem.box_width[i]:6.1f} {1e3 * problem.box_height[i]:6.1f} "
            f"{1e3 * problem.wall_thickness_horizontal[i]:5.2f} "
            f"{1e3 * problem.wall_thickness_vertical[i]:5.2f} "
            f"{sec['box_mass_per_length']:6.3f} {mass_per_length[i]:6.3f} "
            f"{s[0, 0]:9.3e} {s[1, 1]:9.3e} {s[2, 2]:9.3e} {s[3, 3]:9.3e} "
            f"{s[0, 1]:10.3e} {sec['beta_14']:7.4f}"
        )
    add("m_box: box walls only; m: box + nonstructural + fixed distributed mass")
    add("")
    return lines


def _total_lines(problem: Problem, sections: list[dict]) -> list[str]:
    """Blade mass and inertia, box-in-airfoil margin and thin-wall ratio against the limits."""
    lines = []
    add = lines.append
    mass_per_length = np.array([float(sec["mass"]["mass_per_length"]) for sec in sections])
    c = problem.constraints
    mass = problem.blade_mass(mass_per_length)
    inertia = problem.autorotational_inertia(mass_per_length)
    box_mass = float(np.dot([sec["box_mass_per_length"] for sec in sections],
                            problem.element_lengths))
    nsm_mass = float(np.dot(problem.nonstructural_mass, problem.element_lengths))
    fixed_mass = float(np.dot(problem.fixed_mass_per_length, problem.element_lengths))
    lumped_mass = sum(m.mass for m in problem.lumped_masses)
    add("blade totals (one blade)")
    add(
        f"  mass {mass:.3f} kg = box {box_mass:.3f} + nonstructural {nsm_mass:.3f} "
        f"+ fixed distributed {fixed_mass:.3f} + lumped {lumped_mass:.3f}"
    )
    if c.blade_mass_max is not None:
        add(
            f"  blade mass {mass:.3f} kg <= {c.blade_mass_max:g} kg: "
            f"{_verdict(mass <= c.blade_mass_max)} ({100 * (mass / c.blade_mass_max - 1):+.3f}%)"
        )
    if c.autorotational_inertia_min is not None:
        limit = c.autorotational_inertia_min
        add(
            f"  autorotational inertia {inertia:.3f} kg m^2 >= {limit:g} kg m^2: "
            f"{_verdict(inertia >= limit)} ({100 * (inertia / limit - 1):+.3f}%)"
        )
    else:
        add(f"  autorotational inertia {inertia:.3f} kg m^2")
    margins = np.atleast_2d(
        box_inside_airfoil_margins(
            problem.box_width, problem.box_height, problem.box_center_x2, problem.chord,
            problem.thickness_ratio, clearance=c.box_clearance,
        )
    )
    worst = float(np.min(margins))
    where = int(np.unravel_index(np.argmin(margins), margins.shape)[0])
    state = "enforced" if c.box_inside_airfoil else "not enforced"
    add(
        f"  box inside airfoil ({state}, clearance {1e3 * c.box_clearance:g} mm): smallest "
        f"margin {1e3 * worst:.2f} mm (element {where}): {_verdict(worst >= 0.0)}"
    )
    ratios = np.atleast_2d(
        thin_wall_ratios(
            problem.box_width, problem.box_height, problem.wall_thickness_horizontal,
            problem.wall_thickness_vertical,
        )
    )
    if c.thin_wall_ratio_max is not None:
        add(
            f"  thin-wall ratio max(t_h/H, t_v/W) {np.max(ratios):.4f} <= "
            f"{c.thin_wall_ratio_max:g}: {_verdict(np.max(ratios) <= c.thin_wall_ratio_max)}"
        )
    add("")
    return lines


def _condition_lines(problem: Problem) -> list[str]:
    """Each condition with its trim target, metric, weight and limits; the free variables."""
    c = problem.constraints
    lines = ["conditions"]
    add = lines.append
    for cond in problem.conditions:
        target = (
            f"C_T/sigma {cond.ct_sigma:g} (T = {cond.thrust / 1e3:.2f} kN)"
            if cond.trim == "ct_sigma"
            else f"thrust {cond.thrust / 1e3:.2f} kN held (C_T/sigma {cond.ct_sigma:.4g})"
            if cond.trim == "thrust"
            else f"collective {math.degrees(cond.collective):g} deg"
        )
        limit = c.alpha_075_max.get(cond.name)
        alpha = f", alpha_0.75 <= {math.degrees(limit):g} deg" if limit is not None else ""
        if cond.name in c.shaft_torque_max:
            alpha += f", torque <= {c.shaft_torque_max[cond.name]:g} N m"
        if cond.name in c.tip_mach_max:
            alpha += f", tip Mach <= {c.tip_mach_max[cond.name]:g}"
        if cond.rotor_speed_free:
            lo, hi = (w * 30.0 / math.pi for w in cond.omega_bounds)
            alpha += f"; rotor speed free in [{lo:g}, {hi:g}] rpm"
        add(
            f"  {cond.name}: {cond.rpm:g} rpm (Omega {cond.omega:.3f} rad/s), V "
            f"{cond.airspeed:.2f} m/s, h {cond.altitude:.0f} m, rho {cond.density:.5f} kg/m^3, "
            f"a {cond.speed_of_sound:.2f} m/s, helical tip Mach {cond.helical_tip_mach:.3f}; "
            f"{target}; {cond.metric}, weight {problem.objective.weights[cond.name]:g}{alpha}"
        )
    free = [v.name for v in problem.design.variables if v.free]
    add("")
    add(
        f"design: study {problem.design.study}, {problem.n_design} free variables"
        + (f" ({', '.join(free)})" if free else "")
    )
    return lines
