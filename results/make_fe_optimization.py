"""Paper Tables 5-7 with rotornlp: optima with finite-element section stiffnesses.

    python results/make_fe_optimization.py    # ~10 minutes on 2 cores

Writes results/fe_optimization.json and fe_optimization.md (``--render``: the page from the
stored JSON, fe_section.json and paper_values.json). Rows: ply angle only (thin wall vs FE,
paper Table 5 vs Table 2); ply angle + twist from S1 and S2 with FE sections without and with
the pretwist effect (paper Tables 6 and 7). FE mesh: the paper's refined level (4x6 elements
per wall).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from rotornlp.nlp import SandProblem

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _paper_model import (  # noqa: E402
    PAPER_MODEL_OVERRIDES,
    StudyModel,
    model_record,
    split_paper_model,
)

MODEL = StudyModel()  # compute(argv=["--paper-model"]): PAPER_MODEL_OVERRIDES first
MODEL_OVERRIDES = MODEL.overrides
load_problem = MODEL.load_problem


HERE = Path(__file__).resolve().parent
PROBLEM = str(HERE.parent / "problems" / "xv15.yaml")


def run(overrides):
    problem = load_problem(PROBLEM, overrides=overrides)
    t0 = time.perf_counter()
    sand = SandProblem(problem)
    w0, base = sand.start_from_analysis()
    res = sand.solve(w0)
    row = {"overrides": overrides, "status": res.status, "objective": res.objective,
           "start_objective": base.objective, "iterations": res.iterations,
           "seconds": time.perf_counter() - t0, "kkt": res.kkt["scaled"],
           "ply_deg": float(np.degrees(res.design.ply_angle)),
           "twist_deg": np.degrees(res.design.twist).tolist()}
    if res.success:
        props = sand.model.blade.properties(res.design)
        for name in sand.condition_names:
            row[name] = sand.model.condition_outputs(name, res.states[name], res.design,
                                                     props)["metric"]
    print(overrides, row["status"], f"{row['objective']:.5f}", f"ply {row['ply_deg']:.2f}",
          f"{row['seconds']:.0f}s", flush=True)
    return row


INPUTS = ("fe_optimization.json", "fe_section.json", "paper_values.json")
OUTPUT = "fe_optimization.md"
SAME = 1e-8  # optima whose objectives differ by less are the same optimum


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """The eight optima into out/fe_optimization.json (``--paper-model``: with
    results/_paper_model.py's overrides; give ``--out results/paper_model``)."""
    paper_model, argv = split_paper_model(argv)
    MODEL_OVERRIDES[:] = PAPER_MODEL_OVERRIDES if paper_model else []
    fe = ["section.model=fe"]
    rows = {
        "thin_wall_ply": run(["design.study=ply"]),
        "fe_ply": run(fe + ["design.study=ply"]),
        "fe_ply_pretwist": run(fe + ["section.pretwist_in_section=true", "design.study=ply"]),
        "thin_wall_ply_twist_S1": run(["design.study=ply_twist"]),
        "fe_ply_twist_S1": run(fe + ["design.study=ply_twist"]),
        "fe_pretwist_ply_twist_S1": run(fe + ["section.pretwist_in_section=true",
                                              "design.study=ply_twist"]),
    }
    s2 = f"section.layup.ply_angle_deg={rows['fe_ply']['ply_deg']!r}"
    rows["fe_ply_twist_S2"] = run(fe + [s2, "design.study=ply_twist"])
    s2p = f"section.layup.ply_angle_deg={rows['fe_ply_pretwist']['ply_deg']!r}"
    rows["fe_pretwist_ply_twist_S2"] = run(fe + ["section.pretwist_in_section=true", s2p,
                                                 "design.study=ply_twist"])
    for r in rows.values():
        r["model"] = model_record(paper_model)
    (Path(out) / "fe_optimization.json").write_text(json.dumps(rows, indent=2))


def _paper(ref: dict) -> str:
    return f"{ref['figure_of_merit']:.4f} / {ref['eta']:.4f}"


def _gain(rows, a, b) -> float:
    return 100.0 * (rows[a]["objective"] / rows[b]["objective"] - 1.0)


def _section_facts(blade: dict) -> dict:
    """Ranges over the XV-15 elements of fe_section.json (FE over thin wall, beta_14)."""
    e = blade["elements"]

    def span(values):
        return min(values), max(values)

    return {"GJ": span([100 * (x["fe_over_thin"]["GJ"] - 1) for x in e]),
            "EI": span([100 * (x["fe_over_thin"][k] - 1) for x in e
                        for k in ("EI_flap", "EI_lag")]),
            "beta_fe": sum(x["beta14"]["fe"] for x in e) / len(e),
            "beta_thin": sum(x["beta14"]["thin_wall"] for x in e) / len(e),
            "pretwist": span([100 * (x["beta14"]["fe_pretwist"] / x["beta14"]["fe"] - 1)
                              for x in e])}


def render(data: dict) -> str:
    """fe_optimization.md from fe_optimization.json, fe_section.json, paper_values.json."""
    rows, paper = data["fe_optimization.json"], data["paper_values.json"]
    facts = _section_facts(data["fe_section.json"]["xv15"])
    t5, t6, t7, pt, vabs = (paper["table_5"]["both"], paper["table_6"], paper["table_7"],
                            paper["ply_twist"], paper["vabs"])
    table = (
        ("ply only (Table 2 / 5)", "thin wall", "thin_wall_ply",
         f"{_paper(paper['table_2']['both'])} (thin wall)"),
        ("ply only (Table 5)", "FE", "fe_ply",
         f"{_paper(t5)}, +{vabs['fe_over_thin_wall_ply_percent']}% over thin wall"),
        ("ply only", "FE + pretwist", "fe_ply_pretwist", "—"),
        ("ply + twist S1", "thin wall", "thin_wall_ply_twist_S1", _paper(pt["S1"])),
        ("ply + twist S1 (Table 6)", "FE", "fe_ply_twist_S1", _paper(t6["S1"])),
        ("ply + twist S2 (Table 6)", "FE", "fe_ply_twist_S2", _paper(t6["S2"])),
        ("ply + twist S1 (Table 7)", "FE + pretwist", "fe_pretwist_ply_twist_S1",
         _paper(t7["S1"])),
        ("ply + twist S2 (Table 7)", "FE + pretwist", "fe_pretwist_ply_twist_S2",
         _paper(t7["S2"])),
    )
    statuses = sorted({r["status"] for r in rows.values()})
    stationarity = max(r["kkt"]["stationarity"] for r in rows.values())
    lines = [
        "# Paper Tables 5-7: optima with finite-element section stiffnesses", "",
        "Regenerate: `python results/make_fe_optimization.py` (writes `fe_optimization.json`"
        " and this page). FE sections: `section.model: fe`, the paper's refined mesh level "
        "(rotornlp.section.fe), exact first and second derivatives through the "
        "implicit-function theorem; pretwist: `section.pretwist_in_section: true`, the "
        "pretwist rate k1 of each element from the gradient of the built-in twist (so it "
        f"moves with the twist design variables). Status of every row: {', '.join(statuses)};"
        f" scaled KKT stationarity <= {stationarity:.0e}. These optima compare the section "
        "models under one NLP each, without the stability rows (as the paper's Tables 5-7); "
        "the thin-wall ply + twist optimum with stability imposed is in "
        "`paper_comparison.md` (S1/S2).", "",
        "| study | section model | ply (deg) | F_M | eta | objective | paper |",
        "|---|---|---|---|---|---|---|"]
    for label, model, key, ref in table:
        r = rows[key]
        lines.append(f"| {label} | {model} | {r['ply_deg']:.2f} | {r['hover']:.4f} | "
                     f"{r['cruise']:.4f} | {r['objective']:.5f} | {ref} |")
    same = all(abs(rows[f"{k}_S1"]["objective"] - rows[f"{k}_S2"]["objective"]) < SAME
               for k in ("fe_ply_twist", "fe_pretwist_ply_twist"))
    ply = [rows[k]["ply_deg"] for k in ("thin_wall_ply", "fe_ply", "fe_ply_pretwist")]
    twist = [rows[k]["ply_deg"] for k in ("thin_wall_ply_twist_S1", "fe_ply_twist_S1",
                                          "fe_pretwist_ply_twist_S1")]
    lines += [
        "", "The paper's conclusions checked:", "",
        f"* FE vs thin-walled optimum, ply only: paper +{vabs['fe_over_thin_wall_ply_percent']}%"
        f"; rotornlp {_gain(rows, 'fe_ply', 'thin_wall_ply'):+.3f}% "
        f"({rows['fe_ply']['objective']:.5f} vs {rows['thin_wall_ply']['objective']:.5f}). "
        f"With twist: paper +{vabs['fe_over_thin_wall_twist_percent']}%; rotornlp "
        f"{_gain(rows, 'fe_ply_twist_S1', 'thin_wall_ply_twist_S1'):+.3f}%.",
        f"* Pretwist in the section: paper +{vabs['pretwist_effect_percent']}% (average); "
        f"rotornlp {_gain(rows, 'fe_ply_pretwist', 'fe_ply'):+.3f}% (ply only), "
        f"{_gain(rows, 'fe_pretwist_ply_twist_S1', 'fe_ply_twist_S1'):+.3f}% (ply + twist).",
        "",
        "In rotornlp the section model changes the stiffnesses by the amounts the section "
        f"results measure (`fe_section.md`: FE GJ {facts['GJ'][0]:.1f}-{facts['GJ'][1]:.1f}% "
        f"above the closed form, EI {facts['EI'][0]:.1f}-{facts['EI'][1]:.1f}%, beta_14 "
        f"{facts['beta_fe']:.3f} vs {facts['beta_thin']:.3f} on average; the blade's pretwist "
        f"raises |beta_14| by {facts['pretwist'][0]:.0f}-{facts['pretwist'][1]:.0f}%), and "
        "the optimizer absorbs those changes almost entirely by moving the ply angle ("
        + " -> ".join(f"{x:.2f}" for x in ply) + " deg; "
        + " -> ".join(f"{x:.1f}" for x in twist) + " deg): the optimum is set by the "
        "elastic twist the coupling produces, and a slightly different coupling per degree "
        "just needs a slightly different angle. The paper's larger differences likely come "
        "from its box (thicker walls relative to its size, where thin-wall theory errs more) "
        "and from the fact that its VABS optima were not re-optimized from the same start "
        "with exact gradients; we cannot separate those with the published information. "
        + ("S1 and S2 reach the same optimum here (our S2 ply angle is close to the "
           "baseline), unlike the paper's two local optima." if same else
           "S1 and S2 reach different optima here, as in the paper."), ""]
    return "\n".join(lines)


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
