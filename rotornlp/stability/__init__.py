"""Aeroelastic stability of the rotor: perturbation equations from the CasADi Jacobians of the
dynamic residuals (linearize), multiblade coordinates (multiblade), whirl flutter (whirl), and
the post-check :func:`stability_check` that run.py puts into result.json as ``"stability"``.

Result layout (issue 6)::

    {"hover": {"collective": [modes], "cyclic": [modes], "max_real_part": float},
     "cruise": {...},
     "whirl_flutter": {"flutter_speed_kt", "requirement_kt", "stable", ...},
     "stable": bool}

each mode {"real" (1/s), "imag" (rad/s), "frequency_hz", "frequency_per_rev",
"distance_to_integer_per_rev", "damping_ratio", "type", "frame"}; cyclic modes are reported in
the rotating frame (the paper's multiblade form; fixed-frame frequencies are |imag -+ Omega|).
"""

from __future__ import annotations

import numpy as np

from rotornlp.ipopt_monitor import check_interrupt
from rotornlp.stability.fan import fan_diagram
from rotornlp.stability.linearize import (
    LinearSystem,
    collective_matrices,
    collective_system,
    eigenvalue_sensitivity,
    least_damped,
    modes,
    public,
    solve_steady_condition,
    track_modes,
)
from rotornlp.stability.multiblade import cyclic_matrices, cyclic_system
from rotornlp.stability.whirl import (
    flutter_speed,
    thrust_schedule,
    xv15_whirl_model,
)

__all__ = ["LinearSystem", "collective_matrices", "collective_system", "cyclic_matrices",
           "cyclic_system", "eigenvalue_sensitivity", "least_damped", "modes", "public",
           "solve_steady_condition", "track_modes", "stability_check", "isolated_rotor_modes",
           "whirl_flutter_check", "named_mode", "frequency_placement_report", "fan_diagram"]


def named_mode(mode_list, mode_type: str, order: int):
    """Index in ``mode_list`` (modes() order: by frequency) of the ``order``-th oscillatory
    mode (frequency > 0) of type ``mode_type`` -- the mode naming of frequency placement,
    "lag 1" = the lowest-frequency lag mode; None if there are fewer."""
    count = 0
    for i, m in enumerate(mode_list):
        if m["type"] == mode_type and m["frequency_per_rev"] > 1e-6:
            count += 1
            if count == order:
                return i
    return None


def placement_entry(condition: str, spec, mode, margin: float) -> dict:
    """One frequency-placement line: the mode's rotating-frame frequency (per rev), the
    nearest integer n and the distance |f/Omega - n|, satisfied if >= margin."""
    name = f"{spec[0]} {spec[1]} {spec[2]}"
    if mode is None:
        return {"condition": condition, "name": name, "missing": True, "satisfied": False}
    f = float(mode["frequency_per_rev"])
    n = int(np.round(f))
    return {"condition": condition, "name": name, "frequency_per_rev": f,
            "frequency_hz": mode["frequency_hz"], "real": mode["real"],
            "nearest_integer_per_rev": n, "distance_per_rev": abs(f - n),
            "satisfied": bool(abs(f - n) >= margin)}


def frequency_placement_report(problem, entries: dict) -> dict | None:
    """The ``"frequency_placement"`` block of the post-check from the modes of each condition
    (``entries``: condition -> {"collective": modes, "cyclic": modes}); modes named by type
    and order (:func:`named_mode`; the sequential constraint follows them by eigenvector
    instead). None when the problem has no constraints.frequency_placement."""
    fp = problem.constraints.frequency_placement
    if fp is None:
        return None
    lines = []
    for cond in fp.conditions:
        for spec in fp.modes:
            mode_list = entries[cond][spec[0]]
            k = named_mode(mode_list, spec[1], spec[2])
            lines.append(placement_entry(cond, spec, None if k is None else mode_list[k],
                                         fp.margin_per_rev))
    return {"margin_per_rev": fp.margin_per_rev, "enforced": fp.enforce, "modes": lines,
            "satisfied": all(x["satisfied"] for x in lines)}


def _with_placement(mode_list):
    for m in mode_list:
        m["distance_to_integer_per_rev"] = float(
            m["frequency_per_rev"] - np.round(m["frequency_per_rev"]))
    return mode_list


def _compact(mode, system_name):
    return {"system": system_name, "real": mode["real"], "imag": mode["imag"],
            "frequency_per_rev": mode["frequency_per_rev"], "type": mode["type"],
            "nodes": mode.get("nodes"), "resolved": mode.get("resolved", True)}


