"""FE cross-section analysis, stage 3: the classical FE stiffness as a differentiable
function of the blade design parameters, for the NLP (rotornlp.section.fe is the entry
point and describes the method; the equations are those of fe_assembly and fe_analysis).

Two paths, held to each other and to the numeric fe_analysis at round-off by the tests:

* symbolic -- ``fe_classical_stiffness`` on an SX mesh: the Gauss-point Function of
  fe_assembly summed in SX and a sparse symbolic LDL^T of the pinned warping matrix, exact
  CasADi derivatives of every order;
* implicit -- ``ImplicitFEClassical``: the numeric solve of fe_analysis with exact first and
  second derivatives from the Gauss-point Lagrangian (implicit-function theorem), wrapped in a
  CasADi Callback.

``BladeMeshTemplate`` is the box mesh as an exact affine function of the parameters
FE_PARAMETERS; ``fe_blade_section_function`` is the blade-level Function with the interface
of rotornlp.section.blade_section_function. Units SI throughout.
"""

from __future__ import annotations

import functools
from collections import OrderedDict

import casadi as ca
import numpy as np
import scipy.sparse as sp

from rotornlp.section.fe_analysis import classical_solve
from rotornlp.section.fe_assembly import (
    CLASSICAL_INDEX,
    dof_row,
    element_dofs,
    evaluate_dense,
    gauss_point_function,
    gauss_rule,
    layer_stiffness,
    mapped_function,
    material_stiffness,
    point_operators,
    rotated_stiffness,
    section_integrals,
)
from rotornlp.section.laminate import Material, is_symbolic
from rotornlp.section.mesh import ELEMENT_TYPES, SectionMesh, mesh_section

__all__ = [
    "fe_classical_stiffness",
    "FE_PARAMETERS",
    "FE_METHODS",
    "BladeMeshTemplate",
    "ImplicitFEClassical",
    "fe_blade_section_function",
]


# ---------------------------------------------------------------------------------------------
# symbolic classical stiffness (exact derivatives of every order through CasADi)
# ---------------------------------------------------------------------------------------------

def _sx_entries(x):
    return x if isinstance(x, ca.SX) else ca.SX(ca.DM(x))


def fe_classical_stiffness(material: Material, mesh: SectionMesh, pretwist_rate=0.0):
    """Classical 4x4 FE stiffness as a CasADi SX expression of the mesh geometry (node
    coordinates), the ply angles and the pretwist rate (any of them symbolic).

    Same equations as the numeric path; the gauge is removed by pinning four warping dofs
    (w1, w2, w3 at node P and w3 at node Q of ``mesh.pins``), which leaves E_ff symmetric
    positive definite, factorized by CasADi's sparse symbolic LDL^T. Without pretwist the
    four VABS constraints only fix rigid modes, so the pinned solution gives the same S_c.
    With pretwist (``pretwist_rate`` not the number 0) the constraints are real: the four
    rigid-mode amplitudes c and the four multipliers lambda border the system,

        [E_ff     (E T)_f   G_f ] [w_f]   [-R_f   ]
        [(T'E)_f  T'E T     T'G ] [c  ] = [-T'R   ],    w = w_f (+ 0 at the pins) + T c
        [G_f'     G'T       0   ] [lam]   [  0    ]

    solved by block elimination (LDL^T for E_ff, QR for the 8x8 Schur complement).
    Returns a 4x4 SX (order extension, twist, flap, lag; about the reference point).
    """
    pretwist = is_symbolic(pretwist_rate) or float(pretwist_rate) != 0.0
    x2, x3 = _sx_entries(mesh.x2), _sx_entries(mesh.x3)
    e_blocks, r_blocks, a_mat, moments = _symbolic_element_integrals(
        material, mesh, x2, x3, pretwist_rate if pretwist else 0.0, pretwist)
    e_global, r_global = _assemble_symbolic(mesh, e_blocks, r_blocks)
    r_c = r_global[:, list(CLASSICAL_INDEX)]
    a_c = a_mat[list(CLASSICAL_INDEX), list(CLASSICAL_INDEX)]
    pin_p, pin_q = mesh.pins
    pinned = [3 * pin_p, 3 * pin_p + 1, 3 * pin_p + 2, 3 * pin_q + 2]
    free = [i for i in range(mesh.n_dofs) if i not in pinned]
    e_ff = e_global[free, free]
    factors = ca.ldl(e_ff)
    if not pretwist:
        x_f = ca.ldl_solve(-r_c[free, :], *factors)
        s_c = a_c + ca.mtimes(r_c[free, :].T, x_f)
        return 0.5 * (s_c + s_c.T)
    modes, g_mat = _scaled_modes_and_constraints(mesh, x2, x3, moments)
    w = _bordered_warping(e_global, r_c, modes, g_mat, free, factors)
    s_c = a_c + ca.mtimes(r_c.T, w)
    return 0.5 * (s_c + s_c.T)


