"""Layup families (issue 9): SAND optima of the ply angle(s) for every coupling family of the
paper's "Bending-Twist Coupled Box Beam" and "Other Couplings" sections (Tables 3 and 4, the
extension-flap / extension-lag / extension-twist-bending / fully coupled improvements) beside
the extension-twist (CUS) reference of Table 2, and CUS with the ply angle varying per element
and per ply (the paper's conclusion that this buys little).

    python results/make_couplings.py                  # -> results/couplings.{json,md}
    python results/make_couplings.py --stability-only # the stability stages on the stored JSON
    python results/make_couplings.py --stability-only --sweep-only   # only the sweep
    python results/make_couplings.py --no-sweep       # without the ply-angle stability sweep
    python results/make_couplings.py --paper-model --out results/paper_model   # paper's model

Stability stage (the paper: "imposing other constraints including strength and stability
would decrease the improvement attainable"): the post-check of rotornlp.stability
(isolated rotor, collective and cyclic, hover and cruise; whirl flutter) of every
both-conditions optimum, and of the baseline and the uncoupled box; and a ply-angle sweep of
the single-angle families (cus, cas_flap, cas_lag) locating their stable windows.

Every study: problems/xv15.yaml with ``design.study=ply`` (only the family's design angles
free; twist, box and masses at the baseline) and ``constraints.tsai_wu_max=null``, so that,
as in the paper ("angles of attack in hover and forward flight as constraints"), the only
constraints that depend on the design are alpha(0.75R) <= 10 deg (hover) and 6 deg (cruise);
blade mass, autorotational inertia, thin-wall ratios and box-inside-airfoil do not depend on
ply angles and are checked at the start (rotornlp.nlp drops such rows). Bounds +-45 deg on
every angle (xv15.yaml). Start -5 deg for every angle (paper: "Starting from theta = -5
deg", Tables 3 and 4); CUS starts from the 5 deg baseline as Table 2 did. Improvements: of
F_M (hover only), eta (cruise only), or the objective 0.5 F_M + 0.5 eta (both), over the same
quantity of OUR baseline (CUS 5 deg, analysis), as the paper's tables do with theirs.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from rotornlp.analysis import solve_analysis
from rotornlp.nlp import SandProblem

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _paper_model import (  # noqa: E402
    FIXED_BOX_OVERRIDES,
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
COMMON = ["design.study=ply", "constraints.tsai_wu_max=null"]
WEIGHTS = {"hover": ["objective.weights.hover=1.0", "objective.weights.cruise=0.0"],
           "cruise": ["objective.weights.hover=0.0", "objective.weights.cruise=1.0"],
           "both": []}
PAIRS = {"ext_twist": (0, 1), "ext_flap": (0, 2), "ext_lag": (0, 3), "twist_flap": (1, 2),
         "twist_lag": (1, 3), "flap_lag": (2, 3)}

# the paper's numbers: (ply angle(s) deg, F_M, eta, improvement %)
PAPER = {
    ("cus", "hover"): (-10.83, 0.7538, None, 1.60),
    ("cus", "cruise"): (-34.10, None, 0.8710, 6.05),
    ("cus", "both"): (-23.01, 0.7505, 0.8694, 3.63),
    ("cas_flap", "hover"): (-11.41, 0.7524, None, 1.42),
    ("cas_flap", "cruise"): (-15.51, None, 0.8531, 3.87),
    ("cas_flap", "both"): (-14.63, 0.7523, 0.8530, 2.70),
    ("cas_lag", "hover"): (-2.55, 0.7484, None, 0.88),
    ("cas_lag", "cruise"): (17.15, None, 0.8382, 2.06),
    ("cas_lag", "both"): (16.19, 0.7481, 0.8381, 1.47),
    ("ext_flap", "both"): (None, None, None, 1.4),
    ("ext_lag", "both"): (None, None, None, 1.3),
    ("ext_twist_bending", "both"): (None, None, None, 2.7),
    ("fully_coupled", "both"): (None, None, None, 3.6),
    ("cus_element", "both"): (None, None, None, None),
    ("cus_ply", "both"): (None, None, None, None),
}

# extra starting points (ply_angle_deg overrides) of the multi-angle families: the balanced
# walls make theta = 0 a stationary point by symmetry (A' is even in theta), so a single start
# near it cannot tell a local optimum from the best one
EXTRA_STARTS = {
    "ext_flap": ["[-30, -5]", "[-5, -30]", "[-40, -40]"],
    "ext_lag": ["[-30, -5]", "[-5, -30]", "[-40, -40]"],
    "ext_twist_bending": ["[15, -15]", "[-20, -20]"],
    "fully_coupled": ["[15, -5, 0, 0]", "[-20, -20, -20, -20]"],
}

STUDIES = [
    # name, family overrides, weights
    ("cus", ["section.layup.family=cus"], ("hover", "cruise", "both")),
    ("cas_flap", ["section.layup.family=cas_flap", "section.layup.ply_angle_deg=-5.0"],
     ("hover", "cruise", "both")),
    ("cas_lag", ["section.layup.family=cas_lag", "section.layup.ply_angle_deg=-5.0"],
     ("hover", "cruise", "both")),
    ("ext_flap", ["section.layup.family=ext_flap", "section.layup.plies_per_wall=4",
                  "section.layup.ply_angle_deg=-5.0"], ("both",)),
    ("ext_lag", ["section.layup.family=ext_lag", "section.layup.plies_per_wall=4",
                 "section.layup.ply_angle_deg=-5.0"], ("both",)),
    ("ext_twist_bending", ["section.layup.family=ext_twist_bending",
                           "section.layup.ply_angle_deg=-5.0"], ("both",)),
    ("fully_coupled", ["section.layup.family=fully_coupled",
                       "section.layup.ply_angle_deg=-5.0"], ("both",)),
    ("cus_element", ["section.layup.family=cus", "section.layup.vary=element"], ("both",)),
    ("cus_ply", ["section.layup.family=cus", "section.layup.vary=ply",
                 "section.layup.plies_per_wall=4"], ("both",)),
]


def baseline(overrides=()) -> dict:
    problem = load_problem(PROBLEM, overrides=list(overrides))
    res = solve_analysis(problem)
    return {"ply_deg": reference_ply_deg(problem), "objective": res.objective,
            "figure_of_merit": res.conditions["hover"].outputs["figure_of_merit"],
            "eta": res.conditions["cruise"].outputs["eta"],
            "tip_elastic_twist_deg": {n: res.conditions[n].outputs["tip_elastic_twist_deg"]
                                      for n in ("hover", "cruise")}}


def reference_ply_deg(problem) -> float:
    """The CUS ply angle (deg) of the problem's baseline design (problems/xv15.yaml)."""
    from rotornlp.blade import baseline_design

    return float(np.degrees(np.mean(baseline_design(problem).ply_angle)))


