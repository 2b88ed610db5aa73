"""Stability results of the XV-15 problem (issue 6): run from the repository root,

    /work/venv/bin/python results/make_stability.py

Writes results/stability.json (baseline and ply-only optimum post-checks, ply-angle sweep,
whirl-flutter sweep), results/stability.md, results/stability_ply_sweep.png (damping of the
least-damped collective and cyclic modes, hover and cruise, versus ply angle, modes tracked by
eigenvector correlation) and results/stability_whirl.png (damping ratio versus airspeed of the
whirl modes of the baseline on the XV-15 wing, sea level). About 4 minutes on 2 cores.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornlp.analysis import solve_analysis  # noqa: E402
from rotornlp.blade import baseline_design  # noqa: E402
from rotornlp.model import RotorModel  # noqa: E402
from rotornlp.problem import load_problem  # noqa: E402
from rotornlp.stability import (  # noqa: E402
    collective_system,
    cyclic_system,
    modes,
    public,
    stability_check,
    track_modes,
)
from rotornlp.stability.whirl import (  # noqa: E402
    KT,
    thrust_schedule,
    xv15_whirl_model,
)

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"
PLY_SWEEP_DEG = np.arange(-25.0, 25.1, 5.0)
TRACKED = 6


def _least(mode_list, count=3):
    return sorted(public(mode_list), key=lambda m: -m["real"])[:count]


def ply_sweep(problem, model):
    """Modes of each system at each ply angle (shapes kept for tracking). The steady states
    by Newton from the rigid-blade guess, and where that fails from the converged states of
    the neighbouring angle (continuation, from +25 deg down); the angles where neither
    converges end the sweep there. Returns (the angles swept, the tracks, the angles with no
    converged steady state)."""
    base = baseline_design(problem)
    steps, angles, failed, previous = [], [], [], None
    for ply in PLY_SWEEP_DEG[::-1]:
        design = replace(base, ply_angle=float(np.radians(ply)))
        analysis = solve_analysis(problem, design, model)
        if not analysis.converged and previous is not None:
            analysis = solve_analysis(problem, design, model, initial_states=previous)
        if not analysis.converged:
            failed = [float(a) for a in PLY_SWEEP_DEG if a <= ply]
            print(f"  ply {ply:+.0f} deg: no converged steady state; sweep ends", flush=True)
            break
        previous = {n: c.z for n, c in analysis.conditions.items()}
        angles.insert(0, float(ply))
        props = model.blade.properties(design)
        mass = float(props.blade_mass)
        entry = {}
        for name, cm in model.conditions.items():
            z = analysis.conditions[name].z
            entry[(name, "collective")] = modes(collective_system(cm, z, props.structure, mass),
                                                include_shapes=True)
            entry[(name, "cyclic")] = modes(cyclic_system(cm, z, props.structure, mass),
                                            include_shapes=True)
        steps.insert(0, entry)
        print(f"  ply {ply:+.0f} deg done", flush=True)
    out = {}
    for key in steps[0]:
        first = steps[0][key]
        order = np.argsort([-m["real"] for m in first])
        # the least damped modes at the first ply angle, plus those at the last one
        last = steps[-1][key]
        tracks = track_modes([s[key] for s in steps], reference=list(order[:TRACKED]))
        out["/".join(key)] = {
            "tracks": [[{k: m[k] for k in ("real", "imag", "frequency_per_rev",
                                            "damping_ratio", "type")} for m in t]
                       for t in tracks],
            "max_real_part": [max(m["real"] for m in s[key]) for s in steps],
            "least_damped_at_last": _least(last, 1),
        }
    return angles, out, failed


def whirl_sweep(problem, model, design, analysis, speeds_kt):
    props = model.blade.properties(design)
    whirl = xv15_whirl_model(problem, props, design)
    fast = max(problem.conditions, key=lambda c: c.airspeed)
    schedule = thrust_schedule(analysis.conditions[fast.name].outputs["thrust_N"],
                               fast.density, fast.airspeed, whirl.density)
    rows = []
    previous = None
    for v in speeds_kt:
        lam = whirl.eigenvalues(v * KT, schedule(v * KT))
        lam = lam[lam.imag > 1e-6]
        if previous is None:
            lam = lam[np.argsort(lam.imag)]
        else:  # greedy nearest-neighbour continuation of each branch
            chosen = []
            pool = list(lam)
            for p in previous:
                k = int(np.argmin([abs(x - p) for x in pool]))
                chosen.append(pool.pop(k))
            lam = np.array(chosen)
        previous = lam
        rows.append({"airspeed_kt": float(v), "collective_deg": float(np.degrees(
            whirl.info["collective"])), "thrust_N": float(schedule(v * KT)),
            "eigenvalues": [[float(x.real), float(x.imag)] for x in lam]})
    return rows


def plot_ply(sweep, angles, path):
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    for ax, key in zip(axes.ravel(), ("hover/collective", "hover/cyclic",
                                      "cruise/collective", "cruise/cyclic"), strict=True):
        for track in sweep[key]["tracks"]:
            zeta = [m["damping_ratio"] for m in track]
            label = f"{track[0]['type']} {track[0]['frequency_per_rev']:.2f}/rev"
            ax.plot(angles, zeta, marker="o", ms=3, label=label)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_title(key.replace("/", ", "))
        ax.set_ylabel("damping ratio")
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.legend(fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("ply angle (deg)")
    fig.suptitle("XV-15 composite blade: least-damped modes vs ply angle "
                 "(cyclic: rotating frame, gimbal pinned)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_whirl(rows, flutter_kt, path, requirement_kt=360.0):
    fig, ax = plt.subplots(figsize=(8, 5))
    branches = len(rows[0]["eigenvalues"])
    speeds = [r["airspeed_kt"] for r in rows]
    for b in range(branches):
        lam = [complex(*r["eigenvalues"][b]) for r in rows]
        zeta = [-x.real / abs(x) for x in lam]
        ax.plot(speeds, zeta, label=f"{abs(lam[0].imag) / (2 * np.pi):.2f} Hz at "
                f"{speeds[0]:.0f} kt")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.axvline(requirement_kt, color="r", ls="--", label=f"{requirement_kt:.0f} kt requirement")
    if flutter_kt:
        ax.axvline(flutter_kt, color="m", ls=":", label=f"flutter {flutter_kt:.0f} kt")
    ax.set_xlabel("airspeed (kt), sea level")
    ax.set_ylabel("damping ratio")
    ax.set_ylim(-0.05, 0.3)
    ax.set_title("Whirl flutter: baseline rotor on the XV-15 wing (rigid blades, gimbal)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def markdown(result):
    lines = ["# Stability of the XV-15 composite blade (issue 6)", "",
             "Generated by `results/make_stability.py`. Cyclic modes in the rotating frame "
             "(gimbal pinned in flap at the rotor centre, rigid hub segment to the root "
             "cut-out); real parts in 1/s.", ""]
    for label in ("baseline", "ply_optimum"):
        entry = result.get(label)
        if not entry:
            continue
        lines += [f"## {label} (ply angle {entry['ply_deg']:.2f} deg)", "",
                  f"stable: {entry['stability']['stable']}", "",
                  "| condition | system | real | freq (/rev) | damping | type |",
                  "|---|---|---|---|---|---|"]
        for cond in ("hover", "cruise"):
            for system in ("collective", "cyclic"):
                for m in _least(entry["stability"][cond][system], 3):
                    lines.append(f"| {cond} | {system} | {m['real']:.4f} | "
                                 f"{m['frequency_per_rev']:.3f} | {m['damping_ratio']:.4f} | "
                                 f"{m['type']} |")
        wf = entry["stability"]["whirl_flutter"]
        lines += ["", f"whirl flutter speed: {wf['flutter_speed_kt']} kt "
                  f"(requirement {wf['requirement_kt']:.0f} kt, stable {wf['stable']})", ""]
        fp = entry["stability"].get("frequency_placement")
        if fp:
            lines += [f"frequency placement (problem file's set, margin {fp['margin_per_rev']:g}"
                      f"/rev, {'enforced' if fp['enforced'] else 'reported only'}): satisfied "
                      f"{fp['satisfied']}", "",
                      "| condition | mode | freq (/rev) | nearest n | distance (/rev) |",
                      "|---|---|---|---|---|"]
            for m in fp["modes"]:
                lines.append(f"| {m['condition']} | {m['name']} | "
                             f"{m.get('frequency_per_rev', float('nan')):.3f} | "
                             f"{m.get('nearest_integer_per_rev')} | "
                             f"{m.get('distance_per_rev', float('nan')):.3f} |")
            lines.append("")
    lines += ["## Ply-angle sweep: largest real part (1/s)", "",
              "| ply (deg) | " + " | ".join(result["ply_sweep"]) + " |",
              "|---|" + "---|" * len(result["ply_sweep"])]
    for k, ply in enumerate(result["ply_sweep_deg"]):
        lines.append(f"| {ply:+.0f} | " + " | ".join(
            f"{v['max_real_part'][k]:+.4f}" for v in result["ply_sweep"].values()) + " |")
    failed = result.get("ply_sweep_not_converged_deg") or []
    if failed:
        lines += ["", "No converged steady state at ply " + ", ".join(f"{a:+.0f}" for a in
                  failed) + " deg (Newton from the rigid-blade guess and from the next "
                  "angle's states): the sweep ends there."]
    lines.append("")
    return "\n".join(lines) + "\n"


INPUTS = ("stability.json",)
OUTPUT = "stability.md"


def render(data: dict) -> str:
    """stability.md from stability.json (nothing solved)."""
    return markdown(data)


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """Post-checks, ply sweep and whirl sweep into out/stability.json and the two figures."""
    t0 = time.perf_counter()
    out = Path(out)
    problem = load_problem(PROBLEM)
    model = RotorModel(problem)
    result = {}
    base = baseline_design(problem)
    analysis = solve_analysis(problem, base, model)
    result["baseline"] = {"ply_deg": float(np.degrees(base.ply_angle)),
                          "stability": stability_check(problem, base, model, analysis)}
    print("baseline done", flush=True)
    studies = HERE / "sand_studies.json"
    if studies.exists():
        study = json.loads(studies.read_text()).get("ply_both", {})
        if study.get("status") == "optimal":
            design = replace(base, ply_angle=float(np.radians(study["ply_deg"])))
            an = solve_analysis(problem, design, model)
            result["ply_optimum"] = {"ply_deg": study["ply_deg"],
                                     "source": "results/sand_studies.json ply_both",
                                     "stability": stability_check(problem, design, model, an)}
            print("ply optimum done", flush=True)
    angles, tracks, failed = ply_sweep(problem, model)
    result["ply_sweep_deg"] = angles
    result["ply_sweep"] = tracks
    result["ply_sweep_not_converged_deg"] = failed
    speeds = np.arange(100.0, 500.1, 10.0)
    result["whirl_sweep"] = whirl_sweep(problem, model, base, analysis, speeds)
    (out / "stability.json").write_text(json.dumps(result, indent=1))
    plot_ply(result["ply_sweep"], result["ply_sweep_deg"], out / "stability_ply_sweep.png")
    plot_whirl(result["whirl_sweep"],
               result["baseline"]["stability"]["whirl_flutter"]["flutter_speed_kt"],
               out / "stability_whirl.png")
    print(f"done in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
