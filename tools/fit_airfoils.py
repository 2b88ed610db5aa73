"""Fit the section-data coefficients of the XV-15 blade sections offline (airfoil.model:
section_data, rotornlp.aero.sections) and write them into problems/xv15.yaml.

    pip install -e .[airfoil-fit]       # neuralfoil (and aerosandbox, its dependency)
    python tools/fit_airfoils.py        # rewrites the block between the FIT markers

Never run by rotornlp itself: the problem file carries the numbers. What comes from where:

* geometry (ASSUMPTION, stated in the output): each section is built from a NACA 64-series
  symmetric thickness form of AeroSandbox's airfoil database (NASA/Langley 64-012 for the
  8 and 12 % sections, 64(2)-015 for the 18 % one), scaled linearly to the section's t/c,
  plus the NACA a = 1.0 mean line at the design lift coefficient c_li of the designation,
  y_c = -c_li / (4 pi) [(1 - x) ln(1 - x) + x ln x], added normal to the chord line. (The
  6-series thickness forms are not exactly linearly scalable; Abbott & von Doenhoff App. I.)
  The built 64-208 is compared with the database's own NACA 64-208 coordinates (printed).
* NeuralFoil (xlarge model, n_crit 9) at each section's hover Reynolds number
  rho Omega r c / mu (sea level, 565 rpm; at the station's radius), with transition forced at
  5 % chord on both surfaces (a full-scale blade, erosion strip, rain and insects):
  lift slope and zero-lift angle (least squares over c_l in [-0.3, 0.8]), the drag polar
  c_d,min + k_2 (alpha - alpha_dmin)^2 (least squares over the same range), c_m0 (mean).
* c_l,max: NOT from NeuralFoil. XFoil (NeuralFoil's teacher) misses the leading-edge stall of
  thin 64-series sections (it gives c_l,max 1.67 for the 64-208 at Re 5.5e6; the wind tunnel
  about 1.05): DATA from Abbott & von Doenhoff App. IV (Re 6e6): about 1.0-1.1 for 6-8 %,
  1.5-1.6 for 12-18 % -> 1.05 (64-208), 1.55 (64-(1.5)12, 64-118). The model parameter is
  solved so that the maximum of the model's c_l(alpha) at M = 0 equals that value.
* the thick root sections (64-528, 28 %; 64-935, 35 %; NeuralFoil is not trusted beyond about
  21 %): ASSUMPTION, extrapolated from the fitted 64-118 by Abbott & von Doenhoff trends:
  the lift slope of the 64-118 held (the fits rise slightly with t/c, 6.43 -> 6.58 per rad
  from 8 to 18 %, while the tunnel data of thick rough sections fall: no trend); zero-lift
  angle and c_m0 from thin-airfoil theory for the a = 1.0 mean line (alpha0 = -c_li / (2 pi)
  times the ratio fitted/theory of the thin sections; c_m0 = -c_li / 4 times that ratio);
  c_d,min scaled by the form factor 1 + 2 t/c + 60 (t/c)^4 (Torenbeek) from the 64-118;
  c_l,max falling 1.5 per unit t/c past 18 % (the 64-series trend past 15-18 %).
* Mach dependence (ASSUMPTION, the same for every section): c_l,max(M) falls to 0.4 c_l,max0
  at high Mach, half way at M 0.55 (c_l,max of a 12 % section about 1.45 at M 0.3, 1.15 at
  M 0.5, 0.9 at M 0.67); Korn's kappa 0.87 (NACA 6-series, Korn's relation); flat plate
  c_d90 = 2.0, c_m,sep amplitude 0.5 (centre of pressure at mid chord at 90 deg); separation
  drag k_s = 0.1; the stall plateau (c_l held near c_l,max(M)) blends to the flat plate at
  30 +- 3 deg from zero lift (the issue's post-stall branch from +-30 deg). A c_l dropping to
  the flat plate right after stall (tried: 20 +- 2 deg) gives the thick, highly twisted root
  a lift collapse in hover and the trim a second, stalled equilibrium (F_M 0.27 at C_T/sigma
  0.14): without 3-D stall delay data for the rotating root, a plateau is the safer model.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rotornlp.aero.sections import SectionCoefficients, coefficient_function  # noqa: E402

PROBLEM = ROOT / "problems" / "xv15.yaml"
BEGIN, END = "# BEGIN tools/fit_airfoils.py", "# END tools/fit_airfoils.py"

# designation, r/R, t/c, design c_l (xv15_airfoils.md), c_l,max DATA (Abbott & von Doenhoff)
SECTIONS = [
    ("64-935", 0.09, 0.35, 0.9, None),
    ("64-528", 0.17, 0.28, 0.5, None),
    ("64-118", 0.51, 0.18, 0.1, 1.55),
    ("64-(1.5)12", 0.80, 0.12, 0.15, 1.55),
    ("64-208", 1.00, 0.08, 0.2, 1.05),
]
TRANSITION = 0.05
COMMON = {"cl_max_mach_half": 0.55, "cl_max_high_mach_ratio": 0.4, "cd_separation": 0.1,
          "cd90": 2.0, "cm_separated": 0.5, "korn_kappa": 0.87, "separation_angle_deg": 30.0,
          "separation_width_deg": 3.0}


def hover_reynolds(r_R: float) -> float:
    """rho Omega r c / mu at sea level, 565 rpm, R 3.81 m (problems/xv15.yaml)."""
    radius, omega = 3.81, 565 * np.pi / 30
    chord = np.interp(r_R, [0.0875, 0.25, 1.0], [0.4318, 0.3556, 0.3556])
    return 1.225 * omega * r_R * radius * chord / 1.7894e-5


def thickness_form(name: str):
    import aerosandbox as asb

    coords = asb.Airfoil(name).coordinates
    upper = coords[: np.argmin(coords[:, 0]) + 1][::-1]
    return upper[:, 0], upper[:, 1]


def build(t_c: float, c_li: float, n: int = 121):
    """Coordinates (TE -> upper -> LE -> lower -> TE) of a 64-series section (docstring)."""
    base = "n64015" if t_c > 0.14 else "n64012"
    x_file, y_file = thickness_form(base)
    scale = t_c / (2 * np.max(y_file))
    x = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n)))
    y_t = np.interp(x, x_file, y_file) * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = (1 - x) * np.log(1 - x) + x * np.log(x)
    y_c = -c_li / (4 * np.pi) * np.nan_to_num(terms)
    upper = np.c_[x, y_c + y_t][::-1]
    lower = np.c_[x, y_c - y_t][1:]
    return np.vstack([upper, lower])


def neuralfoil(coordinates, reynolds, alpha_deg):
    import aerosandbox as asb
    import neuralfoil as nf

    airfoil = asb.Airfoil(name="built", coordinates=coordinates)
    out = nf.get_aero_from_airfoil(airfoil, alpha=alpha_deg, Re=reynolds, n_crit=9.0,
                                   xtr_upper=TRANSITION, xtr_lower=TRANSITION,
                                   model_size="xlarge")
    return {k: np.asarray(out[k]) for k in ("CL", "CD", "CM", "analysis_confidence")}


def fit_attached(data, alpha_deg):
    cl, cd, cm = data["CL"], data["CD"], data["CM"]
    keep = (cl > -0.3) & (cl < 0.8)
    a = np.radians(alpha_deg[keep])
    slope, intercept = np.polyfit(a, cl[keep], 1)
    k2, k1, k0 = np.polyfit(a, cd[keep], 2)
    alpha_dmin = -k1 / (2 * k2)
    return {"lift_slope": slope, "alpha0": -intercept / slope, "cd_min": k0 - k1**2 / (4 * k2),
            "alpha_cd_min": alpha_dmin, "cd_alpha2": k2, "cm0": float(np.mean(cm[keep]))}


def coefficients(name, r_R, t_c, values, cl_max_data, c_li) -> SectionCoefficients:
    """SectionCoefficients whose model c_l,max at M = 0 is the data value (solved)."""
    common = {k.removesuffix("_deg"): (np.radians(v) if k.endswith("_deg") else v)
              for k, v in COMMON.items()}
    # the stall extremes: on the plateau, before the blend to the flat plate (30 +- 3 deg
    # from zero lift)
    alpha = values["alpha0"] + np.radians(np.linspace(-21, 21, 1681))

    def make(cl_max_param, cl_min_param):
        return SectionCoefficients(name=name, r_R=r_R, t_c=t_c, cl_max=cl_max_param,
                                   cl_min=cl_min_param, **values, **common)

    def model_extreme(cl_max_param, cl_min_param, sign):
        f = coefficient_function(make(cl_max_param, cl_min_param)).map(alpha.size)
        cl = np.asarray(f(alpha, 0.0)[0]).ravel()
        return cl.max() if sign > 0 else cl.min()

    # ASSUMPTION: negative stall c_l,min = -(c_l,max - c_li) (camber shifts the range), at
    # least 0.8 in magnitude
    cl_min_data = -max(cl_max_data - c_li, 0.8)
    cl_max_p = brentq(lambda p: model_extreme(p, cl_min_data, 1) - cl_max_data,
                      cl_max_data, cl_max_data + 1.0, xtol=1e-6)
    cl_min_p = brentq(lambda p: model_extreme(cl_max_p, p, -1) - cl_min_data,
                      cl_min_data - 1.0, cl_min_data, xtol=1e-6)
    return make(cl_max_p, cl_min_p)


def fit_all():
    alpha_deg = np.arange(-12.0, 12.01, 0.5)
    fitted, notes = {}, []
    for name, r_R, t_c, c_li, cl_max in SECTIONS:
        if cl_max is None:
            continue
        re_number = hover_reynolds(r_R)
        data = neuralfoil(build(t_c, c_li), re_number, alpha_deg)
        values = fit_attached(data, alpha_deg)
        fitted[name] = (coefficients(name, r_R, t_c, values, cl_max, c_li), re_number, values)
        stall = neuralfoil(build(t_c, c_li), re_number, np.arange(0, 22.1, 0.5))["CL"].max()
        notes.append(f"{name}: Re {re_number:.3g}, NeuralFoil c_l,max (Re, xtr 0.05) "
                     f"{stall:.2f} (data {cl_max})")
    # thick sections: extrapolation (docstring)
    s18 = fitted["64-118"][0]
    theory = {n: (-c / (2 * np.pi), -c / 4) for n, _, _, c, _ in SECTIONS}
    thin = ["64-118", "64-(1.5)12", "64-208"]
    alpha_ratio = np.mean([fitted[n][0].alpha0 / theory[n][0] for n in thin])
    cm_ratio = np.mean([fitted[n][0].cm0 / theory[n][1] for n in thin])

    def form(t):
        return 1 + 2 * t + 60 * t**4

    for name, r_R, t_c, c_li, _ in SECTIONS:
        if name in fitted:
            continue
        values = {"lift_slope": s18.lift_slope,
                  "alpha0": alpha_ratio * theory[name][0],
                  "cd_min": s18.cd_min * form(t_c) / form(s18.t_c),
                  "alpha_cd_min": alpha_ratio * theory[name][0] + (s18.alpha_cd_min - s18.alpha0),
                  "cd_alpha2": s18.cd_alpha2, "cm0": cm_ratio * theory[name][1]}
        cl_max = 1.55 - 1.5 * (t_c - 0.18)
        fitted[name] = (coefficients(name, r_R, t_c, values, cl_max, c_li), None, values)
    notes.append(f"alpha0 fitted/theory {alpha_ratio:.3f}, c_m0 fitted/theory {cm_ratio:.3f}")
    return fitted, notes


def yaml_block(fitted) -> str:
    lines = ["    " + BEGIN + " (regenerate: python tools/fit_airfoils.py; do not edit by hand)",
             "    defaults:   # ASSUMPTION (tools/fit_airfoils.py docstring: Mach trend of",
             "                # c_l,max, Korn kappa 0.87, flat-plate post-stall, stall blend)"]
    for k, v in COMMON.items():
        lines.append(f"      {k}: {v:g}")
    lines.append("    sections:")
    for name, r_R, t_c, _, _ in SECTIONS:
        s, re_number, _ = fitted[name]
        label = (f"ASSUMPTION: NeuralFoil xlarge fit (a section tool standing in for test data), "
                 f"Re {re_number:.3g}, transition 5 % c; c_l,max DATA Abbott & von Doenhoff"
                 if re_number else
                 "ASSUMPTION: extrapolated from 64-118 by 64-series trends")
        lines.append(f"      # {name}: {label}")
        lines.append(f'      "{name}":')
        lines.append(f"        r_R: {r_R:g}")
        lines.append(f"        t_c: {t_c:g}")
        lines.append(f"        lift_slope: {s.lift_slope:.4f}")
        lines.append(f"        alpha0_deg: {np.degrees(s.alpha0):.4f}")
        lines.append(f"        cl_max: {s.cl_max:.4f}")
        lines.append(f"        cl_min: {s.cl_min:.4f}")
        lines.append(f"        cd_min: {s.cd_min:.5f}")
        lines.append(f"        alpha_cd_min_deg: {np.degrees(s.alpha_cd_min):.4f}")
        lines.append(f"        cd_alpha2: {s.cd_alpha2:.5f}")
        lines.append(f"        cm0: {s.cm0:.4f}")
    lines.append("    " + END)
    return "\n".join(lines)


def main():
    import aerosandbox as asb

    built = build(0.08, 0.2)
    ref = asb.Airfoil("naca64208").coordinates
    ref_upper = ref[: np.argmin(ref[:, 0]) + 1][::-1]
    built_upper = built[: np.argmin(built[:, 0]) + 1][::-1]
    dev = np.max(np.abs(np.interp(ref_upper[:, 0], built_upper[:, 0], built_upper[:, 1])
                        - ref_upper[:, 1]))
    print(f"built 64-208 vs database NACA 64-208 upper surface: max |dy| = {dev:.2e} c")
    fitted, notes = fit_all()
    for n in notes:
        print(n)
    block = yaml_block(fitted)
    print(block)
    text = PROBLEM.read_text(encoding="utf-8")
    pattern = re.compile(r"^ *" + re.escape(BEGIN) + r".*?" + re.escape(END), re.S | re.M)
    if not pattern.search(text):
        sys.exit(f"{PROBLEM}: no '{BEGIN}' ... '{END}' block to replace")
    PROBLEM.write_text(pattern.sub(lambda _: block, text, count=1), encoding="utf-8")
    print(f"written: {PROBLEM}")


if __name__ == "__main__":
    main()