def whirl_requirement_kt() -> float:
    """The whirl-flutter speed requirement (kt) of problems/xv15.yaml."""
    return float(load_problem(PROBLEM).whirl_flutter.requirement_kt)


def _angles_deg(value) -> list[float]:
    return np.degrees(np.atleast_1d(np.asarray(value, dtype=float))).tolist()


def study(name: str, family_overrides: list[str], weights: str, base: dict) -> dict:
    overrides = COMMON + family_overrides + WEIGHTS[weights]
    problem = load_problem(PROBLEM, overrides=overrides)
    t0 = time.perf_counter()
    sand = SandProblem(problem)
    w0, start = sand.start_from_analysis()
    res = sand.solve(w0)
    elapsed = time.perf_counter() - t0
    row = {"study": name, "weights": weights, "overrides": overrides,
           "family": problem.layup.family, "vary": problem.layup.vary,
           "plies_per_wall": problem.layup.plies_per_wall,
           "n_design": problem.n_design,
           "start_deg": _angles_deg(problem.layup.angles()),
           "start_objective": start.objective,
           "status": res.status, "return_status": res.return_status,
           "iterations": res.iterations, "seconds": elapsed,
           "objective": res.objective, "kkt_scaled": res.kkt["scaled"],
           "ply_deg": _angles_deg(res.design.ply_angle)}
    props = sand.model.blade.properties(res.design)
    for cond in sand.condition_names:
        o = sand.model.condition_outputs(cond, res.states[cond], res.design, props)
        row[cond] = {k: o[k] for k in ("collective_deg", "alpha_075_deg",
                                       "tip_elastic_twist_deg") if k in o}
        row[cond]["metric"] = o["metric"]
    row["figure_of_merit"] = row["hover"]["metric"]
    row["eta"] = row["cruise"]["metric"]
    # normalized couplings S_ij / sqrt(S_ii S_jj) of the element nearest 0.75R
    element = int(np.argmin(np.abs(problem.element_midpoints / problem.radius - 0.75)))
    s = np.asarray(props.stiffness[element], dtype=float)
    d = np.sqrt(np.diag(s))
    row["couplings_075R"] = {k: float(s[i, j] / (d[i] * d[j])) for k, (i, j) in PAIRS.items()}
    row["active"] = [n for n, c in res.constraints.items() if c["active"]]
    lower, upper = (np.degrees(getattr(problem.design.variable("ply_angle"), k))
                    for k in ("lower", "upper"))
    at_bound = [j for j, a in enumerate(row["ply_deg"])
                if min(a - lower[j], upper[j] - a) < 1e-4]
    if at_bound:
        row["active"].append(f"ply bound (angle {', '.join(map(str, at_bound))})")
    row["constraints"] = res.constraints
    ref = {"hover": base["figure_of_merit"], "cruise": base["eta"],
           "both": base["objective"]}[weights]
    value = {"hover": row["figure_of_merit"], "cruise": row["eta"],
             "both": res.objective}[weights]
    row["improvement_percent"] = 100.0 * (value / ref - 1.0)
    row["improvement_objective_percent"] = 100.0 * (
        (0.5 * row["figure_of_merit"] + 0.5 * row["eta"]) / base["objective"] - 1.0)
    paper = PAPER.get((name, weights))
    if paper:
        row["paper"] = {"ply_deg": paper[0], "figure_of_merit": paper[1], "eta": paper[2],
                        "improvement_percent": paper[3]}
    return row


