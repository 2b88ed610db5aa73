"""Finite-element cross-sectional analysis of anisotropic beams (the paper's VABS role).

Written for rotornlp from the published formulations (read for the method): the variational-
asymptotic method (Cesnik & Hodges, J. AHS 42(1), 1997; Yu, Hodges, Volovoi & Cesnik, Int. J.
Solids Struct. 39, 2002) for the classical model and the initial-twist terms (Cesnik, Hodges &
Sutyrin, AIAA J. 34(9), 1996), and Giavotto et al. (Comput. Struct. 16, 1983) / BECAS
(Blasques, DTU 2012) for the Timoshenko 6x6 "central solution".

This module is the public entry point: it re-exports the names of the three stages and holds
the benchmark that compares them. The stages, each with its equations in its docstring:

* rotornlp.section.fe_assembly -- kinematics of a uniformly pretwisted beam, the strain
  operators B and S1Z at a Gauss point (one SX Function), the ply stiffness in the section
  frame and the section integrals E, R, A (C, L, M), the constraint matrices G, D and the
  area moments;
* rotornlp.section.fe_analysis -- the classical 4x4 (with or without pretwist) and the
  Timoshenko 6x6 solves (SciPy sparse LU of the saddle-point systems), the shear centre,
  ``fe_section_analysis`` (FESectionResult: stiffness, centres, mass) and the stress
  recovery ``fe_ply_stresses``;
* rotornlp.section.fe_blade -- the classical stiffness as a differentiable function of the
  blade design parameters: symbolic (``fe_classical_stiffness``: SX assembly and a sparse
  symbolic LDL^T, exact CasADi derivatives of every order) and implicit
  (``ImplicitFEClassical``: the numeric solve with exact first and second derivatives from
  the Gauss-point Lagrangian), and the blade-level Function with the interface of
  blade_section_function, ``fe_blade_section_function``.

The tests hold the three paths (numeric, symbolic, implicit) to each other at round-off.
Meshes: rotornlp.section.mesh (mitred corners, corner grading). Units SI throughout.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from rotornlp.section.fe_analysis import (
    FESectionResult,
    classical_from_integrals,
    fe_ply_stresses,
    fe_section_analysis,
    shear_center,
    timoshenko_from_integrals,
)
from rotornlp.section.fe_assembly import (
    CLASSICAL_INDEX,
    SectionIntegrals,
    gauss_point_function,
    material_stiffness,
    rotated_stiffness,
    section_integrals,
)
from rotornlp.section.fe_blade import (
    FE_METHODS,
    FE_PARAMETERS,
    BladeMeshTemplate,
    ImplicitFEClassical,
    fe_blade_section_function,
    fe_classical_stiffness,
)
from rotornlp.section.laminate import Material

__all__ = [
    "CLASSICAL_INDEX",
    "FESectionResult",
    "SectionIntegrals",
    "material_stiffness",
    "rotated_stiffness",
    "gauss_point_function",
    "section_integrals",
    "fe_section_analysis",
    "fe_classical_stiffness",
    "fe_ply_stresses",
    "fe_blade_section_function",
    "BladeMeshTemplate",
    "ImplicitFEClassical",
    "FE_PARAMETERS",
    "FE_METHODS",
    "classical_from_integrals",
    "timoshenko_from_integrals",
    "shear_center",
    "benchmark_fe_section",
]


# ---------------------------------------------------------------------------------------------
# benchmark (registered in rotornlp.bench as "fe_section")
# ---------------------------------------------------------------------------------------------

def benchmark_fe_section(repeats: int = 3) -> dict:
    """One XV-15-like root section (AS4/3501-6, 0.1242 x 0.094 m, 7.52 mm walls, CUS 5 deg):
    thin-walled closed form vs the FE analysis on the paper's crude (2 x 1 per wall) and
    refined (4 x 6) meshes (the paper's VABS: 3.3 s and 85 s per section on an HP 9000-735)
    and a fine (16 x 12) one; then the blade-level implicit Function for 12 sections: value,
    gradient and exact Hessian of a Lagrangian, and the build cost of the symbolic one."""
    from rotornlp.section import BLADE_SECTION_INPUTS, blade_box, box_stiffness

    def best(function, n=repeats):
        times = []
        for _ in range(n):
            start = time.perf_counter()
            function()
            times.append(time.perf_counter() - start)
        return min(times)

    material = Material(E1=1.42e11, E2=9.8e9, E3=9.8e9, G12=6.0e9, G13=6.0e9, G23=4.83e9,
                        nu12=0.42, nu13=0.42, nu23=0.5, density=1603.0)
    box = blade_box(0.1242, 0.0940, 0.00752, 0.00752, np.radians(5.0), 0.0, "cus", 1)
    out = {"thin-wall closed form s": best(lambda: box_stiffness(material, box), 20)}
    classical = {}
    for label, mesh in (("crude", "crude"), ("refined", "refined"), ("fine 16x12", (16, 12))):
        fe_section_analysis(material, box, mesh)              # warm the Function caches
        out[f"FE {label}: classical + 6x6 s"] = best(
            lambda mesh=mesh: fe_section_analysis(material, box, mesh))
        out[f"FE {label}: classical only s"] = best(
            lambda mesh=mesh: fe_section_analysis(material, box, mesh, timoshenko=False))
        result = fe_section_analysis(material, box, mesh, timoshenko=False)
        out[f"FE {label}: dofs"] = result.mesh.n_dofs
        classical[label] = result.classical
    fine = classical["fine 16x12"]
    for label in ("crude", "refined"):
        error = np.max(np.abs(np.diag(classical[label]) / np.diag(fine) - 1))
        out[f"FE {label}: max diagonal error vs fine"] = float(error)
    out["refined / crude (classical + 6x6)"] = (out["FE refined: classical + 6x6 s"]
                                                / out["FE crude: classical + 6x6 s"])
    out["paper refined / crude (85 s / 3.3 s)"] = 85.0 / 3.3
    out["paper / ours, refined"] = 85.0 / out["FE refined: classical + 6x6 s"]
    n = 12
    values = {"width": np.linspace(0.124, 0.107, n), "height": np.linspace(0.094, 0.019, n),
              "t_horizontal": np.linspace(0.0075, 0.0015, n),
              "t_vertical": np.linspace(0.0075, 0.0015, n)}
    point = {"ply_angle": np.radians(5.0), "nonstructural_mass": 1.0,
             "fixed_mass_per_length": 3.7, "fixed_x2": 0.0, "fixed_x3": 0.0,
             "fixed_i22": 1e-3, "fixed_i33": 3e-2, "box_x2c": 0.0}
    for mesh in ("crude", "refined"):
        start = time.perf_counter()
        function = fe_blade_section_function(material, "cus", 1, mesh, method="implicit")
        out[f"implicit {mesh}: build s"] = time.perf_counter() - start
        x = ca.MX.sym("x", 4 * n + 1)
        lam = ca.MX.sym("lam", 16 * n)
        rows = []
        for k in BLADE_SECTION_INPUTS:
            if k in values:
                i = list(values).index(k)
                rows.append(ca.reshape(x[i * n:(i + 1) * n], 1, n))
            elif k == "ply_angle":
                rows.append(ca.repmat(x[4 * n], 1, n))
            else:
                rows.append(ca.DM.ones(1, n) * point[k])
        stiffness = function.map(n)(*rows)[0]
        lagrangian = ca.dot(lam, ca.vec(stiffness))
        evaluate = {"value": ca.Function("v", [x], [stiffness]),
                    "gradient": ca.Function("g", [x, lam], [ca.gradient(lagrangian, x)]),
                    "hessian": ca.Function("h", [x, lam], [ca.hessian(lagrangian, x)[0]])}
        x0 = np.r_[values["width"], values["height"], values["t_horizontal"],
                   values["t_vertical"], point["ply_angle"]]
        lam0 = np.linspace(1.0, 2.0, 16 * n)
        for k, (name, f) in enumerate(evaluate.items()):
            shifts = iter(range(1, 100))

            def call(f=f, name=name, k=k, shifts=shifts, x0=x0, lam0=lam0):
                # a new point each call: the engine caches solutions by input
                xk = x0 * (1.0 + 1e-9 * (10 * k + next(shifts)))
                return f(xk) if name == "value" else f(xk, lam0)

            out[f"implicit {mesh}: 12 sections {name} s"] = best(call)
    start = time.perf_counter()
    symbolic = fe_blade_section_function(material, "cus", 1, "crude", method="symbolic")
    out["symbolic crude: build s"] = time.perf_counter() - start
    out["symbolic crude: instructions"] = symbolic.n_instructions()
    x = ca.SX.sym("x", len(BLADE_SECTION_INPUTS))
    start = time.perf_counter()
    s_sym = symbolic(*[x[i] for i in range(x.numel())])[0]
    ca.Function("j", [x], [ca.jacobian(ca.vec(s_sym), x)])
    out["symbolic crude: Jacobian build s (one section)"] = time.perf_counter() - start
    return out
