"""Fan diagram: the blade's rotating-frame natural frequencies against rotor speed (issue 6,
frequency placement).

For each flight condition the rotor speed Omega is swept over ``rpm_factors`` times the
condition's rpm with everything else of the condition held (airspeed, air density, the trim
target C_T/sigma -- the thrust then scales with Omega^2 -- or the fixed collective); at each
Omega the steady state is re-solved (Newton on the condition's residual, continued from the
neighbouring speed) and the collective (cantilever) and cyclic (gimbal) systems of
:mod:`rotornlp.stability.linearize` / :mod:`rotornlp.stability.multiblade` give the
oscillatory modes, f = Im(lambda)/(2 pi) (Hz, rotating frame). Modes are named by type and
order at the operating rpm, as frequency placement names them (``rotornlp.stability
.named_mode``: "lag 1" is the lowest-frequency lag mode), and followed across the sweep by
eigenvector correlation (as the placement constraint follows them across designs). Inflow
modes are left out. The integer per-rev lines
f = n Omega/(2 pi) and the operating rpm are drawn; a mode within ``margin`` per rev of a line
at the operating rpm is flagged in the plot.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rotornlp.rotor import ConditionModel
from rotornlp.stability.linearize import collective_system, modes, solve_steady_condition
from rotornlp.stability.multiblade import cyclic_system

#: default rotor-speed factors of the sweep (times the condition's rpm)
RPM_FACTORS = (0.6, 0.7, 0.8, 0.9, 1.0, 1.1)
TYPES = ("flap", "lag", "torsion", "axial")


def condition_at_speed(cm: ConditionModel, omega: float) -> ConditionModel:
    """The condition model at another rotor speed (same geometry, airfoil, inflow states,
    quadrature, airspeed, density and trim target)."""
    return ConditionModel(cm.geometry, cm.airfoil, replace(cm.operating, omega=float(omega)),
                          inflow_states=cm.inflow.radial_counts[0], tip_loss=cm.tip_loss,
                          gauss_points=cm.gauss_points)


def _oscillatory(mode_list):
    return [m for m in mode_list if m["type"] != "inflow" and m["frequency_per_rev"] > 1e-6]


def _names(mode_list, max_order=3) -> dict:
    """{index in mode_list: "type k"} for the first max_order modes of each type."""
    out, counts = {}, {}
    for i, m in enumerate(mode_list):
        counts[m["type"]] = counts.get(m["type"], 0) + 1
        if counts[m["type"]] <= max_order:
            out[i] = f"{m['type']} {counts[m['type']]}"
    return out


def _follow(sweep, reference):
    """Tracks of the modes ``reference`` (indices into sweep[0]) through the sweep: each step
    matched to the last mode found of every track by the Hungarian assignment on 1 - MAC
    (as rotornlp.stability.track_modes), None where a step has fewer modes."""
    from scipy.optimize import linear_sum_assignment

    tracks = [[sweep[0][i]] for i in reference]
    last = [t[0] for t in tracks]
    for step in sweep[1:]:
        cost = np.array([[1 - abs(np.vdot(a["shape"], b["shape"])) ** 2 for b in step]
                         for a in last]).reshape(len(last), len(step))
        rows, cols = linear_sum_assignment(cost)
        found = dict(zip(rows, cols, strict=True))
        for a, track in enumerate(tracks):
            m = step[found[a]] if a in found else None
            track.append(m)
            if m is not None:
                last[a] = m
    return tracks


def fan_diagram(problem, design, model=None, analysis=None, conditions=None,
                rpm_factors=RPM_FACTORS, systems=("collective",),
                max_per_rev: float = 8.0) -> dict:
    """Sweep data of the fan diagram (module docstring): {condition: {"operating_rpm",
    "points": [{"rpm", "factor", system: {"flap 1": {"frequency_hz", "frequency_per_rev",
    "real", "type"}, ...}}]}}. The modes are named by type and order at the operating rpm
    (factor 1, which is always computed) and followed across the sweep by eigenvector
    correlation (rotornlp.stability.track_modes), so a name is one physical mode even where
    the type label of a coupled mode changes; "type" is the label at that speed.
    ``analysis``: a converged analysis of ``design`` (its states start the continuation;
    solved if None). ``systems``: "collective" (cantilever blade) and/or "cyclic" (gimbal)."""
    from rotornlp.analysis import solve_analysis
    from rotornlp.model import RotorModel
    model = model or RotorModel(problem)
    analysis = analysis or solve_analysis(problem, design, model)
    props = model.blade.properties(design)
    mass = float(props.blade_mass)
    factors = sorted({float(f) for f in rpm_factors} | {1.0})
    out = {}
    for name in conditions or list(model.conditions):
        cm = model.conditions[name]
        omega0 = float(cm.operating.omega)
        z0 = np.asarray(analysis.conditions[name].z, dtype=float)
        points = {f: {"rpm": f * omega0 * 30 / np.pi, "factor": f} for f in factors}
        above = [f for f in factors if f >= 1.0]  # starts at 1.0
        below = [1.0] + [f for f in reversed(factors) if f < 1.0]
        for system in systems:
            build = collective_system if system == "collective" else cyclic_system
            start = None
            for branch in (above, below):
                z, sweep = z0, []
                for factor in branch:
                    if factor == 1.0 and start is not None:
                        sweep.append(start)
                        continue
                    cm_f = condition_at_speed(cm, factor * omega0) if factor != 1.0 else cm
                    if factor != 1.0:
                        try:
                            z = solve_steady_condition(cm_f, props.structure, mass, z0=z)
                        except RuntimeError:
                            z = solve_steady_condition(cm_f, props.structure, mass)
                    sweep.append(_oscillatory(modes(build(cm_f, z, props.structure, mass),
                                                    max_per_rev, include_shapes=True)))
                    if factor == 1.0:
                        start = sweep[-1]
                labels = _names(start)
                tracks = _follow(sweep, list(labels))
                for label, track in zip(labels.values(), tracks, strict=True):
                    for factor, m in zip(branch, track, strict=True):
                        if m is None:
                            continue
                        points[factor].setdefault(system, {})[label] = {
                            "frequency_hz": m["frequency_hz"],
                            "frequency_per_rev": m["frequency_per_rev"],
                            "real": m["real"], "type": m["type"]}
        out[name] = {"operating_rpm": omega0 * 30 / np.pi,
                     "points": [points[f] for f in factors]}
    return out


def plot_fan_diagram(data: dict, path, title: str = "", margin: float | None = 0.1,
                     system: str = "collective", max_per_rev: int = 8) -> None:
    """One panel per condition: frequency (Hz) against rpm, the named modes of ``system``
    as lines with markers by type, the integer per-rev lines and the operating rpm."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(data)
    fig, axes = plt.subplots(1, len(names), figsize=(6.5 * len(names), 5.5), squeeze=False)
    colors = {"flap": "tab:blue", "lag": "tab:red", "torsion": "tab:green", "axial": "tab:gray"}
    styles = {1: "-o", 2: "--s", 3: ":^"}
    for ax, name in zip(axes[0], names, strict=True):
        entry = data[name]
        rpm = np.array([p["rpm"] for p in entry["points"]])
        top = 0.0
        labels = sorted({k for p in entry["points"] for k in p.get(system, {})},
                        key=lambda k: (TYPES.index(k.split()[0]), int(k.split()[1])))
        for label in labels:
            t, k = label.split()[0], int(label.split()[1])
            f = np.array([p[system].get(label, {}).get("frequency_hz", np.nan)
                          for p in entry["points"]])
            top = max(top, float(np.nanmax(f)))
            ax.plot(rpm, f, styles.get(k, "-"), color=colors[t], ms=4, label=label)
        r_line = np.array([0.0, rpm.max() * 1.05])
        for n in range(1, max_per_rev + 1):
            if n * rpm.max() / 60 > 1.15 * top:
                break
            ax.plot(r_line, n * r_line / 60, color="0.6", lw=0.7)
            ax.text(r_line[1], n * r_line[1] / 60, f" {n}/rev", fontsize=7, va="center",
                    color="0.4")
        op = entry["operating_rpm"]
        ax.axvline(op, color="k", ls="--", lw=0.9, label=f"operating {op:.0f} rpm")
        if margin:
            near = [p for p in entry["points"] if abs(p["rpm"] - op) < 1e-6]
            for label, m in (near[0].get(system, {}).items() if near else []):
                f = m["frequency_per_rev"]
                if abs(f - round(f)) < margin:
                    ax.plot(op, m["frequency_hz"], "o", mfc="none", mec="m", ms=12, mew=1.5)
                    ax.annotate(f"{label}: {f:.3f}/rev", (op, m["frequency_hz"]),
                                textcoords="offset points", xytext=(8, -10), fontsize=7,
                                color="m")
        ax.set_xlim(0, r_line[1])
        ax.set_ylim(0, 1.1 * top)
        ax.set_xlabel("rotor speed (rpm)")
        ax.set_ylabel("rotating-frame frequency (Hz)")
        ax.set_title(f"{name} ({system} system)")
        ax.legend(fontsize=7, loc="upper left")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fan_markdown(data: dict, system: str = "collective") -> list[str]:
    """Table of the named modes at the operating rpm of each condition (per rev and the
    distance to the nearest integer)."""
    lines = ["| condition | mode | frequency (Hz) | frequency (/rev) | nearest n | "
             "distance (/rev) |", "|---|---|---|---|---|---|"]
    for name, entry in data.items():
        op = entry["operating_rpm"]
        point = min(entry["points"], key=lambda p: abs(p["rpm"] - op))
        for label, m in point.get(system, {}).items():
            f = m["frequency_per_rev"]
            lines.append(f"| {name} | {system} {label} | {m['frequency_hz']:.2f} | {f:.3f} | "
                         f"{round(f)} | {abs(f - round(f)):.3f} |")
    return lines
