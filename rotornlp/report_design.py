"""report.md's design and constraint sections and the design figure (design.png).

* :func:`design_lines`: the design of the result as a table, one row per element (built-in
  twist relative to 0.75R, box width and height, wall thicknesses, non-structural mass) and
  the ply angle(s), with units;
* :func:`constraint_lines`: every inequality of the NLP with its value, limit, margin and
  units in engineering form (angles in deg; blade mass and autorotational inertia as the
  quantity itself, not the NLP's relative row), the margin positive when satisfied;
* :func:`write_design_plot`: design.png -- the box inside the airfoil envelope at the root,
  the middle and the tip element (to scale, in the chord frame), the built-in twist, the box
  dimensions and the walls and non-structural mass along the span.

The section geometry (chord, t/c, box centre) comes from the result's ``geometry`` block.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np


def format_angles(value, digits: int = 3) -> str:
    """A result's ply_angle_deg for a table: '—' (none), '5.000' (one angle) or
    '[-5.000, 5.000]' (a layup with several design angles)."""
    if value is None:
        return "—"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(f"{v:.{digits}f}" for v in value) + "]"
    return f"{value:.{digits}f}"


def design_lines(result: dict) -> list[str]:
    design = result.get("design")
    if not design:
        return []
    r_R = (result.get("geometry") or result.get("blade") or {}).get("r_R")
    n = len(design["twist_deg"])
    r_R = r_R if r_R and len(r_R) == n else [None] * n
    lines = ["", "## Design", "",
             f"Ply angle: {format_angles(design.get('ply_angle_deg'))} deg.", "",
             "| element | r/R | built-in twist (deg, rel. 0.75R) | box width (mm) | "
             "box height (mm) | wall t_h (mm) | wall t_v (mm) | non-structural mass (kg/m) |",
             "|---|---|---|---|---|---|---|---|"]
    for i in range(n):
        r = "—" if r_R[i] is None else f"{r_R[i]:.4f}"
        lines.append(
            f"| {i} | {r} | {design['twist_deg'][i]:.3f} | "
            f"{1e3 * design['box_width_m'][i]:.2f} | {1e3 * design['box_height_m'][i]:.2f} | "
            f"{1e3 * design['wall_thickness_horizontal_m'][i]:.3f} | "
            f"{1e3 * design['wall_thickness_vertical_m'][i]:.3f} | "
            f"{design['nonstructural_mass_kg_m'][i]:.3f} |")
    lines += ["", "Figure: `design.png` (box inside the airfoil at three stations, twist, box "
              "dimensions, walls and non-structural mass)."]
    return lines


def geometry_lines(result: dict) -> list[str]:
    """Per element: the thin-wall ratios t_h/H and t_v/W against their limit and the smallest
    box-inside-airfoil margin (mm, skin clearance deducted), computed from the design and the
    geometry block by rotornlp.section.geometry (not read back from the NLP)."""
    design, geometry = result.get("design"), result.get("geometry")
    if not design or not geometry or "box_clearance_m" not in geometry:
        return []
    from rotornlp.section.geometry import box_inside_airfoil_margins, thin_wall_ratios

    w, h = np.asarray(design["box_width_m"]), np.asarray(design["box_height_m"])
    t_h = np.asarray(design["wall_thickness_horizontal_m"])
    t_v = np.asarray(design["wall_thickness_vertical_m"])
    ratios = np.atleast_2d(thin_wall_ratios(w, h, t_h, t_v))
    margins = np.atleast_2d(box_inside_airfoil_margins(
        w, h, np.asarray(geometry["box_center_x2_m"]), np.asarray(geometry["chord_m"]),
        np.asarray(geometry["thickness_ratio"]), clearance=geometry["box_clearance_m"]))
    limit = geometry.get("thin_wall_ratio_max")
    text = "—" if limit is None else f"{limit:g}"
    lines = ["", f"Section geometry per element (thin-wall limit {text}; box margin: the "
             f"smallest of the four corner and edge margins, clearance "
             f"{1e3 * geometry['box_clearance_m']:g} mm deducted, >= 0 inside):", "",
             "| element | t_h/H (-) | t_v/W (-) | box margin (mm) |", "|---|---|---|---|"]
    for i in range(len(w)):
        lines.append(f"| {i} | {ratios[i, 0]:.4f} | {ratios[i, 1]:.4f} | "
                     f"{1e3 * float(np.min(margins[i])):.2f} |")
    return lines


def tsai_wu_lines(result: dict) -> list[str]:
    """Tsai-Wu index along the span (largest over plies and contour points) per condition."""
    conditions = {n: c["tsai_wu_max"] for n, c in (result.get("conditions") or {}).items()
                  if c and c.get("tsai_wu_max")}
    if not conditions:
        return []
    r_R = (result.get("geometry") or {}).get("r_R")
    lines = ["", "Tsai-Wu index along the span (largest over plies and contour points; the "
             "NLP constrains the element(s) of constraints.tsai_wu_elements; limit 1):", "",
             "| element | r/R | " + " | ".join(conditions) + " |",
             "|---|---|" + "---|" * len(conditions)]
    for i in range(len(next(iter(conditions.values())))):
        r = f"{r_R[i]:.4f}" if r_R and i < len(r_R) else "—"
        lines.append(f"| {i} | {r} | " + " | ".join(f"{v[i]:.4f}" for v in conditions.values())
                     + " |")
    return lines


def _row(name: str, c: dict, result: dict) -> tuple[str, str, str, str, str]:
    """(description, value, limit, margin, unit) of one constraint block, engineering units;
    margin > 0 when satisfied."""
    value, limit = c.get("value"), c.get("limit")
    blade = result.get("blade") or {}
    if name == "blade_mass" and "mass_kg" in blade:
        v, lim = blade["mass_kg"], limit
        return "blade mass <= m_ref", f"{v:.3f}", f"{lim:.3f}", f"{lim - v:+.3f}", "kg"
    if name == "autorotational_inertia" and "autorotational_inertia_kg_m2" in blade:
        v, lim = blade["autorotational_inertia_kg_m2"], limit
        return ("autorotational inertia >= I_A,ref", f"{v:.3f}", f"{lim:.3f}",
                f"{v - lim:+.3f}", "kg m^2")
    if name.startswith("alpha_span_") and value is not None and limit is not None:
        v, lim = math.degrees(value), math.degrees(limit)
        return (f"{name[11:]}: angle of attack at every station <= limit", f"{v:.3f}",
                f"{lim:.3f}", f"{lim - v:+.3f}", "deg")
    if name.startswith("alpha_075_"):
        v, lim = math.degrees(value), math.degrees(limit)
        return (f"{name[10:]}: angle of attack at 0.75R <= limit", f"{v:.3f}", f"{lim:.3f}",
                f"{lim - v:+.3f}", "deg")
    if name == "box_inside_airfoil":
        v = 1e3 * value
        return ("box corners inside the airfoil, worst margin >= 0", f"{v:.3f}", "0",
                f"{v:+.3f}", "mm")
    if name == "twist_reference":
        return "built-in twist at 0.75R held", f"{math.degrees(value):.3g}", "0", "—", "deg"
    unit = "N m" if name.startswith("shaft_torque") else "—"
    text = c.get("description") or name
    if value is None or limit is None:
        return text, "—" if value is None else f"{value:.6g}", "—", "—", unit
    return text, f"{value:.6g}", f"{limit:.6g}", f"{limit - value:+.6g}", unit


def constraint_lines(result: dict) -> list[str]:
    constraints = result.get("constraints")
    if not constraints:
        return []
    lines = ["", "## Constraints", "",
             "Every inequality of the NLP at its worst row (per-element rows: the worst "
             "element); margin = distance to the limit, positive when satisfied.", "",
             "| constraint | value | limit | margin | unit | active |",
             "|---|---|---|---|---|---|"]
    for name, c in constraints.items():
        text, value, limit, margin, unit = _row(name, c, result)
        if c.get("where"):  # a block of many rows: its worst row
            value += f" at {c['where']}"
        elif c.get("location"):
            value += f" at {c['location']}"
        active = "yes" if c.get("active") else ""
        if c.get("active_rows"):
            active += f" ({c['active_rows']} rows)"
        lines.append(f"| {text} | {value} | {limit} | {margin} | {unit} | {active} |")
    return lines + geometry_lines(result) + tsai_wu_lines(result)


def _station_panel(ax, result: dict, geometry: dict) -> None:
    from rotornlp.section.geometry import airfoil_half_thickness, box_chord_fractions

    design = result["design"]
    n = len(design["twist_deg"])
    x = np.linspace(0.0, 1.0, 121)
    for k, i in enumerate(sorted({0, n // 2, n - 1})):
        chord, tc = geometry["chord_m"][i], geometry["thickness_ratio"][i]
        offset = -0.25 * k  # stations stacked (m)
        y = np.asarray(airfoil_half_thickness(x, chord, tc), dtype=float).ravel()
        line = ax.plot(x * chord, offset + y, "-", lw=1)[0]
        ax.plot(x * chord, offset - y, "-", lw=1, color=line.get_color())
        front, rear = (float(v) for v in box_chord_fractions(
            design["box_width_m"][i], geometry["box_center_x2_m"][i], chord))
        h = 0.5 * design["box_height_m"][i]
        ax.plot(np.array([front, rear, rear, front, front]) * chord,
                offset + np.array([h, h, -h, -h, h]), "-", lw=1.5, color="k")
        ax.text(chord * 1.02, offset, f"element {i}\nr/R {geometry['r_R'][i]:.2f}",
                fontsize=7, va="center")
    ax.set_aspect("equal")
    ax.set_xlabel("chordwise position from the leading edge (m)")
    ax.set_ylabel("thickness (m), stations offset")
    ax.set_title("box inside the airfoil (root, middle, tip)")


def write_design_plot(out_dir: Path, result: dict, baseline: dict | None = None) -> Path | None:
    """design.png of an optimum or analysis with a design and a geometry block."""
    design, geometry = result.get("design"), result.get("geometry")
    if not design or not geometry:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = np.asarray(geometry["r_R"])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    _station_panel(axes[0, 0], result, geometry)
    ax = axes[0, 1]
    ax.plot(r, design["twist_deg"], "-o", ms=3, label=result["mode"])
    if baseline:
        ax.plot(r, baseline["twist_deg"], "--", label="baseline")
    ax.set_ylabel("built-in twist rel. 0.75R (deg)")
    ax.set_title(f"twist; ply angle {format_angles(design.get('ply_angle_deg'), 2)} deg")
    ax = axes[1, 0]
    for key, label in (("box_width_m", "box width"), ("box_height_m", "box height")):
        line = ax.plot(r, 1e3 * np.asarray(design[key]), "-o", ms=3, label=label)[0]
        if baseline:
            ax.plot(r, 1e3 * np.asarray(baseline[key]), "--", color=line.get_color(),
                    label=f"{label} baseline")
    ax.set_ylabel("box outer dimension (mm)")
    ax = axes[1, 1]
    for key, label in (("wall_thickness_horizontal_m", "wall t_h"),
                       ("wall_thickness_vertical_m", "wall t_v")):
        ax.plot(r, 1e3 * np.asarray(design[key]), "-o", ms=3, label=f"{label} (mm)")
    ax.plot(r, design["nonstructural_mass_kg_m"], "-s", ms=3,
            label="non-structural mass (kg/m)")
    ax.set_ylabel("mm  |  kg/m")
    for ax in (axes[0, 1], axes[1, 0], axes[1, 1]):
        ax.set_xlabel("r/R")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = out_dir / "design.png"
    tmp = out_dir / "design.png.tmp.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)
    return path
