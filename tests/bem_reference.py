"""Independent blade-element/momentum (BEM) reference for a rigid blade in axial flow, with
swirl and Prandtl's tip loss. Written for tests/test_tip_loss_bem.py and
results/make_tip_loss_bem.py; it calls nothing of rotornlp's aerodynamics or inflow.

Per annulus at radius r (m), annulus-mean induced velocities v_m (axial, down through the
disk) and w_m (swirl, in the direction of rotation, at the disk) and blade-local ones
v_b = v_m / F, w_b = w_m / F (Prandtl, F = 1 without tip loss):

    section:   U_P = V + v_b,  U_T = Omega r - w_b,  W^2 = U_P^2 + U_T^2,  phi = atan2(U_P, U_T)
               alpha = theta - phi,  c_l = a0 alpha / sqrt(1 - M^2) (M = W / a),  c_d = c_d0
    element:   dT/dr = Q/2 rho W^2 c (c_l cos phi - c_d sin phi)
               dQ/dr = Q/2 rho W^2 c (c_l sin phi + c_d cos phi) r
    momentum:  dT/dr = 4 pi r rho (V + v_m) v_m          (axial momentum of the annulus)
               dQ/dr = 4 pi r rho (V + v_m) w_m r        (angular momentum: far-wake swirl 2 w_m)
    tip loss:  F = (2/pi) acos(exp(-(Q/2)(R - r)/(r sin phi_w))), sin phi_w of the mean
               flow (V + v_m, Omega r - w_m) (the helix of the wake sheets).

``momentum='mean'`` is the form above (mass flow and momentum change both with the annulus
mean, Wilson–Lissaman; it is the form that the Peters–He states + lambda/F of rotornlp
represent). ``momentum='blade'`` is the common textbook variant dT/dr = 4 pi r rho F (V + v_b)
v_b (mass flow with the blade-local velocity; Leishman eq. 3.126 in hover, dC_T = 4 F
lambda^2 r dr), which differs by F in the hover momentum term. Both reduce to the same
equations with F = 1.

Solution per annulus: brentq on w_m (torque balance, bracketed by 0 and twice the swirl
w_0 = dQ/(r m) of the no-swirl solution; windmilling annuli in cruise have w_m < 0) around
brentq on v_m (thrust balance at that w_m). Annuli are
equal-width midpoints; the tip annulus midpoint is at R - dr/2, so F > 0 everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq


@dataclass
class Rotor:
    """Rigid rotor in axial flow (SI). pitch(r), chord(r): functions of r in m."""

    blades: int
    radius: float
    root: float  # start of the loaded span, m
    chord: object
    pitch: object
    lift_slope: float
    cd0: float


@dataclass
class Flight:
    omega: float
    airspeed: float
    density: float
    sound_speed: float


def prandtl(r, radius, blades, axial, tangential):
    """Prandtl's factor of a section at r (m) with mean axial/tangential velocities (m/s)."""
    sin_phi = abs(axial) / np.hypot(axial, tangential)
    f = 0.5 * blades * (radius - r) / (r * max(sin_phi, 1e-12))
    return 2.0 / np.pi * np.arccos(np.exp(-f))


