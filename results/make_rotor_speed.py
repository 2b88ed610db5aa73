"""Rotor speed as a design variable (paper, rotor-speed study; issue 9), beside the paper.

    python results/make_rotor_speed.py
    python results/make_rotor_speed.py --paper-model --out results/paper_model   # paper's model

writes ``rotor_speed.json`` (every optimum with its Ipopt status and KKT certificate, and the
analysis sweeps), ``rotor_speed.md`` (the table, the paper's numbers beside) and
``rotor_speed.png`` (F_M against the hover rpm and eta against the cruise rpm, analysis
sweeps at the baseline and at the ply-only optimum ply angle, the torque limit marked).

Studies (problems/xv15.yaml, thin-wall sections, CUS layup), each run twice, once with the
paper's trim (C_T/sigma held, ``trim: ct_sigma``) and once holding the thrust (``trim:
thrust``: the thrust of the nominal C_T/sigma at the nominal rpm; aircraft weight in hover,
drag in cruise), with the shaft torque limit 14,688 N m and the tip Mach limits of the file:

* hover rpm optimum at the initial ply angle (5 deg): hover only, maximize F_M over Omega;
* cruise rpm optimum at the initial ply angle and at the ply-only optimum ply angle (the
  0.5 F_M + 0.5 eta ply study, run here): cruise only, maximize eta over Omega;
* hover rpm optimum at the ply-only optimum ply angle (the gain left in hover);
* joint ply + both rpm optimum (0.5 F_M + 0.5 eta) against the ply-only optimum.

Each optimum is an Ipopt solve of the SAND NLP (rotornlp.nlp) from the converged analysis at
the nominal rpm; the KKT certificate is rotornlp.kkt's, recomputed from the returned point.
"""

from __future__ import annotations

import copy
import json
import sys
import time
from pathlib import Path

import numpy as np

from rotornlp.analysis import solve_analysis
from rotornlp.kkt import within
from rotornlp.nlp import SandProblem
from rotornlp.problem import read_document

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _paper_model import (  # noqa: E402
    FIXED_BOX_OVERRIDES,
    PAPER_MODEL_OVERRIDES,
    StudyModel,
    model_record,
    split_paper_model,
)

MODEL = StudyModel()  # compute(argv=["--paper-model"]): PAPER_MODEL_OVERRIDES first
MODEL_OVERRIDES = MODEL.overrides
load_problem = MODEL.load_problem


HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "xv15.yaml"
TRIMS = ("ct_sigma", "thrust")
TORQUE_LIMIT = 14688.0  # N m, paper (130,000 lb-in)

# the paper's rotor-speed paragraph (Soykasap & Hodges), and its baseline and ply optimum
PAPER = {
    "baseline": {"figure_of_merit": 0.7419, "hover_rpm": 565.0, "cruise_rpm": 458.0},
    "ply_optimum_deg": -23.01,
    "hover_initial_ply": {"rpm": 617.5, "figure_of_merit": 0.7462},
    "cruise_initial_ply": {"rpm": 414.6, "eta": 0.8426},
    "cruise_optimal_ply": {"rpm": 394.5, "eta": 0.8762},
    "gain_left_percent": {"hover": "< 0.2", "cruise": "0.8 (at the torque limit)"},
}
METRIC = {"hover": "figure_of_merit", "cruise": "eta"}


def document(conditions=("hover", "cruise")) -> dict:
    """problems/xv15.yaml with only ``conditions`` (weights 1 for one, else the file's)."""
    doc = read_document(PROBLEM)
    doc["conditions"] = {k: v for k, v in doc["conditions"].items() if k in conditions}
    if len(conditions) == 1:
        doc["objective"]["weights"] = {conditions[0]: 1.0}
    cons = doc.get("constraints", {})
    for key in ("alpha_075_max_deg",):
        if isinstance(cons.get(key), dict):
            cons[key] = {k: v for k, v in cons[key].items() if k in conditions}
    placement = cons.get("frequency_placement")
    if isinstance(placement, dict) and "conditions" in placement:
        placement["conditions"] = [c for c in placement["conditions"] if c in conditions]
    return doc


def trim_overrides(trim: str, conditions) -> list[str]:
    return [f"conditions.{c}.trim={trim}" for c in conditions]