def _spectrum_summary(systems_modes) -> dict:
    """Verdict quantities over EVERY finite eigenvalue of the systems
    [(name, LinearSystem, listed modes)]: the largest real part, and the modes the mesh
    does not resolve (linearize.resolution), listed and counted (they count in the verdict)."""
    unresolved, largest = [], -np.inf
    for system_name, system, listed in systems_modes:
        largest = max(largest, system.info["max_real_part_all"])
        unresolved += [_compact(m, system_name) for m in listed if not m["resolved"]]
        unresolved += [{"system": system_name, **m} for m in system.info["above_limit"]
                       if not m["resolved"]]
    unresolved.sort(key=lambda m: -m["real"])
    return {"max_real_part": float(largest), "unresolved": {
        "count": len(unresolved),
        "max_real_part": max((m["real"] for m in unresolved), default=None),
        "criterion": "more than n_elements/4 sign changes of the dominant motion "
                     "(rotornlp.stability.linearize.resolution); counted in the verdict",
        "modes": unresolved}}


def isolated_rotor_modes(model, name, z, blade_props, max_per_rev=8.0, systems=None,
                         undamped=True):
    """Collective and cyclic modes of one converged condition (see module docstring).
    ``systems``: an optional dict that receives {(name, 'collective' | 'cyclic'):
    (LinearSystem, modes with shapes and eigenvectors)} (rotornlp.stability.constraint).

    "max_real_part" is the largest real part of EVERY finite eigenvalue of both systems (the
    listed modes up to max_per_rev and the rest, "spectrum_above_limit"; a numerically
    neutral one, |Re| <= linearize.NEUTRAL_RELATIVE |lambda|, as 0); "unresolved" flags
    the modes the element mesh does not resolve (they still count). With structural damping
    (BladeStructure.damping > 0) and ``undamped``, "without_structural_damping" gives the
    same verdict quantities and the least-damped modes of the undamped perturbation
    equations (the paper's model)."""
    cm = model.conditions[name]
    mass = float(blade_props.blade_mass)
    structure = blade_props.structure
    bare_too = undamped and float(structure.damping) > 0
    if bare_too:  # damped and undamped pencils from one graph each (mu a symbol)
        (coll, coll_bare), (cyc, cyc_bare) = (
            build(cm, z, structure, mass, dampings=(float(structure.damping), 0.0))
            for build in (collective_system, cyclic_system))
    else:
        coll = collective_system(cm, z, structure, mass)
        cyc = cyclic_system(cm, z, structure, mass)
    coll_full = modes(coll, max_per_rev, include_shapes=systems is not None)
    cyc_full = modes(cyc, max_per_rev, include_shapes=systems is not None)
    if systems is not None:
        systems[(name, "collective")] = (coll, coll_full)
        systems[(name, "cyclic")] = (cyc, cyc_full)
    coll_modes = _with_placement(public(coll_full))
    cyc_modes = _with_placement(public(cyc_full))
    summary = _spectrum_summary([("collective", coll, coll_modes), ("cyclic", cyc, cyc_modes)])
    out = {"collective": coll_modes, "cyclic": cyc_modes,
           "max_real_part": summary["max_real_part"],
           "max_real_part_listed": max([m["real"] for m in coll_modes + cyc_modes],
                                       default=0.0),
           "unresolved": summary["unresolved"],
           "hub_moment_a2_Nm": cyc.info["hub_moment_a2_Nm"],
           "spectrum_above_limit": {"collective": {k: coll.info[k] for k in (
               "modes_above_limit", "max_real_part_above_limit",
               "max_relative_real_part_above_limit", "numerically_neutral")},
               "cyclic": {k: cyc.info[k] for k in (
               "modes_above_limit", "max_real_part_above_limit",
               "max_relative_real_part_above_limit", "numerically_neutral")}}}
    if bare_too:
        pairs = [(label, system, modes(system, max_per_rev))
                 for label, system in (("collective", coll_bare), ("cyclic", cyc_bare))]
        bare_summary = _spectrum_summary(pairs)
        listed = [_compact(m, label) for label, _, ms in pairs for m in ms]
        out["without_structural_damping"] = {
            "max_real_part": bare_summary["max_real_part"],
            "max_real_part_listed": max((m["real"] for m in listed), default=0.0),
            "max_real_part_resolved": max((m["real"] for m in listed if m["resolved"]),
                                          default=0.0),
            "least_damped": sorted(listed, key=lambda m: -m["real"])[:4],
            "unresolved_count": bare_summary["unresolved"]["count"]}
    return out


