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
import json
import math
import sys
import time
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import yaml

from rotornlp.analysis import AnalysisResult, blade_summary, solve_condition
from rotornlp.blade import DESIGN_ORDER, BladeDesign, baseline_design, design_from_dict
from rotornlp.check import check_report
from rotornlp.errors import ProblemError
from rotornlp.jsonio import jsonable
from rotornlp.kkt import within
from rotornlp.limits import result_warnings
from rotornlp.model import RotorModel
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
from rotornlp.report_design import format_angles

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
# Result
# ---------------------------------------------------------------------------------------------
class Result:
    """A solve: ``data`` (the result.json dictionary), ``history`` and plotting methods.

    Every key of ``data`` reads as an attribute: status, mode, objective, conditions, design,
    blade, kkt, constraints, ipopt, baseline, improvement_percent, timing, states, message.
    """

    def __init__(self, data: dict, history: list | None = None, *, design=None, states=None,
                 sand_vectors=None, nlp_key=None, baseline=None):
        self.data = jsonable(data)
        self.history = list(history or [])
        self._design = design
        self._states = states
        self._vectors = sand_vectors  # (w, lam_g, lam_x) of the SAND NLP
        self._nlp_key = nlp_key
        self._baseline = baseline  # result.json-style dict of the baseline analysis

    def __getattr__(self, name):
        data = self.__dict__.get("data")
        if data is not None and name in data:
            return data[name]
        raise AttributeError(f"Result has no field {name!r}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.data))

    def __getitem__(self, key):
        return self.data[key]

    # ---- basic facts ---------------------------------------------------------------------
    @property
    def success(self) -> bool:
        """Converged analysis or optimal optimization (the command line's exit status 0;
        an aeroelastically "unstable" optimum is not a success)."""
        return self.data.get("status") in ("converged", "optimal")

    @property
    def iterations(self):
        """Ipopt (SAND) or SLSQP (nested) iterations of an optimization, or Newton
        iterations per condition of an analysis."""
        if self.data.get("mode") == "optimization":
            return (self.data.get("ipopt") or self.data.get("slsqp") or {}).get("iterations")
        return self.data.get("newton_iterations")

    @property
    def metrics(self) -> dict:
        """condition -> its metric (F_M or eta)."""
        return {n: c.get("metric") for n, c in self.data.get("conditions", {}).items()}

    def certified(self, stationarity=1e-6, feasibility=1e-8, complementarity=1e-8) -> bool:
        """The KKT certificate (rotornlp.kkt, independent of Ipopt) within tolerance."""
        kkt = self.data.get("kkt")
        return bool(kkt) and self.success and within(kkt, stationarity, feasibility,
                                                     complementarity)

    @property
    def design_values(self) -> BladeDesign | None:
        """The design as a BladeDesign (SI), when known."""
        return self._design

    @property
    def states(self) -> dict:
        """condition -> converged unknowns z (SI numpy arrays)."""
        if self._states is not None:
            return self._states
        stored = self.data.get("states")
        if not isinstance(stored, Mapping):
            return {}
        return {n: np.asarray([np.nan if v is None else v for v in z], dtype=float)
                for n, z in stored.items() if isinstance(z, list)}

    # ---- files -----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return copy.deepcopy(self.data)

    def to_json(self, indent: int = 2) -> str:
        return json.dumps(self.data, indent=indent)

    def save(self, out_dir) -> Path:
        """result.json, report.md and the PNG plots, as ``python -m rotornlp.solve --out``,
        written as one set (rotornlp.outdir.publish: a temporary folder beside ``out_dir``,
        put in place when complete; a failed run keeps an earlier result there and is
        written as failed_attempt.json). Returns the path of the JSON written."""
        from rotornlp.outdir import publish
        from rotornlp.report import write_plots, write_report, write_result
        from rotornlp.report_design import write_design_plot

        def write(out: Path) -> None:
            write_result(out, self.data)
            if self.mode == "analysis":
                write_report(out, self.data)
                if self.success:
                    write_plots(out, self.data)
            elif self.data.get("design"):
                # an optimum (optimal, or optimal but aeroelastically unstable): report and
                # plots; a failed solve or a time limit writes result.json only
                write_report(out, self.data)
                write_plots(out, self.data, baseline=(self._baseline or {}).get("conditions"))
            if self.data.get("design") and (self.mode != "analysis" or self.success):
                write_design_plot(out, self.data, (self._baseline or {}).get("design")
                                  if self.mode == "optimization" else None)

        return publish(Path(out_dir), self.data, write,
                       warn=lambda text: print(text, file=sys.stderr))

    # ---- display ---------------------------------------------------------------------------
    def table(self) -> list[tuple[str, str]]:
        """(quantity, value) rows of the summary shown in Jupyter."""
        d = self.data
        rows = [("status", str(d.get("status"))), ("mode", str(d.get("mode")))]
        if d.get("objective") is not None:
            label = ("objective K1 F_M + K2 eta" if self.success else
                     "objective K1 F_M + K2 eta (unstable optimum)"
                     if d.get("status") == "unstable" else
                     "objective at the last iterate (not a result)")
            rows.append((label, f"{d['objective']:.6f}"))
        base = d.get("baseline")
        if base and base.get("objective") is not None:
            rows.append(("baseline objective", f"{base['objective']:.6f}"))
        if d.get("improvement_percent") is not None:
            rows.append(("improvement", f"{d['improvement_percent']:+.3f} %"))
        for name, cond in d.get("conditions", {}).items():
            if "figure_of_merit" in cond:
                rows.append((f"{name}: figure of merit F_M", f"{cond['figure_of_merit']:.5f}"))
            if "eta" in cond:
                rows.append((f"{name}: axial efficiency eta", f"{cond['eta']:.5f}"))
            rows.append((f"{name}: collective at 0.75R", f"{cond['collective_deg']:.3f} deg"))
            rows.append((f"{name}: alpha at 0.75R", f"{cond['alpha_075_deg']:.3f} deg"))
            rows.append((f"{name}: tip elastic twist", f"{cond['tip_elastic_twist_deg']:.3f} deg"))
        design = d.get("design")
        if design:
            rows.append(("ply angle", f"{format_angles(design['ply_angle_deg'], 4)} deg"))
        blade = d.get("blade")
        if blade:
            rows.append(("blade mass", f"{blade['mass_kg']:.3f} kg"))
            rows.append(("autorotational inertia",
                         f"{blade['autorotational_inertia_kg_m2']:.3f} kg m^2"))
        active = [n for n, c in (d.get("constraints") or {}).items() if c.get("active")]
        if d.get("mode") == "optimization" and d.get("design"):
            rows.append(("active constraints", ", ".join(active) or "none"))
        kkt = d.get("kkt")
        if kkt:
            s = kkt["scaled"]
            rows.append(("KKT (scaled): stationarity / infeasibility / complementarity",
                         " / ".join("n/a" if s.get(k) is None else f"{s[k]:.2e}" for k in
                                    ("stationarity", "primal_infeasibility",
                                     "complementarity"))))
        stability = d.get("stability")
        if isinstance(stability, Mapping):
            worst = max((e["max_real_part"] for e in stability.values()
                         if isinstance(e, Mapping) and "max_real_part" in e), default=None)
            rows.append(("aeroelastic stability",
                         ("stable" if stability.get("stable") else "UNSTABLE") +
                         ("" if worst is None else f" (largest real part {worst:+.5f} 1/s)")))
        elif stability is not None:
            rows.append(("aeroelastic stability", str(stability)))
        if self.iterations is not None:
            rows.append(("iterations", str(self.iterations)))
        timing = d.get("timing") or {}
        if timing.get("total_s") is not None:
            rows.append(("time", f"{timing['total_s']:.2f} s"))
        if d.get("message"):
            rows.append(("message", str(d["message"])))
        return rows

    def _repr_markdown_(self) -> str:
        title = f"**rotornlp {self.data.get('mode')}: {self.data.get('problem', '')}**"
        lines = [title, "", "| quantity | value |", "|---|---|"]
        lines += [f"| {k} | {v} |" for k, v in self.table()]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        body = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                       for k, v in self.table())
        title = html.escape(f"rotornlp {self.data.get('mode')}: {self.data.get('problem', '')}")
        return (f"<table><caption>{title}</caption><thead><tr><th>quantity</th><th>value</th>"
                f"</tr></thead><tbody>{body}</tbody></table>")

    def __repr__(self) -> str:
        obj = self.data.get("objective")
        text = f"{obj:.6f}" if isinstance(obj, float) else "n/a"
        return (f"<rotornlp Result {self.data.get('mode')} {self.data.get('status')}: "
                f"objective {text}>")

    # ---- plots -----------------------------------------------------------------------------
    @staticmethod
    def _axes(ax):
        if ax is not None:
            return ax
        import matplotlib.pyplot as plt

        return plt.subplots(figsize=(6, 3.6))[1]

    def _need(self, key):
        if not self.data.get(key):
            raise ValueError(f"this result has no '{key}' (status {self.data.get('status')})")
        return self.data[key]

    def _midpoints(self):
        return self._need("blade")["r_R"]

    def plot_twist(self, ax=None):
        """Built-in twist relative to 0.75R (deg) per element, with the baseline's."""
        ax = self._axes(ax)
        r = self._midpoints()
        ax.plot(r, self._need("design")["twist_deg"], "-o", ms=3, label=self.mode)
        base = (self._baseline or {}).get("design")
        if base:
            ax.plot(r, base["twist_deg"], "--", label="baseline")
        ax.set_xlabel("r/R")
        ax.set_ylabel("built-in twist (deg, nose-up)")
        ax.grid(alpha=0.3)
        ax.legend()
        return ax

    def _spanwise(self, key, ykey, ylabel, ax):
        ax = self._axes(ax)
        for name, cond in self._need("conditions").items():
            ax.plot(cond[key]["r_R"], cond[key][ykey], "-", label=name)
            base = ((self._baseline or {}).get("conditions") or {}).get(name)
            if base and self.mode == "optimization":
                ax.plot(base[key]["r_R"], base[key][ykey], "--", label=f"{name} baseline")
        ax.set_xlabel("r/R")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend()
        return ax

    def plot_elastic_twist(self, ax=None):
        """Elastic twist along the blade (deg, nose-up) per condition (paper Figs. 10-11)."""
        return self._spanwise("elastic_twist", "deg", "elastic twist (deg, nose-up)", ax)

    def plot_inflow(self, ax=None):
        """Induced inflow lambda (positive down) per condition (paper Figs. 8-9)."""
        return self._spanwise("inflow", "lambda", "induced inflow lambda", ax)

    def plot_box(self, axes=None):
        """Box width and height (mm) and wall thicknesses (mm) per element, with the baseline."""
        import matplotlib.pyplot as plt

        if axes is None:
            axes = plt.subplots(1, 2, figsize=(10, 3.6))[1]
        r = self._midpoints()
        design = self._need("design")
        base = (self._baseline or {}).get("design")
        panels = ((("box_width_m", "width"), ("box_height_m", "height")),
                  (("wall_thickness_horizontal_m", "t_h"), ("wall_thickness_vertical_m", "t_v")))
        for ax, keys in zip(axes, panels, strict=True):
            for key, label in keys:
                line = ax.plot(r, 1e3 * np.asarray(design[key]), "-o", ms=3, label=label)[0]
                if base and self.mode == "optimization":
                    ax.plot(r, 1e3 * np.asarray(base[key]), "--", color=line.get_color(),
                            label=f"{label} baseline")
            ax.set_xlabel("r/R")
            ax.set_ylabel("mm")
            ax.grid(alpha=0.3)
            ax.legend()
        axes[0].set_title("box outer dimensions")
        axes[1].set_title("wall thicknesses")
        return axes

    def plot_convergence(self, ax=None):
        """Ipopt: primal and dual infeasibility per iteration; analysis: Newton residuals."""
        ax = self._axes(ax)
        if not self.history:
            raise ValueError("this result has no convergence history")
        if self.mode == "optimization":
            it = range(len(self.history))
            for key, label in (("inf_pr", "primal infeasibility"),
                               ("inf_du", "dual infeasibility"), ("mu", "barrier mu")):
                ax.semilogy(it, [max(h[key], 1e-300) for h in self.history], "-o", ms=3,
                            label=label)
            ax.set_xlabel("Ipopt iteration")
        else:
            names = sorted({h["condition"] for h in self.history})
            for name in names:
                norms = [h["residual_norm"] for h in self.history if h["condition"] == name]
                ax.semilogy(range(len(norms)), np.maximum(norms, 1e-300), "-o", ms=3,
                            label=f"{name}: ||R||_inf (scaled)")
            ax.set_xlabel("Newton iteration")
        ax.grid(alpha=0.3, which="both")
        ax.legend()
        return ax

    def plot(self):
        """All plots of the result in one figure; returns the figure."""
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 3, figsize=(15, 7))
        self.plot_elastic_twist(axes[0, 0])
        self.plot_inflow(axes[0, 1])
        self.plot_twist(axes[0, 2])
        self.plot_box(axes[1, :2])
        if self.history:
            self.plot_convergence(axes[1, 2])
        fig.tight_layout()
        return fig