def _symbolic_element_integrals(material: Material, mesh: SectionMesh, x2, x3, k1,
                                pretwist: bool):
    """Per element, the SX sums over its Gauss points of the Gauss-point Function
    (fe_assembly.gauss_point_function): E blocks (3nen x 3nen), R blocks (3nen x 6), the
    section A (6x6) and the node moments (nen x 3: ∫N, ∫N y2, ∫N y3)."""
    function = gauss_point_function(mesh.element_type, pretwist, False)
    element, xis, etas, weights, keys = gauss_rule(mesh)
    c_material = material_stiffness(material)
    stiffness = layer_stiffness(mesh, c_material, set(keys))
    nen = mesh.elements.shape[1]
    nd = 3 * nen
    n_el = mesh.n_elements
    e_blocks = [ca.SX(nd, nd) for _ in range(n_el)]
    r_blocks = [ca.SX(nd, 6) for _ in range(n_el)]
    a_mat = ca.SX(6, 6)
    moments = [ca.SX(nen, 3) for _ in range(n_el)]
    for g in range(element.size):
        e = int(element[g])
        conn = [int(v) for v in mesh.elements[e]]
        xy = ca.vertcat(x2[conn].T, x3[conn].T)
        out = function(xy, float(xis[g]), float(etas[g]), float(weights[g]),
                       stiffness[keys[g]], k1)
        e_blocks[e] += out[0]
        r_blocks[e] += out[1]
        a_mat += out[2]
        moments[e] += out[4]
    return e_blocks, r_blocks, a_mat, moments


def _assemble_symbolic(mesh: SectionMesh, e_blocks, r_blocks):
    """Global E (ndof x ndof, sparse SX: the element blocks scattered by one sparse 0/1
    matrix product) and R (ndof x 6) from the element blocks."""
    nd = 3 * mesh.elements.shape[1]
    ndof = mesh.n_dofs
    n_el = mesh.n_elements
    dofs = element_dofs(mesh)
    rows = np.repeat(dofs, nd, axis=1).ravel()
    cols = np.tile(dofs, (1, nd)).ravel()
    pattern = sp.coo_matrix((np.ones(rows.size), (rows, cols)), shape=(ndof, ndof)).tocsc()
    pattern.sum_duplicates()
    pattern.sort_indices()
    sparsity = ca.Sparsity(ndof, ndof, pattern.indptr.tolist(), pattern.indices.tolist())
    # map (row, col) -> nonzero position in CCS order
    position = {}
    for j in range(ndof):
        for p in range(pattern.indptr[j], pattern.indptr[j + 1]):
            position[(int(pattern.indices[p]), j)] = p
    values = ca.vertcat(*[ca.reshape(block, nd * nd, 1) for block in e_blocks])
    scatter_rows, scatter_cols = [], []
    for e in range(n_el):
        for jj in range(nd):
            for ii in range(nd):
                scatter_rows.append(position[(int(dofs[e, ii]), int(dofs[e, jj]))])
                scatter_cols.append(e * nd * nd + jj * nd + ii)
    scatter = ca.DM(ca.Sparsity.triplet(pattern.nnz, n_el * nd * nd, scatter_rows,
                                        scatter_cols), 1.0)
    e_global = ca.SX(sparsity, ca.mtimes(scatter, values))
    r_global = ca.SX(ndof, 6)
    for e in range(n_el):
        for ii in range(nd):
            r_global[int(dofs[e, ii]), :] += r_blocks[e][ii, :]
    return e_global, r_global


