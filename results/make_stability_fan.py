"""Fan diagrams and frequency placement of the XV-15 blade (issue 6): run from the repository
root,

    python results/make_stability_fan.py [--only fan|P1|P2]   # --render: md from JSON

* fan: the fan diagram (rotornlp.stability.fan: cantilever-blade rotating frequencies against
  rotor speed, 0.6-1.1 x the condition's rpm, hover and cruise) of the baseline and of the
  stability-constrained ply-only optimum (results/stability_constrained.json);
* P1: ply only, stability enforced (Re <= 0) with hover collective torsion 1 kept 0.09/rev
  from an integer per-rev (the case of tests/test_stability_constraint.py, here with whirl
  flutter checked and the default stability window);
* P2: ply + twist, stability enforced with the problem file's placement set (collective
  flap 1, lag 1, torsion 1 in hover and cruise, 0.1/rev), and the fan diagram of the result.

Writes results/stability_fan.json, results/stability_fan.md and results/fan_diagram_*.png.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from rotornlp.blade import baseline_design, design_from_dict
from rotornlp.model import RotorModel
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem
from rotornlp.report_design import format_angles
from rotornlp.stability import stability_check
from rotornlp.stability.constraint import post_check, rows_needed
from rotornlp.stability.fan import fan_diagram, fan_markdown, plot_fan_diagram

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"


def fan_of(problem, design, label, png):
    t0 = time.perf_counter()
    model = RotorModel(problem)
    data = fan_diagram(problem, design, model)
    check = stability_check(problem, design, model, whirl=False)
    plot_fan_diagram(data, HERE / png, title=f"XV-15 {label}: fan diagram (cantilever blade)",
                     margin=0.1)
    return {"label": label, "png": png, "fan": data,
            "frequency_placement": check.get("frequency_placement"),
            "seconds": time.perf_counter() - t0}


def fans() -> list:
    problem = load_problem(PROBLEM)
    out = [fan_of(problem, baseline_design(problem), "baseline", "fan_diagram_baseline.png")]
    runs = json.loads((HERE / "stability_constrained.json").read_text())["runs"]
    run = next(r for r in runs if r["study"] == "ply" and r["max_real_part_limit"] == 0.0)
    design = design_from_dict(problem, run["best_reached"]["design"])
    out.append(fan_of(problem, design, "stability-constrained ply optimum",
                      "fan_diagram_stable_ply.png"))
    return out


def placement_run(overrides, label, png=None) -> dict:
    t0 = time.perf_counter()
    problem = load_problem(PROBLEM, ["constraints.stability.enforce=true",
                                     "constraints.frequency_placement.enforce=true", *overrides])
    sand = SandProblem(problem, linear_design_rows=rows_needed(problem))
    w0, baseline = sand.start_from_analysis()
    first = sand.solve(w0)
    if not first.success:
        return {"label": label, "status": "failed", "reason": first.return_status}
    final, info = post_check(sand, first, enforce=True, quiet=False)
    block = info["stability_constraint"]
    check = info["stability"]
    out = {"label": label, "overrides": overrides,
           "baseline_objective": baseline.objective,
           "unconstrained": {"objective": first.objective,
                             "design": first.design.as_dict()},
           "status": block["status"] if block else "optimal",
           "reason": block["reason"] if block else "the optimum is stable and placed",
           "nlp_solves": block["nlp_solves"] if block else 0,
           "reported": {"objective": final.objective, "design": final.design.as_dict(),
                        "kkt_scaled": final.kkt["scaled"],
                        "linear_design_row": final.constraints.get("linear_design")},
           "stable": info["stable"],
           "max_real_part": {n: check[n]["max_real_part"] for n in ("hover", "cruise")},
           "whirl_flutter_kt": check["whirl_flutter"]["flutter_speed_kt"],
           "frequency_placement_postcheck": check.get("frequency_placement"),
           "stability_constraint": block}
    if block:
        out["best_reached"] = {k: v for k, v in block["best_reached"].items()}
        first_modes = block["history"][0].get("frequency_placement")
        out["placement_start"] = first_modes
        out["placement_end"] = block.get("frequency_placement")
    if png and out["status"] == "optimal":
        model = RotorModel(problem)
        out["fan"] = fan_diagram(problem, final.design, model)
        plot_fan_diagram(out["fan"], HERE / png, title=f"XV-15 {label}: fan diagram",
                         margin=problem.constraints.frequency_placement.margin_per_rev)
        out["png"] = png
    out["seconds"] = time.perf_counter() - t0
    return out


def _placement_table(fp) -> list[str]:
    if not fp:
        return []
    rows = ["| condition | mode | freq (/rev) | nearest n | distance (/rev) | ok |",
            "|---|---|---|---|---|---|"]
    for m in fp["modes"]:
        rows.append(f"| {m['condition']} | {m['name']} | {m['frequency_per_rev']:.3f} | "
                    f"{m['nearest_integer_per_rev']} | {m['distance_per_rev']:.3f} | "
                    f"{'yes' if m['satisfied'] else 'no'} |")
    return rows


def _discussion(data: dict) -> list[str]:
    lines = ["## Summary", ""]
    for entry in data.get("fan", []):
        fp = entry["frequency_placement"]
        bad = [f"{m['condition']} {m['name']} {m['frequency_per_rev']:.3f}/rev" for m in
               fp["modes"] if not m["satisfied"]]
        lines.append(f"* {entry['label']}: within {fp['margin_per_rev']:g}/rev of an integer: "
                     + (", ".join(bad) if bad else "none") + ".")
    p1, p2 = data.get("P1"), data.get("P2")
    if p1:
        lines.append(f"* P1 (one mode): {p1['status']} -- the ply angle moves from "
                     f"{p1['unconstrained']['design']['ply_angle_deg']:.2f} to "
                     f"{p1['reported']['design']['ply_angle_deg']:.2f} deg, objective "
                     f"{p1['unconstrained']['objective']:.6f} -> "
                     f"{p1['reported']['objective']:.6f}.")
    if p2:
        lag = next(m for m in p2["placement_start"]
                   if m["condition"] == "hover" and m["name"] == "collective lag 1")
        target = lag["nearest"] + p2["frequency_placement_postcheck"]["margin_per_rev"]
        lines.append(f"* P2 (the six-mode set with twist): {p2['status']} -- {p2['reason']}. "
                     f"The hover lag 1 mode at {lag['frequency_per_rev']:.2f}/rev must reach "
                     f"{target:g}/rev while the hover "
                     "cyclic lag instability of the ply + twist optimum is removed; the "
                     "linearized rows are mostly infeasible together (relaxed re-solves), and "
                     "the accepted steps trade the objective for the merit (placement "
                     "violations weighted by Omega): not a usable design. The placement "
                     "constraint works for a mode that can move (P1, the test); a set of "
                     "modes that the design variables cannot move together is reported as "
                     "not reached, not as an optimum.")
    lines.append("")
    return lines


def markdown(data: dict) -> str:
    lines = ["# Fan diagrams and frequency placement (issue 6)", "",
             "Generated by `results/make_stability_fan.py`. Rotating-frame frequencies of the "
             "cantilever blade (the collective system: every blade alike, m = 0 inflow; "
             "aerodynamics and trim of each condition, C_T/sigma held as the rpm changes), "
             "modes named by type and order at the operating rpm and followed across the rpm "
             "sweep by eigenvector correlation. Frequency placement: the named modes must be "
             ">= margin per rev from the nearest integer (constraints.frequency_placement; "
             "method in rotornlp.stability.constraint).", ""]
    for entry in data.get("fan", []):
        lines += [f"## {entry['label']}: `{entry['png']}`", "", *fan_markdown(entry["fan"]), "",
                  "Placement check of the problem file's set "
                  f"({entry['frequency_placement']['margin_per_rev']:g}/rev, not enforced here):",
                  "",
                  *_placement_table(entry["frequency_placement"]), "",
                  f"({entry['seconds']:.0f} s)", ""]
    lines += _discussion(data)
    for key in ("P1", "P2"):
        run = data.get(key)
        if not run:
            continue
        lines += [f"## {key}: {run['label']}", "", f"Overrides: `{' '.join(run['overrides'])}`",
                  "", f"Status: **{run['status']}** -- {run['reason']} "
                  f"({run['nlp_solves']} linearized re-solves, {run['seconds']:.0f} s).", ""]
        if run.get("placement_start"):
            lines += ["At the unconstrained optimum (tracked modes):", "",
                      "| condition | mode | freq (/rev) | distance (/rev) |", "|---|---|---|---|"]
            for m in run["placement_start"]:
                lines.append(f"| {m['condition']} | {m['name']} | "
                             f"{m['frequency_per_rev']:.3f} | {m['distance']:.3f} |")
            lines.append("")
        end = (run.get("placement_end") or {}).get("modes")
        if end and run["status"] != "optimal":
            best = run["best_reached"]
            lines += [f"Best design reached (not reported as an optimum): objective "
                      f"{best['objective']:.6f}, largest real part "
                      f"{best['max_real_part']:+.5f} 1/s, ply "
                      f"{format_angles(best['design']['ply_angle_deg'])} deg; "
                      "its tracked modes:", "",
                      "| condition | mode | freq (/rev) | distance (/rev) |",
                      "|---|---|---|---|"]
            for m in end:
                lines.append(f"| {m['condition']} | {m['name']} | "
                             f"{m['frequency_per_rev']:.3f} | {m['distance']:.3f} |")
            lines.append("")
        rep = run["reported"]
        k = rep["kkt_scaled"]
        lines += [f"Unconstrained objective {run['unconstrained']['objective']:.6f} (ply "
                  f"{format_angles(run['unconstrained']['design']['ply_angle_deg'])} deg); "
                  f"reported objective {rep['objective']:.6f} (ply "
                  f"{format_angles(rep['design']['ply_angle_deg'])} deg), stable "
                  f"{run['stable']}, max Re hover {run['max_real_part']['hover']:+.5f} / cruise "
                  f"{run['max_real_part']['cruise']:+.5f} 1/s, whirl flutter "
                  f"{run['whirl_flutter_kt']:.1f} kt; KKT (scaled) stationarity "
                  f"{k['stationarity']:.1e}, feasibility {k['primal_infeasibility']:.1e}, "
                  f"complementarity {k['complementarity']:.1e}.", "",
                  "Post-check of the reported design (modes named by type and order):", "",
                  *_placement_table(run["frequency_placement_postcheck"]), ""]
        if run.get("png"):
            lines += [f"Fan diagram: `{run['png']}`", "", *fan_markdown(run["fan"]), ""]
    return "\n".join(lines) + "\n"


INPUTS = ("stability_fan.json",)
OUTPUT = "stability_fan.md"


def render(data: dict) -> str:
    """stability_fan.md from stability_fan.json (nothing solved)."""
    return markdown(data)


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """The fan diagrams and placement runs (``--only fan|P1|P2``) into out/stability_fan.json."""
    parser = argparse.ArgumentParser(prog="make_stability_fan.py")
    parser.add_argument("--only", choices=["fan", "P1", "P2"], action="append")
    args = parser.parse_args(list(argv))
    out_json = Path(out) / "stability_fan.json"
    data = json.loads(out_json.read_text()) if out_json.exists() and args.only else {}
    for key in args.only or ["fan", "P2", "P1"]:
        t0 = time.perf_counter()
        if key == "fan":
            data["fan"] = fans()
        elif key == "P1":
            data["P1"] = placement_run(
                ["design.study=ply", "constraints.frequency_placement.modes=[torsion 1]",
                 "constraints.frequency_placement.conditions=[hover]",
                 "constraints.frequency_placement.margin_per_rev=0.09"],
                "ply only, hover torsion 1 at 0.09/rev")
        else:
            data["P2"] = placement_run(["design.study=ply_twist"],
                                       "ply + twist, the problem file's placement set",
                                       png="fan_diagram_placed_ply_twist.png")
        print(f"{key} done in {time.perf_counter() - t0:.0f} s", flush=True)
        out_json.write_text(json.dumps(data, indent=1, default=float))


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