def ply_fixed(ply_deg: float) -> list[str]:
    return ["design.study=custom", "design.free.ply_angle=false",
            f"section.layup.ply_angle_deg={ply_deg!r}"]


def optimize(doc: dict, overrides: list[str]) -> dict:
    """One SAND solve; the row of the results table (SI and rpm)."""
    t0 = time.perf_counter()
    problem = load_problem(copy.deepcopy(doc), overrides)
    sand = SandProblem(problem)
    w0, start = sand.start_from_analysis()
    opt = sand.solve(w0)
    seconds = time.perf_counter() - t0
    props = sand.model.blade.properties(opt.design)
    conditions = {}
    for name in sand.condition_names:
        out = sand.model.condition_outputs(name, opt.states[name], opt.design, props,
                                           omega=opt.rotor_speeds[name])
        conditions[name] = {k: out[k] for k in ("rpm", "helical_tip_mach", "thrust_N",
                                                "torque_Nm", "power_W", "CT_sigma",
                                                "collective_deg", "alpha_075_deg",
                                                "tip_elastic_twist_deg", "metric")}
        conditions[name]["start_metric"] = start.conditions[name].outputs["metric"]
    active = [k for k, v in opt.constraints.items() if v["active"]]
    for name in sand.speed_names:  # rotor speed at a bound (a variable bound, not a row)
        lower, upper = problem.condition(name).omega_bounds
        omega = opt.rotor_speeds[name]
        if omega <= lower * (1 + 1e-7):
            active.append(f"rpm_{name} >= {lower * 30 / np.pi:.0f}")
        elif omega >= upper * (1 - 1e-7):
            active.append(f"rpm_{name} <= {upper * 30 / np.pi:.0f}")
    return {
        "overrides": overrides,
        "status": opt.status,
        "return_status": opt.return_status,
        "iterations": opt.iterations,
        "kkt_within": bool(within(opt.kkt)),
        "kkt": opt.kkt,
        "objective": opt.objective,
        "start_objective": start.objective,
        "ply_angle_deg": float(np.degrees(np.ravel(opt.design.ply_angle)[0])),
        "conditions": conditions,
        "free_speeds": list(sand.speed_names),
        "active_constraints": active,
        "seconds": seconds,
    }


def sweep(condition: str, trim: str, ply_deg: float, rpms) -> list[dict]:
    """Analysis of one condition over rpm at a fixed ply angle (thrust trim: the nominal
    thrust given as thrust_N)."""
    doc = document((condition,))
    base = load_problem(copy.deepcopy(doc)).condition(condition)
    extra = []
    if trim == "thrust":
        doc["conditions"][condition].pop("ct_sigma", None)
        extra = [f"conditions.{condition}.trim=thrust",
                 f"conditions.{condition}.thrust_N={base.thrust!r}"]
    points = []
    for rpm in rpms:
        problem = load_problem(copy.deepcopy(doc), ply_fixed(ply_deg) + extra
                               + [f"conditions.{condition}.rpm={float(rpm)!r}"])
        a = solve_analysis(problem)
        c = a.conditions[condition]
        point = {"rpm": float(rpm), "converged": bool(c.converged)}
        if c.converged:
            point.update({k: c.outputs[k] for k in ("metric", "torque_Nm", "thrust_N",
                                                    "CT_sigma", "alpha_075_deg")})
            point["helical_tip_mach"] = problem.condition(condition).helical_tip_mach
        points.append(point)
    return points


