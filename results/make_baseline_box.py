"""Baseline box of problems/xv15.yaml by its stated rule, and the fixed-mass calibration.

    python results/make_baseline_box.py            # writes baseline_box.{json,md}
    python results/make_baseline_box.py --write    # ... and rewrites the box and calibration
                                                   #     numbers in problems/xv15.yaml
    python results/make_baseline_box.py --render   # baseline_box.md from the stored JSON

1. Margins of the box in the problem file (2 mm skin clearance) under both airfoil envelopes
   (rotornlp.section.geometry: NACA 4-digit and NACA 64-series thickness forms).
2. The rule (the comment above ``box:`` in xv15.yaml; geometry.baseline_box): W = 0.30 c on the
   quarter chord, H = 95 % of the largest height keeping the corners 2 mm inside the envelope,
   floored to 0.1 mm, walls 0.08 H -- applied with the 64-series envelope (and with the
   4-digit one, which reproduces the earlier box).
3. CALIBRATION of the fixed mass (xv15.yaml ``fixed_mass``): a skin-like distribution
   rho_s 2.04 c (kg/m, rho_s an areal density, 2.04 c the airfoil perimeter) plus the lumped
   root mass M at r/R 0.0875, solved so that the baseline blade has paper Table 1's mass
   47.48 kg and autorotational inertia 109.89 kg m^2. Blade mass and inertia are linear in
   (rho_s, M) (Problem.blade_mass, Problem.autorotational_inertia), so three evaluations of
   the baseline blade give the 2 x 2 system exactly. Rounded as written to the file
   (distributed kg/m to 1e-5, M to 1e-4 kg); the rounded values are re-evaluated.
"""

from __future__ import annotations

import copy
import json
import re
import sys
from pathlib import Path

import numpy as np

from rotornlp.blade import BladeModel, baseline_design
from rotornlp.problem import load_problem, read_document
from rotornlp.section.geometry import (
    BOX_MARGIN_NAMES,
    baseline_box,
    box_chord_fractions,
    box_inside_airfoil_margins,
)

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"
PERIMETER_PER_CHORD = 2.04  # CALIBRATION comment in xv15.yaml
INPUTS = ["baseline_box.json", "paper_values.json"]
OUTPUT = "baseline_box.md"


def paper_targets() -> tuple[float, float]:
    """Blade mass (kg) and autorotational inertia (kg m^2) of paper Table 1."""
    table = json.loads((HERE / "paper_values.json").read_text())["table_1"]
    return table["blade_mass_kg"], table["autorotational_inertia_kg_m2"]


def _mass_and_inertia(doc: dict, areal_density: float, lumped: float, chord) -> tuple:
    d = copy.deepcopy(doc)
    fixed = d["section"]["fixed_mass"]
    fixed["distributed_kg_m"] = [float(v) for v in areal_density * PERIMETER_PER_CHORD * chord]
    fixed["lumped"][0]["mass_kg"] = float(lumped)
    problem = load_problem(d)
    props = BladeModel(problem).properties(baseline_design(problem))
    return float(props.blade_mass), float(props.autorotational_inertia)


def _with_box(doc: dict, box: dict) -> dict:
    d = copy.deepcopy(doc)
    b = d["section"]["box"]
    b["width_m"] = [float(v) for v in box["width_m"]]
    b["height_m"] = [float(v) for v in box["height_m"]]
    b["wall_thickness_horizontal_m"] = [float(v) for v in box["wall_thickness_m"]]
    b["wall_thickness_vertical_m"] = [float(v) for v in box["wall_thickness_m"]]
    d["constraints"]["box_inside_airfoil"]["thickness_form"] = "naca64"
    return d


