"""Stability-constrained SAND on all 73 design variables (issue 6): run from the repository root,

    python results/make_stability_all.py [--only A|B|C]   # --render: md from JSON

The unconstrained all-73 optimum is a torsionally collapsed blade (results/paper_comparison.md).
Three runs of rotornlp.stability.constraint (limit Re <= 0, the problem file's), reported as
they end:

A. the standard path (run.py --enforce-stability): the all-73 SAND optimum from the baseline,
   its post-check, and the sequential linearized eigenvalue constraints;
B. the same from the stable ply + twist constrained optimum (results/stability_constrained.json):
   the all-73 SAND optimum from there, post-check, sequential constraints;
C. a feasible-path variant from that stable design: the all-73 NLP re-solved inside a trust
   region around the current stable design with the modes within the window linearized
   (rows at the target), a step accepted only if the post-check is stable and the objective
   improved, the trust radius halved on rejection (stops below 1e-3 or after 14 solves:
   each solve of the 73-variable NLP in a trust region, with its post-check, takes minutes).
A and B allow 40 linearized re-solves (Options.max_iterations; the default is 20).

Writes results/stability_all.json and results/stability_all.md (the json after every run).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from rotornlp.blade import design_from_dict, free_vector
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem
from rotornlp.stability.constraint import ROWS, Options, StabilityConstraint, post_check

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"
MAX_SOLVES = 40  # linearized re-solves (the default 20 ends run B short of a stable design)
OVERRIDES = ["design.study=all", "constraints.stability.max_real_part=0.0",
             "constraints.stability.enforce=true"]


def _summary(res, check) -> dict:
    d = res.design.as_dict()
    return {"objective": res.objective, "ipopt": res.return_status,
            "ply_deg": d["ply_angle_deg"], "twist_deg": d["twist_deg"],
            "kkt_scaled": res.kkt["scaled"],
            "max_real_part": {n: check[n]["max_real_part"] for n in ("hover", "cruise")},
            "least_damped": {n: sorted(check[n]["collective"] + check[n]["cyclic"],
                                       key=lambda m: -m["real"])[:3] for n in ("hover", "cruise")},
            "whirl_flutter_kt": check["whirl_flutter"]["flutter_speed_kt"],
            "stable": bool(check["stable"]),
            "active": [k for k, v in res.constraints.items() if isinstance(v, dict)
                       and v.get("active")]}


def stable_ply_twist_design(problem):
    data = json.loads((HERE / "stability_constrained.json").read_text())
    run = next(r for r in data["runs"] if r["study"] == "ply_twist"
               and r["max_real_part_limit"] == 0.0 and r["status"] in ("stable", "optimal"))
    return design_from_dict(problem, run["best_reached"]["design"]), run["reported"]["objective"]


def sequential(start: str) -> dict:
    t0 = time.perf_counter()
    problem = load_problem(PROBLEM, OVERRIDES)
    sand = SandProblem(problem, linear_design_rows=ROWS)
    if start == "baseline":
        w0, _ = sand.start_from_analysis()
    else:
        design, _ = stable_ply_twist_design(problem)
        w0, _ = sand.start_from_analysis(design)
    first = sand.solve(w0)
    t_first = time.perf_counter() - t0
    out = {"start": start, "unconstrained_seconds": t_first,
           "unconstrained_ipopt": first.return_status}
    if not first.success:
        out.update(status="failed", reason=f"unconstrained SAND: {first.return_status}")
        return out
    final, info = post_check(sand, first, enforce=True, quiet=False,
                             options=Options(max_iterations=MAX_SOLVES))
    block = info["stability_constraint"]
    out.update({
        "unconstrained": {"objective": first.objective,
                          "ply_deg": float(np.degrees(first.design.ply_angle)),
                          "kkt_scaled": first.kkt["scaled"]},
        "status": block["status"] if block else ("optimal" if info["stable"] else "unstable"),
        "reason": block["reason"] if block else "the optimum is stable",
        "reported": _summary(final, info["stability"]),
        "stability_constraint": block,
        "seconds": time.perf_counter() - t0,
    })
    if block:
        out["unconstrained"]["max_real_part"] = block["unconstrained"]["max_real_part"]
        out["best_reached"] = {k: v for k, v in block["best_reached"].items() if k != "design"}
        out["best_reached"]["ply_deg"] = block["best_reached"]["design"]["ply_angle_deg"]
    return out


def feasible_path(max_solves: int = 14, save=None) -> dict:
    """Run C (module docstring); ``save(partial dict)`` after every solve."""
    t0 = time.perf_counter()
    problem = load_problem(PROBLEM, OVERRIDES)
    sand = SandProblem(problem, linear_design_rows=ROWS)
    options = Options()
    method = StabilityConstraint(sand, options, lambda text: print(text, file=sys.stderr))
    design, reference = stable_ply_twist_design(problem)
    w0, _ = sand.start_from_analysis(design)
    lbw, ubw = sand.bounds()
    n = sand.n_design
    lbw[:n] = ubw[:n] = w0[:n]  # the states of that fixed design: a SAND "result" at it
    fixed = sand.solve(w0, lbw=lbw, ubw=ubw)
    if not fixed.success:
        return {"status": "failed", "reason": f"fixed-design solve: {fixed.return_status}"}
    current = method.evaluate(fixed)
    history = [{"solve": 0, "objective": fixed.objective, "stable": current.check["stable"],
                "max_real_part": current.max_real_part, "accepted": True}]
    print(f"C: start objective {fixed.objective:.6f} (stored {reference:.6f}), max Re "
          f"{current.max_real_part:+.5f}, stable {current.check['stable']}", file=sys.stderr)
    if not current.check["stable"]:
        return {"status": "failed", "reason": "the starting design is not stable",
                "history": history}
    radius, solves, reason = options.trust_radius, 0, None
    target = method.limit - options.margin
    while solves < max_solves:
        solves += 1
        selected, _ = method.select(current, [])
        rows = method.linearize(current, selected)
        method.set_rows(rows, target)
        trial = method.solve(current, radius)
        entry = {"solve": solves, "trust_radius": radius, "ipopt": trial.return_status,
                 "rows": [f"{r.key[0]}/{r.key[1]} {r.mode['type']} {r.real:+.4f}" for r in rows]}
        if not trial.success:
            entry["accepted"] = False
            history.append(entry)
            radius *= 0.5
        else:
            new = method.evaluate(trial)
            better = trial.objective > current.result.objective + 1e-12
            accepted = bool(new.check["stable"] and better)
            entry.update(objective=trial.objective, max_real_part=new.max_real_part,
                         stable=bool(new.check["stable"]), accepted=accepted,
                         ply_deg=float(np.degrees(trial.design.ply_angle)),
                         step_inf=float(np.max(np.abs(trial.w[:n] - current.result.w[:n]))),
                         kkt_scaled=trial.kkt["scaled"])
            history.append(entry)
            if save:
                save({"status": "running", "reason": f"interrupted after solve {solves}",
                      "history": history, "seconds": time.perf_counter() - t0,
                      "reported": _summary(current.result, current.check)})
            print(f"C solve {solves}: objective {trial.objective:.6f}, max Re "
                  f"{new.max_real_part:+.5f}, stable {new.check['stable']}, radius {radius:g}, "
                  f"{'accepted' if accepted else 'rejected'}", file=sys.stderr)
            if accepted:
                step = entry["step_inf"]
                current = new
                if step < 0.9 * radius:  # interior step: the trust region is not binding
                    reason = ("a stable KKT point of the all-73 NLP with the linearized rows "
                              "strictly inside the trust region")
                    break
                radius = min(2 * radius, options.max_trust_radius)
            else:
                radius *= 0.5
        if radius < options.min_trust_radius:
            reason = f"trust radius below {options.min_trust_radius:g}"
            break
    else:
        reason = (f"the solve limit ({max_solves}) reached with the objective still rising "
                  "by small stable steps along the stability boundary")
    res = current.result
    return {"status": "stable", "reason": reason, "solves": solves,
            "start_objective": fixed.objective, "reported": _summary(res, current.check),
            "free_design_max_abs_change_scaled": float(np.max(np.abs(
                (free_vector(problem, res.design) - free_vector(problem, design))
                / sand.d_scale))),
            "history": history, "seconds": time.perf_counter() - t0}


def markdown(data: dict, discussion_lines: list[str]) -> str:
    lines = ["# Stability-constrained SAND on all 73 variables (issue 6)", "",
             "Generated by `results/make_stability_all.py` (module docstring: runs A, B, C). "
             "Limit Re(lambda) <= 0 1/s; real parts in 1/s, cyclic modes in the rotating "
             "frame. Run times on the 2-core machine shared with other jobs.", ""]
    for key, title in (("A", "A. From the baseline (the standard --enforce-stability path)"),
                       ("B", "B. From the stable ply + twist optimum, then the standard path"),
                       ("C", "C. Feasible path from the stable ply + twist optimum")):
        run = data.get(key)
        if not run:
            continue
        lines += [f"## {title}", "", f"Status: **{run.get('status')}** -- {run.get('reason')}",
                  ""]
        if "unconstrained" in run:
            u = run["unconstrained"]
            lines.append(f"Unconstrained all-73 optimum: objective {u['objective']:.6f}, ply "
                         f"{u['ply_deg']:+.2f} deg, max Re "
                         f"{u.get('max_real_part', float('nan')):+.4f} 1/s "
                         f"({run['unconstrained_seconds']:.0f} s).")
        if "best_reached" in run:
            b = run["best_reached"]
            lines.append(f"Best design reached by the sequential method: objective "
                         f"{b['objective']:.6f}, max Re {b['max_real_part']:+.4f} 1/s, ply "
                         f"{b['ply_deg']:+.2f} deg.")
        rep = run.get("reported")
        if rep:
            k = rep["kkt_scaled"]
            lines.append(f"Reported: objective {rep['objective']:.6f}, stable {rep['stable']}, "
                         f"max Re hover {rep['max_real_part']['hover']:+.5f} / cruise "
                         f"{rep['max_real_part']['cruise']:+.5f}, whirl flutter "
                         f"{rep['whirl_flutter_kt']} kt, KKT (scaled) stationarity "
                         f"{k['stationarity']:.1e}, feasibility {k['primal_infeasibility']:.1e},"
                         f" complementarity {k['complementarity']:.1e}; active: "
                         f"{', '.join(rep['active'])}.")
        block = run.get("stability_constraint")
        hist = block["history"] if block else run.get("history", [])
        if hist:
            lines += ["", "| solve | accepted | objective | max Re | note |",
                      "|---|---|---|---|---|"]
            for h in hist:
                it = h.get("iteration", h.get("solve"))
                obj = h.get("objective")
                mr = h.get("max_real_part")
                lines.append(f"| {it} | {h.get('accepted')} | "
                             f"{'—' if obj is None else f'{obj:.6f}'} | "
                             f"{'—' if mr is None else f'{mr:+.5f}'} | "
                             f"{h.get('note', h.get('ipopt', ''))} |")
        if "seconds" in run:
            lines += ["", f"Run time: {run['seconds']:.0f} s."]
        lines.append("")
    lines += discussion_lines
    return "\n".join(lines) + "\n"


def discussion(data: dict, paper: dict) -> list[str]:
    """What the runs show (from their numbers; the paper's from paper_values.json)."""
    lines = ["## What happens", ""]
    a, b, c = data.get("A"), data.get("B"), data.get("C")
    if a and "unconstrained" in a:
        u = a["unconstrained"]
        lines.append(
            f"* The unconstrained all-73 optimum (objective {u['objective']:.6f}) is violently "
            f"unstable: largest real part {u['max_real_part']:+.2f} 1/s (the torsionally "
            "collapsed blade of results/paper_comparison.md). From it the sequential "
            f"linearized method ends **{a['status']}** after "
            f"{a['stability_constraint']['nlp_solves']} NLP solves: {a['reason']}. At that "
            "distance from the stable region the linearized eigenvalues (real parts up to "
            f"{u['max_real_part']:+.1f} 1/s against a target of 0) contradict each other "
            "inside every trust region that "
            "the linearization can be trusted in, and a larger step makes the blade worse: the "
            "method is local and there is no stable design near this optimum.")
    if b and "unconstrained" in b:
        same = a and "unconstrained" in a and abs(
            b["unconstrained"]["objective"] - a["unconstrained"]["objective"]) < 1e-8
        lines.append(
            f"* Started from the stable ply + twist constrained optimum, the unconstrained "
            f"all-73 SAND lands on {'the same' if same else 'another'} unstable optimum "
            f"(objective {b['unconstrained']['objective']:.6f}, largest real part "
            f"{b['unconstrained']['max_real_part']:+.2f} 1/s) and the sequential method ends "
            f"{b['status']}: {b['reason']}.")
    if c and c.get("reported"):
        r = c["reported"]
        k = r["kkt_scaled"]
        lines.append(
            f"* The feasible path (run C) keeps every accepted design stable: from the ply + "
            f"twist constrained optimum (objective {c.get('start_objective', float('nan')):.6f})"
            f" it reaches objective {r['objective']:.6f} (stable {r['stable']}, largest real "
            f"parts hover {r['max_real_part']['hover']:+.5f} / cruise "
            f"{r['max_real_part']['cruise']:+.5f} 1/s, whirl flutter {r['whirl_flutter_kt']} "
            f"kt) in {c.get('solves', len(c.get('history', [])) - 1)} solves "
            f"({c.get('status')}: {c.get('reason')}). The last accepted NLP (all 73 "
            "variables, the linearized rows and the trust-region bounds) has the KKT "
            f"certificate stationarity {k['stationarity']:.1e}, feasibility "
            f"{k['primal_infeasibility']:.1e}, complementarity {k['complementarity']:.1e}; "
            "it is a KKT point of that subproblem, not of the stability-constrained NLP "
            "unless the trust region is inactive (the reason says which). Rejected steps "
            "(objective up but a mode unstable at the post-check) show the stable region is "
            "thin: the steps that improve the objective cross the lag-mode boundary.")
    p73 = paper["all_73"]
    lines += ["", f"Paper: its 73-variable optimum (F_M {p73['figure_of_merit']}, eta "
              f"{p73['eta']}) is stated to be free "
              "of instability. rotornlp's unconstrained 73-variable optimum is not, and the "
              "local stability constraint does not reach a stable design from it; a stable "
              "73-variable design is only obtained by staying in the stable region from a "
              "stable start (run C), at an objective between the ply + twist constrained "
              "optimum and the unconstrained 73-variable one.", ""]
    return lines


INPUTS = ("stability_all.json", "paper_values.json")
OUTPUT = "stability_all.md"


def render(data: dict) -> str:
    """stability_all.md from stability_all.json and paper_values.json (nothing solved)."""
    runs = data["stability_all.json"]
    return markdown(runs, discussion(runs, data["paper_values.json"]))


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """Runs A, B, C (``--only A|B|C``) into out/stability_all.json (after every run)."""
    parser = argparse.ArgumentParser(prog="make_stability_all.py")
    parser.add_argument("--only", choices=["A", "B", "C"], action="append")
    args = parser.parse_args(list(argv))
    out_json = Path(out) / "stability_all.json"
    data = json.loads(out_json.read_text()) if out_json.exists() and args.only else {}
    data.pop("discussion", None)  # rendered from the numbers, not stored
    for key in args.only or ["A", "B", "C"]:
        t0 = time.perf_counter()
        try:
            def save(partial, key=key):
                data[key] = partial
                out_json.write_text(json.dumps(data, indent=1, default=float))

            data[key] = (sequential("baseline") if key == "A" else
                         sequential("stable_ply_twist") if key == "B" else
                         feasible_path(save=save))
        except Exception as exc:  # report how the run ended, whatever it was
            data[key] = {"status": "error", "reason": f"{type(exc).__name__}: {exc}",
                         "seconds": time.perf_counter() - t0}
        data[key]["seconds"] = time.perf_counter() - t0
        print(f"{key}: {data[key].get('status')} in {data[key]['seconds']:.0f} s", flush=True)
        out_json.write_text(json.dumps(data, indent=1, default=float))


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