def run() -> dict:
    t0 = time.perf_counter()
    both = ("hover", "cruise")
    studies: dict = {}
    # ply-only optimum (0.5 F_M + 0.5 eta, speeds fixed): the "optimal ply angle"
    studies["ply_only"] = optimize(document(both), ["design.study=ply"])
    ply_opt = studies["ply_only"]["ply_angle_deg"]
    ply_init = float(read_document(PROBLEM)["section"]["layup"]["ply_angle_deg"])
    for trim in TRIMS:
        s = {}
        for name, condition, ply in (("hover_initial_ply", "hover", ply_init),
                                     ("hover_optimal_ply", "hover", ply_opt),
                                     ("cruise_initial_ply", "cruise", ply_init),
                                     ("cruise_optimal_ply", "cruise", ply_opt)):
            s[name] = optimize(document((condition,)), ply_fixed(ply)
                               + trim_overrides(trim, (condition,))
                               + [f"design.rotor_speed.free=[{condition}]"])
            print(f"{trim} {name}: {s[name]['status']} "
                  f"{s[name]['conditions'][condition]['rpm']:.1f} rpm "
                  f"{s[name]['objective']:.5f} ({s[name]['seconds']:.0f} s)", flush=True)
        s["hover_initial_ply_wide_bounds"] = optimize(
            document(("hover",)), ply_fixed(ply_init) + trim_overrides(trim, ("hover",))
            + ["design.rotor_speed.free=[hover]", "design.rotor_speed.bounds_rpm.hover=[300, 650]"])
        s["cruise_optimal_ply_no_torque_limit"] = optimize(
            document(("cruise",)), ply_fixed(ply_opt) + trim_overrides(trim, ("cruise",))
            + ["design.rotor_speed.free=[cruise]", "constraints.shaft_torque_max_N_m=null"])
        s["joint_ply_rpm"] = optimize(document(both), ["design.study=ply"]
                                      + trim_overrides(trim, both)
                                      + ["design.rotor_speed.free=[hover, cruise]"])
        print(f"{trim} joint: {s['joint_ply_rpm']['status']} "
              f"{s['joint_ply_rpm']['objective']:.5f}", flush=True)
        studies[trim] = s
    sweeps = {}
    hover_rpms = np.arange(500.0, 650.1, 15.0)
    cruise_rpms = np.arange(350.0, 500.1, 15.0)
    for trim in TRIMS:
        for label, ply in (("initial_ply", ply_init), ("optimal_ply", ply_opt)):
            sweeps[f"hover_{trim}_{label}"] = sweep("hover", trim, ply, hover_rpms)
            sweeps[f"cruise_{trim}_{label}"] = sweep("cruise", trim, ply, cruise_rpms)
    tip = load_problem(PROBLEM).constraints.tip_mach_max
    return {"paper": PAPER, "ply_initial_deg": ply_init, "ply_optimal_deg": ply_opt,
            "tip_mach_max": dict(tip),
            "torque_limit_N_m": TORQUE_LIMIT, "settings": settings(),
            "studies": studies, "sweeps": sweeps,
            "seconds": time.perf_counter() - t0}


def settings() -> dict:
    """The problem-file values the page states (problems/xv15.yaml, rotornlp.kkt's gate)."""
    import inspect

    doc, problem = read_document(PROBLEM), load_problem(PROBLEM)
    gate = {name: par.default for name, par in inspect.signature(within).parameters.items()
            if par.default is not inspect.Parameter.empty}
    return {"rpm_bounds": {c: [float(v) for v in b]
                           for c, b in doc["design"]["rotor_speed"]["bounds_rpm"].items()},
            "conditions": {c: {"rpm": problem.condition(c).rpm,
                               "ct_sigma": problem.condition(c).ct_sigma,
                               "airspeed_kt": doc["conditions"][c]["airspeed_kt"]}
                           for c in ("hover", "cruise")},
            "kkt_gate": gate}


# ---------------------------------------------------------------------------------------------
def _row(label, study, condition, paper_rpm="", paper_metric=""):
    c = study["conditions"][condition]
    gain = 100.0 * (c["metric"] / c["start_metric"] - 1.0)
    k = study["kkt"]["scaled"]
    return (f"| {label} | {study['ply_angle_deg']:.2f} | {c['rpm']:.1f} | {paper_rpm} | "
            f"{c['metric']:.4f} | {paper_metric} | {gain:+.2f} | {c['torque_Nm']:.0f} | "
            f"{c['helical_tip_mach']:.3f} | {', '.join(study['active_constraints']) or '-'} | "
            f"{study['status']} ({study['iterations']} it) | {k['stationarity']:.1e} / "
            f"{k['primal_infeasibility']:.1e} / {k['complementarity']:.1e} |")


