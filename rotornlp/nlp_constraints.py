"""The constraint rows of the SAND NLP (rotornlp.nlp): ``ConstraintBlock`` (a named block of
scaled rows g with bounds) and the blocks of the paper's constraints (the condition residuals,
trim, blade mass, autorotational inertia, thin-wall ratio, box inside the airfoil, angle of
attack, Tsai-Wu) and the design guards of rotornlp.guards. A mixin of SandProblem: its
methods read the NLP's problem, model, condition models, scales and parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from rotornlp.guards import (
    elastic_twist_rows,
    first_torsion_frequency_squared,
    rodrigues_limit,
)


@dataclass
class ConstraintBlock:
    """A named block of rows g (scaled), with bounds and the unscaling factor per row."""

    name: str
    expression: object
    lower: np.ndarray
    upper: np.ndarray
    scale: np.ndarray  # unscaled = scale * g
    kind: str  # "equality" | "inequality"
    limit: float | None = None
    description: str = ""
    row_labels: tuple = ()  # optional, one per row (e.g. "r/R 0.962"), for the worst-row report
    labels: list | None = None  # per row, where it is (reported for the worst row)


class ConstraintRows:
    """The constraint blocks of rotornlp.nlp.SandProblem (module docstring)."""

    def residual_rows(self, name: str, cm, state, structure, target):
        """The scaled residual rows R_c / r_scale of condition ``name`` (SX or MX): ``cm``
        its ConditionModel, ``state`` its unknowns z_c, ``target`` the trim target (the NLP
        parameter). The trim row R_trim = C_T/sigma - k target (or collective - target) is
        the last row (rotornlp.rotor; k = 1, or 1/(rho pi R^2 (Omega R)^2 sigma) for thrust
        trim); the built target is swapped for the parameter."""
        r = cm.residual(state, structure)
        change = self._built_targets[name][1] - target
        if cm.operating.trim == "thrust":
            change = change * cm.trim_target_factor()
        r[-1] = r[-1] + change
        return r / ca.DM(self.r_scales[name])

    def _constraint_blocks(self, design, states, blade_props) -> list[ConstraintBlock]:
        p, model = self.problem, self.model
        c = p.constraints
        n = p.n_elements
        blocks = []
        for name in self.condition_names:
            r = self.residual_rows(name, self.condition_models[name], states[name],
                                   blade_props.structure, self._p[f"target_{name}"])
            m = r.numel()
            blocks.append(ConstraintBlock(f"residual_{name}", r, np.zeros(m), np.zeros(m),
                                          self.r_scales[name], "equality",
                                          description=f"{name}: beam, inflow and trim"))
        if p.design.variable("twist").free:
            weights = ca.DM(np.asarray(p.twist_reference_weights, dtype=float))
            expr = ca.dot(weights, design.twist) - p.twist_reference_value
            blocks.append(ConstraintBlock("twist_reference", expr, np.zeros(1), np.zeros(1),
                                          np.ones(1), "equality",
                                          description="twist at 0.75R held (rad)"))
        if c.blade_mass_max is not None:
            expr = blade_props.blade_mass / self._p["blade_mass_max"] - 1.0
            blocks.append(ConstraintBlock("blade_mass", expr, np.full(1, -np.inf), np.zeros(1),
                                          np.full(1, c.blade_mass_max), "inequality",
                                          c.blade_mass_max, "blade mass <= m_ref (kg)"))
        if c.autorotational_inertia_min is not None:
            expr = 1.0 - blade_props.autorotational_inertia / \
                self._p["autorotational_inertia_min"]
            blocks.append(ConstraintBlock(
                "autorotational_inertia", expr, np.full(1, -np.inf), np.zeros(1),
                np.full(1, c.autorotational_inertia_min), "inequality",
                c.autorotational_inertia_min, "autorotational inertia >= I_A,ref (kg m^2)"))
        if c.thin_wall_ratio_max is not None:
            ratios = ca.reshape(model.blade.thin_wall_ratios(design), 2 * n, 1)
            blocks.append(ConstraintBlock("thin_wall_ratio", ratios, np.full(2 * n, -np.inf),
                                          np.full(2 * n, c.thin_wall_ratio_max),
                                          np.ones(2 * n), "inequality", c.thin_wall_ratio_max,
                                          "t_h/H and t_v/W per element"))
        if c.box_inside_airfoil:
            margins = ca.reshape(model.blade.geometry_margins(design), 4 * n, 1)
            chord = np.tile(np.asarray(p.chord, dtype=float), 4)
            expr = margins / ca.DM(chord)
            blocks.append(ConstraintBlock("box_inside_airfoil", expr, np.zeros(4 * n),
                                          np.full(4 * n, np.inf), chord, "inequality", 0.0,
                                          "box corners inside the airfoil (margin / chord)"))
        for name in self.condition_names:
            limit = (c.alpha_075_max or {}).get(name)
            if limit is None:
                continue
            alpha = self.condition_models[name].angle_of_attack_at(states[name],
                                                                   blade_props.structure, 0.75)
            blocks.append(ConstraintBlock(f"alpha_075_{name}", alpha, np.full(1, -np.inf),
                                          np.full(1, limit), np.ones(1), "inequality", limit,
                                          f"{name}: angle of attack at 0.75R (rad)"))
        for name in self.condition_names:
            limit = (c.alpha_max or {}).get(name)
            if limit is None:
                continue
            cm = self.condition_models[name]
            alpha = cm.angles_of_attack(states[name], blade_props.structure)
            k = alpha.numel()
            labels = tuple(f"r/R {r:.3f}" for r in cm.quadrature_radii)
            blocks.append(ConstraintBlock(
                f"alpha_span_{name}", alpha, np.full(k, -np.inf), np.full(k, limit), np.ones(k),
                "inequality", limit, f"{name}: angle of attack at every aerodynamic station (rad)",
                row_labels=labels))
        for name in self.condition_names:
            cm = self.condition_models[name]
            limit = c.shaft_torque_max.get(name)
            if limit is not None:
                # rotor shaft torque Q_r = -Q M_hub.a3 (rotornlp.rotor), in units of the limit
                torque = cm.performance(states[name], blade_props.structure)["torque"]
                blocks.append(ConstraintBlock(
                    f"shaft_torque_{name}", torque / limit, np.full(1, -np.inf), np.ones(1),
                    np.full(1, limit), "inequality", limit,
                    f"{name}: rotor shaft torque <= limit (N m)"))
            limit = c.tip_mach_max.get(name)
            if limit is not None:
                mach = ca.SX(cm.helical_tip_mach())
                blocks.append(ConstraintBlock(
                    f"tip_mach_{name}", mach, np.full(1, -np.inf), np.full(1, limit),
                    np.ones(1), "inequality", limit,
                    f"{name}: helical tip Mach sqrt((Omega R)^2 + V^2)/a"))
        if c.tsai_wu_max is not None and p.material.Xt is not None:
            labels = self._tsai_wu_labels()
            for name in self.condition_names:
                expr = ca.vertcat(*[self._tsai_wu(states[name], design, blade_props, name, e)
                                    for e in c.tsai_wu_elements])
                k = expr.numel()
                where = ("the root element" if c.tsai_wu_elements == (0,) else
                         f"{len(c.tsai_wu_elements)} elements")
                blocks.append(ConstraintBlock(
                    f"tsai_wu_{name}", expr, np.full(k, -np.inf), np.full(k, c.tsai_wu_max),
                    np.ones(k), "inequality", c.tsai_wu_max,
                    f"{name}: Tsai-Wu index, {where}, every ply and contour point",
                    labels=labels))
        blocks += self._guard_blocks(states, blade_props)
        return blocks

    def _tsai_wu_labels(self) -> list:
        """'element e, <wall> wall, <point>, ply k' of every Tsai-Wu row of one condition."""
        from rotornlp.section.thinwall import WALL_NAMES

        n_points = 3  # blade_tsai_wu_function: corners and mid-wall (strength module)
        plies = self.model.blade.plies_per_wall
        where = {0: "start corner", n_points - 1: "end corner"}
        out = []
        for e in self.problem.constraints.tsai_wu_elements:
            for wall in WALL_NAMES:
                for point in range(n_points):
                    for ply in range(plies):
                        out.append(f"element {e}, {wall} wall, "
                                   f"{where.get(point, 'mid-wall')}, ply {ply}")
        return out

    def _guard_blocks(self, states, blade_props) -> list[ConstraintBlock]:
        """Elastic twist, first torsion frequency and collective rows (rotornlp.guards)."""
        c = self.problem.constraints
        blocks = []
        structure = blade_props.structure
        lengths = self.model.geometry.element_lengths
        for name in self.condition_names:
            cm = self.condition_models[name]
            z = states[name]
            limit = c.elastic_twist_max.get(name)
            if limit is not None:
                theta = cm.beam.unpack(z[cm.layout.beam])["theta"]
                rows = elastic_twist_rows(theta, cm.blade_axis())
                k = rows.numel()
                bound = rodrigues_limit(limit)
                blocks.append(ConstraintBlock(
                    f"elastic_twist_{name}", rows, np.full(k, -bound), np.full(k, bound),
                    np.ones(k), "inequality", bound,
                    f"{name}: elastic twist Rodrigues component 2 tan(phi/2) at every node, "
                    f"|.| <= 2 tan({np.degrees(limit):g} deg / 2)",
                    labels=[f"node {j} (r/R {r:.3f})" for j, r in enumerate(
                        self.model.geometry.element_edges[1:] / self.problem.radius, 1)]))
            minimum = c.torsion_frequency_min.get(name)
            if minimum is not None:
                omega = cm.operating.omega
                pitch = [z[cm.layout.collective] + structure.twist[e]
                         for e in range(len(lengths))]
                # (omega_T / Omega)^2, smooth also where omega_T^2 < 0 (divergent estimate)
                ratio2 = first_torsion_frequency_squared(
                    structure.compliances, structure.masses, lengths, omega, pitch) / omega**2
                blocks.append(ConstraintBlock(
                    f"torsion_frequency_{name}", ratio2, np.full(1, minimum**2),
                    np.full(1, np.inf), np.ones(1), "inequality", minimum**2,
                    f"{name}: (first torsion frequency estimate / Omega)^2 >= "
                    f"{minimum:g}^2 (rotornlp.guards)"))
            pitch_range = c.collective_075_range.get(name)
            if pitch_range is not None:
                pitch = cm.collective_at_reference(z, structure)
                blocks.append(ConstraintBlock(
                    f"collective_075_{name}", pitch, np.full(1, pitch_range[0]),
                    np.full(1, pitch_range[1]), np.ones(1), "inequality",
                    pitch_range[1], f"{name}: collective pitch at 0.75R (rad) in "
                    f"[{np.degrees(pitch_range[0]):g}, {np.degrees(pitch_range[1]):g}] deg"))
        return blocks

    def tsai_wu_spanwise(self, states: dict, design, blade_props) -> dict:
        """condition -> the largest Tsai-Wu index over plies and contour points of every
        element (numeric, at converged states; the NLP constrains only
        constraints.tsai_wu_elements). Empty without material strengths."""
        if self.problem.material.Xt is None:
            return {}
        return {name: [float(np.max(np.array(self._tsai_wu(ca.DM(z), design, blade_props,
                                                            name, e))))
                       for e in range(self.problem.n_elements)]
                for name, z in states.items()}

    def _tsai_wu(self, z, design, blade_props, name, element):
        cm = self.model.conditions[name]
        parts = cm.beam.unpack(z[cm.layout.beam])
        loads = ca.vertcat(parts["F"][:, element], parts["M"][:, element])
        strains6 = blade_props.structure.compliances[element] @ loads
        strains4 = ca.vertcat(strains6[0], strains6[3], strains6[4], strains6[5])

        def pick(v):
            if isinstance(v, (ca.SX, ca.MX, ca.DM)):
                return v if v.numel() == 1 else v[element]
            arr = np.asarray(v, dtype=float)
            return float(arr) if arr.size == 1 else float(arr.ravel()[element])

        return self.model.blade.tsai_wu(
            pick(design.box_width), pick(design.box_height),
            pick(design.wall_thickness_horizontal), pick(design.wall_thickness_vertical),
            self.model.blade.element_angles(design.ply_angle, element),
            float(np.asarray(self.problem.box_center_x2)[element]), strains4)