def stability_of(overrides: list[str], ply_deg) -> dict:
    """Post-check (rotornlp.stability.stability_check) of the design of a study: the
    baseline blade with the study's ply angle(s) (None: the problem file's)."""
    import dataclasses

    from rotornlp.blade import baseline_design
    from rotornlp.stability import stability_check

    problem = load_problem(PROBLEM, overrides=list(overrides))
    design = baseline_design(problem)
    if ply_deg is not None:
        design = dataclasses.replace(design, ply_angle=np.radians(np.asarray(ply_deg)))
    t0 = time.perf_counter()
    check = stability_check(problem, design)
    return {"stable": bool(check["stable"]),
            "max_real_part": {n: float(check[n]["max_real_part"]) for n in ("hover", "cruise")},
            "least_damped": {n: max((m for sys_ in ("collective", "cyclic")
                                     for m in check[n][sys_]), key=lambda m: m["real"])
                             for n in ("hover", "cruise")},
            "flutter_speed_kt": check["whirl_flutter"]["flutter_speed_kt"],
            "seconds": time.perf_counter() - t0}


def add_stability(out: dict) -> None:
    """The stability stage: every both-conditions optimum (first start), the baseline and
    the uncoupled box."""
    out["stability_baseline"] = stability_of(COMMON, None)
    out["stability_uncoupled_0deg"] = stability_of(COMMON + ["section.layup.ply_angle_deg=0.0"],
                                                   None)
    for row in out["studies"]:
        if row["weights"] == "both" and not row.get("extra_start"):
            row["stability"] = stability_of(row["overrides"], row["ply_deg"])
            st = row["stability"]
            print(f"{row['study']:18s} stable {st['stable']} max Re "
                  f"{st['max_real_part']} flutter {st['flutter_speed_kt']}", flush=True)


SWEEP_FAMILIES = ("cus", "cas_flap", "cas_lag")
SWEEP_DEG = np.arange(-45.0, 45.0 + 1e-9, 5.0)