def markdown(data: dict, paper: dict) -> str:
    p = data["paper"]
    st = data["settings"]
    bounds, cond, gate = st["rpm_bounds"], st["conditions"], st["kkt_gate"]
    tip = data["tip_mach_max"]
    lines = [
        "# Rotor speed as a design variable (issue 9, paper's rotor-speed study)",
        "",
        "Generated by `python results/make_rotor_speed.py` (rotornlp SAND NLP, Ipopt; "
        f"{data['seconds']:.0f} s). Shaft torque limit {data['torque_limit_N_m']:.0f} N m "
        f"(paper, {paper['rotor_speed']['torque_limit_lb_in']:,} lb-in), helical tip Mach limits "
        f"{tip['hover']:.2f} hover / {tip['cruise']:.2f} cruise and rpm bounds hover "
        f"[{bounds['hover'][0]:g}, {bounds['hover'][1]:g}], cruise [{bounds['cruise'][0]:g}, "
        f"{bounds['cruise'][1]:g}] (problems/xv15.yaml, ASSUMPTION). "
        f"Initial ply angle {data['ply_initial_deg']:.1f} deg (CUS); the ply-only optimum "
        f"(0.5 F_M + 0.5 eta, speeds fixed) is {data['ply_optimal_deg']:.2f} deg here "
        f"(paper {p['ply_optimum_deg']} deg).",
        "",
        "Gain: the metric at the optimum rpm against the same blade at the nominal rpm "
        f"({cond['hover']['rpm']:g} hover, {cond['cruise']['rpm']:g} cruise). KKT: scaled "
        "stationarity / primal infeasibility / complementarity of rotornlp.kkt (CI gate "
        f"{gate['stationarity']:g} / {gate['feasibility']:g} / {gate['complementarity']:g}).",
        "",
    ]
    header = ("| study | ply (deg) | rpm | paper rpm | metric | paper | gain % | torque (N m) | "
              "tip Mach | active | Ipopt | KKT |")
    rule = "|" + "---|" * 12
    for trim in TRIMS:
        s = data["studies"][trim]
        held = {c: s[f"{c}_initial_ply"]["conditions"][c]["thrust_N"] for c in cond}
        title = ("C_T/sigma held (trim: ct_sigma; the paper states its conditions as C_T/sigma)"
                 if trim == "ct_sigma" else
                 f"thrust held (trim: thrust; hover {held['hover']:,.0f} N, cruise "
                 f"{held['cruise']:,.0f} N)")
        lines += [f"## {title}", "", header, rule,
                  _row("hover, initial ply", s["hover_initial_ply"], "hover",
                       p["hover_initial_ply"]["rpm"], p["hover_initial_ply"]["figure_of_merit"]),
                  _row("hover, initial ply, wider rpm bounds",
                       s["hover_initial_ply_wide_bounds"], "hover"),
                  _row("hover, optimal ply", s["hover_optimal_ply"], "hover", "",
                       f"gain < {paper['rotor_speed']['gain_left_hover_percent_below']}%"),
                  _row("cruise, initial ply", s["cruise_initial_ply"], "cruise",
                       p["cruise_initial_ply"]["rpm"], p["cruise_initial_ply"]["eta"]),
                  _row("cruise, optimal ply", s["cruise_optimal_ply"], "cruise",
                       p["cruise_optimal_ply"]["rpm"], p["cruise_optimal_ply"]["eta"]),
                  _row("cruise, optimal ply, no torque limit",
                       s["cruise_optimal_ply_no_torque_limit"], "cruise"),
                  ""]
        j, ply = s["joint_ply_rpm"], data["studies"]["ply_only"]
        gain = 100.0 * (j["objective"] / ply["objective"] - 1.0)
        lines += [
            f"Joint ply + rpm (0.5 F_M + 0.5 eta): objective {j['objective']:.5f} against "
            f"the ply-only {ply['objective']:.5f} ({gain:+.2f}%), ply "
            f"{j['ply_angle_deg']:.2f} deg, hover {j['conditions']['hover']['rpm']:.1f} rpm "
            f"(F_M {j['conditions']['hover']['metric']:.4f}, torque "
            f"{j['conditions']['hover']['torque_Nm']:.0f} N m), cruise "
            f"{j['conditions']['cruise']['rpm']:.1f} rpm (eta "
            f"{j['conditions']['cruise']['metric']:.4f}, torque "
            f"{j['conditions']['cruise']['torque_Nm']:.0f} N m); active: "
            f"{', '.join(j['active_constraints']) or '-'}; {j['status']}, KKT within the "
            f"gate: {j['kkt_within']}. Ply-only: F_M "
            f"{ply['conditions']['hover']['metric']:.4f}, eta "
            f"{ply['conditions']['cruise']['metric']:.4f}. Paper: gain left "
            f"{p['gain_left_percent']['hover']}% hover, {p['gain_left_percent']['cruise']}% "
            "cruise.", ""]
    lines += discussion(data, paper)
    return "\n".join(lines) + "\n"


