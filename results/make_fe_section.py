"""Finite-element section analysis results: ``python results/make_fe_section.py [--out DIR]``.

Writes (default DIR = results/):
  fe_section.md          tables: the published VABS box, mesh convergence, the XV-15 baseline
                         blade (thin-walled closed form vs FE, with and without pretwist),
                         timings
  fe_section.json        the same numbers
  fe_section_meshes.png  the crude and refined meshes of the XV-15 root box

Everything is recomputed from rotornlp.section.fe and problems/xv15.yaml (about a minute).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from rotornlp.blade import baseline_design
from rotornlp.problem import load_problem
from rotornlp.section import Box, Material, blade_box, box_stiffness, layup_walls
from rotornlp.section.fe import fe_section_analysis

ROOT = Path(__file__).resolve().parent.parent

CHANDRA = Material(E1=20.59e6, E2=1.42e6, E3=1.42e6, G12=0.87e6, G13=0.87e6, G23=0.696e6,
                   nu12=0.30, nu13=0.30, nu23=0.34, density=1.0)
YU_2012 = {(0, 0): 1.437e6, (1, 1): 9.027e4, (2, 2): 3.943e4, (0, 3): 1.074e5,
           (1, 4): -5.201e4, (2, 5): -5.635e4, (3, 3): 1.679e4, (4, 4): 6.621e4,
           (5, 5): 1.725e5}
ENTRY_NAMES = {(0, 0): "S11 (EA)", (1, 1): "S22 (shear 2)", (2, 2): "S33 (shear 3)",
               (0, 3): "S14 (ext-twist)", (1, 4): "S25 (shear-flap)",
               (2, 5): "S36 (shear-lag)", (3, 3): "S44 (GJ)", (4, 4): "S55 (EI flap)",
               (5, 5): "S66 (EI lag)"}


def _best(function, repeats=3):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def vabs_case() -> dict:
    box = Box.from_layup(0.953, 0.53, 0.03, 0.03, layup_walls("cus", np.radians(-15.0), 6))
    rows = {}
    meshes = {"crude": "crude", "refined": "refined", "8x6": (8, 6), "16x6": (16, 6),
              "16x12": (16, 12)}
    for label, mesh in meshes.items():
        result = fe_section_analysis(CHANDRA, box, mesh)
        seconds = _best(lambda mesh=mesh: fe_section_analysis(CHANDRA, box, mesh), 2)
        errors = {ENTRY_NAMES[k]: float(result.timoshenko[k] / v - 1) for k, v in YU_2012.items()}
        rows[label] = {"elements": result.mesh.n_elements, "dofs": result.mesh.n_dofs,
                       "seconds": seconds,
                       "timoshenko": {ENTRY_NAMES[k]: float(result.timoshenko[k])
                                      for k in YU_2012},
                       "relative_error": errors,
                       "max_abs_error": float(max(abs(e) for e in errors.values()))}
    thin = box_stiffness(CHANDRA, box)
    reference = np.zeros((6, 6))
    for (i, j), value in YU_2012.items():
        reference[i, j] = reference[j, i] = value
    keep = [0, 3, 4, 5]
    classical_vabs = np.linalg.inv(np.linalg.inv(reference)[np.ix_(keep, keep)])
    classical_fe = fe_section_analysis(CHANDRA, box, "refined").classical
    names = ["EA", "GJ", "EI_flap", "EI_lag", "S14"]
    index = [(0, 0), (1, 1), (2, 2), (3, 3), (0, 1)]
    classical = {n: {"vabs": float(classical_vabs[i]), "fe_refined": float(classical_fe[i]),
                     "thin_wall": float(thin[i])} for n, i in zip(names, index, strict=True)}
    return {"reference_yu_2012": {ENTRY_NAMES[k]: v for k, v in YU_2012.items()},
            "meshes": rows, "classical": classical}


def xv15_blade() -> dict:
    problem = load_problem(str(ROOT / "problems" / "xv15.yaml"))
    design = baseline_design(problem)
    material = problem.material
    r = problem.element_midpoints
    twist = np.asarray(design.twist, dtype=float)
    rate = np.gradient(twist, r)                      # rad/m, d(built-in twist)/dr
    rows = []
    for i in range(problem.n_elements):
        box = blade_box(design.box_width[i], design.box_height[i],
                        design.wall_thickness_horizontal[i], design.wall_thickness_vertical[i],
                        design.ply_angle, problem.box_center_x2[i], problem.layup.family,
                        problem.layup.plies_per_wall or 1)
        thin = box_stiffness(material, box)
        fe = fe_section_analysis(material, box, "refined")
        twisted = fe_section_analysis(material, box, "refined", pretwist_rate=rate[i])
        beta = lambda s: float(s[0, 1] / np.sqrt(s[0, 0] * s[1, 1]))  # noqa: E731
        rows.append({
            "r_R": float(r[i] / problem.radius),
            "t_over_H": float(design.wall_thickness_horizontal[i] / design.box_height[i]),
            "pretwist_rate_rad_m": float(rate[i]),
            "fe_over_thin": {n: float(fe.classical[k] / thin[k]) for n, k in
                             (("EA", (0, 0)), ("GJ", (1, 1)), ("EI_flap", (2, 2)),
                              ("EI_lag", (3, 3)), ("S14", (0, 1)))},
            "beta14": {"thin_wall": beta(thin), "fe": beta(fe.classical),
                       "fe_pretwist": beta(twisted.classical)},
            "pretwist_over_straight": {n: float(twisted.classical[k] / fe.classical[k])
                                       for n, k in (("EA", (0, 0)), ("GJ", (1, 1)),
                                                    ("EI_flap", (2, 2)), ("EI_lag", (3, 3)),
                                                    ("S14", (0, 1)))},
            "shear_center_x2_m": float(fe.shear_center[0]),
        })
    return {"ply_angle_deg": float(np.degrees(design.ply_angle)), "elements": rows}


def timings() -> dict:
    material = Material(E1=1.42e11, E2=9.8e9, E3=9.8e9, G12=6.0e9, G13=6.0e9, G23=4.83e9,
                        nu12=0.42, nu13=0.42, nu23=0.5, density=1603.0)
    box = blade_box(0.1242, 0.0940, 0.00752, 0.00752, np.radians(5.0), 0.0, "cus", 1)
    out = {"thin_wall_s": _best(lambda: box_stiffness(material, box), 20)}
    for label, mesh in (("crude", "crude"), ("refined", "refined")):
        fe_section_analysis(material, box, mesh)
        out[f"fe_{label}_s"] = _best(lambda mesh=mesh: fe_section_analysis(material, box, mesh))
        out[f"fe_{label}_classical_only_s"] = _best(
            lambda mesh=mesh: fe_section_analysis(material, box, mesh, timoshenko=False))
    return out


def mesh_figure(path: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rotornlp.section.mesh import mesh_section

    box = blade_box(0.1242, 0.0940, 0.00752, 0.00752, np.radians(5.0), 0.0, "cus", 1)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, mesh in zip(axes, ("crude", "refined"), strict=True):
        m = mesh_section(box, mesh)
        xy = m.numeric_coordinates() * 1000
        for element in m.elements:
            corners = list(element[:4]) + [element[0]]
            ax.plot(xy[corners, 0], xy[corners, 1], "k-", lw=0.7)
        ax.plot(xy[:, 0], xy[:, 1], ".", ms=2, color="tab:blue")
        ax.set_aspect("equal")
        ax.set_title(f"{mesh}: {m.n_elements} Q9 elements, {m.n_dofs} warping dofs")
        ax.set_xlabel("x2 (mm, toward the LE)")
        ax.set_ylabel("x3 (mm)")
    fig.suptitle("XV-15 baseline root box, mitred corners (corner elements one wall "
                 "thickness long on the refined mesh)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def markdown(data: dict, paper_vabs: dict) -> str:
    lines = ["# Finite-element section analysis (rotornlp.section.fe)", "",
             "Generated by `python results/make_fe_section.py`. Classical 4x4 order "
             "[extension, twist, flap, lag]; Timoshenko 6x6 order [F1, F2, F3, M1, M2, M3].", ""]
    vabs = data["vabs"]
    lines += ["## Published VABS case: CUS [-15]6 box (Chandra, Stemple & Chopra)", "",
              "Reference: Yu, Hodges & Ho, Int. J. Eng. Sci. 59 (2012), VABS Timoshenko "
              "stiffness as tabulated in the PreVABS documentation (example_box); lb, in.", ""]
    meshes = list(vabs["meshes"])
    lines.append("| entry | VABS | " + " | ".join(f"FE {m}" for m in meshes) + " |")
    lines.append("|---|---|" + "---|" * len(meshes))
    for name, v in vabs["reference_yu_2012"].items():
        cells = [f"{100 * vabs['meshes'][m]['relative_error'][name]:+.2f} %" for m in meshes]
        lines.append(f"| {name} | {v:.4g} | " + " | ".join(cells) + " |")
    lines.append("| elements / dofs | | " + " | ".join(
        f"{vabs['meshes'][m]['elements']} / {vabs['meshes'][m]['dofs']}" for m in meshes) + " |")
    lines.append("| time (s) | | " + " | ".join(
        f"{vabs['meshes'][m]['seconds']:.3f}" for m in meshes) + " |")
    lines += ["", "Classical 4x4 (VABS 6x6 condensed to zero shear forces) against the FE "
              "(refined) and the thin-walled closed form:", "",
              "| | VABS | FE refined | thin wall |", "|---|---|---|---|"]
    for name, row in vabs["classical"].items():
        lines.append(f"| {name} | {row['vabs']:.4g} | {row['fe_refined']:.4g} "
                     f"({100 * (row['fe_refined'] / row['vabs'] - 1):+.2f} %) | "
                     f"{row['thin_wall']:.4g} ({100 * (row['thin_wall'] / row['vabs'] - 1):+.2f} %)"
                     " |")
    blade = data["xv15"]
    lines += ["", f"## XV-15 baseline blade (problems/xv15.yaml, CUS {blade['ply_angle_deg']:.0f}"
              " deg), FE refined vs thin-walled closed form", "",
              "| r/R | t/H | FE/thin EA | GJ | EI flap | EI lag | S14 | beta14 thin | beta14 FE "
              "| k1 (rad/m) | beta14 FE+pretwist | GJ pretwist/straight |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in blade["elements"]:
        f = row["fe_over_thin"]
        lines.append(
            f"| {row['r_R']:.3f} | {row['t_over_H']:.3f} | {f['EA']:.4f} | {f['GJ']:.4f} | "
            f"{f['EI_flap']:.4f} | {f['EI_lag']:.4f} | {f['S14']:.4f} | "
            f"{row['beta14']['thin_wall']:.4f} | {row['beta14']['fe']:.4f} | "
            f"{row['pretwist_rate_rad_m']:+.3f} | {row['beta14']['fe_pretwist']:.4f} | "
            f"{row['pretwist_over_straight']['GJ']:.4f} |")
    t = data["timing"]
    lines += ["", "## Timing (one XV-15 root section, this machine; the paper's VABS on an HP "
              "9000-735)", "",
              "| | thin wall | FE crude | FE refined |", "|---|---|---|---|",
              f"| classical + Timoshenko 6x6 (s) | {t['thin_wall_s']:.2e} | "
              f"{t['fe_crude_s']:.4f} | {t['fe_refined_s']:.4f} |",
              f"| classical only (s) | | {t['fe_crude_classical_only_s']:.4f} | "
              f"{t['fe_refined_classical_only_s']:.4f} |",
              f"| paper, VABS (s) | | {paper_vabs['crude_mesh_seconds']} | "
              f"{paper_vabs['refined_mesh_seconds']} |",
              "", f"Derivative costs ({len(blade['elements'])} sections, implicit method): "
              "`python -m rotornlp.bench fe_section`.", ""]
    return "\n".join(lines)


INPUTS = ("fe_section.json", "paper_values.json")
OUTPUT = "fe_section.md"


def render(data: dict) -> str:
    """fe_section.md from fe_section.json and paper_values.json (nothing solved)."""
    return markdown(data["fe_section.json"], data["paper_values.json"]["vabs"])


def compute(out: Path = ROOT / "results", quick: bool = False, argv=()) -> None:
    """The section analyses and timings into out/fe_section.json and the mesh figure."""
    out = Path(out)
    data = {"vabs": vabs_case(), "xv15": xv15_blade(), "timing": timings()}
    (out / "fe_section.json").write_text(json.dumps(data, indent=2))
    mesh_figure(out / "fe_section_meshes.png")


if __name__ == "__main__":
    import sys

    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