def stability_sweep(out: dict) -> None:
    """Single-angle families: analysis and isolated-rotor post-check (no whirl flutter:
    the rigid-blade whirl model does not see the ply angle) over SWEEP_DEG, both conditions,
    the rest of the blade at the baseline. Locates the stable windows the local stability
    constraint cannot cross and the best stable objective on this grid."""
    import dataclasses

    from rotornlp.blade import baseline_design
    from rotornlp.model import RotorModel
    from rotornlp.stability import stability_check

    sweeps = {}
    for family in SWEEP_FAMILIES:
        problem = load_problem(PROBLEM, overrides=COMMON + [f"section.layup.family={family}"])
        model = RotorModel(problem)
        points = []
        for angle in SWEEP_DEG:
            design = dataclasses.replace(baseline_design(problem),
                                         ply_angle=np.radians(np.array([angle])))
            analysis = solve_analysis(problem, design, model)
            if not analysis.converged:  # no steady state from the rigid guess: a gap
                points.append({"ply_deg": float(angle), "converged": False})
                print(f"sweep {family:9s} {angle:+6.1f} not converged", flush=True)
                continue
            check = stability_check(problem, design, model, analysis, whirl=False)
            points.append({"ply_deg": float(angle), "objective": float(analysis.objective),
                           "max_real_part": {n: float(check[n]["max_real_part"])
                                             for n in ("hover", "cruise")}})
            print(f"sweep {family:9s} {angle:+6.1f} obj {analysis.objective:.5f} max Re "
                  f"{points[-1]['max_real_part']}", flush=True)
        sweeps[family] = points
    out["stability_sweep"] = sweeps


def sweep_markdown(out: dict) -> list[str]:
    sweeps = out.get("stability_sweep")
    if not sweeps:
        return []
    grid = [p["ply_deg"] for p in next(iter(sweeps.values()))]
    lines = ["", "## Stable windows of the single-angle families (ply-angle sweep)", "",
             f"Analysis and isolated-rotor post-check at ply angles {grid[0]:g} to "
             f"{grid[-1]:g} deg in {grid[1] - grid[0]:g}-deg steps (the rest of "
             "the blade at the baseline; whirl flutter not evaluated, see above). Stable: "
             "every real part <= 0 in hover and cruise.", "",
             "| family | stable ply angles (deg) | best stable on the grid: ply (deg), "
             "objective | best on the grid: ply (deg), objective, max Re (1/s) |",
             "|---|---|---|---|"]
    for family, all_points in sweeps.items():
        points = [p for p in all_points if p.get("converged", True)]
        gaps = [p["ply_deg"] for p in all_points if not p.get("converged", True)]
        stable = [p for p in points if max(p["max_real_part"].values()) <= 0.0]
        best = max(points, key=lambda p: p["objective"])
        best_stable = max(stable, key=lambda p: p["objective"]) if stable else None
        angles = ", ".join(f"{p['ply_deg']:g}" for p in stable) or "none"
        lines.append(
            f"| {family} | {angles} | "
            + ("none" if best_stable is None else
               f"{best_stable['ply_deg']:g}, {best_stable['objective']:.5f}")
            + f" | {best['ply_deg']:g}, {best['objective']:.5f}, "
            f"{max(best['max_real_part'].values()):+.4f}"
            + (" (no converged steady state at " + ", ".join(f"{a:g}" for a in gaps)
               + " deg)" if gaps else "") + " |")
    return lines