def load_result(path) -> Result:
    """A result.json written by the command line or ``Result.save`` (a warm start for its
    design and condition states). Bad files raise ``ProblemError("result", message)``: the
    file cannot be read, is not JSON, or is not a result (a mapping with a 'mode' or a
    'design' block); the message names the file."""
    try:
        data = json.loads(Path(path).read_text())
    except OSError as exc:
        raise ProblemError("result", f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ProblemError("result", f"{path} is not JSON (not UTF-8 text)") from None
    except json.JSONDecodeError as exc:
        raise ProblemError("result", f"{path} is not JSON ({exc.msg})") from None
    if not isinstance(data, dict) or not ("mode" in data or "design" in data):
        raise ProblemError("result", f"{path} has no 'design' block")
    return Result(data)


def section_geometry(problem) -> dict:
    """The result.json ``geometry`` block: per element r/R of the midpoint, chord (m), t/c and
    box centre offset x2 (m, toward the LE); the skin clearance (m) and the thin-wall limit --
    what report.md's design figure and per-element geometry table use."""
    return {"r_R": (np.asarray(problem.element_midpoints) / problem.radius).tolist(),
            "chord_m": np.asarray(problem.chord, dtype=float).tolist(),
            "thickness_ratio": np.asarray(problem.thickness_ratio, dtype=float).tolist(),
            "box_center_x2_m": np.asarray(problem.box_center_x2, dtype=float).tolist(),
            "box_clearance_m": float(problem.constraints.box_clearance),
            "thin_wall_ratio_max": problem.constraints.thin_wall_ratio_max}


def analysis_data(problem, analysis: AnalysisResult) -> dict:
    """The result.json dictionary of an analysis (rotornlp.analysis.AnalysisResult) of
    ``problem`` (a rotornlp.problem.Problem); a failed one has a 'message'."""
    conditions = {name: sol.outputs for name, sol in analysis.conditions.items()}
    data = {
        "status": "converged" if analysis.converged else "failed",
        "mode": "analysis",
        "problem": problem.name,
        "objective": analysis.objective,
        "conditions": conditions,
        "residual_norm": max(s.residual_norm for s in analysis.conditions.values()),
        "residual_norm_unscaled": max(s.residual_norm_unscaled
                                      for s in analysis.conditions.values()),
        "newton_iterations": {n: s.iterations for n, s in analysis.conditions.items()},
        "design": analysis.design.as_dict(),
        "states": {n: s.z.tolist() for n, s in analysis.conditions.items() if s.converged},
        "blade": analysis.blade,
        "timing": analysis.timing,
    }
    data["warnings"] = result_warnings(problem, data)
    data["geometry"] = section_geometry(problem)
    if not analysis.converged:
        data["message"] = "; ".join(f"{n}: {s.message}" for n, s in
                                    analysis.conditions.items() if not s.converged)
    return data


def _printer(progress):
    """progress False/None: None; True: print to stdout; a text stream: print there."""
    if not progress:
        return None
    stream = None if progress is True else progress

    def say(text: str) -> None:
        print(text, file=stream or sys.stdout, flush=stream is not None)

    return say


#: optimization strategies of RotorProblem.optimize (rotornlp.nested for the nested ones)
STRATEGIES = ("sand", "nested-fd", "nested-exact")


# ---------------------------------------------------------------------------------------------
# RotorProblem
# ---------------------------------------------------------------------------------------------
class RotorProblem:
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
        say = _printer(progress)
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

    def optimize(self, warm_start: Result | None = None, start=None, progress=False,
                 options: dict | None = None, *, strategy: str = "sand",
                 stability: bool = False, enforce_stability: bool | None = None,
                 time_limit: float | None = None) -> Result:
        """Optimize the design; returns a Result with the fields of result.json.

        ``strategy``: "sand" (one Ipopt solve of the SAND NLP, default) or "nested-fd" /
        "nested-exact" (rotornlp.nested: SLSQP on converged analyses, forward-difference or
        exact implicit-function gradients; they start from the problem's initial design and
        take no ``warm_start``, ``start`` or ``options``; ``time_limit`` seconds stops them
        with status "time_limit" and the best feasible design so far).

        SAND: ``warm_start``: a previous Result (primal-dual restart when its NLP has the
        structure of this one, otherwise its design and states); ``start``: a design to start
        from (Result, design dict, BladeDesign) with a fresh analysis; default: the
        converged analysis of the baseline. ``options``: extra nlpsol options (e.g.
        {"ipopt.print_level": 5}).

        ``stability``: post-check the optimum for aeroelastic stability
        (rotornlp.stability.constraint.post_check: re-analysis from the optimum's states,
        collective and cyclic modes of every condition, whirl flutter; ~25 s), as the
        command line does by default; the result gets a "stability" block and an unstable
        optimum the status "unstable" (its KKT certificate is kept). Without it the result
        says stability "not checked". ``enforce_stability`` (SAND only, needs ``stability``;
        None: the problem's constraints.stability.enforce or an enforced frequency placement,
        rotornlp.stability.constraint.enforced): an unstable optimum is re-solved with
        linearized eigenvalue constraints until stable ("stability_constraint" block).

        ``progress``: True prints progress on stdout (a line per Ipopt iteration through its
        intermediate callback -- objective, constraint violation, step --, SLSQP iterations,
        Newton residuals), a text stream prints them there; the stability post-check then
        reports a line per phase on stderr. Ctrl-C stops Ipopt at its next iteration and
        raises KeyboardInterrupt (no result).
        """
        problem = self._problem
        if strategy not in STRATEGIES:
            raise ProblemError("strategy", f"unknown strategy {strategy!r} "
                               f"(known: {', '.join(STRATEGIES)})")
        if time_limit is not None and (strategy == "sand" or not time_limit > 0):
            raise ProblemError("time_limit", "must be a positive number of seconds and goes "
                               "with the nested strategies")
        if enforce_stability and (not stability or strategy != "sand"):
            raise ProblemError("enforce_stability", "goes with stability=True and the "
                               "SAND strategy")
        from rotornlp.stability import constraint as stability_constraint

        # constraints.stability.enforce (or an enforced frequency placement) unless
        # enforce_stability says otherwise: the sequential linearized constraints, with the
        # rows they need reserved in the NLP (stability_constraint.rows_needed)
        enforce = bool(stability and strategy == "sand" and (
            stability_constraint.enforced(problem) if enforce_stability is None
            else enforce_stability))
        speed_free = any(c.rotor_speed_free for c in problem.conditions)
        stability_note = None
        if speed_free and strategy == "sand" and enforce and enforce_stability is None:
            # the file asks for the stability constraint, which works at fixed rpm: the
            # optimum is post-checked at its rotor speed instead (status unstable if it fails)
            enforce = False
            stability_note = ("constraints.stability.enforce is not applied with a free rotor "
                              "speed (the sequential stability constraint works at fixed rpm): "
                              "the optimum is post-checked at its optimum rotor speed")
        if speed_free and (strategy != "sand" or enforce):
            raise ProblemError("design.rotor_speed.free", "a free rotor speed goes with the "
                               "SAND strategy without the stability constraint (the nested "
                               "strategies and the stability stage work at fixed rpm)")
        if strategy != "sand":
            if warm_start is not None or start is not None or options:
                raise ProblemError("strategy", "the nested strategies start from the "
                                   "problem's initial design (set_design_value moves it) and "
                                   "take no warm_start, start or options")
            return self._optimize_nested(strategy, progress, stability, time_limit)
        t0 = time.perf_counter()
        counts = self.build_counts
        say = _printer(progress)  # and a line per Ipopt iteration (rotornlp.ipopt_monitor)
        if say:
            say(f"  set-up: CasADi graphs and the SAND NLP ({problem.n_design} design "
                "variables)")
        sand = self.sand(stability_constraint.rows_needed(problem) if enforce else 0)
        if sand.linear_design_rows:
            sand.set_linear_design_rows()  # no rows left over from an earlier enforcement
        t_build = time.perf_counter()
        if say:
            say(f"  set-up: {sand.n_w} unknowns; baseline analysis (Newton) for the start")
        opts = dict(options or {})
        prebuilt = 0.0
        if warm_start is None and start is None and not sand.speed_names and \
                self._baseline_key()[1] not in self._baseline_cache:
            # the cold-start solver first: the baseline analysis then runs Newton on its
            # Jacobian instead of building graphs of its own (its time counts as set-up)
            t_solver = time.perf_counter()
            sand.solver(opts)
            prebuilt = time.perf_counter() - t_solver
        baseline = self._baseline_analysis(sand=sand if prebuilt else None)
        vectors = warm_start._vectors if warm_start is not None else None
        primal_dual = (vectors is not None and warm_start._nlp_key == self._sand_key
                       and vectors[0].shape == (sand.n_w,)
                       and all(np.all(np.isfinite(v)) for v in vectors))
        t_analysis = time.perf_counter()
        if primal_dual:
            how = "warm start (primal-dual, previous solution and multipliers)"
            opt = sand.solve(vectors[0], options=opts, lam_g0=vectors[1], lam_x0=vectors[2],
                             progress=say)
        else:
            if warm_start is not None:
                how = "warm start (design and states of a previous result)"
                source = self._design(warm_start)
                design = self._start_design(source)
                analysis = self._analysis(design, warm_start.states)
            elif start is not None:
                how = "given design"
                design = self._start_design(self._design(start))
                analysis = self._analysis(design)
            else:
                how = "baseline"
                analysis = baseline
            if not analysis.converged:
                raise ProblemError("start", "the analysis of the starting design did not "
                                   "converge")
            w0, _ = sand.start_from_analysis(analysis.design, analysis)
            t_analysis = time.perf_counter()
            opt = sand.solve(w0, options=opts, progress=say)
        first_timing = opt.timing
        check = None
        if opt.success and stability and not sand.speed_names:  # (post-check: fixed rpm)
            opt, check = stability_constraint.post_check(sand, opt, enforce,
                                                         quiet=not progress)
        elif opt.success and stability:
            check = self._stability_at_rotor_speed(sand, opt)
        if sand.linear_design_rows:
            sand.set_linear_design_rows()
        after = self.build_counts
        data = {
            "status": opt.status,
            "mode": "optimization",
            "strategy": "sand",
            "problem": problem.name,
            "objective": opt.objective,
            "ipopt": {"return_status": opt.return_status, "iterations": opt.iterations},
            "kkt": opt.kkt,
            "start": how,
        }
        base = self._analysis_data(baseline)
        self._finish_optimum(data, sand, opt, base, check, enforce, stability)
        if not opt.success:
            data["message"] = (f"Ipopt returned {opt.return_status}; the last iterate is not "
                               "an optimum and is not reported as one")
        data["timing"] = {
            "build_s": t_build - t0,
            "rebuilt": {k: after[k] - counts[k] for k in after},
            "start_analysis_s": t_analysis - t_build - prebuilt,
            "setup_s": first_timing["setup_s"] + prebuilt,
            "solve_s": first_timing["solve_s"],
            "total_s": time.perf_counter() - t0,
        }
        result = self._optimum_result(data, opt, base, check)
        if stability_note is not None:
            result.data["warnings"].append(stability_note)
        return result

    def _optimum_result(self, data: dict, opt, base: dict, check) -> Result:
        """The Result of an optimization (SAND or nested): result.json ``data``, the
        design, states and SAND vectors of ``opt`` (design and states only if it succeeded),
        the stability post-check time."""
        if check is not None:
            data["timing"]["stability_s"] = check["seconds"]
        data["warnings"] = result_warnings(self._problem, data)
        data["geometry"] = section_geometry(self._problem)
        return Result(data, opt.history, design=opt.design if opt.success else None,
                      states=opt.states if opt.success else None,
                      sand_vectors=(opt.w, opt.lam_g, opt.lam_x), nlp_key=self._sand_key,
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

    def _stability_at_rotor_speed(self, sand, opt) -> dict | None:
        """The stability post-check of an optimum with free rotor speeds: the eigenanalysis
        of the optimum design at the optimum rpm (the stability stage works at a fixed
        speed), its steady state by Newton started from the optimum's states."""
        from rotornlp.analysis import solve_analysis
        from rotornlp.stability import stability_check

        t0 = time.perf_counter()
        rpm = {n: opt.rotor_speeds[n] * 30.0 / np.pi for n in sand.speed_names}
        fixed = self.at_rotor_speed(rpm)._problem
        model = RotorModel(fixed)
        analysis = solve_analysis(fixed, opt.design, model, initial_states=opt.states)
        if not analysis.converged:  # no steady state to linearize about: not checked
            return None
        result = stability_check(fixed, opt.design, model, analysis)
        result["rotor_speed_rpm"] = rpm
        return {"stable": bool(result["stable"]), "stability": result,
                "stability_constraint": None, "seconds": time.perf_counter() - t0}

    def _equilibrium(self, data: dict, opt, model, sand=None) -> None:
        """data["equilibrium"]: the optimum design re-analysed from the rigid-blade start
        (rotornlp.analysis.equilibrium_check); a second equilibrium makes the status
        "multiple_equilibria" (not a success: the rotor need not reach the optimum's)."""
        from rotornlp.analysis import equilibrium_check

        # Newton from the rigid-blade guess on the NLP's own rows and Jacobian (no graph is
        # built; plain Newton as solve_condition, whose design homotopy is the fallback)
        props = model.blade.properties(opt.design)
        rigid = {n: model.conditions[n].initial_guess(props.structure)
                 for n in model.conditions}
        newton = getattr(sand, "newton_analysis", None)
        analysis = newton(opt.design, rigid) if newton is not None else None
        check = equilibrium_check(self._problem, opt.design, opt.objective, model,
                                  analysis=analysis)
        data["equilibrium"] = check
        if not check["unique"] and data.get("status") == "optimal":
            data["status"] = "multiple_equilibria"
            data["message"] = (
                "a re-analysis of the optimum design from the rigid-blade start " +
                (f"reaches objective {check['objective_rigid_start']:.8f}, not "
                 f"{check['objective']:.8f}" if check["converged"] else "does not converge") +
                ": the optimum's equilibrium is not the only one (see 'equilibrium')")

    def _finish_optimum(self, data: dict, sand, opt, base: dict, check, enforce: bool,
                        stability: bool = False) -> None:
        """The optimum's fields of result.json (design, constraints, states, conditions,
        blade, baseline, improvement, stability) or the message of a failed solve."""
        if check is not None:
            data["stability"] = check["stability"]
            if check.get("stability_constraint") is not None:
                data["stability_constraint"] = check["stability_constraint"]
            block = check.get("stability_constraint") or {}
            if block.get("status") == "not_converged":
                # issue 14: a stop on a trust region or an iteration/solve limit is never
                # 'optimal'; the reported design is the best stable one reached (if any)
                data["status"] = "not_converged"
                data["message"] = ("the stability-constrained optimization did not converge ("
                                   + block["reason"] + "); reported: " + block["reported"])
            elif not check["stable"]:
                data["status"] = "unstable"
                data["message"] = "the optimum is aeroelastically unstable (see 'stability'" + (
                    ", computed at the optimum rotor speed)" if getattr(sand, "speed_names", ())
                    else
                    "; no stable design reached: 'stability_constraint')" if enforce else
                    "; " + ("the SAND strategy with " if data["strategy"] != "sand" else "") +
                    "constraints.stability.enforce or --enforce-stability re-solves with "
                    "linearized eigenvalue constraints)")
        elif opt.success:
            # the interactive default skips the ~25 s eigenanalysis (stability=True runs it)
            data["stability"] = "not checked"
            if getattr(sand, "speed_names", None):
                data["stability"] = ("not checked: the optimum design did not re-converge at "
                                     "its rotor speed for the post-check" if stability else
                                     "not checked: stability=False (RotorProblem.at_rotor_"
                                     "speed(rotor_speed_rpm) gives the problem to check)")
        if opt.success:
            data["design"] = opt.design.as_dict()
            data["constraints"] = opt.constraints
            # the converged condition unknowns (SI), so a re-analysis confirms this equilibrium
            data["states"] = {n: np.asarray(z).tolist() for n, z in opt.states.items()}
        data["baseline"] = {
            "objective": base["objective"],
            "figure_of_merit": base["conditions"].get("hover", {}).get("figure_of_merit"),
            "eta": base["conditions"].get("cruise", {}).get("eta"),
        }
        if opt.success:
            model = sand.model
            props = model.blade.properties(opt.design)
            free = getattr(sand, "speed_names", ())
            speeds = getattr(opt, "rotor_speeds", {})
            data["conditions"] = {n: model.condition_outputs(
                n, opt.states[n], opt.design, props, omega=speeds[n] if n in free else None)
                for n in sand.condition_names}
            if free:  # the optimum rotor speeds (outputs above are at these)
                data["rotor_speed_rpm"] = {n: speeds[n] * 30.0 / np.pi for n in free}
            if hasattr(sand, "tsai_wu_spanwise"):  # every element, not only the constrained
                for n, values in sand.tsai_wu_spanwise(opt.states, opt.design, props).items():
                    data["conditions"][n]["tsai_wu_max"] = values
            data["blade"] = blade_summary(model, props)
            data["improvement_percent"] = 100.0 * (opt.objective / base["objective"] - 1.0)
            if stability and not free:  # the thorough check (the command line's default)
                self._equilibrium(data, opt, model, sand)
        else:
            data["conditions"] = {}

    def _optimize_nested(self, strategy: str, progress, stability: bool,
                         time_limit: float | None) -> Result:
        """A nested optimization (rotornlp.nested.NestedProblem on this problem's SAND NLP)
        with the result.json fields of the command line's ``--strategy nested-*``."""
        from rotornlp.nested import NestedProblem

        t0 = time.perf_counter()
        counts = self.build_counts
        sand = self.sand()
        nested = NestedProblem(sand)
        say = _printer(progress)

        def report(iteration, objective, violation, seconds):
            say(f"  SLSQP iteration {iteration:3d}  objective {objective:.8f}  max violation "
                f"{violation:.2e}  {seconds:7.1f} s")

        opt = nested.solve(strategy, time_limit=time_limit, progress=report if say else None)
        baseline = nested.start_analysis or self._baseline_analysis()
        base = self._analysis_data(baseline)
        check = None
        if opt.success and stability:
            from rotornlp.stability import constraint as stability_constraint

            _, check = stability_constraint.post_check(sand, opt, False, quiet=not progress)
        data = {
            "status": opt.status,
            "mode": "optimization",
            "strategy": strategy,
            "problem": self._problem.name,
            "objective": opt.objective,
            "slsqp": opt.slsqp,
            "kkt": opt.kkt,
            "evaluations": opt.counts,
            "start": "baseline",
        }
        if time_limit is not None:
            data["time_limit_s"] = float(time_limit)
        self._finish_optimum(data, sand, opt, base, check, False, stability)
        if not opt.success:
            data["message"] = (opt.message or "SLSQP did not converge") + \
                "; the last iterate is not an optimum and is not reported as one"
            if opt.best_feasible is not None:
                best = opt.best_feasible
                full = np.concatenate([best["d"], np.zeros(nested.n_z)])
                data["best_feasible"] = {
                    "objective": best["objective"], "max_violation": best["max_violation"],
                    "found_after_s": best["time_s"],
                    "design": sand.numeric_design(full).as_dict()}
        after = self.build_counts
        data["timing"] = {"build_s": opt.timing["build_s"], "solve_s": opt.timing["solve_s"],
                          "rebuilt": {k: after[k] - counts[k] for k in after},
                          "total_s": time.perf_counter() - t0}
        return self._optimum_result(data, opt, base, check)

    def _start_design(self, source: BladeDesign) -> BladeDesign:
        """The free groups of ``source``, the fixed ones of this problem's baseline."""
        base = baseline_design(self._problem)
        free = self._problem.design.free
        return BladeDesign(**{k: (source.group(k) if free[k] else base.group(k))
                              for k in DESIGN_ORDER})

    # ---- display ---------------------------------------------------------------------------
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
