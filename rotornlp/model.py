"""The whole rotor problem as CasADi graphs: blade model + one ConditionModel per condition.

``RotorModel(problem)`` is what both paths share: the analysis (design fixed, Newton on each
condition's residual) and the optimization (design free, every residual an equality
constraint of one NLP). Nothing here solves anything.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from rotornlp.beam.kinematics import rotation_vector_from_parameters
from rotornlp.blade import BladeDesign, BladeModel
from rotornlp.rotor import Airfoil, ConditionModel, Operating, RotorGeometry


def rotor_geometry(problem) -> RotorGeometry:
    table = problem.chord_table

    def chord(r_R):
        return np.interp(r_R, np.asarray(table.r_R, dtype=float),
                         np.asarray(table.values, dtype=float))

    return RotorGeometry(
        blades=problem.blades,
        radius=problem.radius,
        precone=problem.precone,
        element_edges=np.asarray(problem.element_edges, dtype=float),
        aero_span=tuple(problem.aero_span),
        chord=chord,
        reference_chord=problem.reference_chord,
    )


def operating(condition) -> Operating:
    return Operating(
        name=condition.name,
        omega=condition.omega,
        airspeed=condition.airspeed,
        density=condition.density,
        sound_speed=condition.speed_of_sound,
        trim=condition.trim,
        ct_sigma=condition.ct_sigma,
        collective=condition.collective,
        thrust=getattr(condition, "thrust_target", None),
    )


#: Gauss points per element for the aerodynamic loads and the inflow forcing. The Peters-He
#: shape functions of n radial states are polynomials of degree up to 2n - 2; with 3 points per
#: element (36 on the blade) 20 states alias and F_M drops by 2%; with 6 points the baseline
#: F_M agrees to 1e-4 for 12 to 24 states and with 10 points per element.
GAUSS_POINTS = 6


class RotorModel:
    """Blade model and condition models of a problem (see module docstring)."""

    def __init__(self, problem, gauss_points: int = GAUSS_POINTS):
        self.problem = problem
        self.blade = BladeModel(problem)
        self.geometry = rotor_geometry(problem)
        a = problem.airfoil
        self.airfoil = Airfoil(a.lift_slope, a.cd0, a.compressibility, a.mach_cap)
        self.conditions = {
            c.name: ConditionModel(self.geometry, self.airfoil, operating(c),
                                   inflow_states=problem.inflow.radial_states,
                                   gauss_points=gauss_points)
            for c in problem.conditions
        }

    def condition_outputs(self, name: str, z, design: BladeDesign, blade_props,
                          omega: float | None = None) -> dict:
        """Numeric outputs of a converged condition state z (for result.json). ``omega``
        (rad/s): the rotor speed of z when it is not the condition's (free rotor speed); the
        outputs then also give ``rpm`` and ``helical_tip_mach``."""
        cm = self.conditions[name]
        if omega is not None:
            cm = cm.at_speed(float(omega))
        z = ca.DM(z)
        perf = {k: float(v) for k, v in cm.performance(z, blade_props.structure).items()}
        alpha = float(cm.angle_of_attack_at(z, blade_props.structure, 0.75))
        parts = cm.beam.unpack(z[cm.layout.beam])
        theta = np.array(parts["theta"])
        axis = cm.blade_axis()
        edges = self.geometry.element_edges
        twist_points = [float(rotation_vector_from_parameters(theta[:, j]) @ axis)
                        for j in range(theta.shape[1])]
        r_R = (edges * np.cos(self.geometry.precone) / self.geometry.radius).tolist()
        inflow_r = np.linspace(self.problem.aero_span[0] / self.problem.radius, 1.0, 46)
        a = z[cm.layout.inflow]
        inflow = [float(cm.inflow.induced_inflow(a, float(r))) for r in inflow_r]
        collective_075 = float(cm.collective_at_reference(z, blade_props.structure))
        u = np.array(parts["u"])
        out = {
            "collective_deg": float(np.degrees(collective_075)),
            "CT": perf["CT"],
            "CP": perf["CP"],
            "CT_sigma": perf["CT_sigma"],
            "thrust_N": perf["thrust"],
            "torque_Nm": perf["torque"],
            "power_W": perf["power"],
            "alpha_075_deg": float(np.degrees(alpha)),
            "tip_elastic_twist_deg": float(np.degrees(twist_points[-1])),
            "tip_displacement_m": u[:, -1].tolist(),
            "inflow": {"r_R": inflow_r.tolist(), "lambda": inflow},
            "elastic_twist": {"r_R": r_R, "deg": np.degrees(twist_points).tolist()},
        }
        if cm.operating.airspeed > 0:
            out["eta"] = perf["eta"]
        else:
            out["figure_of_merit"] = perf["figure_of_merit"]
        out["metric"] = self.metric(name, perf)
        if omega is not None:
            out["rpm"] = float(omega) * 30.0 / np.pi
            out["helical_tip_mach"] = float(cm.helical_tip_mach())
        return out

    def metric(self, name: str, perf: dict) -> float:
        """The condition's performance metric: F_M (hover-type) or eta (axial flight)."""
        condition = self.problem.condition(name)
        if condition.metric == "figure_of_merit":
            return perf["figure_of_merit"]
        return perf["eta"]

    def metric_expression(self, name: str, z, blade_props, condition_model=None):
        """F_M or eta of condition ``name`` at z; ``condition_model``: the condition at another
        (e.g. symbolic) rotor speed, ConditionModel.at_speed (default: the built one)."""
        cm = condition_model or self.conditions[name]
        perf = cm.performance(z, blade_props.structure)
        if self.problem.condition(name).metric == "figure_of_merit":
            return perf["figure_of_merit"]
        return perf["eta"]