def stability_markdown(out: dict) -> list[str]:
    if "stability_baseline" not in out:
        return []
    requirement = out["whirl_requirement_kt"]
    base_ply = out["baseline"]["ply_deg"]

    def cells(st):
        least = st["least_damped"]
        speed = st["flutter_speed_kt"]
        return (f"{st['max_real_part']['hover']:+.4f} ({least['hover']['type']}) | "
                f"{st['max_real_part']['cruise']:+.4f} ({least['cruise']['type']}) | "
                f"{'none' if speed is None else f'{speed:.0f}'} | "
                f"{'**yes**' if st['stable'] else 'NO'}")

    lines = ["", "## Stability of the optima (both conditions)", "",
             "Post-check of rotornlp.stability at each optimum (`--stability-only` reruns it "
             "from the stored designs): the largest real part (1/s) of the isolated-rotor "
             "collective and cyclic systems (cyclic in the rotating frame) with the type of "
             f"that mode, and the whirl-flutter speed (requirement {requirement:.0f} kt). "
             f"Stable: every real part <= 0 and whirl flutter above {requirement:.0f} kt. "
             "These optima were found without the "
             "stability constraint, as the paper's coupling studies were (angle-of-attack "
             "constraints only). The whirl-flutter model is a rigid-blade proprotor (the "
             "design's mass and twist, rotornlp.stability.whirl), so the ply angles do not "
             "change its flutter speed.", "",
             "| design | ply angle(s), deg | objective | max Re hover (mode) | max Re cruise "
             "(mode) | whirl flutter (kt) | stable |", "|---|---|---|---|---|---|---|",
             f"| baseline (CUS {base_ply:g} deg) | {base_ply:.2f} | "
             f"{out['baseline']['objective']:.5f} | "
             f"{cells(out['stability_baseline'])} |",
             f"| uncoupled box ({out['uncoupled_0deg']['ply_deg']:g} deg) | "
             f"{out['uncoupled_0deg']['ply_deg']:.2f} | {out['uncoupled_0deg']['objective']:.5f} | "
             f"{cells(out['stability_uncoupled_0deg'])} |"]
    for r in out["studies"]:
        if "stability" in r:
            label = r["study"] + ("" if r["vary"] == "none" else f" (vary {r['vary']})")
            lines.append(f"| {label} | {_angles_text(r['ply_deg'])} | {r['objective']:.5f} | "
                         f"{cells(r['stability'])} |")
    return lines


def _fmt(value, digits=4):
    return "—" if value is None else f"{value:.{digits}f}"


def _angles_text(angles, limit=4):
    if len(angles) == 1:
        return f"{angles[0]:.2f}"
    if len(angles) > limit:
        return f"{len(angles)} angles, {min(angles):.2f} .. {max(angles):.2f}"
    return "[" + ", ".join(f"{a:.2f}" for a in angles) + "]"


