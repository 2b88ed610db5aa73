"""Command line: ``python -m rotornlp.solve PROBLEM.yaml [--set path=value ...] [--check]``.

``--check`` validates the problem and prints the baseline blade (per-element geometry, mass
and section stiffness; blade totals against their limits) without solving anything.

Built on the public API: the problem is loaded by ``rotornlp.api.load`` (a RotorProblem) and
solved by the jobs of rotornlp.run (``RotorProblem.analyze`` / ``optimize``; the Result
writes result.json, report.md and the plots). This module parses the arguments, refuses
meaningless combinations, prints the summary and returns the exit status.

Bad input (any ``ProblemError``): one line ``error: <path>: <message>`` on stderr, exit
status 2, no traceback, nothing written. Exit 0 otherwise (a baseline that violates a
constraint is reported as FAIL, it is not bad input).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from rotornlp.errors import EXIT_BAD_INPUT, EXIT_OK, ProblemError
from rotornlp.problem import Problem
from rotornlp.section import (
    Box,
    FixedMass,
    box_stiffness,
    extension_twist_parameter,
    section_mass,
)
from rotornlp.section.geometry import box_inside_airfoil_margins, thin_wall_ratios


class _Parser(argparse.ArgumentParser):
    """argparse with the project's one-line error and exit status 2."""

    def error(self, message):  # noqa: D401 -- argparse API
        print(" ".join(f"error: {message}".split()), file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="python -m rotornlp.solve",
        description="Aeroelastic tailoring of a composite tilt-rotor blade (CasADi/Ipopt).",
    )
    parser.add_argument("problem", help="problem file (YAML), e.g. problems/xv15.yaml")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="override a value of the problem file (repeatable), e.g. "
        "--set conditions.hover.ct_sigma=0.10",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="validate the problem and print the baseline blade; solve nothing",
    )
    parser.add_argument(
        "--analysis",
        action="store_true",
        help="solve the steady state of every condition at a fixed design (no optimization)",
    )
    parser.add_argument(
        "--design-from",
        metavar="RESULT.json",
        help="with --analysis: evaluate the design stored in a result.json",
    )
    parser.add_argument("--out", default="out", help="output directory (default: out)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument(
        "--strategy",
        choices=("sand", "nested-fd", "nested-exact"),
        default="sand",
        help="optimization strategy: sand (one Ipopt solve, default), nested-fd (analysis "
        "converged at every design, forward-difference gradients, SLSQP) or nested-exact "
        "(the same with exact implicit-function gradients); see rotornlp.nested",
    )
    parser.add_argument(
        "--time-limit",
        type=float,
        metavar="SECONDS",
        help="nested strategies: stop after SECONDS and report the best feasible design so "
        "far with status time_limit (never optimal)",
    )
    parser.add_argument(
        "--no-stability",
        action="store_true",
        help="skip the aeroelastic stability post-check of the optimum (quick runs; the "
        "result then says stability 'not checked')",
    )
    parser.add_argument(
        "--enforce-stability",
        action="store_true",
        help="as constraints.stability.enforce: an unstable optimum is re-solved with "
        "linearized eigenvalue constraints until stable (rotornlp.stability.constraint)",
    )
    return parser


# ---------------------------------------------------------------------------------------------
# --check
# ---------------------------------------------------------------------------------------------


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
    add("conditions")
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
    return "\n".join(lines)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        from rotornlp.api import load

        rotor = load(args.problem, args.overrides)  # the public API's RotorProblem
        if args.check:
            print(rotor.check_report())
            return EXIT_OK
        from rotornlp.run import run_analysis, run_optimization

        if args.design_from and not args.analysis:
            raise ProblemError("--design-from", "goes with --analysis")
        if args.analysis and args.strategy != "sand":
            raise ProblemError("--strategy", "goes with optimization, not --analysis")
        if args.time_limit is not None and (args.strategy == "sand" or
                                            not args.time_limit > 0):
            raise ProblemError("--time-limit", "must be a positive number of seconds and "
                               "goes with --strategy nested-fd or nested-exact")
        if args.enforce_stability and (args.no_stability or args.analysis or
                                       args.strategy != "sand"):
            raise ProblemError("--enforce-stability", "goes with a SAND optimization and "
                               "its stability post-check (not with --no-stability, "
                               "--analysis or a nested strategy)")
        if args.no_stability and args.analysis:
            raise ProblemError("--no-stability", "goes with optimization, not --analysis")
        if args.analysis:
            status, result = run_analysis(rotor, Path(args.out), args.design_from, args.quiet)
        else:
            status, result = run_optimization(
                rotor, Path(args.out), args.quiet, args.strategy, args.time_limit,
                stability=not args.no_stability,
                enforce_stability=True if args.enforce_stability else None)
        _summary(result, Path(args.out))
        return status
    except ProblemError as exc:
        print(exc.one_line(), file=sys.stderr)
        return EXIT_BAD_INPUT


def _summary(result: dict, out: Path) -> None:
    """A short closing summary on stdout."""
    print(f"{result['mode']}: {result['status']}")
    for name, cond in result.get("conditions", {}).items():
        if not cond:
            continue
        metric = cond.get("figure_of_merit", cond.get("eta"))
        label = "F_M" if "figure_of_merit" in cond else "eta"
        print(f"  {name}: {label} = {metric:.5f}, collective(0.75R) = "
              f"{cond['collective_deg']:.3f} deg, tip elastic twist = "
              f"{cond['tip_elastic_twist_deg']:.3f} deg")
    if result.get("objective") is not None and result["status"] in ("converged", "optimal",
                                                                    "unstable",
                                                                    "not_converged"):
        print(f"  objective = {result['objective']:.6f}")
    stability = result.get("stability")
    if isinstance(stability, dict):
        worst = max(stability[n]["max_real_part"] for n in result.get("conditions", {})
                    if isinstance(stability.get(n), dict))
        print(f"  stability: {'stable' if stability['stable'] else 'UNSTABLE'} (largest real "
              f"part {worst:+.5f} 1/s, limit {stability['max_real_part_limit']:g})")
    elif stability is not None:
        print(f"  stability: {stability}")
    if "kkt" in result:
        # result.json holds a non-finite residual (a failed solve) as null: printed as nan
        k = {key: math.nan if v is None else v for key, v in result["kkt"]["scaled"].items()}
        print(f"  KKT (scaled): stationarity {k['stationarity']:.2e}, infeasibility "
              f"{k['primal_infeasibility']:.2e}, complementarity {k['complementarity']:.2e}")
    if result.get("message"):
        print(f"  {result['message']}")
    print(f"  written: {out / 'result.json'}")


if __name__ == "__main__":
    sys.exit(main())
