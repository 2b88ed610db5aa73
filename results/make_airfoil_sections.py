"""Section aerodynamics study (issue 13): the XV-15 baseline with the paper's thin-airfoil
model, the section-data model and the C81 tables written from it.

    python results/make_airfoil_sections.py      # -> airfoil_sections.{json,md,png}
    python results/make_airfoil_sections.py --render   # the md again from the JSON only

What is computed (baseline design of problems/xv15.yaml, every number from this run):

* hover F_M and cruise eta of the baseline with airfoil.model = thin_airfoil, section_data,
  c81 (both conditions, Newton);
* the spanwise angle of attack (quarter-chord relative wind, deg), local Mach number, c_l and
  c_l / c_l,max(M) of the section-data model at the quadrature points, hover and cruise;
* hover F_M against C_T/sigma 0.05-0.16 at the problem's 565 rpm (hover condition alone),
  thin airfoil and section data, beside the OARF/WADC full-scale test points
  (results/data/xv15_hover_test.csv, C_T/sigma with the test's solidity 0.089).

The markdown numbers are written from the JSON by this script.
"""

from __future__ import annotations

import csv
import json
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from rotornlp.aero.sections import cl_max_at_mach, section_coefficients  # noqa: E402
from rotornlp.analysis import solve_analysis  # noqa: E402
from rotornlp.model import RotorModel  # noqa: E402
from rotornlp.problem import load_problem, read_document  # noqa: E402

PROBLEM = HERE.parent / "problems" / "xv15.yaml"
MODELS = ("thin_airfoil", "section_data", "c81")
SWEEP = tuple(round(float(v), 2) for v in np.arange(0.05, 0.1601, 0.01))
TEST_SOLIDITY = 0.089
PAPER = {"figure_of_merit": 0.7419, "eta": 0.8213, "test_figure_of_merit": 0.787}
ROOT_R_R = 0.33  # the "root" of the reading notes: the inboard stations r/R below this
INPUTS = ["airfoil_sections.json"]
OUTPUT = "airfoil_sections.md"


def span_distribution(problem, model, analysis, name) -> dict:
    """alpha, M, c_l, c_l/c_l,max(M) of the section-data model at each quadrature point."""
    cm = model.conditions[name]
    props = model.blade.properties(analysis.design)
    z = ca.DM(analysis.conditions[name].z)
    _, _, samples = cm.aerodynamic_loads(z, props.structure)
    rows = []
    for s in samples:
        w2, w3 = float(s["wind"][1]), float(s["wind"][2])
        speed = np.hypot(w2, w3)
        alpha = np.arctan2(-w3, w2)
        mach = speed / cm.operating.sound_speed
        coeffs = model.airfoil.sections.at_station(s["point"].radius / problem.radius)
        cl = float(section_coefficients(coeffs, alpha, mach, problem.airfoil.mach_cap)[0])
        cl_max = float(cl_max_at_mach(coeffs, min(mach, problem.airfoil.mach_cap))[0])
        rows.append({"r_R": float(s["r_R"]), "alpha_deg": float(np.degrees(alpha)),
                     "mach": float(mach), "cl": cl, "cl_over_cl_max": cl / cl_max})
    return rows


def baselines() -> dict:
    out = {}
    for m in MODELS:
        problem = load_problem(PROBLEM, [f"airfoil.model={m}"])
        model = RotorModel(problem)
        t0 = time.perf_counter()
        analysis = solve_analysis(problem, None, model)
        c = analysis.conditions
        out[m] = {"converged": bool(analysis.converged),
                  "figure_of_merit": c["hover"].outputs["figure_of_merit"],
                  "eta": c["cruise"].outputs["eta"],
                  "collective_hover_deg": c["hover"].outputs["collective_deg"],
                  "collective_cruise_deg": c["cruise"].outputs["collective_deg"],
                  "tip_twist_hover_deg": c["hover"].outputs["tip_elastic_twist_deg"],
                  "tip_twist_cruise_deg": c["cruise"].outputs["tip_elastic_twist_deg"],
                  "seconds": time.perf_counter() - t0}
        if m == "section_data":
            out[m]["span"] = {n: span_distribution(problem, model, analysis, n)
                              for n in ("hover", "cruise")}
    return out


