"""Command line: ``python -m rotornlp.solve PROBLEM.yaml [--set path=value ...] [--check]``.

``--check`` validates the problem and prints the baseline blade (per-element geometry, mass
and section stiffness; blade totals against their limits) without solving anything.

Built on the public API: the problem is loaded by ``rotornlp.api.load`` (a RotorProblem) and
solved by the jobs of rotornlp.run (``RotorProblem.analyze`` / ``optimize``; the Result
writes result.json, report.md and the plots). This module parses the arguments, refuses
meaningless combinations, prints the summary and returns the exit status.

Bad input (any ``ProblemError``): one line ``error: <path>: <message>`` on stderr, exit
status 2, no traceback, nothing written. Exit 0 otherwise (a baseline that violates a
constraint is reported as FAIL, it is not bad input). Refused as bad input too: a flag that
would do nothing in the chosen mode (``--check`` with ``--out``, ``--design-from``, ...) and
an ``--out`` that cannot be written (checked before any work, rotornlp.outdir).

Solves: a progress line per Ipopt iteration and per stability phase on stderr unless
``--quiet``; warnings on stderr when the answer leaves the problem's own limits
(rotornlp.limits); result.json, report.md and the plots written as one set when the run is
complete (rotornlp.outdir: a failed run keeps an earlier result, as failed_attempt.json).
Ctrl-C in any phase: one line ``interrupted``, exit status 130, nothing written.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from rotornlp.errors import EXIT_BAD_INPUT, EXIT_OK, ProblemError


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
        "--paper-model",
        action="store_true",
        help="the paper's model and constraints as posed (thin airfoil, no tip loss, the "
        "4-digit box, Tsai-Wu at the root, no guards, no damping, stability a post-check): "
        "rotornlp.paper_model's overrides before any --set",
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
    parser.add_argument("--out", help="output directory (default: out); checked before any "
                        "work, its files replaced as one set when the run is complete")
    parser.add_argument(
        "--rigid-start",
        action="store_true",
        help="with --design-from: start Newton from the rigid-blade guess, not the stored "
        "states (one equilibrium? compare the objective with the stored one)",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument(
        "--strategy",
        choices=("sand", "nested-fd", "nested-exact"),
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


EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports Ctrl-C


def _refuse_meaningless(args) -> None:
    """Flags that would do nothing in the chosen mode are bad input, not silently ignored."""
    if args.check:
        for given, flag in ((args.analysis, "--analysis"), (args.design_from, "--design-from"),
                            (args.out is not None, "--out"),
                            (args.strategy is not None, "--strategy"),
                            (args.time_limit is not None, "--time-limit"),
                            (args.no_stability, "--no-stability"),
                            (args.enforce_stability, "--enforce-stability"),
                            (args.quiet, "--quiet"), (args.rigid_start, "--rigid-start")):
            if given:
                raise ProblemError(flag, "does nothing with --check (which validates the "
                                   "problem and writes nothing)")
    if args.design_from and not args.analysis:
        raise ProblemError("--design-from", "goes with --analysis")
    if args.rigid_start and not args.design_from:
        raise ProblemError("--rigid-start", "goes with --analysis --design-from")
    if args.analysis and args.strategy is not None:
        raise ProblemError("--strategy", "goes with optimization, not --analysis")
    strategy = args.strategy or "sand"
    if args.time_limit is not None and (strategy == "sand" or not args.time_limit > 0):
        raise ProblemError("--time-limit", "must be a positive number of seconds and "
                           "goes with --strategy nested-fd or nested-exact")
    if args.enforce_stability and (args.no_stability or args.analysis or strategy != "sand"):
        raise ProblemError("--enforce-stability", "goes with a SAND optimization and "
                           "its stability post-check (not with --no-stability, "
                           "--analysis or a nested strategy)")
    if args.no_stability and args.analysis:
        raise ProblemError("--no-stability", "goes with optimization, not --analysis")


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return _main(args)
    except ProblemError as exc:
        print(exc.one_line(), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        # Ctrl-C in any phase (set-up, Ipopt -- stopped through its intermediate callback,
        # the stability post-check, writing): nothing of this run is put in --out
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _main(args) -> int:
    _refuse_meaningless(args)
    out = None
    if not args.check:
        from rotornlp.outdir import check_output_dir

        out = check_output_dir(args.out if args.out is not None else "out")
    from rotornlp.api import load

    overrides = list(args.overrides)
    if args.paper_model:
        from rotornlp.paper_model import PROBLEM_OVERRIDES

        overrides = [*PROBLEM_OVERRIDES, *overrides]
    rotor = load(args.problem, overrides)  # the public API's RotorProblem
    if args.check:
        print(rotor.check_report())
        return EXIT_OK
    from rotornlp.run import run_analysis, run_optimization

    if args.analysis:
        status, result = run_analysis(rotor, out, args.design_from, args.quiet,
                                      rigid_start=args.rigid_start)
    else:
        status, result = run_optimization(
            rotor, out, args.quiet, args.strategy or "sand", args.time_limit,
            stability=not args.no_stability,
            enforce_stability=True if args.enforce_stability else None)
    _summary(result, out)
    return status


def _summary(result: dict, out: Path) -> None:
    """A short closing summary on stdout; the result's limit warnings on stderr."""
    for text in result.get("warnings") or ():
        print(f"warning: {text}", file=sys.stderr)
    print(f"{result['mode']}: {result['status']}")
    for name, cond in result.get("conditions", {}).items():
        if not cond:
            continue
        metric = cond.get("figure_of_merit", cond.get("eta"))
        label = "F_M" if "figure_of_merit" in cond else "eta"
        print(f"  {name}: {label} = {metric:.5f}, collective(0.75R) = "
              f"{cond['collective_deg']:.3f} deg, tip elastic twist = "
              f"{cond['tip_elastic_twist_deg']:.3f} deg")
    if result.get("objective") is not None and result["status"] in (
            "converged", "optimal", "unstable", "multiple_equilibria", "not_converged"):
        print(f"  objective = {result['objective']:.6f}")
    stability = result.get("stability")
    if isinstance(stability, dict):
        worst = max(stability[n]["max_real_part"] for n in result.get("conditions", {})
                    if isinstance(stability.get(n), dict))
        print(f"  stability: {'stable' if stability['stable'] else 'UNSTABLE'} (largest real "
              f"part {worst:+.5f} 1/s, limit {stability['max_real_part_limit']:g})")
        for key, label in (("whirl_flutter", "whirl flutter (rigid blades)"),
                           ("whirl_flutter_elastic", "whirl flutter (elastic blades)")):
            whirl = stability.get(key)
            if isinstance(whirl, dict) and whirl.get("requirement_kt") is not None:
                speed = whirl.get("flutter_speed_kt")
                print(f"  {label}: " + ("none in the sweep" if speed is None else
                                        f"{speed:.1f} kt") +
                      f", requirement {whirl['requirement_kt']:g} kt "
                      f"{'met' if whirl['stable'] else 'NOT met'}")
    elif stability is not None:
        print(f"  stability: {stability}")
    eq = result.get("equilibrium")
    if isinstance(eq, dict):
        print(f"  one equilibrium: {'yes' if eq['unique'] else 'NO'} (re-analysis from the "
              f"rigid-blade start: objective "
              + (f"{eq['objective_rigid_start']:.8f}, difference {eq['difference']:+.1e}"
                 if eq["converged"] else "not converged") + ")")
    if "kkt" in result:
        # result.json holds a non-finite residual (a failed solve) as null: printed as nan
        k = {key: math.nan if v is None else v for key, v in result["kkt"]["scaled"].items()}
        print(f"  KKT (scaled): stationarity {k['stationarity']:.2e}, infeasibility "
              f"{k['primal_infeasibility']:.2e}, complementarity {k['complementarity']:.2e}")
    if result.get("message"):
        print(f"  {result['message']}")
    from rotornlp.outdir import FAILED_ATTEMPT, is_result

    kept = not is_result(result) and (out / FAILED_ATTEMPT).exists()
    print(f"  written: {out / (FAILED_ATTEMPT if kept else 'result.json')}")


if __name__ == "__main__":
    sys.exit(main())
