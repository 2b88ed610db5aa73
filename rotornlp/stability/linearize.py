"""Perturbation equations of one flight condition and their eigenvalues (paper eq. 23).

The dynamic residual of a condition, R(z, z_dot) = [R_beam; R_inflow; R_trim]
(:meth:`rotornlp.rotor.ConditionModel.dynamic_residual`, physical time t in s), is linearized
about its converged steady state z0 with exact CasADi Jacobians:

    A dx_dot + B dx = 0,   A = dR/dz_dot,  B = dR/dz   at (z0, z_dot = 0).

The collective pitch and the trim equation are held fixed in the perturbation: the trim row
and the collective column are removed. With dx = v exp(lambda t): (lambda A + B) v = 0, solved
by :func:`rotornlp.beam.analysis.eigenvalues` (shift-invert of the pencil, the algebraic
unknowns F, M and the reactions give infinite lambda and are dropped). The rows and columns are
scaled by the condition's scales (ConditionModel.scales) before the eigensolve.

Two systems per condition (paper, "Isolated Rotor Stability"; the multiblade part is in
:mod:`rotornlp.stability.multiblade`):

* collective: every blade moves alike, cantilever root at the root cut-out (the steady-state
  model itself), m = 0 inflow states;
* cyclic: the blades' cyclic coordinates with the root PINNED IN FLAP AT THE GIMBAL and the
  m = 1 inflow states.

Gimbal model. The XV-15 gimbal is at the rotor centre, the elastic blade starts at the root
cut-out r0 = ``element_edges[0]``. The cyclic model therefore prepends a rigid, massless hub
segment from the centre to r0 along the (preconed) blade axis: an intrinsic-beam element with
zero compliance (the compatibility equations then make it exactly rigid) and zero mass, with
no aerodynamic points (the productive span starts outboard of r0). Its root point is the
gimbal: displacements and the rotations about a1 and a3 fixed, the rotation about a2 (flap)
free. The steady state of the clamped blade maps onto this model exactly (the hub segment
carries the root reactions, the gimbal reaction is the hub moment M_hub = M_root +
r0 e1 x F_root); its flap component is applied at the gimbal as a constant point moment, so
that the steady state is an equilibrium of the pinned blade while the perturbed flap moment
at the gimbal is zero (a free gimbal: no hub spring, no delta-3; the paper's "pinned-free
for flapping only"). Physically that constant moment is the steady coning moment, carried
across the yoke to the other blades. The lumped root mass (root fitting) sits at r0 in the
mass bookkeeping but is not part of the beam; in the cyclic model it would add its m r0^2
(about 2.5 % for the XV-15 baseline) to the gimbal flap inertia, which is not modelled.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotornlp.aero.inflow import PetersHe
from rotornlp.beam.analysis import eigenvalues
from rotornlp.beam.kinematics import blade_section_orientation
from rotornlp.blade import BladeStructure
from rotornlp.graphs import (
    cache_key,
    cache_of,
    is_numeric,
    operating_values,
    steady_newton,
    structure_symbols,
    structure_values,
    symbolic_condition,
)
from rotornlp.newton import NewtonSolver
from rotornlp.rotor import ConditionModel, RotorGeometry


# ---------------------------------------------------------------------------------------------
# the linear system
@dataclass
class LinearSystem:
    """A dx_dot + B dx = 0 in scaled unknowns (dx = scale * dx_scaled), with the layout needed
    to read the eigenvectors.

    blocks: list of (kind, slice, extra) over the (scaled) state vector: kind 'beam' (extra =
    (Beam, BeamProperties)) or 'inflow' (extra = None).
    frame: 'rotating' or 'fixed' (the frame in which the eigenvalues are observed).
    """

    A: np.ndarray
    B: np.ndarray
    scale: np.ndarray
    blocks: list
    omega: float
    radius: float
    name: str = ""
    frame: str = "rotating"
    info: dict = field(default_factory=dict)
    rows: np.ndarray | None = None  # row scales (A_scaled = A_unscaled * scale / rows)
    cache: dict = field(default_factory=dict, repr=False)  # point-motion maps (_point_maps)


def _numeric(value) -> np.ndarray:
    return np.array(ca.DM(value))


def collective_pencil(cm: ConditionModel, structure: BladeStructure,
                      parameters=()) -> ca.Function:
    """The Function (z, z_dot, *parameters) -> (A, B) of the collective system (unscaled, trim
    row and collective column removed): A = dR/dz_dot, B = dR/dz of the dynamic residual.
    ``parameters``: SX symbols that ``cm`` or ``structure`` contain (the design, damping and
    operating point of :func:`collective_function`), inputs of the Function, so that one graph
    and one pair of Jacobians serve every value."""
    n = cm.layout.n_states
    zs = ca.SX.sym("z", n)
    zd = ca.SX.sym("zdot", n)
    r = cm.dynamic_residual(zs, zd, structure)
    keep = [i for i in range(n) if i != cm.layout.collective]
    return ca.Function("collective_pencil", [zs, zd, *parameters],
                       [ca.jacobian(r[keep], zd[keep]), ca.jacobian(r[keep], zs[keep])])


def collective_function(cm) -> ca.Function:
    """(z, z_dot, twist, C, M, mu, operating) -> (A, B) of the collective system (module
    docstring; linearize.collective_pencil on the symbolic structure and operating point)."""
    key = cache_key(cm, "collective")
    cache = cache_of(cm)
    if key not in cache:
        symbolic, operating = symbolic_condition(cm)
        structure, symbols = structure_symbols(cm.geometry.n_elements)
        cache[key] = collective_pencil(symbolic, structure, [*symbols, operating])
    return cache[key]


def collective_pencils(cm, z, structure: BladeStructure, dampings) -> list:
    """[(A, B)] of the collective system at the numeric z, one per damping value (None: the
    structure's own)."""
    fn = collective_function(cm)
    operating = operating_values(cm)
    zero = ca.DM.zeros(cm.layout.n_states)
    return [tuple(fn(ca.DM(z), zero, *structure_values(structure, mu), operating))
            for mu in dampings]


def collective_matrices(cm: ConditionModel, z, structure: BladeStructure, dampings=None):
    """(A, B) of the collective system, unscaled, trim row and collective column removed.
    ``z`` and ``structure`` may be numeric or CasADi symbols (then SX matrices return).

    dampings: a sequence of structural damping coefficients mu (s) with a numeric ``z``:
    then a list of (A, B), one per value. With a numeric z and structure the pencil comes from
    the Function of :func:`collective_function` (state, design, damping and operating point its
    inputs: one graph and one pair of Jacobians per mesh, evaluated here)."""
    n = cm.layout.n_states
    if is_numeric(structure, z):  # the Function built once per mesh (rotornlp.graphs)
        pencils = collective_pencils(cm, z, structure, dampings or [None])
        return pencils if dampings is not None else list(pencils[0])
    if dampings is not None:  # a graph per value (rotornlp.graphs.built_per_call)
        return [tuple(collective_matrices(cm, z, dataclasses.replace(structure, damping=v)))
                for v in dampings]
    zs = ca.SX.sym("z", n)
    zd = ca.SX.sym("zdot", n)
    r = cm.dynamic_residual(zs, zd, structure)
    keep = [i for i in range(n) if i != cm.layout.collective]
    exprs = [ca.jacobian(r[keep], zd[keep]), ca.jacobian(r[keep], zs[keep])]
    return evaluate_at(exprs, [zs, zd], [z, ca.DM.zeros(n)])


def collective_bilinear(cm: ConditionModel, z, structure: BladeStructure, lam, v, w):
    """w^H (lam A + B) v of the collective pencil of :func:`collective_matrices` (unscaled,
    trim row and collective column removed) without forming A and B: the directional
    derivative of the dynamic residual R(z + dz, dz_dot) at zero in the direction
    (dz, dz_dot) = (v, lam v) (collective entry 0), contracted with w over the kept rows.
    lam = (real, imag); v, w = (real, imag) vectors of length n_states - 1; z and structure
    numeric or CasADi symbols. Returns the 2-vector [Re, Im] (DM or SX)."""
    n = cm.layout.n_states
    keep = [i for i in range(n) if i != cm.layout.collective]
    dz = ca.SX.sym("dz", n)
    dzd = ca.SX.sym("dzdot", n)
    r = cm.dynamic_residual(z + dz, dzd, structure)[keep]

    def full(part):
        part = part if isinstance(part, (ca.SX, ca.MX)) else ca.DM(np.asarray(part, dtype=float))
        out = ca.SX.zeros(n, 1) if isinstance(part, ca.SX) else ca.DM.zeros(n, 1)
        out[keep] = part
        return out

    (lr, li), (vr, vi), (wr, wi) = lam, v, w
    rate = (lr * vr - li * vi, lr * vi + li * vr)
    perturbation = ca.vertcat(dz, dzd)
    dirs = ca.horzcat(ca.vertcat(full(vr), full(rate[0])), ca.vertcat(full(vi), full(rate[1])))
    y = ca.jtimes(r, perturbation, dirs)
    wr = wr if isinstance(wr, (ca.SX, ca.MX)) else ca.DM(np.asarray(wr, dtype=float))
    wi = wi if isinstance(wi, (ca.SX, ca.MX)) else ca.DM(np.asarray(wi, dtype=float))
    real = ca.dot(wr, y[:, 0]) + ca.dot(wi, y[:, 1])
    imag = ca.dot(wr, y[:, 1]) - ca.dot(wi, y[:, 0])
    return evaluate_at([ca.vertcat(real, imag)], [perturbation],
                       [ca.DM.zeros(perturbation.numel())])[0]


def evaluate_at(exprs, symbols, values):
    """exprs with ``symbols`` replaced by ``values``: DM when everything is numeric (the
    expressions have no other free symbols), else SX (e.g. a symbolic design)."""
    numeric = all(isinstance(v, (ca.DM, np.ndarray, float, int)) for v in values)
    if numeric:
        try:
            fun = ca.Function("evaluate_at", symbols, exprs)
        except RuntimeError:  # free symbols beyond ``symbols``: a symbolic design
            fun = None
        if fun is not None:
            out = fun(*[ca.DM(v) for v in values])
            return list(out) if isinstance(out, (list, tuple)) else [out]
    values = [ca.SX(v) if not isinstance(v, ca.SX) else v for v in values]
    return ca.substitute(exprs, symbols, values)


def collective_system(cm: ConditionModel, z, structure: BladeStructure,
                      blade_mass: float, dampings=None):
    """Collective perturbation system of a converged condition state ``z`` (numeric).
    dampings: a sequence of damping coefficients mu (s): a list of systems, one per value,
    from one graph (:func:`collective_matrices`)."""
    if dampings is None:
        pencils, structures = [collective_matrices(cm, ca.DM(z), structure)], [structure]
    else:
        pencils = collective_matrices(cm, ca.DM(z), structure, dampings)
        structures = [dataclasses.replace(structure, damping=float(v)) for v in dampings]
    z_scale, r_scale = cm.scales(blade_mass)
    keep = np.array([i for i in range(cm.layout.n_states) if i != cm.layout.collective])
    zs, rs = z_scale[keep], r_scale[keep]
    systems = []
    for (a_mat, b_mat), struct in zip(pencils, structures, strict=True):
        a_mat = _numeric(a_mat) * zs[None, :] / rs[:, None]
        b_mat = _numeric(b_mat) * zs[None, :] / rs[:, None]
        props = cm.beam_properties(struct, float(z[cm.layout.collective]))
        blocks = [("beam", cm.layout.beam, (cm.beam, props)),
                  ("inflow", cm.layout.inflow, None)]
        systems.append(LinearSystem(a_mat, b_mat, zs, blocks, cm.operating.omega,
                                    cm.geometry.radius, name="collective", rows=rs))
    return systems[0] if dampings is None else systems


# ---------------------------------------------------------------------------------------------
# the gimbal model
def gimbal_geometry(geometry: RotorGeometry) -> RotorGeometry:
    """The rotor geometry with the rigid hub segment (rotor centre -> root cut-out) prepended."""
    edges = np.concatenate([[0.0], np.asarray(geometry.element_edges, dtype=float)])
    return RotorGeometry(
        blades=geometry.blades, radius=geometry.radius, precone=geometry.precone,
        element_edges=edges, aero_span=geometry.aero_span, chord=geometry.chord,
        reference_chord=geometry.reference_chord,
        twist_reference_r_R=geometry.twist_reference_r_R,
    )


def gimbal_condition(cm: ConditionModel) -> ConditionModel:
    """The condition model of the blade with the hub segment (same airfoil, operating point,
    inflow and quadrature)."""
    return ConditionModel(gimbal_geometry(cm.geometry), cm.airfoil, cm.operating,
                          inflow_states=cm.inflow.radial_counts[0], tip_loss=cm.tip_loss,
                          gauss_points=cm.gauss_points)


def gimbal_structure(structure: BladeStructure) -> BladeStructure:
    """Structure with the rigid (zero compliance), massless hub element first. Its twist is
    that of the first blade element (it only orients the frame of its F and M)."""
    twist = structure.twist
    if isinstance(twist, (ca.SX, ca.MX)):
        twist_ext = ca.vertcat(twist[0], twist)
    else:
        twist = np.asarray(ca.DM(twist)).ravel() if isinstance(twist, ca.DM) else \
            np.asarray(twist, dtype=float).ravel()
        twist_ext = np.concatenate([[twist[0]], twist])
    zero = ca.DM.zeros(6, 6)
    return BladeStructure(twist=twist_ext, compliances=[zero] + list(structure.compliances),
                          masses=[zero] + list(structure.masses), damping=structure.damping)


def gimbal_state(cm: ConditionModel, cm_gimbal: ConditionModel, z, structure: BladeStructure):
    """Map a steady state of the clamped blade onto the pinned (gimbal) model.

    Returns (z_gimbal, hub_moment): the state in the gimbal model's layout (root slots
    [R_F1, R_F2, R_F3, R_M1, theta_2 = 0, R_M3]) and the hub moment R_M (frame a, N m) that
    the support exerts on the blade about the rotor centre, whose a2 component is applied as
    a constant point moment at the gimbal. Numeric or symbolic z (the map is explicit)."""
    n = cm.geometry.n_elements
    x = z[cm.layout.beam]
    collective = z[cm.layout.collective]
    root_force, root_moment = x[0:3], x[3:6]  # loads applied to the blade at r0
    length = float(cm.geometry.element_edges[0])
    axis = ca.DM(cm.blade_axis())
    force_hub = -root_force  # internal force of the hub segment, frame a
    moment_hub = -root_moment + length / 2 * ca.cross(axis, force_hub)
    reaction_moment = root_moment + length * ca.cross(axis, root_force)
    c_ab = blade_section_orientation(cm.geometry.precone, collective + structure.twist[0])
    omega_a = ca.vertcat(0, 0, cm.operating.omega)  # DM, or SX for a symbolic speed
    v_frame = ca.vertcat(0, 0, cm.operating.airspeed)
    mid = axis * length / 2
    hub_element = ca.vertcat(
        c_ab.T @ force_hub, c_ab.T @ moment_hub,
        c_ab.T @ (v_frame + ca.cross(omega_a, mid)), c_ab.T @ omega_a,
    )
    root = ca.vertcat(root_force, reaction_moment[0], 0, reaction_moment[2])
    points = x[6: 6 * (n + 1)]
    elements = x[6 * (n + 1):]
    x_ext = ca.vertcat(root, ca.DM.zeros(6, 1), points, hub_element, elements)
    z_ext = ca.vertcat(x_ext, z[cm.layout.inflow], collective)
    assert z_ext.numel() == cm_gimbal.layout.n_states
    return z_ext, reaction_moment


def cyclic_inflow(cm: ConditionModel, radial_states_m1: int | None = None) -> PetersHe:
    """Peters-He model with harmonics (0, 1): the m = 0 count of the condition, and
    ``radial_states_m1`` (default: the same count) for m = 1."""
    n0 = cm.inflow.radial_counts[0]
    return PetersHe(radial_states={0: n0, 1: radial_states_m1 or n0}, harmonics=(0, 1))


# ---------------------------------------------------------------------------------------------
# steady state
def solve_steady_condition(cm: ConditionModel, structure: BladeStructure, blade_mass: float,
                           z0=None, tol: float = 1e-10, max_iter: int = 50) -> np.ndarray:
    """Newton on the steady residual of one condition (for studies and tests that build
    their own ConditionModel); raises RuntimeError if it does not converge."""
    z_scale, r_scale = cm.scales(blade_mass)
    if is_numeric(structure):  # the Functions built once per mesh (graphs)
        solver, _ = steady_newton(cm, structure, z_scale, r_scale)
    else:
        zs = ca.SX.sym("zs", cm.layout.n_states)
        s = ca.SX.sym("s")
        r = cm.residual(zs * z_scale, structure) / r_scale
        solver = NewtonSolver(ca.Function("steady", [zs, s], [r]))
    if z0 is None:
        z0 = cm.initial_guess(structure)
    result = solver.solve(np.asarray(z0, dtype=float) / z_scale, tol=tol, max_iter=max_iter)
    if not result.converged:
        raise RuntimeError(f"steady state of {cm.operating.name} did not converge "
                           f"(residual {result.residual_norm:.2e})")
    return result.x * z_scale


# ---------------------------------------------------------------------------------------------
# eigenvalues and modes
def _point_maps(system: LinearSystem, beam, props):
    """(index, rotation) of a beam block, built once per system: index (N+1, 6) positions of
    the point motions [u; theta] (frame a) in the block's part of the vector, -1 where the
    root component is prescribed (zero); rotation (N+1, 3, 3) the C^{ab} of the element next
    to each point (the frame of rotornlp.beam.analysis.classify_mode)."""
    key = (id(beam), id(props))
    if key not in system.cache:
        index = np.full((beam.n_points, 6), -1, dtype=int)
        index[0] = [-1 if beam.root_prescribed[k] else k for k in range(6)]
        index[1:] = 6 + np.arange(6 * beam.n_elements).reshape(beam.n_elements, 6)
        rotation = np.array([np.asarray(ca.DM(props.orientations[min(j, beam.n_elements - 1)]))
                             for j in range(beam.n_points)])
        system.cache[key] = (index, rotation)
    return system.cache[key]


def _point_motion(system: LinearSystem, beam, props, part: np.ndarray):
    """(u, theta) of the points, frame a, (N+1, 3) complex each."""
    index, _ = _point_maps(system, beam, props)
    padded = np.concatenate([np.asarray(part, dtype=complex), [0.0]])
    motion = padded[index]
    return motion[:, :3], motion[:, 3:]


def _dominant_block(system: LinearSystem, vector: np.ndarray):
    """(beam amplitude, inflow amplitude, (amplitude, part, (Beam, props)) of the beam block
    with the largest point motion or None); amplitude = max |u|/R, |theta| of the real and
    imaginary parts (frame a)."""
    beam_amp, inflow_amp, best = 0.0, 0.0, None
    for kind, sl, extra in system.blocks:
        part = vector[sl]
        if kind == "inflow":
            inflow_amp = max(inflow_amp, float(np.max(np.abs(part))) if part.size else 0.0)
        else:
            u, th = _point_motion(system, extra[0], extra[1], part)
            amp = max(float(np.max(np.abs(np.concatenate([u.real, u.imag]))) / system.radius),
                      float(np.max(np.abs(np.concatenate([th.real, th.imag])))))
            if best is None or amp > best[0]:
                best = (amp, part, extra)
            beam_amp = max(beam_amp, amp)
    return beam_amp, inflow_amp, best


def _section_motion(system: LinearSystem, best):
    """(u_b, theta_b) (N+1, 3) complex: the dominant block's point motion in frame b."""
    _, part, (beam, props) = best
    u, th = _point_motion(system, beam, props, part)
    _, rotation = _point_maps(system, beam, props)
    return (np.einsum("jik,ji->jk", rotation, u), np.einsum("jik,ji->jk", rotation, th))


def classify(system: LinearSystem, vector: np.ndarray) -> str:
    """Mode type of an (unscaled) eigenvector: 'inflow' when the largest inflow state exceeds
    the largest point displacement / R and rotation (rad) of the blade coordinates (both are
    angle-like: lambda is a velocity ratio); otherwise flap / lag / torsion / axial from the
    dominant point motion: the largest of sum |u.b3|^2, |u.b2|^2, |u.b1|^2, |0.1 L theta.b1|^2
    over the points (the rule of rotornlp.beam.analysis.classify_mode, vectorized)."""
    beam_amp, inflow_amp, best = _dominant_block(system, vector)
    if best is None or inflow_amp > beam_amp:
        return "inflow"
    props = best[2][1]
    length = float(np.sum(np.asarray(ca.DM(props.lengths))))
    u_b, th_b = _section_motion(system, best)
    score = [np.sum(np.abs(u_b[:, 2]) ** 2), np.sum(np.abs(u_b[:, 1]) ** 2),
             np.sum(np.abs(u_b[:, 0]) ** 2), np.sum(np.abs(0.1 * length * th_b[:, 0]) ** 2)]
    return ("flap", "lag", "axial", "torsion")[int(np.argmax(score))]


#: a beam mode is resolved by the mesh if its dominant point motion changes sign at most
#: n_elements / ELEMENTS_PER_HALF_WAVE times along the blade (see :func:`resolution`)
ELEMENTS_PER_HALF_WAVE = 4


def sign_changes(system: LinearSystem, vector: np.ndarray, mode_type: str) -> int | None:
    """Sign changes along the points (root to tip) of the mode's dominant component in the
    section frame b (flap u.b3, lag u.b2, axial u.b1, torsion theta.b1) of the beam block
    with the largest motion; the complex vector is first rotated so that its largest entry
    of that component is real. Points below 1 % of the largest |value| are skipped (a node
    at a point is not counted twice). None for inflow modes."""
    if mode_type == "inflow":
        return None
    _, _, best = _dominant_block(system, vector)
    u_b, th_b = _section_motion(system, best)
    values = {"flap": u_b[:, 2], "lag": u_b[:, 1], "axial": u_b[:, 0],
              "torsion": th_b[:, 0]}[mode_type]
    if not np.any(np.abs(values) > 0):
        return 0
    values = np.real(values * np.exp(-1j * np.angle(values[np.argmax(np.abs(values))])))
    significant = values[np.abs(values) > 1e-2 * np.max(np.abs(values))]
    return int(np.sum(np.signbit(significant[1:]) != np.signbit(significant[:-1])))


def resolution(system: LinearSystem, vector: np.ndarray, mode_type: str) -> dict:
    """Whether the element mesh resolves the mode (criterion, stated and tested): a beam mode
    with k sign changes (nodes) of its dominant motion has about k + 1/2 half-waves on the
    blade; with at least ELEMENTS_PER_HALF_WAVE = 4 elements per half-wave the second-order
    mixed elements give a frequency error of order (pi/4)^2/24 ~ 3 % for a uniform beam,
    fewer elements and the mode's frequency and damping are artefacts of the mesh. So a mode
    is 'resolved' if k <= n_elements / 4 (3 nodes for the 12-element blade). Inflow modes
    are not assessed (their truncation is the Peters-He state count, not the mesh)."""
    nodes = sign_changes(system, vector, mode_type)
    if nodes is None:
        return {"nodes": None, "resolved": True}
    n_elements = max(extra[0].n_elements for kind, _, extra in system.blocks if kind == "beam")
    return {"nodes": nodes, "resolved": bool(nodes <= n_elements / ELEMENTS_PER_HALF_WAVE)}


def _shape(system: LinearSystem, vector: np.ndarray) -> np.ndarray:
    """Normalized motion vector (point u/R, theta, inflow) used to track modes (MAC)."""
    pieces = []
    for kind, sl, extra in system.blocks:
        part = vector[sl]
        if kind == "inflow":
            pieces.append(part)
        else:
            beam = extra[0]
            npts = 6 * beam.n_points
            disp = part[:npts].copy()
            scale = np.tile([1 / system.radius] * 3 + [1.0] * 3, beam.n_points)
            pieces.append(disp * scale)
    v = np.concatenate(pieces)
    norm = np.linalg.norm(v)
    return v / norm if norm > 0 else v


#: |Re lambda| <= NEUTRAL_RELATIVE |lambda|: numerically neutral (the verdict takes Re = 0). The
#: eigensolve's relative accuracy on this pencil: without structural damping the stiff
#: axial/torsion modes (hundreds to thousands of per-rev) come out with Re/|lambda| of
#: either sign up to 8.6e-7 (XV-15 baseline, hover and cruise), a damping ratio no
#: physical mechanism in the model produces; with the default 1 % structural damping
#: every such mode has Re/|lambda| < -0.08 and the rule changes nothing.
NEUTRAL_RELATIVE = 1e-6


def modes(system: LinearSystem, max_per_rev: float = 8.0, include_shapes: bool = False):
    """Eigenvalues of the system with |lambda| <= max_per_rev * Omega, sorted by frequency.
    Complex pairs once (imag >= 0).

    Every finite eigenvalue counts in the stability verdict: the ones above the listing
    limit (the stiff axial/torsion modes of the element mesh, hundreds to thousands of
    per-rev) are summarized in ``system.info``: "modes_above_limit" (count),
    "max_real_part_above_limit" (1/s), "max_relative_real_part_above_limit" (Re/|lambda|;
    without structural damping ~1e-7 of either sign, the eigensolver's round-off of neutral
    modes) and "above_limit" (each: real, imag, frequency_per_rev, type, nodes, resolved).
    Every mode carries "nodes" and "resolved" (:func:`resolution`); "max_real_part_all" is the
    largest real part of the whole finite spectrum, a numerically neutral eigenvalue
    (NEUTRAL_RELATIVE, counted in "numerically_neutral") taken as Re = 0.

    Each mode: {"real", "imag" (1/s, rad/s), "frequency_hz", "frequency_per_rev",
    "damping_ratio" (-real/|lambda|), "type", "frame", "nodes", "resolved"}; with
    include_shapes also "shape" (for :func:`track_modes`) and "vector" (unscaled right
    eigenvector)."""
    lam, vecs = eigenvalues(system.A, system.B)
    vecs = vecs * system.scale[:, None]
    omega = system.omega
    out, above = [], []
    high = np.abs(lam) > max_per_rev * omega
    order = np.argsort(np.abs(lam.imag) + 1e-6 * np.abs(lam.real))
    for k in order:
        value = lam[k]
        if value.imag < -1e-9 * max(1.0, abs(value)):
            continue
        mode_type = classify(system, vecs[:, k])
        resolved = resolution(system, vecs[:, k], mode_type)
        if high[k]:
            above.append({"real": float(value.real), "imag": float(abs(value.imag)),
                          "frequency_per_rev": float(abs(value.imag) / omega),
                          "type": mode_type, **resolved})
            continue
        magnitude = abs(value)
        mode = {
            "real": float(value.real),
            "imag": float(abs(value.imag)),
            "frequency_hz": float(abs(value.imag) / (2 * np.pi)),
            "frequency_per_rev": float(abs(value.imag) / omega),
            "damping_ratio": float(-value.real / magnitude) if magnitude > 0 else 0.0,
            "type": mode_type,
            "frame": system.frame,
            **resolved,
        }
        if include_shapes:
            mode["shape"] = _shape(system, vecs[:, k])
            mode["vector"] = vecs[:, k]
        out.append(mode)
    system.info["modes_above_limit"] = len(above)
    system.info["max_real_part_above_limit"] = max((m["real"] for m in above), default=None)
    system.info["max_relative_real_part_above_limit"] = (
        float(np.max(lam.real[high] / np.abs(lam[high]))) if np.any(high) else 0.0)
    system.info["above_limit"] = above
    neutral = np.abs(lam.real) <= NEUTRAL_RELATIVE * np.abs(lam)
    system.info["numerically_neutral"] = int(np.sum(neutral & (lam.imag >= 0)))
    system.info["max_real_part_all"] = float(np.max(np.where(neutral, 0.0, lam.real))) \
        if lam.size else 0.0
    return out


def least_damped(mode_list, count: int = 3):
    """The ``count`` modes with the largest real part (least stable first)."""
    return sorted(mode_list, key=lambda m: -m["real"])[:count]


def public(mode_list):
    """Modes without the array entries (JSON-ready)."""
    return [{k: v for k, v in m.items() if k not in ("shape", "vector")} for m in mode_list]


def track_modes(sweep, reference=None):
    """Follow modes across a parameter sweep by eigenvector correlation.

    sweep: list (one entry per parameter value) of mode lists from :func:`modes` with
    include_shapes=True, all of the same system layout. reference: indices (into sweep[0]) of
    the modes to follow (default: all). Returns a list of tracks, each a list of modes (one
    per sweep step). Each step is matched to the previous by the Hungarian assignment on
    1 - MAC, MAC = |phi_a^H phi_b|^2 (shapes normalized), with a small penalty on the
    eigenvalue distance relative to Omega-scale so that near-degenerate pairs keep order.
    """
    from scipy.optimize import linear_sum_assignment

    first = sweep[0]
    idx = list(range(len(first))) if reference is None else list(reference)
    tracks = [[first[i]] for i in idx]
    for step in sweep[1:]:
        prev = [t[-1] for t in tracks]
        cost = np.zeros((len(prev), len(step)))
        for a, ma in enumerate(prev):
            la = complex(ma["real"], ma["imag"])
            for b, mb in enumerate(step):
                mac = abs(np.vdot(ma["shape"], mb["shape"])) ** 2
                lb = complex(mb["real"], mb["imag"])
                cost[a, b] = (1 - mac) + 0.1 * abs(la - lb) / (abs(la) + abs(lb) + 1e-12)
        rows, cols = linear_sum_assignment(cost)
        for a, b in zip(rows, cols, strict=True):
            tracks[a].append(step[b])
    return tracks


# ---------------------------------------------------------------------------------------------
# eigenvalue sensitivities (for stability constraints in the NLP; not used as one yet)
def left_right_eigenvectors(system: LinearSystem, target: complex):
    """(lambda, v, w) of the scaled pencil (lambda A + B) v = 0, w^H (lambda A + B) = 0 for the
    finite eigenvalue nearest ``target`` (QZ of (-B, A) with left and right vectors)."""
    import scipy.linalg as sla

    lam, left, right = sla.eig(-system.B, system.A, left=True, right=True)
    finite = np.isfinite(lam)
    k = int(np.argmin(np.where(finite, np.abs(lam - target), np.inf)))
    return lam[k], right[:, k], left[:, k]


def eigenvalue_sensitivity(system: LinearSystem, target: complex, matrices, steady_residual,
                           z0, p0):
    """d lambda / d p of the eigenvalue nearest ``target``, the steady state moving with p.

    matrices(z, p) -> (A, B) unscaled SX (e.g. :func:`collective_matrices` or
    multiblade.cyclic_matrices on a symbolic structure); steady_residual(z, p) -> R (SX),
    the condition's full steady residual (with trim: the collective follows p). For the
    pencil (lambda A + B) v = 0 with left vector w,

        d lambda = - w^H (lambda dA + dB) v / (w^H A v),
        dA/dp = dA/dp|_z + dA/dz dz/dp,  dz/dp = -(dR/dz)^-1 dR/dp   (implicit function)

    with dA, dB from exact CasADi derivatives of w^H(lambda A + B) v. The scaled eigenvectors
    are mapped back to the unscaled pencil (v = D_z v_s, w = D_r^-1 w_s). Returns a complex
    numpy array (one entry per parameter); the real part is the damping sensitivity used
    for a stability constraint Re(lambda) <= -margin linearized about the current design.
    """
    lam, v_s, w_s = left_right_eigenvectors(system, target)
    v = v_s * system.scale
    w = w_s / system.rows
    n_z, n_p = len(z0), len(p0)
    z = ca.SX.sym("z", n_z)
    p = ca.SX.sym("p", n_p)
    a_mat, b_mat = matrices(z, p)
    lr, li = float(lam.real), float(lam.imag)
    vr, vi = ca.DM(v.real), ca.DM(v.imag)
    wr, wi = ca.DM(w.real), ca.DM(w.imag)
    m_r = lr * a_mat + b_mat
    m_i = li * a_mat
    x_r = m_r @ vr - m_i @ vi
    x_i = m_r @ vi + m_i @ vr
    num_r = ca.dot(wr, x_r) + ca.dot(wi, x_i)
    num_i = ca.dot(wr, x_i) - ca.dot(wi, x_r)
    num = ca.vertcat(num_r, num_i)
    r = steady_residual(z, p)
    fun = ca.Function("eig_sens", [z, p], [ca.jacobian(num, z), ca.jacobian(num, p),
                                           ca.jacobian(r, z), ca.jacobian(r, p)])
    d_num_z, d_num_p, r_z, r_p = (np.array(m) for m in fun(z0, p0))
    dz_dp = -np.linalg.solve(r_z, r_p)
    d_num = d_num_z @ dz_dp + d_num_p
    d_num_c = d_num[0] + 1j * d_num[1]
    a_num = np.array(ca.Function("a_num", [z, p], [a_mat])(z0, p0))
    denominator = np.conj(w) @ (a_num @ v)
    return -d_num_c / denominator


class EigenvalueGradient:
    """d lambda / d p of eigenvalues of a family of pencils (lambda A(z, p) + B(z, p)) v = 0
    whose steady state z(p) solves R(z, p) = 0: the generalization of
    :func:`eigenvalue_sensitivity` to a vector p (e.g. every free design variable), built once
    and evaluated at many (z, p), as the sequential stability constraint needs.

    bilinear(z, p, lam, v, w) -> [Re, Im] of w^H (lam A + B) v (unscaled pencil; e.g.
    :func:`collective_bilinear` or multiblade.cyclic_bilinear on a symbolic structure);
    steady_residual(z, p) -> R (SX). With left and right eigenvectors w, v (QZ of the scaled
    pencil, mapped back: v = D_z v_s, w = D_r^-1 w_s),

        d lambda/dp = - [d(w^H (lam A + B) v)/dp + d(...)/dz dz/dp] / (w_s^H A_s v_s),
        dz/dp = -(dR/dz)^-1 dR/dp          (implicit function theorem; re-trimmed state)

    with v, w and lam held at their values (the usual first-order perturbation of a simple
    eigenvalue; not valid where two eigenvalues coincide). The CasADi Functions (gradients of
    the bilinear form by reverse AD, Jacobians of R) are built on the first call.
    """

    def __init__(self, bilinear, steady_residual, n_z: int, n_p: int):
        self.bilinear, self.steady_residual = bilinear, steady_residual
        self.n_z, self.n_p = n_z, n_p
        self._form = None
        self._residual = None

    def _build(self, n_x: int):
        z = ca.SX.sym("z", self.n_z)
        p = ca.SX.sym("p", self.n_p)
        lam = ca.SX.sym("lam", 2)
        v = ca.SX.sym("v", n_x, 2)
        w = ca.SX.sym("w", n_x, 2)
        num = self.bilinear(z, p, (lam[0], lam[1]), (v[:, 0], v[:, 1]), (w[:, 0], w[:, 1]))
        self._form = ca.Function("eigen_form", [z, p, lam, v, w],
                                 [num, ca.jacobian(num, z), ca.jacobian(num, p)])
        r = self.steady_residual(z, p)
        self._residual = ca.Function("steady_jac", [z, p], [ca.jacobian(r, z),
                                                            ca.jacobian(r, p)])
        self._n_x = n_x

    def __call__(self, system: LinearSystem, target: complex, z0, p0):
        """(lambda, d lambda/dp complex array, consistency) of the eigenvalue nearest
        ``target``; see :meth:`evaluate`."""
        return self.evaluate(system, [target], z0, p0)[0]

    def evaluate(self, system: LinearSystem, targets, z0, p0):
        """For each target the finite eigenvalue nearest it: (lambda, d lambda/dp complex
        array, consistency), consistency = |w^H (lam A + B) v| / |w^H A v| from the bilinear
        form (round-off when lam, v, w belong to this pencil: a guard that the bilinear form
        and the system's matrices agree). One QZ for all targets."""
        import scipy.linalg as sla

        lam_all, left, right = sla.eig(-system.B, system.A, left=True, right=True)
        finite = np.isfinite(lam_all)
        z0, p0 = np.asarray(z0, dtype=float), np.asarray(p0, dtype=float)
        if self._form is None:
            self._build(system.A.shape[0])
        r_z, r_p = (np.array(m) for m in self._residual(z0, p0))
        dz_dp = -np.linalg.solve(r_z, r_p)
        out = []
        for target in targets:
            k = int(np.argmin(np.where(finite, np.abs(lam_all - target), np.inf)))
            lam, v_s, w_s = lam_all[k], right[:, k], left[:, k]
            v = v_s * system.scale
            w = w_s / system.rows
            args = [z0, p0, np.array([lam.real, lam.imag]), np.column_stack([v.real, v.imag]),
                    np.column_stack([w.real, w.imag])]
            num, d_z, d_p = (np.array(m) for m in self._form(*args))
            d_num = d_z @ dz_dp + d_p
            denominator = np.conj(w_s) @ (system.A @ v_s)
            gradient = -(d_num[0] + 1j * d_num[1]) / denominator
            consistency = abs(complex(num[0, 0], num[1, 0])) / abs(denominator)
            out.append((complex(lam), gradient, float(consistency)))
        return out