def calibrate(doc: dict, chord) -> dict:
    """(rho_s, M) solving mass = 47.48 kg, inertia = 109.89 kg m^2 (linear), then rounded."""
    base = np.array(_mass_and_inertia(doc, 0.0, 0.0, chord))
    d_rho = np.array(_mass_and_inertia(doc, 1.0, 0.0, chord)) - base
    d_lumped = np.array(_mass_and_inertia(doc, 0.0, 1.0, chord)) - base
    matrix = np.column_stack([d_rho, d_lumped])
    rho, lumped = np.linalg.solve(matrix, np.array(paper_targets()) - base)
    distributed = np.round(rho * PERIMETER_PER_CHORD * chord, 5)
    lumped_rounded = round(float(lumped), 4)
    d = copy.deepcopy(doc)
    d["section"]["fixed_mass"]["distributed_kg_m"] = [float(v) for v in distributed]
    d["section"]["fixed_mass"]["lumped"][0]["mass_kg"] = lumped_rounded
    problem = load_problem(d)
    props = BladeModel(problem).properties(baseline_design(problem))
    return {"areal_density_kg_m2": float(rho), "lumped_mass_kg_exact": float(lumped),
            "distributed_kg_m": distributed.tolist(), "lumped_mass_kg": lumped_rounded,
            "blade_mass_kg": float(props.blade_mass),
            "autorotational_inertia_kg_m2": float(props.autorotational_inertia)}


def study() -> dict:
    doc = read_document(str(PROBLEM))
    problem = load_problem(doc)
    chord = np.asarray(problem.chord, dtype=float)
    ratio = np.asarray(problem.thickness_ratio, dtype=float)
    clearance = float(doc["constraints"]["box_inside_airfoil"]["clearance_m"])
    # the box of the earlier file is the rule with the 4-digit envelope (checked against the
    # literal values in tests/test_baseline_box.py)
    rule4 = baseline_box(chord, ratio, clearance, "naca4")
    rule64 = baseline_box(chord, ratio, clearance, "naca64")
    before = {form: box_inside_airfoil_margins(rule4["width_m"], rule4["height_m"], 0.0, chord,
                                               ratio, clearance=clearance, thickness_form=form)
              for form in ("naca4", "naca64")}
    calibration = calibrate(_with_box(doc, rule64), chord)
    box = doc["section"]["box"]
    front, _ = box_chord_fractions(np.asarray(rule64["width_m"]), box["center_x2_m"], chord)
    return {
        "r_R": (problem.element_midpoints / problem.radius).tolist(),
        "chord_m": chord.tolist(), "thickness_ratio": ratio.tolist(), "clearance_m": clearance,
        "naca4_box_margins_m": {form: m[:, :2].tolist() for form, m in before.items()},
        "margin_names": list(BOX_MARGIN_NAMES[:2]),
        "rule_naca4": {k: np.asarray(v).tolist() for k, v in rule4.items()},
        "rule_naca64": {k: np.asarray(v).tolist() for k, v in rule64.items()},
        "file_box_equals_rule_naca64": bool(
            np.allclose(rule64["width_m"], box["width_m"], atol=1e-12)
            and np.allclose(rule64["height_m"], box["height_m"], atol=1e-12)),
        "calibration": calibration,
        "perimeter_per_chord": PERIMETER_PER_CHORD,
        "box_front_x_c": np.asarray(front, dtype=float).ravel().tolist(),
        "box_width_per_chord": (np.asarray(rule64["width_m"]) / chord).tolist(),
        "element": list(range(chord.size)),
    }


