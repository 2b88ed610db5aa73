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


def compare_test_points(test_rows, cd0: float) -> list[dict]:
    """rotornlp at the C_T/sigma and tip speed of every compared test point."""
    doc = hover_only_document()
    cp0 = profile_power_coefficient(cd0)
    out = []
    for row in test_rows:
        if (row["facility"], row["run"]) not in COMPARED_RUNS:
            continue
        if not CT_SIGMA_RANGE[0] <= row["CT_sigma"] <= CT_SIGMA_RANGE[1]:
            continue
        rpm = rpm_of_tip_speed(row["tip_speed_ft_s"])
        model = hover_point(row["CT_sigma"], rpm, document=doc)
        uncoupled = hover_point(row["CT_sigma"], rpm, ["section.layup.ply_angle_deg=0.0"],
                                document=doc)
        entry = {"facility": row["facility"], "run": row["run"],
                 "collective_test_deg": row["collective_075_deg"],
                 "tip_speed_ft_s": row["tip_speed_ft_s"], "rpm": rpm,
                 "CT_sigma": row["CT_sigma"], "FM_test": row["FM"], "CP_test": row["CP"],
                 "kappa_test_at_cd0": _kappa(row["CT"], row["CP"], cp0), "model": model,
                 "model_ply0": uncoupled}
        if model["converged"]:
            entry["FM_model"] = model["figure_of_merit"]
            entry["FM_difference"] = model["figure_of_merit"] - row["FM"]
            entry["CP_ratio"] = model["CP"] / row["CP"]
            entry["kappa_model"] = _kappa(model["CT"], model["CP"], cp0)
            # c_d0 that would close the power gap if rotornlp's induced power were right
            entry["cd0_equivalent"] = cd0 * (cp0 + row["CP"] - model["CP"]) / cp0
        if uncoupled["converged"]:
            entry["FM_model_ply0"] = uncoupled["figure_of_merit"]
            entry["FM_difference_ply0"] = uncoupled["figure_of_merit"] - row["FM"]
        out.append(entry)
    return out