def markdown(rows, base, total_seconds, uncoupled, paper_baseline) -> str:
    lines = [
        "# Layup families: optimum ply angle(s) per coupling (paper Tables 2-4, Other "
        "Couplings)",
        "",
        "Generated by `python results/make_couplings.py` "
        f"({total_seconds:.0f} s). SAND (rotornlp.nlp), problems/xv15.yaml with "
        "`design.study=ply constraints.tsai_wu_max=null` plus the family's "
        "`section.layup.*` overrides; the only design-dependent constraints are "
        "alpha(0.75R) <= 10 deg (hover) / 6 deg (cruise), as in the paper. Start -5 deg for "
        "every angle (CUS: the 5 deg baseline). Improvement: of F_M (hover only), eta "
        "(cruise only) or 0.5 F_M + 0.5 eta (both) over our baseline (CUS 5 deg: F_M "
        f"{base['figure_of_merit']:.4f}, eta {base['eta']:.4f}, objective "
        f"{base['objective']:.5f}); the paper's over its own baseline "
        f"({paper_baseline['figure_of_merit']} / {paper_baseline['eta']}).",
        "",
        "| family | weights | ply angle(s), deg | F_M | eta | improvement % | paper: ply, "
        "F_M, eta, improvement % | tip elastic twist hover / cruise, deg | Ipopt | iters | "
        "KKT stationarity / feasibility / complementarity | active |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = r.get("paper") or {}
        paper = ", ".join([
            "—" if p.get("ply_deg") is None else f"{p['ply_deg']:.2f}",
            _fmt(p.get("figure_of_merit")), _fmt(p.get("eta")),
            "—" if p.get("improvement_percent") is None else f"{p['improvement_percent']:+.2f}"])
        k = r["kkt_scaled"]
        kkt = (f"{k['stationarity']:.1e} / {k['primal_infeasibility']:.1e} / "
               f"{k['complementarity']:.1e}")
        label = r["study"] + ("" if r["vary"] == "none" else f" (vary {r['vary']})")
        if r.get("extra_start"):
            label += f", start {_angles_text(r['start_deg'])}"
        lines.append(
            f"| {label} | {r['weights']} | {_angles_text(r['ply_deg'])} | "
            f"{r['figure_of_merit']:.4f} | {r['eta']:.4f} | {r['improvement_percent']:+.2f} | "
            f"{paper} | {r['hover']['tip_elastic_twist_deg']:+.2f} / "
            f"{r['cruise']['tip_elastic_twist_deg']:+.2f} | {r['status']} | {r['iterations']} | "
            f"{kkt} | {', '.join(r['active']) or 'none'} |")
    gain = 100.0 * (uncoupled["objective"] / base["objective"] - 1.0)
    lines += ["", "Reference: the uncoupled box (every ply 0 deg, analysis) has F_M "
              f"{uncoupled['figure_of_merit']:.4f}, eta {uncoupled['eta']:.4f}, objective "
              f"{uncoupled['objective']:.5f} ({gain:+.2f} % over the CUS 5 deg baseline): "
              "improvements above this come from the coupling itself."]
    lines += ["", "Normalized couplings S_ij / sqrt(S_ii S_jj) at the optimum, element nearest "
              "0.75R (order extension, twist, flap, lag):", "",
              "| family | weights | " + " | ".join(PAIRS) + " |",
              "|---|---|" + "---|" * len(PAIRS)]
    for r in rows:
        if r.get("extra_start"):
            continue
        c = r["couplings_075R"]
        lines.append(f"| {r['study']} | {r['weights']} | "
                     + " | ".join(f"{c[k]:+.3f}" for k in PAIRS) + " |")
    return "\n".join(lines) + "\n"


INPUTS = ("couplings.json", "paper_values.json")
OUTPUT = "couplings.md"


def render(data: dict) -> str:
    """couplings.md from couplings.json and paper_values.json (nothing solved)."""
    paper, data = data["paper_values.json"], data["couplings.json"]
    return (markdown(data["studies"], data["baseline"], data["total_seconds"],
                     data["uncoupled_0deg"], paper["baseline"])
            + "\n".join(stability_markdown(data) + sweep_markdown(data)) + "\n")


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """The family optima and their post-checks into out/couplings.json; ``--stability-only``
    redoes the post-checks (``--sweep-only``: only the ply sweep) on the stored JSON;
    ``--no-sweep`` leaves the ply-angle stability sweep out; ``--paper-model``: with
    results/_paper_model.py's overrides (give ``--out results/paper_model``)."""
    paper_model, argv = split_paper_model(argv)
    MODEL_OVERRIDES[:] = PAPER_MODEL_OVERRIDES if paper_model else FIXED_BOX_OVERRIDES
    out_json = Path(out) / "couplings.json"
    if "--stability-only" in argv:
        data = json.loads(out_json.read_text())
        if "--sweep-only" not in argv:
            add_stability(data)
        stability_sweep(data)
        out_json.write_text(json.dumps(data, indent=2, default=float) + "\n")
        return
    t0 = time.perf_counter()
    base = baseline()
    # the uncoupled box: every ply at 0 deg (CUS 0 deg), analysis
    uncoupled = baseline(["section.layup.ply_angle_deg=0.0"])
    rows = []

    def run(name, overrides, weights, extra):
        row = study(name, overrides, weights, base)
        row["extra_start"] = extra
        rows.append(row)
        print(f"{name:18s} {weights:6s} {row['status']:8s} ply {row['ply_deg']} "
              f"obj {row['objective']:.5f} {row['improvement_percent']:+.2f}% "
              f"{row['seconds']:.1f}s active {row['active']}", flush=True)

    for name, overrides, weight_sets in STUDIES:
        for weights in weight_sets:
            run(name, overrides, weights, False)
        for start in EXTRA_STARTS.get(name, []):
            run(name, overrides + [f"section.layup.ply_angle_deg={start}"], "both", True)
    total = time.perf_counter() - t0
    data = {"baseline": base, "uncoupled_0deg": uncoupled, "total_seconds": total,
            "whirl_requirement_kt": whirl_requirement_kt(), "studies": rows}
    data["model"] = model_record(paper_model, MODEL_OVERRIDES)
    add_stability(data)
    out_json.write_text(json.dumps(data, indent=2, default=float) + "\n")  # kept if the
    if "--no-sweep" not in argv:  # sweep fails
        stability_sweep(data)
    out_json.write_text(json.dumps(data, indent=2, default=float) + "\n")
    print(f"total {total:.0f} s")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