def _scaled_modes_and_constraints(mesh: SectionMesh, x2, x3, moments):
    """The four rigid warping modes T (ndof x 4: translations w1, w2, w3 and the in-plane
    rotation (0, -y3, y2)) and the VABS constraint matrix G (ndof x 4) from the node moments,
    scaled so that their Gram block in the bordered system is O(1): the rotation mode by the
    polar radius of gyration, the constraints also by the area."""
    ndof = mesh.n_dofs
    n_el = mesh.n_elements
    modes = ca.SX(ndof, 4)
    g_mat = ca.SX(ndof, 4)
    for a in range(mesh.n_nodes):
        modes[3 * a, 0] = 1.0
        modes[3 * a + 1, 1] = 1.0
        modes[3 * a + 2, 2] = 1.0
        modes[3 * a + 1, 3] = -x3[a]
        modes[3 * a + 2, 3] = x2[a]
    for e in range(n_el):
        for local, node in enumerate(int(v) for v in mesh.elements[e]):
            m0, m2, m3 = moments[e][local, 0], moments[e][local, 1], moments[e][local, 2]
            g_mat[3 * node, 0] += m0
            g_mat[3 * node + 1, 1] += m0
            g_mat[3 * node + 2, 2] += m0
            g_mat[3 * node + 1, 3] += -m3
            g_mat[3 * node + 2, 3] += m2
    area = ca.sum1(ca.vertcat(*[moments[e][:, 0] for e in range(n_el)]))
    polar = ca.sum1(ca.vertcat(*[ca.dot(moments[e][:, 1], x2[[int(v) for v in mesh.elements[e]]])
                                 + ca.dot(moments[e][:, 2],
                                          x3[[int(v) for v in mesh.elements[e]]])
                                 for e in range(n_el)]))
    radius = ca.sqrt(polar / area)
    scale = ca.diag(ca.vertcat(1.0, 1.0, 1.0, 1.0 / radius))
    return ca.mtimes(modes, scale), ca.mtimes(g_mat, scale) / area


def _bordered_warping(e_global, r_c, modes, g_mat, free, factors):
    """Warping w (ndof x 4) of the bordered system of fe_classical_stiffness (pretwist): the
    free dofs through the LDL^T ``factors`` of E_ff, the rigid-mode amplitudes c and the
    constraint multipliers lambda through the 8x8 Schur complement of the border."""
    e_t = ca.mtimes(e_global, modes)
    border = ca.horzcat(e_t[free, :], g_mat[free, :])                     # n_f x 8
    rhs_f = -r_c[free, :]
    solved = ca.ldl_solve(ca.horzcat(rhs_f, border), *factors)
    x0, y_border = solved[:, :4], solved[:, 4:]
    # Schur complement [[a_cc, b_cl], [b_cl', c_ll]] of the border; b_cl = T'G - ... is the
    # (invertible) Gram block of the modes and constraints, a_cc = O(k1^2): eliminate through
    # b_cl (no pivoting needed; a plain LU of the 8x8 is ill-conditioned as k1 -> 0)
    schur = (ca.vertcat(ca.horzcat(ca.mtimes(modes.T, e_t), ca.mtimes(modes.T, g_mat)),
                        ca.horzcat(ca.mtimes(g_mat.T, modes), ca.SX(4, 4)))
             - ca.mtimes(border.T, y_border))
    a_cc, b_cl, c_ll = schur[:4, :4], schur[:4, 4:], schur[4:, 4:]
    rhs = ca.vertcat(-ca.mtimes(modes.T, r_c), ca.SX(4, 4)) - ca.mtimes(border.T, x0)
    f_c, g_l = rhs[:4, :], rhs[4:, :]
    # b_cl' c + c_ll lam = g_l ;  a_cc c + b_cl lam = f_c
    b_t_inv_g = ca.solve(b_cl.T, g_l)
    b_t_inv_c = ca.solve(b_cl.T, c_ll)
    lam = ca.solve(b_cl - ca.mtimes(a_cc, b_t_inv_c), f_c - ca.mtimes(a_cc, b_t_inv_g))
    c_amp = b_t_inv_g - ca.mtimes(b_t_inv_c, lam)
    x_f = x0 - ca.mtimes(y_border, ca.vertcat(c_amp, lam))
    w = ca.SX(e_global.size1(), 4)
    w[free, :] = x_f
    return w + ca.mtimes(modes, c_amp)