def _plot(path, sweeps, test_rows, cd0, oarf_rpm):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cp0 = profile_power_coefficient(cd0)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    styles = {
        "rotornlp_oarf_rpm": ("C0", "-", f"rotornlp, {oarf_rpm:.0f} rpm (OARF tip speed)"),
        "rotornlp_565rpm": ("C1", "-", "rotornlp, 565 rpm (paper; WADC run 3 tip speed)"),
        "rotornlp_ply0_oarf_rpm": ("C0", ":", f"rotornlp, ply angle 0 deg, {oarf_rpm:.0f} rpm"),
    }
    for key, (color, line, label) in styles.items():
        ok = [r for r in sweeps[key] if r["converged"]]
        x = [r["CT_sigma"] for r in ok]
        axes[0].plot(x, [r["figure_of_merit"] for r in ok], line, color=color, label=label)
        axes[1].plot(x, [r["CP"] / MODEL_SOLIDITY for r in ok], line, color=color,
                     label=label)
    ct_line = np.linspace(0.03, 0.18, 100) * MODEL_SOLIDITY
    axes[0].plot(ct_line / MODEL_SOLIDITY, [momentum_figure_of_merit(c, cp0) for c in ct_line],
                 "--", color="0.5",
                 label=f"momentum theory, kappa = 1, c_d0 = {cd0} (ideal bound)")
    markers = {("OARF", "15"): ("o", "C3", "OARF run 15 (768 ft/s, M_tip 0.69)"),
               ("OARF", "14"): ("s", "C2", "OARF run 14 (768 ft/s, M_tip 0.69)"),
               ("WADC", "3"): ("^", "C4", "WADC run 3 (740 ft/s, 565 rpm)")}
    for key, (marker, color, label) in markers.items():
        rows = [r for r in test_rows if (r["facility"], r["run"]) == key and r["CT"] > 0]
        axes[0].plot([r["CT_sigma"] for r in rows], [r["FM"] for r in rows], marker,
                     color=color, mfc="none", label=label)
        axes[1].plot([r["CT_sigma"] for r in rows], [r["CP"] / TEST_SOLIDITY for r in rows],
                     marker, color=color, mfc="none", label=label)
    paper_fm = json.loads((HERE / "paper_values.json").read_text())["baseline"]["figure_of_merit"]
    axes[0].plot([PAPER_CT_SIGMA], [paper_fm], "*",
                 color="k", ms=13, label="paper baseline (composite blade), 0.7419")
    axes[0].set_ylabel("figure of merit F_M")
    axes[0].set_ylim(0.3, 1.0)
    axes[1].set_ylabel("C_P / sigma")
    axes[1].set_ylim(0.0, 0.025)
    for ax in axes:
        ax.set_xlabel("C_T / sigma")
        ax.set_xlim(0.0, 0.18)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower right")
    fig.suptitle("XV-15 hover: rotornlp (baseline composite blade, thin-airfoil c_d0 = 0.008, "
                 "Peters-He) vs full-scale metal-blade test data", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _fmt(value, digits=4):
    return "—" if value is None else f"{value:.{digits}f}"


BANDS = {"low": (0.0, 0.065), "design": (0.075, 0.136), "high": (0.14, 1.0)}


def _band_range(points, band, key, facility=None, bands=BANDS):
    """(min, max) of ``key`` over the converged test points of a C_T/sigma band."""
    lo, hi = bands[band]
    values = [p[key] for p in points if lo <= p["CT_sigma"] <= hi and key in p
              and (facility is None or p["facility"] == facility)]
    return (min(values), max(values)) if values else (float("nan"), float("nan"))


def _span(pair, digits=2):
    return f"{pair[0]:.{digits}f} to {pair[1]:.{digits}f}"


def _sweep_value(sweeps, key, ct_sigma, field="figure_of_merit"):
    """``field`` of the sweep point nearest ``ct_sigma`` (the point itself when on the grid)."""
    row = min(sweeps[key], key=lambda r: abs(r["ct_sigma_target"] - ct_sigma))
    return row[field]


def render(data: dict) -> str:
    """hover_sweep.md from hover_sweep.json and paper_values.json (nothing solved)."""
    paper = data["paper_values.json"]
    data = data["hover_sweep.json"]
    sweeps, points, cd0, oarf_rpm = (data["sweeps"], data["test_points"], data["cd0"],
                                     data["oarf_rpm"])
    cp0 = profile_power_coefficient(cd0)
    rpm = data["paper_rpm"]
    by = {k: {r["ct_sigma_target"]: r for r in v} for k, v in sweeps.items()}
    lines = [
        "# XV-15 hover: rotornlp F_M over C_T/sigma beside full-scale test data",
        "",
        "Regenerate: `python results/make_hover_sweep.py` (writes this file, "
        "`hover_sweep.json`, `hover_sweep.png`; 3-4 minutes). Test data: "
        "`results/data/xv15_hover_test.csv` (its header gives the provenance of every number: "
        "tabulated values of NASA/CR-2017-219486 App. A, Tables A-2 (OARF, the Felker, "
        "Betzina & Signor NASA TM-86833 test) and A-3 (WADC, NASA CR-114626), as transcribed "
        "in a public repository; not re-checked against the reports).",
        "",
        "![hover sweep](hover_sweep.png)",
        "",
        "## rotornlp sweep (baseline composite blade, sea level)",
        "",
        f"kappa: rotornlp's induced-power factor C_P(c_d0 = 0) / (C_T^1.5/sqrt 2) at "
        f"{oarf_rpm:.0f} rpm. Momentum F_M: kappa = 1 with the blade-element profile power "
        f"C_P0 = {cp0:.3e} of c_d0 = {cd0} (no rotornlp output in it). Tip elastic twist: "
        "nose-up positive.",
        "",
        f"| C_T/sigma | F_M {rpm:g} rpm | F_M {oarf_rpm:.0f} rpm | F_M ply 0, {oarf_rpm:.0f} rpm | "
        f"kappa | momentum F_M (kappa 1) | tip twist {rpm:g} rpm (deg) | "
        f"tip twist ply 0 (deg) | alpha 0.75R {rpm:g} rpm (deg) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in sorted(by["rotornlp_565rpm"]):
        a = by["rotornlp_565rpm"].get(c, {})
        b = by["rotornlp_oarf_rpm"].get(c, {})
        p = by["rotornlp_ply0_oarf_rpm"].get(c, {})
        i = by["rotornlp_cd0_zero_oarf_rpm"].get(c, {})
        kappa = 1.0 / i["figure_of_merit"] if i.get("converged") else None
        mom = momentum_figure_of_merit(b["CT"], cp0) if b.get("converged") else None
        lines.append(
            f"| {c:.2f} | {_fmt(a.get('figure_of_merit'))} | {_fmt(b.get('figure_of_merit'))} "
            f"| {_fmt(p.get('figure_of_merit'))} | {_fmt(kappa, 3)} | {_fmt(mom)} "
            f"| {_fmt(a.get('tip_elastic_twist_deg'), 2)} "
            f"| {_fmt(p.get('tip_elastic_twist_deg'), 2)} | {_fmt(a.get('alpha_075_deg'), 2)} |")
    lines += [
        "",
        "## rotornlp at the test points (same C_T/sigma, same tip speed)",
        "",
        "difference: F_M rotornlp - F_M test. kappa_test: the induced-power factor the measured "
        f"C_P implies if the profile power were the blade-element C_P0 of c_d0 = {cd0}. "
        "c_d0 equivalent: the constant c_d0 that would close the measured power gap if "
        "rotornlp's induced power were right.",
        "",
        "| facility run | collective test (deg) | C_T/sigma | F_M test | F_M rotornlp | "
        "difference | F_M rotornlp ply 0 | C_P rotornlp / test | kappa rotornlp | kappa_test | "
        "c_d0 equivalent |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for e in points:
        lines.append(
            f"| {e['facility']} {e['run']} | {e['collective_test_deg']:g} | "
            f"{e['CT_sigma']:.4f} | {e['FM_test']:.4f} | {_fmt(e.get('FM_model'))} | "
            f"{_fmt(e.get('FM_difference'), 3)} | {_fmt(e.get('FM_model_ply0'))} | "
            f"{_fmt(e.get('CP_ratio'), 3)} | {_fmt(e.get('kappa_model'), 3)} | "
            f"{e['kappa_test_at_cd0']:.3f} | {_fmt(e.get('cd0_equivalent'), 4)} |")
    lines += ["", _discussion(data, paper["baseline"])]
    return "\n".join(lines) + "\n"


def _test_scatter(test_rows):
    """F_M differences inside the test data: OARF run 15 - run 14 at equal collective, and
    WADC run 3 - OARF run 15 with run 15 interpolated linearly in C_T/sigma."""
    def run(facility, number):
        return sorted((r for r in test_rows if (r["facility"], r["run"]) == (facility, number)
                       and r["CT"] > 0), key=lambda r: r["CT_sigma"])

    run14 = {r["collective_075_deg"]: r["FM"] for r in run("OARF", "14")}
    run15 = run("OARF", "15")
    between = [r["FM"] - run14[r["collective_075_deg"]] for r in run15
               if r["collective_075_deg"] in run14 and r["collective_075_deg"] >= 4]
    x15 = [r["CT_sigma"] for r in run15]
    wadc = [r["FM"] - float(np.interp(r["CT_sigma"], x15, [q["FM"] for q in run15]))
            for r in run("WADC", "3") if x15[0] <= r["CT_sigma"] <= x15[-1]]
    shared = [c for c in run14 if c >= 4 and c in {r["collective_075_deg"] for r in run15}]

    def span(values):
        return (min(values), max(values)) if values else (float("nan"), float("nan"))

    return span(between), span(wadc), span(shared)


def _discussion(data: dict, paper_baseline: dict) -> str:
    sweeps, points, test_rows, cd0, oarf_rpm = (data["sweeps"], data["test_points"],
                                                data["test_data"], data["cd0"], data["oarf_rpm"])
    model = data["model"]
    cp0 = profile_power_coefficient(cd0)
    oarf_low = _band_range(points, "low", "FM_difference", "OARF")
    wadc_low = _band_range(points, "low", "FM_difference", "WADC")
    ply0_low = _band_range(points, "low", "FM_difference_ply0", "OARF")
    cd0_low = _band_range(points, "low", "cd0_equivalent")
    oarf_design = _band_range(points, "design", "FM_difference", "OARF")
    wadc_design = _band_range(points, "design", "FM_difference", "WADC")
    kappa_model = _band_range(points, "design", "kappa_model")
    kappa_oarf = _band_range(points, "design", "kappa_test_at_cd0", "OARF")
    kappa_wadc = _band_range(points, "design", "kappa_test_at_cd0", "WADC")
    cd0_design = _band_range(points, "design", "cd0_equivalent", "OARF")
    high = _band_range(points, "high", "FM_difference")
    cd0_high = _band_range(points, "high", "cd0_equivalent")
    fm_high = _band_range(points, "high", "FM_model")
    grid = [r["ct_sigma_target"] for r in sweeps["rotornlp_565rpm"]]
    lo_c, hi_c = min(grid), max(grid)
    base, ply0 = "rotornlp_oarf_rpm", "rotornlp_ply0_oarf_rpm"
    rpm_gap = max(abs(a["figure_of_merit"] - b["figure_of_merit"]) for a, b in
                  zip(sweeps["rotornlp_565rpm"], sweeps[base], strict=True))
    design_ply_gap = abs(_sweep_value(sweeps, base, data["paper_ct_sigma"])
                         - _sweep_value(sweeps, ply0, data["paper_ct_sigma"]))
    twist = (_sweep_value(sweeps, base, hi_c, "tip_elastic_twist_deg"),
             _sweep_value(sweeps, base, lo_c, "tip_elastic_twist_deg"))
    twist0 = (_sweep_value(sweeps, ply0, hi_c, "tip_elastic_twist_deg"),
              _sweep_value(sweeps, ply0, lo_c, "tip_elastic_twist_deg"))
    paper_fm = paper_baseline["figure_of_merit"]
    paper_ct = data["paper_ct_sigma"] * MODEL_SOLIDITY
    paper_cp = paper_ct**1.5 / math.sqrt(2.0) / paper_fm
    paper_kappa = _kappa(paper_ct, paper_cp, cp0)
    model_013 = _sweep_value(sweeps, "rotornlp_565rpm", data["paper_ct_sigma"])
    momentum_gap = max(momentum_figure_of_merit(r["CT"], cp0) - r["figure_of_merit"]
                       for r in sweeps[base])
    kappa_low = 1.0 / _sweep_value(sweeps, "rotornlp_cd0_zero_oarf_rpm", lo_c)
    alpha_high = _sweep_value(sweeps, base, hi_c, "alpha_075_deg")
    oarf_runs, wadc_oarf, collectives = _test_scatter(test_rows)
    peaks = [max((r for r in test_rows if (r["facility"], r["run"]) == key),
                 key=lambda r: r["FM"])["CT_sigma"] for key in COMPARED_RUNS]
    ply, slope, states = model["ply_deg"], model["lift_slope"], model["radial_states"]
    bands, ct_paper, mach = data["bands"], data["paper_ct_sigma"], data["oarf_tip_mach"]
    return f"""## Why rotornlp and the test differ

The test rotor is the XV-15's original **metal** rotor; rotornlp analyses the paper's
**composite** baseline (the same chord law and built-in twist, a CUS box at {ply:g} deg ply
angle) with the paper's aerodynamic model: thin-airfoil lift (slope {slope:g}/rad,
Prandtl-Glauert), one constant c_d0 = {cd0}, {states}-state axisymmetric Peters-He
inflow. Nothing was tuned to the test data or to the paper's numbers. Bands below: low
C_T/sigma <= {bands['low'][1]}, design {bands['design'][0]}-{bands['design'][1]},
high >= {bands['high'][0]}.

* **rotornlp is an almost ideal rotor.** Its induced-power factor is kappa =
  {_span(kappa_model, 3)} in the design band ({kappa_low:.3f} at C_T/sigma {lo_c}, where the
  built-in twist is far from ideal), and its profile power is the blade-element value of the
  constant c_d0 within the tolerance of tests/test_hover_sweep.py, so it stays
  within {momentum_gap:.3f} of the momentum-theory bound (kappa = 1, grey dashed) over the
  whole sweep. It has **no tip loss and no
  wake contraction** (the Peters-He model is a linear actuator-disk inflow: the concentration
  of induced velocity near the tip by a 3-bladed rotor's contracting tip vortices is outside
  it) and **no lift-dependent drag, drag rise or stall** (thin airfoil, one c_d0).
* **Low thrust: the gap is largely the composite blade's elastic twist.** rotornlp is
  {_span(oarf_low)} above OARF and {_span(wadc_low)} above WADC run 3. The measured power
  there implies an equivalent constant c_d0 of only {_span(cd0_low, 4)} (close to the paper's
  {cd0}): profile power dominates and the constant-c_d0 model is least wrong. But the CUS
  box twists the tip {twist[0]:.1f} to {twist[1]:.1f} deg nose-up (over the sweep), which
  unloads less of the washed-out tip than a blade without extension-twist coupling; with ply
  angle 0 deg (tip twist {twist0[1]:.1f} to {twist0[0]:.1f} deg, the closer analogue of the
  metal blade) rotornlp is {_span(ply0_low)} from OARF in that band.
* **Design thrust: rotornlp is {_span(oarf_design)} above OARF** ({_span(wadc_design)} above
  WADC run 3). The measured power needs kappa_test = {_span(kappa_oarf)} (OARF) /
  {_span(kappa_wadc)} (WADC) with c_d0 = {cd0}, or, with rotornlp's induced power, an
  equivalent c_d0 = {_span(cd0_design, 4)} (OARF): the tip-loss/contraction and
  lift-dependent-drag terms the model does not have. The XV-15 sections are also thick
  inboard (/work/shared/data/xv15_airfoils.md), where c_d0 = {cd0} is low. Elasticity does
  not explain this gap: at C_T/sigma {ct_paper} the ply-0 and {ply:g}-deg blades
  differ by {design_ply_gap:.4f} in F_M.
* **High thrust: the measured F_M peaks at C_T/sigma {min(peaks):.2f} to {max(peaks):.2f}
  (OARF 14, 15, WADC 3) and falls; rotornlp keeps rising** ({_span(fm_high, 3)}), so the
  gap grows to {_span(high)} and the equivalent c_d0 to {_span(cd0_high, 3)}. That is blade
  stall and drag divergence (alpha at 0.75R reaches {alpha_high:.1f} deg at C_T/sigma {hi_c},
  tip Mach {mach:.2f}), which a linear lift slope with a constant c_d0 cannot produce:
  its F_M tends to 1/kappa as C_T grows.
* **Tip speed** ({data['paper_rpm']:g} vs {oarf_rpm:.0f} rpm) moves rotornlp's F_M by at most
  {rpm_gap:.4f}: the model's only Mach effect is the Prandtl-Glauert lift slope.
* **The test scatter is not small.** At equal collective
  ({collectives[0]:g}-{collectives[1]:g} deg) OARF run 15 is {_span(oarf_runs, 3)} above
  run 14, and WADC run 3 lies {_span(wadc_oarf, 3)} from OARF run 15 (run 15 interpolated
  in C_T/sigma) with more scatter: two facilities years apart,
  different rigs and corrections. Differences of a few hundredths are within that scatter;
  the design-band gap to OARF is not.
* **The paper's baseline F_M = {paper_fm} at C_T/sigma
  {data['paper_ct_sigma']}** is below rotornlp ({model_013:.4f}) and inside the OARF band
  near that thrust. With the paper's stated model it needs kappa = {paper_kappa:.2f}
  (c_d0 = {cd0}), which thin-airfoil theory with Peters-He inflow does not give, so the paper
  must have carried losses it does not state (results/baseline.md); its blade is also not the
  tested blade, so the proximity validates neither.

In short, rotornlp reproduces what the paper's aerodynamic model predicts (momentum limits
included); against the metal-blade test it is optimistic by {_span(oarf_design)} in F_M at
the design thrust and misses the high-thrust fall-off, because the model has no tip loss or
wake contraction, no lift-dependent drag and no stall. Closing that needs airfoil tables
(c_l, c_d against alpha and Mach) and a tip-loss or contracted-wake inflow, not a retuned c_d0.
"""


INPUTS = ("hover_sweep.json", "paper_values.json")
OUTPUT = "hover_sweep.md"
QUICK = True  # compute(quick=True): the four sweeps at 3 C_T/sigma, no test points
QUICK_SWEEP = (0.06, 0.10, 0.13)


def oarf_tip_mach(tip_speed_ft_s: float) -> float:
    """Tip Mach number of the OARF tests (sea-level standard atmosphere)."""
    from rotornlp.aero.atmosphere import standard_atmosphere

    return tip_speed_ft_s * FOOT / float(standard_atmosphere(0.0).speed_of_sound)


def model_settings(problem) -> dict:
    """The model facts the page states (problems/xv15.yaml)."""
    return {"radial_states": problem.inflow.radial_states,
            "lift_slope": problem.airfoil.lift_slope,
            "ply_deg": float(read_document(PROBLEM)["section"]["layup"]["ply_angle_deg"])}


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """The sweeps and the test-point comparison into out/hover_sweep.json and the figure."""
    out = Path(out)
    test_rows = read_test_data()
    problem = load_problem(PROBLEM)
    cd0 = float(problem.airfoil.cd0)
    oarf = [r for r in test_rows if r["facility"] == "OARF" and r["CT"] > 0]
    oarf_tip_speed = float(np.mean([r["tip_speed_ft_s"] for r in oarf]))
    oarf_rpm = rpm_of_tip_speed(oarf_tip_speed)
    grid = QUICK_SWEEP if quick else SWEEP
    sweeps = {"rotornlp_565rpm": sweep(grid, PAPER_RPM),
              "rotornlp_oarf_rpm": sweep(grid, oarf_rpm),
              "rotornlp_ply0_oarf_rpm": sweep(grid, oarf_rpm, ["section.layup.ply_angle_deg=0.0"]),
              "rotornlp_cd0_zero_oarf_rpm": sweep(grid, oarf_rpm, ["airfoil.cd0=0.0"])}
    points = [] if quick else compare_test_points(test_rows, cd0)
    failed = [(k, r["ct_sigma_target"]) for k, v in sweeps.items() for r in v
              if not r["converged"]] + [(p["facility"] + p["run"], p["CT_sigma"])
                                        for p in points for m in (p["model"], p["model_ply0"])
                                        if not m["converged"]]
    result = {
        "description": "rotornlp hover analysis of the XV-15 baseline over C_T/sigma; test "
                       "data from results/data/xv15_hover_test.csv (see its header)",
        "cd0": cd0, "test_solidity": TEST_SOLIDITY, "oarf_rpm": oarf_rpm,
        "oarf_tip_mach": oarf_tip_mach(oarf_tip_speed),
        "profile_power_coefficient_blade_element": profile_power_coefficient(cd0),
        "paper_ct_sigma": PAPER_CT_SIGMA, "paper_rpm": PAPER_RPM,
        "model": model_settings(problem),
        "bands": BANDS, "sweeps": sweeps, "test_points": points, "test_data": test_rows,
        "not_converged": failed,
    }
    (out / "hover_sweep.json").write_text(json.dumps(result, indent=2) + "\n")
    if not quick:
        _plot(out / "hover_sweep.png", sweeps, test_rows, cd0, oarf_rpm)
    print(f"OARF rpm {oarf_rpm:.1f}; not converged: {failed or 'none'}")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
