"""Prandtl tip loss on Peters–He beside an independent blade-element/momentum (BEM) method.

    python results/make_tip_loss_bem.py            # ~3 minutes
    python results/make_tip_loss_bem.py --render   # tip_loss_bem.md from the stored JSON

writes ``tip_loss_bem.json`` (every number), ``tip_loss_bem.md`` (tables written from the
JSON) and ``tip_loss_bem.png`` (spanwise induced inflow, Peters–He vs BEM, hover and cruise,
tip loss on and off).

Cases: the stiff XV-15 baseline blade (compliances x 1e-6, precone 0; tests/test_tip_loss_bem.py)
in hover (C_T/sigma 0.13, 565 rpm) and cruise (300 kt, 458 rpm, 25,000 ft); rotornlp with
``inflow.tip_loss`` none / prandtl, and the BEM of tests/bem_reference.py trimmed to the same
thrust: with and without swirl, and with the annulus-mean momentum form (the one Peters–He +
lambda/F represents) or the textbook blade-velocity form. Also the elastic baseline of
problems/xv15.yaml (Newton analysis) with and without tip loss.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from test_tip_loss_bem import bem_case, metric_of, stiff_peters_he  # noqa: E402

from rotornlp.aero.tip_loss import blade_inflow  # noqa: E402
from rotornlp.analysis import solve_analysis  # noqa: E402
from rotornlp.problem import load_problem  # noqa: E402

PROBLEM = str(HERE.parent / "problems" / "xv15.yaml")
ANNULI = 200
STIFF_COMPLIANCE_FACTOR = 1e-6  # tests/test_tip_loss_bem.py stiff_peters_he
ELASTIC_AIRFOIL = "thin_airfoil"  # the elastic baseline: the paper's airfoil model
INPUTS = ["tip_loss_bem.json"]
OUTPUT = "tip_loss_bem.md"
BEM_VARIANTS = [  # (key, tip_loss, swirl, momentum)
    ("bem_noswirl", False, False, "mean"),
    ("bem_swirl", False, True, "mean"),
    ("bem_tip_noswirl", True, False, "mean"),
    ("bem_tip_swirl", True, True, "mean"),
    ("bem_tip_blade_noswirl", True, False, "blade"),
    ("bem_tip_blade_swirl", True, True, "blade"),
]


def elastic_baseline() -> dict:
    out = {}
    for tip_loss in ("none", "prandtl"):
        res = solve_analysis(load_problem(PROBLEM, [f"inflow.tip_loss={tip_loss}",
                                                    f"airfoil.model={ELASTIC_AIRFOIL}"]))
        h, c = res.conditions["hover"].outputs, res.conditions["cruise"].outputs
        out[tip_loss] = {"figure_of_merit": h["figure_of_merit"], "eta": c["eta"],
                         "alpha_075_hover_deg": h["alpha_075_deg"],
                         "alpha_075_cruise_deg": c["alpha_075_deg"],
                         "collective_hover_deg": h["collective_deg"],
                         "collective_cruise_deg": c["collective_deg"]}
    return out


def condition(name: str) -> dict:
    ph = {t: stiff_peters_he(name, t, PROBLEM) for t in ("none", "prandtl")}
    cm = ph["none"]["model"]
    g, op = cm.geometry, cm.operating
    lambda_f = op.airspeed / (op.omega * g.radius)
    tip_speed = op.omega * g.radius
    record = {"omega_R_over_V": (tip_speed / op.airspeed) if op.airspeed > 0 else None,
              "thrust_N": ph["none"]["outputs"]["thrust_N"], "peters_he": {}, "bem": {}}
    for t, case in ph.items():
        r = case["r_R"]
        lam = case["lambda_disk"]
        record["peters_he"][t] = {
            "metric": metric_of(case), "CP": case["outputs"]["CP"],
            "collective_deg": math.degrees(case["collective"]),
            "r_R": r.tolist(), "lambda_disk": lam.tolist(),
            "lambda_blade": np.asarray(blade_inflow(lam, r, lambda_f, g.blades, t)).tolist()}
    for key, tip, swirl, momentum in BEM_VARIANTS:
        base = ph["prandtl" if tip else "none"]
        try:
            res = bem_case(base, tip, swirl, momentum, annuli=ANNULI)
        except (ValueError, RuntimeError) as exc:  # no momentum solution in the bracket
            record["bem"][key] = {"failed": str(exc)}
            continue
        sol = res["solution"]
        record["bem"][key] = {
            "metric": res["metric"], "CP": res["CP"],
            "collective_deg": math.degrees(res["collective"]),
            "r_R": (sol["r"] / g.radius).tolist(),
            "lambda_mean": (sol["v_mean"] / tip_speed).tolist(),
            "lambda_blade": (sol["v_blade"] / tip_speed).tolist(),
            "swirl_mean_over_omega_r": (sol["swirl_mean"] / (op.omega * sol["r"])).tolist()}
    ct = ph["none"]["outputs"]["CT"]
    if op.airspeed == 0:
        # Prandtl's effective radius B = 1 - sqrt(2 C_T)/Q: uniform-inflow induced power / B
        fm = record["peters_he"]["none"]["metric"]
        induced = ct**1.5 / math.sqrt(2.0)
        b = 1.0 - math.sqrt(2.0 * ct) / g.blades
        record["effective_radius_estimate"] = {
            "B": b, "drop": fm - induced / (induced / fm + induced * (1.0 / b - 1.0))}
    return record


def figure(data: dict, path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, name in zip(axes, ("hover", "cruise"), strict=True):
        d = data[name]
        for t, color in (("none", "C0"), ("prandtl", "C3")):
            p = d["peters_he"][t]
            ax.plot(p["r_R"], p["lambda_disk"], color=color, lw=2,
                    label=f"Peters–He, tip loss {t}: disk")
            if t == "prandtl":
                ax.plot(p["r_R"], p["lambda_blade"], color=color, lw=2, ls="--",
                        label="Peters–He, prandtl: at the blade (lambda/F)")
        for key, color, ls, label in (
                ("bem_noswirl", "k", ":", "BEM, no tip loss, no swirl"),
                ("bem_tip_noswirl", "C2", ":", "BEM, Prandtl, no swirl: annulus mean"),
                ("bem_tip_swirl", "C1", "-.", "BEM, Prandtl, swirl: annulus mean")):
            b = d["bem"].get(key, {})
            if "r_R" in b:
                ax.plot(b["r_R"], b["lambda_mean"], color=color, ls=ls, lw=1.5, label=label)
        ax.set_xlabel("r/R")
        ax.set_ylabel("induced inflow v/(Omega R)")
        title = "hover, C_T/sigma 0.13" if name == "hover" else (
            f"cruise 300 kt, Omega R/V = {d['omega_R_over_V']:.2f}")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        top = max(d["peters_he"]["prandtl"]["lambda_blade"])
        ax.set_ylim(min(0.0, min(d["peters_he"]["none"]["lambda_disk"])) - 0.01, 1.05 * top)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def _fmt(value, digits=4):
    return "—" if value is None else f"{value:.{digits}f}"


def render(data: dict) -> str:
    el, setup = data["elastic_baseline"], data["setup"]
    stiff = f"compliances x {setup['stiff_compliance_factor']:.0e}, precone 0"
    lines = [
        "# Prandtl tip loss on Peters–He, beside an independent BEM",
        "",
        "Regenerate: `python results/make_tip_loss_bem.py` (numbers in `tip_loss_bem.json`,",
        "figure `tip_loss_bem.png`). Model: rotornlp.aero.tip_loss (the blade sees",
        "lambda_disk / F, F from the disk-mean helix angle); BEM: tests/bem_reference.py",
        f"({setup['annuli']} annuli, brentq per annulus, no rotornlp aerodynamics).",
        "",
        f"## Elastic baseline (problems/xv15.yaml, "
        f"{setup['elastic_baseline_airfoil_model'].replace('_', ' ')}, c_d0 {setup['cd0']:g})",
        "",
        "| tip loss | hover F_M | cruise eta | alpha 0.75R hover / cruise (deg) |",
        "|---|---|---|---|",
    ]
    for t in ("none", "prandtl"):
        e = el[t]
        lines.append(f"| {t} | {_fmt(e['figure_of_merit'])} | {_fmt(e['eta'])} | "
                     f"{e['alpha_075_hover_deg']:.2f} / {e['alpha_075_cruise_deg']:.2f} |")
    d_fm = el["none"]["figure_of_merit"] - el["prandtl"]["figure_of_merit"]
    d_eta = el["none"]["eta"] - el["prandtl"]["eta"]
    lines += ["", f"Tip loss costs {d_fm:.4f} of hover F_M and {d_eta:.4f} of cruise eta.", "",
              f"## Stiff blade ({stiff}): Peters–He vs BEM at equal thrust",
              "", "Metric: F_M in hover, eta in cruise.", "",
              "| model | hover | cruise |", "|---|---|---|"]
    rows = [("Peters–He, no tip loss", "peters_he", "none"),
            ("Peters–He + Prandtl (lambda/F)", "peters_he", "prandtl"),
            ("BEM, no tip loss, no swirl", "bem", "bem_noswirl"),
            ("BEM, no tip loss, swirl", "bem", "bem_swirl"),
            ("BEM, Prandtl (annulus-mean momentum), no swirl", "bem", "bem_tip_noswirl"),
            ("BEM, Prandtl (annulus-mean momentum), swirl", "bem", "bem_tip_swirl"),
            ("BEM, Prandtl (blade-velocity momentum), no swirl", "bem", "bem_tip_blade_noswirl"),
            ("BEM, Prandtl (blade-velocity momentum), swirl", "bem", "bem_tip_blade_swirl")]
    for label, group, key in rows:
        cells = []
        for name in ("hover", "cruise"):
            cells.append(_fmt(data[name][group][key].get("metric")))
        lines.append(f"| {label} | {cells[0]} | {cells[1]} |")

    def metric(name, group, key):
        return data[name][group][key].get("metric")

    lines += ["", "Differences (hover F_M / cruise eta):", ""]
    for label, a, b in (
            ("Peters–He minus BEM, no tip loss, no swirl", ("peters_he", "none"),
             ("bem", "bem_noswirl")),
            ("Peters–He minus BEM, Prandtl, no swirl", ("peters_he", "prandtl"),
             ("bem", "bem_tip_noswirl")),
            ("Peters–He + Prandtl minus BEM + Prandtl with swirl (the missing swirl)",
             ("peters_he", "prandtl"), ("bem", "bem_tip_swirl")),
            ("tip-loss drop, Peters–He", ("peters_he", "none"), ("peters_he", "prandtl")),
            ("tip-loss drop, BEM mean form, no swirl", ("bem", "bem_noswirl"),
             ("bem", "bem_tip_noswirl")),
            ("tip-loss drop, BEM blade-velocity form, no swirl", ("bem", "bem_noswirl"),
             ("bem", "bem_tip_blade_noswirl"))):
        cells = []
        for name in ("hover", "cruise"):
            x, y = metric(name, *a), metric(name, *b)
            cells.append("—" if x is None or y is None else f"{x - y:+.4f}")
        lines.append(f"* {label}: {cells[0]} / {cells[1]}")
    est = data["hover"]["effective_radius_estimate"]
    lines += [
        f"* effective-radius estimate of the hover drop (`B = 1 - sqrt(2 C_T)/Q` = {est['B']:.4f},"
        f" induced power / B): {est['drop']:.4f}",
        "",
        f"Cruise Omega R / V = {data['cruise']['omega_R_over_V']:.3f}.",
        "",
        "## Reading",
        "",
    ]

    def diff(name, a, b):
        x, y = metric(name, *a), metric(name, *b)
        return None if x is None or y is None else x - y

    off = [diff(n, ("peters_he", "none"), ("bem", "bem_noswirl")) for n in ("hover", "cruise")]
    on = [diff(n, ("peters_he", "prandtl"), ("bem", "bem_tip_noswirl"))
          for n in ("hover", "cruise")]
    mean_drop = [diff(n, ("bem", "bem_noswirl"), ("bem", "bem_tip_noswirl"))
                 for n in ("hover", "cruise")]
    blade_drop = [diff(n, ("bem", "bem_noswirl"), ("bem", "bem_tip_blade_noswirl"))
                  for n in ("hover", "cruise")]
    swirl = [diff(n, ("peters_he", "prandtl"), ("bem", "bem_tip_swirl"))
             for n in ("hover", "cruise")]
    lines += [
        "* Same loading, two momentum theories (Peters–He's global linearized actuator disk,",
        "  the BEM's annuli), no swirl: they differ by at most "
        f"{max(abs(v) for v in off):.4f} without tip loss and {max(abs(v) for v in on):.4f}",
        "  with it (hover F_M and cruise eta), i.e. Peters–He + lambda/F reproduces the",
        "  annulus-mean BEM tip-loss form.",
        "* The size of the tip loss depends on the momentum form. Annulus mean",
        "  v_mean = F v_blade in both mass flow and momentum (what Peters–He + lambda/F is, the",
        f"  consistent form): hover drop {mean_drop[0]:.4f}; the textbook blade-velocity form",
        f"  `dT = 4 pi r rho F (V + v_b) v_b`: {blade_drop[0]:.4f}. The data file's estimate of",
        "  the hover F_M loss is the size of the textbook form; the effective-radius estimate "
        f"({est['drop']:.4f})",
        "  is closer to the mean form. In cruise, where V dominates the mass flow, the forms",
        f"  give {mean_drop[1]:.4f} and "
        + ("—" if blade_drop[1] is None else f"{blade_drop[1]:.4f}") + ".",
        "* Swirl, absent from Peters–He, is what remains: with tip loss the BEM with swirl is",
        f"  {swirl[0]:.4f} below Peters–He in hover F_M and {swirl[1]:.4f} in cruise eta",
        f"  (Omega R / V = {data['cruise']['omega_R_over_V']:.2f}). rotornlp does not model it.",
    ]
    return "\n".join(lines) + "\n"


def compute(out, quick=False, argv=()) -> None:
    """The elastic baseline and both conditions -> out/tip_loss_bem.json, tip_loss_bem.png."""
    from rotornlp.problem import read_document

    data = {"elastic_baseline": elastic_baseline(),
            "hover": condition("hover"), "cruise": condition("cruise"),
            "setup": {"annuli": ANNULI, "stiff_compliance_factor": STIFF_COMPLIANCE_FACTOR,
                      "elastic_baseline_airfoil_model": ELASTIC_AIRFOIL,
                      "cd0": read_document(PROBLEM)["airfoil"]["cd0"]}}
    (Path(out) / "tip_loss_bem.json").write_text(json.dumps(data, indent=1))
    figure(data, Path(out) / "tip_loss_bem.png")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
