"""Angle of attack along the span at the SAND optima, with and without the along-span limit.

    python results/make_alpha_span.py            # ~5 minutes (three optimizations)
    python results/make_alpha_span.py --render   # the table again from alpha_span.json

writes ``alpha_span.json`` and ``alpha_span.md``: the 73-variable main job of
problems/xv15.yaml (stability post-check skipped) with the paper's 0.75R limits only and with
the same limits at every aerodynamic station (constraints.alpha_max_deg), and the ply-only
study with the along-span limits; status, objective, the angle of attack at 0.75R, the largest
and smallest station angles and where they are.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
INPUTS = ["alpha_span.json"]
OUTPUT = "alpha_span.md"
PROBLEM = str(HERE.parent / "problems" / "xv15.yaml")
SPAN = ["constraints.alpha_max_deg.hover=10", "constraints.alpha_max_deg.cruise=6"]
CASES = {
    "all_075_only": [],
    "all_along_span": SPAN,
    "ply_along_span": ["design.study=ply"] + SPAN,
}


def run(overrides: list[str]) -> dict:
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "rotornlp.solve", PROBLEM, "--no-stability", "--quiet",
               "--out", out]
        for item in overrides:
            cmd += ["--set", item]
        subprocess.run(cmd, check=False, capture_output=True, text=True)
        result = json.loads((Path(out) / "result.json").read_text())
    record = {"overrides": overrides, "status": result["status"],
              "objective": result.get("objective"), "conditions": {}}
    for name, c in result["conditions"].items():
        deg, r_R = c["alpha_span"]["deg"], c["alpha_span"]["r_R"]
        low = min(range(len(deg)), key=deg.__getitem__)
        record["conditions"][name] = {
            "metric": c.get("figure_of_merit", c.get("eta")),
            "alpha_075_deg": c["alpha_075_deg"], "alpha_max_deg": c["alpha_max_deg"],
            "alpha_max_r_R": c["alpha_max_r_R"], "alpha_min_deg": deg[low],
            "alpha_min_r_R": r_R[low], "collective_deg": c["collective_deg"],
            "tip_elastic_twist_deg": c["tip_elastic_twist_deg"]}
    record["active"] = [k for k, v in result.get("constraints", {}).items() if v.get("active")]
    return record


def _limits(overrides: list[str]) -> dict:
    """{condition: limit (deg)} from the along-span overrides of a case."""
    prefix = "constraints.alpha_max_deg."
    return {item[len(prefix):].split("=")[0]: item.split("=")[1]
            for item in overrides if item.startswith(prefix)}


def render(data: dict) -> str:
    limits = next((_limits(rec["overrides"]) for rec in data.values()
                   if _limits(rec["overrides"])), {})
    limit_text = ", ".join(f"{name} {value} deg" for name, value in limits.items())
    lines = ["# Angle of attack along the span at the SAND optima", "",
             "Regenerate: `python results/make_alpha_span.py` (numbers in `alpha_span.json`).",
             f"Limits: {limit_text} (problems/xv15.yaml alpha_075_max_deg); "
             "'along span': the same at every aerodynamic station.", "",
             "| case | status | objective | condition | metric | alpha 0.75R | max alpha (r/R) |"
             " min alpha (r/R) | collective 0.75R | tip elastic twist |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for key, rec in data.items():
        # an iterate that is not optimal has no objective worth printing
        objective = ("—" if rec["objective"] is None or rec["status"] != "optimal"
                     else f"{rec['objective']:.4f}")
        if not rec["conditions"]:
            lines.append(f"| {key} | {rec['status']} | {objective} | — | — | — | — | — | — | — |")
        for name, c in rec["conditions"].items():
            lines.append(
                f"| {key} | {rec['status']} | {objective} | {name} | {c['metric']:.4f} | "
                f"{c['alpha_075_deg']:.2f} | {c['alpha_max_deg']:.2f} ({c['alpha_max_r_R']:.3f})"
                f" | {c['alpha_min_deg']:.2f} ({c['alpha_min_r_R']:.3f}) | "
                f"{c['collective_deg']:.1f} | {c['tip_elastic_twist_deg']:.1f} |")
    lines += ["", "Active constraints:", ""]
    lines += [f"* {key}: {', '.join(rec['active']) or 'none'}" for key, rec in data.items()]
    lines += ["", "A status other than optimal is the last iterate, not an optimum (its",
              "numbers are shown only to say why)."]
    return "\n".join(lines) + "\n"


def compute(out, quick=False, argv=()) -> None:
    """The three optimizations of CASES (module docstring) -> out/alpha_span.json."""
    data = {key: run(overrides) for key, overrides in CASES.items()}
    (Path(out) / "alpha_span.json").write_text(json.dumps(data, indent=1))


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
