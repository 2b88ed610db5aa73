"""The XV-15 baseline, the ply-angle sweep (paper Fig. 7) and the SAND studies (paper Table 2,
the ply + twist starts S1/S2, all 73 variables): see results/README.md.

    python results/make_results.py            # baseline, ply sweep, SAND studies (~10 min)
    python results/make_results.py --quick --out DIR   # baseline, ply sweep, ply-only study
    python results/make_results.py --render   # baseline.md from the stored JSON
    python results/make_results.py --paper-model --out results/paper_model   # the paper's model

Compute writes ``baseline.json`` (the analysis of the baseline: both conditions, the Newton
convergence, the inflow-state convergence of F_M), ``ply_sweep.json`` / ``ply_sweep.png`` and
``sand_studies.json`` (``improvement_vs_baseline_percent`` compares each optimum with the XV-15
baseline design's value of the same objective, ``xv15_baseline_objective``). Render writes
``baseline.md`` from baseline.json, ply_sweep.json, sand_studies.json and paper_values.json.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from rotornlp.aero.atmosphere import FT, KT
from rotornlp.analysis import solve_analysis
from rotornlp.model import GAUSS_POINTS
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem
from rotornlp.stability.constraint import enforced, rows_needed

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _paper_model import (  # noqa: E402
    FIXED_BOX_OVERRIDES,
    PAPER_MODEL_OVERRIDES,
    model_record,
    split_paper_model,
)

HERE = Path(__file__).resolve().parent
PROBLEM = str(HERE.parent / "problems" / "xv15.yaml")
INPUTS = ("baseline.json", "ply_sweep.json", "sand_studies.json", "paper_values.json")
OUTPUT = "baseline.md"
WRITES = ("baseline.json", "ply_sweep.json", "sand_studies.json")  # its compute's JSON
QUICK = True  # compute(quick=True): baseline, ply sweep, the ply-only SAND study
INFLOW_STATES = (8, 12, 16, 20)
MODEL_OVERRIDES: list[str] = []  # compute(argv=["--paper-model"]): PAPER_MODEL_OVERRIDES
STUDIES = {
    "ply_both": ["design.study=ply"],
    "ply_hover": ["design.study=ply", "objective.weights.hover=1.0",
                  "objective.weights.cruise=0.0"],
    "ply_cruise": ["design.study=ply", "objective.weights.hover=0.0",
                   "objective.weights.cruise=1.0"],
    "ply_twist_S1": ["design.study=ply_twist"],
    "all_73": ["design.study=all"],
}


# --- compute ---------------------------------------------------------------------------------
def _condition_record(problem, solution) -> dict:
    cond = problem.condition(solution.name)
    out = solution.outputs
    keys = ("figure_of_merit", "eta", "metric", "collective_deg", "alpha_075_deg",
            "tip_elastic_twist_deg", "thrust_N", "power_W", "CT", "CP", "CT_sigma")
    return {"ct_sigma_target": cond.ct_sigma, "rpm": cond.rpm,
            "airspeed_kt": cond.airspeed / KT, "altitude_ft": cond.altitude / FT,
            "converged": solution.converged, "newton_iterations": solution.iterations,
            "residual_norm_scaled": solution.residual_norm,
            "thrust_relative_error": abs(out["CT_sigma"] / cond.ct_sigma - 1.0),
            **{k: out[k] for k in keys if k in out}}


def baseline() -> dict:
    """The baseline analysis (both conditions) and F_M against the number of inflow states."""
    problem = load_problem(PROBLEM, MODEL_OVERRIDES)
    t0 = time.perf_counter()
    res = solve_analysis(problem)
    seconds = time.perf_counter() - t0
    convergence = []
    for states in INFLOW_STATES:
        r = solve_analysis(load_problem(PROBLEM, overrides=[*MODEL_OVERRIDES,
                                                              f"inflow.radial_states={states}"]))
        convergence.append({"radial_states": states, "converged": r.converged,
                            "figure_of_merit": r.conditions["hover"].outputs["figure_of_merit"]})
    return {"objective": res.objective, "converged": res.converged, "analysis_seconds": seconds,
            "ply_deg": float(np.degrees(np.mean(res.design.ply_angle))),
            "radial_states": problem.inflow.radial_states, "gauss_points": GAUSS_POINTS,
            "solidity": problem.solidity, "cd0": problem.airfoil.cd0,
            "thin_wall_ratio_max": problem.constraints.thin_wall_ratio_max,
            "beta_14": np.asarray(res.blade["beta_14"], dtype=float).tolist(),
            "conditions": {name: _condition_record(problem, c)
                           for name, c in res.conditions.items()},
            "inflow_convergence": convergence}


def baseline_torsion_frequency() -> dict:
    """The first-torsion frequency estimate (per rev, rotornlp.guards, the row of
    constraints.torsion_frequency_min_per_rev) of the baseline design in each condition, from
    the SAND constraint rows at the converged baseline analysis."""
    problem = load_problem(PROBLEM, overrides=[*MODEL_OVERRIDES, "design.study=ply"])
    sand = SandProblem(problem)
    w0, _ = sand.start_from_analysis()
    g = np.asarray(sand.functions(w0)[1], dtype=float).ravel()
    out, i = {}, 0
    for block in sand.blocks:
        n = len(block.lower)
        if block.name.startswith("torsion_frequency_"):
            out[block.name.removeprefix("torsion_frequency_")] = float(np.sqrt(g[i]))
        i += n
    return {"per_rev": out, "minimum_per_rev": {
        k: float(v) for k, v in problem.constraints.torsion_frequency_min.items()}}


def ply_sweep(angles) -> list[dict]:
    out = []
    for ply in angles:
        q = load_problem(PROBLEM, overrides=[*MODEL_OVERRIDES,
                                            f"section.layup.ply_angle_deg={float(ply)!r}"])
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


def plot_ply_sweep(sweep: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in sweep if r["converged"]]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for axis, x, label in ((ax[0], "ply_deg", "ply angle (deg)"),
                           (ax[1], "beta_14", "beta_14 = S14/sqrt(S11 S44)")):
        axis.plot([r[x] for r in ok], [r["F_M"] for r in ok], "-o", label="F_M hover")
        axis.plot([r[x] for r in ok], [r["eta"] for r in ok], "-s", label="eta cruise")
        axis.set_xlabel(label)
        axis.legend()
        axis.grid(alpha=0.3)
    fig.suptitle("Fixed built-in twist, no constraints (paper Fig. 7)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def stability_record(sand, res, enforce: bool = False):
    """The stability post-check of an optimum (rotornlp.stability.constraint.post_check):
    stable, the largest real part of each condition (with the problem's structural damping
    and without it), the rigid-blade whirl-flutter speed and its requirement. With
    ``enforce`` (constraints.stability.enforce of the problem file, as the command line
    does) an unstable optimum is re-solved with the sequential stability constraint.
    Returns (the optimum to report, the record, the constraint's status or None)."""
    from rotornlp.stability.constraint import post_check

    res, info = post_check(sand, res, enforce=enforce)
    check = info["stability"]
    out = {"stable": info["stable"], "seconds": info["seconds"], "imposed": bool(enforce)}
    for name in sand.condition_names:
        out[name] = {"max_real_part": check[name]["max_real_part"]}
        bare = check[name].get("without_structural_damping") or {}
        if "max_real_part" in bare:
            out[name]["max_real_part_undamped"] = bare["max_real_part"]
    whirl = check.get("whirl_flutter") or {}
    out["whirl_flutter_kt"] = whirl.get("flutter_speed_kt")
    out["whirl_requirement_kt"] = whirl.get("requirement_kt")
    block = info.get("stability_constraint")
    if block is not None:
        out["constraint"] = {"status": block["status"], "reason": block["reason"],
                             "nlp_solves": block["nlp_solves"],
                             "unconstrained_objective": block["unconstrained"]["objective"],
                             "unconstrained_max_real_part":
                                 block["unconstrained"]["max_real_part"]}
    return res, out, (block or {}).get("status")


def sand_study(overrides) -> dict:
    """One SAND optimum from the baseline analysis, with its stability post-check. A study
    with the box fixed (not ``design.study=all``) gets results/_paper_model.py
    FIXED_BOX_OVERRIDES (none now); the overrides are in the row."""
    if not MODEL_OVERRIDES and "design.study=all" not in overrides:
        overrides = [*FIXED_BOX_OVERRIDES, *overrides]
    problem = load_problem(PROBLEM, overrides=[*MODEL_OVERRIDES, *overrides])
    enforce = enforced(problem)  # the problem file's constraints.stability.enforce
    t0 = time.perf_counter()
    sand = SandProblem(problem, linear_design_rows=rows_needed(problem) if enforce else 0)
    w0, base = sand.start_from_analysis()
    res = sand.solve(w0)
    stability, status = None, res.status
    if res.success:
        res, stability, constraint_status = stability_record(sand, res, enforce)
        if constraint_status == "not_converged":
            status = "not_converged"  # never 'optimal' (issue 14)
        elif not stability["stable"]:
            status = "unstable"
    elapsed = time.perf_counter() - t0
    row = {"overrides": overrides, "status": status, "objective": res.objective,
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
        row["stability"] = stability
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


def sand_studies(metrics: dict, quick: bool = False, only=None, stored=None) -> dict:
    """The SAND studies (quick: the ply-only one), each against the XV-15 baseline; ``only``:
    these studies, the others taken from ``stored`` (a sand_studies.json)."""
    names = ["ply_both"] if quick else [*STUDIES, "ply_twist_S2", "all_73_S2"]
    rows = {}
    for name in names:
        if only is not None and name not in only:
            rows[name] = stored[name]
        elif name in STUDIES:
            rows[name] = sand_study(STUDIES[name])
        else:  # S2: the baseline with the optimum ply angle of the combined ply study
            s2 = [f"section.layup.ply_angle_deg={rows['ply_both']['ply_deg']!r}"]
            study = "design.study=ply_twist" if name == "ply_twist_S2" else "design.study=all"
            rows[name] = sand_study([study] + s2)
    for r in rows.values():
        r["xv15_baseline_objective"] = weighted_objective(r["weights"], metrics)
        r["improvement_vs_baseline_percent"] = improvement_percent(
            r["objective"], r["xv15_baseline_objective"])
    return rows


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """baseline.json, ply_sweep.json/.png, sand_studies.json (quick: ply-only study);
    argv ``--paper-model``: with PAPER_MODEL_OVERRIDES (give ``--out results/paper_model``);
    ``--only a,b``: only the SAND studies a, b again (the rest, the baseline and the sweep
    from the stored JSON of ``out``)."""
    paper_model, argv = split_paper_model(argv)
    only = argv[argv.index("--only") + 1].split(",") if "--only" in argv else None
    MODEL_OVERRIDES[:] = PAPER_MODEL_OVERRIDES if paper_model else []
    out = Path(out)
    model = model_record(paper_model)
    stored = None
    if only is not None:
        b = json.loads((out / "baseline.json").read_text())
        stored = json.loads((out / "sand_studies.json").read_text())
    else:
        b = {**baseline(), "model": model}
        if not paper_model:
            b["torsion_frequency"] = baseline_torsion_frequency()
        (out / "baseline.json").write_text(json.dumps(b, indent=1) + "\n")
        sweep = ply_sweep(np.arange(-40.0, 20.01, 5.0))
        (out / "ply_sweep.json").write_text(json.dumps(sweep, indent=2))
        plot_ply_sweep(sweep, out / "ply_sweep.png")
    metrics = {name: c["metric"] for name, c in b["conditions"].items()}
    rows = sand_studies(metrics, quick, only, stored)
    for r in rows.values():
        r["model"] = model
    (out / "sand_studies.json").write_text(json.dumps(rows, indent=2))
    for name, r in rows.items():
        print(name, r["status"], f"{r['objective']:.5f}", f"ply {r['ply_deg']:.2f}",
              f"{r['seconds']:.1f}s", r.get("active"), r.get("stability"))


# --- render ----------------------------------------------------------------------------------
def _where(name: str, c: dict) -> str:
    return (f"{name}, C_T/sigma {c['ct_sigma_target']:.3g}, {c['rpm']:g} rpm, "
            f"{c['airspeed_kt']:.0f} kt, {c['altitude_ft']:,.0f} ft")


def baseline_table(b: dict, paper: dict) -> str:
    """The baseline beside the paper (Table 2 baseline row and its elastic twists)."""
    h, c = b["conditions"]["hover"], b["conditions"]["cruise"]
    pb = paper["baseline"]
    rows = [
        (f"figure of merit F_M ({_where('hover', h)})", pb["figure_of_merit"],
         h["figure_of_merit"]),
        (f"axial efficiency eta ({_where('cruise', c)})", pb["eta"], c["eta"]),
        ("objective 0.5 F_M + 0.5 eta", 0.5 * (pb["figure_of_merit"] + pb["eta"]),
         b["objective"]),
        ("tip elastic twist, hover (deg)", pb["tip_elastic_twist_hover_deg"],
         h["tip_elastic_twist_deg"]),
        ("tip elastic twist, cruise (deg)", pb["tip_elastic_twist_cruise_deg"],
         c["tip_elastic_twist_deg"]),
    ] + [(f"{label}, {name} ({unit})", None, cond[key] * scale)
         for label, key, unit, scale in (("collective at 0.75R", "collective_deg", "deg", 1.0),
                                         ("alpha at 0.75R", "alpha_075_deg", "deg", 1.0),
                                         ("thrust", "thrust_N", "N", 1.0),
                                         ("power", "power_W", "kW", 1e-3))
         for name, cond in (("hover", h), ("cruise", c))]
    lines = ["| quantity | paper | rotornlp |", "|---|---|---|"]
    for label, ref, ours in rows:
        value = f"{ours:.1f}" if abs(ours) >= 100 else f"{ours:.4f}"
        lines.append(f"| {label} | {'—' if ref is None else f'{ref:.4g}'} | {value} |")
    return "\n".join(lines)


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


def ideal_bound(b: dict) -> dict:
    """Hover with uniform inflow and a uniform-chord blade: C_P,i = C_T^1.5 / sqrt(2),
    C_P,0 = sigma c_d0 / 8, F_M <= C_P,i / (C_P,i + C_P,0); kappa = (C_P - C_P,0) / C_P,i."""
    h = b["conditions"]["hover"]
    ct = h["ct_sigma_target"] * b["solidity"]
    induced = ct**1.5 / math.sqrt(2.0)
    profile = b["solidity"] * b["cd0"] / 8.0
    return {"CT": ct, "induced": induced, "profile": profile,
            "fm_bound": induced / (induced + profile),
            "kappa": (h["CP"] - profile) / induced}


def _convergence_text(b: dict) -> str:
    rows = b["inflow_convergence"]
    values = " / ".join(f"{r['figure_of_merit']:.4f}" for r in rows)
    states = " / ".join(str(r["radial_states"]) for r in rows)
    return f"F_M {values} with {states} states"


def _why_higher(b: dict, paper: dict) -> list[str]:
    h = b["conditions"]["hover"]
    bound = ideal_bound(b)
    fm_paper = paper["baseline"]["figure_of_merit"]
    extra = 100.0 * ((bound["induced"] / fm_paper) / (bound["induced"] + bound["profile"]) - 1)
    beta = b["beta_14"]
    beta_text = (f"beta_14 = {np.mean(beta):.3f} for every element" if np.ptp(beta) < 5e-4
                 else f"beta_14 from {min(beta):.3f} to {max(beta):.3f} along the span")
    return [
        "## Why F_M and eta are higher than the paper's", "",
        "The data file warns that a blade-element/momentum estimate with this aerodynamic "
        "model gives a\nhigher F_M and eta than the paper reports; rotornlp does too, and the "
        "numbers say why:", "",
        f"* Ideal bound. With C_T = {bound['CT']:.5f}, the ideal induced power coefficient is\n"
        f"  C_T^1.5/sqrt(2) = {bound['induced']:.2e} and the profile power of a uniform-chord "
        f"blade with c_d0 = {b['cd0']:g}\n  is sigma c_d0/8 = {bound['profile']:.1e}, so even "
        f"with uniform inflow F_M <= {bound['fm_bound']:.3f}. rotornlp's "
        f"{h['figure_of_merit']:.4f} means\n  an induced-power factor of about "
        f"{bound['kappa']:.2f}: the Peters–He inflow ({b['radial_states']} radial states) of "
        f"this\n  highly twisted blade is close to uniform. The paper's {fm_paper} needs about "
        f"{extra:.0f}% more power\n  than that bound — more than thin-airfoil theory with a "
        f"constant c_d0 = {b['cd0']:g} can produce\n  unless the paper's model carried extra "
        "losses (tip loss, a drag rise with angle of attack\n  or Mach number, fewer inflow "
        "states, or a different profile-power integration) that the\n  paper does not state. "
        "We do not add such terms: the paper's Table 1 values are data.",
        "* The independent annular BEMT written in `tests/test_rotor.py` agrees with rotornlp "
        "for a\n  rigid blade (hover thrust and power, to the tolerances asserted there), so "
        "the high F_M is a\n  property of the model, not of the implementation.",
        "* Elastic twist: the baseline box (the paper's is not published; ours is documented "
        "as an\n  assumption in `problems/xv15.yaml`) is softer in torsion than the paper's, so "
        f"the {b['ply_deg']:g} deg CUS\n  coupling twists the tip {h['tip_elastic_twist_deg']:.2f}"
        f" deg nose-up in hover (paper {paper['baseline']['tip_elastic_twist_hover_deg']}). "
        "The sign and the hover > cruise\n  ordering agree with the paper. "
        f"{beta_text} at {b['ply_deg']:g} deg: a CUS box at a\n  given angle has nearly the "
        "same beta_14 whatever its size, so matching the paper's twist\n  would mean a "
        "stiffer-in-torsion baseline (thicker walls are limited by the "
        f"{b['thin_wall_ratio_max']:g}\n  thin-wall ratio).", ""]


def _model_note(b: dict) -> list[str]:
    """Which model the page shows (the ``model`` block of baseline.json)."""
    if (b.get("model") or {}).get("name") != "new_default":
        return ["Model: the paper's (thin airfoil, one c_d0, no tip loss; the JSON of "
                "before issue 13).", ""]
    return ["Model: the new default of problems/xv15.yaml (section-data airfoils with stall "
            "and drag rise, Prandtl tip loss, the rebuilt box). The ideal-bound argument of "
            "\"Why F_M and eta are higher\" below uses the constant c_d0 of the paper's "
            "model; the same page with the paper's model is rendered from "
            "results/paper_model/ (`paper_comparison.md` has both), the test comparison is "
            "`hover_sweep.md`.", ""]


def render(data: dict) -> str:
    """baseline.md from baseline.json, ply_sweep.json, sand_studies.json, paper_values.json."""
    b, sweep = data["baseline.json"], data["ply_sweep.json"]
    studies, paper = data["sand_studies.json"], data["paper_values.json"]
    conds = b["conditions"].values()
    newton = sorted({c["newton_iterations"] for c in conds})
    residual = max(c["residual_norm_scaled"] for c in conds)
    thrust = max(c["thrust_relative_error"] for c in conds)
    t2 = paper["table_2"]
    lines = [
        "# XV-15 baseline: rotornlp beside the paper", "",
        *_model_note(b),
        "Regenerate: `python results/make_results.py` (writes `baseline.json`, this page from "
        "it with\n`--render`; the plots of a single run come from\n"
        "`python -m rotornlp.solve problems/xv15.yaml --analysis --out out/baseline`).", "",
        f"Both conditions converge in {' / '.join(map(str, newton))} Newton iterations each "
        f"(scaled residual {residual:.0e}, thrust\ntarget met to {thrust:.0e} relative), "
        f"{b['analysis_seconds']:.1f} s for both in the run that wrote `baseline.json` "
        "(timings:\n`python -m rotornlp.bench analysis`). Inflow: "
        f"{b['radial_states']} Peters–He radial states with {b['gauss_points']} Gauss points\n"
        f"per element (converged: {_convergence_text(b)}).", "",
        baseline_table(b, paper), "",
        *_why_higher(b, paper),
        "## Ply-angle sweep (paper Fig. 7), fixed built-in twist, no constraints", "",
        "`results/ply_sweep.png`, data in `results/ply_sweep.json`:", "",
        ply_sweep_table(sweep), "",
        "Like the paper, the cruise efficiency wants a more negative ply angle (nose-down "
        "elastic\ntwist) than hover does, and both are very sensitive to it. "
        + (f"Our optima lie closer to zero\n(hover {studies['ply_hover']['ply_deg']:+.1f} deg, "
           f"cruise {studies['ply_cruise']['ply_deg']:+.1f} deg as SAND optima; paper "
           f"{t2['hover']['ply_deg']:.1f} and {t2['cruise']['ply_deg']:.1f}) because the same "
           "ply angle twists\nour softer box two to three times as much, and because our "
           "baseline is nearly ideal in hover."
           if "ply_hover" in studies and "ply_cruise" in studies else
           "(The hover-only and cruise-only SAND optima are not in this sand_studies.json: "
           "a quick run.)"), ""]
    return "\n".join(lines)


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