# ---------------------------------------------------------------------------------------------
# blade-level Function: the inputs and outputs of rotornlp.section.blade_section_function
# ---------------------------------------------------------------------------------------------

#: parameters of the blade box stiffness, in order (the last only with pretwist)
FE_PARAMETERS = ("width", "height", "t_horizontal", "t_vertical", "ply_angle", "box_x2c",
                 "pretwist_rate")


class BladeMeshTemplate:
    """The mesh of a blade element's box as an exact affine function of the parameters
    p = FE_PARAMETERS (without pretwist_rate unless ``pretwist``): node coordinates
    x = node_matrix [p; 1] (the box corners and mitre lines are linear in W, H, t_h, t_v,
    x2c) and every ply angle = multiplier x ply_angle (layup family or multiplier pattern,
    rotornlp.section.blade_layup)."""

    def __init__(self, layup="cus", plies_per_wall: int = 1, mesh="crude",
                 element_type: str = "Q9", pretwist: bool = False):
        from rotornlp.section import blade_box

        self.n_par = 7 if pretwist else 6
        self.pretwist = pretwist
        self.p = ca.SX.sym("p", self.n_par)
        p = self.p
        box = blade_box(p[0], p[1], p[2], p[3], p[4], p[5], layup, plies_per_wall)
        self.symbolic_mesh = mesh_section(box, mesh, element_type)
        coords = ca.vertcat(self.symbolic_mesh.x2, self.symbolic_mesh.x3)
        affine = ca.Function("affine", [p], [ca.jacobian(coords, p), coords])
        jac0, value0 = affine(np.zeros(self.n_par))
        self.node_matrix = np.hstack([np.array(jac0), np.array(value0)])
        probe = np.array([0.11, 0.043, 0.0031, 0.0027, 0.3, 0.012, 0.2][: self.n_par])
        if not np.allclose(self.node_matrix @ np.r_[probe, 1.0],
                           np.array(affine(probe)[1]).ravel(), rtol=0, atol=1e-14):
            raise RuntimeError("box node coordinates are not affine in the parameters")
        self.multipliers = []
        for angles in self.symbolic_mesh.region_angles:
            row = []
            for angle in angles:
                if is_symbolic(angle):
                    g = ca.Function("g", [p], [angle, ca.jacobian(angle, p[4])])
                    value, slope = (float(v) for v in g(probe))
                    if abs(value - slope * probe[4]) > 1e-14:
                        raise RuntimeError("ply angles must be multiples of the ply angle")
                    row.append(slope)
                else:
                    if float(angle) != 0.0:
                        raise RuntimeError("ply angles must be multiples of the ply angle")
                    row.append(0.0)
            self.multipliers.append(row)

    def numeric_mesh(self, values) -> SectionMesh:
        """The mesh at numeric parameter values (same topology)."""
        values = np.asarray(values, dtype=float).ravel()
        coords = self.node_matrix @ np.r_[values, 1.0]
        n = self.symbolic_mesh.n_nodes
        mesh = self.symbolic_mesh
        angles = [[m * values[4] for m in row] for row in self.multipliers]
        return SectionMesh(coords[:n], coords[n:], mesh.elements, mesh.element_type,
                           mesh.element_region, mesh.layers, angles, mesh.region_tangent,
                           mesh.region_normal, mesh.region_names, mesh.pins, mesh.n_along,
                           mesh.n_through, dict(mesh.info))


