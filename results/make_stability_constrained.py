"""Stability-constrained SAND optima of the XV-15 problem (issue 6): run from the repository root,

    /work/venv/bin/python results/make_stability_constrained.py

For the ply-only and the ply + twist studies, with the stability limit Re(lambda) <= 0 (the
problem file's) and a demanding Re(lambda) <= -0.05 1/s: the SAND optimum, its post-check, and
the sequential linearized eigenvalue constraints of rotornlp.stability.constraint until the
post-check is stable or the method shows that no stable design is reachable. Plus a 1-deg
ply-angle sweep (baseline twist) of the largest real part of the hover collective and cyclic
systems, which locates the stable windows of the ply-only problem.

Writes results/stability_constrained.json, results/stability_constrained.md and
results/stability_constrained.png. About 20-30 minutes on 2 cores.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornlp.analysis import solve_analysis  # noqa: E402
from rotornlp.blade import baseline_design  # noqa: E402
from rotornlp.model import RotorModel  # noqa: E402
from rotornlp.nlp import SandProblem  # noqa: E402
from rotornlp.problem import load_problem  # noqa: E402
from rotornlp.stability import collective_system, cyclic_system, modes  # noqa: E402
from rotornlp.stability.constraint import ROWS, post_check  # noqa: E402

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"
CASES = [("ply", 0.0), ("ply", -0.05), ("ply_twist", 0.0), ("ply_twist", -0.05)]
SWEEP_DEG = np.arange(-12.0, 8.01, 1.0)


def run_case(study: str, limit: float) -> dict:
    t0 = time.perf_counter()
    problem = load_problem(PROBLEM, [f"design.study={study}",
                                     f"constraints.stability.max_real_part={limit!r}",
                                     "constraints.stability.enforce=true"])
    sand = SandProblem(problem, linear_design_rows=ROWS)
    w0, baseline = sand.start_from_analysis()
    first = sand.solve(w0)
    if not first.success:
        raise RuntimeError(f"{study}: SAND optimum failed ({first.return_status})")
    final, info = post_check(sand, first, enforce=True, quiet=False)
    block = info["stability_constraint"]
    check = info["stability"]
    out = {
        "study": study, "max_real_part_limit": limit,
        "baseline_objective": baseline.objective,
        "unconstrained": {"objective": first.objective,
                          "ply_deg": float(np.degrees(first.design.ply_angle)),
                          "kkt_scaled": first.kkt["scaled"]},
        "status": block["status"] if block else ("optimal" if info["stable"] else "unstable"),
        "stable": info["stable"],
        "reported": {"objective": final.objective,
                     "ply_deg": float(np.degrees(final.design.ply_angle)),
                     "twist_deg": final.design.as_dict()["twist_deg"],
                     "kkt_scaled": final.kkt["scaled"],
                     "linear_design_row": final.constraints.get("linear_design")},
        "stability": {n: {"max_real_part": check[n]["max_real_part"],
                          "least_damped": sorted(check[n]["collective"] + check[n]["cyclic"],
                                                 key=lambda m: -m["real"])[:3]}
                      for n in ("hover", "cruise")},
        "whirl_flutter_kt": check["whirl_flutter"]["flutter_speed_kt"],
        "stability_constraint": block,
        "seconds": time.perf_counter() - t0,
    }
    if block:
        out["unconstrained"]["max_real_part"] = block["unconstrained"]["max_real_part"]
        out["best_reached"] = block["best_reached"]
    print(f"{study} limit {limit}: {out['status']} in {out['seconds']:.0f} s", flush=True)
    return out


def ply_sweep() -> list[dict]:
    """Largest real part of the hover collective and cyclic systems, baseline twist."""
    problem = load_problem(PROBLEM, ["design.study=ply"])
    model = RotorModel(problem)
    base = baseline_design(problem)
    rows, states = [], None
    cm = model.conditions["hover"]
    for ply in SWEEP_DEG:
        design = replace(base, ply_angle=float(np.radians(ply)))
        analysis = solve_analysis(problem, design, model, initial_states=states)
        if not analysis.converged:
            raise RuntimeError(f"analysis did not converge at ply {ply} deg")
        states = {n: s.z for n, s in analysis.conditions.items()}
        props = model.blade.properties(design)
        z, mass = analysis.conditions["hover"].z, float(props.blade_mass)
        row = {"ply_deg": float(ply)}
        for name, build in (("collective", collective_system), ("cyclic", cyclic_system)):
            mode_list = modes(build(cm, z, props.structure, mass))
            worst = max(mode_list, key=lambda m: m["real"])
            row[name] = {"max_real_part": worst["real"], "type": worst["type"],
                         "frequency_per_rev": worst["frequency_per_rev"]}
        rows.append(row)
        print(f"  sweep ply {ply:+.0f} deg: hover cyclic {row['cyclic']['max_real_part']:+.4f}"
              f", collective {row['collective']['max_real_part']:+.4f}", flush=True)
    return rows


def crossings(sweep: list[dict], key: str) -> list[float]:
    """Ply angles (deg) where the largest real part of ``key`` changes sign (linear
    interpolation between sweep points)."""
    ply = [r["ply_deg"] for r in sweep]
    real = [r[key]["max_real_part"] for r in sweep]
    out = []
    for k in range(len(ply) - 1):
        if real[k] * real[k + 1] < 0:
            out.append(ply[k] - real[k] * (ply[k + 1] - ply[k]) / (real[k + 1] - real[k]))
    return out


def plot(sweep, runs, path):
    fig, ax = plt.subplots(figsize=(9, 5))
    ply = [r["ply_deg"] for r in sweep]
    for key, style in (("cyclic", "-o"), ("collective", "-s")):
        ax.plot(ply, [r[key]["max_real_part"] for r in sweep], style, ms=3,
                label=f"hover {key}, largest real part (baseline twist)")
    ax.axhline(0.0, color="k", lw=0.8)
    for run in runs:
        if run["study"] != "ply" or run["max_real_part_limit"] != 0.0:
            continue
        ax.plot(run["unconstrained"]["ply_deg"], run["unconstrained"]["max_real_part"], "rv",
                ms=9, label="ply-only SAND optimum (unstable)")
        ax.plot(run["reported"]["ply_deg"], run["stability"]["hover"]["max_real_part"], "g^",
                ms=9, label="stability-constrained optimum")
    ax.axvline(-5.0, color="gray", ls=":", label="paper: hover cyclic unstable above -5 deg")
    ax.set_xlabel("ply angle (deg)")
    ax.set_ylabel("largest real part (1/s)")
    ax.set_yscale("symlog", linthresh=0.01)
    ax.set_title("XV-15 hover: least-damped modes vs ply angle (cyclic: rotating frame, gimbal)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _fmt(v, fmt):
    return "—" if v is None else fmt.format(v)


def markdown(data: dict, discussion_lines: list[str]) -> str:
    runs, sweep = data["runs"], data["ply_sweep"]
    lines = ["# Stability-constrained optima (issue 6)", "",
             "Generated by `results/make_stability_constrained.py`. Method: "
             "`rotornlp.stability.constraint` (module docstring) -- the SAND optimum is "
             "post-checked; if unstable, the least-damped modes' real parts are linearized "
             "in the free design variables (left/right eigenvectors, CasADi derivatives of "
             "the pencil, re-trimmed steady state by the implicit function theorem), added to "
             "the SAND NLP as linear rows Re + g.(d - d_k) <= limit - 0.001 1/s, and the NLP "
             "is re-solved from the previous optimum inside a trust region, until the "
             "post-check (a fresh eigenanalysis, whirl flutter included) is stable or the "
             "method shows that no stable design is reachable. Real parts in 1/s; cyclic "
             "modes in the rotating frame.", "",
             "## Runs", "",
             "| study | limit | status | NLP re-solves | unconstrained: ply (deg), max Re, "
             "objective | reported: ply (deg), max Re, objective | objective change | "
             "whirl flutter (kt) | KKT (scaled) stat. / feas. / compl. |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        block = r["stability_constraint"] or {}
        unc, rep = r["unconstrained"], r["reported"]
        worst = max(r["stability"][n]["max_real_part"] for n in ("hover", "cruise"))
        k = rep["kkt_scaled"]
        change = 100 * (rep["objective"] / unc["objective"] - 1)
        lines.append(
            f"| {r['study']} | {r['max_real_part_limit']:g} | **{r['status']}** | "
            f"{block.get('nlp_solves', 0)} | {unc['ply_deg']:+.3f}, "
            f"{_fmt(unc.get('max_real_part'), '{:+.5f}')}, {unc['objective']:.6f} | "
            f"{rep['ply_deg']:+.3f}, {worst:+.5f}, {rep['objective']:.6f} | {change:+.4f}% | "
            f"{_fmt(r['whirl_flutter_kt'], '{:.0f}')} | {k['stationarity']:.1e} / "
            f"{k['primal_infeasibility']:.1e} / {k['complementarity']:.1e} |")
    lines += ["", f"Baseline objective {runs[0]['baseline_objective']:.6f}. \"reported\" is the "
              "stability-constrained optimum when the status is stable, else the "
              "unconstrained optimum (the reason and the best design reached are below).", ""]
    for r in runs:
        block = r["stability_constraint"]
        if not block:
            continue
        lines += [f"### {r['study']}, Re <= {r['max_real_part_limit']:g}: {block['status']}",
                  "", f"{block['reason']}.", "",
                  "| NLP solve | accepted | ply (deg) | max Re | predicted max Re | objective | "
                  "trust radius | row level | linearized modes (condition/system: Re) | note |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for h in block["history"]:
            modes_text = ", ".join(f"{m['condition']}/{m['system']} {m['type']}: "
                                   f"{m['real']:+.4f}" for m in h["rows"])
            lines.append(
                f"| {h['iteration']} | {'yes' if h['accepted'] else 'no'} | "
                f"{_fmt(h.get('ply_angle_deg'), '{:+.3f}')} | "
                f"{_fmt(h.get('max_real_part'), '{:+.5f}')} | "
                f"{_fmt(h.get('predicted_max_real_part'), '{:+.5f}')} | "
                f"{_fmt(h.get('objective'), '{:.6f}')} | {_fmt(h.get('trust_radius'), '{:g}')} | "
                f"{_fmt(h.get('row_level'), '{:+.4f}')} | {modes_text} | {h.get('note', '')} |")
        if block["status"] != "optimal":
            best = block["best_reached"]
            lines += ["", f"Best design reached: ply {best['design']['ply_angle_deg']:+.3f} deg, "
                      f"max Re {best['max_real_part']:+.5f}, objective {best['objective']:.6f}."]
        lines.append("")
    lines += ["## Hover: largest real part vs ply angle (baseline twist, 1-deg sweep)", "",
              "| ply (deg) | cyclic max Re | cyclic mode | collective max Re | collective mode |",
              "|---|---|---|---|---|"]
    for s in sweep:
        lines.append(f"| {s['ply_deg']:+.0f} | {s['cyclic']['max_real_part']:+.4f} | "
                     f"{s['cyclic']['type']} {s['cyclic']['frequency_per_rev']:.3f}/rev | "
                     f"{s['collective']['max_real_part']:+.4f} | {s['collective']['type']} "
                     f"{s['collective']['frequency_per_rev']:.3f}/rev |")
    cyc, coll = data["crossings"]["cyclic"], data["crossings"]["collective"]
    lines += ["", "Sign changes (linear interpolation): hover cyclic at "
              + ", ".join(f"{c:+.2f}" for c in cyc) + " deg; hover collective at "
              + (", ".join(f"{c:+.2f}" for c in coll) or "none") + " deg.", ""]
    lines += discussion_lines
    return "\n".join(lines) + "\n"


def discussion(data: dict, paper: dict) -> list[str]:
    """What the runs show (the paper's numbers from paper_values.json)."""
    runs = {(r["study"], r["max_real_part_limit"]): r for r in data["runs"]}
    cyc = data["crossings"]["cyclic"]
    sweep = data["ply_sweep"]
    window = [s for s in sweep if s["cyclic"]["max_real_part"] < 0
              and s["collective"]["max_real_part"] < 0]
    lines = ["## Beside the paper", ""]
    lines.append(
        f"* Paper: \"There is an unstable region in hover cyclic mode for ply angles greater "
        f"than {paper['stability']['hover_cyclic_unstable_above_ply_deg']} deg\" and \"the "
        "optimized configuration is free of instability\" (its optimum ply angles, "
        f"{paper['table_2']['both']['ply_deg']:.0f} deg for ply only and "
        f"{paper['all_73']['ply_deg']} deg for 73 variables, lie in its stable region).")
    coll = data["crossings"]["collective"]
    if cyc:
        deepest = min((s for s in window if s["ply_deg"] > cyc[0]),
                      key=lambda s: s["cyclic"]["max_real_part"], default=None)
        text = (f"* rotornlp (baseline twist): the hover cyclic lag mode becomes unstable at "
                f"{cyc[0]:+.2f} deg -- the paper's boundary of about "
                f"{paper['stability']['hover_cyclic_unstable_above_ply_deg']} deg is reproduced")
        if len(cyc) > 1:
            above = max(s["cyclic"]["max_real_part"] for s in sweep
                        if cyc[0] < s["ply_deg"] < cyc[1])
            text += (f" -- but its real part stays below {above:+.3f} 1/s above it and "
                     "changes sign again at " + ", ".join(f"{c:+.2f}" for c in cyc[1:])
                     + " deg: a shallow stable window that the paper does not report")
            if deepest:
                text += (f" (most negative hover cyclic real part in it "
                         f"{deepest['cyclic']['max_real_part']:+.4f} 1/s at "
                         f"{deepest['ply_deg']:+.0f} deg)")
        text += "."
        if coll:
            text += (f" Below {coll[0]:+.2f} deg the hover collective lag mode is unstable "
                     "instead.")
        lines.append(text)
    deep = [s["ply_deg"] for s in sweep if max(s["cyclic"]["max_real_part"],
                                               s["collective"]["max_real_part"]) <= -0.05]
    p0 = runs.get(("ply", 0.0))
    if p0:
        hover = p0["stability"]["hover"]["least_damped"][0]
        lines.append(
            f"* Ply only, Re <= 0: the SAND optimum ({p0['unconstrained']['ply_deg']:+.2f} deg) "
            f"is unstable (max Re {p0['unconstrained'].get('max_real_part', 0):+.4f} 1/s, hover "
            f"cyclic lag); the reported optimum ({p0['reported']['ply_deg']:+.2f} deg) is "
            f"{p0['status']} after {p0['stability_constraint']['nlp_solves']} re-solve(s), at an "
            f"objective cost of "
            f"{100 * (1 - p0['reported']['objective'] / p0['unconstrained']['objective']):.4f}%."
            " The paper's conclusion that the optimized configuration is stable is reproduced "
            "only with the stability constraint enforced, and the margin is tiny (least-damped "
            f"hover mode: Re {hover['real']:+.5f} 1/s, damping ratio "
            f"{hover['damping_ratio']:.1e}; the structural damping the model leaves out would "
            "dominate it).")
    p5 = runs.get(("ply", -0.05))
    if p5:
        text = (f"* Ply only, Re <= -0.05: {p5['status']} -- "
                f"{(p5['stability_constraint'] or {}).get('reason', '')}.")
        if p5["status"] != "optimal" and deep:
            text += (f" In the sweep only ply angles {min(deep):+.0f} to {max(deep):+.0f} deg "
                     "meet that margin in hover, across the unstable band from the optimum; a "
                     "local linearized method started at the optimum does not cross it.")
        lines.append(text)
    for limit in (0.0, -0.05):
        r = runs.get(("ply_twist", limit))
        if r:
            lines.append(
                f"* Ply + twist, Re <= {limit:g}: {r['status']}; unconstrained optimum ply "
                f"{r['unconstrained']['ply_deg']:+.2f} deg (max Re "
                f"{_fmt(r['unconstrained'].get('max_real_part'), '{:+.4f}')}), reported ply "
                f"{r['reported']['ply_deg']:+.2f} deg, objective {r['reported']['objective']:.6f}"
                f" ({100 * (r['reported']['objective'] / r['baseline_objective'] - 1):+.3f}% "
                "over the baseline).")
    lines += ["", "Limits of the method (see the module docstring): it is local; the largest "
              "real part is non-smooth where modes cross and a single eigenvalue is not "
              "differentiable where two coalesce, so the linearization is trusted only inside "
              "a trust region and is re-done at every accepted design; modes outside the "
              "linearized set are caught by the next post-check only. The whirl-flutter model "
              "is checked at every iterate but not linearized.", ""]
    return lines


INPUTS = ("stability_constrained.json", "paper_values.json")
OUTPUT = "stability_constrained.md"


def render(data: dict) -> str:
    """stability_constrained.md from its JSON and paper_values.json (nothing solved)."""
    runs = data["stability_constrained.json"]
    return markdown(runs, discussion(runs, data["paper_values.json"]))


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """The constrained runs and the 1-deg sweep into out/stability_constrained.json."""
    t0 = time.perf_counter()
    data = {"runs": [run_case(study, limit) for study, limit in CASES]}
    data["ply_sweep"] = ply_sweep()
    data["crossings"] = {k: crossings(data["ply_sweep"], k) for k in ("cyclic", "collective")}
    out = Path(out)
    (out / "stability_constrained.json").write_text(json.dumps(data, indent=1, default=float))
    plot(data["ply_sweep"], data["runs"], out / "stability_constrained.png")
    print(f"done in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
