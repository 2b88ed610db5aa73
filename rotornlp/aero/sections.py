"""Section-data aerodynamics: a smooth (C-infinity) c_l, c_d, c_m model of each blade section
and the quasi-steady section loads built from it (``airfoil.model: section_data``).

The paper's thin-airfoil model (``rotornlp.aero.airfoil``, eq. 12 and 27) has a linear lift
curve and a constant drag: it cannot stall and has no drag rise. This module replaces the
circulatory lift and the profile drag of eq. 12 by the coefficients of a section, written with
smooth functions only (no max/abs/if), so Ipopt keeps exact second derivatives.

Coefficients of one section (``SectionCoefficients``; alpha and alpha0 in rad, M the local
Mach number W/a, both capped smoothly at ``mach_cap`` as in eq. 27 -- M_eff below):

* lift, attached flow. x = a(M) (alpha - alpha0) with a(M) = a0 / sqrt(1 - M_eff^2)
  (Prandtl-Glauert, paper eq. 27). Stall is a smooth saturation of x between c_l,min(M) and
  c_l,max(M): with m = (c_l,max + c_l,min)/2, h = (c_l,max - c_l,min)/2, u = (x - m)/h,

      c_l,att = m + h u / (1 + u^n)^(1/n),     n = ``stall_sharpness`` (even, default 8).

  This is C-infinity, strictly increasing, equal to x to within x (u^n)/n for small u (at
  c_l = 0.6 c_l,max with n = 8 the lift is 0.2 % below the line, at 0.8 c_l,max 2 %: the
  rounded knee of a trailing-edge stall) and tends to c_l,max as x -> infinity; u^n never
  overflows (|u| < 100 for |alpha| <= pi).
* c_l,max(M) = c_l,max0 [f + (1 - f) / (1 + (M_eff/M_h)^4)] (and c_l,min likewise): the
  published fall of the maximum lift with Mach number, from c_l,max0 at low Mach to the
  fraction f at high Mach, half way at M_h. Smooth, monotone, no smoothing width.
* separated flow (flat plate, normal force c_d90 sin alpha): c_l,sep = c_d90/2 sin(2 alpha),
  c_d,sep = c_d,min + c_d90 sin^2(alpha), c_m,sep = c_m0 - c_m,sep_amp sin(alpha). Periodic
  in alpha, so finite and smooth for any angle (-180..180 deg, reverse flow included).
* blend: c = (1 - s) c_att + s c_sep with the separated weight
  s = (1 + tanh((|alpha - alpha0|_e - alpha_sep)/w_sep)) / 2, |d|_e = sqrt(d^2 + e^2),
  e = 0.01 rad. tanh never overflows and its derivatives stay finite (1 - tanh^2).
  With alpha_sep = 30 deg, w_sep = 3 deg (the XV-15 data) the separated weight is 3.4e-4 at
  18 deg and 6e-8 at 5 deg from zero lift: in the operating range the attached model is exact
  to that order. The error of |d|_e is e^2/(2|d|) = 1e-4 deg at the blend centre.
* profile drag, attached: c_d,att = c_d,min + k_2 (alpha - alpha_dmin)^2 + k_s (x - c_l,att)^2
  (a parabolic polar with forced transition, no laminar bucket, plus a separation drag that
  grows with the lift lost to stall, x - c_l,att);
* compressibility drag rise (Korn's relation and Lock's fourth-power law):
  M_dd = kappa - t/c - |c_l,att|_e / 10, M_crit = M_dd - (0.1/80)^(1/3),
  Delta c_d = 20 sp(M_eff - M_crit)^4 with sp(y) = k_M ln(1 + exp(y / k_M)), k_M = 0.01.
  sp is the smooth (M - M_crit)_+; it is k_M ln 2 = 0.0069 at M = M_crit, where the rise it
  gives (20 * 0.0069^4 = 5e-8) is negligible, and sp(y) - y = k_M ln(1 + exp(-y/k_M))
  < 5e-7 for y > 0.1. Bounded: M_eff < mach_cap, |c_l,att| < c_l,max, so the exponent stays
  below 100 and Delta c_d < 20 (mach_cap - M_crit)^4 (at most about 4 for c_l 2 at the cap).
  |c|_e = sqrt(c^2 + 0.01^2): Korn's c_l/10 for either sign of lift, 5e-4 error at c_l 0.
* pitching moment about the quarter chord: c_m,att = c_m0 (constant below stall, as the
  64-series data are), blended to c_m,sep.

Loads per unit span in the B frame (module ``rotornlp.aero.airfoil`` for the frame): the
effective angle is the three-quarter-chord one of eq. 12, alpha_e = atan2(-(W3 - c/2 Omega1),
W2); the lift is perpendicular to the quarter-chord relative wind W, the drag along it:

    f2 = 1/2 rho c W (-c_l W3 - c_d W2) + (non-circulatory: none)
    f3 = 1/2 rho c W ( c_l W2 - c_d W3) + 1/2 rho c a(M) (-c/4 Vdot3 + c^2/16 Omegadot1)
    m1 = 1/2 rho c^2 W^2 c_m - rho c^3 a(M)/32 (W2 Omega1 - Vdot3 + 3c/8 Omegadot1)

The non-circulatory terms (and the W2 Omega1 pitch-rate moment) are eq. 12's, with the
section's compressible slope a(M), as the paper does. In the linear range (c_l = a alpha_e,
c_d constant, c_m = 0) these are eq. 12 to O(alpha^2) (a tested limit).

Spanwise blending: the coefficients of a station are interpolated linearly in the thickness
ratio t/c between the two sections that bracket it (end sections held beyond the ends);
``SectionSet.at_thickness``. Along the XV-15 blade t/c decreases monotonically, so this is
also interpolation in r/R between the published stations.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np

from rotornlp.aero.airfoil import DEFAULT_MACH_CAP, DEFAULT_MACH_SMOOTHING

#: |d|_e = sqrt(d^2 + e^2) smoothing of the angle measured from zero lift (rad)
ANGLE_SMOOTHING = 0.01
#: |c_l|_e smoothing in Korn's relation
LIFT_SMOOTHING = 0.01
#: k_M of the smooth (M - M_crit)_+ of the drag rise
DRAG_RISE_SMOOTHING = 0.01
#: Lock's law: Delta c_d = 20 (M - M_crit)^4, M_dd where d c_d / d M = 0.1
LOCK_COEFFICIENT = 20.0
LOCK_OFFSET = (0.1 / 80.0) ** (1.0 / 3.0)


@dataclass(frozen=True)
class SectionCoefficients:
    """Coefficients of one section's smooth model (module docstring). Angles in rad.

    name, r_R (station), t_c (thickness ratio); lift_slope a0 (1/rad, incompressible),
    alpha0 (zero-lift angle); cl_max, cl_min (low-Mach limits, cl_min < 0); cl_max_mach_half
    M_h and cl_max_high_mach_ratio f of c_l,max(M); cd_min, alpha_cd_min, cd_alpha2 k_2
    (1/rad^2), cd_separation k_s; cd90 (flat-plate normal-force coefficient); cm0,
    cm_separated (amplitude of c_m,sep); korn_kappa; separation_angle, separation_width
    (alpha_sep, w_sep of the attached/separated blend); stall_sharpness n (even integer).
    """

    name: str
    r_R: float
    t_c: float
    lift_slope: float
    alpha0: float
    cl_max: float
    cl_min: float
    cl_max_mach_half: float
    cl_max_high_mach_ratio: float
    cd_min: float
    alpha_cd_min: float
    cd_alpha2: float
    cd_separation: float
    cd90: float
    cm0: float
    cm_separated: float
    korn_kappa: float
    separation_angle: float = np.radians(30.0)
    separation_width: float = np.radians(3.0)
    stall_sharpness: int = 8

    NUMERIC = ("r_R", "t_c", "lift_slope", "alpha0", "cl_max", "cl_min", "cl_max_mach_half",
               "cl_max_high_mach_ratio", "cd_min", "alpha_cd_min", "cd_alpha2", "cd_separation",
               "cd90", "cm0", "cm_separated", "korn_kappa", "separation_angle",
               "separation_width")


def blend(a: SectionCoefficients, b: SectionCoefficients, s: float) -> SectionCoefficients:
    """Coefficients (1 - s) a + s b (numeric fields; name and stall_sharpness from a)."""
    values = {k: (1.0 - s) * getattr(a, k) + s * getattr(b, k) for k in SectionCoefficients.NUMERIC}
    return dataclasses.replace(a, name=f"{a.name}|{b.name}@{s:.3f}", **values)


@dataclass(frozen=True)
class SectionSet:
    """The sections of a blade, blended spanwise by thickness ratio (module docstring).

    sections: SectionCoefficients in any order; thickness: (r_R, t_c) arrays of the blade's
    thickness-ratio table (linear in r/R, ends held)."""

    sections: tuple
    thickness_r_R: tuple
    thickness_t_c: tuple

    def thickness_at(self, r_R: float) -> float:
        return float(np.interp(r_R, self.thickness_r_R, self.thickness_t_c))

    def at_thickness(self, t_c: float) -> SectionCoefficients:
        ordered = sorted(self.sections, key=lambda s: s.t_c)
        if t_c <= ordered[0].t_c:
            return ordered[0]
        if t_c >= ordered[-1].t_c:
            return ordered[-1]
        for lo, hi in zip(ordered[:-1], ordered[1:], strict=True):
            if lo.t_c <= t_c <= hi.t_c:
                return blend(lo, hi, (t_c - lo.t_c) / (hi.t_c - lo.t_c))
        raise AssertionError("unreachable")

    def at_station(self, r_R: float) -> SectionCoefficients:
        """Blended coefficients at r/R (through the thickness table)."""
        return self.at_thickness(self.thickness_at(r_R))


# ---- smooth building blocks ---------------------------------------------------------------


def _smooth_abs(x, width):
    return ca.sqrt(x**2 + width**2)


def _softplus(y, width):
    """width ln(1 + exp(y / width)); callers keep |y| / width below ~300 (no overflow of the
    square of exp in the second derivative)."""
    return width * ca.log(1.0 + ca.exp(y / width))


def capped_mach(mach, mach_cap=DEFAULT_MACH_CAP, smoothing=DEFAULT_MACH_SMOOTHING):
    """Smooth minimum of M and mach_cap, the same as eq. 27's (rotornlp.aero.airfoil)."""
    return mach_cap - smoothing * ca.log(1.0 + ca.exp((mach_cap - mach) / smoothing))


