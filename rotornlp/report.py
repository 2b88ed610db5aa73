"""Outputs: result.json, report.md and PNG plots (the paper's Figs. 8-11 style).

Everything is written to a temporary name and renamed, so a failed run never leaves a
half-written result behind.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from rotornlp.jsonio import jsonable
from rotornlp.report_design import constraint_lines, design_lines, format_angles

PAPER_BASELINE = {"figure_of_merit": 0.7419, "eta": 0.8213,
                  "tip_elastic_twist_deg": {"hover": 2.8, "cruise": 2.2}}


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_result(out_dir: Path, result: dict) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "result.json"
    _atomic_write(path, json.dumps(jsonable(result), indent=2))
    return path


def _condition_rows(result: dict) -> list[str]:
    rows = ["| quantity | " + " | ".join(result["conditions"]) + " |",
            "|---|" + "---|" * len(result["conditions"])]
    keys = [("collective_deg", "collective at 0.75R (deg)", "{:.3f}"),
            ("CT_sigma", "C_T/sigma", "{:.5f}"), ("CT", "C_T", "{:.6f}"),
            ("CP", "C_P", "{:.6f}"), ("thrust_N", "thrust (N)", "{:.1f}"),
            ("torque_Nm", "torque (N m)", "{:.1f}"), ("power_W", "power (kW)", "{:.1f}"),
            ("figure_of_merit", "figure of merit F_M", "{:.4f}"),
            ("eta", "axial efficiency eta", "{:.4f}"),
            ("alpha_075_deg", "angle of attack at 0.75R (deg)", "{:.3f}"),
            ("tip_elastic_twist_deg", "tip elastic twist (deg)", "{:.3f}")]
    for key, label, fmt in keys:
        cells = []
        for cond in result["conditions"].values():
            value = cond.get(key)
            if value is None:
                cells.append("—")
            else:
                cells.append(fmt.format(value / 1000.0 if key == "power_W" else value))
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return rows


def write_report(out_dir: Path, result: dict) -> Path:
    lines = [f"# rotornlp {result['mode']}: {result.get('problem', '')}", "",
             f"Status: **{result['status']}**.", ""]
    if result.get("objective") is not None:
        lines.append(f"Objective K1 F_M + K2 eta = {result['objective']:.6f}.")
    if "baseline" in result:
        b = result["baseline"]
        lines.append(f"Baseline objective {b['objective']:.6f} (F_M {b['figure_of_merit']:.4f},"
                     f" eta {b['eta']:.4f}); improvement {result['improvement_percent']:.3f}%.")
    if result.get("warnings"):
        lines += ["", "## Warnings", "", "Outside the problem's own limits "
                  "(rotornlp.limits):", ""] + [f"- {text}" for text in result["warnings"]]
    lines += ["", "## Flight conditions", ""] + _condition_rows(result)
    blade = result.get("blade", {})
    if blade:
        lines += ["", "## Blade", "",
                  f"Mass {blade['mass_kg']:.3f} kg, autorotational inertia "
                  f"{blade['autorotational_inertia_kg_m2']:.3f} kg m^2 (one blade)."]

    lines += design_lines(result)
    lines += constraint_lines(result)
    if "kkt" in result:
        k = result["kkt"]["scaled"]
        lines += ["", "## KKT certificate (independent of Ipopt, scaled NLP)", "",
                  f"stationarity {k['stationarity']:.3e}, primal infeasibility "
                  f"{k['primal_infeasibility']:.3e}, complementarity {k['complementarity']:.3e}."]
    lines += _stability_lines(result)
    if result["mode"] == "analysis":
        lines += ["", "## Beside the paper's baseline", "",
                  "| | paper | rotornlp |", "|---|---|---|"]
        h = result["conditions"].get("hover", {})
        c = result["conditions"].get("cruise", {})
        if h.get("figure_of_merit") is not None:
            lines.append(f"| F_M hover | {PAPER_BASELINE['figure_of_merit']} | "
                         f"{h['figure_of_merit']:.4f} |")
        if c.get("eta") is not None:
            lines.append(f"| eta cruise | {PAPER_BASELINE['eta']} | {c['eta']:.4f} |")
        for name, cond in (("hover", h), ("cruise", c)):
            if cond.get("tip_elastic_twist_deg") is not None:
                lines.append(f"| tip elastic twist {name} (deg) | "
                             f"{PAPER_BASELINE['tip_elastic_twist_deg'][name]} | "
                             f"{cond['tip_elastic_twist_deg']:.3f} |")
    lines += ["", "Plots: `inflow.png` (induced inflow, paper Figs. 8-9), `elastic_twist.png`"
              " (paper Figs. 10-11).", ""]
    path = out_dir / "report.md"
    _atomic_write(path, "\n".join(lines))
    return path


def _spectrum_lines(stability: dict) -> list[str]:
    """Verdict over the whole spectrum, unresolved modes, and the real parts with and
    without the structural damping (rotornlp.stability.isolated_rotor_modes)."""
    damping = stability.get("structural_damping")
    lines = []
    if damping:
        lines += ["", f"Structural damping: {100 * (damping['damping_ratio'] or 0):g} % at "
                  f"{damping['reference_frequency_hz'] or 0:g} Hz (stiffness-proportional, "
                  f"mu = {damping['coefficient_s']:.3e} s). Stable without it: "
                  f"{'yes' if stability.get('stable_without_structural_damping') else 'NO'}."]
    rows = []
    for name, entry in stability.items():
        if not isinstance(entry, dict) or "unresolved" not in entry:
            continue
        bare = entry.get("without_structural_damping", {})
        rows.append(f"| {name} | {entry['max_real_part']:+.5f} | "
                    f"{entry['max_real_part_listed']:+.5f} | {entry['unresolved']['count']} | "
                    + (f"{bare['max_real_part']:+.5f} | {bare['max_real_part_resolved']:+.5f} |"
                       if bare else "— | — |"))
    if rows:
        lines += ["", "| condition | max real part, every eigenvalue (1/s) | listed (<= 8/rev) "
                  "| unresolved modes (flagged, counted) | undamped: every | undamped: "
                  "resolved |", "|---|---|---|---|---|---|", *rows]
    return lines


def _stability_lines(result: dict, count: int = 3) -> list[str]:
    """The aeroelastic stability section: the ``count`` least-damped modes of every condition
    and system (cyclic in the rotating frame), whirl flutter, and the stability-constraint
    iterations when there were any."""
    stability = result.get("stability")
    if stability is None:
        return []
    lines = ["", "## Aeroelastic stability", ""]
    if not isinstance(stability, dict):
        return lines + [f"Stability {stability}."]
    lines += [f"Stable: **{'yes' if stability['stable'] else 'NO'}** (required: every real "
              f"part <= {stability['max_real_part_limit']:g} 1/s and whirl flutter above the "
              "requirement speed).", "",
              "| condition | system | real (1/s) | frequency (/rev) | damping ratio | type |",
              "|---|---|---|---|---|---|"]
    for name, entry in stability.items():
        if not isinstance(entry, dict) or "collective" not in entry:
            continue
        for system in ("collective", "cyclic"):
            for m in sorted(entry[system], key=lambda m: -m["real"])[:count]:
                lines.append(f"| {name} | {system} | {m['real']:+.5f} | "
                             f"{m['frequency_per_rev']:.3f} | {m['damping_ratio']:.2e} | "
                             f"{m['type']} |")
    lines += _spectrum_lines(stability)
    whirl = stability.get("whirl_flutter")
    if whirl:
        speed = whirl.get("flutter_speed_kt")
        text = "none in the sweep" if speed is None else f"{speed:.1f} kt"
        lines += ["", f"Whirl flutter speed (sea level): {text}; requirement "
                  f"{whirl['requirement_kt']:.0f} kt: {'met' if whirl['stable'] else 'NOT met'}."]
    elastic = stability.get("whirl_flutter_elastic")
    if elastic and elastic.get("requirement_kt") is not None:
        def kt(value):
            return "none in the sweep" if value is None else f"{value:.1f} kt"
        lines += ["", f"Elastic-blade model: stability boundary {kt(elastic['flutter_speed_kt'])}"
                  f" ({elastic['critical_mode']}), whirl flutter of the wing modes "
                  f"{kt(elastic['whirl_flutter_speed_kt'])} ({elastic['whirl_critical_mode']}); "
                  f"requirement {'met' if elastic['stable'] else 'NOT met'}."]
    rows = stability.get("whirl_elastic")  # the linearized elastic whirl rows (issue 18)
    if rows:
        speeds = rows["airspeeds_kt"]
        lines += ["", f"Elastic-blade modes at {len(speeds)} airspeeds {speeds[0]:g}-"
                  f"{speeds[-1]:g} kt (rows of the stability constraint): largest real part "
                  f"{rows['max_real_part']:+.5f} 1/s ({rows['critical_mode']}, "
                  f"{rows['critical_airspeed_kt']:g} kt)"
                  + (f"; no trim at {', '.join(f'{v:g}' for v in rows['untrimmed_kt'])} kt"
                     if rows["untrimmed_kt"] else "") + "."]
    lines += placement_lines(stability.get("frequency_placement"))
    block = result.get("stability_constraint")
    if block:
        unc = block["unconstrained"]
        lines += ["", f"Stability constraint ({block['method']}): **{block['status']}** -- "
                  f"{block['reason']}. Rows Re(lambda) <= {block['target_real_part']:g} 1/s; "
                  f"reported: {block['reported']}. Unconstrained optimum: objective "
                  f"{unc['objective']:.6f}, largest real part {unc['max_real_part']:+.5f} 1/s.",
                  "", "| NLP solve | accepted | ply (deg) | largest real part (1/s) | "
                  "objective | trust radius | note |", "|---|---|---|---|---|---|---|"]
        for h in block["history"]:
            ply = format_angles(h.get("ply_angle_deg"))
            real = "—" if h.get("max_real_part") is None else f"{h['max_real_part']:+.5f}"
            obj = "—" if h.get("objective") is None else f"{h['objective']:.6f}"
            radius = "—" if h.get("trust_radius") is None else f"{h['trust_radius']:g}"
            lines.append(f"| {h['iteration']} | {'yes' if h['accepted'] else 'no'} | {ply} | "
                         f"{real} | {obj} | {radius} | {h.get('note', '')} |")
    return lines


def placement_lines(placement: dict | None) -> list[str]:
    """The frequency-placement table: each named rotating-frame mode, its frequency (per
    rev), the nearest integer n and the distance |f/Omega - n| against the margin."""
    if not placement:
        return []
    state = "enforced" if placement.get("enforced") else "reported, not enforced"
    missing = [f"{m['condition']} {m['name']}" for m in placement["modes"] if m.get("missing")]
    found_ok = all(m.get("satisfied") for m in placement["modes"] if not m.get("missing"))
    verdict = ("met" if placement["satisfied"] else
               f"not determined: {', '.join(missing)} not found among the modes"
               + ("" if found_ok else "; NOT met by the modes found") if missing else "NOT met")
    lines = ["", f"Frequency placement ({state}; margin {placement['margin_per_rev']:g}/rev): "
             f"**{verdict}**.", "",
             "| condition | mode | frequency (/rev) | frequency (Hz) | nearest integer | "
             "distance (/rev) | met |", "|---|---|---|---|---|---|---|"]
    for m in placement["modes"]:
        if m.get("missing"):
            lines.append(f"| {m['condition']} | {m['name']} | not found | | | | — |")
            continue
        lines.append(f"| {m['condition']} | {m['name']} | {m['frequency_per_rev']:.3f} | "
                     f"{m['frequency_hz']:.3f} | {m['nearest_integer_per_rev']} | "
                     f"{m['distance_per_rev']:.3f} | {'yes' if m['satisfied'] else 'no'} |")
    return lines


def write_plots(out_dir: Path, result: dict, baseline: dict | None = None) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for key, ylabel, fname in (("inflow", "induced inflow lambda (positive down)", "inflow.png"),
                               ("elastic_twist", "elastic twist (deg, nose-up)",
                                "elastic_twist.png")):
        fig, axes = plt.subplots(1, len(result["conditions"]), figsize=(10, 4), squeeze=False)
        for ax, (name, cond) in zip(axes[0], result["conditions"].items(), strict=True):
            data = cond[key]
            yk = "lambda" if key == "inflow" else "deg"
            ax.plot(data["r_R"], data[yk], "-o", ms=3, label=result["mode"])
            if baseline and name in baseline:
                bd = baseline[name][key]
                ax.plot(bd["r_R"], bd[yk], "--", label="baseline")
            ax.set_title(name)
            ax.set_xlabel("r/R")
            ax.set_ylabel(ylabel)
            ax.grid(True, alpha=0.3)
            ax.legend()
        fig.tight_layout()
        path = out_dir / fname
        tmp = out_dir / (fname + ".tmp.png")
        fig.savefig(tmp, dpi=110)
        plt.close(fig)
        os.replace(tmp, path)
        paths.append(path)
    return paths
