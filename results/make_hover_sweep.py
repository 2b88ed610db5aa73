"""XV-15 hover: rotornlp's figure of merit over a C_T/sigma sweep beside full-scale test data.

    python results/make_hover_sweep.py

writes ``hover_sweep.json`` (every computed point), ``hover_sweep.png`` (F_M and C_P against
C_T/sigma with the test points and the paper's baseline) and ``hover_sweep.md`` (tables and the
discussion). The test data are read from ``data/xv15_hover_test.csv``, whose header says where
every number comes from.

What is computed (the baseline blade of problems/xv15.yaml, hover condition only, trimmed to
C_T/sigma by the collective, sea level, Newton analysis of rotornlp.analysis):

* sweeps of C_T/sigma = 0.04 ... 0.16 at 565 rpm (the paper's hover condition; WADC run 3 tip
  speed 740 ft/s) and at the OARF tip speed (mean of the plotted OARF points, ~768 ft/s,
  ~587 rpm, tip Mach ~0.69), plus two diagnostic sweeps at the OARF tip speed: c_d0 = 0 (the
  induced power alone, giving rotornlp's induced-power factor kappa) and ply angle 0 deg (no
  extension-twist coupling, closer to the test's metal blade);
* rotornlp (baseline, and ply angle 0 deg) at the exact C_T/sigma of every test point of OARF
  runs 14, 15 and WADC run 3 inside 0.03 <= C_T/sigma <= 0.18, at that point's own measured
  tip speed (C_T/sigma of the test with sigma = 0.089).

Momentum-theory reference (no rotornlp output in it): F_M = C_T^1.5/sqrt(2) / (kappa
C_T^1.5/sqrt(2) + C_P0), with the blade-element profile power of a constant c_d0,
C_P0 = Q c_d0 / (2 pi R) int_{x0}^{1} c(x) x^3 dx (x = r/R, c in m, dimensionless result).
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from rotornlp.analysis import solve_analysis
from rotornlp.problem import load_problem, read_document

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _paper_model import PAPER_MODEL_OVERRIDES  # noqa: E402

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"
TEST_DATA = HERE / "data" / "xv15_hover_test.csv"

FOOT = 0.3048  # m
RADIUS = 3.81  # m, paper Table 1 (the XV-15's 12.5 ft)
TEST_SOLIDITY = 0.089  # NASA TM X-62407 (shared/data/xv15.md), for the test's C_T/sigma
MODEL_SOLIDITY = 3 * 0.356 / (math.pi * RADIUS)  # Q c / (pi R), paper Table 1 (0.0892)
PAPER_CT_SIGMA = 0.13  # the paper's hover condition (its F_M: paper_values.json)
PAPER_RPM = 565.0
SWEEP = tuple(round(v, 2) for v in np.arange(0.04, 0.1601, 0.01))
COMPARED_RUNS = (("OARF", "14"), ("OARF", "15"), ("WADC", "3"))
CT_SIGMA_RANGE = (0.03, 0.18)  # test points compared point by point


def hover_only_document(path=PROBLEM) -> dict:
    """The problem document with only its ``hover`` condition (weight 1, its alpha limit)."""
    doc = read_document(path)
    doc["conditions"] = {"hover": doc["conditions"]["hover"]}
    doc["objective"]["weights"] = {"hover": 1.0}
    limits = doc.get("constraints", {}).get("alpha_075_max_deg")
    if isinstance(limits, dict):
        doc["constraints"]["alpha_075_max_deg"] = {k: v for k, v in limits.items()
                                                   if k == "hover"}
    return doc


def rpm_of_tip_speed(tip_speed_ft_s: float) -> float:
    """Rotor speed (rpm) of a tip speed Omega R in ft/s, R = 3.81 m."""
    return tip_speed_ft_s * FOOT / RADIUS * 60.0 / (2.0 * math.pi)


def hover_point(ct_sigma: float, rpm: float, overrides=(), document=None) -> dict:
    """rotornlp hover analysis of the baseline design at C_T/sigma and rpm (sea level).

    Returns C_T/sigma, C_T, C_P, F_M, collective and alpha at 0.75R (deg), tip elastic twist
    (deg, nose-up), Newton iterations and ``converged``.
    """
    doc = document if document is not None else hover_only_document()
    problem = load_problem(doc, [f"conditions.hover.ct_sigma={float(ct_sigma)!r}",
                                 f"conditions.hover.rpm={float(rpm)!r}", *overrides])
    solution = solve_analysis(problem).conditions["hover"]
    row = {"ct_sigma_target": float(ct_sigma), "rpm": float(rpm),
           "converged": bool(solution.converged), "iterations": int(solution.iterations)}
    if solution.converged:
        out = solution.outputs
        row.update(CT_sigma=out["CT_sigma"], CT=out["CT"], CP=out["CP"],
                   figure_of_merit=out["figure_of_merit"],
                   collective_deg=out["collective_deg"], alpha_075_deg=out["alpha_075_deg"],
                   tip_elastic_twist_deg=out["tip_elastic_twist_deg"])
    return row


def sweep(ct_sigmas, rpm: float, overrides=()) -> list[dict]:
    doc = hover_only_document()
    return [hover_point(c, rpm, overrides, doc) for c in ct_sigmas]


def read_test_data(path=TEST_DATA) -> list[dict]:
    """Rows of the test data file (comment lines start with '#'); numbers as floats."""
    with open(path, encoding="utf-8") as handle:
        rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    for row in rows:
        for key in ("collective_075_deg", "tip_speed_ft_s", "CT", "CP", "FM"):
            row[key] = float(row[key])
        row["CT_sigma"] = row["CT"] / TEST_SOLIDITY
    return rows


def profile_power_coefficient(cd0: float, blades: int = 3, radius: float = RADIUS,
                              chord_r_R=(0.0875, 0.25, 1.0),
                              chord_m=(0.4318, 0.3556, 0.3556), root_r_R: float = 0.1,
                              inflow_ratio: float = 0.0) -> float:
    """Blade-element profile power coefficient of a constant c_d0 in hover (dimensionless):

        C_P0 = Q c_d0 / (2 pi R) int_{x0}^{1} c(x) x^3 sqrt(1 + lambda^2 / x^2) dx,

    c(x) the chord law (m) of shared/data/xv15.md (17 in at r/R 0.0875, 14 in outboard of
    0.25), x0 the start of the aerodynamic span, lambda a uniform inflow ratio (the drag acts
    along the relative wind W = Omega r sqrt(1 + lambda^2/x^2); lambda = 0 gives the classic
    sigma c_d0 / 8 for a uniform chord and x0 = 0)."""
    x = np.linspace(root_r_R, 1.0, 20001)
    chord = np.interp(x, chord_r_R, chord_m)
    integrand = chord * x**2 * np.hypot(x, inflow_ratio)  # = c x^3 sqrt(1 + lambda^2/x^2)
    return blades * cd0 / (2.0 * math.pi * radius) * float(np.trapezoid(integrand, x))


def momentum_figure_of_merit(ct: float, profile_power: float, kappa: float = 1.0) -> float:
    """Modified momentum theory: F_M = C_T^1.5/sqrt(2) / (kappa C_T^1.5/sqrt(2) + C_P0)."""
    ideal = ct**1.5 / math.sqrt(2.0)
    return ideal / (kappa * ideal + profile_power)


def _kappa(ct: float, cp: float, profile_power: float) -> float:
    """Induced-power factor that a power C_P implies at C_T with profile power C_P0."""
    return (cp - profile_power) / (ct**1.5 / math.sqrt(2.0))


MODELS = {  # the sweep families: problem overrides (the hover-only document)
    "new_default": [],  # problems/xv15.yaml: section data, Prandtl tip loss
    "paper_model": PAPER_MODEL_OVERRIDES,  # thin airfoil, no tip loss (results/_paper_model.py)
}
LABELS = {"new_default": "section data + Prandtl tip loss (new default)",
          "paper_model": "thin airfoil, c_d0 0.008, no tip loss (paper's model)"}
TEST_REFERENCE_RUN = ("OARF", "15")  # the test F_M at the paper's C_T/sigma: run 15


def test_fm_at(test_rows, ct_sigma: float, key=TEST_REFERENCE_RUN) -> float:
    """F_M of one test run at ``ct_sigma``, linear in C_T/sigma between its points."""
    run = sorted((r for r in test_rows if (r["facility"], r["run"]) == key and r["CT"] > 0),
                 key=lambda r: r["CT_sigma"])
    return float(np.interp(ct_sigma, [r["CT_sigma"] for r in run], [r["FM"] for r in run]))


def compare_test_points(test_rows) -> list[dict]:
    """Both models at the C_T/sigma and tip speed of every compared test point."""
    docs = {m: hover_only_document() for m in MODELS}
    out = []
    for row in test_rows:
        if (row["facility"], row["run"]) not in COMPARED_RUNS:
            continue
        if not CT_SIGMA_RANGE[0] <= row["CT_sigma"] <= CT_SIGMA_RANGE[1]:
            continue
        rpm = rpm_of_tip_speed(row["tip_speed_ft_s"])
        entry = {"facility": row["facility"], "run": row["run"],
                 "collective_test_deg": row["collective_075_deg"],
                 "tip_speed_ft_s": row["tip_speed_ft_s"], "rpm": rpm,
                 "CT_sigma": row["CT_sigma"], "FM_test": row["FM"], "CP_test": row["CP"]}
        for m, overrides in MODELS.items():
            point = hover_point(row["CT_sigma"], rpm, overrides, document=docs[m])
            entry[m] = point
            if point["converged"]:
                entry[f"FM_{m}"] = point["figure_of_merit"]
                entry[f"FM_difference_{m}"] = point["figure_of_merit"] - row["FM"]
        out.append(entry)
    return out


def _plot(path, sweeps, test_rows, oarf_rpm, paper_fm):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for m, color in (("new_default", "C0"), ("paper_model", "C1")):
        for rpm_key, line, text in (("565rpm", "-", "565 rpm"),
                                    ("oarf_rpm", "--", f"{oarf_rpm:.0f} rpm")):
            ok = [r for r in sweeps[f"{m}_{rpm_key}"] if r["converged"]]
            x = [r["CT_sigma"] for r in ok]
            label = f"{LABELS[m]}, {text}"
            axes[0].plot(x, [r["figure_of_merit"] for r in ok], line, color=color, label=label)
            axes[1].plot(x, [r["CP"] / MODEL_SOLIDITY for r in ok], line, color=color,
                         label=label)
    markers = {("OARF", "15"): ("o", "C3", "OARF run 15 (768 ft/s, M_tip 0.69)"),
               ("OARF", "14"): ("s", "C2", "OARF run 14 (768 ft/s, M_tip 0.69)"),
               ("WADC", "3"): ("^", "C4", "WADC run 3 (740 ft/s, 565 rpm)")}
    for key, (marker, color, label) in markers.items():
        rows = [r for r in test_rows if (r["facility"], r["run"]) == key and r["CT"] > 0]
        axes[0].plot([r["CT_sigma"] for r in rows], [r["FM"] for r in rows], marker,
                     color=color, mfc="none", label=label)
        axes[1].plot([r["CT_sigma"] for r in rows], [r["CP"] / TEST_SOLIDITY for r in rows],
                     marker, color=color, mfc="none", label=label)
    axes[0].plot([PAPER_CT_SIGMA], [paper_fm], "*", color="k", ms=13,
                 label=f"paper baseline (composite blade), {paper_fm}")
    axes[0].set_ylabel("figure of merit F_M")
    axes[0].set_ylim(0.3, 1.0)
    axes[1].set_ylabel("C_P / sigma")
    axes[1].set_ylim(0.0, 0.025)
    for ax in axes:
        ax.set_xlabel("C_T / sigma")
        ax.set_xlim(0.0, 0.18)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6.5, loc="lower right")
    fig.suptitle("XV-15 hover: rotornlp baseline composite blade, both aerodynamic models, "
                 "vs full-scale metal-blade test data", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _fmt(value, digits=4):
    return "—" if value is None else f"{value:.{digits}f}"


def shape_of(rows) -> dict:
    """Where F_M peaks on a sweep: C_T/sigma and F_M of the maximum, whether F_M rises to it
    from the first point and falls after it to the last (each by more than 1e-4)."""
    ok = [r for r in rows if r["converged"]]
    i = max(range(len(ok)), key=lambda k: ok[k]["figure_of_merit"])
    fm = [r["figure_of_merit"] for r in ok]
    return {"peak_ct_sigma": ok[i]["CT_sigma"], "peak_fm": fm[i],
            "rises": fm[i] - fm[0] > 1e-4, "falls": fm[i] - fm[-1] > 1e-4,
            "first_fm": fm[0], "last_fm": fm[-1],
            "first_ct_sigma": ok[0]["CT_sigma"], "last_ct_sigma": ok[-1]["CT_sigma"]}


def _shape_words(shape: dict) -> str:
    if shape["rises"] and shape["falls"]:
        return "rises, peaks and falls"
    return "keeps rising to the end of the sweep" if shape["rises"] else "falls throughout"


def _reading(points, bands) -> list[str]:
    """The discussion; every number from the test-point comparison."""
    low, design, high = (bands[k] for k in ("low", "design", "high"))
    new_low = _band(points, "FM_difference_new_default", *low)
    new_design = _band(points, "FM_difference_new_default", *design, "OARF")
    new_high = _band(points, "FM_difference_new_default", *high, "OARF")
    old_design = _band(points, "FM_difference_paper_model", *design, "OARF")
    old_high = _band(points, "FM_difference_paper_model", *high, "OARF")
    return [
        "The test rotor is the XV-15's original metal rotor; rotornlp analyses the paper's "
        "composite baseline (same chord and built-in twist, a CUS box), so neither model is "
        "expected to match point by point, and the test runs and facilities differ among "
        "themselves by a few hundredths. No coefficient of either model is fitted to this test.",
        "",
        f"* Design thrust ({design[0]:g} to {design[1]:g}): the new default is "
        f"{_span(new_design)} from OARF, the paper's model {_span(old_design)}. The section "
        "data (c_l,max with its Mach trend, drag rising with c_l and Mach) and Prandtl's tip "
        "loss supply the losses the paper's thin airfoil with one c_d0 and no tip loss lacks.",
        f"* High thrust (from {high[0]:g}): the new default turns over as the test does "
        f"({_span(new_high)} from OARF); the paper's model keeps rising ({_span(old_high)}): "
        "it has no stall and no lift-dependent drag.",
        f"* Low thrust (up to {low[1]:g}): the new default is below the test ({_span(new_low)} "
        "over both facilities). Likely causes, not separated here: its profile drag at small "
        "lift (thick inboard sections) above what the metal blade's measured power implies; the "
        "composite blade's nose-down elastic twist also differs from the metal blade's. "
        "This band is where the section-data drag deserves the next look.", ""]


def _sweep_table(sweeps, oarf_rpm, rpm) -> list[str]:
    by = {k: {r["ct_sigma_target"]: r for r in v} for k, v in sweeps.items()}
    lines = [f"| C_T/sigma | F_M new default {rpm:g} rpm | F_M new default {oarf_rpm:.0f} rpm | "
             f"F_M paper's model {rpm:g} rpm | F_M paper's model {oarf_rpm:.0f} rpm | "
             f"alpha 0.75R new default {rpm:g} rpm (deg) | tip twist new default (deg) | "
             "tip twist paper's model (deg) |", "|---|---|---|---|---|---|---|---|"]
    for c in sorted(by["new_default_565rpm"]):
        a, b = by["new_default_565rpm"][c], by["new_default_oarf_rpm"].get(c, {})
        p, q = by["paper_model_565rpm"].get(c, {}), by["paper_model_oarf_rpm"].get(c, {})
        lines.append(
            f"| {c:.2f} | {_fmt(a.get('figure_of_merit'))} | {_fmt(b.get('figure_of_merit'))} "
            f"| {_fmt(p.get('figure_of_merit'))} | {_fmt(q.get('figure_of_merit'))} "
            f"| {_fmt(a.get('alpha_075_deg'), 2)} | {_fmt(a.get('tip_elastic_twist_deg'), 2)} "
            f"| {_fmt(p.get('tip_elastic_twist_deg'), 2)} |")
    return lines


def _band(points, key, lo, hi, facility=None):
    values = [p[key] for p in points if lo <= p["CT_sigma"] <= hi and key in p
              and (facility is None or p["facility"] == facility)]
    return (min(values), max(values)) if values else (float("nan"), float("nan"))


def _span(pair, digits=3):
    return f"{pair[0]:+.{digits}f} to {pair[1]:+.{digits}f}"


def render(data: dict) -> str:
    """hover_sweep.md from hover_sweep.json and paper_values.json (nothing solved)."""
    paper = data["paper_values.json"]["baseline"]
    d = data["hover_sweep.json"]
    sweeps, points, oarf_rpm, rpm = d["sweeps"], d["test_points"], d["oarf_rpm"], d["paper_rpm"]
    ct = d["paper_ct_sigma"]
    check = d["design_thrust_check"]
    new, old = d["shape"]["new_default_565rpm"], d["shape"]["paper_model_565rpm"]
    new_o = d["shape"]["new_default_oarf_rpm"]
    tests = d["test_peaks"]
    bands = d["bands"]
    lines = [
        "# XV-15 hover: F_M over C_T/sigma, both aerodynamic models, beside full-scale test "
        "data", "",
        "Regenerate: `python results/make_hover_sweep.py` (writes this file, "
        "`hover_sweep.json`, `hover_sweep.png`). Test data: `results/data/xv15_hover_test.csv` "
        "(its header gives the provenance of every number: tabulated values of "
        "NASA/CR-2017-219486 App. A, Tables A-2 (OARF, NASA TM-86833) and A-3 (WADC, NASA "
        "CR-114626), as transcribed in a public repository; not re-checked against the "
        "reports). The baseline composite blade of problems/xv15.yaml, hover only, trimmed to "
        "C_T/sigma by the collective, sea level, Newton analysis. New default: "
        "`airfoil.model: section_data` with `inflow.tip_loss: prandtl`; paper's model: the "
        "overrides of results/_paper_model.py (thin airfoil, constant c_d0, no tip loss, "
        "the earlier box).", "",
        "![hover sweep](hover_sweep.png)", "",
        "## At the paper's hover thrust", "",
        f"At C_T/sigma {ct} and {rpm:g} rpm the new default gives F_M = "
        f"{check['new_default']:.4f}; the test ({check['test_run']}, linear in C_T/sigma "
        f"between its points) has {check['test']:.3f}, a difference of "
        f"{check['new_default'] - check['test']:+.4f} (required: within "
        f"{check['tolerance']:g}: {'met' if check['within'] else 'NOT met'}). The paper's "
        f"model gives {check['paper_model']:.4f} ({check['paper_model'] - check['test']:+.4f}), "
        f"the paper itself {paper['figure_of_merit']} for its composite blade.", "",
        "## Shape of the curve", "",
        f"New default, {rpm:g} rpm: F_M {new['first_fm']:.4f} at C_T/sigma "
        f"{new['first_ct_sigma']:.2f}, peak {new['peak_fm']:.4f} at {new['peak_ct_sigma']:.2f}, "
        f"{new['last_fm']:.4f} at {new['last_ct_sigma']:.2f}: "
        f"{_shape_words(new)}"
        f" (at {oarf_rpm:.0f} rpm: peak {new_o['peak_fm']:.4f} at {new_o['peak_ct_sigma']:.2f}). "
        f"The paper's model: highest F_M {old['peak_fm']:.4f} at {old['peak_ct_sigma']:.2f} "
        f"({_shape_words(old)}). "
        "The test F_M peaks at C_T/sigma "
        + ", ".join(f"{t['ct_sigma']:.3f} ({t['facility']} {t['run']}, F_M {t['fm']:.4f})"
                    for t in tests) + ".", "",
        "## Sweep", "",
        *_sweep_table(sweeps, oarf_rpm, rpm), "",
        "## Both models at the test points (same C_T/sigma, same tip speed)", "",
        "difference: F_M rotornlp - F_M test.", "",
        "| facility run | collective test (deg) | C_T/sigma | F_M test | F_M new default | "
        "difference | F_M paper's model | difference |", "|---|---|---|---|---|---|---|---|"]
    for e in points:
        lines.append(
            f"| {e['facility']} {e['run']} | {e['collective_test_deg']:g} | "
            f"{e['CT_sigma']:.4f} | {e['FM_test']:.4f} | {_fmt(e.get('FM_new_default'))} | "
            f"{_fmt(e.get('FM_difference_new_default'), 3)} | "
            f"{_fmt(e.get('FM_paper_model'))} | {_fmt(e.get('FM_difference_paper_model'), 3)} |")
    rows = []
    for name, (lo, hi) in bands.items():
        for facility in ("OARF", "WADC"):
            a = _band(points, "FM_difference_new_default", lo, hi, facility)
            b = _band(points, "FM_difference_paper_model", lo, hi, facility)
            rows.append(f"| {name} ({lo:g} to {hi:g}) | {facility} | {_span(a)} | {_span(b)} |")
    lines += ["", "## Differences by thrust band", "",
              "| C_T/sigma band | facility | new default - test | paper's model - test |",
              "|---|---|---|---|", *rows, "",
              "## Reading", "", *_reading(points, bands)]
    return "\n".join(lines) + "\n"


INPUTS = ("hover_sweep.json", "paper_values.json")
OUTPUT = "hover_sweep.md"
QUICK = True  # compute(quick=True): the four sweeps at 3 C_T/sigma, no test points
QUICK_SWEEP = (0.06, 0.10, 0.13)
DESIGN_TOLERANCE = 0.02  # issue 13: F_M at C_T/sigma 0.13 within 0.02 of the test
BANDS_TABLE = {"low": (0.0, 0.065), "design": (0.075, 0.136), "high": (0.14, 1.0)}


def oarf_tip_mach(tip_speed_ft_s: float) -> float:
    """Tip Mach number of the OARF tests (sea-level standard atmosphere)."""
    from rotornlp.aero.atmosphere import standard_atmosphere

    return tip_speed_ft_s * FOOT / float(standard_atmosphere(0.0).speed_of_sound)


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """Both models' sweeps and the test-point comparison into out/hover_sweep.json + figure."""
    out = Path(out)
    test_rows = read_test_data()
    oarf = [r for r in test_rows if r["facility"] == "OARF" and r["CT"] > 0]
    oarf_tip_speed = float(np.mean([r["tip_speed_ft_s"] for r in oarf]))
    oarf_rpm = rpm_of_tip_speed(oarf_tip_speed)
    grid = QUICK_SWEEP if quick else SWEEP
    sweeps = {}
    for m, overrides in MODELS.items():
        sweeps[f"{m}_565rpm"] = sweep(grid, PAPER_RPM, overrides)
        sweeps[f"{m}_oarf_rpm"] = sweep(grid, oarf_rpm, overrides)
    points = [] if quick else compare_test_points(test_rows)
    doc = hover_only_document()
    at_design = {m: hover_point(PAPER_CT_SIGMA, PAPER_RPM, o, doc)["figure_of_merit"]
                 for m, o in MODELS.items()}
    test_fm = test_fm_at(test_rows, PAPER_CT_SIGMA)
    peaks = []
    for key in COMPARED_RUNS:
        best = max((r for r in test_rows if (r["facility"], r["run"]) == key),
                   key=lambda r: r["FM"])
        peaks.append({"facility": key[0], "run": key[1], "ct_sigma": best["CT_sigma"],
                      "fm": best["FM"]})
    failed = [(k, r["ct_sigma_target"]) for k, v in sweeps.items() for r in v
              if not r["converged"]]
    result = {
        "description": "rotornlp hover analysis of the XV-15 baseline over C_T/sigma, new "
                       "default and paper's model; test data from "
                       "results/data/xv15_hover_test.csv (see its header)",
        "models": {m: {"overrides": o, "label": LABELS[m]} for m, o in MODELS.items()},
        "test_solidity": TEST_SOLIDITY, "oarf_rpm": oarf_rpm,
        "oarf_tip_mach": oarf_tip_mach(oarf_tip_speed),
        "paper_ct_sigma": PAPER_CT_SIGMA, "paper_rpm": PAPER_RPM,
        "design_thrust_check": {
            **at_design, "test": test_fm, "test_run": " ".join(TEST_REFERENCE_RUN),
            "tolerance": DESIGN_TOLERANCE,
            "within": abs(at_design["new_default"] - test_fm) <= DESIGN_TOLERANCE},
        "shape": {k: shape_of(v) for k, v in sweeps.items()},
        "test_peaks": peaks, "bands": BANDS_TABLE, "sweeps": sweeps, "test_points": points,
        "test_data": test_rows, "not_converged": failed,
    }
    (out / "hover_sweep.json").write_text(json.dumps(result, indent=2) + "\n")
    paper_fm = json.loads((HERE / "paper_values.json").read_text())["baseline"]["figure_of_merit"]
    _plot(out / "hover_sweep.png", sweeps, test_rows, oarf_rpm, paper_fm)
    print(f"OARF rpm {oarf_rpm:.1f}; design thrust {result['design_thrust_check']}; "
          f"not converged: {failed or 'none'}")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