def torque_limited_rpm(thrust: float, airspeed: float, eta: float, torque: float) -> float:
    """rpm at which Q_r = T V / (eta Omega) equals ``torque`` (axial flight, P = T V / eta)."""
    return thrust * airspeed / (eta * torque) * 30.0 / np.pi


def discussion(data: dict, paper: dict) -> list[str]:
    """The comparison with the paper, numbers from ``data`` and paper_values.json."""
    s, p = data["studies"], data["paper"]
    cond, bounds = data["settings"]["conditions"], data["settings"]["rpm_bounds"]
    base, both = paper["baseline"], paper["table_2"]["both"]
    ct, th = s["ct_sigma"], s["thrust"]
    cruise = th["cruise_optimal_ply"]["conditions"]["cruise"]
    thrust, airspeed = cruise["thrust_N"], cond["cruise"]["airspeed_kt"] * 1852 / 3600
    paper_limit = torque_limited_rpm(thrust, airspeed, p["cruise_optimal_ply"]["eta"],
                                     data["torque_limit_N_m"])
    paper_initial = torque_limited_rpm(thrust, airspeed, p["cruise_initial_ply"]["eta"],
                                       data["torque_limit_N_m"])
    ours_limit = torque_limited_rpm(thrust, airspeed, cruise["metric"],
                                    data["torque_limit_N_m"])

    def gain(study, name):
        c = study["conditions"][name]
        return 100.0 * (c["metric"] / c["start_metric"] - 1.0)

    paper_cruise_gain = 100 * (p["cruise_initial_ply"]["eta"] / base["eta"] - 1)
    paper_cruise_opt_gain = 100 * (p["cruise_optimal_ply"]["eta"] / both["eta"] - 1)
    paper_hover_gain = 100 * (p["hover_initial_ply"]["figure_of_merit"]
                              / base["figure_of_merit"] - 1)
    hover_low = bounds["hover"][0]
    return [
        "## Discussion: which trim is the paper's, and where we disagree",
        "",
        "**Cruise: the paper held the thrust.** Its eq. 26 is h = T - T_ref, and its cruise "
        "numbers obey P = T V / eta with our cruise thrust (C_T/sigma "
        f"{cond['cruise']['ct_sigma']:g} at {cond['cruise']['rpm']:g} rpm, {thrust:.0f} N at "
        f"{cond['cruise']['airspeed_kt']:g} kt): the torque T V / (eta Omega) reaches "
        f"{data['torque_limit_N_m']:,.0f} N m at "
        f"{paper_limit:.1f} rpm with the paper's eta {p['cruise_optimal_ply']['eta']} "
        f"(paper: optimum {p['cruise_optimal_ply']['rpm']} rpm 'at the torque limit'), and at "
        f"{paper_initial:.1f} rpm with eta {p['cruise_initial_ply']['eta']} (the paper's "
        f"{p['cruise_initial_ply']['rpm']} rpm is then just inside the limit). With "
        "C_T/sigma held instead, thrust and torque fall as Omega^2 when the rpm falls, the "
        "torque limit could never bind at a lower rpm, and our cruise optimum goes the other "
        f"way ({ct['cruise_initial_ply']['conditions']['cruise']['rpm']:.1f} rpm, on the "
        f"tip Mach limit, {gain(ct['cruise_initial_ply'], 'cruise'):+.2f}%). Holding the "
        "thrust, ours reproduces the paper's cruise behaviour: a lower rpm helps until the "
        "torque limit, which binds at "
        f"{th['cruise_initial_ply']['conditions']['cruise']['rpm']:.1f} rpm with "
        f"{gain(th['cruise_initial_ply'], 'cruise'):+.2f}% eta at the baseline ply "
        f"angle (paper {paper_cruise_gain:+.2f}% at {p['cruise_initial_ply']['rpm']} rpm). "
        f"Our torque-limited rpm at the ply optimum, {cruise['rpm']:.1f}, is the paper's "
        f"{p['cruise_optimal_ply']['rpm']} scaled by the ratio of the efficiencies "
        f"({ours_limit:.1f} rpm from T V / (eta Q_max) with our eta {cruise['metric']:.4f}): "
        "the difference is our higher eta, not the torque row. The gain left there is "
        f"{gain(th['cruise_optimal_ply'], 'cruise'):+.2f}% (paper "
        f"{paper_cruise_opt_gain:+.2f}%): our eta(rpm) is steeper, and our ply optimum "
        f"({data['ply_optimal_deg']:.2f} deg) is not the paper's ({p['ply_optimum_deg']} deg).",
        "",
        "**Hover: we disagree in direction.** The paper finds F_M up "
        f"{paper_hover_gain:+.2f}% at {p['hover_initial_ply']['rpm']} rpm (higher than "
        f"{cond['hover']['rpm']:g}). "
        "In our model F_M rises as the rpm FALLS with either trim, and the optimum sits on "
        f"the lower rpm bound ({hover_low:g}). With C_T/sigma held, the nondimensional problem "
        "changes with Omega only through compressibility and the elastic deformation "
        f"(aerodynamic and centrifugal loads grow as Omega^2, the stiffness does not); at the "
        f"{data['ply_initial_deg']:g} deg ply the centrifugal extension-twist coupling twists "
        f"the blade nose-up (paper: {base['tip_elastic_twist_hover_deg']} deg at the "
        "baseline; hover wants nose-down), so a lower rpm helps, "
        f"{gain(ct['hover_initial_ply'], 'hover'):+.2f}% at {hover_low:g} rpm (with the rpm "
        "bounds widened the optimum is at "
        f"{ct['hover_initial_ply_wide_bounds']['conditions']['hover']['rpm']:.1f} rpm, "
        f"{gain(ct['hover_initial_ply_wide_bounds'], 'hover'):+.2f}%). With the thrust held, "
        "C_T/sigma rises as the rpm falls and with our constant c_d0 and no stall model F_M "
        f"keeps rising ({gain(th['hover_initial_ply'], 'hover'):+.2f}% at {hover_low:g} rpm; "
        "with the "
        "wider bounds the optimum is at "
        f"{th['hover_initial_ply_wide_bounds']['conditions']['hover']['rpm']:.1f} rpm, "
        f"{gain(th['hover_initial_ply_wide_bounds'], 'hover'):+.2f}%, on "
        f"{', '.join(th['hover_initial_ply_wide_bounds']['active_constraints']) or '-'}). "
        "The paper's higher optimum rpm needs a loss that "
        "grows as the rpm falls (section drag rising with c_l or stall at high C_T/sigma), "
        "which its Table 1 airfoil data (a, c_d0) do not define and our eq. 12 aerodynamics "
        "does not have; it is also the opposite of what its own coupling sign implies at "
        "C_T/sigma held (more rpm, more nose-up twist).",
        "",
        "**Gain left after the ply optimization.** With C_T/sigma held, hover: "
        f"{gain(ct['hover_optimal_ply'], 'hover'):+.2f}% (paper < "
        f"{paper['rotor_speed']['gain_left_hover_percent_below']}%), the same mechanism as "
        "the paper's statement: at fixed C_T/sigma the rpm acts through the centrifugal "
        "coupling twist, which the ply optimum (near 0 deg here) has already set, so the "
        "F_M(rpm) curve at the ply optimum is flat. With the thrust held the rpm changes the "
        f"blade loading and the gain stays ({gain(th['hover_optimal_ply'], 'hover'):+.2f}%, "
        "on the bound). Joint ply + rpm against ply-only (0.5 F_M + 0.5 eta): "
        f"{100 * (ct['joint_ply_rpm']['objective'] / s['ply_only']['objective'] - 1):+.2f}% "
        "(C_T/sigma held) and "
        f"{100 * (th['joint_ply_rpm']['objective'] / s['ply_only']['objective'] - 1):+.2f}% "
        "(thrust held, cruise on the torque limit, hover on the rpm bound and the alpha "
        "limit).",
        "",
        "**Verdict.** The thrust trim matches the paper's cruise numbers (direction, the "
        "binding torque limit and its rpm, the gain at the baseline ply angle); the "
        "C_T/sigma trim matches only the small hover gain left after ply optimization. "
        "Neither reproduces the paper's hover optimum at a higher rpm, for the reason above.",
        "",
    ]