@functools.cache
def _lagrangian_function(element_type: str, n_par: int, pretwist: bool,
                         second: bool = True) -> ca.Function:
    """Gauss-point contribution to the classical Lagrangian and its p-derivatives.

    Psi(p, X, Lambda) = ∫ (S1Z_c + B X)^T Q (S1Z_c + B X) dA + Lambda^T G^T X + X^T G Lambda
    (4x4; its stationary value over X, Lambda is S_c), the residual rho = 1/2 dPsi/d(X,
    Lambda) = [B^T Q (S1Z_c + B X) dA + G Lambda; G^T X], and dPsi/dp, d2Psi/dp2, drho/dp at
    fixed (X, Lambda). Inputs: p, affine (2nen x (n_par + 1): x2 rows then x3 rows of the
    element nodes), xi, eta, weight, multiplier, orientation [s2, s3, n2, n3], c_material
    (6x6), X_e (3nen x 4), Lambda (4x4)."""
    nen = len(ELEMENT_TYPES[element_type])
    nd = 3 * nen
    p = ca.SX.sym("p", n_par)
    affine = ca.SX.sym("affine", 2 * nen, n_par + 1)
    xi, eta, weight, multiplier = (ca.SX.sym(n) for n in ("xi", "eta", "weight", "mult"))
    orientation = ca.SX.sym("orientation", 4)
    c_material = ca.SX.sym("c_material", 6, 6)
    x_e = ca.SX.sym("x_e", nd, 4)
    lam = ca.SX.sym("lam", 4, 4)
    coords = ca.mtimes(affine, ca.vertcat(p, 1.0))
    xy = ca.vertcat(coords[:nen].T, coords[nen:].T)
    k1 = p[6] if pretwist else 0.0
    b_mat, sz, n, y2, y3, det = point_operators(element_type, xy, xi, eta, k1, pretwist)
    d_area = weight * ca.fabs(det)
    c = rotated_stiffness(c_material, multiplier * p[4], [orientation[0], orientation[1]],
                          [orientation[2], orientation[3]])
    c = 0.5 * (c + c.T)
    strain = sz[:, list(CLASSICAL_INDEX)] + ca.mtimes(b_mat, x_e)       # 6 x 4
    stress = ca.mtimes(c, strain) * d_area
    zero = ca.SX(1, nen)
    nd_a = n * d_area
    g_e = ca.horzcat(dof_row(nd_a, zero, zero).T, dof_row(zero, nd_a, zero).T,
                     dof_row(zero, zero, nd_a).T, dof_row(zero, -y3 * nd_a, y2 * nd_a).T)
    g_x = ca.mtimes(g_e.T, x_e)
    psi = ca.mtimes(strain.T, stress) + ca.mtimes(lam.T, g_x) + ca.mtimes(g_x.T, lam)
    rho = ca.vertcat(ca.mtimes(b_mat.T, stress) + ca.mtimes(g_e, lam), g_x)
    dpsi = ca.jacobian(ca.vec(psi), p)
    outputs, names = [psi, dpsi], ["psi", "dpsi"]
    if second:
        outputs += [ca.jacobian(ca.vec(dpsi), p), ca.jacobian(ca.vec(rho), p)]
        names += ["d2psi", "drho"]
    return ca.Function(f"fe_lagrangian_{element_type}",
                       [p, affine, xi, eta, weight, multiplier, orientation, c_material, x_e,
                        lam], [ca.densify(o) for o in outputs],
                       ["p", "affine", "xi", "eta", "weight", "multiplier", "orientation",
                        "c_material", "x_e", "lam"], names)