def hover_sweep() -> dict:
    doc = read_document(PROBLEM)
    doc["conditions"] = {"hover": doc["conditions"]["hover"]}
    doc["objective"]["weights"] = {"hover": 1.0}
    doc["constraints"]["alpha_075_max_deg"] = {"hover": 10.0}
    doc["constraints"]["tip_mach_max"] = {"hover": 0.75}
    out = {}
    for m in ("thin_airfoil", "section_data"):
        rows = []
        for ct_sigma in SWEEP:
            problem = load_problem(doc, [f"airfoil.model={m}",
                                         f"conditions.hover.ct_sigma={ct_sigma!r}"],
                                   source=str(PROBLEM))
            sol = solve_analysis(problem).conditions["hover"]
            rows.append({"ct_sigma": ct_sigma, "converged": bool(sol.converged),
                         "figure_of_merit": sol.outputs.get("figure_of_merit")
                         if sol.converged else None,
                         "alpha_075_deg": sol.outputs.get("alpha_075_deg")
                         if sol.converged else None})
        out[m] = rows
    return out


def test_points() -> list[dict]:
    rows = []
    with open(HERE / "data" / "xv15_hover_test.csv", encoding="utf-8") as f:
        for row in csv.DictReader(line for line in f if not line.startswith("#")):
            rows.append({"facility": row["facility"], "ct_sigma": float(row["CT"]) / TEST_SOLIDITY,
                         "figure_of_merit": float(row["FM"])})
    return rows


