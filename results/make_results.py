"""Regenerate the tables and plots of results/ (see results/README.md).

    python results/make_results.py            # baseline, ply sweep, SAND studies
    python results/make_results.py --tables   # only the markdown blocks, from the JSON/md

baseline.md and paper_comparison.md are prose around blocks this script writes between their
``<!-- begin NAME`` and ``<!-- end NAME -->`` lines: baseline.md's baseline and ply-sweep
tables, paper_comparison.md's KKT bounds of the SAND studies.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornlp.aero.atmosphere import FT, KT  # noqa: E402
from rotornlp.analysis import solve_analysis  # noqa: E402
from rotornlp.nlp import SandProblem  # noqa: E402
from rotornlp.problem import load_problem  # noqa: E402

HERE = Path(__file__).resolve().parent
PROBLEM = str(HERE.parent / "problems" / "xv15.yaml")


def baseline() -> dict:
    problem = load_problem(PROBLEM)
    res = solve_analysis(problem)
    h, c = res.conditions["hover"].outputs, res.conditions["cruise"].outputs

    def where(name):
        cond = problem.condition(name)
        return (f"{name}, C_T/sigma {cond.ct_sigma:.3g}, {cond.rpm:g} rpm, "
                f"{cond.airspeed / KT:.0f} kt, {cond.altitude / FT:,.0f} ft")

    rows = [
        (f"figure of merit F_M ({where('hover')})", 0.7419, h["figure_of_merit"]),
        (f"axial efficiency eta ({where('cruise')})", 0.8213, c["eta"]),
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
        value = f"{ours:.1f}" if abs(ours) >= 100 else f"{ours:.4f}"
        lines.append(f"| {label} | {'—' if paper is None else f'{paper:g}'} | {value} |")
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


def ply_sweep_table(sweep: list[dict]) -> str:
    """The ply sweep of ply_sweep.json as a markdown table (every angle of the sweep)."""
    rows = [r for r in sweep if r["converged"]]
    head = "| ply (deg) | " + " | ".join(f"{r['ply_deg']:g}" for r in rows) + " |"
    lines = [head, "|---|" + "---|" * len(rows)]
    for key, label, fmt in (("F_M", "F_M", "{:.4f}"), ("eta", "eta", "{:.4f}"),
                            ("twist_hover", "tip elastic twist hover (deg)", "{:.2f}"),
                            ("twist_cruise", "tip elastic twist cruise (deg)", "{:.2f}")):
        lines.append(f"| {label} | " + " | ".join(fmt.format(r[key]) for r in rows) + " |")
    failed = [f"{r['ply_deg']:g}" for r in sweep if not r["converged"]]
    if failed:
        lines.append(f"\nNot converged: {', '.join(failed)} deg.")
    return "\n".join(lines)


def write_block(path: Path, name: str, text: str) -> None:
    """Replace the lines between ``<!-- begin NAME ... -->`` and ``<!-- end NAME -->`` of a
    hand-written page by ``text`` (the page's prose stays; its tables come from JSON)."""
    lines = path.read_text().splitlines()
    begin = next(i for i, line in enumerate(lines) if line.startswith(f"<!-- begin {name}"))
    end = next(i for i, line in enumerate(lines) if line == f"<!-- end {name} -->")
    path.write_text("\n".join(lines[: begin + 1] + text.splitlines() + lines[end:]) + "\n")


def sand_study(overrides) -> dict:
    problem = load_problem(PROBLEM, overrides=overrides)
    t0 = time.perf_counter()
    sand = SandProblem(problem)
    w0, base = sand.start_from_analysis()
    res = sand.solve(w0)
    elapsed = time.perf_counter() - t0
    row = {"overrides": overrides, "status": res.status, "objective": res.objective,
           "weights": {n: float(w) for n, w in problem.objective.weights.items()},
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


def weighted_objective(weights: dict, metrics: dict) -> float:
    """J = sum_c w_c metric_c (paper eq. 25: K1 F_M(hover) + K2 eta(cruise)), the objective
    that rotornlp.nlp maximizes, for given weights and condition metrics."""
    return float(sum(float(w) * metrics[name] for name, w in weights.items() if w))


def improvement_percent(objective: float, baseline_objective: float) -> float:
    """100 (J / J_0 - 1): the optimum against the XV-15 baseline design's value J_0 of the
    SAME objective (same weights): a hover-only optimum against the baseline F_M, a
    cruise-only one against the baseline eta, an S2 start against the XV-15 baseline (not
    against its own starting design, which ``baseline_objective`` holds)."""
    return 100.0 * (objective / baseline_objective - 1.0)


def _bound(value: float) -> str:
    """``value`` rounded UP to two significant digits (so that '<= bound' holds)."""
    if value <= 0.0:
        return "0"
    step = 10.0 ** (math.floor(math.log10(value)) - 1)
    return f"{math.ceil(value / step) * step:.2g}"


def kkt_bounds(rows: dict) -> str:
    """The largest scaled KKT residuals over the optima of sand_studies.json."""
    worst = {key: max(r["kkt"][key] for r in rows.values())
             for key in ("stationarity", "primal_infeasibility", "complementarity")}
    statuses = sorted({r["status"] for r in rows.values()})
    return (f"over the {len(rows)} optima of `sand_studies.json` (status "
            f"{', '.join(statuses)}): scaled stationarity <= {_bound(worst['stationarity'])}, "
            f"primal infeasibility <= {_bound(worst['primal_infeasibility'])}, "
            f"complementarity <= {_bound(worst['complementarity'])}.")


def tables_from_json() -> None:
    """baseline.md's tables from baseline_table.md and ply_sweep.json, and the KKT bounds of
    paper_comparison.md from sand_studies.json; nothing solved."""
    page = HERE / "baseline.md"
    write_block(page, "baseline_table", (HERE / "baseline_table.md").read_text().strip())
    write_block(page, "ply_sweep_table",
                ply_sweep_table(json.loads((HERE / "ply_sweep.json").read_text())))
    write_block(HERE / "paper_comparison.md", "kkt_bounds",
                kkt_bounds(json.loads((HERE / "sand_studies.json").read_text())))


def main() -> int:
    if sys.argv[1:] == ["--tables"]:
        tables_from_json()
        return 0
    HERE.mkdir(exist_ok=True)
    b = baseline()
    (HERE / "baseline_table.md").write_text(b["table"] + "\n")
    sweep = ply_sweep(np.arange(-40.0, 20.01, 5.0))
    (HERE / "ply_sweep.json").write_text(json.dumps(sweep, indent=2))
    write_block(HERE / "baseline.md", "baseline_table", b["table"])
    write_block(HERE / "baseline.md", "ply_sweep_table", ply_sweep_table(sweep))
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
    metrics = {name: c.outputs["metric"] for name, c in b["result"].conditions.items()}
    for r in rows.values():
        r["xv15_baseline_objective"] = weighted_objective(r["weights"], metrics)
        r["improvement_vs_baseline_percent"] = improvement_percent(
            r["objective"], r["xv15_baseline_objective"])
    (HERE / "sand_studies.json").write_text(json.dumps(rows, indent=2))
    write_block(HERE / "paper_comparison.md", "kkt_bounds", kkt_bounds(rows))
    print(b["table"])
    for name, r in rows.items():
        print(name, r["status"], f"{r['objective']:.5f}", f"ply {r['ply_deg']:.2f}",
              f"{r['seconds']:.1f}s", r.get("active"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