def cl_max_at_mach(coeffs: SectionCoefficients, mach_eff):
    """c_l,max(M) and c_l,min(M) (module docstring)."""
    f = coeffs.cl_max_high_mach_ratio
    ratio = f + (1.0 - f) / (1.0 + (mach_eff / coeffs.cl_max_mach_half) ** 4)
    return coeffs.cl_max * ratio, coeffs.cl_min * ratio


def drag_divergence_mach(coeffs: SectionCoefficients, cl):
    """Korn's relation M_dd = kappa - t/c - |c_l|_e / 10."""
    return coeffs.korn_kappa - coeffs.t_c - _smooth_abs(cl, LIFT_SMOOTHING) / 10.0


def section_coefficients(coeffs: SectionCoefficients, alpha, mach,
                         mach_cap=DEFAULT_MACH_CAP, mach_smoothing=DEFAULT_MACH_SMOOTHING):
    """(c_l, c_d, c_m, a) of a section at angle of attack alpha (rad, any value) and Mach
    number M >= 0 (module docstring); a is the compressible lift slope a(M) (1/rad).
    Floats or CasADi expressions in, the same out."""
    mach_eff = capped_mach(mach, mach_cap, mach_smoothing)
    slope = coeffs.lift_slope / ca.sqrt(1.0 - mach_eff**2)
    cl_max, cl_min = cl_max_at_mach(coeffs, mach_eff)
    d = alpha - coeffs.alpha0
    x = slope * d
    middle, half = 0.5 * (cl_max + cl_min), 0.5 * (cl_max - cl_min)
    u = (x - middle) / half
    n = coeffs.stall_sharpness
    cl_att = middle + half * u / (1.0 + u**n) ** (1.0 / n)

    weight = 0.5 * (1.0 + ca.tanh((_smooth_abs(d, ANGLE_SMOOTHING) - coeffs.separation_angle)
                                  / coeffs.separation_width))
    sin_a = ca.sin(alpha)
    cl_sep = 0.5 * coeffs.cd90 * ca.sin(2.0 * alpha)
    cd_att = (coeffs.cd_min + coeffs.cd_alpha2 * (alpha - coeffs.alpha_cd_min) ** 2
              + coeffs.cd_separation * (x - cl_att) ** 2)
    cd_sep = coeffs.cd_min + coeffs.cd90 * sin_a**2
    cm_sep = coeffs.cm0 - coeffs.cm_separated * sin_a

    mach_crit = drag_divergence_mach(coeffs, cl_att) - LOCK_OFFSET
    rise = LOCK_COEFFICIENT * _softplus(mach_eff - mach_crit, DRAG_RISE_SMOOTHING) ** 4

    cl = (1.0 - weight) * cl_att + weight * cl_sep
    cd = (1.0 - weight) * cd_att + weight * cd_sep + rise
    cm = (1.0 - weight) * coeffs.cm0 + weight * cm_sep
    return cl, cd, cm, slope


