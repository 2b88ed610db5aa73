"""The Pareto front of hover figure of merit against cruise axial efficiency.

    python results/make_pareto.py [--points 11] [--workers 2]

Objective K1 F_M(hover) + K2 eta(cruise) with K2 = 1 - K1, K1 from 0 to 1 (the paper reports
only K1 = K2 = 0.5), for the ply angle + built-in twist study (paper S1) and for the ply-angle
study, every constraint of the problem file. Each point is one SAND Ipopt solve from the
converged baseline analysis, run by rotornlp.sweep on a Dask LocalCluster (each worker builds
the NLP once; a weight is an NLP parameter, so the other points rebuild nothing). Every point
is kept with its status and KKT residuals.

Writes results/pareto.json (settings, timing, every row), results/pareto.csv, results/pareto.png
and results/pareto.md (the tables and the computed diagnostics of each optimum).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
PROBLEM = str(HERE.parent / "problems" / "xv15.yaml")
STUDIES = {"ply_twist": "ply angle + built-in twist (paper S1 start)",
           "ply": "ply angle only"}


def front(study: str, weights: list[float], workers: int):
    from rotornlp.sweep import run_sweep

    params = {"objective.weights.hover": weights,
              "objective.weights.cruise": [round(1.0 - k, 12) for k in weights]}
    return run_sweep(PROBLEM, params, optimize=True, overrides=[f"design.study={study}"],
                     zip_params=True, workers=workers, progress=True)


def twist_bounds_deg() -> tuple[float, float]:
    from rotornlp.problem import read_document

    lower, upper = read_document(PROBLEM)["design"]["bounds"]["twist_deg"]
    return float(lower), float(upper)


def baseline_twist_step_deg() -> float:
    from rotornlp.problem import load_problem

    return float(np.max(np.abs(np.diff(np.degrees(load_problem(PROBLEM).twist)))))


def diagnostics(row: dict) -> dict:
    """Facts of one optimum that say whether it is a plausible blade: the built-in twist at
    the root and tip, its largest element-to-element step, whether it decreases monotonically
    outboard, and the elements held at a twist bound (1e-6 deg)."""
    out = {}
    if row.get("twist_deg"):
        twist = np.asarray(json.loads(row["twist_deg"]))
        lower, upper = twist_bounds_deg()
        out["twist_root_tip_deg"] = (float(twist[0]), float(twist[-1]))
        out["max_neighbour_twist_step_deg"] = float(np.max(np.abs(np.diff(twist))))
        out["twist_monotone"] = bool(np.all(np.diff(twist) <= 1e-9))
        out["twist_elements_at_bounds"] = [int(i) for i in np.flatnonzero(
            (twist >= upper - 1e-6) | (twist <= lower + 1e-6))]
    return out


def non_dominated(points: list[tuple[float, float]]) -> list[bool]:
    """True where no other point has both a higher F_M and a higher eta (ties kept)."""
    flags = []
    for i, (f, e) in enumerate(points):
        flags.append(not any(f2 >= f + 1e-12 and e2 >= e + 1e-12
                             for j, (f2, e2) in enumerate(points) if j != i))
    return flags


def write(results: dict, baseline: dict, out: Path = HERE) -> None:
    rows_out = []
    for study, res in results.items():
        for r in res.rows:
            rows_out.append({"study": study, **r, **diagnostics(r)})
    (out / "pareto.json").write_text(json.dumps({
        "baseline": baseline, "twist_bounds_deg": twist_bounds_deg(),
        "baseline_twist_step_deg": baseline_twist_step_deg(),
        "studies": {s: {"settings": res.settings, "timing": res.timing}
                    for s, res in results.items()},
        "rows": rows_out}, indent=2, default=float))
    columns = ["study", "objective.weights.hover", "objective.weights.cruise", "status",
               "objective", "hover.figure_of_merit", "cruise.eta", "ply_angle_deg",
               "hover.tip_elastic_twist_deg", "cruise.tip_elastic_twist_deg",
               "hover.alpha_075_deg", "cruise.alpha_075_deg", "active_constraints",
               "iterations", "kkt_stationarity", "kkt_infeasibility", "kkt_complementarity",
               "max_neighbour_twist_step_deg", "twist_deg", "message", "seconds", "rebuilt"]
    with (out / "pareto.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for r in rows_out:
            writer.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})
    plot(results, baseline, out / "pareto.png")


def plot(results: dict, baseline: dict, path: Path = HERE / "pareto.png") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    for (study, res), marker in zip(results.items(), ("o", "s"), strict=False):
        ok = [r for r in res.rows if r.get("status") == "optimal"]
        f = [r["hover.figure_of_merit"] for r in ok]
        e = [r["cruise.eta"] for r in ok]
        ax.plot(f, e, "-" + marker, ms=5, label=STUDIES[study])
        for r in ok:
            ax.annotate(f"{r['objective.weights.hover']:.1f}",
                        (r["hover.figure_of_merit"], r["cruise.eta"]), fontsize=7,
                        textcoords="offset points", xytext=(4, 3))
        if study != "ply":
            step = baseline_twist_step_deg()
            odd = [r for r in ok if diagnostics(r)["max_neighbour_twist_step_deg"] > 2 * step
                   or not diagnostics(r)["twist_monotone"]]
            if odd:
                ax.plot([r["hover.figure_of_merit"] for r in odd], [r["cruise.eta"] for r in odd],
                        "o", ms=11, mfc="none", mec="red",
                        label="twist not decreasing outboard or steps > 2x baseline")
        bad = [r for r in res.rows if r.get("status") != "optimal"]
        if bad:
            ax.text(0.02, 0.02 + 0.05 * list(results).index(study),
                    f"{study}: {len(bad)} point(s) not optimal (K1 = "
                    + ", ".join(f"{r['objective.weights.hover']:g}" for r in bad) + ")",
                    transform=ax.transAxes, fontsize=8, color="red")
    ax.plot(baseline["figure_of_merit"], baseline["eta"], "k*", ms=10, label="baseline")
    ax.set_xlabel("figure of merit F_M (hover)")
    ax.set_ylabel("axial efficiency eta (cruise)")
    ax.set_title("Pareto front, K1 F_M + (1 - K1) eta (labels: K1)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def render(data: dict) -> str:
    """pareto.md from pareto.json and paper_model/sand_studies.json (nothing solved; both on
    the paper's model)."""
    stored, table = data["pareto.json"], data["paper_model/sand_studies.json"]
    baseline = stored["baseline"]
    lines = ["# Pareto front: hover figure of merit against cruise axial efficiency", "",
             "Regenerate: `python results/make_pareto.py` (`pareto.json`, `pareto.csv`, "
             "`pareto.png`). Objective K1 F_M + (1 - K1) eta, every constraint of "
             "`problems/xv15.yaml`; each point one SAND Ipopt solve from the converged "
             "baseline analysis (rotornlp.sweep on a 2-process Dask LocalCluster). "
             f"Baseline: F_M {baseline['figure_of_merit']:.4f}, eta {baseline['eta']:.4f}.", ""]
    for study in STUDIES:
        rows = [r for r in stored["rows"] if r["study"] == study]
        timing, settings = stored["studies"][study]["timing"], stored["studies"][study]["settings"]
        ok = [r for r in rows if r.get("status") == "optimal"]
        flags = non_dominated([(r["hover.figure_of_merit"], r["cruise.eta"]) for r in ok])
        dominated = {id(r) for r, f in zip(ok, flags, strict=True) if not f}
        lines += [f"## {STUDIES[study]} (`design.study={study}`)", "",
                  f"{len(ok)} of {len(rows)} points optimal; "
                  f"{timing['points_s']:.0f} s for the points on "
                  f"{settings['workers']} workers. KKT (scaled) over the optimal points: "
                  + (f"stationarity <= {max(r['kkt_stationarity'] for r in ok):.1e}, "
                     f"infeasibility <= {max(r['kkt_infeasibility'] for r in ok):.1e}, "
                     f"complementarity <= {max(r['kkt_complementarity'] for r in ok):.1e}."
                     if ok else "none."), "",
                  "| K1 | status | F_M | eta | ply (deg) | tip elastic twist hover / cruise "
                  "(deg) | twist root -> tip (deg) | max step (deg) | active | dominated |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            if r.get("status") != "optimal":
                lines.append(f"| {r['objective.weights.hover']:g} | {r.get('status')} | — | — "
                             f"| — | — | — | — | {r.get('message', '')} | |")
                continue
            d = r
            twist = (f"{d['twist_root_tip_deg'][0]:+.1f} -> {d['twist_root_tip_deg'][1]:+.1f}"
                     if study == "ply_twist" else "baseline")
            step = f"{d['max_neighbour_twist_step_deg']:.1f}" if study == "ply_twist" else "—"
            lines.append(
                f"| {r['objective.weights.hover']:g} | optimal | {r['hover.figure_of_merit']:.4f}"
                f" | {r['cruise.eta']:.4f} | {r['ply_angle_deg']:+.2f} | "
                f"{r['hover.tip_elastic_twist_deg']:+.2f} / "
                f"{r['cruise.tip_elastic_twist_deg']:+.2f} | {twist} | {step} | "
                f"{r.get('active_constraints') or '—'} | "
                f"{'yes' if id(r) in dominated else ''} |")
        lines.append("")
        lines += reading(study, ok, table, stored["baseline_twist_step_deg"])
    return "\n".join(lines + discussion(stored))


def reading(study: str, ok: list, table: dict, step: float) -> list[str]:
    """Computed statements about one front (they follow the data when it is regenerated)."""
    out = ["Computed facts:", ""]
    if not ok:
        return out + ["- no optimal point.", ""]
    f = [r["hover.figure_of_merit"] for r in ok]
    e = [r["cruise.eta"] for r in ok]
    ply = [r["ply_angle_deg"] for r in ok]
    out.append(f"- F_M spans {min(f):.4f}..{max(f):.4f}, eta {min(e):.4f}..{max(e):.4f}, the "
               f"ply angle {min(ply):+.2f}..{max(ply):+.2f} deg.")
    if table:
        ends = ({0.0: table.get("ply_cruise"), 0.5: table.get("ply_both"),
                 1.0: table.get("ply_hover")} if study == "ply"
                else {0.5: table.get("ply_twist_S1")})
        for k1, ref in ends.items():
            row = next((r for r in ok if abs(r["objective.weights.hover"] - k1) < 1e-12), None)
            if ref and row:
                out.append(f"- K1 = {k1:g}: ply {row['ply_angle_deg']:+.4f} deg and objective "
                           f"{row['objective']:.8f} here; {ref['ply_deg']:+.4f} deg and "
                           f"{ref['objective']:.8f} in `paper_model/sand_studies.json` "
                           "(built separately by `make_results.py`).")
    if study != "ply":
        jagged = [r for r in ok if r["max_neighbour_twist_step_deg"] > 2 * step]
        at_bound = [r for r in ok if r["twist_elements_at_bounds"]]
        not_monotone = [r for r in ok if not r["twist_monotone"]]
        out.append(f"- The baseline twist changes by at most {step:.1f} deg from one element "
                   "to the next. Optima with a step over twice that: K1 = "
                   + (", ".join(f"{r['objective.weights.hover']:g}" for r in jagged) or "none")
                   + ".")
        out.append("- Optima with a built-in twist not decreasing outboard: K1 = "
                   + (", ".join(f"{r['objective.weights.hover']:g}" for r in not_monotone)
                      or "none") + ".")
        out.append("- Optima with elements held at a twist bound: "
                   + ("; ".join(f"K1 = {r['objective.weights.hover']:g}: element(s) "
                                + ", ".join(str(i) for i in
                                            r["twist_elements_at_bounds"])
                                for r in at_bound) or "none") + ".")
    out.append("")
    return out


def discussion(stored: dict) -> list[str]:
    """The reading of the two fronts (its numbers from pareto.json)."""
    ply = [r for r in stored["rows"] if r["study"] == "ply" and r.get("status") == "optimal"]
    spread_fm = max(r["hover.figure_of_merit"] for r in ply) - min(
        r["hover.figure_of_merit"] for r in ply)
    spread_eta = max(r["cruise.eta"] for r in ply) - min(r["cruise.eta"] for r in ply)
    upper = stored["twist_bounds_deg"][1]
    return ["## Reading", "",
            "The paper reports only the equal-weight point; the front shows how the trade "
            "moves with K1.", "",
            "Ply angle only: a smooth, short front. The ply angle moves monotonically from the "
            "cruise optimum (a negative ply angle, nose-down elastic twist) to the hover "
            "optimum (slightly positive), and its ends and middle are the Table 2 rows of "
            "`paper_comparison.md`, found again here by independent builds on other processes "
            "(computed facts above). Tailoring the ply angle alone moves F_M by "
            f"{spread_fm:.4f} and eta by {spread_eta:.4f} along the whole front.", "",
            "Ply angle + built-in twist: for intermediate weights the optima continue the S1 "
            "optimum of `paper_comparison.md` (a large positive ply angle with a strong "
            f"nose-up elastic twist, the root element held at the {upper:g} deg twist bound, "
            "built-in twist decreasing smoothly outboard). Toward the hover end of the front "
            "(K1 near 1) the built-in twist stops decreasing outboard and neighbouring "
            "elements differ by several times the baseline's largest step (computed facts "
            "above): the saw-tooth that `paper_comparison.md` describes for a coarse inflow "
            "reappears when only the hover figure of merit counts. Those points are KKT points "
            "of the model as posed but not credible blades (the inflow does not penalize "
            "element-scale loading enough there, and the twist side constraint at the root is "
            "active throughout), which is why the ply-angle-only front is given beside it as "
            "the trustworthy one. A twist-smoothness constraint or a smooth twist "
            "parametrization would be the remedy; neither is in the problem file.", "",
            "Every point starts from the baseline, so a front of a non-convex problem may mix "
            "local optima: the dominated column marks any point beaten on both metrics by "
            "another.", ""]


INPUTS = ("pareto.json", "paper_model/sand_studies.json")  # the paper's model, as pareto
OUTPUT = "pareto.md"


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """Both fronts into out/pareto.json, pareto.csv, pareto.png; ``--replot`` rewrites the csv
    and the figure from the stored pareto.json."""
    parser = argparse.ArgumentParser(prog="make_pareto.py")
    parser.add_argument("--points", type=int, default=11)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--replot", action="store_true",
                        help="rewrite pareto.csv/.png from pareto.json, solve nothing")
    args = parser.parse_args(list(argv))
    from rotornlp.api import load

    out = Path(out)
    weights = [round(float(k), 12) for k in np.linspace(0.0, 1.0, args.points)]
    if args.replot:
        from rotornlp.sweep import SweepResult

        stored = json.loads((out / "pareto.json").read_text())
        baseline = stored["baseline"]
        results = {s: SweepResult([{k: v for k, v in r.items() if k != "study"}
                                   for r in stored["rows"] if r["study"] == s],
                                  stored["studies"][s]["settings"],
                                  stored["studies"][s]["timing"]) for s in STUDIES}
    else:
        base = load(PROBLEM).analyze()
        baseline = {"figure_of_merit": base.conditions["hover"]["figure_of_merit"],
                    "eta": base.conditions["cruise"]["eta"]}
        results = {study: front(study, weights, args.workers) for study in STUDIES}
    write(results, baseline, out)
    for study, res in results.items():
        print(study, f"{len(res.failed)} not optimal", f"{res.timing['points_s']:.1f} s")


if __name__ == "__main__":  # Dask starts its worker processes by spawning: keep this guard
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