class ImplicitFEClassical:
    """Classical FE stiffness S_c(p) of a blade box with exact derivatives by the implicit-
    function theorem (numeric solve, no symbolic factorization).

    S_c is the stationary value of the Lagrangian Psi(p, y), y = (X, Lambda) (see
    _lagrangian_function), so with rho_i = d rho / dp_i at fixed y and K the saddle matrix::

        dS_ab/dp_i       = dPsi_ab/dp_i                                  (envelope theorem)
        d2S_ab/dp_i dp_j = d2Psi_ab/dp_i dp_j + rho_i,a . y_j,b + rho_i,b . y_j,a,
        y_j = -K^-1 rho_j                                                (one LU, 4 n_par RHS)

    Every p-derivative at fixed y is an exact CasADi derivative of the Gauss-point
    Lagrangian, mapped over the integration points. Results are cached by p.
    """

    def __init__(self, material: Material, template: BladeMeshTemplate):
        self.material = material
        self.template = template
        mesh = template.symbolic_mesh
        element, xis, etas, weights, keys = gauss_rule(mesh)
        self.n_gp = element.size
        self.gp_element = element
        nen = mesh.elements.shape[1]
        self.nen = nen
        n = mesh.n_nodes
        nodes = mesh.elements[element]                                  # ngp x nen
        rows = np.concatenate([nodes, nodes + n], axis=1)                # ngp x 2nen
        affine = template.node_matrix[rows]                              # ngp x 2nen x (np+1)
        self.affine_in = affine.transpose(1, 0, 2).reshape(2 * nen, -1)
        self.xi, self.eta, self.weight = (v.reshape(1, -1) for v in (xis, etas, weights))
        self.multiplier = np.array([[template.multipliers[r][i] for r, i in keys]])
        orient = np.array([[*mesh.region_tangent[r], *mesh.region_normal[r]] for r, _ in keys])
        self.orientation = orient.T
        self.c_material = material_stiffness(material)
        self.dofs = element_dofs(mesh)[element]                         # ngp x 3nen
        self.functions = {
            order: mapped_function(_lagrangian_function(mesh.element_type, template.n_par,
                                                        template.pretwist, order == 2),
                                   self.n_gp)
            for order in (1, 2)}
        self.n_dofs = mesh.n_dofs
        self._cache = OrderedDict()
        self.cache_size = 64
        self.counts = {"solves": 0, "derivatives": 0}

    def _solve(self, values):
        values = np.asarray(values, dtype=float).ravel()
        key = values.tobytes()
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        k1 = values[6] if self.template.pretwist else 0.0
        integrals = section_integrals(self.material, self.template.numeric_mesh(values), k1)
        stiffness, x, lam, lu = classical_solve(integrals)
        self.counts["solves"] += 1
        state = {"values": values, "S": stiffness, "X": x, "lam": lam, "lu": lu}
        self._cache[key] = state
        if len(self._cache) > self.cache_size:
            self._cache.popitem(last=False)
        return state

    def stiffness(self, values) -> np.ndarray:
        return self._solve(values)["S"]

    def derivatives(self, values, second: bool = True):
        """(S, dS [16 x n_par], d2S [16 n_par x n_par] or None), CasADi vec layout."""
        state = self._solve(values)
        if "dS" in state and (not second or state.get("d2S") is not None):
            return state["S"], state["dS"], state.get("d2S")
        self.counts["derivatives"] += 1
        nd = 3 * self.nen
        x_e = state["X"][self.dofs]                                      # ngp x nd x 4
        x_in = x_e.transpose(1, 0, 2).reshape(nd, -1)
        ngp = self.n_gp
        out = evaluate_dense(self.functions[2 if second else 1],
                             [np.tile(state["values"].reshape(-1, 1), (1, ngp)), self.affine_in,
                              self.xi, self.eta, self.weight, self.multiplier, self.orientation,
                              np.tile(self.c_material, (1, ngp)), x_in,
                              np.tile(state["lam"], (1, ngp))])
        n_par = self.template.n_par
        ngp = self.n_gp
        dpsi = np.asarray(out[1]).reshape(16, ngp, n_par).sum(axis=1)
        state["dS"] = dpsi
        state["d2S"] = None
        if second:
            d2psi = np.asarray(out[2]).reshape(16 * n_par, ngp, n_par).sum(axis=1)
            drho = np.asarray(out[3]).reshape(4, nd + 4, ngp, n_par)    # [col, row, gp, i]
            rho = np.zeros((n_par, self.n_dofs + 4, 4))
            for i in range(n_par):
                block = drho[:, :nd, :, i].transpose(2, 1, 0)            # gp x nd x 4
                np.add.at(rho[i], self.dofs, block)
                rho[i, self.n_dofs:, :] = drho[:, nd:, :, i].sum(axis=2).T
            y = -state["lu"].solve(np.concatenate(rho, axis=1)).reshape(
                self.n_dofs + 4, n_par, 4).transpose(1, 0, 2)          # i x (n+4) x 4
            correction = np.einsum("iva,jvb->ijab", rho, y)
            correction = correction + correction.transpose(0, 1, 3, 2)
            # row index of d2S: i * 16 + (b * 4 + a); column j
            d2 = d2psi + correction.transpose(0, 3, 2, 1).reshape(16 * n_par, n_par)
            state["d2S"] = d2
        return state["S"], state["dS"], state["d2S"]


