"""Warnings on a converged answer that leaves the problem's own limits.

A converged analysis or a KKT point can still be an answer an engineer would not accept:
the NLP enforces the angle of attack only at 0.75R, the tip Mach only where the file gives a
limit, Tsai-Wu only at the root element(s), and nothing stops a design whose elastic twist
jumps between two elements like a torsional hinge. :func:`result_warnings` reads the
result.json dictionary (and the problem) and returns one plain sentence per finding; the
command line prints them on stderr (``warning: ...``) and report.md lists them.

Checks (thresholds are engineering judgement, stated here):

* angle of attack along the span (``conditions.<c>.angle_of_attack``, element midpoints)
  above the condition's stall limit ``constraints.alpha_075_max_deg.<c>`` (the file applies
  it at 0.75R; stall elsewhere on the blade invalidates the linear lift model just as much);
* helical tip Mach above ``constraints.tip_mach_max.<c>`` (given as a limit, so a fixed rotor
  speed beyond it is reported rather than silently accepted);
* elastic twist: a step of more than TWIST_STEP_DEG between adjacent beam nodes, or a tip
  elastic twist beyond TIP_TWIST_DEG (a blade that twists like a hinge, outside the small
  elastic twist of a real proprotor blade, a few degrees);
* built-in twist: a step of more than TWIST_STEP_DEG between adjacent elements;
* any Tsai-Wu index above 1 reported in ``constraints`` or at any element
  (``conditions.<c>.tsai_wu_max``; first-ply failure).
"""

from __future__ import annotations

import math

import numpy as np

TWIST_STEP_DEG = 20.0  # deg between adjacent beam nodes: a torsional hinge, not a blade
TIP_TWIST_DEG = 30.0  # deg of tip elastic twist


def _angle_warnings(name: str, cond: dict, problem) -> list[str]:
    out = []
    limit = problem.constraints.alpha_075_max.get(name)
    spanwise = cond.get("angle_of_attack")
    if limit is not None and spanwise:
        limit_deg = math.degrees(limit)
        values = [(a, r) for a, r in zip(spanwise["deg"], spanwise["r_R"], strict=True)
                  if a is not None]
        worst, where = max(values, default=(None, None), key=lambda t: t[0])
        if worst is not None and worst > limit_deg + 1e-6:
            airfoil = getattr(getattr(problem, "airfoil", None), "model", "thin_airfoil")
            consequence = ("the linear lift model does not hold there"
                           if airfoil == "thin_airfoil" else
                           f"the {airfoil} section model includes stall there, but the "
                           "file's limit is not met (constraints.alpha_max_deg applies it "
                           "at every station)")
            out.append(f"{name}: angle of attack {worst:.1f} deg at r/R {where:.3f} is above "
                       f"the problem's stall limit {limit_deg:g} deg "
                       f"(constraints.alpha_075_max_deg.{name}, enforced at 0.75R only): "
                       + consequence)
    tip_limit = problem.constraints.tip_mach_max.get(name)
    mach = cond.get("helical_tip_mach")
    if tip_limit is not None and mach is not None and mach > tip_limit + 1e-9:
        out.append(f"{name}: helical tip Mach {mach:.3f} is above the limit {tip_limit:g} "
                   f"(constraints.tip_mach_max.{name})")
    return out


def _twist_warnings(name: str, cond: dict) -> list[str]:
    twist = (cond.get("elastic_twist") or {}).get("deg") or []
    r_R = (cond.get("elastic_twist") or {}).get("r_R") or []
    out = []
    steps = [(abs(b - a), r) for a, b, r in zip(twist, twist[1:], r_R[1:], strict=False)
             if a is not None and b is not None]
    if steps:
        step, where = max(steps)
        if step > TWIST_STEP_DEG:
            out.append(f"{name}: the elastic twist jumps {step:.1f} deg between two beam nodes "
                       f"(at r/R {where:.3f}): a torsional hinge, not a blade (threshold "
                       f"{TWIST_STEP_DEG:g} deg)")
    tip = cond.get("tip_elastic_twist_deg")
    if tip is not None and abs(tip) > TIP_TWIST_DEG:
        out.append(f"{name}: tip elastic twist {tip:.1f} deg is beyond +-{TIP_TWIST_DEG:g} deg "
                   "(a real proprotor blade twists a few degrees)")
    return out


def result_warnings(problem, data: dict) -> list[str]:
    """The warnings of a result.json dictionary ``data`` of ``problem`` (see the module
    docstring); empty for an answer within its limits or without converged conditions."""
    out = []
    for name, cond in (data.get("conditions") or {}).items():
        if not cond:
            continue
        out += _angle_warnings(name, cond, problem)
        out += _twist_warnings(name, cond)
        tsai = [v for v in cond.get("tsai_wu_max") or () if v is not None]
        if tsai and max(tsai) > 1.0:
            e = int(np.argmax(tsai))
            out.append(f"{name}: Tsai-Wu index {max(tsai):.3f} > 1 at element {e} "
                       "(first-ply failure; the NLP constrains constraints.tsai_wu_elements "
                       "only)")
    twist = (data.get("design") or {}).get("twist_deg") or []
    steps = [abs(b - a) for a, b in zip(twist, twist[1:], strict=False)]
    if steps and max(steps) > TWIST_STEP_DEG:
        i = int(max(range(len(steps)), key=steps.__getitem__))
        out.append(f"built-in twist steps {steps[i]:.1f} deg between elements {i} and {i + 1} "
                   f"(threshold {TWIST_STEP_DEG:g} deg): a zigzag no blade is built with")
    for name, c in (data.get("constraints") or {}).items():
        if name.startswith("tsai_wu") and c.get("value") is not None and c["value"] > 1.0:
            out.append(f"{c.get('description', name)}: Tsai-Wu index {c['value']:.3f} > 1 "
                       "(first-ply failure)")
    return out
