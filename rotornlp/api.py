"""The public Python API: edit a problem, solve it, look at the result (re-exported by rotornlp).

    import rotornlp
    rotor = rotornlp.load("problems/xv15.yaml")          # RotorProblem
    rotor.set_study("ply")                                 # ply | ply_twist | all
    rotor["objective.weights.hover"] = 0.7                 # any dotted path, as --set
    rotor.bound("ply_angle", -30, 30)                      # YAML units (deg, m, kg/m)
    optimum = rotor.optimize()                             # Result (the fields of result.json)
    optimum.kkt["scaled"]; optimum.plot_elastic_twist()
    again = rotor.optimize(warm_start=optimum)             # primal-dual warm start
    baseline = rotor.analyze()                             # fixed design, Newton

Editing. ``RotorProblem`` holds the raw YAML document (the units of the file: ``*_deg``,
``rpm``, ...). Every edit (``set``, ``override``, ``free``, ``fix``, ``bound``, ``set_study``)
is validated at once by ``rotornlp.problem.load_problem``; a bad edit raises
``rotornlp.errors.ProblemError(path, message)`` and leaves the problem as it was. Paths are
those of ``python -m rotornlp.solve --set`` (``rotornlp.problem.set_path``).

Graphs are rebuilt only when the structure changes. Two keys decide (``model_key`` and
``nlp_key``, computed from the validated Problem): the RotorModel (condition graphs) depends
on everything but the objective, the constraint limits, the design bounds and the design
values; the SAND NLP (rotornlp.nlp.SandProblem and its cached Ipopt solvers) in addition on
which design groups are free, the values of the fixed ones and which constraints exist, but
not on the weights, the trim targets (C_T/sigma, collective), the limits or the bounds, which
are NLP parameters or right-hand sides (``SandProblem.update``). ``build_counts`` counts the
builds. The analysis (rotornlp.analysis) builds its Newton residual for each design, as the
command line does; only the RotorModel is reused.

Warm start. ``optimize(warm_start=result)`` restarts Ipopt from the result's unknowns and
multipliers when the result comes from an NLP of the same structure (any weights, bounds,
limits, targets); otherwise (another study, a loaded result.json) it starts from the result's
design (its free groups; the fixed ones are the problem's) with the condition states solved
by Newton from the result's states. ``analyze(warm_start=result)`` starts Newton from the
result's condition states.

Results. ``Result.data`` has the fields of result.json: the command line
(``python -m rotornlp.solve``, rotornlp.run) is built on this API and writes
``Result.save``'s files. An analysis is ``analysis_data``; an optimization has the status,
objective, KKT certificate, design, constraints, states, conditions, blade, baseline and
improvement, ``start`` (how it was started), ``timing`` (with the builds this solve needed,
``timing["rebuilt"]``) and ``stability`` ("not checked" unless ``optimize(stability=True)``,
the command line's default: then the post-check's block, and status "unstable" for an
unstable optimum), readable as attributes (``result.status``, ``result.objective``,
``result.conditions``, ``result.kkt``, ...); ``history`` is the convergence history (Ipopt
iterations, or Newton residuals per condition); ``save(dir)`` writes result.json, report.md
and the plots exactly as the command line. In Jupyter a Result and a RotorProblem display as
tables (``_repr_html_``, ``_repr_markdown_``).

Strategies and stability. ``optimize(strategy="nested-fd" | "nested-exact",
time_limit=...)`` runs rotornlp.nested on the same SAND NLP; ``optimize(stability=True,
enforce_stability=True)`` re-solves an unstable SAND optimum with linearized eigenvalue
constraints (rotornlp.stability.constraint); ``check_report()`` is the ``--check`` text.
"""

from __future__ import annotations

import copy
import dataclasses
import html
import math
import time
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import yaml

from rotornlp.analysis import AnalysisResult, blade_summary, solve_condition
from rotornlp.blade import BladeDesign, baseline_design, design_from_dict
from rotornlp.check import check_report
from rotornlp.errors import ProblemError
from rotornlp.jsonio import jsonable
from rotornlp.model import RotorModel
from rotornlp.optimization import STRATEGIES, Optimization, printer
from rotornlp.problem import (
    DESIGN_GROUPS,
    DESIGN_NAMES,
    STUDY_PRESETS,
    apply_overrides,
    get,
    load_problem,
    read_document,
    set_path,
)
from rotornlp.result import Result, analysis_data, load_result

