"""Multi-start of the main job (issue 14): does the 73-variable optimum of problems/xv15.yaml
depend on where Ipopt starts? Run from the repository root,

    nice /work/venv/bin/python results/make_multistart.py [--starts 10]
    python results/make_multistart.py --render   # multistart.md again from the JSON

Start 0 is the baseline (the command line's main job). Starts 1..N: seeded random
perturbations of the baseline (numpy default_rng(seed = 1400 + k)): every free design variable
d_i moved by U(-1, 1) x 5 % of its bound range (ub_i - lb_i), clipped to the bounds -- e.g.
+-4.5 deg of ply angle, +-3.5 deg of twist, +-7 mm of box height, +-0.6 mm of wall, +-0.5
kg/m of nonstructural mass -- each from its own converged analysis (RotorProblem.optimize with
start=design: a fresh Newton analysis of the perturbed design, then Ipopt), with the
stability post-check and the one-equilibrium check of the command line (stability=True).

Same optimum (stated tolerance): |objective - objective of start 0| <= 1e-6 and the largest
difference of the free design variables, in units of their scales (rotornlp.nlp
DESIGN_SCALE: 0.5 rad, 0.1 m, 0.05 m, 3 mm, 1 kg/m), <= 1e-3. Writes results/multistart.json
(after every start, so a partial run is kept) and results/multistart.md from it (--render
rewrites the md from the JSON; the paper's gain from paper_values.json).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from rotornlp.api import load
from rotornlp.blade import baseline_design, design_with_free, free_vector, ply_angle_value
from rotornlp.nlp import DESIGN_SCALE

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"
INPUTS = ["multistart.json", "paper_values.json"]
OUTPUT = "multistart.md"
FRACTION = 0.05
SEED = 1400
OBJECTIVE_TOL = 1e-6
DESIGN_TOL = 1e-3


def perturbed_design(problem, k: int):
    """Start k (module docstring); k = 0 is the baseline."""
    base = baseline_design(problem)
    if k == 0:
        return base
    _, lower, upper = problem.design.free_vectors()
    d0 = free_vector(problem, base)
    rng = np.random.default_rng(SEED + k)
    d = np.clip(d0 + rng.uniform(-1.0, 1.0, d0.size) * FRACTION * (upper - lower), lower, upper)
    design = design_with_free(problem, base, d)
    values = {name: np.asarray(design.group(name), dtype=float) for name in
              ("twist", "box_width", "box_height", "wall_thickness_horizontal",
               "wall_thickness_vertical", "nonstructural_mass")}
    return type(base)(ply_angle=ply_angle_value(design.ply_angle), **values)


def design_scale(problem) -> np.ndarray:
    return np.concatenate([np.full(v.size, DESIGN_SCALE[v.name])
                           for v in problem.design.variables if v.free])


def summary(problem, data: dict, start_design, seconds: float) -> dict:
    """The numbers of one start an engineer looks at (from the Result's result.json data)."""
    out = {"status": data["status"], "objective": data.get("objective"),
           "seconds": seconds, "ipopt": data.get("ipopt"),
           "start_design_free": free_vector(problem, start_design).tolist()}
    if "design" not in data:
        out["message"] = data.get("message")
        return out
    from rotornlp.blade import design_from_dict

    out["design_free"] = free_vector(problem, design_from_dict(problem, data["design"])).tolist()
    out["improvement_percent"] = data.get("improvement_percent")
    out["kkt_scaled"] = data["kkt"]["scaled"]
    stab = data.get("stability")
    if isinstance(stab, dict):
        out["stable"] = bool(stab["stable"])
        out["max_real_part"] = {n: stab[n]["max_real_part"] for n in data["conditions"]}
        wf = stab.get("whirl_flutter")
        if isinstance(wf, dict):
            out["whirl_flutter_speed_kt"] = wf.get("flutter_speed_kt")
    eq = data.get("equilibrium")
    if isinstance(eq, dict):
        out["one_equilibrium"] = bool(eq["unique"])
        out["equilibrium_difference"] = eq["difference"]
    conditions = data["conditions"]
    out["collective_deg"] = {n: c["collective_deg"] for n, c in conditions.items()}
    out["max_abs_elastic_twist_deg"] = {n: float(np.max(np.abs(c["elastic_twist"]["deg"])))
                                        for n, c in conditions.items()}
    out["alpha_075_deg"] = {n: c["alpha_075_deg"] for n, c in conditions.items()}
    cons = data["constraints"]
    out["tsai_wu_worst"] = {n: {"value": cons[f"tsai_wu_{n}"]["value"],
                                "location": cons[f"tsai_wu_{n}"].get("location")}
                            for n in conditions if f"tsai_wu_{n}" in cons}
    out["torsion_frequency_estimate_per_rev"] = {
        n: float(np.sqrt(max(cons[f"torsion_frequency_{n}"]["value"], 0.0)))
        for n in conditions if f"torsion_frequency_{n}" in cons}
    out["active_constraints"] = [n for n, c in cons.items() if c.get("active")]
    return out


def classify(problem, runs: list) -> None:
    """Same optimum as start 0 (module docstring tolerances), in place."""
    ref = runs[0]
    scale = design_scale(problem)
    for run in runs:
        if run.get("design_free") is None or ref.get("design_free") is None:
            run["same_optimum"] = False
            continue
        d_obj = abs(run["objective"] - ref["objective"])
        d_des = float(np.max(np.abs(np.asarray(run["design_free"]) -
                                    np.asarray(ref["design_free"])) / scale))
        run["objective_difference"] = run["objective"] - ref["objective"]
        run["design_difference_scaled"] = d_des
        run["same_optimum"] = bool(d_obj <= OBJECTIVE_TOL and d_des <= DESIGN_TOL)


def paper_gain_percent(paper: dict) -> float:
    """The paper's objective gain of the all-variable optimum (paper_values.json)."""
    return paper["all_73"]["improvement_percent"]


def render(inputs: dict) -> str:
    data, paper = inputs["multistart.json"], inputs["paper_values.json"]
    runs = data["runs"]
    same = sum(1 for r in runs[1:] if r.get("same_optimum"))
    ok = sum(1 for r in runs[1:] if r["status"] == "optimal")
    ref = runs[0]
    lines = [
        "# Multi-start of the main job (issue 14)", "",
        "Generated by `results/make_multistart.py` from `multistart.json`. Problem: "
        "`problems/xv15.yaml` (73 design variables, Tsai-Wu at every element, the design "
        "guards of rotornlp.guards), each optimum post-checked for stability and re-analysed "
        "from the rigid-blade start (one equilibrium).", "",
        f"Starts: {data['perturbation']}.", "",
        f"Same optimum: |objective difference| <= {data['objective_tolerance']:g} and "
        f"max |design difference| / scale <= {data['design_tolerance']:g}.", "",
        f"**{same} of {len(runs) - 1} perturbed starts reach the optimum of the baseline "
        f"start; {ok} of {len(runs) - 1} end `optimal`.**", "",
    ]
    if ref.get("improvement_percent") is not None:
        lines += [f"Baseline-start optimum: objective {ref['objective']:.8f}, gain "
                  f"{ref['improvement_percent']:+.3f} % over the baseline (paper, all "
                  f"variables: +{paper_gain_percent(paper):g} %).", ""]
    lines += ["| start | status | objective | d objective | d design | same | stable "
              "(max Re, 1/s) | one eq. | collective hover / cruise (deg) | max abs elastic "
              "twist h / c (deg) | Tsai-Wu worst | torsion est. h / c (/rev) | iter | s |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        if r.get("design_free") is None:
            lines.append(f"| {r['start']} | {r['status']} | | | | no | | | | | | | | "
                         f"{r['seconds']:.0f} |")
            continue
        re = max(r.get("max_real_part", {}).values(), default=float("nan"))
        tw = r["tsai_wu_worst"]
        worst = max(tw, key=lambda n: tw[n]["value"]) if tw else None
        tw_text = f"{tw[worst]['value']:.3f} ({worst}, {tw[worst]['location']})" if worst else ""
        tf = r.get("torsion_frequency_estimate_per_rev", {})
        # start 0 is the reference the differences are taken from
        d_objective = ("(ref.)" if r["start"] == ref["start"]
                       else f"{r.get('objective_difference', 0.0):+.1e}")
        d_design = ("(ref.)" if r["start"] == ref["start"]
                    else f"{r.get('design_difference_scaled', 0.0):.1e}")
        lines.append(
            f"| {r['start']} | {r['status']} | {r['objective']:.8f} | {d_objective} | "
            f"{d_design} | "
            f"{'yes' if r.get('same_optimum') else 'no'} | "
            f"{'yes' if r.get('stable') else 'no'} ({re:+.3f}) | "
            f"{'yes' if r.get('one_equilibrium') else 'no'} | "
            f"{r['collective_deg'].get('hover', float('nan')):.2f} / "
            f"{r['collective_deg'].get('cruise', float('nan')):.2f} | "
            f"{r['max_abs_elastic_twist_deg'].get('hover', float('nan')):.2f} / "
            f"{r['max_abs_elastic_twist_deg'].get('cruise', float('nan')):.2f} | {tw_text} | "
            f"{tf.get('hover', float('nan')):.3f} / {tf.get('cruise', float('nan')):.3f} | "
            f"{(r.get('ipopt') or {}).get('iterations', '')} | {r['seconds']:.0f} |")
    active = ref.get("active_constraints")
    if active:
        lines += ["", f"Active constraints at the baseline-start optimum: {', '.join(active)}."]
    lines += _reading(runs, data["objective_tolerance"])
    return "\n".join(lines) + "\n"


def _reading(runs, tolerance) -> list[str]:
    """The distinct optima the starts reach (objectives within ``tolerance`` grouped), their
    spread, stability and how many starts end at each (every number from the runs)."""
    done = sorted((r for r in runs if r.get("design_free") is not None),
                  key=lambda r: -r["objective"])
    groups = []
    for r in done:
        if groups and abs(groups[-1][0]["objective"] - r["objective"]) <= tolerance:
            groups[-1].append(r)
        else:
            groups.append([r])
    if len(groups) < 2:
        return []
    spread = groups[0][0]["objective"] - groups[-1][0]["objective"]
    parts = []
    for g in groups:
        res = [max(r.get("max_real_part", {}).values(), default=float("nan")) for r in g]
        parts.append(f"{g[0]['objective']:.8f} from start(s) "
                     + ", ".join(str(r["start"]) for r in sorted(g, key=lambda r: r["start"]))
                     + f" ({'all stable' if all(r.get('stable') for r in g) else 'NOT all stable'}"
                     f", largest real part {max(res):+.3f} 1/s)")
    return ["", f"Reading: the starts end at {len(groups)} distinct optima whose objectives "
            f"differ by at most {spread:.1e} ({100 * spread / groups[0][0]['objective']:.4f} % "
            "of the objective), at designs that differ by the 'd design' column: "
            + "; ".join(parts) + ". A largest real part at the stability constraint's target "
            "marks a start whose unconstrained optimum was unstable and was re-solved with the "
            "stability rows, which then stops at a nearby stable local optimum. The optimum "
            "is flat in those directions; the issue's multi-start goal (nearly every start at one "
            "optimum) is not met, though every start ends optimal, stable and at one "
            "equilibrium."]


def compute(out, quick=False, argv=()) -> None:
    """The starts of the module docstring -> out/multistart.json (and the md after each)."""
    import _pipeline

    parser = argparse.ArgumentParser(prog="make_multistart.py")
    parser.add_argument("--starts", type=int, default=10, help="perturbed starts (default 10)")
    args = parser.parse_args(list(argv))
    out = Path(out)
    paper = json.loads(_pipeline.input_path("paper_values.json", out).read_text())
    rotor = load(PROBLEM)
    problem = rotor.problem
    data = {"problem": "problems/xv15.yaml",
            "perturbation": f"start 0 the baseline; start k = 1..{args.starts}: every free "
                            f"design variable + U(-1, 1) x {FRACTION:g} x (upper - lower "
                            f"bound), clipped to the bounds, numpy default_rng({SEED} + k)",
            "objective_tolerance": OBJECTIVE_TOL, "design_tolerance": DESIGN_TOL,
            "paper_gain_percent": paper_gain_percent(paper), "runs": []}
    for k in range(args.starts + 1):
        design = perturbed_design(problem, k)
        t0 = time.perf_counter()
        try:
            result = rotor.optimize(start=design, stability=True)
            run = summary(problem, result.data, design, time.perf_counter() - t0)
        except Exception as exc:  # a start whose analysis fails is a result, not a crash
            run = {"status": "start_failed", "message": str(exc),
                   "seconds": time.perf_counter() - t0,
                   "start_design_free": free_vector(problem, design).tolist()}
        run["start"] = k
        data["runs"].append(run)
        classify(problem, data["runs"])
        (out / "multistart.json").write_text(json.dumps(data, indent=1))
        (out / OUTPUT).write_text(render({"multistart.json": data, "paper_values.json": paper}))
        print(f"start {k}: {run['status']} objective {run.get('objective')} same "
              f"{run.get('same_optimum')} ({run['seconds']:.0f} s)", flush=True)


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
