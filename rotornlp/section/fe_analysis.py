"""FE cross-section analysis, stage 2: the classical and Timoshenko solves of the assembled
section integrals (fe_assembly), the section result and the stress recovery
(rotornlp.section.fe is the entry point and describes the method).

Classical (Euler-Bernoulli) model, with or without pretwist
-----------------------------------------------------------
The zeroth-order variational-asymptotic model: a' terms dropped, transverse shear strains
zero, psi_c = [gamma11, kappa1, kappa2, kappa3] (project order: extension, twist, flap,
lag), the warping minimizing the energy under the four VABS constraints (no mean
translation, no mean in-plane rotation: G^T a = 0 with G = ∫ N^T [e1, e2, e3, (0, -y3, y2)]
dA)::

    [E  G] [X]   [-R_c]
    [G' 0] [L] = [  0 ],    S_c = A_cc + R_c^T X     (4x4, N, N m, N m^2)

With k1 = 0 the four constraints only fix the rigid modes of the warping (the kernel of E),
so any gauge gives the same S_c. With k1 != 0 the pretwist enters E and R exactly (no
expansion in k1 h): for a homogeneous isotropic section it reproduces, to first order in k1,
the extension-twist coupling S14 = E k1 (I_p - J) (J the Saint-Venant torsion constant), and
for a thin strip S14 = E k1 b^3 t/12 and S44 = G b t^3/3 + E k1^2 b^5 t/80 (Rosen 1980;
Hodges 1980) -- see tests/test_section_fe_pretwist.py. That is the pretwist correction of
Cesnik, Hodges & Sutyrin (1996), switchable by k1 = 0.

Timoshenko 6x6 (straight beams, k1 = 0)
---------------------------------------
Giavotto's central solution for end loads theta = [F; M] (theta' = T^T theta, T = [[0, e1~],
[0, 0]], i.e. F' = 0, M' + e1 x F = 0): a = X theta, psi = Y theta, solved in two steps
(loads F1, M1, M2, M3 first, then the shear forces F2, F3 whose right-hand side uses the
bending solution, X' = X T^T) under the six rigid-mode constraints D^T a = 0::

    [E   R  D] [X]   [(C - C^T) X' + L Y']
    [R^T A  0] [Y] = [  I - L^T X'         ]
    [D^T 0  0] [L]   [  0                  ]

The compliance is the energy per unit length, U = 1/2 theta^T F theta with
F = Y^T A Y + X^T E X + X'^T M X' + 2 sym(X^T R Y + X'^T L Y + X'^T C X), and the Timoshenko
stiffness is F^-1 (order [gamma11, 2gamma12, 2gamma13, kappa1, kappa2, kappa3]; N, N m,
N m^2). The shear centre is where a shear force does not twist the section (kappa1 = 0):
x2_sc = -F[3, 2] / F[3, 3], x3_sc = F[3, 1] / F[3, 3]; the tension centre is that of the
classical 4x4 (thinwall.tension_center).

Mass: mu = rho ∫ dA, first and second moments by the same quadrature (exact on these
straight-sided elements), mass matrix as rotornlp.section.mass.mass_matrix (paper eq. 3).

Numeric path: SciPy sparse LU of the saddle-point systems, the constraints column-scaled to
the size of E. Units SI throughout.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rotornlp.section.fe_assembly import (
    CLASSICAL_INDEX,
    SectionIntegrals,
    element_dofs,
    evaluate_dense,
    gauss_rule,
    mapped_function,
    material_stiffness,
    point_operators,
    section_integrals,
    strain_transformation,
)
from rotornlp.section.laminate import Material
from rotornlp.section.mass import mass_matrix
from rotornlp.section.mesh import ELEMENT_TYPES, SectionMesh, mesh_section
from rotornlp.section.thinwall import tension_center

__all__ = [
    "FESectionResult",
    "classical_solve",
    "classical_from_integrals",
    "timoshenko_from_integrals",
    "shear_center",
    "fe_section_analysis",
    "fe_ply_stresses",
]


def classical_solve(integrals: SectionIntegrals):
    """S_c, the warping X (ndof x 4), the multipliers (4 x 4) and the LU of the saddle matrix."""
    e_mat = integrals.E
    g_mat = integrals.G * _constraint_scale(integrals, 4)
    r_c = integrals.R[:, CLASSICAL_INDEX]
    k = sp.bmat([[e_mat, sp.csr_matrix(g_mat)], [sp.csr_matrix(g_mat.T), None]], format="csc")
    rhs = np.vstack([-r_c, np.zeros((g_mat.shape[1], 4))])
    lu = spla.splu(k, permc_spec="MMD_AT_PLUS_A")
    solution = lu.solve(rhs)
    x = solution[: integrals.n_dofs]
    a_c = integrals.A[np.ix_(CLASSICAL_INDEX, CLASSICAL_INDEX)]
    stiffness = a_c + r_c.T @ x
    # multipliers of the unscaled constraints G^T X = 0
    scale = _constraint_scale(integrals, 4)
    lam = solution[integrals.n_dofs:] * scale[:, None]
    return 0.5 * (stiffness + stiffness.T), x, lam, _ScaledSolver(lu, integrals.n_dofs, scale)


class _ScaledSolver:
    """Solves with the UNSCALED saddle matrix K = [[E, G], [G', 0]] from the LU of the
    column-scaled one K_s = P K P, P = diag(I, scale): K^-1 = P K_s^-1 P."""

    def __init__(self, lu, n_dofs: int, scale):
        self.lu, self.n_dofs = lu, n_dofs
        self.p = np.r_[np.ones(n_dofs), scale]

    def solve(self, rhs):
        rhs = np.asarray(rhs, dtype=float)
        scale = self.p if rhs.ndim == 1 else self.p[:, None]
        return self.lu.solve(rhs * scale) * scale


def _constraint_scale(integrals: SectionIntegrals, n: int) -> np.ndarray:
    """Column scaling of the constraint matrices (G or D) that brings them to the size of E:
    translations by mean(diag E)/area, rotations also by the polar radius of gyration. It
    changes the multipliers only, not the warping, and makes the saddle-point LU accurate
    (condition number ~1e20 unscaled)."""
    area, _, _, i33, i22, _ = integrals.geometry
    radius = np.sqrt((i22 + i33) / area)
    factor = float(np.mean(np.abs(integrals.E.diagonal()))) / area
    scale = np.full(n, factor)
    scale[3:] *= 1.0 / radius
    return scale


def classical_from_integrals(integrals: SectionIntegrals):
    """Classical 4x4 (order extension, twist, flap, lag) and the warping X (ndof x 4) from
    the saddle-point system of the module docstring (SciPy sparse LU)."""
    stiffness, x, _, _ = classical_solve(integrals)
    return stiffness, x


def timoshenko_from_integrals(integrals: SectionIntegrals):
    """Timoshenko compliance F (6x6, energy form) and stiffness F^-1 (module docstring)."""
    if integrals.C is None:
        raise ValueError("section_integrals(..., timoshenko=True) is needed")
    e_mat, r_mat, a_mat = integrals.E, integrals.R, integrals.A
    d_mat = integrals.D * _constraint_scale(integrals, 6)
    c_mat, l_mat, m_mat = integrals.C, integrals.L, integrals.M
    ndof = integrals.n_dofs
    k = sp.bmat([[e_mat, sp.csr_matrix(r_mat), sp.csr_matrix(d_mat)],
                 [sp.csr_matrix(r_mat.T), sp.csr_matrix(a_mat), None],
                 [sp.csr_matrix(d_mat.T), None, None]], format="csc")
    lu = spla.splu(k, permc_spec="MMD_AT_PLUS_A")
    size = ndof + 12
    x = np.zeros((ndof, 6))
    y = np.zeros((6, 6))
    # step 1: F1, M1, M2, M3 (theta' = 0)
    first = [0, 3, 4, 5]
    rhs = np.zeros((size, 4))
    for col, j in enumerate(first):
        rhs[ndof + j, col] = 1.0
    sol = lu.solve(rhs)
    x[:, first] = sol[:ndof]
    y[:, first] = sol[ndof: ndof + 6]
    # X' = X T^T: columns F2 <- -M3, F3 <- M2 (e1~ of M' + e1 x F = 0)
    x_prime = np.zeros((ndof, 6))
    y_prime = np.zeros((6, 6))
    x_prime[:, 1], x_prime[:, 2] = -x[:, 5], x[:, 4]
    y_prime[:, 1], y_prime[:, 2] = -y[:, 5], y[:, 4]
    skew = c_mat - c_mat.T
    rhs = np.zeros((size, 2))
    for col, j in enumerate((1, 2)):
        rhs[:ndof, col] = skew @ x_prime[:, j] + l_mat @ y_prime[:, j]
        rhs[ndof: ndof + 6, col] = -(l_mat.T @ x_prime[:, j])
        rhs[ndof + j, col] += 1.0
    sol = lu.solve(rhs)
    x[:, [1, 2]] = sol[:ndof]
    y[:, [1, 2]] = sol[ndof: ndof + 6]
    cross = x.T @ (r_mat @ y) + x_prime.T @ (l_mat @ y) + x_prime.T @ (c_mat @ x)
    compliance = (y.T @ a_mat @ y + x.T @ (e_mat @ x) + x_prime.T @ (m_mat @ x_prime)
                  + cross + cross.T)
    compliance = 0.5 * (compliance + compliance.T)
    stiffness = np.linalg.inv(compliance)
    return compliance, 0.5 * (stiffness + stiffness.T)


def shear_center(compliance) -> tuple[float, float]:
    """(x2, x3) where a transverse shear force produces no twist (kappa1 = 0), from the
    Timoshenko compliance about the reference point (m)::

        x2_sc = -F[3, 2] / F[3, 3],   x3_sc = F[3, 1] / F[3, 3]
    """
    f = np.asarray(compliance)
    return float(-f[3, 2] / f[3, 3]), float(f[3, 1] / f[3, 3])


@dataclass
class FESectionResult:
    """Numeric FE section properties (SI): see fe_section_analysis."""

    classical: np.ndarray            # 4x4 [extension, twist, flap, lag] about the reference
    timoshenko: np.ndarray | None    # 6x6 [gamma11, 2g12, 2g13, kappa1, kappa2, kappa3]
    compliance: np.ndarray | None    # inverse of timoshenko
    shear_center: tuple | None
    tension_center: tuple
    mass_per_length: float
    mass_centroid: tuple
    i22: float
    i33: float
    i23: float
    mass_matrix: np.ndarray
    area: float
    pretwist_rate: float
    mesh: SectionMesh
    timing: dict
    warping: np.ndarray | None = None   # ndof x 4: warping per unit classical strain

    def summary(self) -> dict:
        out = {
            "model": "fe",
            "element_type": self.mesh.element_type,
            "mesh": [self.mesh.n_along, self.mesh.n_through],
            "elements": self.mesh.n_elements,
            "nodes": self.mesh.n_nodes,
            "dofs": self.mesh.n_dofs,
            "pretwist_rate": self.pretwist_rate,
            "stiffness_order": ["extension", "twist", "flap", "lag"],
            "stiffness_4x4": self.classical.tolist(),
            "EA": float(self.classical[0, 0]),
            "GJ": float(self.classical[1, 1]),
            "EI_flap": float(self.classical[2, 2]),
            "EI_lag": float(self.classical[3, 3]),
            "S_ext_twist": float(self.classical[0, 1]),
            "beta_14": float(self.classical[0, 1] / np.sqrt(self.classical[0, 0]
                                                            * self.classical[1, 1])),
            "S_flap_twist": float(self.classical[1, 2]),
            "S_lag_twist": float(self.classical[1, 3]),
            "S_ext_flap": float(self.classical[0, 2]),
            "S_ext_lag": float(self.classical[0, 3]),
            "S_flap_lag": float(self.classical[2, 3]),
            "tension_center": [float(v) for v in self.tension_center],
            "area": float(self.area),
            "mass_per_length": float(self.mass_per_length),
            "mass_centroid": [float(v) for v in self.mass_centroid],
            "i22": float(self.i22), "i33": float(self.i33), "i23": float(self.i23),
            "i11": float(self.i22 + self.i33),
            "timing_s": {k: float(v) for k, v in self.timing.items()},
        }
        if self.timoshenko is not None:
            out["timoshenko_order"] = ["gamma11", "2gamma12", "2gamma13", "kappa1", "kappa2",
                                       "kappa3"]
            out["timoshenko_6x6"] = self.timoshenko.tolist()
            out["shear_center"] = [float(v) for v in self.shear_center]
        return out


def fe_section_analysis(material: Material, section, mesh="refined",
                        element_type: str = "Q9", pretwist_rate: float = 0.0,
                        timoshenko: bool | None = None) -> FESectionResult:
    """Numeric FE analysis of a section: a thinwall.Box, a mesh.PolygonSection or a ready
    SectionMesh (then ``mesh``/``element_type`` are ignored).

    mesh: 'crude' (2 x 1 elements per wall), 'refined' (4 x 6) or (n_along, n_through).
    pretwist_rate: k1 (rad/m) of the blade at this section (0: no pretwist correction).
    timoshenko: compute the 6x6 (default: when k1 = 0; not available with pretwist).
    Returns FESectionResult: classical 4x4 and Timoshenko 6x6 about the reference point,
    shear and tension centres (m), mass per length (kg/m), centroid (m), i22 = ∫rho x3^2,
    i33 = ∫rho x2^2, i23 = ∫rho x2 x3 (kg m), the 6x6 mass matrix, area (m^2), timings (s).
    """
    t0 = time.perf_counter()
    if isinstance(section, SectionMesh):
        the_mesh = section
    else:
        the_mesh = mesh_section(section, mesh, element_type)
    if timoshenko is None:
        timoshenko = float(pretwist_rate) == 0.0
    if timoshenko and float(pretwist_rate) != 0.0:
        raise ValueError("the Timoshenko 6x6 is implemented for straight beams (pretwist 0)")
    t1 = time.perf_counter()
    integrals = section_integrals(material, the_mesh, pretwist_rate, timoshenko)
    t2 = time.perf_counter()
    classical, warping = classical_from_integrals(integrals)
    compliance = stiffness6 = centre = None
    if timoshenko:
        compliance, stiffness6 = timoshenko_from_integrals(integrals)
        centre = shear_center(compliance)
    t3 = time.perf_counter()
    g = integrals.geometry
    rho = material.density
    mu = rho * g[0]
    x2m, x3m = g[1] / g[0], g[2] / g[0]
    i22, i33, i23 = rho * g[4], rho * g[3], rho * g[5]
    timing = {"mesh_s": t1 - t0, "integrals_s": t2 - t1, "solve_s": t3 - t2,
              "total_s": t3 - t0, **integrals.timing}
    return FESectionResult(classical, stiffness6, compliance, centre,
                           tuple(float(v) for v in tension_center(classical)), float(mu),
                           (float(x2m), float(x3m)), float(i22), float(i33), float(i23),
                           mass_matrix(mu, x2m, x3m, i22, i33, i23), float(g[0]),
                           float(pretwist_rate), the_mesh, timing, warping)


@functools.cache
def _strain_function(element_type: str, pretwist: bool) -> ca.Function:
    """3-D strain (order 11, 22, 33, 23, 13, 12) at (xi, eta) of an element for the classical
    beam strains psi_c and the element's warping a_e (3nen x 1)."""
    nen = len(ELEMENT_TYPES[element_type])
    xy = ca.SX.sym("xy", 2, nen)
    xi, eta, k1 = ca.SX.sym("xi"), ca.SX.sym("eta"), ca.SX.sym("k1")
    a_e = ca.SX.sym("a_e", 3 * nen)
    psi = ca.SX.sym("psi", 4)
    b_mat, sz, _, y2, y3, _ = point_operators(element_type, xy, xi, eta, k1, pretwist)
    strain = ca.mtimes(sz[:, list(CLASSICAL_INDEX)], psi) + ca.mtimes(b_mat, a_e)
    return ca.Function("fe_strain", [xy, xi, eta, k1, a_e, psi],
                       [ca.densify(strain), ca.vertcat(y2, y3)])


def fe_ply_stresses(material: Material, result: FESectionResult, beam_strains) -> dict:
    """Stress recovery on the FE section for classical beam strains [gamma11, kappa1, kappa2,
    kappa3] (1, 1/m): warping a = X psi_c, strain eps = S1Z psi + B a at every integration
    point, ply strains eps_m = T eps in the material axes (rotated_stiffness), stresses
    sigma_m = C eps_m (Pa, order 11, 22, 33, 23, 13, 12) and the plane-stress Tsai-Wu index
    of (sigma11, sigma22, sigma12) (strength.tsai_wu_index; needs the strengths).

    At the inner corners of a sharp-cornered box the elastic solution is singular (re-entrant
    corner): the corner elements carry a stress concentration that the thin-walled recovery
    does not see, and its value depends on the corner geometry (no fillet here). Hence also
    ``tsai_wu_max_outside_corners``: the maximum over elements that are not the first or
    last along their wall (graded meshes: the corner elements are one wall thickness long).

    Returns {'points': (n, 2) positions (m), 'region', 'element', 'corner' (bool per point),
    'stress' (n, 6), 'tsai_wu' (n,) or None, 'tsai_wu_max', 'location' {wall, element, x2,
    x3}, 'tsai_wu_max_outside_corners', 'location_outside_corners'}."""
    from rotornlp.section.strength import tsai_wu_index

    mesh = result.mesh
    psi = np.asarray(beam_strains, dtype=float).reshape(4)
    element, xis, etas, _, keys = gauss_rule(mesh)
    ngp = element.size
    nen = mesh.elements.shape[1]
    coords = mesh.numeric_coordinates()
    xy_in = coords[mesh.elements[element]].transpose(2, 0, 1).reshape(2, ngp * nen)
    warping = result.warping @ psi
    a_in = warping[element_dofs(mesh)[element]].T
    function = mapped_function(_strain_function(mesh.element_type, result.pretwist_rate != 0.0),
                               ngp)
    strain, position = evaluate_dense(function, [xy_in, xis.reshape(1, -1),
                                                 etas.reshape(1, -1),
                                                 np.full((1, ngp), result.pretwist_rate), a_in,
                                                 np.tile(psi.reshape(4, 1), (1, ngp))])
    c_material = material_stiffness(material)
    stresses = np.zeros((ngp, 6))
    transforms = {}
    for g, key in enumerate(keys):
        if key not in transforms:
            region, index = key
            angle = mesh.region_angles[region][index]
            c, s_ = np.cos(angle), np.sin(angle)
            (t2, t3), (n2, n3) = mesh.region_tangent[region], mesh.region_normal[region]
            axes = [[c, -s_, 0.0], [s_ * t2, c * t2, n2], [s_ * t3, c * t3, n3]]
            transforms[key] = np.array(strain_transformation(axes), dtype=float)
        stresses[g] = c_material @ (transforms[key] @ strain[:, g])
    along = mesh.info.get("element_along")
    corner = (np.zeros(ngp, dtype=bool) if along is None or mesh.n_along < 3
              else np.isin(along[element], (0, mesh.n_along - 1)))
    out = {"points": position.T, "region": mesh.element_region[element], "element": element,
           "corner": corner, "stress": stresses, "tsai_wu": None, "tsai_wu_max": None,
           "location": None, "tsai_wu_max_outside_corners": None,
           "location_outside_corners": None}
    if material.has_strengths:
        index = tsai_wu_index(material, stresses[:, 0], stresses[:, 1], stresses[:, 5])
        out["tsai_wu"] = index

        def locate(g):
            return {"wall": mesh.region_names[int(mesh.element_region[element[g]])],
                    "element": int(element[g]), "x2": float(position[0, g]),
                    "x3": float(position[1, g])}

        worst = int(np.argmax(index))
        out["tsai_wu_max"] = float(index[worst])
        out["location"] = locate(worst)
        if np.any(~corner):
            outside = int(np.argmax(np.where(corner, -np.inf, index)))
            out["tsai_wu_max_outside_corners"] = float(index[outside])
            out["location_outside_corners"] = locate(outside)
    return out