class _ImplicitCallback(ca.Callback):
    """CasADi Callback around ImplicitFEClassical: order 0 is S(p), order 1 its Jacobian,
    order 2 the Jacobian of the Jacobian (exact second derivatives); inputs of order k are
    p and the nominal outputs of the lower orders, as CasADi's jacobian protocol wants."""

    def __init__(self, name: str, engine: ImplicitFEClassical, order: int = 0):
        ca.Callback.__init__(self)
        self.engine = engine
        self.order = order
        self.n_par = engine.template.n_par
        self._derivative = None
        self.construct(name, {})

    def get_n_in(self):
        return 1 + self.order

    def get_n_out(self):
        return 1 if self.order < 2 else 2

    def get_sparsity_in(self, i):
        shapes = [(self.n_par, 1), (4, 4), (16, self.n_par)]
        return ca.Sparsity.dense(*shapes[i])

    def get_sparsity_out(self, i):
        if self.order == 0:
            return ca.Sparsity.dense(4, 4)
        if self.order == 1:
            return ca.Sparsity.dense(16, self.n_par)
        return (ca.Sparsity.dense(16 * self.n_par, self.n_par) if i == 0
                else ca.Sparsity(16 * self.n_par, 16))

    def eval(self, args):
        values = np.array(args[0]).ravel()
        if self.order == 0:
            return [ca.DM(self.engine.stiffness(values))]
        stiffness, first, second = self.engine.derivatives(values, self.order == 2)
        if self.order == 1:
            return [ca.DM(first)]
        return [ca.DM(second), ca.DM(ca.Sparsity(16 * self.n_par, 16))]

    def has_jacobian(self):
        return self.order < 2

    def get_jacobian(self, name, inames, onames, opts):
        self._derivative = _ImplicitCallback(f"{name}_cb", self.engine, self.order + 1)
        n_in = self.get_n_in()
        symbols = [ca.MX.sym(n, self.get_sparsity_in(i)) for i, n in enumerate(inames[:n_in])]
        outs = [ca.MX.sym(n, self.get_sparsity_out(i)) for i, n in enumerate(inames[n_in:])]
        result = self._derivative(*symbols, *outs)
        result = result if isinstance(result, (list, tuple)) else [result]
        return ca.Function(name, symbols + outs, list(result), inames, onames)


#: Callbacks must outlive the Functions that call them
_KEEP_ALIVE: list = []

FE_METHODS = ("symbolic", "implicit")


