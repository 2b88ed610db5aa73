"""FE cross-section analysis, stage 1: the element and Gauss-point operators and the section
integrals (rotornlp.section.fe is the entry point and describes the method).

Kinematics (exact linear kinematics of a uniformly pretwisted beam)
-------------------------------------------------------------------
The section frame b(x1) turns about b1 at the pretwist rate k1 (rad/m): b2' = k1 b3,
b3' = -k1 b2. A point of the section at (y2, y3) (= (x2, x3) from the reference point, m)
displaces by U = U_i b_i with::

    U = u(x1) + phi(x1) x y  +  w(x1, y2, y3)          (y = (0, y2, y3), w = warping)

The gradient along the beam in the local Cartesian axes is (metric of the twisted frame)::

    D1 U = dU_i/dx1 b_i + k1 [ (y3 d/dy2 - y2 d/dy3) U + e1 x U ]

and the engineering strains, in the order of Material.compliance_3d (11, 22, 33, 23, 13, 12)::

    eps = [D1U_1, dU2/dy2, dU3/dy3, dU2/dy3 + dU3/dy2, dU1/dy3 + D1U_3, dU1/dy2 + D1U_2]

The rigid part gives eps = S1 Z psi with the beam strains psi = [gamma11, 2gamma12, 2gamma13,
kappa1, kappa2, kappa3] = [u' + k x u + e1 x phi ; phi' + k x phi], Z psi = gamma + kappa x y,
S1 the selection of the D1 rows; the warping w = N(y) a(x1) (quadratic elements, 3 dofs per
node) gives B a + S1 N a' with the in-plane operator B = B_y N + k1 S1 (N_theta + e1~ N),
N_theta = (y3 d/dy2 - y2 d/dy3) N. With the ply's 3-D stiffness Q(y) (orthotropic, rotated to
b by the ply angle and the wall direction), the section integrals are::

    E = ∫ B^T Q B dA,  R = ∫ B^T Q S1Z dA,  A = ∫ (S1Z)^T Q S1Z dA,
    C = ∫ (S1N)^T Q B dA,  L = ∫ (S1N)^T Q S1Z dA,  M = ∫ (S1N)^T Q S1N dA

and the strain energy per unit length is
1/2 [psi^T A psi + 2 a^T R psi + 2 a'^T L psi + a^T E a + 2 a'^T C a + a'^T M a'].

The constraint matrices G = ∫ N^T [e1, e2, e3, (0, -y3, y2)] dA (no mean translation, no mean
in-plane rotation) and D = [G, rotations about b2 and b3] (the six rigid modes) are assembled
from the same quadrature, as are the area moments [∫dA, ∫y2, ∫y3, ∫y2^2, ∫y3^2, ∫y2 y3] (m^2 to
m^4).

Integration: 3 x 3 Gauss points per element and per ply layer inside an element (mesh.py).

The kinematics (strain operators B, S1Z at an integration point) are written once in SX
(``point_operators``) and used by every path: numeric (``section_integrals``: the operators
evaluated by a mapped Function, the products B^T Q B ... batched in numpy, assembled into
SciPy sparse matrices), symbolic (``gauss_point_function``, used by
fe_blade.fe_classical_stiffness) and implicit (the Gauss-point Lagrangian of
fe_blade.ImplicitFEClassical). Units SI throughout.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.sparse as sp

from rotornlp.section.laminate import Material, is_symbolic
from rotornlp.section.mesh import ELEMENT_TYPES, SectionMesh

__all__ = [
    "CLASSICAL_INDEX",
    "SectionIntegrals",
    "material_stiffness",
    "rotated_stiffness",
    "strain_transformation",
    "point_operators",
    "dof_row",
    "gauss_point_function",
    "gauss_rule",
    "element_dofs",
    "layer_stiffness",
    "mapped_function",
    "evaluate_dense",
    "section_integrals",
]

#: psi indices of the classical strains [gamma11, kappa1, kappa2, kappa3]
CLASSICAL_INDEX = (0, 3, 4, 5)

_GAUSS_POINTS = (-np.sqrt(0.6), 0.0, np.sqrt(0.6))
_GAUSS_WEIGHTS = (5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0)


# ---------------------------------------------------------------------------------------------
# material
# ---------------------------------------------------------------------------------------------

def material_stiffness(material: Material) -> np.ndarray:
    """3-D stiffness C = (compliance_3d)^-1 of the ply in its material axes (1 fibre, 2 across
    it in the ply, 3 ply normal); order 11, 22, 33, 23, 13, 12, engineering shear (Pa)."""
    return np.linalg.inv(material.compliance_3d())


_VOIGT = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))


def strain_transformation(axes):
    """T with eps_material = T eps_b (engineering Voigt strains), for the material axes given
    as columns of ``axes`` (axes[k][i] = b-component k of material axis i)."""
    rows = []
    for big_i, (i, j) in enumerate(_VOIGT):
        factor = 1.0 if big_i < 3 else 2.0
        row = []
        for big_j, (k, m) in enumerate(_VOIGT):
            if big_j < 3:
                value = axes[k][i] * axes[k][j]
            else:
                value = 0.5 * (axes[k][i] * axes[m][j] + axes[m][i] * axes[k][j])
            row.append(factor * value)
        rows.append(row)
    return rows


def rotated_stiffness(c_material, angle, tangent, normal):
    """Ply stiffness in the section frame b (6x6, Pa, order 11, 22, 33, 23, 13, 12).

    Material axes in b: fibre a1 = cos(angle) b1 + sin(angle) s, a2 = -sin(angle) b1 +
    cos(angle) s, a3 = n (s = tangent, n = normal = b1 x s; right-handed). Then
    C_b = T^T C T with eps_material = T eps_b. ``angle`` may be an SX/MX symbol."""
    c, s = ca.cos(angle), ca.sin(angle)
    symbolic = is_symbolic(angle, *tangent, *normal)
    t2, t3, n2, n3 = (v if symbolic else float(v) for v in (*tangent, *normal))
    axes = [[c, -s, 0.0], [s * t2, c * t2, n2], [s * t3, c * t3, n3]]
    t = strain_transformation(axes)
    if symbolic:
        tm = ca.vertcat(*[ca.horzcat(*row) for row in t])
        c_mat = c_material if is_symbolic(c_material) else ca.DM(c_material)
        return ca.mtimes([tm.T, c_mat, tm])
    tm = np.array([[float(v) for v in row] for row in t])
    return tm.T @ np.asarray(c_material) @ tm


# ---------------------------------------------------------------------------------------------
# shape functions and the Gauss-point integrand (one SX Function)
# ---------------------------------------------------------------------------------------------

def _shape_functions(element_type, xi, eta):
    """N, dN/dxi, dN/deta at (xi, eta) as lists (one entry per element node)."""
    nodes = ELEMENT_TYPES[element_type]
    n, dxi, deta = [], [], []
    if element_type == "Q9":
        def lag(s, node):
            if node == -1:
                return 0.5 * s * (s - 1.0), s - 0.5
            if node == 0:
                return 1.0 - s * s, -2.0 * s
            return 0.5 * s * (s + 1.0), s + 0.5
        for a, b in nodes:
            la, dla = lag(xi, a)
            lb, dlb = lag(eta, b)
            n.append(la * lb)
            dxi.append(dla * lb)
            deta.append(la * dlb)
    else:  # Q8 serendipity
        for a, b in nodes:
            if a != 0 and b != 0:
                n.append(0.25 * (1 + a * xi) * (1 + b * eta) * (a * xi + b * eta - 1))
                dxi.append(0.25 * a * (1 + b * eta) * (2 * a * xi + b * eta))
                deta.append(0.25 * b * (1 + a * xi) * (a * xi + 2 * b * eta))
            elif a == 0:
                n.append(0.5 * (1 - xi * xi) * (1 + b * eta))
                dxi.append(-xi * (1 + b * eta))
                deta.append(0.5 * b * (1 - xi * xi))
            else:
                n.append(0.5 * (1 + a * xi) * (1 - eta * eta))
                dxi.append(0.5 * a * (1 - eta * eta))
                deta.append(-eta * (1 + a * xi))
    return n, dxi, deta


def dof_row(c1, c2, c3):
    """1 x 3nen row acting on (w1, w2, w3) of every node with per-node coefficients."""
    nen = c1.shape[1]
    return ca.reshape(ca.vertcat(c1, c2, c3), 1, 3 * nen)


def point_operators(element_type, xy, xi, eta, k1, pretwist: bool):
    """At (xi, eta) of an element with node coordinates xy (2 x nen): the warping strain
    operator B (6 x 3nen, module docstring, with the k1 terms when ``pretwist``), S1 Z (6x6),
    N (1 x nen), y2, y3 and det J."""
    nen = len(ELEMENT_TYPES[element_type])
    n, dxi, deta = _shape_functions(element_type, xi, eta)
    n = ca.vertcat(*n).T          # 1 x nen
    dxi = ca.vertcat(*dxi).T
    deta = ca.vertcat(*deta).T
    x2, x3 = xy[0, :], xy[1, :]
    j11, j12 = ca.dot(dxi, x2), ca.dot(dxi, x3)
    j21, j22 = ca.dot(deta, x2), ca.dot(deta, x3)
    det = j11 * j22 - j12 * j21
    d2 = (j22 * dxi - j12 * deta) / det     # dN/dy2
    d3 = (-j21 * dxi + j11 * deta) / det    # dN/dy3
    y2, y3 = ca.dot(n, x2), ca.dot(n, x3)
    zero = ca.SX(1, nen)
    rows = [None] * 6
    rows[0] = dof_row(zero, zero, zero)
    rows[1] = dof_row(zero, d2, zero)
    rows[2] = dof_row(zero, zero, d3)
    rows[3] = dof_row(zero, d3, d2)
    rows[4] = dof_row(d3, zero, zero)
    rows[5] = dof_row(d2, zero, zero)
    if pretwist:
        n_theta = y3 * d2 - y2 * d3
        rows[0] = rows[0] + k1 * dof_row(n_theta, zero, zero)
        rows[5] = rows[5] + k1 * dof_row(zero, n_theta, -n)
        rows[4] = rows[4] + k1 * dof_row(zero, n, n_theta)
    b_mat = ca.vertcat(*rows)                                 # 6 x 3nen
    sz = ca.SX(6, 6)
    sz[0, 0], sz[0, 4], sz[0, 5] = 1.0, y3, -y2
    sz[4, 2], sz[4, 3] = 1.0, y2
    sz[5, 1], sz[5, 3] = 1.0, -y3
    return b_mat, sz, n, y2, y3, det


@functools.cache
def gauss_point_function(element_type: str, pretwist: bool = False,
                         timoshenko: bool = False) -> ca.Function:
    """SX Function of one integration point (module docstring for the matrices).

    Inputs: xy (2 x nen, node coordinates, m), xi, eta (natural coordinates), weight (Gauss
    weight x layer scaling), c (6x6 ply stiffness in b, Pa), k1 (pretwist rate, rad/m; only
    used when ``pretwist``). Outputs (contributions weight x |det J| x integrand): E
    (3nen x 3nen), R (3nen x 6), A (6 x 6), geometry [dA, y2 dA, y3 dA, y2^2 dA, y3^2 dA,
    y2 y3 dA], moments (nen x 3: N dA, N y2 dA, N y3 dA) and, with ``timoshenko``, C, L, M.
    Warping dofs are node-major: [w1, w2, w3] of node 1, node 2, ...
    """
    nen = len(ELEMENT_TYPES[element_type])
    nd = 3 * nen
    xy = ca.SX.sym("xy", 2, nen)
    xi, eta, weight, k1 = (ca.SX.sym(name) for name in ("xi", "eta", "weight", "k1"))
    c = ca.SX.sym("c", 6, 6)
    b_mat, sz, n, y2, y3, det = point_operators(element_type, xy, xi, eta, k1, pretwist)
    d_area = weight * ca.fabs(det)
    zero = ca.SX(1, nen)
    csym = 0.5 * (c + c.T)
    cb = ca.mtimes(csym, b_mat)
    csz = ca.mtimes(csym, sz)
    e_mat = ca.mtimes(b_mat.T, cb) * d_area
    e_mat = ca.triu(e_mat) + ca.triu(e_mat, False).T
    outputs = [e_mat, ca.mtimes(b_mat.T, csz) * d_area, ca.mtimes(sz.T, csz) * d_area]
    names = ["E", "R", "A"]
    outputs.append(ca.vertcat(d_area, y2 * d_area, y3 * d_area, y2 * y2 * d_area,
                              y3 * y3 * d_area, y2 * y3 * d_area))
    outputs.append(ca.horzcat(n.T, (y2 * n).T, (y3 * n).T) * d_area)
    names += ["geometry", "moments"]
    if timoshenko:
        s_mat = ca.vertcat(dof_row(n, zero, zero), ca.SX(3, nd), dof_row(zero, zero, n),
                           dof_row(zero, n, zero))
        cs = ca.mtimes(csym, s_mat)
        outputs += [ca.mtimes(cs.T, b_mat) * d_area, ca.mtimes(cs.T, sz) * d_area,
                    ca.mtimes(s_mat.T, cs) * d_area]
        names += ["C", "L", "M"]
    return ca.Function(f"fe_gauss_point_{element_type}", [xy, xi, eta, weight, c, k1],
                       [ca.densify(o) for o in outputs],
                       ["xy", "xi", "eta", "weight", "c", "k1"], names)


@functools.cache
def _operator_function(element_type: str, pretwist: bool) -> ca.Function:
    """The point operators of point_operators as a Function (numeric path): B (6 x 3nen),
    S1Z (6 x 6), N (1 x nen), y2, y3, |det J|; the products B^T Q B etc. are then formed with
    numpy over all integration points at once."""
    nen = len(ELEMENT_TYPES[element_type])
    xy = ca.SX.sym("xy", 2, nen)
    xi, eta, k1 = ca.SX.sym("xi"), ca.SX.sym("eta"), ca.SX.sym("k1")
    b_mat, sz, n, y2, y3, det = point_operators(element_type, xy, xi, eta, k1, pretwist)
    return ca.Function(f"fe_operators_{element_type}", [xy, xi, eta, k1],
                       [ca.densify(v) for v in (b_mat, sz, n, y2, y3, ca.fabs(det))])


@functools.cache
def mapped_function(function: ca.Function, n: int) -> ca.Function:
    return function.map(n)


def evaluate_dense(function: ca.Function, inputs) -> list:
    """Evaluate a Function on dense numpy inputs through CasADi memory buffers (no DM
    conversion); every output must be dense. Returns arrays shaped like the outputs."""
    buffer, trigger = function.buffer()
    keep = []
    for i, value in enumerate(inputs):
        shape = function.size_in(i)
        array = np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=float), shape)
                                     .ravel(order="F"))
        keep.append(array)
        buffer.set_arg(i, memoryview(array))
    outputs = []
    for j in range(function.n_out()):
        if function.sparsity_out(j).nnz() != function.numel_out(j):
            raise ValueError("outputs must be dense")
        array = np.zeros(function.numel_out(j))
        outputs.append(array)
        buffer.set_res(j, memoryview(array))
    trigger()
    return [o.reshape(function.size_out(j), order="F") for j, o in enumerate(outputs)]


# ---------------------------------------------------------------------------------------------
# section integrals
# ---------------------------------------------------------------------------------------------

def gauss_rule(mesh: SectionMesh):
    """Per integration point: element, xi, eta, weight, (region, angle index)."""
    element, xis, etas, weights, layer_key = [], [], [], [], []
    for e in range(mesh.n_elements):
        region = int(mesh.element_region[e])
        for eta0, eta1, angle_index in mesh.layers[e]:
            half = 0.5 * (eta1 - eta0)
            for gi, wi in zip(_GAUSS_POINTS, _GAUSS_WEIGHTS, strict=True):
                for gj, wj in zip(_GAUSS_POINTS, _GAUSS_WEIGHTS, strict=True):
                    element.append(e)
                    xis.append(gi)
                    etas.append(eta0 + half * (gj + 1.0))
                    weights.append(wi * wj * half)
                    layer_key.append((region, angle_index))
    return (np.array(element), np.array(xis), np.array(etas), np.array(weights), layer_key)


def element_dofs(mesh: SectionMesh) -> np.ndarray:
    conn = mesh.elements
    return np.stack([3 * conn, 3 * conn + 1, 3 * conn + 2], axis=2).reshape(conn.shape[0], -1)


@dataclass
class SectionIntegrals:
    """Assembled section matrices (numeric: scipy/numpy; symbolic: CasADi SX)."""

    E: object
    R: object
    A: object
    G: object            # ndof x 4: VABS constraints (translations, in-plane rotation)
    D: object            # ndof x 6: rigid modes (translations, rotations) for Timoshenko
    geometry: object     # [area, ∫y2, ∫y3, ∫y2^2, ∫y3^2, ∫y2 y3] (m^2 ... m^4)
    C: object = None
    L: object = None
    M: object = None
    n_dofs: int = 0
    timing: dict = field(default_factory=dict)


def _constraint_matrices(moments_nodes):
    """G (ndof x 4) and D (ndof x 6) from per-node ∫N, ∫N y2, ∫N y3 (n_nodes x 3 array)."""
    n_nodes = moments_nodes.shape[0]
    g = np.zeros((3 * n_nodes, 4))
    d = np.zeros((3 * n_nodes, 6))
    m0, m2, m3 = moments_nodes[:, 0], moments_nodes[:, 1], moments_nodes[:, 2]
    idx = np.arange(n_nodes)
    g[3 * idx, 0] = m0
    g[3 * idx + 1, 1] = m0
    g[3 * idx + 2, 2] = m0
    g[3 * idx + 1, 3] = -m3
    g[3 * idx + 2, 3] = m2
    d[:, :4] = g
    d[3 * idx, 4] = m3      # rotation about b2: w1 = y3
    d[3 * idx, 5] = -m2     # rotation about b3: w1 = -y2
    return g, d


def layer_stiffness(mesh: SectionMesh, c_material, keys):
    cache = {}
    for key in keys:
        if key not in cache:
            region, index = key
            cache[key] = rotated_stiffness(c_material, mesh.region_angles[region][index],
                                           mesh.region_tangent[region],
                                           mesh.region_normal[region])
    return cache


def section_integrals(material: Material, mesh: SectionMesh, pretwist_rate: float = 0.0,
                      timoshenko: bool = False) -> SectionIntegrals:
    """Numeric E, R, A (and C, L, M), G, D and the area moments of a numeric mesh."""
    if mesh.symbolic:
        raise TypeError("section_integrals needs a numeric mesh (use fe_classical_stiffness "
                        "for symbolic geometry or ply angles)")
    t0 = time.perf_counter()
    pretwist = float(pretwist_rate) != 0.0
    function = _operator_function(mesh.element_type, pretwist)
    element, xis, etas, weights, keys = gauss_rule(mesh)
    ngp = element.size
    c_material = material_stiffness(material)
    stiffness = layer_stiffness(mesh, c_material, set(keys))
    coords = mesh.numeric_coordinates()
    nen = mesh.elements.shape[1]
    nd = 3 * nen
    xy = coords[mesh.elements[element]]                       # ngp x nen x 2
    xy_in = xy.transpose(2, 0, 1).reshape(2, ngp * nen)
    b_all, sz_all, n_all, y2, y3, det = evaluate_dense(
        mapped_function(function, ngp), [xy_in, xis.reshape(1, -1), etas.reshape(1, -1),
                                         np.full((1, ngp), float(pretwist_rate))])
    b_all = b_all.reshape(6, ngp, nd).transpose(1, 0, 2)      # ngp x 6 x nd
    sz_all = sz_all.reshape(6, ngp, 6).transpose(1, 0, 2)     # ngp x 6 x 6
    n_all = n_all.reshape(ngp, nen)
    y2, y3 = y2.ravel(), y3.ravel()
    d_area = weights * det.ravel()
    unique = sorted(set(keys))
    layer_index = np.array([unique.index(k) for k in keys])
    q_all = np.stack([0.5 * (stiffness[k] + stiffness[k].T) for k in unique])[layer_index]
    q_all = q_all * d_area[:, None, None]                      # Q dA per point
    qb = np.matmul(q_all, b_all)                               # ngp x 6 x nd
    qsz = np.matmul(q_all, sz_all)
    b_t = b_all.transpose(0, 2, 1)
    per_point = {"E": np.matmul(b_t, qb), "R": np.matmul(b_t, qsz),
                 "A": np.matmul(sz_all.transpose(0, 2, 1), qsz)}
    if timoshenko:
        s_all = np.zeros((ngp, 6, nd))
        s_all[:, 0, 0::3] = n_all
        s_all[:, 4, 2::3] = n_all
        s_all[:, 5, 1::3] = n_all
        s_t = s_all.transpose(0, 2, 1)
        per_point["C"] = np.matmul(s_t, qb)
        per_point["L"] = np.matmul(s_t, qsz)
        per_point["M"] = np.matmul(s_t, np.matmul(q_all, s_all))
    t1 = time.perf_counter()

    starts = np.flatnonzero(np.r_[True, element[1:] != element[:-1]])
    owner = element[starts]
    dofs = element_dofs(mesh)[owner]
    ndof = mesh.n_dofs

    def assemble_square(matrices):
        per_element = np.add.reduceat(matrices, starts, axis=0)
        rows = np.repeat(dofs, nd, axis=1).ravel()
        cols = np.tile(dofs, (1, nd)).ravel()
        return sp.csr_matrix((per_element.ravel(), (rows, cols)), shape=(ndof, ndof))

    def assemble_rect(matrices):
        per_element = np.add.reduceat(matrices, starts, axis=0)
        result = np.zeros((ndof, 6))
        np.add.at(result, dofs, per_element)
        return result

    e_mat = assemble_square(per_point["E"])
    e_mat = 0.5 * (e_mat + e_mat.T)
    r_mat = assemble_rect(per_point["R"])
    a_mat = per_point["A"].sum(axis=0)
    geometry = np.array([d_area.sum(), (y2 * d_area).sum(), (y3 * d_area).sum(),
                         (y2 * y2 * d_area).sum(), (y3 * y3 * d_area).sum(),
                         (y2 * y3 * d_area).sum()])
    moments = np.stack([n_all, y2[:, None] * n_all, y3[:, None] * n_all], axis=2)
    moments = moments * d_area[:, None, None]                 # ngp x nen x 3
    moments_nodes = np.zeros((mesh.n_nodes, 3))
    np.add.at(moments_nodes, mesh.elements[element], moments)
    g_mat, d_mat = _constraint_matrices(moments_nodes)
    result = SectionIntegrals(e_mat.tocsr(), r_mat, 0.5 * (a_mat + a_mat.T), g_mat, d_mat,
                              geometry, n_dofs=ndof)
    if timoshenko:
        result.C = assemble_square(per_point["C"])
        result.L = assemble_rect(per_point["L"])
        result.M = assemble_square(per_point["M"])
    result.timing = {"integrand_s": t1 - t0, "assembly_s": time.perf_counter() - t1,
                     "gauss_points": int(ngp)}
    return result

