"""What keeping the 360 kt whirl-flutter requirement costs (issue 18): the tailored optima that
lose it with elastic blades (results/whirl_elastic.md) re-solved with the elastic whirl rows
of the stability constraint. Run from the repository root,

    nice /work/venv/bin/python results/make_whirl_constraint.py [--only a,b|--collect|--cross-check]
    python results/make_whirl_constraint.py --render   # whirl_constraint.md from the JSON

Each case is the command line's own path,
``python -m rotornlp.solve problems/xv15.yaml --set <the study's overrides> --set
whirl_flutter.elastic_constraint=true``: the SAND optimum, then the sequential linearized
stability constraint with the coupled elastic-blade / wing modes at the sweep grid's
airspeeds up to 360 kt among its rows (rotornlp.stability.whirl_constraint), and the full
elastic airspeed sweep of the result as its verdict. The unconstrained optimum is the first
SAND solve of the same run.

Cross-check of the one-variable case (hover-only ply), independent of the gradients and the
linearization: the largest real part of the coupled modes over the rows' airspeeds against
the ply angle,
its root at the rows' level found by Brent's method on re-analysed designs, and the figure of
merit there -- the constrained optimum of a one-variable problem whose objective rises toward
the unconstrained optimum is that boundary point.

Writes results/whirl_constraint.json (after every case) and results/whirl_constraint.md. Two
processes share the cases with ``--only``, then ``--collect`` and ``--cross-check``:

    nice python results/make_whirl_constraint.py --only "ply,cas_flap,ext_twist" &
    nice python results/make_whirl_constraint.py --only "fully,ext_flap,cas_lag"; wait
    python results/make_whirl_constraint.py --collect
    python results/make_whirl_constraint.py --cross-check
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROBLEM = ROOT / "problems" / "xv15.yaml"
RUNS = ROOT / "out" / "whirl_constraint"
INPUTS = ["whirl_constraint.json"]
OUTPUT = "whirl_constraint.md"
CONSTRAINT = "whirl_flutter.elastic_constraint=true"


def cases() -> list[tuple[str, str, list[str]]]:
    """(label, label in whirl_elastic.json, overrides) of every optimum there whose elastic
    stability boundary (any mode) is below the requirement: the SAND optima of
    sand_studies.json and the layup-family optima (couplings.json, both conditions, first
    start), the hover-only ply optimum first (the cross-check's case)."""
    rows = json.loads((HERE / "whirl_elastic.json").read_text())["designs"]
    sand = json.loads((HERE / "sand_studies.json").read_text())
    couplings = {s["study"]: s for s in reversed(
        json.loads((HERE / "couplings.json").read_text())["studies"]) if s["weights"] == "both"}
    out = []
    for row in rows:
        speed = row.get("elastic_boundary_kt")
        if speed is None or speed >= row["requirement_kt"]:
            continue
        group, _, name = row["label"].partition(" ")
        if group == "sand":
            out.append((f"{name.replace('ply_', 'ply, ')} only" if name in (
                "ply_hover", "ply_cruise") else name, row["label"], sand[name]["overrides"]))
        elif group == "couplings":
            out.append((f"{name}, both conditions", row["label"], couplings[name]["overrides"]))
    return sorted(out, key=lambda case: case[1] != "sand ply_hover")


def elastic_reference(label: str) -> dict:
    """The unconstrained optimum's elastic whirl result from results/whirl_elastic.json."""
    rows = json.loads((HERE / "whirl_elastic.json").read_text())["designs"]
    row = next(r for r in rows if r["label"] == label)
    out = {k: row.get(k) for k in ("elastic_boundary_kt", "elastic_boundary_mode",
                                   "elastic_whirl_kt", "elastic_whirl_mode",
                                   "elastic_trim_limit_kt", "rigid_flutter_kt")}
    out["first_kt"] = row["elastic_sweep"][0]["airspeed_kt"] if row.get("elastic_sweep") \
        else None
    return out


def _angles(value) -> list[float]:
    """Ply angles (deg) as a list (one angle is a number in result.json)."""
    return [float(v) for v in np.atleast_1d(value)]


def run_case(label, reference, overrides) -> dict:
    out = RUNS / label.split(",")[0].replace(" ", "_")
    command = [sys.executable, "-m", "rotornlp.solve", str(PROBLEM), "--quiet", "--out",
               str(out)] + [a for o in overrides + [CONSTRAINT] for a in ("--set", o)]
    t0 = time.perf_counter()
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    row = {"label": label, "overrides": overrides + [CONSTRAINT], "exit_status": done.returncode,
           "seconds": seconds, "unconstrained_elastic": elastic_reference(reference)}
    out.mkdir(parents=True, exist_ok=True)
    (out / "row.json").write_text(json.dumps(row, indent=1))  # for --collect
    if not (out / "result.json").exists():
        row["note"] = done.stderr.strip().splitlines()[-1] if done.stderr else "no result"
        return row
    return collect(row, out)


def collect(row: dict, out: Path) -> dict:
    """The numbers of a case from its run's result.json (``--collect``: again, without
    re-running)."""
    r = json.loads((out / "result.json").read_text())
    block = r.get("stability_constraint") or {}
    unc = block.get("unconstrained", {})
    stability = r["stability"]
    sweep = stability.get("whirl_flutter_elastic", {})
    row.update({
        "status": r["status"],
        "constraint_status": block.get("status"), "reason": block.get("reason"),
        "nlp_solves": block.get("nlp_solves", 0),
        "target_real_part": block.get("target_real_part"),
        "unconstrained": {"objective": unc.get("objective", r["objective"]),
                          "max_real_part": unc.get("max_real_part"),
                          "ply_deg": _angles((unc.get("design") or r["design"])["ply_angle_deg"])},
        "constrained": {
            "objective": r["objective"], "ply_deg": _angles(r["design"]["ply_angle_deg"]),
            "at_requirement": stability.get("whirl_elastic"),
            "sweep": {**{k: sweep.get(k) for k in ("flutter_speed_kt", "critical_mode",
                                                    "whirl_flutter_speed_kt", "trim_limit_kt",
                                                    "stable")},
                      "first_kt": sweep["sweep"][0]["airspeed_kt"] if sweep.get("sweep")
                      else None},
            "isolated_max_real_part": max(stability[n]["max_real_part"]
                                          for n in r["conditions"]),
            "kkt_scaled": r["kkt"]["scaled"],
            "one_equilibrium": (r.get("equilibrium") or {}).get("unique")},
    })
    best = block.get("best_reached") or {}
    row["best_reached"] = {"objective": best.get("objective"),
                           "max_real_part": best.get("max_real_part"),
                           "ply_deg": _angles((best.get("design") or r["design"])["ply_angle_deg"])}

    def cost(objective):
        return 100 * (row["unconstrained"]["objective"] - objective) / \
            row["unconstrained"]["objective"]

    # a cost only for a certified constrained optimum; otherwise that of the last iterate
    row["cost_percent"] = cost(r["objective"]) if row["constraint_status"] == "optimal" \
        else None
    row["best_reached"]["cost_percent"] = cost(best["objective"]) if best else None
    return row


def cross_check(row: dict) -> dict:
    """Brent's method on the ply angle for the largest real part of the coupled modes at the
    requirement airspeed = the rows' level (module docstring), from re-analysed designs."""
    from scipy.optimize import brentq

    from rotornlp.analysis import solve_analysis
    from rotornlp.blade import baseline_design, design_with_free
    from rotornlp.model import RotorModel
    from rotornlp.problem import load_problem
    from rotornlp.stability.whirl_constraint import ElasticWhirlRows

    problem = load_problem(PROBLEM, overrides=row["overrides"])
    model = RotorModel(problem)
    base = baseline_design(problem)
    rows = ElasticWhirlRows(problem, model, base)
    level = row["target_real_part"]
    evaluations = []

    def analysed(ply_deg):
        design = design_with_free(problem, base, np.array([np.radians(ply_deg)]))
        return design, solve_analysis(problem, design, model)

    def excess(ply_deg):
        design, analysis = analysed(ply_deg)
        check = rows.evaluate(design, analysis)[1]
        evaluations.append({"ply_deg": float(ply_deg), "max_real_part": check["max_real_part"],
                            "mode": check["critical_mode"]})
        print(f"  cross-check: ply {ply_deg:.5f} deg, max Re {check['max_real_part']:+.6f}",
              flush=True)
        return check["max_real_part"] - level

    high = float(row["unconstrained"]["ply_deg"][0])
    low = float(row["constrained"]["ply_deg"][0]) - 1.0
    root = brentq(excess, low, high, xtol=1e-5)
    _, analysis = analysed(root)
    return {"ply_deg": float(root), "objective": float(analysis.objective),
            "level": level, "bracket_deg": [low, high], "evaluations": evaluations,
            "difference_ply_deg": float(root - row["constrained"]["ply_deg"][0]),
            "difference_objective": float(analysis.objective - row["constrained"]["objective"])}


def compute(out, quick=False, argv=()):
    """Every case, then the cross-check. ``--only a,b``: only the cases whose label starts
    with a or b (their runs' files in out/whirl_constraint/<case>/, row.json and
    result.json; several processes can share the cases); ``--collect``: whirl_constraint.json
    from those files, every case that has them, the stored cross-check kept;
    ``--cross-check``: only the cross-check, on the stored cases."""
    argv = list(argv)
    path = Path(out) / "whirl_constraint.json"
    if "--only" in argv:
        prefixes = argv[argv.index("--only") + 1].split(",")
        for label, reference, overrides in cases():
            if any(label.startswith(prefix) for prefix in prefixes):
                print(label, flush=True)
                run_case(label, reference, overrides)
        return
    if "--collect" in argv:
        previous = json.loads(path.read_text()) if path.exists() else {}
        data = {"requirement_kt": None, "cases": [],
                "cross_check": previous.get("cross_check")}
        for label, _, _ in cases():
            run = RUNS / label.split(",")[0].replace(" ", "_")
            if (run / "row.json").exists():
                row = json.loads((run / "row.json").read_text())
                data["cases"].append(collect(row, run) if (run / "result.json").exists()
                                     else row)
        _requirement(data)
        path.write_text(json.dumps(data, indent=1))
        return
    if "--cross-check" in argv:
        data = json.loads(path.read_text())
        data["cross_check"] = cross_check(data["cases"][0])
        path.write_text(json.dumps(data, indent=1))
        return
    data = {"requirement_kt": None, "cases": [], "cross_check": None}
    for label, reference, overrides in cases():
        print(label, flush=True)
        data["cases"].append(run_case(label, reference, overrides))
        _requirement(data)
        path.write_text(json.dumps(data, indent=1))
    if data["cases"][0].get("constrained"):
        data["cross_check"] = cross_check(data["cases"][0])
    path.write_text(json.dumps(data, indent=1))


def _requirement(data: dict) -> None:
    """data["requirement_kt"] from the first case whose run has the elastic rows' check."""
    for row in data["cases"]:
        at = (row.get("constrained") or {}).get("at_requirement") or {}
        if at.get("requirement_kt") is not None:
            data["requirement_kt"] = at["requirement_kt"]
            return


def _kt(value, mode=None, first=None):
    """A flutter speed: '<= V0' when unstable at the sweep's first airspeed V0."""
    if value is None:
        return "none in the sweep"
    text = f"<= {value:.0f} kt" if first is not None and abs(value - first) < 1e-9 else \
        f"{value:.1f} kt"
    return text + (f" ({mode})" if mode else "")


def _case_row(row: dict, before: str) -> str:
    """One table row. A certified constrained optimum: its cost, elastic sweep, real part at
    the requirement, isolated-rotor real part and KKT. An optimum that needed no row (stable
    at the requirement as found): the same, cost none, the sweep its verdict. A run whose
    sequential method ended otherwise (not_converged, unstable): its last accepted iterate
    (objective, largest real part of every system) and the sweep when one ran (the verdict
    of an iterate whose rows were met)."""
    unc, con, best = row["unconstrained"], row["constrained"], row["best_reached"]

    def ply(values):
        return ", ".join(f"{x:.3f}" for x in values)

    head = f"| {row['label']} | {row['status']} | {row['nlp_solves']} | "
    method = row["constraint_status"]
    sweep, at = con["sweep"], con["at_requirement"]
    after = "not run" if sweep.get("stable") is None else _kt(
        sweep["flutter_speed_kt"], sweep["critical_mode"], sweep.get("first_kt")) + (
        f", trim limit {sweep['trim_limit_kt']:.0f} kt" if sweep["trim_limit_kt"] is not None
        else "")
    if method is not None and method != "optimal":
        return (head + f"{unc['objective']:.6f} -> {best['objective']:.6f} (last accepted "
                f"iterate, not certified) | {best['cost_percent']:.4f} (not certified) | "
                f"{ply(unc['ply_deg'])} -> {ply(best['ply_deg'])} | {before} | {after} | "
                f"{best['max_real_part']:+.5f} (last accepted iterate, every system) | | | "
                f"{row['seconds']:.0f} |")
    cost = "none: no row needed" if method is None else f"{row['cost_percent']:.4f}"
    return (head + f"{unc['objective']:.6f} -> {con['objective']:.6f} | "
            f"{cost} | {ply(unc['ply_deg'])} -> {ply(con['ply_deg'])} | "
            f"{before} | {after} | {at['max_real_part']:+.5f} ({at['critical_mode']}"
            + (f", {at['critical_airspeed_kt']:g} kt" if "critical_airspeed_kt" in at else "")
            + ") | "
            f"{con['isolated_max_real_part']:+.5f} | "
            f"{con['kkt_scaled']['stationarity']:.1e} | {row['seconds']:.0f} |")


def render(data) -> str:
    req = data["requirement_kt"]
    lines = ["# What keeping the whirl-flutter requirement costs (issue 18)", "",
             "Generated by `results/make_whirl_constraint.py` from `whirl_constraint.json`. "
             "Each case is `python -m rotornlp.solve problems/xv15.yaml` with the study's "
             "overrides and `--set whirl_flutter.elastic_constraint=true`: the coupled "
             "elastic-blade / wing modes at every airspeed of the whirl sweep's grid up to "
             f"{req:g} kt (sea level, the airplane-mode rpm, the scheduled thrust) are "
             "linearized rows of the sequential stability "
             "constraint beside the isolated-rotor modes (rotornlp.stability."
             "whirl_constraint; exact re-trimmed eigenvalue gradients, checked against finite "
             "differences in tests/test_whirl_constraint.py), and the full elastic airspeed "
             "sweep of the result is its verdict. Unconstrained: the first SAND optimum of "
             "the same run (the optimum of results/whirl_elastic.md).", "",
             "| case | status | NLP re-solves | objective: unconstrained -> constrained | cost "
             "(%) | ply (deg): unconstrained -> constrained | elastic flutter, unconstrained "
             "| elastic flutter, constrained | max Re over the rows' airspeeds (1/s) | isolated "
             "rotor max Re (1/s) | KKT stationarity | time (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in data["cases"]:
        ref = row["unconstrained_elastic"]
        before = _kt(ref["elastic_boundary_kt"], ref["elastic_boundary_mode"],
                     ref.get("first_kt"))
        if not row.get("constrained"):
            lines.append(f"| {row['label']} | {row.get('note', 'no result')} | | | | | "
                         f"{before} | | | | | |")
            continue
        lines.append(_case_row(row, before))
    lines += ["", "Reasons given by the sequential constraint:", ""]
    lines += [f"* {row['label']}: " + (row.get("reason") or (
        "no stability row was needed (the optimum is stable at the rows' airspeeds and as "
        "an isolated rotor); the full sweep is the verdict" if row.get("constrained") else
        row.get("note", "no result"))) for row in data["cases"]]
    lines += ["", "The rows impose stability at the grid's airspeeds only: a "
              "narrow instability between two of them, or an airspeed without a trim, is "
              "outside what they can see, so the full sweep (with its bisection) of the result "
              "is the verdict, and a design it finds unstable is `unstable` whatever the rows "
              "say."]
    cc = data.get("cross_check")
    if cc:
        first = data["cases"][0]
        lines += ["", "## Cross-check of the one-variable case", "",
                  f"{first['label']}: Brent's method on the ply angle in "
                  f"[{cc['bracket_deg'][0]:.3f}, {cc['bracket_deg'][1]:.3f}] deg for the "
                  "largest real part of the coupled modes over the rows' airspeeds (up to "
                  f"{req:g} kt) equal to the rows' level {cc['level']:g} 1/s, each point a "
                  "re-analysed design re-trimmed at every one of them "
                  f"({len(cc['evaluations'])} evaluations; no gradient, no "
                  "linearization). The root and the figure of merit there against the "
                  "constrained SAND optimum:", "",
                  "| | ply (deg) | objective |", "|---|---|---|",
                  f"| root of the real part | {cc['ply_deg']:.5f} | {cc['objective']:.7f} |",
                  f"| constrained SAND optimum | {first['constrained']['ply_deg'][0]:.5f} | "
                  f"{first['constrained']['objective']:.7f} |",
                  f"| difference | {cc['difference_ply_deg']:+.1e} | "
                  f"{cc['difference_objective']:+.1e} |"]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