def fe_blade_section_function(material: Material, layup="cus", plies_per_wall: int = 1,
                              mesh="crude", element_type: str = "Q9", pretwist: bool = False,
                              method: str = "implicit",
                              name: str = "fe_blade_section") -> ca.Function:
    """The finite-element counterpart of rotornlp.section.blade_section_function.

    Same inputs (BLADE_SECTION_INPUTS, scalars, SI) and outputs (BLADE_SECTION_OUTPUTS):
    ``stiffness`` is the classical FE 4x4 about the reference point (order extension, twist,
    flap, lag); the mass outputs are the closed-form ones of rotornlp.section.mass (exact for
    the box, equal to the mesh integrals). With ``pretwist`` one more input follows box_x2c:
    ``pretwist_rate`` k1 (rad/m, d(built-in twist)/dr of the element; its sign as the twist:
    nose-up positive).

    method:
      ``implicit`` (recommended for optimization) -- a Function around a Callback
          (ImplicitFEClassical): numeric sparse solve per call (cached by input), exact first
          and second derivatives by the implicit-function theorem. Callable with numbers, MX
          and SX: CasADi 3.8 embeds the Callback as a call node in SX graphs and
          differentiates it through its Jacobian protocol, so it drops into the SX NLP of
          rotornlp.nlp unchanged. Measured (12 sections, shared 2-core machine, python -m
          rotornlp.bench fe_section): value / gradient / exact Hessian of a Lagrangian
          0.05-0.07 / 0.08-0.19 / 0.4-1.4 s on 'crude', 0.4 / 1.0 / 4-8 s on 'refined';
          building it takes under a second.
      ``symbolic`` -- an SX Function (the FE assembly and a sparse symbolic LDL^T in one SX
          graph, ~0.3 M instructions on 'crude', ~6 M on 'refined'): exact derivatives of
          every order by CasADi AD, but their graphs are expensive to BUILD (Jacobian of one
          crude section ~3-6 s, Hessian ~10 s per two sections, 17 M instructions). Use it
          for values, cross-checks and small problems.
    """
    from rotornlp.section import (
        BLADE_SECTION_INPUTS,
        BLADE_SECTION_OUTPUTS,
        FixedMass,
        blade_box,
        section_mass,
    )
    from rotornlp.section import mass_matrix as section_mass_matrix

    if method not in FE_METHODS:
        raise ValueError(f"unknown method {method!r} ({', '.join(FE_METHODS)})")
    template = BladeMeshTemplate(layup, plies_per_wall, mesh, element_type, pretwist)
    names = list(BLADE_SECTION_INPUTS) + (["pretwist_rate"] if pretwist else [])
    kind = ca.SX if method == "symbolic" else ca.MX
    sym = {key: kind.sym(key) for key in names}
    params = ca.vertcat(*[sym[k] for k in FE_PARAMETERS[: template.n_par]])
    if method == "symbolic":
        k1 = template.p[6] if pretwist else 0.0
        stiffness_expr = fe_classical_stiffness(material, template.symbolic_mesh, k1)
        stiffness = ca.Function("fe_stiffness", [template.p], [stiffness_expr])(params)
    else:
        engine = ImplicitFEClassical(material, template)
        callback = _ImplicitCallback(f"{name}_stiffness", engine)
        _KEEP_ALIVE.append(callback)
        stiffness = callback(params)
    box = blade_box(sym["width"], sym["height"], sym["t_horizontal"], sym["t_vertical"],
                    sym["ply_angle"], sym["box_x2c"], layup, plies_per_wall)
    fixed = FixedMass(sym["fixed_mass_per_length"], sym["fixed_x2"], sym["fixed_x3"],
                      sym["fixed_i22"], sym["fixed_i33"])
    props = section_mass(material, box, sym["nonstructural_mass"], fixed)
    mm = section_mass_matrix(props["mass_per_length"], props["x2m"], props["x3m"],
                             props["i22"], props["i33"], props["i23"])
    outputs = [stiffness] + [props[k] for k in ("mass_per_length", "x2m", "x3m", "i22", "i33",
                                                 "i23", "i11")] + [mm]
    return ca.Function(name, [sym[k] for k in names], outputs, names,
                       list(BLADE_SECTION_OUTPUTS))

