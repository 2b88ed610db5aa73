"""Whirl flutter of the elastic blades against the rigid-blade model (issue 18): run from the
repository root,

    nice /work/venv/bin/python results/make_whirl_elastic.py [--part k/n | --merge | --isolated
                                                              | --stiff-thin]
    python results/make_whirl_elastic.py --render   # whirl_elastic.md from the stored JSON

Writes results/whirl_elastic.json, results/whirl_elastic.md (numbers written from the JSON
by this script) and results/whirl_elastic.png. For every design: the rigid-blade flutter
speed (rotornlp.stability.whirl, the problem file's sweep 100-600 kt, 20 kt, 0.5 kt) and the
elastic model's (rotornlp.stability.whirl_elastic): the stability boundary (the first mode of
any kind with Re > 0) and the whirl-flutter speed (the first WING mode with Re > 0), both by
the same sweep-and-bisection search. The baseline uses the problem file's sweep; the other
designs, to fit the run in the time, a sweep from 200 kt in 20 kt steps to 1 kt (stated in
the md). Designs (:func:`designs`): the baseline, the CUS ply-angle sweep -30..+30 deg, the
SAND optima of results/sand_studies.json (ply, ply + twist with stability imposed), the main
job's 73-variable optimum (results/data/main_job_result.json: the result.json of
``python -m rotornlp.solve problems/xv15.yaml``) and one SAND optimum of each layup family
(results/couplings.json). ``--groups baseline,ply_sweep,sand`` evaluates only those groups
(into the parts directory; ``--merge`` then collects).
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from rotornlp.analysis import solve_analysis
from rotornlp.blade import baseline_design, design_from_dict
from rotornlp.model import RotorModel
from rotornlp.problem import load_problem
from rotornlp.stability import whirl_flutter_check
from rotornlp.stability.whirl import xv15_whirl_model
from rotornlp.stability.whirl_elastic import elastic_whirl_flutter_check, rigid_critical_mode

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"
PLY_SWEEP_DEG = [-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0]
COARSE = {"v_min_kt": 200.0, "step_kt": 20.0, "tol_kt": 1.0}
STIFF = 1.0e4
DISCUSSION = ""
# the design-stage prediction the page compares with (NASA TM X-62407, quoted in issue 18)
DESIGN_STAGE = {"flutter_speed_kt": 400.0, "critical_mode": "symmetric wing chord",
                "source": "NASA TM X-62407, quoted in issue 18"}
INPUTS = ["whirl_elastic.json"]
OUTPUT = "whirl_elastic.md"


def designs():
    """(label, group, overrides, design-builder) of every design of the study: the baseline,
    the CUS ply sweep, the SAND optima of sand_studies.json (stability imposed where the
    problem file imposes it), the main job's 73-variable optimum (results/data/
    main_job_result.json, the result.json of ``python -m rotornlp.solve problems/xv15.yaml``)
    and one optimum of each layup family (couplings.json), in that order."""
    out = [("baseline", "baseline", [], None)]
    for ply in PLY_SWEEP_DEG:
        out.append((f"CUS ply {ply:+.0f} deg", "ply_sweep", [], ("ply", ply)))
    main_job = HERE / "data" / "main_job_result.json"
    if main_job.exists():
        out.append(("main job (73 variables)", "sand", [],
                    ("dict", json.loads(main_job.read_text())["design"])))
    sand = json.loads((HERE / "sand_studies.json").read_text())
    for name in ("ply_twist_S1", "ply_both", "ply_hover", "ply_cruise"):
        s = sand[name]
        out.append((f"sand {name}", "sand", s["overrides"],
                    ("ply_twist", s["ply_deg"], s.get("twist_deg") if "twist" in name else None)))
    couplings = json.loads((HERE / "couplings.json").read_text())
    seen = set()
    for s in couplings["studies"]:
        key = (s["study"], s["weights"])
        if s["weights"] != "both" or key in seen:
            continue
        seen.add(key)
        out.append((f"couplings {s['study']}", "couplings", s["overrides"], ("ply", s["ply_deg"])))
    return out


def build(problem, spec):
    base = baseline_design(problem)
    if spec is None:
        return base
    if spec[0] == "ply":
        return dataclasses.replace(base, ply_angle=np.radians(np.asarray(spec[1], dtype=float)))
    if spec[0] == "ply_twist":
        design = dataclasses.replace(base, ply_angle=np.radians(np.asarray(spec[1], dtype=float)))
        if spec[2] is not None:
            design = dataclasses.replace(design, twist=np.radians(np.asarray(spec[2], dtype=float)))
        return design
    return design_from_dict(problem, spec[1])


def evaluate(label, group, overrides, spec, full_sweep=False, stiff=False):
    problem = load_problem(PROBLEM, overrides=list(overrides))
    model = RotorModel(problem)
    design = build(problem, spec)
    analysis = solve_analysis(problem, design, model)
    if not analysis.converged:
        return {"label": label, "group": group, "note": "steady state did not converge"}
    props = model.blade.properties(design)
    t0 = time.perf_counter()
    rigid = whirl_flutter_check(problem, props, design, analysis)
    t_rigid = time.perf_counter() - t0
    fast = max(problem.conditions, key=lambda c: c.airspeed)
    rigid_model = xv15_whirl_model(problem, props, design)
    thrust = analysis.conditions[fast.name].outputs["thrust_N"]
    from rotornlp.stability.whirl import thrust_schedule
    schedule = thrust_schedule(thrust, fast.density, fast.airspeed, rigid_model.density)
    rigid_mode = (rigid_critical_mode(rigid_model, rigid["flutter_speed_kt"], schedule)
                  if rigid["flutter_speed_kt"] is not None else None)
    sweep = {} if full_sweep else COARSE
    t0 = time.perf_counter()
    try:
        elastic = elastic_whirl_flutter_check(problem, props, analysis, **sweep)
    except RuntimeError as error:  # a trim that does not converge: said, not hidden
        return {"label": label, "group": group, "overrides": list(overrides),
                "rigid_flutter_kt": rigid["flutter_speed_kt"], "rigid_critical_mode": rigid_mode,
                "note": f"elastic model not evaluated: {error}"}
    t_elastic = time.perf_counter() - t0
    row = {"label": label, "group": group, "overrides": list(overrides),
           "ply_deg": np.degrees(np.atleast_1d(np.asarray(design.ply_angle, dtype=float))).tolist(),
           "rigid_flutter_kt": rigid["flutter_speed_kt"], "rigid_critical_mode": rigid_mode,
           "elastic_boundary_kt": elastic["flutter_speed_kt"],
           "elastic_boundary_mode": elastic["critical_mode"],
           "elastic_whirl_kt": elastic["whirl_flutter_speed_kt"],
           "elastic_whirl_mode": elastic["whirl_critical_mode"],
           "requirement_kt": elastic["requirement_kt"],
           "elastic_sweep": elastic["sweep"], "elastic_sweep_wing": elastic["sweep_wing_modes"],
           "elastic_trim_limit_kt": elastic.get("trim_limit_kt"),
           "sweep": "problem file (100-600 kt, 20 kt, 0.5 kt)" if full_sweep else
           f"{COARSE['v_min_kt']:.0f}-600 kt, {COARSE['step_kt']:.0f} kt, "
           f"{COARSE['tol_kt']:.0f} kt",
           "seconds": {"rigid": t_rigid, "elastic": t_elastic},
           "structural_damping_ratio": float(problem.constraints.structural_damping_ratio or 0.0),
           "run": "this run"}
    if stiff:
        stiff_check = elastic_whirl_flutter_check(problem, props, analysis, stiffness_scale=STIFF)
        row["stiff_blade"] = {"stiffness_scale": STIFF,
                              "boundary_kt": stiff_check["flutter_speed_kt"],
                              "boundary_mode": stiff_check["critical_mode"],
                              "whirl_kt": stiff_check["whirl_flutter_speed_kt"],
                              "trim_limit_kt": stiff_check.get("trim_limit_kt")}
    return row


def stiff_thin_airfoil(speeds_kt=(400.0, 420.0, 430.0, 440.0)) -> dict:
    """The stiff-blade elastic model of the baseline with airfoil.model=thin_airfoil (the
    rigid model's section aerodynamics; everything else the new default) at a few airspeeds
    around the rigid flutter speed: the largest real part and its mode at each, and the
    airspeed where it crosses zero (linear between the bracketing points)."""
    from rotornlp.stability.whirl_elastic import (
        elastic_whirl_model,
        growth,
        start_state,
        thrust_of_airspeed,
    )

    problem = load_problem(PROBLEM, overrides=["airfoil.model=thin_airfoil"])
    model = RotorModel(problem)
    design = baseline_design(problem)
    analysis = solve_analysis(problem, design, model)
    whirl = elastic_whirl_model(problem, model.blade.properties(design), stiffness_scale=STIFF)
    schedule = thrust_of_airspeed(problem, analysis, float(whirl.cm.operating.density))
    z, points = start_state(problem, analysis), []
    for v in speeds_kt:
        values, _, z = growth(whirl, v, schedule, z)
        points.append({"airspeed_kt": v, "max_real_part": float(values["any"][0]),
                       "mode": values["any"][1]["name"]})
    crossing = None
    for a, b in zip(points[:-1], points[1:], strict=True):
        if a["max_real_part"] <= 0 < b["max_real_part"]:
            crossing = a["airspeed_kt"] + (b["airspeed_kt"] - a["airspeed_kt"]) * \
                -a["max_real_part"] / (b["max_real_part"] - a["max_real_part"])
            break
    return {"override": "airfoil.model=thin_airfoil", "points": points, "crossing_kt": crossing}


def isolated_rotor(label, group, overrides, spec, airspeed_kt):
    """The rotor alone (no wing) at the elastic boundary speed: largest real part (1/s) of
    the collective (clamped blade, m = 0 inflow) and cyclic (free gimbal, m = 1 inflow)
    systems of rotornlp.stability at that sea-level trim, and their mode types -- is the
    first instability a whirl mode or a mode of the rotor itself?"""
    from rotornlp.stability import collective_system, cyclic_system, modes
    from rotornlp.stability.whirl import KT
    from rotornlp.stability.whirl_elastic import elastic_whirl_model, thrust_of_airspeed

    problem = load_problem(PROBLEM, overrides=list(overrides))
    model = RotorModel(problem)
    design = build(problem, spec)
    analysis = solve_analysis(problem, design, model)
    elastic = elastic_whirl_model(problem, model.blade.properties(design))
    schedule = thrust_of_airspeed(problem, analysis, float(elastic.cm.operating.density))
    v = airspeed_kt * KT
    z = elastic.trim(v, schedule(v))
    cm = elastic.numeric_condition(v, schedule(v))
    out = {"airspeed_kt": airspeed_kt}
    for name, system in (("collective", collective_system(cm, z, elastic.structure,
                                                          elastic.blade_mass)),
                         ("cyclic", cyclic_system(cm, z, elastic.structure, elastic.blade_mass))):
        worst = max(modes(system, 4.0), key=lambda m: m["real"])
        out[name] = {"max_real_part": worst["real"], "type": worst["type"],
                     "frequency_per_rev": worst["frequency_per_rev"]}
    return out


def _format_speed(v, digits=1, first=None, v_max=None, trim_limit=None):
    """A flutter speed: 'stable to V_max' (none up to the sweep's end), 'stable below V_t (no
    trim at V_t)' when the sweep ended at a trim limit, '<= V0' when unstable at the sweep's
    first point V0 (the boundary is below the swept range), else the speed."""
    if v is None and trim_limit is not None:
        return f"stable below {trim_limit:g} (no trim at {trim_limit:g})"
    if v is None:
        return f"stable to {v_max:g}"
    if first is not None and abs(v - first) < 1e-9:
        return f"<= {v:.0f}"
    return f"{v:.{digits}f}"


def _limit(row, v_max, key="elastic_sweep_wing"):
    """Where a row's sweep ended without a trim: its trim limit (kt) when recorded, else the
    airspeed after the last one swept when that is below the sweep's end (the trim failed
    there); None when the sweep ran to its end."""
    if row.get("elastic_trim_limit_kt") is not None:
        return row["elastic_trim_limit_kt"]
    sweep = row.get(key) or []
    if len(sweep) < 2:
        return None
    last, step = sweep[-1]["airspeed_kt"], sweep[-1]["airspeed_kt"] - sweep[-2]["airspeed_kt"]
    return last + step if last + step < v_max - 1e-9 else None


def _first(row):
    return row["elastic_sweep"][0]["airspeed_kt"] if row.get("elastic_sweep") else None


def _row_damping(row) -> str:
    """The blade structural damping a row was computed with, and from which run."""
    ratio = row.get("structural_damping_ratio")
    text = "none" if not ratio else f"{100 * ratio:g} %"
    return text if row.get("run", "this run") == "this run" else f"{text} ({row['run']})"


def _damping_text(setup) -> str:
    """The blades' structural damping of the run (setup), in words."""
    d = setup.get("structural_damping") or {}
    if not d.get("damping_ratio"):
        return "NO blade structural damping"
    return (f"blade structural damping {100 * d['damping_ratio']:g} % of critical at "
            f"{d['reference_frequency_hz']:g} Hz, stiffness-proportional "
            "(constraints.stability.structural_damping)")


def render(data):
    rows, setup = data["designs"], data["setup"]
    prediction = setup["design_stage_prediction"]

    def _fmt(v, digits=1, first=None, trim_limit=None):
        return _format_speed(v, digits, first, setup["sweep_max_kt"], trim_limit)

    base = next(r for r in rows if r["group"] == "baseline")
    req = base["requirement_kt"]
    limit = _limit(base, setup["sweep_max_kt"])
    stiff_row = base.get("stiff_blade") or {}
    lines = ["# Whirl flutter: elastic blades vs the rigid-blade model (issue 18)", "",
             "Generated by `results/make_whirl_elastic.py` from `whirl_elastic.json`. Sea level, "
             f"{setup['rpm']:g} rpm, XV-15 wing/pylon modes of the problem file, thrust = cruise "
             "thrust scaled with dynamic pressure. Elastic model: "
             "rotornlp.stability.whirl_elastic (intrinsic beams, eq. 12 loads, Peters-He "
             f"`m = 0` and `m = 1`, gimbal spring and delta3 = {setup['delta3_deg']:g} "
             f"deg, {_damping_text(setup)}). 'boundary' = first mode of any "
             "kind with Re > 0; 'whirl' = first wing-named mode with Re > 0.", "",
             "## Baseline", "",
             "| model | flutter speed (kt) | critical mode |", "|---|---|---|",
             f"| design-stage prediction ({prediction['source']}) | "
             f"~{prediction['flutter_speed_kt']:g} | {prediction['critical_mode']} |",
             f"| rigid blade (RAPID class) | {_fmt(base['rigid_flutter_kt'])} | "
             f"{base['rigid_critical_mode']} |",
             *([f"| elastic, stiff blade (EI, GJ x {base['stiff_blade']['stiffness_scale']:.0e})"
                f" | {_fmt(stiff_row['boundary_kt'], trim_limit=stiff_row.get('trim_limit_kt'))}"
                " | "
                f"{base['stiff_blade']['boundary_mode']} |"] if "stiff_blade" in base else []),
             f"| elastic, whirl (wing modes) | "
             f"{_fmt(base['elastic_whirl_kt'], trim_limit=limit)} | "
             f"{base['elastic_whirl_mode']} |",
             f"| elastic, stability boundary (any mode) | "
             f"{_fmt(base['elastic_boundary_kt'], trim_limit=limit)} | "
             f"{base['elastic_boundary_mode']} |", "",
             "## Every design", "",
             f"Requirement {req:.0f} kt. Sweep of each row in the last column.", "",
             "| design | blade damping | ply (deg) | rigid (kt) | rigid mode | elastic whirl (kt) "
             "| mode | elastic boundary (kt) | mode | sweep |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "note" in r:
            lines.append(f"| {r['label']} | {_row_damping(r)} | | "
                         f"{_fmt(r['rigid_flutter_kt']) if 'rigid_flutter_kt' in r else '-'} | "
                         f"{r.get('rigid_critical_mode')} | {r['note']} | | | | |")
            continue
        ply = ", ".join(f"{p:.1f}" for p in r["ply_deg"][:4]) + (" ..." if len(r["ply_deg"]) > 4
                                                                  else "")
        end = _limit(r, setup["sweep_max_kt"])
        lines.append(f"| {r['label']} | {_row_damping(r)} | {ply} | "
                     f"{_fmt(r['rigid_flutter_kt'])} | "
                     f"{r['rigid_critical_mode']} | "
                     f"{_fmt(r['elastic_whirl_kt'], 1, _first(r), end)} | "
                     f"{r['elastic_whirl_mode']} | "
                     f"{_fmt(r['elastic_boundary_kt'], 1, _first(r), end)} | "
                     f"{r['elastic_boundary_mode']} | {r['sweep']} |")
    iso = [r for r in rows if "isolated_rotor" in r]
    if iso:
        lines += ["", "The rotor alone (no wing; rotornlp.stability collective and cyclic "
                  "systems, free gimbal, at the same sea-level trim) at the elastic boundary "
                  "speed: largest real part (1/s) and its mode.", "",
                  "| design | airspeed (kt) | collective | cyclic |", "|---|---|---|---|"]
        for r in iso:
            i = r["isolated_rotor"]
            lines.append(
                f"| {r['label']} | {i['airspeed_kt']:.1f} | "
                f"{i['collective']['max_real_part']:+.3f} ({i['collective']['type']}, "
                f"{i['collective']['frequency_per_rev']:.2f}/rev) | "
                f"{i['cyclic']['max_real_part']:+.3f} ({i['cyclic']['type']}, "
                f"{i['cyclic']['frequency_per_rev']:.2f}/rev) |")
    tailored = [r for r in rows if r["group"] != "baseline" and "note" not in r]
    lose_whirl = [r["label"] for r in tailored
                  if r["elastic_whirl_kt"] is not None and r["elastic_whirl_kt"] < req]
    lose_any = [r["label"] for r in tailored
                if r["elastic_boundary_kt"] is not None and r["elastic_boundary_kt"] < req]
    lose_rigid = [r["label"] for r in tailored
                  if r["rigid_flutter_kt"] is not None and r["rigid_flutter_kt"] < req]
    lines += ["", "## The paper's question", "",
              f"Designs below {req:.0f} kt, rigid model: {', '.join(lose_rigid) or 'none'}.", "",
              f"Designs whose elastic whirl flutter (wing modes) is below {req:.0f} kt: "
              f"{', '.join(lose_whirl) or 'none'}.", "",
              f"Designs whose elastic stability boundary (any mode) is below {req:.0f} kt: "
              f"{', '.join(lose_any) or 'none'}.", ""] + discussion(base, rows, setup)
    return "\n".join(lines)


def _thin_text(stiff, base) -> str:
    """The stiff-blade limit with the thin airfoil (``--stiff-thin``), in words."""
    thin = stiff.get("thin_airfoil")
    if not thin:
        return "The stiff-blade model with the thin airfoil was not run (`--stiff-thin`)."
    points = ", ".join(f"{p['max_real_part']:+.3f} 1/s at {p['airspeed_kt']:g} kt"
                       for p in thin["points"])
    if thin["crossing_kt"] is None:
        return (f"With `{thin['override']}` (the rigid model's section aerodynamics) it has "
                f"{points}: no crossing there.")
    diff = 100 * (thin["crossing_kt"] - base["rigid_flutter_kt"]) / base["rigid_flutter_kt"]
    return (f"With `{thin['override']}` (the rigid model's section aerodynamics, everything "
            f"else unchanged) it has {points} ({thin['points'][-1]['mode']}): it crosses "
            f"zero at {thin['crossing_kt']:.1f} kt (linear between the points), {diff:+.1f} % "
            "from the rigid model, so the two formulations agree and the difference above is "
            "the section model's (the rigid model always uses the thin airfoil); which of the "
            "section data's features (Mach-dependent slope, drag rise, stall) moves it is not "
            "separated here.")


def discussion(base, rows, setup):
    """The reading of the numbers (every number from the JSON rows)."""

    def _fmt(v, digits=1, first=None):
        return _format_speed(v, digits, first, setup["sweep_max_kt"],
                             _limit(base, setup["sweep_max_kt"]))

    req = base["requirement_kt"]
    prediction = setup["design_stage_prediction"]["flutter_speed_kt"]
    damped = bool((setup.get("structural_damping") or {}).get("damping_ratio"))
    stiff = base.get("stiff_blade")
    ply = [r for r in rows if r["group"] == "ply_sweep" and "note" not in r]
    rigid_span = (min(r["rigid_flutter_kt"] for r in ply), max(r["rigid_flutter_kt"] for r in ply))
    whirl = [r["elastic_whirl_kt"] for r in ply if r["elastic_whirl_kt"] is not None]
    optima = [r for r in rows if r["group"] not in ("baseline", "ply_sweep") and "note" not in r]
    below = [r["label"] for r in optima
             if r["elastic_whirl_kt"] is not None and r["elastic_whirl_kt"] < req]
    not_run = [r["label"] for r in rows if "note" in r]
    base_whirl = base["elastic_whirl_kt"]
    relation = ("below" if base_whirl is not None and base_whirl < base["rigid_flutter_kt"]
                else "above")
    iso = base.get("isolated_rotor")
    lines = ["## Reading", ""]
    if stiff and stiff["boundary_kt"] is None:
        limit = stiff.get("trim_limit_kt")
        lines.append(
            f"* Stiff-blade limit: with EI, GJ, EA x {stiff['stiffness_scale']:.0e} the elastic "
            "model has no instability "
            + (f"up to its trim limit {limit:.0f} kt" if limit is not None else
               "over the sweep")
            + f"; the rigid model flutters at {base['rigid_flutter_kt']:.1f} kt "
            f"({base['rigid_critical_mode']})"
            + (", above that trim limit: consistent, but the flutter speeds cannot be compared "
               "with this section model (the rigid model's momentum trim has no drag rise)"
               if limit is not None and limit < base["rigid_flutter_kt"] else "")
            + ". " + _thin_text(stiff, base) + " The limit itself is also a test, on the "
            "paper's model (tests/test_whirl_elastic.py).")
    elif stiff:
        diff = 100 * (stiff["boundary_kt"] - base["rigid_flutter_kt"]) / base["rigid_flutter_kt"]
        lines.append(
            f"* Stiff-blade limit: with EI, GJ, EA x {stiff['stiffness_scale']:.0e} the elastic "
            f"model flutters at {stiff['boundary_kt']:.1f} kt ({stiff['boundary_mode']}) against "
            f"the rigid model's {base['rigid_flutter_kt']:.1f} kt "
            f"({base['rigid_critical_mode']}), {diff:+.1f} %: the two formulations agree; what "
            "remains is their aerodynamics (Peters-He dynamic inflow vs frozen uniform momentum "
            "inflow, non-circulatory terms, quadrature, precone; tests/test_whirl_elastic.py).")
    else:
        lines.append("* Stiff-blade limit: not computed in this run (`--no-stiff`); the limit "
                     "test is tests/test_whirl_elastic.py.")
    lines += [
        f"* Elastic baseline ({_damping_text(setup)}): "
        + (f"the wing modes go unstable at {_fmt(base_whirl)} kt ({base['elastic_whirl_mode']}), "
           f"{relation} the rigid-blade {base['rigid_flutter_kt']:.0f} kt"
           if base_whirl is not None else
           f"no mode goes unstable over the sweep (elastic whirl: {_fmt(base_whirl)} kt); the "
           f"rigid-blade model flutters at {base['rigid_flutter_kt']:.0f} kt")
        + f", beside the design-stage ~{prediction:g} kt "
        f"(critical mode {setup['design_stage_prediction']['critical_mode']}); the first "
        f"instability of any mode: {_fmt(base['elastic_boundary_kt'])} kt "
        f"({base['elastic_boundary_mode']})."
        + (f" The rotor alone at that speed has Re = {iso['cyclic']['max_real_part']:+.3f} 1/s "
           f"in its cyclic {iso['cyclic']['type']} mode "
           f"({iso['cyclic']['frequency_per_rev']:.2f}/rev)." if iso else "")
        + " Where the elastic speed is below the rigid one, the difference is the blades' own "
        "dynamics: the in-plane (lag) flexibility couples the hub's fore-aft/yaw motion of the "
        "chord mode with the regressing and advancing lag modes, which a rigid blade cannot do.",
        f"* Extension-twist coupling (CUS ply sweep; blade damping of its rows: "
        f"{', '.join(sorted({_row_damping(r) for r in ply}))}): the rigid model gives "
        f"{rigid_span[0]:.1f}-{rigid_span[1]:.1f} kt for every ply angle (it sees the blade "
        "only through mass and twist); the elastic whirl speed spans "
        + (f"{min(whirl):.1f}-{max(whirl):.1f} kt over the ply angles that reach a flutter "
           "speed in the sweep" if whirl else "no flutter speed in the sweep")
        + ": strong extension-twist coupling moves the whirl boundary by far more than the "
        "rigid model can show. Where the first instability is at the swept range's start it is "
        "a blade mode: " + ("; ".join(f"{r['label']}: {r['elastic_boundary_mode']}"
                                      for r in ply if r["elastic_boundary_kt"] is not None
                                      and abs(r["elastic_boundary_kt"] - _first(r)) < 1e-9)
                            or "none") + ".",
        "* The paper's question for the optima of results/ (elastic model, wing modes; blade "
        f"damping of their rows: {', '.join(sorted({_row_damping(r) for r in optima})) or '-'}"
        "): "
        + (f"below {req:g} kt: {', '.join(below)}" if below else
           f"none is below {req:g} kt, so keeping the requirement costs nothing for them (as a "
           "constraint it would be inactive)")
        + ". Here the elastic model is a post-check with the honesty rules of the "
        "isolated-rotor modes (whirl_flutter.elastic_blades: a boundary below the requirement "
        "makes the status unstable); with whirl_flutter.elastic_constraint its modes at the "
        "sweep grid's airspeeds up to the requirement are linearized rows of the sequential "
        "stability constraint"
        + (f", and what keeping {req:g} kt costs the designs below it is results/"
           "whirl_constraint.md." if below else ".")
        + (" Not evaluated: " + "; ".join(f"{r['label']} ({r['note']})" for r in rows
                                           if "note" in r) + "." if not_run else ""),
        "* The 'wing modes' criterion names each mode by the larger kinetic-energy share "
        "(wing with the rotor, or the blades relative to the shaft); strongly coupled modes "
        "can change name along the sweep, so that column is a label on the same eigenvalues, "
        "the boundary column is not.", ""]
    if not damped:
        lines.insert(3, "* No blade structural damping is in these blades: lag modes are the "
                     "ones a few percent of structural damping stabilizes, so the boundary and "
                     "the chord-mode speed are lower bounds; the stiff-blade and rigid results "
                     "do not depend on it.")
    return lines


def plot(data, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in data["designs"] if r["group"] == "ply_sweep" and "note" not in r]
    ply = [r["ply_deg"][0] for r in rows]
    cap = 600.0
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for key, label, style in (("rigid_flutter_kt", "rigid blade", "s-"),
                              ("elastic_whirl_kt", "elastic, wing modes", "o-"),
                              ("elastic_boundary_kt", "elastic, any mode", "^--")):
        ax.plot(ply, [cap if r[key] is None else r[key] for r in rows], style, label=label)
    ax.axhline(rows[0]["requirement_kt"], color="k", lw=0.8, label="requirement")
    ax.set_xlabel("CUS ply angle (deg)")
    ax.set_ylabel("flutter speed (kt; 200 = unstable at the first point)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


PARTS = HERE / "data" / "whirl_elastic"


def setup() -> dict:
    """What the page quotes of the problem file's whirl_flutter block, and the design-stage
    prediction it compares with."""
    from rotornlp.problem import read_document

    document = read_document(str(PROBLEM))
    whirl = document["whirl_flutter"]
    damping = document["constraints"]["stability"].get("structural_damping") or {}
    return {"rpm": whirl["rotor"]["rpm"], "delta3_deg": whirl["rotor"]["delta3_deg"],
            "sweep_max_kt": whirl["airspeed_sweep_kt"]["max"],
            "design_stage_prediction": DESIGN_STAGE,
            "structural_damping": {"damping_ratio": float(damping.get("damping_ratio", 0.0)),
                                   "reference_frequency_hz":
                                       damping.get("reference_frequency_hz")}}


def compute(out, quick=False, argv=()):
    """No option: every design, then out/whirl_elastic.json and the png. ``--isolated``: add
    the rotor alone at the boundary speed to the finished baseline and ply-sweep parts.
    ``--part k/n``: only the designs with index = k mod n, each to
    results/data/whirl_elastic/<index>.json (n processes share the work; the page is then
    rendered from the stored JSON); ``--merge``: collect those into whirl_elastic.json."""
    argv = list(argv)
    unknown = [a for a in argv if a.startswith("--") and a not in ("--isolated", "--part",
                                                                    "--merge", "--groups",
                                                                    "--no-stiff",
                                                                    "--stiff-thin")]
    if unknown:
        raise SystemExit(f"make_whirl_elastic.py: unknown options {' '.join(unknown)}")
    path = Path(out) / "whirl_elastic.json"
    todo = designs()
    if "--stiff-thin" in argv:  # the stiff-blade limit with the rigid model's airfoil
        target = PARTS / "00.json"
        row = json.loads(target.read_text())
        row["stiff_blade"]["thin_airfoil"] = stiff_thin_airfoil()
        target.write_text(json.dumps(row, indent=1))
        return
    if "--isolated" in argv:  # the rotor alone at the boundary of the baseline and ply sweep
        for index, (label, group, overrides, spec) in enumerate(todo):
            target = PARTS / f"{index:02d}.json"
            if group not in ("baseline", "ply_sweep") or not target.exists():
                continue
            row = json.loads(target.read_text())
            if row.get("elastic_boundary_kt") is not None and "isolated_rotor" not in row:
                print(label, flush=True)
                row["isolated_rotor"] = isolated_rotor(label, group, overrides, spec,
                                                       row["elastic_boundary_kt"])
                target.write_text(json.dumps(row, indent=1))
        return
    if "--merge" not in argv:
        part, count = (int(x) for x in argv[argv.index("--part") + 1].split("/")) \
            if "--part" in argv else (0, 1)
        PARTS.mkdir(parents=True, exist_ok=True)
        groups = (argv[argv.index("--groups") + 1].split(",") if "--groups" in argv
                  else None)
        for index, (label, group, overrides, spec) in enumerate(todo):
            if index % count != part or (PARTS / f"{index:02d}.json").exists() or (
                    groups is not None and group not in groups):
                continue
            first = group == "baseline"
            print(label, flush=True)
            row = evaluate(label, group, overrides, spec, full_sweep=first,
                           stiff=first and "--no-stiff" not in argv)
            (PARTS / f"{index:02d}.json").write_text(json.dumps(row, indent=1))
        if count > 1 or groups is not None:
            return
    rows = [json.loads(f.read_text()) for f in sorted(PARTS.glob("*.json"))]
    current = setup()
    for row in rows:  # a part written before rows carried their damping: this run's
        row.setdefault("structural_damping_ratio",
                       current["structural_damping"]["damping_ratio"])
        row.setdefault("run", "this run")
    data = {"designs": rows, "discussion": DISCUSSION, "setup": current}
    path.write_text(json.dumps(data, indent=1))
    plot(data, Path(out) / "whirl_elastic.png")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