def loads_from_coefficients(W2, W3, Omega1, Vdot3, Omegadot1, rho, chord, sound_speed,
                            coefficients):
    """Section loads per unit span (module docstring) for any coefficient function
    ``coefficients(alpha_e, M) -> (c_l, c_d, c_m, a)``; CasADi expressions or floats in.

    Returns (f1, f2, f3, m1, m2, m3) in the B frame about the quarter chord (N/m, N m/m).
    sound_speed None: incompressible (M = 0)."""
    speed = ca.sqrt(W2**2 + W3**2)
    alpha_e = ca.atan2(-(W3 - 0.5 * chord * Omega1), W2)
    mach = speed / sound_speed if sound_speed is not None else 0.0 * speed
    cl, cd, cm, slope = coefficients(alpha_e, mach)
    half_rho_c_w = 0.5 * rho * chord * speed
    f2 = half_rho_c_w * (-cl * W3 - cd * W2)
    f3 = (half_rho_c_w * (cl * W2 - cd * W3)
          + 0.5 * rho * chord * slope * (-0.25 * chord * Vdot3 + chord**2 / 16.0 * Omegadot1))
    m1 = (half_rho_c_w * chord * speed * cm
          - rho * chord**3 * slope / 32.0 * (W2 * Omega1 - Vdot3 + 3.0 * chord / 8.0 * Omegadot1))
    zero = 0.0 * W2
    return zero, f2, f3, m1, zero, zero


