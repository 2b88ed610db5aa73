"""python -m rotornlp.stability PROBLEM.yaml [--design-from RESULT.json] [--set k=v] --out DIR

Eigenanalysis of a design (default: the problem's baseline): writes DIR/stability.json (the
``"stability"`` dict of rotornlp.stability.stability_check) and DIR/stability.md (least damped
modes per condition and system, frequency placement, whirl flutter speed), and the fan
diagram (rotornlp.stability.fan: rotating-frame frequencies of the cantilever blade against
rotor speed, each condition, integer per-rev lines, operating rpm) as DIR/fan_diagram.png and
DIR/fan_diagram.json (--no-fan skips it; --fan-rpm-factors 0.6,0.8,1.0,1.1 sets the sweep).
Exit status 0 stable, 3 unstable or not converged, 2 bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rotornlp.errors import EXIT_BAD_INPUT, EXIT_OK, EXIT_SOLVER_FAILURE, ProblemError
from rotornlp.report import placement_lines


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        print(f"error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def markdown(problem_name: str, result: dict) -> str:
    lines = [f"# Stability of {problem_name}", "",
             f"Stable: **{result['stable']}** (limit Re <= {result['max_real_part_limit']} 1/s)",
             ""]
    for name, entry in result.items():
        if not isinstance(entry, dict) or "collective" not in entry:
            continue
        lines += [f"## {name}", "", "| system | real (1/s) | freq (/rev) | damping | type |",
                  "|---|---|---|---|---|"]
        for system in ("collective", "cyclic"):
            for m in sorted(entry[system], key=lambda m: -m["real"])[:5]:
                lines.append(f"| {system} | {m['real']:.4f} | {m['frequency_per_rev']:.3f} | "
                             f"{m['damping_ratio']:.4f} | {m['type']} |")
        lines.append("")
    fp = result.get("frequency_placement")
    if fp:
        lines += ["## Frequency placement", *placement_lines(fp), ""]
    wf = result.get("whirl_flutter")
    if wf:
        speed = wf["flutter_speed_kt"]
        text = "none up to the sweep limit" if speed is None else f"{speed:.1f} kt"
        lines += ["## Whirl flutter", "", f"Flutter speed: {text}; requirement "
                  f"{wf['requirement_kt']:.0f} kt; stable: {wf['stable']}", ""]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = _Parser(prog="python -m rotornlp.stability", description=__doc__.splitlines()[0])
    parser.add_argument("problem")
    parser.add_argument("--design-from", help="result.json whose 'design' block is analysed")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--no-whirl", action="store_true", help="skip the whirl flutter sweep")
    parser.add_argument("--no-fan", action="store_true", help="skip the fan diagram")
    parser.add_argument("--fan-rpm-factors", default=None, metavar="F1,F2,...",
                        help="rotor-speed factors of the fan diagram (default "
                             "0.6,0.7,0.8,0.9,1.0,1.1)")
    args = parser.parse_args(argv)
    from rotornlp.blade import baseline_design, design_from_dict
    from rotornlp.problem import load_problem
    from rotornlp.stability import stability_check

    try:
        problem = load_problem(args.problem, args.set)
        design = baseline_design(problem)
        if args.design_from:
            try:
                data = json.loads(Path(args.design_from).read_text())
                design = design_from_dict(problem, data["design"])
            except (OSError, ValueError, KeyError) as exc:
                raise ProblemError("--design-from", f"cannot read a design: {exc}") from None
        factors = None
        if args.fan_rpm_factors:
            try:
                factors = [float(x) for x in args.fan_rpm_factors.split(",")]
            except ValueError:
                raise ProblemError("--fan-rpm-factors", "expected numbers separated by "
                                   "commas, e.g. 0.6,0.8,1.0") from None
            if not factors or min(factors) <= 0 or max(factors) > 1.3:
                raise ProblemError("--fan-rpm-factors", "factors must be in (0, 1.3]")
        out = Path(args.out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ProblemError("--out", f"cannot create {out}: {exc}") from None
    except ProblemError as exc:
        print(exc.one_line(), file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        from rotornlp.analysis import solve_analysis
        from rotornlp.model import RotorModel

        model = RotorModel(problem)
        analysis = solve_analysis(problem, design, model)
        result = stability_check(problem, design, model, analysis, whirl=not args.no_whirl)
        fan = None
        if not args.no_fan:
            from rotornlp.stability.fan import RPM_FACTORS, fan_diagram

            fan = fan_diagram(problem, design, model, analysis,
                              rpm_factors=factors or RPM_FACTORS)
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_SOLVER_FAILURE
    (out / "stability.json").write_text(json.dumps(result, indent=2))
    text = markdown(problem.name, result)
    if fan is not None:
        from rotornlp.stability.fan import fan_markdown, plot_fan_diagram

        fp = problem.constraints.frequency_placement
        (out / "fan_diagram.json").write_text(json.dumps(fan, indent=1))
        plot_fan_diagram(fan, out / "fan_diagram.png", title=f"{problem.name}: fan diagram",
                         margin=fp.margin_per_rev if fp else 0.1)
        text += "\n## Fan diagram (fan_diagram.png)\n\n" + "\n".join(fan_markdown(fan)) + "\n"
    (out / "stability.md").write_text(text)
    print(f"stable: {result['stable']}; wrote {out / 'stability.json'}")
    return EXIT_OK if result["stable"] else EXIT_SOLVER_FAILURE


if __name__ == "__main__":
    raise SystemExit(main())
