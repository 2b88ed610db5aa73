"""Finite-blade tip loss on top of the Peters–He actuator-disk inflow (Prandtl's factor).

Peters–He (rotornlp.aero.inflow) is an actuator-disk model: its states give the induced
velocity of a disk with infinitely many blades, i.e. the AZIMUTHAL MEAN lambda_disk(r) of the
induced inflow over the annulus at r, driven by the blade loading through tau_n^0. A rotor of
Q blades sheds its tip vorticity in Q discrete helical sheets; between them the flow leaks
round the tip and the induced velocity AT the blade exceeds the annulus mean. Prandtl's
approximation of the helical wake by semi-infinite parallel sheets gives the ratio of the
annulus mean to the value at the blade (Glauert, Airplane Propellers, in Durand's Aerodynamic
Theory IV, 1935; Leishman, Principles of Helicopter Aerodynamics, 2nd ed., sec. 3.3.9):

    lambda_disk(r) = F(r) lambda_blade(r),   F = (2/pi) acos(exp(-f)),
    f = (Q/2) (1 - r) / (r sin phi),          r = radius / R,

phi the helix angle of the wake sheets at r. So the blade sees

    lambda_blade = lambda_disk / F          (the "increased local induced velocity" form).

Why this form and not a lift deficiency F * L: the Peters–He states already ARE the annulus
momentum balance (steady [V]{a} = 1/2 [L]{tau}; tau from the loads that the blade actually
carries), exactly as the annular momentum equation dT = 4 pi rho r (V + v_mean) v_mean dr is in
a blade-element/momentum method. The tip-loss correction of BEM with Prandtl's factor is the
relation v_mean = F v_blade between that momentum velocity and the velocity at the blade; the
same relation here leaves the inflow equations, tau and the loads untouched and changes only
the velocity that enters the section (paper eq. 13). Nothing is counted twice: the loading that
drives the states is computed once, with the blade-local inflow, and it is not scaled by F.
(Scaling the lift by F and feeding the reduced loading to tau would instead model a blade
whose circulation vanishes at the tip for a given angle of attack -- a lifting-line effect --
and then also dividing the inflow by F would count the same loss twice.)

Helix angle. The sheets are convected with the mean flow through the disk, so phi is taken
from the annulus-mean (disk) velocity, without swirl: tan phi = (lambda_f + lambda_disk) / r,
sin phi = (lambda_f + lambda_disk) / sqrt((lambda_f + lambda_disk)^2 + r^2). This is explicit
in the Peters–He states (no implicit loop through the blade's own inflow angle). The
independent BEM of tests/test_tip_loss_bem.py uses the same definition (from its own annulus
velocities, with swirl), so the two compare like with like.

Smoothness (everything Newton and Ipopt may visit):

* sin phi -> 0 (phi -> 0, e.g. a near-zero-inflow annulus) or < 0 (windmilling, upward
  inflow): sin phi is replaced by s = sqrt(sin^2 phi + eps^2), eps = ``sin_floor`` = 1e-3,
  C-infinity, >= eps, even in sin phi (a windmilling wake is as leaky as a propelling one).
  Its relative error is sqrt(1 + (eps/sin phi)^2) - 1 ~ eps^2 / (2 sin^2 phi): 1e-4 at
  sin phi = 0.07, 3e-4 at the outermost hover station (sin phi ~ 0.04, where it changes F by
  1.5e-4 relative and the angle of attack by < 3e-5 rad), 2e-6 in cruise (sin phi ~ 0.6).
  sin^2 phi is the rational lam^2/(lam^2 + r^2), smooth for r > 0.
* the acos at its endpoint: exp(-f) -> 1 only as f -> 0, i.e. r -> 1 (s <= sqrt(1 + eps^2)
  bounds f below by Q (1 - r) / (2 r sqrt(1 + eps^2)) > 0). r is the fixed radius of a
  quadrature point (a number, not an unknown), and the blade's Gauss points lie strictly
  inside r < 1, so acos, its derivative 1/sqrt(1 - exp(-2f)) and 1/F are bounded on the whole
  variable space: no smoothing is needed there. :func:`prandtl_factor` refuses r >= 1 - 1e-9
  and r <= 0 (a point at the tip itself would have F = 0: infinite induced velocity).
  The outermost Gauss point of the XV-15 mesh is r = 0.99648 (F = 0.24 in hover).
* F -> 1 inboard (f -> infinity: exp(-f) underflows to 0 smoothly, acos(0) = pi/2).

Dynamic residual: the factor is evaluated in ConditionModel.aerodynamic_loads from the
current inflow states, so the dynamic residual, its CasADi Jacobians and the stability
matrices see dF/da exactly (F is not frozen). The cyclic inflow perturbation of the stability
stage is added to lambda_disk before F is formed (F of the local disk inflow at the blade).
"""

from __future__ import annotations

from math import pi

import casadi as ca
import numpy as np

from rotornlp.symbolic import is_symbolic as _is_symbolic

TIP_LOSS_MODELS = ("prandtl", "none")
DEFAULT_SIN_FLOOR = 1e-3


def prandtl_factor(r, inflow_ratio, blades: int, sin_floor: float = DEFAULT_SIN_FLOOR):
    """Prandtl tip-loss factor F (dimensionless, 0 < F < 1).

    r: radius / R of the section (number or array, 0 < r < 1); inflow_ratio: total axial
    inflow through the disk at r, (V + v_disk) / (Omega R), number or CasADi expression;
    blades: Q. F = (2/pi) acos(exp(-(Q/2)(1 - r) / (r s))), s = sqrt(sin^2 phi + eps^2),
    sin^2 phi = inflow_ratio^2 / (inflow_ratio^2 + r^2) (module docstring).
    """
    r_values = np.atleast_1d(np.asarray(r, dtype=float))
    if np.any(r_values <= 0.0) or np.any(r_values >= 1.0 - 1e-9):
        raise ValueError(f"Prandtl tip loss needs 0 < r/R < 1, got {r}")
    if blades < 1:
        raise ValueError(f"blade count must be >= 1, got {blades}")
    symbolic = _is_symbolic(inflow_ratio)
    lam = inflow_ratio if symbolic else np.asarray(inflow_ratio, dtype=float)
    r_arr = r if symbolic else np.asarray(r, dtype=float)
    sin2 = lam**2 / (lam**2 + r_arr**2)
    if symbolic:
        s = ca.sqrt(sin2 + sin_floor**2)
        f = 0.5 * blades * (1.0 - r_arr) / (r_arr * s)
        return 2.0 / pi * ca.acos(ca.exp(-f))
    s = np.sqrt(sin2 + sin_floor**2)
    f = 0.5 * blades * (1.0 - r_arr) / (r_arr * s)
    value = 2.0 / pi * np.arccos(np.exp(-f))
    return float(value) if np.ndim(value) == 0 else value


def blade_inflow(lambda_disk, r, lambda_f, blades: int, model: str = "none"):
    """Induced inflow seen by the blade (nondimensional by Omega R, positive down):
    lambda_disk / F with ``model`` 'prandtl', lambda_disk itself with 'none'."""
    if model == "none":
        return lambda_disk
    if model != "prandtl":
        raise ValueError(f"unknown tip-loss model {model!r}; expected one of {TIP_LOSS_MODELS}")
    return lambda_disk / prandtl_factor(r, lambda_f + lambda_disk, blades)