def section_data_loads(W2, W3, Omega1, Vdot3, Omegadot1, rho, chord, coeffs: SectionCoefficients,
                       sound_speed=None, mach_cap=DEFAULT_MACH_CAP,
                       mach_smoothing=DEFAULT_MACH_SMOOTHING):
    """Loads of :func:`loads_from_coefficients` with the smooth model of ``coeffs``."""

    def coefficients(alpha, mach):
        return section_coefficients(coeffs, alpha, mach, mach_cap, mach_smoothing)

    return loads_from_coefficients(W2, W3, Omega1, Vdot3, Omegadot1, rho, chord, sound_speed,
                                   coefficients)


def coefficient_function(coeffs: SectionCoefficients, mach_cap=DEFAULT_MACH_CAP,
                         mach_smoothing=DEFAULT_MACH_SMOOTHING) -> ca.Function:
    """CasADi Function (alpha, M) -> (c_l, c_d, c_m) (for tables, tests and plots; call
    ``.map(n)`` for vectors)."""
    alpha, mach = ca.SX.sym("alpha"), ca.SX.sym("M")
    cl, cd, cm, _ = section_coefficients(coeffs, alpha, mach, mach_cap, mach_smoothing)
    return ca.Function("section_coefficients", [alpha, mach], [cl, cd, cm], ["alpha", "M"],
                       ["cl", "cd", "cm"])