def _annulus(rotor: Rotor, flight: Flight, r, tip_loss: bool, swirl: bool, momentum: str):
    """(v_m, w_m, F, dT/dr, dQ/dr, alpha) of the annulus at r."""
    c, theta = rotor.chord(r), rotor.pitch(r)
    V, om, rho = flight.airspeed, flight.omega, flight.density

    def factor(v_m, w_m):
        if not tip_loss:
            return 1.0
        return prandtl(r, rotor.radius, rotor.blades, V + v_m, om * r - w_m)

    def element(v_m, w_m):
        F = factor(v_m, w_m)
        up, ut = V + v_m / F, om * r - w_m / F
        w2 = up**2 + ut**2
        phi = np.arctan2(up, ut)
        mach = min(np.sqrt(w2) / flight.sound_speed, 0.999)
        cl = rotor.lift_slope / np.sqrt(1.0 - mach**2) * (theta - phi)
        q = 0.5 * rotor.blades * rho * w2 * c
        dt = q * (cl * np.cos(phi) - rotor.cd0 * np.sin(phi))
        dq = q * (cl * np.sin(phi) + rotor.cd0 * np.cos(phi)) * r
        return F, dt, dq, theta - phi

    def mass_flux(v_m, F):
        # 4 pi r rho (V + v) times the momentum velocity (module docstring)
        if momentum == "mean":
            return 4 * np.pi * r * rho * (V + v_m)
        return 4 * np.pi * r * rho * (V + v_m / F)

    def thrust_balance(v_m, w_m):
        F, dt, _, _ = element(v_m, w_m)
        return dt - mass_flux(v_m, F) * v_m

    def lower(w_m):
        # windmilling annuli (cruise, inboard) have v_m < 0; keep the mass flux positive:
        # V + v_m > 0 (mean form) or V + v_m / F > 0 (blade form; F(v_m) >= F(0) for v_m < 0)
        if V == 0:
            return 1e-9
        if momentum == "mean" or not tip_loss:
            return -0.45 * V
        return -0.45 * V * factor(0.0, w_m)

    def upper(w_m):
        # the largest of 80, 40, 20, ... m/s where the balance is finite and negative (beyond
        # zero lift; near the tip 80/F would be supersonic)
        v = 80.0
        while not thrust_balance(v, w_m) < 0.0:
            v *= 0.5
            if v < 1e-3:
                raise RuntimeError(f"no upper bracket at r = {r}")
        return v

    def axial(w_m):
        return brentq(thrust_balance, lower(w_m), upper(w_m), args=(w_m,), xtol=1e-13)

    def torque_balance(w_m):
        v_m = axial(w_m)
        F, _, dq, _ = element(v_m, w_m)
        return dq - mass_flux(v_m, F) * w_m * r

    w_m = 0.0
    if swirl:
        # the swirl of the no-swirl solution, w_0 = dQ/(r m), brackets the root from above:
        # swirl lowers U_T and with it dQ
        v_0 = axial(0.0)
        F_0, _, dq_0, _ = element(v_0, 0.0)
        w_0 = dq_0 / (r * mass_flux(v_0, F_0))
        lo, hi = min(0.0, 2.0 * w_0) - 1e-3 * om * r, max(0.0, 2.0 * w_0) + 1e-3 * om * r
        if not torque_balance(lo) > 0.0 > torque_balance(hi):
            raise RuntimeError(f"swirl bracket at r = {r}: {torque_balance(lo)}, "
                               f"{torque_balance(hi)}")
        w_m = brentq(torque_balance, lo, hi, xtol=1e-13)
    v_m = axial(w_m)
    F, dt, dq, alpha = element(v_m, w_m)
    return v_m, w_m, F, dt, dq, alpha


def solve(rotor: Rotor, flight: Flight, tip_loss: bool = True, swirl: bool = True,
          momentum: str = "mean", annuli: int = 400) -> dict:
    """Thrust (N), torque (N m), power (W) and spanwise data of the rotor (module docstring)."""
    if momentum not in ("mean", "blade"):
        raise ValueError("momentum must be 'mean' or 'blade'")
    edges = np.linspace(rotor.root, rotor.radius, annuli + 1)
    dr = np.diff(edges)
    mids = 0.5 * (edges[1:] + edges[:-1])
    rows = np.array([_annulus(rotor, flight, r, tip_loss, swirl, momentum) for r in mids])
    v_m, w_m, F, dt, dq, alpha = rows.T
    thrust, torque = float(dt @ dr), float(dq @ dr)
    return {"thrust": thrust, "torque": torque, "power": flight.omega * torque,
            "r": mids, "v_mean": v_m, "v_blade": v_m / F, "swirl_mean": w_m, "F": F,
            "dT_dr": dt, "alpha": alpha}


def trim_collective(rotor_of_collective, flight: Flight, thrust: float, bracket, **options):
    """Collective (rad) whose BEM thrust is ``thrust`` (N); rotor_of_collective(theta0) ->
    Rotor. Returns (collective, solution)."""
    def miss(theta0):
        return solve(rotor_of_collective(theta0), flight, **options)["thrust"] - thrust

    theta0 = brentq(miss, *bracket, xtol=1e-10)
    return theta0, solve(rotor_of_collective(theta0), flight, **options)
