"""A solve's result: ``Result`` (the fields of result.json with plots and tables), reading a
stored result.json (``load_result``), and the result.json blocks of an analysis
(``analysis_data``, ``section_geometry``). rotornlp.api builds them; rotornlp.run and the
notebooks read them.
"""

from __future__ import annotations

import copy
import html
import json
import sys
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from rotornlp.analysis import AnalysisResult
from rotornlp.blade import BladeDesign
from rotornlp.errors import ProblemError
from rotornlp.jsonio import jsonable
from rotornlp.kkt import within
from rotornlp.limits import result_warnings
from rotornlp.report_design import format_angles

__all__ = ["Result", "load_result", "analysis_data", "section_geometry"]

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