def plot(data: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex="col")
    styles = {"initial_ply": ("C0", f"ply {data['ply_initial_deg']:.1f} deg (baseline)"),
              "optimal_ply": ("C3", f"ply {data['ply_optimal_deg']:.2f} deg (ply optimum)")}
    for col, condition in enumerate(("hover", "cruise")):
        for row, trim in enumerate(TRIMS):
            ax = axes[row, col]
            for label, (color, text) in styles.items():
                pts = [q for q in data["sweeps"][f"{condition}_{trim}_{label}"] if q["converged"]]
                rpm = np.array([q["rpm"] for q in pts])
                metric = np.array([q["metric"] for q in pts])
                torque = np.array([q["torque_Nm"] for q in pts])
                ax.plot(rpm, metric, "-o", color=color, ms=3, label=text)
                over = torque > data["torque_limit_N_m"]
                if np.any(over):
                    ax.plot(rpm[over], metric[over], "x", color="k", ms=7)
                study = data["studies"][trim][f"{condition}_{label}"]["conditions"][condition]
                ax.plot(study["rpm"], study["metric"], "*", color=color, ms=14)
            paper_key = {"hover": ["hover_initial_ply"],
                         "cruise": ["cruise_initial_ply", "cruise_optimal_ply"]}[condition]
            for key in paper_key:
                pp = data["paper"][key]
                ax.axvline(pp["rpm"], color="grey", ls=":", lw=1)
            pts = [q for q in data["sweeps"][f"{condition}_{trim}_initial_ply"] if q["converged"]]
            mach = np.array([q["helical_tip_mach"] for q in pts])
            limit = data["tip_mach_max"][condition]
            if mach[-1] > limit:
                rpm_limit = float(np.interp(limit, mach, [q["rpm"] for q in pts]))
                ax.axvspan(rpm_limit, pts[-1]["rpm"], color="0.85", zorder=0)
            ax.set_title(f"{condition}, {'C_T/sigma' if trim == 'ct_sigma' else 'thrust'} "
                         "held")
            ax.set_ylabel("F_M" if condition == "hover" else "eta")
            ax.grid(alpha=0.3)
            if row == 1:
                ax.set_xlabel(f"{condition} rotor speed (rpm)")
            ax.legend(fontsize=7, title="x: torque > 14,688 N m; grey: tip Mach > limit;\n"
                      "*: NLP optimum; dotted: paper optimum rpm", title_fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


INPUTS = ("rotor_speed.json", "paper_values.json")
OUTPUT = "rotor_speed.md"


def render(data: dict) -> str:
    """rotor_speed.md from rotor_speed.json and paper_values.json (nothing solved)."""
    return markdown(data["rotor_speed.json"], data["paper_values.json"])


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """The rotor-speed optima into out/rotor_speed.json and rotor_speed.png; ``--plot-only``
    redraws the figure from the stored JSON; ``--paper-model``: with results/_paper_model.py's
    overrides (give ``--out results/paper_model``)."""
    paper_model, argv = split_paper_model(argv)
    MODEL_OVERRIDES[:] = PAPER_MODEL_OVERRIDES if paper_model else FIXED_BOX_OVERRIDES
    out = Path(out)
    if "--plot-only" in argv:
        data = json.loads((out / "rotor_speed.json").read_text())
    else:
        data = {**run(), "model": model_record(paper_model, MODEL_OVERRIDES)}
        (out / "rotor_speed.json").write_text(json.dumps(data, indent=1) + "\n")
    plot(data, out / "rotor_speed.png")
    print(f"written rotor_speed.json/.png ({data['seconds']:.0f} s)")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