def render(inputs: dict) -> str:
    data, table_1 = inputs["baseline_box.json"], inputs["paper_values.json"]["table_1"]
    cal = data["calibration"]
    front = min(data["box_front_x_c"])
    width = sum(data["box_width_per_chord"]) / len(data["box_width_per_chord"])
    new = data["rule_naca64"]
    lines = [
        "# Baseline box under the NACA 64-series envelope, and the mass calibration",
        "",
        "Regenerate: `python results/make_baseline_box.py` (numbers in `baseline_box.json`;",
        "`--write` puts the box and calibration into problems/xv15.yaml).",
        "",
        f"Corner margins (mm, >= 0 inside) with the {1e3 * data['clearance_m']:g} mm skin",
        "clearance. 'naca4 box': the rule with the NACA 4-digit envelope, which is the box",
        "of the earlier problem file; 'rebuilt': the rule with the 64-series envelope"
        + (" (the box now in xv15.yaml)." if data["file_box_equals_rule_naca64"]
           else " (NOT yet in xv15.yaml: run with --write)."),
        "",
        "| el | r/R | t/c | naca4 box: front, naca4 | naca4 box: front, naca64 | rebuilt H (mm) |"
        " rebuilt: front, naca64 | rebuilt: rear, naca64 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    old4, old64 = data["naca4_box_margins_m"]["naca4"], data["naca4_box_margins_m"]["naca64"]
    for i, tc in enumerate(data["thickness_ratio"]):
        r = f"{data['r_R'][i]:.3f}"
        lines.append(
            f"| {data['element'][i]} | {r} | {tc:.4f} | {1e3 * old4[i][0]:.2f} | "
            f"{1e3 * old64[i][0]:.2f} | "
            f"{1e3 * new['height_m'][i]:.1f} | {1e3 * new['margins'][i][0]:.2f} | "
            f"{1e3 * new['margins'][i][1]:.2f} |")
    worst = min(m[0] for m in old64)
    lines += [
        "",
        f"The naca4 box violates the 64-series clearance at {sum(m[0] < 0 for m in old64)} of "
        f"{len(old64)} elements (worst {1e3 * worst:.2f} mm; the skin itself is pierced where "
        f"the margin is below -{1e3 * data['clearance_m']:g} mm);"
        " the 4-digit form is thicker than the 64-series over the front of the chord, where",
        f"the box's front face ({front:.2f}c) is.",
        "",
        f"Rebuilt box (W unchanged, {width:.2f} c): H (m) = "
        + ", ".join(f"{h:.4f}" for h in new["height_m"]),
        "; walls (m) = " + ", ".join(f"{t:.5f}" for t in new["wall_thickness_m"]) + ".",
        "",
        f"## Fixed-mass calibration (paper Table 1: {table_1['blade_mass_kg']:g} kg, "
        f"{table_1['autorotational_inertia_kg_m2']:g} kg m^2)",
        "",
        f"* areal density rho_s = {cal['areal_density_kg_m2']:.4f} kg/m^2 (distributed mass "
        f"rho_s {data['perimeter_per_chord']:g} c), lumped root mass M = "
        f"{cal['lumped_mass_kg_exact']:.4f} kg",
        f"* as written (rounded): blade mass {cal['blade_mass_kg']:.4f} kg, autorotational "
        f"inertia {cal['autorotational_inertia_kg_m2']:.4f} kg m^2",
    ]
    return "\n".join(lines) + "\n"


def _yaml_list(values, digits: int) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def write_problem(data: dict) -> None:
    text = PROBLEM.read_text()
    new, cal = data["rule_naca64"], data["calibration"]
    replacements = {
        "height_m": _yaml_list(new["height_m"], 4),
        "wall_thickness_horizontal_m": _yaml_list(new["wall_thickness_m"], 5),
        "wall_thickness_vertical_m": _yaml_list(new["wall_thickness_m"], 5),
        "distributed_kg_m": _yaml_list(cal["distributed_kg_m"], 5),
    }
    # the box block runs from "  box:" to the next two-space key (the design bounds further
    # down use the same key names)
    start = text.index("\n  box:\n")
    end = text.index("\n  nonstructural_mass_kg_m:", start)
    for key, value in replacements.items():
        lo, hi = (start, end) if key != "distributed_kg_m" else (end, len(text))
        block, count = re.subn(rf"(?m)^(\s+{key}: )\[[^\]]*\]", rf"\g<1>{value}",
                               text[lo:hi], count=1)
        if count != 1:
            raise RuntimeError(f"{key}: not found in {PROBLEM}")
        text = text[:lo] + block + text[hi:]
        end = text.index("\n  nonstructural_mass_kg_m:", start)
    text, count = re.subn(r"(r_R: 0\.0875, mass_kg: )[0-9.]+", rf"\g<1>{cal['lumped_mass_kg']}",
                          text)
    if count != 1:
        raise RuntimeError(f"lumped mass: {count} matches")
    text, count = re.subn(r"(box_inside_airfoil: \{enforce: true, clearance_m: 0\.002)"
                          r"(, thickness_form: \w+)?\}", r"\g<1>, thickness_form: naca64}", text)
    if count != 1:
        raise RuntimeError(f"box_inside_airfoil: {count} matches")
    PROBLEM.write_text(text)


def compute(out, quick=False, argv=()) -> None:
    """The margins, the rule and the calibration -> out/baseline_box.json; ``--write`` (argv)
    also rewrites the box and calibration numbers in problems/xv15.yaml."""
    unknown = [a for a in argv if a != "--write"]
    if unknown:
        raise SystemExit(f"make_baseline_box.py: unknown options {' '.join(unknown)}")
    data = study()
    (Path(out) / "baseline_box.json").write_text(json.dumps(data, indent=1))
    if "--write" in argv:
        write_problem(data)


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
