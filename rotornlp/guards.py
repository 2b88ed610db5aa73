"""Design guards: limits an engineer sets so that performance cannot be bought with a blade
nobody would build (issue 14). Each is a smooth row of the SAND NLP (rotornlp.nlp).

1. Elastic twist.  The elastic rotation of every beam node relative to the undeformed blade
   is a Rodrigues vector theta = 2 tan(alpha/2) n (rotornlp.beam.kinematics). Its component
   along the blade axis a, theta . a = 2 tan(alpha/2) (n . a), is bounded by
   |theta . a| <= 2 tan(phi_max / 2). For a pure twist (n = a) that is exactly
   |alpha| <= phi_max; with bending (n not along a) the row is conservative, since
   |2 tan(alpha/2)| >= |alpha|. A smooth row (no norm, no abs), finite below 180 deg.

2. First torsion frequency.  A cheap, differentiable estimate of the first (collective)
   torsion frequency of the rotating cantilever blade, by Rayleigh's quotient with the
   static-deflection shape: the twist phi(x) under the distributed torque of the polar mass
   moment I_p(x) (unit angular acceleration), x from the root cutout (phi = 0) to the tip:

       T(x)   = int_x^L I_p dxi                      (N m per unit acceleration)
       phi'(x) = T(x) / GJ(x),  phi(x) = int_0^x T / GJ
       omega^2 = [ int T^2 / GJ dx + Omega^2 int k_p phi^2 dx ] / int I_p phi^2 dx

   with GJ = 1 / C_44 the effective torsional stiffness of the section (the inverse of the
   twist compliance, so extension-twist and bending-twist couplings soften it) and the
   propeller-moment ("tennis racket") stiffness per unit length
   k_p = (i33 - i22) cos(2 theta_p), i33 (chordwise) and i22 (thickness-wise) the mass
   moments, theta_p the section pitch (collective + built-in twist) to the plane of rotation
   (d/dtheta of the propeller moment -Omega^2 (i33 - i22) sin theta cos theta). Piecewise
   constant properties per element; T is linear and phi quadratic in an element, so
   3-point Gauss-Legendre per element integrates T^2/GJ and I_p phi^2 exactly. Rayleigh's
   quotient is stationary at the mode and an upper bound; the static shape is a good one
   for a cantilever (tests compare it with the eigenvalues of rotornlp.stability: the
   flap-lag-torsion couplings and the tension are not in it). A soft element (a torsional
   hinge) concentrates T/GJ there and lowers the estimate, which is the point.

3. Collective pitch at 0.75R in a physical range [lower, upper] per condition: the
   trimmed pitch theta_0 + twist(0.75R) must be one the pitch-change system can set, not a
   wrap-around (+153 deg) that an elastic hinge turns back by -137 deg.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["rodrigues_limit", "elastic_twist_rows", "first_torsion_frequency",
           "first_torsion_frequency_squared"]

_GAUSS_XI, _GAUSS_W = np.polynomial.legendre.leggauss(3)
_GAUSS_XI = 0.5 * (_GAUSS_XI + 1.0)
_GAUSS_W = 0.5 * _GAUSS_W


def rodrigues_limit(angle_max: float) -> float:
    """Bound on theta . a for an elastic-twist limit angle_max (rad): 2 tan(angle_max / 2)."""
    if not 0.0 < angle_max < np.pi:
        raise ValueError("the elastic twist limit must be in (0, 180) deg")
    return 2.0 * float(np.tan(0.5 * angle_max))


def elastic_twist_rows(theta_nodes, axis):
    """theta . a at every node but the root (N x 1 column; module docstring, item 1).

    ``theta_nodes``: 3 x (N+1) Rodrigues parameters of the beam nodes, root first (the root
    is clamped: theta = 0 there); ``axis``: the undeformed blade axis a (3,)."""
    a = ca.DM(np.asarray(axis, dtype=float).reshape(3, 1))
    n_nodes = theta_nodes.shape[1]
    return ca.vertcat(*[ca.dot(theta_nodes[:, j], a) for j in range(1, n_nodes)])


def _entry(matrix, i, j):
    value = matrix[i, j]
    return float(value) if isinstance(value, (ca.DM, np.ndarray)) else value


def first_torsion_frequency(compliances, masses, lengths, omega, pitch):
    """sqrt of first_torsion_frequency_squared (rad/s; nan for a divergent estimate)."""
    squared = first_torsion_frequency_squared(compliances, masses, lengths, omega, pitch)
    if isinstance(squared, (ca.SX, ca.MX)):
        return ca.sqrt(squared)
    return float(np.sqrt(squared)) if squared >= 0.0 else float("nan")


def first_torsion_frequency_squared(compliances, masses, lengths, omega, pitch):
    """Estimate of omega_T^2 (rad^2/s^2), the first torsion frequency of the rotating blade
    squared (module docstring, item 2; negative: the propeller moment beats the stiffness).
    ``compliances``, ``masses``: per element 6x6 (rotornlp.rotor
    BladeStructure: [F; M] ordering, mass matrix [[mu I, .], [., i]] with i11 = i22 + i33 the
    polar moment); ``lengths`` (m); ``omega`` rotor speed (rad/s); ``pitch``: per element
    section pitch to the plane of rotation (rad). Numeric or CasADi; returns the same kind."""
    n = len(lengths)
    gj = [1.0 / _entry(compliances[e], 3, 3) for e in range(n)]
    polar = [_entry(masses[e], 3, 3) for e in range(n)]
    propeller = [(_entry(masses[e], 5, 5) - _entry(masses[e], 4, 4)) * ca.cos(2.0 * pitch[e])
                 for e in range(n)]
    # torque at the outer end of each element, T_out[e] = sum_{k > e} I_k L_k
    t_out = [0.0] * n
    for e in range(n - 2, -1, -1):
        t_out[e] = t_out[e + 1] + polar[e + 1] * lengths[e + 1]
    strain_energy, propeller_energy, kinetic = 0.0, 0.0, 0.0
    phi_inner = 0.0
    for e in range(n):
        length = float(lengths[e])
        t_in = t_out[e] + polar[e] * length
        for xi, w in zip(_GAUSS_XI, _GAUSS_W, strict=True):
            s = xi * length
            torque = t_in - polar[e] * s
            phi = phi_inner + (t_in * s - 0.5 * polar[e] * s * s) / gj[e]
            strain_energy = strain_energy + w * length * torque * torque / gj[e]
            propeller_energy = propeller_energy + w * length * propeller[e] * phi * phi
            kinetic = kinetic + w * length * polar[e] * phi * phi
        phi_inner = phi_inner + (t_in * length - 0.5 * polar[e] * length * length) / gj[e]
    omega_squared = (strain_energy + omega * omega * propeller_energy) / kinetic
    if isinstance(omega_squared, (ca.SX, ca.MX)):
        return omega_squared
    return float(omega_squared)