def whirl_flutter_check(problem, blade_props, design, analysis, data=None):
    """Flutter speed (kt) of the design's rotor on the wing/pylon of the problem's
    whirl_flutter block (``data``: a rotornlp.problem.WhirlFlutter instead), with the thrust
    of the fastest axial-flight condition scaled by dynamic pressure. Without the block (or
    an axial-flight condition) whirl flutter is not checked (stable, with a note)."""
    data = data if data is not None else problem.whirl_flutter
    if data is None:
        return {"flutter_speed_kt": None, "requirement_kt": None, "stable": True,
                "note": "no whirl_flutter block in the problem: whirl flutter not checked"}
    fast = max(problem.conditions, key=lambda c: c.airspeed)
    if fast.airspeed <= 0:
        return {"flutter_speed_kt": None, "requirement_kt": data.requirement_kt,
                "stable": True, "note": "no axial-flight condition: whirl flutter not checked"}
    model = xv15_whirl_model(problem, blade_props, design, data)
    thrust = analysis.conditions[fast.name].outputs["thrust_N"]
    schedule = thrust_schedule(thrust, fast.density, fast.airspeed, model.density)
    speed, sweep = flutter_speed(model, schedule, v_min_kt=data.sweep_min_kt,
                                 v_max_kt=data.sweep_max_kt, step_kt=data.sweep_step_kt,
                                 tol_kt=data.sweep_tolerance_kt)
    return {
        "flutter_speed_kt": speed,
        "requirement_kt": data.requirement_kt,
        "stable": bool(speed is None or speed >= data.requirement_kt),
        "sweep": [{"airspeed_kt": float(v), "max_real_part": float(g)} for v, g in sweep],
        "model": "rigid-blade gimballed rotor on 3 wing modes (rotornlp.stability.whirl)",
    }


def stability_check(problem, design=None, model=None, analysis=None, whirl=True,
                    max_per_rev=8.0, systems=None, undamped=True, progress=None,
                    whirl_elastic=None) -> dict:
    """The ``"stability"`` dict of result.json for a design (default: the baseline); solves
    the analysis if none is given. stable: EVERY finite eigenvalue (listed or above
    max_per_rev, resolved by the mesh or not) has a real part <=
    constraints.stability.max_real_part and the flutter speed meets the requirement;
    "stable_without_structural_damping" the same verdict for the perturbation equations
    without constraints.stability.structural_damping (computed when ``undamped`` and the
    damping is not 0; else it equals "stable").
    ``systems``: see :func:`isolated_rotor_modes`. ``progress``: a function printing a
    line per phase (each condition's eigenanalysis, whirl flutter). whirl_elastic: also the
    elastic-blade whirl-flutter post-check (rotornlp.stability.whirl_elastic, ~2-3 min), entry
    ``"whirl_flutter_elastic"``; its stability boundary below the requirement makes the
    design unstable (same honesty rule as the rigid model's flutter speed). Default: the
    problem file's whirl_flutter.elastic_blades (false)."""
    from rotornlp.analysis import solve_analysis
    from rotornlp.blade import baseline_design
    from rotornlp.model import RotorModel

    model = model or RotorModel(problem)
    design = design or baseline_design(problem)
    analysis = analysis or solve_analysis(problem, design, model)
    if not analysis.converged:
        raise RuntimeError("stability needs a converged steady state")
    blade_props = model.blade.properties(design)
    limit = problem.constraints.stability_max_real_part
    out = {}
    stable = True
    stable_bare = True
    for name in model.conditions:
        check_interrupt()  # Ctrl-C deferred by an optimization (rotornlp.ipopt_monitor)
        if progress:
            progress(f"  stability: {name}: collective and cyclic eigenvalues")
        entry = isolated_rotor_modes(model, name, analysis.conditions[name].z, blade_props,
                                     max_per_rev, systems, undamped)
        stable = stable and entry["max_real_part"] <= limit
        bare = entry.get("without_structural_damping", entry)
        stable_bare = stable_bare and bare["max_real_part"] <= limit
        out[name] = entry
    if whirl:
        check_interrupt()
        if progress:
            progress("  stability: whirl flutter of the proprotor on the wing (airspeed sweep)")
        out["whirl_flutter"] = whirl_flutter_check(problem, blade_props, design, analysis)
        stable = stable and out["whirl_flutter"]["stable"]
        stable_bare = stable_bare and out["whirl_flutter"]["stable"]
    if whirl_elastic is None:
        whirl_elastic = bool(whirl and problem.whirl_flutter is not None and
                             problem.whirl_flutter.elastic_blades)
    if whirl_elastic:
        from rotornlp.stability.whirl_elastic import elastic_whirl_flutter_check

        if progress:
            progress("  stability: whirl flutter with elastic blades (airspeed sweep)")

        out["whirl_flutter_elastic"] = elastic_whirl_flutter_check(problem, blade_props,
                                                                   analysis)
        stable = stable and out["whirl_flutter_elastic"]["stable"]
    out["stable"] = bool(stable)
    out["max_real_part_limit"] = limit
    c = problem.constraints
    out["structural_damping"] = {
        "coefficient_s": float(c.structural_damping), "damping_ratio": c.structural_damping_ratio,
        "reference_frequency_hz": c.structural_damping_frequency_hz,
        "model": "stiffness-proportional (Kelvin-Voigt) on the beam's section loads, "
                 "rotornlp.beam.model; constraints.stability.structural_damping"}
    out["stable_without_structural_damping"] = bool(stable_bare)
    placement = frequency_placement_report(problem, out)
    if placement is not None:
        out["frequency_placement"] = placement
    return out
