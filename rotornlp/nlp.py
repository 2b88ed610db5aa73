"""The SAND problem: design, every condition's states, all residuals and constraints, one NLP.

Unknowns w = [d / d_scale, z_hover / z_scale, z_cruise / z_scale, ..., Omega_c / Omega_c,nom]:
the free design variables (rotornlp.blade.DESIGN_ORDER, SI divided by a typical magnitude),
for every flight condition its beam, inflow and collective unknowns (ConditionModel.scales),
and last the rotor speed of every condition whose speed is free (``design.rotor_speed``),
divided by its nominal value (the condition's rpm), so Ipopt sees O(1) values; its bounds
are ``design.rotor_speed.bounds_rpm``. Such a condition's residual, metric and constraints are
built on ConditionModel.at_speed(Omega_c): Omega enters every term exactly. With no free
speed the graph is the fixed-speed one, without extra symbols.

    minimize    -(K1 F_M(hover) + K2 eta(cruise))                         (paper eq. 25)
    subject to  R_c(z_c, d) / r_scale = 0        every condition c (beam, inflow, trim eq. 26)
                sum_i w_i twist_i = twist(0.75R) of the baseline   (only if twist is free:
                      otherwise twist + c and collective - c are the same blade)
                blade mass <= m_ref, autorotational inertia >= I_A,ref       (relative form)
                t_h/H <= 0.1, t_v/W <= 0.1 per element; box inside the airfoil (margins >= 0)
                alpha(0.75R) <= limit per condition
                shaft torque Q_r <= limit, helical tip Mach <= limit per condition (if given;
                      with a fixed speed the tip Mach row is a constant: a start check)
                Tsai-Wu index <= 1 at every ply and contour point of the root element(s),
                      every condition
                bounds on the design variables.

Constraints whose Jacobian with respect to w is structurally empty (they do not depend on any
free variable, e.g. the blade mass when only the ply angle is free) are not given to Ipopt;
they are evaluated at the start and reported, and the problem is refused if one is violated.

The NLP is built once in SX (exact sparse Jacobian and Hessian of the Lagrangian). What a
designer changes between solves does not rebuild it (``update``): the bounds, the starting
point and the right-hand sides of the thin-wall, alpha(0.75R), Tsai-Wu and twist-reference
rows are solve-time inputs, and the objective weights K_c, the trim targets (C_T/sigma or the
collective) of every condition, m_ref and I_A,ref are NLP parameters p (nlpsol 'p'):

    p = [K_c for c in conditions; target_c for c in conditions; m_ref if any; I_A,ref if any]

The Ipopt solver objects (whose construction derives the Hessian and costs more than the
graph) are cached per set of options, one for cold starts and one for primal-dual warm
starts.

Extra linear rows on the design (the hook of the sequential stability constraint,
rotornlp.stability.constraint): ``SandProblem(..., linear_design_rows=k)`` reserves k rows

    lower_i <= sum_j M_ij d_j <= upper_i       (d: the free design variables, SI, free_vector order)

whose coefficients M (k x n_design) are NLP parameters appended to p (names
``linear_design_i_j``) and whose bounds are solve-time inputs, all set by
:meth:`SandProblem.set_linear_design_rows` without a rebuild; unused rows have M = 0 and
infinite bounds. They are a block "linear_design" like any other (KKT certificate,
constraint report).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotornlp.analysis import solve_analysis
from rotornlp.blade import (
    DESIGN_ORDER,
    BladeDesign,
    baseline_design,
    design_with_free,
    free_vector,
    ply_angle_value,
)
from rotornlp.errors import ProblemError
from rotornlp.ipopt_monitor import IpoptMonitor
from rotornlp.kkt import certificate
from rotornlp.model import RotorModel
from rotornlp.nlp_constraints import ConstraintBlock, ConstraintRows

DESIGN_SCALE = {
    "ply_angle": 0.5,
    "twist": 0.5,
    "box_width": 0.1,
    "box_height": 0.05,
    "wall_thickness_horizontal": 0.003,
    "wall_thickness_vertical": 0.003,
    "nonstructural_mass": 1.0,
}


@dataclass
class OptimizationResult:
    status: str
    return_status: str
    success: bool
    iterations: int
    w: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    objective: float
    design: BladeDesign
    states: dict
    kkt: dict
    constraints: dict
    timing: dict
    history: list = field(default_factory=list)
    rotor_speeds: dict = field(default_factory=dict)  # condition -> Omega (rad/s), every one


_CONSTRAINT_PATHS = {
    "blade_mass": "constraints.blade_mass_max_kg",
    "autorotational_inertia": "constraints.autorotational_inertia_min_kg_m2",
    "thin_wall_ratio": "constraints.thin_wall_ratio_max",
    "box_inside_airfoil": "constraints.box_inside_airfoil",
}


def constraint_path(block_name: str) -> str:
    """The problem-file path of the limit behind an NLP constraint block (for messages)."""
    if block_name in _CONSTRAINT_PATHS:
        return _CONSTRAINT_PATHS[block_name]
    for prefix, path in (("alpha_075_", "constraints.alpha_075_max_deg."),
                         ("alpha_span_", "constraints.alpha_max_deg."),
                         ("tip_mach_", "constraints.tip_mach_max."),
                         ("shaft_torque_", "constraints.shaft_torque_max_N_m"),
                         ("tsai_wu_", "constraints.tsai_wu_max"),
                         ("elastic_twist_", "constraints.elastic_twist_max_deg"),
                         ("torsion_frequency_", "constraints.torsion_frequency_min_per_rev"),
                         ("collective_075_", "constraints.collective_075_range_deg")):
        if block_name.startswith(prefix):
            return path + block_name[len(prefix):] if path.endswith(".") else path
    return f"constraints ({block_name})"


def _worst(values, block) -> float:
    """The entry of a constant block farthest outside its bounds."""
    excess = np.maximum(np.asarray(block.lower) - values, values - np.asarray(block.upper))
    return float(values[int(np.argmax(excess))])


class SandProblem(ConstraintRows):
    """Build and solve the simultaneous analysis-and-design NLP of a problem."""

    def __init__(self, problem, model: RotorModel | None = None,
                 design_scale_factors: dict | None = None,
                 state_scale_factors: dict | None = None, linear_design_rows: int = 0):
        """``design_scale_factors`` {design group: factor} multiplies DESIGN_SCALE and
        ``state_scale_factors`` {condition: factor, scalar or per state} its z_scale: the
        optimum must not depend on them (scaling-invariance test). ``linear_design_rows``:
        rows reserved for :meth:`set_linear_design_rows` (module docstring)."""
        t0 = time.perf_counter()
        self.linear_design_rows = int(linear_design_rows)
        self.linear_design_matrix = np.zeros((self.linear_design_rows,
                                              problem.design.n_design))
        self.design_scale_factors = dict(design_scale_factors or {})
        self.state_scale_factors = dict(state_scale_factors or {})
        self.problem = problem
        self.model = model or RotorModel(problem)
        self.base = baseline_design(problem)
        self._solvers: dict = {}
        self._build()
        self.build_time = time.perf_counter() - t0

    # ---- construction ----------------------------------------------------------------------
    def _design_scale(self) -> np.ndarray:
        parts = []
        for var in self.problem.design.variables:
            if var.free:
                parts.append(np.full(var.size, DESIGN_SCALE[var.name] *
                                     self.design_scale_factors.get(var.name, 1.0)))
        return np.concatenate(parts) if parts else np.zeros(0)

    def _build(self):
        p, model = self.problem, self.model
        self.n_design = p.design.n_design
        self.d_scale = self._design_scale()
        blade_mass_guess = float(model.blade.properties(self.base).blade_mass)
        self.condition_names = list(model.conditions)
        self.z_scales, self.r_scales, self.offsets = {}, {}, {}
        offset = self.n_design
        for name in self.condition_names:
            cm = model.conditions[name]
            zs, rs = cm.scales(blade_mass_guess)
            zs = zs * np.asarray(self.state_scale_factors.get(name, 1.0), dtype=float)
            self.z_scales[name], self.r_scales[name] = zs, rs
            self.offsets[name] = (offset, offset + cm.layout.n_states)
            offset += cm.layout.n_states
        # free rotor speeds, last: w = Omega / Omega_nominal
        self.nominal_speeds = {c.name: float(c.omega) for c in p.conditions}
        self.speed_names = [c.name for c in p.conditions if c.rotor_speed_free]
        self.speed_offsets = {name: offset + k for k, name in enumerate(self.speed_names)}
        offset += len(self.speed_names)
        self.n_w = offset
        w = ca.SX.sym("w", self.n_w)
        self.w_sym = w
        self.condition_models = {}
        for name in self.condition_names:
            cm = model.conditions[name]
            if name in self.speed_offsets:
                cm = cm.at_speed(w[self.speed_offsets[name]] * self.nominal_speeds[name])
            self.condition_models[name] = cm
        d = w[: self.n_design] * ca.DM(self.d_scale)
        design = design_with_free(p, self.base, d)
        blade_props = model.blade.properties(design)
        states = {}
        for name in self.condition_names:
            lo, hi = self.offsets[name]
            states[name] = w[lo:hi] * ca.DM(self.z_scales[name])
        self.design_expr, self.states_expr, self.blade_expr = design, states, blade_props
        c = p.constraints
        self.parameter_names = ([f"weight_{n}" for n in self.condition_names]
                                + [f"target_{n}" for n in self.condition_names]
                                + (["blade_mass_max"] if c.blade_mass_max is not None else [])
                                + (["autorotational_inertia_min"]
                                   if c.autorotational_inertia_min is not None else [])
                                + [f"linear_design_{i}_{j}"
                                   for i in range(self.linear_design_rows)
                                   for j in range(self.n_design)])
        self.p_sym = ca.SX.sym("p", len(self.parameter_names))
        self._p = {name: self.p_sym[i] for i, name in enumerate(self.parameter_names)}
        self._built_targets = self._targets(p)
        self._built_twist_reference = p.twist_reference_value
        self.parameter_values = self._parameter_values(p)
        # objective K1 F_M + K2 eta (paper eq. 25) with the weights as parameters
        objective = 0
        for name in self.condition_names:
            objective = objective + self._p[f"weight_{name}"] * model.metric_expression(
                name, states[name], blade_props, self.condition_models[name])
        blocks = self._constraint_blocks(design, states, blade_props)
        if self.linear_design_rows:
            k = self.linear_design_rows
            matrix = ca.reshape(ca.vertcat(*[self._p[f"linear_design_{i}_{j}"]
                                             for j in range(self.n_design) for i in range(k)]),
                                k, self.n_design)
            blocks.append(ConstraintBlock("linear_design", matrix @ d, np.full(k, -np.inf),
                                          np.full(k, np.inf), np.ones(k), "inequality",
                                          description="extra linear rows on the design "
                                          "(set_linear_design_rows)"))
        kept, dropped = [], []
        for block in blocks:
            # structural dependence on w (= a structurally nonzero Jacobian), without
            # forming the Jacobian (that symbolic derivative cost ~2 s of the build)
            (kept if ca.depends_on(block.expression, w) else dropped).append(block)
        self.blocks, self.constant_blocks = kept, dropped
        g = ca.vertcat(*[b.expression for b in kept])
        self.lbg = np.concatenate([b.lower for b in kept])
        self.ubg = np.concatenate([b.upper for b in kept])
        self.g_scale = np.concatenate([b.scale for b in kept])
        self.objective_expr = objective
        self.f = -objective
        self.g = g
        self.nlp = {"x": w, "p": self.p_sym, "f": self.f, "g": g}
        self._functions = ca.Function("sand_functions", [w, self.p_sym],
                                      [self.f, g, objective])
        self._constant_function = ca.Function(
            "sand_constant", [w, self.p_sym], [ca.vertcat(*[b.expression for b in dropped])]
            if dropped else [ca.DM.zeros(0)])
        lam = ca.SX.sym("lam", g.numel())
        self._kkt_functions = ca.Function(
            "sand_kkt", [w, lam, self.p_sym],
            [ca.gradient(self.f, w), ca.jtimes(g, w, lam, True), g])

    # numeric evaluations at the current parameter values
    def functions(self, w):
        """(-objective, g, objective) at w for the current parameters."""
        return self._functions(w, self.parameter_values)

    def constant_function(self, w):
        return self._constant_function(w, self.parameter_values)

    def kkt_functions(self, w, lam):
        """(grad f, J_g^T lam, g) at w for the current parameters (rotornlp.kkt)."""
        return self._kkt_functions(w, lam, self.parameter_values)

    # ---- parameters: what changes without rebuilding --------------------------------------
    @staticmethod
    def _targets(problem) -> dict:
        values = {"ct_sigma": lambda c: c.ct_sigma, "thrust": lambda c: c.thrust_target,
                  "collective": lambda c: c.collective}
        return {c.name: (c.trim, values[c.trim](c)) for c in problem.conditions}

    def _parameter_values(self, problem) -> np.ndarray:
        c = problem.constraints
        weights = problem.objective.weights
        targets = self._targets(problem)
        values = {f"weight_{n}": float(weights.get(n, 0.0)) for n in self.condition_names}
        values.update({f"target_{n}": float(targets[n][1]) for n in self.condition_names})
        values["blade_mass_max"] = c.blade_mass_max
        values["autorotational_inertia_min"] = c.autorotational_inertia_min
        for i, row in enumerate(self.linear_design_matrix):
            values.update({f"linear_design_{i}_{j}": v for j, v in enumerate(row)})
        return np.array([float(values[name]) for name in self.parameter_names])

    def update(self, problem, model: RotorModel | None = None) -> None:
        """Take the numbers of ``problem`` without rebuilding the graph: design bounds and
        starting values of the free variables, objective weights, trim targets, m_ref, I_A,ref
        and the thin-wall, alpha(0.75R) and Tsai-Wu limits (and Ipopt options, which select a
        cached solver). Everything else must be as built (rotornlp.api decides that with its
        structure key); the checks here raise ValueError on the changes that would otherwise
        silently be ignored (free set, conditions and trim modes, which constraints exist,
        values of the fixed design groups). ``model``: a RotorModel of ``problem`` for the
        analyses (built here if a trim target changed)."""
        old, c_old, c = self.problem, self.problem.constraints, problem.constraints
        if [v.free for v in old.design.variables] != [v.free for v in problem.design.variables]:
            raise ValueError("update: the free design variables changed (rebuild)")
        if {n: t[0] for n, t in self._targets(problem).items()} != \
                {n: t[0] for n, t in self._built_targets.items()}:
            raise ValueError("update: the flight conditions or their trim modes changed")
        if [cn.rotor_speed_free for cn in old.conditions] != \
                [cn.rotor_speed_free for cn in problem.conditions]:
            raise ValueError("update: the free rotor speeds changed (rebuild)")
        if set(c_old.shaft_torque_max) != set(c.shaft_torque_max) or \
                set(c_old.tip_mach_max) != set(c.tip_mach_max):
            raise ValueError("update: shaft torque or tip Mach constraints added or removed "
                             "(rebuild)")
        for key in ("blade_mass_max", "autorotational_inertia_min", "thin_wall_ratio_max",
                    "tsai_wu_max"):
            if (getattr(c_old, key) is None) != (getattr(c, key) is None):
                raise ValueError(f"update: constraint {key} added or removed (rebuild)")
        if set(c_old.alpha_075_max) != set(c.alpha_075_max) or \
                set(c_old.alpha_max) != set(c.alpha_max) or \
                c_old.tsai_wu_elements != c.tsai_wu_elements or \
                c_old.box_inside_airfoil != c.box_inside_airfoil or \
                c_old.box_clearance != c.box_clearance or \
                c_old.box_thickness_form != c.box_thickness_form or \
                c_old.elastic_twist_max != c.elastic_twist_max or \
                c_old.torsion_frequency_min != c.torsion_frequency_min or \
                c_old.collective_075_range != c.collective_075_range:
            raise ValueError("update: the set of constraints changed (rebuild)")
        for v_old, v_new in zip(old.design.variables, problem.design.variables, strict=True):
            if not v_old.free and not np.array_equal(np.asarray(v_old.initial),
                                                     np.asarray(v_new.initial)):
                raise ValueError(f"update: fixed design variable {v_old.name} changed "
                                 "(its value is in the graph: rebuild)")
        targets_changed = self._targets(problem) != self._targets(old)
        self.problem = problem
        self.base = baseline_design(problem)
        self.parameter_values = self._parameter_values(problem)
        if model is not None:
            self.model = model
        elif targets_changed:
            self.model = RotorModel(problem)
        for block in self.blocks + self.constant_blocks:
            self._update_block(block, problem)
        kept = self.blocks
        self.lbg = np.concatenate([b.lower for b in kept])
        self.ubg = np.concatenate([b.upper for b in kept])
        self.g_scale = np.concatenate([b.scale for b in kept])

    def _update_block(self, block: ConstraintBlock, problem) -> None:
        """New right-hand side, limit and row scale of one block (see the module docstring)."""
        c = problem.constraints
        k = int(np.size(block.lower))
        if block.name == "twist_reference":
            shift = problem.twist_reference_value - self._built_twist_reference
            block.lower = block.upper = np.full(1, shift)
        elif block.name == "blade_mass":
            block.limit, block.scale = c.blade_mass_max, np.full(1, c.blade_mass_max)
        elif block.name == "autorotational_inertia":
            block.limit = c.autorotational_inertia_min
            block.scale = np.full(1, c.autorotational_inertia_min)
        elif block.name == "thin_wall_ratio":
            block.limit, block.upper = c.thin_wall_ratio_max, np.full(k, c.thin_wall_ratio_max)
        elif block.name.startswith("alpha_075_"):
            limit = c.alpha_075_max[block.name[len("alpha_075_"):]]
            block.limit, block.upper = limit, np.full(k, limit)
        elif block.name.startswith("alpha_span_"):
            limit = c.alpha_max[block.name[len("alpha_span_"):]]
            block.limit, block.upper = limit, np.full(k, limit)
        elif block.name.startswith("tsai_wu_"):
            block.limit, block.upper = c.tsai_wu_max, np.full(k, c.tsai_wu_max)
        elif block.name.startswith("shaft_torque_"):
            limit = c.shaft_torque_max[block.name[len("shaft_torque_"):]]
            block.limit, block.upper = limit, np.full(k, limit / block.scale[0])
        elif block.name.startswith("tip_mach_"):
            limit = c.tip_mach_max[block.name[len("tip_mach_"):]]
            block.limit, block.upper = limit, np.full(k, limit)

    def set_linear_design_rows(self, matrix=None, lower=None, upper=None, scale=None,
                               description: str | None = None) -> None:
        """Rows lower <= matrix @ d <= upper on the free design d (SI, free_vector order), in
        the rows reserved at build (linear_design_rows); fewer rows leave the rest unused
        (zero coefficients, infinite bounds); no argument clears them all. ``scale``: per
        row, the unscaled value of a row is scale * (matrix @ d) (KKT certificate and
        constraint report; default 1). No rebuild: the coefficients are NLP parameters,
        the bounds solve-time inputs."""
        k = self.linear_design_rows
        matrix = np.zeros((0, self.n_design)) if matrix is None else \
            np.atleast_2d(np.asarray(matrix, dtype=float))
        m = matrix.shape[0]
        if m > k or matrix.shape[1] != self.n_design:
            raise ValueError(f"set_linear_design_rows: at most {k} rows of {self.n_design} "
                             f"coefficients (got {matrix.shape})")
        lower = np.full(m, -np.inf) if lower is None else np.asarray(lower, dtype=float)
        upper = np.full(m, np.inf) if upper is None else np.asarray(upper, dtype=float)
        self.linear_design_matrix = np.zeros((k, self.n_design))
        self.linear_design_matrix[:m] = matrix
        block = next(b for b in self.blocks if b.name == "linear_design")
        block.lower = np.concatenate([lower, np.full(k - m, -np.inf)])
        block.upper = np.concatenate([upper, np.full(k - m, np.inf)])
        block.scale = np.concatenate([np.ones(m) if scale is None else
                                      np.asarray(scale, dtype=float), np.ones(k - m)])
        if description is not None:
            block.description = description
        self.parameter_values = self._parameter_values(self.problem)
        self.lbg = np.concatenate([b.lower for b in self.blocks])
        self.ubg = np.concatenate([b.upper for b in self.blocks])
        self.g_scale = np.concatenate([b.scale for b in self.blocks])

    # ---- starting point and bounds --------------------------------------------------------
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        _, lower, upper = self.problem.design.free_vectors()
        lbw = np.full(self.n_w, -np.inf)
        ubw = np.full(self.n_w, np.inf)
        lbw[: self.n_design] = lower / self.d_scale
        ubw[: self.n_design] = upper / self.d_scale
        for cond in self.problem.conditions:
            if cond.name in self.speed_offsets:
                k = self.speed_offsets[cond.name]
                lbw[k], ubw[k] = np.asarray(cond.omega_bounds) / self.nominal_speeds[cond.name]
        return lbw, ubw

    @property
    def w_scale(self) -> np.ndarray:
        """SI value of each unknown per unit of w (design, condition states, rotor speeds)."""
        return np.concatenate([self.d_scale] + [self.z_scales[n] for n in self.condition_names]
                              + [np.array([self.nominal_speeds[n] for n in self.speed_names])])

    def numeric_speeds(self, w) -> dict:
        """Rotor speed (rad/s) of every condition at w: the free ones from w, else nominal."""
        w = np.asarray(w, dtype=float)
        return {n: float(w[self.speed_offsets[n]]) * self.nominal_speeds[n]
                if n in self.speed_offsets else self.nominal_speeds[n]
                for n in self.condition_names}

    def jacobian_function(self) -> ca.Function:
        """(g, dg/dw) at (w, p): the Jacobian of an Ipopt solver already built (no new
        derivative graph), else derived once and kept."""
        if self._solvers:
            return next(iter(self._solvers.values())).get_function("nlp_jac_g")
        if getattr(self, "_jacobian", None) is None:
            self._jacobian = ca.Function("sand_jac_g", [self.nlp["x"], self.p_sym],
                                         [self.g, ca.jacobian(self.g, self.nlp["x"])])
        return self._jacobian

    def newton_analysis(self, design: BladeDesign, initial_states: dict, callback=None):
        """The analysis of ``design`` (its fixed groups as built) by Newton on this NLP's own
        residual rows and Jacobian (:meth:`jacobian_function`), each condition's states from
        ``initial_states`` (e.g. those of an optimum): no graph is built. The rows and
        unknowns are the NLP's scaled ones and the test is solver.analysis.tol on their
        max-norm, as rotornlp.analysis. None when the NLP has free rotor speeds or the
        design's fixed groups differ from the built ones (then use solve_analysis).
        ``callback(condition, iteration, norm)`` sees every Newton iterate."""
        from rotornlp.analysis import AnalysisResult, ConditionSolution, blade_summary
        from rotornlp.newton import NewtonSolver

        t0 = time.perf_counter()
        free = free_vector(self.problem, design)
        rebuilt = design_with_free(self.problem, self.base, free)
        if self.speed_names or not all(np.array_equal(
                np.asarray(ca.DM(rebuilt.group(k))), np.asarray(ca.DM(design.group(k))))
                for k in DESIGN_ORDER):
            return None
        jacobian = self.jacobian_function()
        rows, offset = {}, 0
        for block in self.blocks:
            k = int(np.size(block.lower))
            rows[block.name] = slice(offset, offset + k)
            offset += k
        w = np.zeros(self.n_w)
        w[: self.n_design] = free / self.d_scale
        for name in self.condition_names:
            lo, hi = self.offsets[name]
            w[lo:hi] = np.asarray(initial_states[name], dtype=float) / self.z_scales[name]
        blade_props = self.model.blade.properties(design)
        t_build = time.perf_counter()
        conditions = {}
        for name in self.condition_names:
            (lo, hi), r_rows = self.offsets[name], rows[f"residual_{name}"]

            def at(x, lo=lo, hi=hi):
                trial = w.copy()
                trial[lo:hi] = x
                return trial

            def residual(x, s, r_rows=r_rows):
                return np.array(self.functions(at(x))[1]).ravel()[r_rows]

            def jac(x, s, r_rows=r_rows, lo=lo, hi=hi):
                return jacobian(at(x), self.parameter_values)[1][r_rows, lo:hi]

            report = (None if callback is None else
                      lambda s, it, norm, _name=name: callback(_name, it, norm))
            result = NewtonSolver.from_functions(residual, jac).solve(
                w[lo:hi], tol=self.problem.solver.analysis_tol,
                max_iter=self.problem.solver.analysis_max_iter, steps=1, max_halvings=0,
                callback=report)
            z = result.x * self.z_scales[name]
            unscaled = float(np.max(np.abs(residual(result.x, 1.0) * self.r_scales[name])))
            sol = ConditionSolution(name, z, result.converged, result.iterations,
                                    result.residual_norm, unscaled, message=result.message)
            if sol.converged:
                sol.outputs = self.model.condition_outputs(name, z, design, blade_props)
            conditions[name] = sol
        converged = all(c.converged for c in conditions.values())
        objective = None
        if converged:
            weights = self.problem.objective.weights
            objective = float(sum(float(weights.get(n, 0.0)) * c.outputs["metric"]
                                  for n, c in conditions.items()))
        t_end = time.perf_counter()
        return AnalysisResult(design=design, conditions=conditions,
                              blade=blade_summary(self.model, blade_props),
                              objective=objective, converged=converged,
                              timing={"build_s": t_build - t0, "solve_s": t_end - t_build,
                                      "total_s": t_end - t0})

    def start_from_analysis(self, design: BladeDesign | None = None, analysis=None):
        """w0 from a converged analysis of ``design`` (default: the baseline)."""
        design = design or self.base
        if analysis is None:
            analysis = solve_analysis(self.problem, design, self.model)
        if not analysis.converged:
            raise RuntimeError("the analysis of the starting design did not converge")
        w0 = np.zeros(self.n_w)
        w0[: self.n_design] = free_vector(self.problem, design) / self.d_scale
        for name in self.condition_names:
            lo, hi = self.offsets[name]
            w0[lo:hi] = analysis.conditions[name].z / self.z_scales[name]
        lbw, ubw = self.bounds()
        for k in self.speed_offsets.values():  # the analysis is at the nominal speed
            w0[k] = float(np.clip(1.0, lbw[k], ubw[k]))
        return w0, analysis

    # ---- solve -----------------------------------------------------------------------------
    #: Ipopt options of a primal-dual warm start (solve with lam_g0 and lam_x0): start at the
    #: given point and multipliers, barely pushed off the bounds, with a small barrier.
    WARM_START_OPTIONS = {"ipopt.warm_start_init_point": "yes",
                          "ipopt.warm_start_bound_push": 1e-9,
                          "ipopt.warm_start_bound_frac": 1e-9,
                          "ipopt.warm_start_slack_bound_push": 1e-9,
                          "ipopt.warm_start_slack_bound_frac": 1e-9,
                          "ipopt.warm_start_mult_bound_push": 1e-9,
                          "ipopt.mu_init": 1e-6}

    def solver(self, options: dict | None = None):
        """The Ipopt nlpsol for these options, built once and cached (``solver_builds``)."""
        opts = {"ipopt.tol": 1e-10, "ipopt.print_level": 0, "print_time": False,
                "ipopt.linear_solver": "mumps", "ipopt.bound_relax_factor": 0.0,
                "ipopt.honor_original_bounds": "yes", "ipopt.max_iter": 500,
                "ipopt.mu_strategy": "adaptive", "ipopt.sb": "yes",
                # never stop at an "acceptable" point: only Solve_Succeeded is an optimum
                "ipopt.acceptable_iter": 0}
        for key, value in (self.problem.solver.ipopt or {}).items():
            opts[f"ipopt.{key}"] = value
        for key, value in (options or {}).items():
            opts[key] = value
        key = tuple(sorted((k, repr(v)) for k, v in opts.items())) + (
            ("monitor", self.attach_monitor),)
        if key not in self._solvers:
            # progress lines and Ctrl-C through Ipopt's intermediate callback (one Function
            # per NLP, attached to every solver; rotornlp.ipopt_monitor)
            if self.attach_monitor:
                opts["iteration_callback"] = self.monitor
            self._solvers[key] = ca.nlpsol("sand", "ipopt", self.nlp, opts)
        return self._solvers[key]

    #: attach the IpoptMonitor to the solvers built (False only to measure its cost:
    #: rotornlp.bench ipopt_callback; without it there are no progress lines and Ctrl-C
    #: inside Ipopt is reported by CasADi as a failed solve)
    attach_monitor = True

    @property
    def monitor(self) -> IpoptMonitor:
        """The intermediate-callback Function of this NLP (built once)."""
        if getattr(self, "_monitor", None) is None:
            self._monitor = IpoptMonitor(int(self.nlp["x"].numel()), int(self.nlp["g"].numel()),
                                         int(self.nlp["p"].numel()))
        return self._monitor

    @property
    def solver_builds(self) -> int:
        """How many Ipopt solver objects have been built (one per distinct option set)."""
        return len(self._solvers)

    def solve(self, w0, options: dict | None = None, lbw=None, ubw=None, lam_g0=None,
              lam_x0=None, progress=None) -> OptimizationResult:
        """Ipopt from w0 (scaled unknowns). With ``lam_g0`` and ``lam_x0`` (the multipliers
        of a previous solve of this same NLP) a primal-dual warm start (WARM_START_OPTIONS).
        ``progress``: a function printing one line per Ipopt iteration (IpoptMonitor).
        Ctrl-C stops Ipopt at its next iteration and raises KeyboardInterrupt."""
        t0 = time.perf_counter()
        if self.constant_blocks:
            values = np.array(self.constant_function(w0)).ravel()
            offset = 0
            for block in self.constant_blocks:
                k = int(np.size(block.lower))
                v = values[offset: offset + k]
                offset += k
                if np.any(v < block.lower - 1e-9) or np.any(v > block.upper + 1e-9):
                    # bad input, not a solver failure: the fixed design (or a fixed rotor
                    # speed) already breaks a limit that no free variable can change
                    raise ProblemError(
                        constraint_path(block.name),
                        f"violated by the fixed design and operating point ({block.name} = "
                        f"{_worst(v, block):.6g} against [{np.min(block.lower):g}, "
                        f"{np.max(block.upper):g}] in NLP units) and no free design variable "
                        f"changes it")
        if lbw is None or ubw is None:
            lbw, ubw = self.bounds()
        warm = lam_g0 is not None and lam_x0 is not None
        solver = self.solver({**self.WARM_START_OPTIONS, **(options or {})} if warm
                             else options)
        t_setup = time.perf_counter()
        inputs = {"x0": w0, "p": self.parameter_values, "lbx": lbw, "ubx": ubw,
                  "lbg": self.lbg, "ubg": self.ubg}
        if warm:
            inputs.update(lam_g0=lam_g0, lam_x0=lam_x0)
        sol = self.monitor.interruptible(lambda: solver(**inputs), progress,
                                         (self.lbg, self.ubg))
        t_solve = time.perf_counter()
        stats = solver.stats()
        iterations = stats.get("iterations") or {}
        history = [{key: float(iterations[key][i]) for key in iterations}
                   for i in range(len(iterations.get("obj", [])))]
        w = np.array(sol["x"]).ravel()
        lam_g = np.array(sol["lam_g"]).ravel()
        lam_x = np.array(sol["lam_x"]).ravel()
        kkt = certificate(self, w, lam_g, lam_x, lbw, ubw)
        f, g, objective = (np.array(v).ravel() for v in self.functions(w))
        design = self.numeric_design(w)
        states = {name: w[self.offsets[name][0]: self.offsets[name][1]] * self.z_scales[name]
                  for name in self.condition_names}
        return_status = stats.get("return_status", "unknown")
        success = bool(stats.get("success", False)) and return_status == "Solve_Succeeded"
        if success:
            status = "optimal"
        elif "Infeasible" in return_status:
            status = "infeasible"
        else:
            status = "failed"
        return OptimizationResult(
            status=status, return_status=return_status, success=success,
            iterations=int(stats.get("iter_count", -1)), w=w, lam_g=lam_g, lam_x=lam_x,
            objective=float(objective[0]), design=design, states=states, kkt=kkt,
            constraints=self.constraint_report(w, lam_g),
            timing={"build_s": self.build_time, "setup_s": t_setup - t0,
                    "solve_s": t_solve - t_setup},
            history=history, rotor_speeds=self.numeric_speeds(w),
        )

    def numeric_design(self, w) -> BladeDesign:
        d = np.asarray(w[: self.n_design]) * self.d_scale
        design = design_with_free(self.problem, self.base, d)
        values = {}
        for name in DESIGN_ORDER:
            v = design.group(name)
            values[name] = ply_angle_value(v) if name == "ply_angle" else np.asarray(
                v, dtype=float)
        return BladeDesign(**values)

    def constraint_report(self, w, lam_g) -> dict:
        """Per inequality block: worst value (unscaled), limit, active flag."""
        g = np.array(self.functions(w)[1]).ravel()
        out = {}
        offset = 0
        for block in self.blocks:
            k = int(np.size(block.lower))
            rows = slice(offset, offset + k)
            offset += k
            if block.kind == "equality":
                continue
            gv = g[rows]
            lam = lam_g[rows]
            upper_gap = block.upper - gv
            lower_gap = gv - block.lower
            gap = np.minimum(upper_gap, lower_gap)
            worst = int(np.argmin(gap))
            out[block.name] = {
                "value": float(gv[worst] * block.scale[worst]),
                "scaled_value": float(gv[worst]),
                "limit": block.limit,
                "margin_scaled": float(gap[worst]),
                "active": bool(np.any(np.abs(lam) > 1e-8) or gap[worst] < 1e-7),
                "description": block.description,
            }
            if block.row_labels:
                out[block.name]["where"] = block.row_labels[worst]
                out[block.name]["active_rows"] = int(np.sum((np.abs(lam) > 1e-8) |
                                                            (gap < 1e-7)))
            if block.labels is not None:
                out[block.name]["location"] = block.labels[worst]
        return out