__all__ = ["RotorProblem", "Result", "load", "load_result", "analysis_data", "model_key",
           "nlp_key", "DESIGN_PATHS", "STRATEGIES"]

#: Document path of the baseline value of each design group (what ``fix(value=...)`` sets).
DESIGN_PATHS = {
    "ply_angle": "section.layup.ply_angle_deg",
    "twist": "blade.twist",
    "box_width": "section.box.width_m",
    "box_height": "section.box.height_m",
    "wall_thickness_horizontal": "section.box.wall_thickness_horizontal_m",
    "wall_thickness_vertical": "section.box.wall_thickness_vertical_m",
    "nonstructural_mass": "section.nonstructural_mass_kg_m",
}
#: Document key under design.bounds of each group (units of the YAML: deg for angles).
BOUND_KEYS = {name: key for name, key, _, _ in DESIGN_GROUPS}
#: The result.json design-block key of each group.
RESULT_DESIGN_KEYS = {"ply_angle": "ply_angle_deg", "twist": "twist_deg",
                      **{n: BOUND_KEYS[n] for n in DESIGN_NAMES if n not in ("ply_angle",
                                                                            "twist")}}


# ---------------------------------------------------------------------------------------------
# structure keys
# ---------------------------------------------------------------------------------------------
def _freeze(value):
    """A hashable, exactly comparable image of a Problem part (dataclasses, arrays, maps)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value).__name__,
                tuple((f.name, _freeze(getattr(value, f.name))) for f in dataclasses.fields(value)))
    if isinstance(value, Mapping):
        return tuple(sorted((str(k), _freeze(v)) for k, v in value.items()))
    if isinstance(value, np.ndarray):
        return ("array", value.shape, tuple(np.asarray(value, dtype=float).ravel().tolist()))
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


# Problem fields the condition graphs (RotorModel) do not depend on: names, the objective, the
# constraint limits, the design (values come in as the design argument) and its baseline
# arrays. The skin clearance is read by the blade model, the analysis options by Newton.
_NOT_IN_MODEL = ("name", "source", "document", "objective", "constraints", "design", "solver",
                 "twist", "twist_table", "twist_reference_weights", "box_width", "box_height",
                 "wall_thickness_horizontal", "wall_thickness_vertical", "nonstructural_mass")


def _model_fields(problem) -> dict:
    fields = {f.name: getattr(problem, f.name) for f in dataclasses.fields(problem)
              if f.name not in _NOT_IN_MODEL}
    fields["layup"] = dataclasses.replace(problem.layup, ply_angle=None)
    fields["box_clearance"] = problem.constraints.box_clearance
    fields["analysis"] = (problem.solver.analysis_tol, problem.solver.analysis_max_iter)
    return fields


def model_key(problem) -> tuple:
    """What the RotorModel of ``problem`` depends on (equal keys: the same graphs)."""
    return _freeze(_model_fields(problem))


def nlp_key(problem) -> tuple:
    """What the SAND NLP graph of ``problem`` depends on (equal keys: ``SandProblem.update``
    suffices). Not in it: weights, trim targets, constraint limits, design bounds, the starting
    values of the free groups, Ipopt options (rotornlp.nlp module docstring)."""
    fields = _model_fields(problem)
    fields.pop("analysis")
    fields["conditions"] = tuple(dataclasses.replace(c, ct_sigma=None, collective=None)
                                 for c in problem.conditions)
    fields["twist_reference_weights"] = problem.twist_reference_weights
    fields["free"] = tuple((v.name, v.free, v.size) for v in problem.design.variables)
    fields["fixed_values"] = tuple((v.name, v.initial) for v in problem.design.variables
                                   if not v.free)
    c = problem.constraints
    fields["constraints"] = dataclasses.replace(
        c, blade_mass_max=c.blade_mass_max is not None,
        autorotational_inertia_min=c.autorotational_inertia_min is not None,
        thin_wall_ratio_max=c.thin_wall_ratio_max is not None,
        tsai_wu_max=c.tsai_wu_max is not None, alpha_075_max=tuple(sorted(c.alpha_075_max)),
        alpha_max=tuple(sorted(c.alpha_max)))
    return _freeze(fields)


# ---------------------------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------------------------
def _group_names(names) -> list[str]:
    out = []
    for name in names:
        if name not in DESIGN_NAMES:
            raise ProblemError("design", f"unknown design variable {name!r} "
                               f"(known: {', '.join(DESIGN_NAMES)})")
        out.append(name)
    return out




# ---------------------------------------------------------------------------------------------
# RotorProblem
# ---------------------------------------------------------------------------------------------
class RotorProblem(Optimization):
    """An editable problem with its cached CasADi graphs (see the module docstring)."""

    def __init__(self, document: Mapping, source: str | None = None):
        self.source = source
        self._doc = None
        self._problem = None
        self._model = self._model_key = None
        self._sand = self._sand_key = None
        self._baseline_cache: dict = {}
        self._counts = {"model": 0, "nlp": 0, "solver_before": 0}
        self.set_document(document)

    @classmethod
    def from_problem(cls, problem) -> RotorProblem:
        """A RotorProblem around an already validated rotornlp.problem.Problem (e.g. from
        ``load_problem``): the Problem object itself is solved until the first edit, which
        re-validates from its document (``problem.document``) and drops any change made to
        the Problem object outside it."""
        rotor = cls(problem.document, problem.source)
        rotor._problem = problem
        return rotor

    def check_report(self) -> str:
        """The baseline blade per element and its totals against the limits, the conditions
        and the design variables: the text of ``python -m rotornlp.solve --check``
        (rotornlp.check.check_report); nothing is solved."""
        return check_report(self._problem)

    # ---- document --------------------------------------------------------------------------
    def set_document(self, document: Mapping) -> RotorProblem:
        """Replace the whole document (validated; the graphs stay if the structure allows)."""
        doc = copy.deepcopy(dict(document))
        problem = load_problem(doc, source=self.source)
        self._doc, self._problem = doc, problem
        return self

    @property
    def document(self) -> dict:
        """A copy of the raw YAML document (file units)."""
        return copy.deepcopy(self._doc)

    @property
    def problem(self):
        """The validated rotornlp.problem.Problem (SI)."""
        return self._problem

    @property
    def name(self) -> str:
        return self._problem.name

    def get(self, path: str):
        """The value at a dotted path of the document, in the file's units."""
        return copy.deepcopy(get(self._doc, path))

    def set(self, path: str, value) -> RotorProblem:
        """Set one value by its dotted path (validated at once)."""
        return self.update({path: value})

    def update(self, values: Mapping) -> RotorProblem:
        """Set several paths at once, validated together: {path: value}."""
        doc = copy.deepcopy(self._doc)
        for path, value in values.items():
            set_path(doc, path, copy.deepcopy(value))
        return self.set_document(doc)

    def override(self, *items: str) -> RotorProblem:
        """``path=value`` strings exactly as ``--set`` (values parsed as YAML)."""
        return self.set_document(apply_overrides(self._doc, items))

    def __getitem__(self, path: str):
        return self.get(path)

    def __setitem__(self, path: str, value) -> None:
        self.set(path, value)

    def copy(self) -> RotorProblem:
        """An independent copy (no shared graphs)."""
        return RotorProblem(self._doc, self.source)

    def to_yaml(self, path=None) -> str:
        """The document as YAML text (written to ``path`` if given)."""
        text = yaml.safe_dump(self._doc, sort_keys=False)
        if path is not None:
            Path(path).write_text(text)
        return text

    # ---- design variables ------------------------------------------------------------------
    @property
    def study(self) -> str:
        return self._problem.design.study

    @property
    def free_variables(self) -> tuple[str, ...]:
        return tuple(v.name for v in self._problem.design.variables if v.free)

    def _free_set_into(self, doc: dict, free: set) -> None:
        design = doc.setdefault("design", {})
        preset = next((name for name, groups in STUDY_PRESETS.items() if set(groups) == free),
                      None)
        if preset is not None:
            design["study"] = preset
            design.pop("free", None)
        else:
            design["study"] = "custom"
            design["free"] = {g: g in free for g in DESIGN_NAMES}

    def set_study(self, study: str) -> RotorProblem:
        """ply | ply_twist | all (or custom with the current free set)."""
        if study == "custom":
            doc = copy.deepcopy(self._doc)
            doc.setdefault("design", {})["study"] = "custom"
            doc["design"]["free"] = {g: g in self.free_variables for g in DESIGN_NAMES}
            return self.set_document(doc)
        if study not in STUDY_PRESETS:
            raise ProblemError("design.study", f"unknown study {study!r} "
                               f"(known: {', '.join(STUDY_PRESETS)}, custom)")
        doc = copy.deepcopy(self._doc)
        self._free_set_into(doc, set(STUDY_PRESETS[study]))
        return self.set_document(doc)

    def free(self, *names: str, lower=None, upper=None) -> RotorProblem:
        """Make design groups free (with bounds ``lower``/``upper`` in file units, optional if
        the file has them). The study becomes the preset with that free set, or custom."""
        names = _group_names(names)
        doc = copy.deepcopy(self._doc)
        self._free_set_into(doc, set(self.free_variables) | set(names))
        if lower is not None or upper is not None:
            for name in names:
                self._bound_into(doc, name, lower, upper)
        return self.set_document(doc)

    def fix(self, *names: str, value=None) -> RotorProblem:
        """Fix design groups; ``value`` (file units: deg, m, kg/m; a number or one value per
        element, or a Result whose design to take) becomes their baseline value."""
        names = _group_names(names)
        doc = copy.deepcopy(self._doc)
        self._free_set_into(doc, set(self.free_variables) - set(names))
        if value is not None:
            for name in names:
                self._value_into(doc, name, value)
        return self.set_document(doc)

    def set_design_value(self, name: str, value) -> RotorProblem:
        """Set the baseline (starting) value of one design group without freeing or fixing it
        (file units, or a Result to take it from)."""
        (name,) = _group_names([name])
        doc = copy.deepcopy(self._doc)
        self._value_into(doc, name, value)
        return self.set_document(doc)

    def _value_into(self, doc: dict, name: str, value) -> None:
        if isinstance(value, Result):
            value = value._need("design")[RESULT_DESIGN_KEYS[name]]
        value = jsonable(value)
        if name == "twist":
            values = np.atleast_1d(np.asarray(value, dtype=float))
            problem = self._problem
            if values.shape != (problem.n_elements,):
                raise ProblemError("blade.twist",
                                   f"give one twist value (deg) per element "
                                   f"({problem.n_elements})")
            mids = (np.asarray(problem.element_midpoints) / problem.radius).tolist()
            # a table with the values at the element midpoints (what the model uses), held
            # flat to the ends, and the 0 at r/R = 0.75 the file format asks for (the twist
            # is relative to 0.75R); only the midpoint values enter the model
            r_R, deg = [0.0, *mids, 1.0], [values[0], *values.tolist(), values[-1]]
            if 0.75 not in mids:
                k = int(np.searchsorted(r_R, 0.75))
                r_R.insert(k, 0.75)
                deg.insert(k, 0.0)
            set_path(doc, DESIGN_PATHS[name], {"r_R": r_R, "deg": deg})
        else:
            set_path(doc, DESIGN_PATHS[name], value)

    def bound(self, name: str, lower, upper) -> RotorProblem:
        """Bounds of a design group in file units (deg for angles): numbers, or one value per
        element for the per-element groups."""
        doc = copy.deepcopy(self._doc)
        self._bound_into(doc, _group_names([name])[0], lower, upper)
        return self.set_document(doc)

    @staticmethod
    def _bound_into(doc: dict, name: str, lower, upper) -> None:
        path = f"design.bounds.{BOUND_KEYS[name]}"
        try:
            old = get(doc, path)
        except ProblemError:
            old = None
        if lower is None or upper is None:
            if isinstance(old, list):
                lower = old[0] if lower is None else lower
                upper = old[1] if upper is None else upper
            elif isinstance(old, dict):
                lower = old.get("lower") if lower is None else lower
                upper = old.get("upper") if upper is None else upper
            else:
                raise ProblemError(path, "give both lower and upper (no bounds in the file)")
        lower, upper = jsonable(lower), jsonable(upper)
        if isinstance(lower, list) or isinstance(upper, list):
            set_path(doc, path, {"lower": lower, "upper": upper})
        else:
            set_path(doc, path, [lower, upper])

    def bounds(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of a design group in file units (deg for angles)."""
        (name,) = _group_names([name])
        var = self._problem.design.variable(name)
        factor = 180.0 / math.pi if name in ("ply_angle", "twist") else 1.0
        return np.asarray(var.lower) * factor, np.asarray(var.upper) * factor

    # ---- graphs ----------------------------------------------------------------------------
    @property
    def build_counts(self) -> dict:
        """How many times the RotorModel, the SAND NLP graph and Ipopt solvers were built."""
        solvers = self._counts["solver_before"] + (self._sand.solver_builds if self._sand
                                                   else 0)
        return {"model": self._counts["model"], "nlp": self._counts["nlp"], "solver": solvers}

    def model(self) -> RotorModel:
        """The RotorModel of the current problem (rebuilt only when ``model_key`` changes)."""
        key = model_key(self._problem)
        if self._model is None or key != self._model_key:
            self._model = RotorModel(self._problem)
            self._model_key = key
            self._counts["model"] += 1
        return self._model

    def sand(self, linear_design_rows: int = 0):
        """The SandProblem of the current problem: rebuilt when ``nlp_key`` or the number of
        ``linear_design_rows`` (rows reserved for the stability constraint,
        rotornlp.stability.constraint.ROWS when enforcing) changes, otherwise updated in
        place (weights, targets, limits, bounds)."""
        from rotornlp.nlp import SandProblem

        model = self.model()
        key = (nlp_key(self._problem), int(linear_design_rows))
        if self._sand is None or key != self._sand_key:
            if self._sand is not None:
                self._counts["solver_before"] += self._sand.solver_builds
            self._sand = SandProblem(self._problem, model,
                                     linear_design_rows=int(linear_design_rows))
            self._sand_key = key
            self._counts["nlp"] += 1
        elif self._sand.problem is not self._problem or self._sand.model is not model:
            self._sand.update(self._problem, model)
        return self._sand

    # ---- solving ---------------------------------------------------------------------------
    def design_of(self, design=None) -> BladeDesign:
        """``design`` as a BladeDesign (SI) of this problem: None (the baseline), a Result,
        a result.json 'design' dict or a BladeDesign. ProblemError("design", ...) if a
        design dict does not fit the problem."""
        return self._design(design)

    def _design(self, design) -> BladeDesign:
        if design is None:
            return baseline_design(self._problem)
        if isinstance(design, BladeDesign):
            return design
        if isinstance(design, Result):
            if design.design_values is not None:
                return design.design_values
            design = design._need("design")
        if isinstance(design, Mapping):
            try:
                return design_from_dict(self._problem, design)
            except (KeyError, ValueError, TypeError) as exc:
                raise ProblemError("design", f"design block is invalid: {exc}") from None
        raise TypeError(f"expected a Result, a design dict or a BladeDesign, got "
                        f"{type(design).__name__}")

    def _analysis(self, design: BladeDesign, initial_states=None, history=None,
                  progress=False) -> AnalysisResult:
        say = printer(progress)
        model = self.model()
        t0 = time.perf_counter()
        props = model.blade.properties(design)
        t_build = time.perf_counter()
        conditions = {}
        for name, cm in model.conditions.items():
            z0 = None
            if initial_states and name in initial_states:
                z0 = np.asarray(initial_states[name], dtype=float)
                if z0.shape != (cm.layout.n_states,) or not np.all(np.isfinite(z0)):
                    z0 = None

            def callback(s, iteration, norm, _name=name):
                if history is not None:
                    history.append({"condition": _name, "continuation": float(s),
                                    "iteration": int(iteration), "residual_norm": float(norm)})
                if say:
                    say(f"  {_name}: Newton iteration {iteration:2d}  ||R||_inf (scaled) = "
                        f"{norm:.3e}")

            conditions[name] = solve_condition(model, name, design, props, z0=z0,
                                               callback=callback)
        converged = all(c.converged for c in conditions.values())
        objective = None
        if converged:
            weights = self._problem.objective.weights
            objective = float(sum(float(weights.get(n, 0.0)) * c.outputs["metric"]
                                  for n, c in conditions.items()))
        t_end = time.perf_counter()
        return AnalysisResult(design=design, conditions=conditions,
                              blade=blade_summary(model, props), objective=objective,
                              converged=converged,
                              timing={"build_s": t_build - t0, "solve_s": t_end - t_build,
                                      "total_s": t_end - t0})

    def _analysis_data(self, analysis: AnalysisResult) -> dict:
        return analysis_data(self._problem, analysis)

    def _baseline_key(self):
        design = baseline_design(self._problem)
        return design, (model_key(self._problem), _freeze(design.as_dict()))

    def _baseline_analysis(self, history: list | None = None, sand=None) -> AnalysisResult:
        """The analysis of the baseline design, cached while the model and design stay.
        ``sand``: a SandProblem of this problem whose Newton on its own rows and Jacobian
        (SandProblem.newton_analysis, from the rigid-blade guesses) is tried first."""
        design, key = self._baseline_key()
        if key not in self._baseline_cache:
            record: list = []
            analysis = None
            if sand is not None:
                def callback(name, iteration, norm):
                    record.append({"condition": name, "continuation": 1.0,
                                   "iteration": int(iteration), "residual_norm": float(norm)})

                props = sand.model.blade.properties(design)
                guesses = {n: cm.initial_guess(props.structure)
                           for n, cm in sand.model.conditions.items()}
                analysis = sand.newton_analysis(design, guesses, callback)
            if analysis is None or not analysis.converged:
                record = []
                analysis = self._analysis(design, history=record)
            self._baseline_cache = {key: (analysis, record)}
        cached, record = self._baseline_cache[key]
        if history is not None:
            history.extend(record)
        if self._problem.objective.weights and cached.converged:
            weights = self._problem.objective.weights
            cached.objective = float(sum(float(weights.get(n, 0.0)) * c.outputs["metric"]
                                         for n, c in cached.conditions.items()))
        return cached

    def analyze(self, design=None, warm_start: Result | None = None,
                progress: bool = False) -> Result:
        """Steady state of every condition at ``design`` (None: the baseline; a Result, a
        result.json design dict or a BladeDesign). ``warm_start``: a Result whose condition
        states start Newton (default: the rigid-blade momentum guess); with the Result of a
        stored optimum as both (``analyze(stored, warm_start=stored)``, the command line's
        ``--analysis --design-from``) Newton confirms that very equilibrium. ``progress``:
        True prints Newton's residual per iteration on stdout, a text stream (e.g.
        sys.stderr) prints it there."""
        t0 = time.perf_counter()
        history: list = []
        if design is None and warm_start is None and not progress:
            analysis = self._baseline_analysis(history)
            design = analysis.design
        else:
            design = self._design(design)
            states = warm_start.states if warm_start is not None else None
            analysis = self._analysis(design, states, history, progress)
        data = self._analysis_data(analysis)
        data["timing"]["total_s"] = time.perf_counter() - t0
        # the baseline design for the plots' overlays (no second analysis)
        base = {"design": baseline_design(self._problem).as_dict()}
        return Result(data, history, design=design,
                      states={n: s.z for n, s in analysis.conditions.items()},
                      baseline=base)

    def at_rotor_speed(self, rpm: Mapping[str, float]) -> RotorProblem:
        """A copy with the rotor speed of the named conditions fixed at ``rpm`` (condition ->
        rpm) and no free rotor speed: trim ``ct_sigma`` keeps C_T/sigma, trim ``thrust``
        keeps the thrust (N) the original held."""
        doc = self.document
        for name, value in rpm.items():
            entry = doc["conditions"][name]
            entry.pop("omega_rad_s", None)
            entry["rpm"] = float(value)
            condition = self._problem.condition(name)
            if condition.trim == "thrust":
                entry.pop("ct_sigma", None)
                entry["thrust_N"] = float(condition.thrust)
        if isinstance(doc.get("design", {}).get("rotor_speed"), dict):
            doc["design"]["rotor_speed"]["free"] = []
        return RotorProblem(doc, self.source)

    def table(self) -> list[tuple[str, str]]:
        p = self._problem
        rows = [("problem", f"{p.name} ({self.source or 'in memory'})"),
                ("study", f"{p.design.study}: {p.n_design} free variable(s) "
                          f"({', '.join(self.free_variables) or 'none'})")]
        for name in self.free_variables:
            lower, upper = self.bounds(name)
            unit = {"ply_angle": "deg", "twist": "deg", "nonstructural_mass": "kg/m"}.get(name, "m")
            rows.append((f"bounds {name}", f"[{np.min(lower):.4g}, {np.max(upper):.4g}] {unit}"))
        rows.append(("objective", " + ".join(f"{w:g} {p.condition(n).metric}({n})"
                                             for n, w in p.objective.weights.items())))
        for c in p.conditions:
            target = (f"C_T/sigma {c.ct_sigma:g}" if c.trim == "ct_sigma"
                      else f"thrust {c.thrust:.0f} N" if c.trim == "thrust"
                      else f"collective {math.degrees(c.collective):g} deg")
            rows.append((f"condition {c.name}", f"{c.rpm:g} rpm, V {c.airspeed:.1f} m/s, "
                                                f"h {c.altitude:.0f} m, {target}"))
        k = p.constraints
        limits = []
        if k.blade_mass_max is not None:
            limits.append(f"mass <= {k.blade_mass_max:g} kg")
        if k.autorotational_inertia_min is not None:
            limits.append(f"I_A >= {k.autorotational_inertia_min:g} kg m^2")
        if k.thin_wall_ratio_max is not None:
            limits.append(f"thin wall <= {k.thin_wall_ratio_max:g}")
        for n, a in k.alpha_075_max.items():
            limits.append(f"alpha_0.75({n}) <= {math.degrees(a):g} deg")
        for n, a in k.alpha_max.items():
            limits.append(f"alpha({n}) <= {math.degrees(a):g} deg along the span")
        if k.tsai_wu_max is not None:
            limits.append(f"Tsai-Wu <= {k.tsai_wu_max:g}")
        rows.append(("constraints", "; ".join(limits) or "none"))
        rows.append(("inflow states", str(p.inflow.radial_states)))
        counts = self.build_counts
        rows.append(("graphs built", f"model {counts['model']}, NLP {counts['nlp']}, "
                                     f"Ipopt solvers {counts['solver']}"))
        return rows

    def _repr_markdown_(self) -> str:
        lines = ["**rotornlp problem**", "", "| | |", "|---|---|"]
        lines += [f"| {k} | {v} |" for k, v in self.table()]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        body = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                       for k, v in self.table())
        return f"<table><caption>rotornlp problem</caption><tbody>{body}</tbody></table>"

    def __repr__(self) -> str:
        return (f"<rotornlp RotorProblem {self.name}: study {self.study}, "
                f"{self._problem.n_design} free variables>")


def load(path_or_dict, overrides: Iterable[str] = ()) -> RotorProblem:
    """A RotorProblem from a YAML file (or a parsed document), with ``path=value``
    overrides as ``--set``. Bad input raises ProblemError(path, message)."""
    if isinstance(path_or_dict, (str, Path)):
        doc, source = read_document(path_or_dict), str(path_or_dict)
    elif isinstance(path_or_dict, Mapping):
        doc, source = dict(path_or_dict), None
    else:
        raise ProblemError("", f"expected a file path or a mapping, got "
                           f"{type(path_or_dict).__name__}")
    return RotorProblem(apply_overrides(doc, overrides), source)


def bench_api() -> dict:
    """Graph build against re-solves after number changes (registered in rotornlp.bench).

    XV-15, ply + twist study (13 variables): the first optimize (RotorModel, SAND graph,
    Ipopt solver, baseline analysis, solve), then a re-solve after a bound change (cold start
    from the cached baseline analysis, nothing rebuilt), after a weight change with a
    primal-dual warm start (the first one builds the warm-start Ipopt solver) and cold, and a
    second warm start; each with its Ipopt iterations."""
    out: dict = {}
    rotor = load("problems/xv15.yaml", ["design.study=ply_twist"])

    def timed(label, **kwargs):
        t0 = time.perf_counter()
        result = rotor.optimize(**kwargs)
        out[f"{label}: s"] = time.perf_counter() - t0
        out[f"{label}: Ipopt iterations"] = result.iterations
        return result

    first = timed("first solve (all builds)")
    for key in ("build_s", "setup_s", "start_analysis_s", "solve_s"):
        out[f"first solve: {key}"] = first.timing[key]
    rotor.bound("ply_angle", -40, 40)
    cold = timed("bound change, cold")
    rotor.override("objective.weights.hover=0.6", "objective.weights.cruise=0.4")
    warm = timed("weight change, warm (builds warm solver)", warm_start=cold)
    reference = timed("weight change, cold")
    rotor.override("objective.weights.hover=0.7", "objective.weights.cruise=0.3")
    again = timed("second weight change, warm", warm_start=warm)
    out["builds (model, NLP, Ipopt solvers)"] = str(tuple(rotor.build_counts.values()))
    out["all optimal and certified"] = all(r.certified() for r in (first, cold, warm,
                                                                    reference, again))
    out["warm vs cold objective, rel. diff"] = abs(warm.objective / reference.objective - 1)
    return out