def _plot(data, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    ax = axes[0]
    for m, style in (("thin_airfoil", "--"), ("section_data", "-")):
        rows = [r for r in data["hover_sweep"][m] if r["converged"]]
        ax.plot([r["ct_sigma"] for r in rows], [r["figure_of_merit"] for r in rows], style,
                marker="o", label=f"rotornlp {m}")
    for fac, marker in (("OARF", "s"), ("WADC", "^")):
        pts = [p for p in data["test"] if p["facility"] == fac]
        ax.plot([p["ct_sigma"] for p in pts], [p["figure_of_merit"] for p in pts], marker,
                mfc="none", color="k", label=f"test {fac}")
    ax.set_xlabel("C_T / sigma")
    ax.set_ylabel("F_M")
    ax.set_title("hover, 565 rpm, baseline blade")
    ax.legend(fontsize=8)
    for ax, key, label in ((axes[1], "alpha_deg", "angle of attack (deg)"),
                           (axes[2], "cl_over_cl_max", "c_l / c_l,max(M)")):
        for n in ("hover", "cruise"):
            span = data["baselines"]["section_data"]["span"][n]
            ax.plot([p["r_R"] for p in span], [p[key] for p in span], ".-", label=n)
        ax.set_xlabel("r/R")
        ax.set_ylabel(label)
        ax.legend()
        ax.set_title("section data, baseline")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def render(data) -> str:
    b, paper = data["baselines"], data["paper"]
    hover_condition, cruise_condition = data["conditions"]["hover"], data["conditions"]["cruise"]
    lines = ["# Section aerodynamics (issue 13): thin airfoil vs section data vs C81", "",
             "Regenerate: `python results/make_airfoil_sections.py` (numbers below written from "
             "`airfoil_sections.json`). Baseline design of `problems/xv15.yaml`, Peters–He "
             "inflow, no tip loss.", "",
             f"| model | hover F_M (C_T/sigma {hover_condition['ct_sigma']:g}) | cruise eta | "
             "collective hover / cruise (deg) "
             "| tip elastic twist hover / cruise (deg) |", "|---|---|---|---|---|"]
    for m in MODELS:
        r = b[m]
        lines.append(f"| {m} | {r['figure_of_merit']:.4f} | {r['eta']:.4f} | "
                     f"{r['collective_hover_deg']:.2f} / {r['collective_cruise_deg']:.2f} | "
                     f"{r['tip_twist_hover_deg']:.2f} / {r['tip_twist_cruise_deg']:.2f} |")
    lines.append(f"| paper (its stated model) | {paper['figure_of_merit']} | {paper['eta']} | "
                 "| |")
    lines.append(f"| full-scale test (paper's quote) | {paper['test_figure_of_merit']} | | | |")
    lines += ["", "## Angle of attack and stall margin along the span (section data)", "",
              "| r/R | hover alpha (deg) | hover M | hover c_l/c_l,max | cruise alpha (deg) | "
              "cruise M | cruise c_l/c_l,max |", "|---|---|---|---|---|---|---|"]
    hover, cruise = b["section_data"]["span"]["hover"], b["section_data"]["span"]["cruise"]
    for k in range(0, len(hover), 6):
        h, c = hover[k], cruise[k]
        lines.append(f"| {h['r_R']:.3f} | {h['alpha_deg']:.2f} | {h['mach']:.3f} | "
                     f"{h['cl_over_cl_max']:.3f} | {c['alpha_deg']:.2f} | {c['mach']:.3f} | "
                     f"{c['cl_over_cl_max']:.3f} |")
    peak_h = max(hover, key=lambda p: p["cl_over_cl_max"])
    lines += ["", f"Highest c_l/c_l,max in hover: {peak_h['cl_over_cl_max']:.3f} at r/R "
              f"{peak_h['r_R']:.3f} (alpha {peak_h['alpha_deg']:.2f} deg, M "
              f"{peak_h['mach']:.3f}).", "",
              f"## Hover F_M against C_T/sigma ({hover_condition['rpm']:g} rpm)", "",
              "| C_T/sigma | thin airfoil | section data |", "|---|---|---|"]
    sweep = data["hover_sweep"]
    for t, s in zip(sweep["thin_airfoil"], sweep["section_data"], strict=True):
        def f(r):
            return f"{r['figure_of_merit']:.4f}" if r["converged"] else "not converged"
        lines.append(f"| {t['ct_sigma']:.2f} | {f(t)} | {f(s)} |")
    sd = [r for r in sweep["section_data"] if r["converged"]]
    root = [p for p in hover if p["r_R"] < data["root_r_R"]]
    root_alpha = (min(p["alpha_deg"] for p in root), max(p["alpha_deg"] for p in root))
    root_ratio = min(p["cl_over_cl_max"] for p in root)
    best = max(sd, key=lambda r: r["figure_of_merit"])
    lines += ["", f"Section data: F_M peaks at {best['figure_of_merit']:.4f} at C_T/sigma "
              f"{best['ct_sigma']:.2f} of the sweep; the test points are in the plot "
              "(`airfoil_sections.png`).", "",
              "## Reading these numbers", "",
              "* The section-data model (rotornlp/aero/sections.py; coefficients from "
              "tools/fit_airfoils.py: NeuralFoil with transition forced near the leading edge "
              "for the thinner sections, c_l,max from Abbott & von Doenhoff, the thickest root "
              "sections extrapolated; /work/shared/data/xv15_airfoils.md) lowers the hover F_M by "
              f"{b['thin_airfoil']['figure_of_merit'] - b['section_data']['figure_of_merit']:.4f}"
              " and the cruise eta by "
              f"{b['thin_airfoil']['eta'] - b['section_data']['eta']:.4f}: profile drag rising "
              "with the angle (the root runs at high angles in hover, below), compressibility "
              "drag rise at the cruise tip, and the nose-down c_m0 that turns the elastic twist "
              "of the CUS blade nose-down. Nothing here is tuned to the rotor test.",
              "* The angle of attack saw-tooth along the span is the element-constant built-in "
              "twist of the beam elements (pitch constant within an element, inflow angle "
              "falling with r): with a section that stalls, the stall margin is set at each "
              "element's outboard end.",
              f"* In hover the thick root (r/R < {data['root_r_R']:g}, alpha "
              f"{root_alpha[0]:.1f}-{root_alpha[1]:.1f} deg) sits on the stall plateau "
              f"(c_l/c_l,max >= {root_ratio:.2f}); the model holds c_l there to a large angle "
              "from zero lift before the flat-plate blend (an ASSUMPTION standing in for the "
              "rotational stall delay of a rotating root; an earlier blend gave a second, "
              "stalled trim in the hover sweep).",
              "* c81 differs from section_data by blending the tables' outputs by t/c where "
              "section_data blends the coefficients, and by the tables' Mach spacing in "
              "the cruise-tip drag rise.",
              "* Not modelled: the Reynolds number of the condition (coefficients fitted at "
              f"hover Reynolds numbers; cruise at {cruise_condition['altitude_ft']:,} ft has "
              "about half of them), tip loss "
              "(another branch), three-dimensional stall delay.", ""]
    return "\n".join(lines)


def conditions() -> dict:
    """C_T/sigma, rpm, airspeed and altitude of the conditions (problems/xv15.yaml)."""
    doc = read_document(PROBLEM)
    return {n: {k: doc["conditions"][n][k] for k in ("ct_sigma", "rpm", "airspeed_kt",
                                                      "altitude_ft")}
            for n in ("hover", "cruise")}


def compute(out, quick=False, argv=()) -> None:
    """The three baselines, the hover sweep and the test points -> out/airfoil_sections.json
    and airfoil_sections.png."""
    out = Path(out)
    t0 = time.perf_counter()
    data = {"baselines": baselines(), "hover_sweep": hover_sweep(), "test": test_points(),
            "paper": PAPER, "conditions": conditions(), "root_r_R": ROOT_R_R}
    data["seconds"] = time.perf_counter() - t0
    (out / "airfoil_sections.json").write_text(json.dumps(data, indent=1), encoding="utf-8")
    _plot(data, out / "airfoil_sections.png")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
