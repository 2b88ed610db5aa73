"""Regenerate the tables and plots of results/ (see results/README.md).

    python results/make_results.py            # baseline, ply sweep, SAND studies
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornlp.analysis import solve_analysis  # noqa: E402
from rotornlp.nlp import SandProblem  # noqa: E402
from rotornlp.problem import load_problem  # noqa: E402

HERE = Path(__file__).resolve().parent
PROBLEM = str(HERE.parent / "problems" / "xv15.yaml")


def baseline() -> dict:
    res = solve_analysis(load_problem(PROBLEM))
    h, c = res.conditions["hover"].outputs, res.conditions["cruise"].outputs
    rows = [
        ("figure of merit F_M (hover)", 0.7419, h["figure_of_merit"]),
        ("axial efficiency eta (cruise)", 0.8213, c["eta"]),
        ("objective 0.5 F_M + 0.5 eta", 0.5 * (0.7419 + 0.8213), res.objective),
        ("tip elastic twist, hover (deg)", 2.8, h["tip_elastic_twist_deg"]),
        ("tip elastic twist, cruise (deg)", 2.2, c["tip_elastic_twist_deg"]),
        ("collective at 0.75R, hover (deg)", None, h["collective_deg"]),
        ("collective at 0.75R, cruise (deg)", None, c["collective_deg"]),
        ("alpha at 0.75R, hover (deg)", None, h["alpha_075_deg"]),
        ("alpha at 0.75R, cruise (deg)", None, c["alpha_075_deg"]),
        ("thrust, hover (N)", None, h["thrust_N"]),
        ("thrust, cruise (N)", None, c["thrust_N"]),
        ("power, hover (kW)", None, h["power_W"] / 1e3),
        ("power, cruise (kW)", None, c["power_W"] / 1e3),
    ]
    lines = ["| quantity | paper | rotornlp |", "|---|---|---|"]
    for label, paper, ours in rows:
        lines.append(f"| {label} | {'—' if paper is None else f'{paper:g}'} | {ours:.4f} |")
    return {"table": "\n".join(lines), "result": res}


def ply_sweep(angles) -> list[dict]:
    out = []
    for ply in angles:
        q = load_problem(PROBLEM, overrides=[f"section.layup.ply_angle_deg={float(ply)!r}"])
        r = solve_analysis(q)
        row = {"ply_deg": float(ply), "converged": r.converged,
               "beta_14": float(np.mean(r.blade["beta_14"]))}
        if r.converged:
            row.update(F_M=r.conditions["hover"].outputs["figure_of_merit"],
                       eta=r.conditions["cruise"].outputs["eta"], objective=r.objective,
                       twist_hover=r.conditions["hover"].outputs["tip_elastic_twist_deg"],
                       twist_cruise=r.conditions["cruise"].outputs["tip_elastic_twist_deg"])
        out.append(row)
    return out


def sand_study(overrides) -> dict:
    problem = load_problem(PROBLEM, overrides=overrides)
    t0 = time.perf_counter()
    sand = SandProblem(problem)
    w0, base = sand.start_from_analysis()
    res = sand.solve(w0)
    elapsed = time.perf_counter() - t0
    row = {"overrides": overrides, "status": res.status, "objective": res.objective,
           "baseline_objective": base.objective, "iterations": res.iterations,
           "seconds": elapsed, "kkt": res.kkt["scaled"],
           "ply_deg": float(np.degrees(res.design.ply_angle))}
    if res.success:
        props = sand.model.blade.properties(res.design)
        for name in sand.condition_names:
            o = sand.model.condition_outputs(name, res.states[name], res.design, props)
            row[name] = {k: o[k] for k in ("collective_deg", "alpha_075_deg",
                                           "tip_elastic_twist_deg") if k in o}
            row[name]["metric"] = o["metric"]
        row["twist_deg"] = np.degrees(res.design.twist).tolist()
        row["active"] = [n for n, c in res.constraints.items() if c["active"]]
    return row


def main() -> int:
    HERE.mkdir(exist_ok=True)
    b = baseline()
    (HERE / "baseline_table.md").write_text(b["table"] + "\n")
    sweep = ply_sweep(np.arange(-40.0, 20.01, 5.0))
    (HERE / "ply_sweep.json").write_text(json.dumps(sweep, indent=2))
    ok = [r for r in sweep if r["converged"]]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot([r["ply_deg"] for r in ok], [r["F_M"] for r in ok], "-o", label="F_M hover")
    ax[0].plot([r["ply_deg"] for r in ok], [r["eta"] for r in ok], "-s", label="eta cruise")
    ax[0].set_xlabel("ply angle (deg)")
    ax[0].legend()
    ax[0].grid(alpha=0.3)
    ax[1].plot([r["beta_14"] for r in ok], [r["F_M"] for r in ok], "-o", label="F_M hover")
    ax[1].plot([r["beta_14"] for r in ok], [r["eta"] for r in ok], "-s", label="eta cruise")
    ax[1].set_xlabel("beta_14 = S14/sqrt(S11 S44)")
    ax[1].legend()
    ax[1].grid(alpha=0.3)
    fig.suptitle("Fixed built-in twist, no constraints (paper Fig. 7)")
    fig.tight_layout()
    fig.savefig(HERE / "ply_sweep.png", dpi=110)
    studies = {
        "ply_both": ["design.study=ply"],
        "ply_hover": ["design.study=ply", "objective.weights.hover=1.0",
                      "objective.weights.cruise=0.0"],
        "ply_cruise": ["design.study=ply", "objective.weights.hover=0.0",
                       "objective.weights.cruise=1.0"],
        "ply_twist_S1": ["design.study=ply_twist"],
        "all_73": ["design.study=all"],
    }
    rows = {name: sand_study(ov) for name, ov in studies.items()}
    # S2: the baseline with the optimum ply angle of the combined ply-only study (paper: S2)
    s2 = [f"section.layup.ply_angle_deg={rows['ply_both']['ply_deg']!r}"]
    rows["ply_twist_S2"] = sand_study(["design.study=ply_twist"] + s2)
    rows["all_73_S2"] = sand_study(["design.study=all"] + s2)
    reference = rows["ply_both"]["baseline_objective"]
    for r in rows.values():
        r["improvement_vs_baseline_percent"] = 100.0 * (r["objective"] / reference - 1.0)
    (HERE / "sand_studies.json").write_text(json.dumps(rows, indent=2))
    print(b["table"])
    for name, r in rows.items():
        print(name, r["status"], f"{r['objective']:.5f}", f"ply {r['ply_deg']:.2f}",
              f"{r['seconds']:.1f}s", r.get("active"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
