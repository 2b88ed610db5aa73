"""Aeroelastic stability as a constraint of the SAND optimum (issue 6): a sequential
linearized-constraint method.

The eigenvalues are not constraints of the SAND NLP itself (their Jacobians would need the
eigenvectors of every iterate inside Ipopt). Instead, when the post-check
(:func:`rotornlp.stability.stability_check`) finds the optimum unstable, the least-damped
modes are linearized with respect to the free design variables d about the current optimum
d_k and added to the NLP as linear rows (the ``linear_design`` hook of rotornlp.nlp):

    Re(lambda_j(d_k)) + g_j^T (d - d_k) <= mu_max - delta,     g_j = d Re(lambda_j) / d d

mu_max = constraints.stability.max_real_part (1/s, <= 0), delta = ``margin`` (1/s, a small
tightening so that the sequence reaches the stable side in finitely many steps). g_j is the
reduced (re-trimmed) eigenvalue gradient: left and right eigenvectors of the pencil
(lambda A + B) v = 0, derivatives of w^H (lambda A + B) v with respect to the steady state z
and the design by CasADi reverse AD of a bilinear form built from directional derivatives of
the same dynamic residuals (linearize.collective_bilinear, multiblade.cyclic_bilinear), and
dz/dd = -(dR/dz)^-1 dR/dd of the steady residual of the condition (implicit function
theorem) -- linearize.EigenvalueGradient. Each row is divided by the infinity norm of its
coefficients on the scaled design (rows O(1) for Ipopt; the row scale restores 1/s).

Iteration (k = 0, 1, ...; the SAND NLP is re-solved from the previous optimum, the graph and
the Ipopt solver are built once):

1. post-check at d_k (re-analysis from the SAND states, collective and cyclic modes of every
   condition, whirl flutter); stop if stable;
2. rows for the modes with Re > mu_max - ``window`` (all conditions and systems), plus the
   modes linearized in earlier iterations (tracked by eigenvector correlation, MAC > 0.5),
   the largest ``max_modes`` real parts;
3. re-solve inside a trust region |w_d - w_d,k|_inf <= Delta on the scaled design (bounds
   of the NLP; Delta starts at ``trust_radius``);
4. accept d_{k+1} if the largest real part of the isolated-rotor modes decreased (or the
   post-check is stable); else halve Delta and re-solve from d_k with the same rows; on an
   accepted step whose largest real part fell by at least half the predicted decrease,
   double Delta (up to ``max_trust_radius``). A linearized problem that Ipopt finds
   infeasible (far from the stable region the linearized modes can contradict each other
   within the bounds) is retried with the rows relaxed to the level
   target + theta (max Re - target), theta = 0.5, 0.75, 0.9 in turn (a required decrease of
   the largest real part rather than stability in one step), then with 2 Delta (never to
   within 10 % of a radius whose step was rejected at this linearization); theta is reset
   to 0 after an accepted step.

Termination (issue 14: honest status). "optimal" only when the post-check (every finite
eigenvalue, whirl flutter) is stable AND the last NLP is a fixed point of the linearization
(its design step from the linearization point |w_d - w_d,k|_inf <= ``step_tolerance``), its
trust region is inactive (no design variable on a trust-region bound tighter than its own
bound) and its KKT certificate is within tolerance (rotornlp.kkt.within): at such a point the
rows have the value and gradient of the true eigenvalue constraints, so the certificate of
the linearized NLP is the first-order KKT certificate of the stability-constrained problem
(with the limit tightened by ``margin``). A stable iterate that is not yet such a point is
re-linearized at and re-solved from (the trust region is doubled when it was active).
"not_converged": the iteration limit (``max_iterations`` NLP solves), a trust region shrunk
below ``min_trust_radius``, or an Ipopt failure on the linearized problem in every trust
region; the best stable design reached (largest objective) is carried as "best_stable"
(None if none was). "unstable": no stable design reachable with evidence -- linearized rows
infeasible inside every trust region that did not give a worse design (a local minimum of the
largest real part above the limit, e.g. the shallow stable window of the ply-only problem
when the required margin is deeper than it), or rows infeasible within the design bounds,
or a whirl-flutter violation (the rigid-blade whirl model is only checked, not linearized).

Frequency placement (constraints.frequency_placement, enforced with ``enforce: true``
together with stability). Each named rotating-frame mode j of a condition ("collective lag
1" = the lowest-frequency lag mode of the collective system, oscillatory modes only; the
names pick the modes at the first post-check, later iterates follow each by eigenvector
correlation, largest MAC with its shape at the previous accepted design) must keep
|f_j/Omega - n| >= m (m = margin_per_rev, n the nearest integer at d_k). The constraint is
linearized on the side of n where the design is, s = sign(f_j/Omega - n):

    -s (f_j(d_k) + h_j^T (d - d_k))/Omega <= -s n - (m + delta_f),   h_j = d Im(lambda_j)/d d

(the same eigenvalue gradient, imaginary part; delta_f = ``placement_tightening`` per rev).
Rows are added for the named modes within m + ``placement_window`` of an integer (and those
linearized before), ahead of the stability rows in the reserved rows. The iteration is the
one above with "satisfied" = stable and every named mode placed, and with the largest real
part replaced by the merit max(max Re - mu_max, 0) + sum_j Omega max(m - |f_j/Omega - n|, 0)
(1/s) for accepting steps. A mode that must cross an integer (the nearest side is out of
reach) is not handled: the linearization keeps it on its side.

Limits (said plainly): the method is local (it finds a nearby stable design, not the best
stable one: a stable region that the linearization does not point to is never found); the
largest real part max_j Re(lambda_j) is non-smooth where modes cross, and a single
eigenvalue is not differentiable where two coalesce (a double eigenvalue; the cyclic
rotating-frame pairs of this rotor are separated by inflow damping, not degenerate), so near
a crossing the linearization of one mode says nothing about the other -- hence the window,
the tracked set and the trust region; mode switching between iterations (a mode not in the
set becomes the least damped) is caught only by the next post-check; the real parts of the
critical lag modes of this blade are of order 1e-2 1/s, so the stable designs found are
marginally stable (damping ratios ~1e-4) unless mu_max asks for more.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

import numpy as np

from rotornlp.analysis import solve_analysis
from rotornlp.blade import design_with_free, free_vector, ply_angle_deg
from rotornlp.stability import stability_check, whirl_constraint
from rotornlp.stability.linearize import EigenvalueGradient, collective_bilinear
from rotornlp.stability.multiblade import cyclic_bilinear

#: rows reserved in the SAND NLP for the linearized stability constraints
ROWS = 6


def enforced(problem) -> bool:
    """Whether the problem asks for the sequential constraint method: constraints.stability
    .enforce or constraints.frequency_placement.enforce (placement is enforced together with
    stability)."""
    fp = problem.constraints.frequency_placement
    return bool(problem.constraints.stability_enforce or (fp is not None and fp.enforce))


def rows_needed(problem) -> int:
    """Linear design rows to reserve in the SandProblem (``linear_design_rows``): ROWS for the
    stability rows plus one per enforced placement mode and condition."""
    fp = problem.constraints.frequency_placement
    extra = len(fp.modes) * len(fp.conditions) if fp is not None and fp.enforce else 0
    return ROWS + extra
#: relaxations theta of the row level tried in turn when a linearized problem is infeasible
RELAXATION = (0.0, 0.5, 0.75, 0.9)


@dataclass
class Options:
    """Settings of the sequential method (module docstring). Real parts in 1/s, trust radii
    in units of the scaled design (rotornlp.nlp.DESIGN_SCALE: 0.1 = 0.05 rad of ply angle)."""

    max_iterations: int = 20
    step_tolerance: float = 1e-5  # scaled design: a fixed point of the linearization
    kkt_stationarity: float = 1e-6  # rotornlp.kkt.within of the final NLP (scaled)
    max_modes: int = ROWS
    window: float = 0.05
    margin: float = 1e-3
    trust_radius: float = 0.1
    min_trust_radius: float = 1e-3
    max_trust_radius: float = 1.0
    whirl: bool = True
    placement_window: float = 0.1  # per rev: placement modes linearized within margin + this
    placement_tightening: float = 1e-3  # per rev

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class Iterate:
    """A design with its SAND result, re-analysis, post-check and linear systems."""

    result: object  # rotornlp.nlp.OptimizationResult
    analysis: object
    check: dict
    systems: dict  # (condition, system) -> (LinearSystem, modes with shapes)
    #: steady states of systems that are not the analysis's conditions, by system key (the
    #: elastic whirl trims at the rows' airspeeds, rotornlp.stability.whirl_constraint)
    states: dict = field(default_factory=dict)

    @property
    def max_real_part(self) -> float:
        """Largest real part of every finite eigenvalue of the isolated-rotor systems (the
        listed modes and the ones above the listing limit: the post-check's verdict) and, with
        the elastic whirl rows, of the coupled modes at the rows' airspeeds."""
        listed = max(entry[1]["real"] for entry in self.all_modes())
        spectrum = [self.check[name]["max_real_part"] for name in {k[0] for k in self.systems}]
        return max([listed] + spectrum)

    def all_modes(self):
        for key, (_, mode_list) in self.systems.items():
            for mode in mode_list:
                yield key, mode


@dataclass
class Row:
    """One linearized mode: value + gradient . (d - d_k) <= level. Stability rows: value =
    Re(lambda) (1/s), level the common target; placement rows (kind "placement"): value =
    -s (f/Omega - n) (per rev), level ``target`` = -(margin + tightening) (module
    docstring)."""

    key: tuple
    mode: dict
    real: float
    gradient: np.ndarray  # d value / d d (SI, free design order)
    consistency: float
    design: np.ndarray  # d_k
    kind: str = "stability"
    target: float | None = None
    name: str | None = None
    side: int = 0
    nearest: int = 0

    def summary(self) -> dict:
        out = {"condition": self.key[0], "system": self.key[1], "type": self.mode["type"],
               "frequency_per_rev": self.mode["frequency_per_rev"], "real": self.real,
               "gradient": self.gradient.tolist(),
               "bilinear_consistency": self.consistency}
        if self.kind != "stability":
            out.update(kind=self.kind, name=self.name, target=self.target, side=self.side,
                       nearest_integer_per_rev=self.nearest)
        return out


def _mac(a, b) -> float:
    return float(abs(np.vdot(a, b)) ** 2)


@dataclass
class StabilityConstraint:
    """Sequential linearized stability constraints on a SandProblem built with
    ``linear_design_rows >= options.max_modes``."""

    sand: object
    options: Options = field(default_factory=Options)
    progress: object = None  # callable(str) or None
    _gradients: dict = field(default_factory=dict)

    def __post_init__(self):
        self.problem = self.sand.problem
        self.model = self.sand.model
        self.limit = self.problem.constraints.stability_max_real_part
        self._level_now = None
        fp = self.problem.constraints.frequency_placement
        self.placement = fp if fp is not None and fp.enforce else None
        self._placement_shapes = {}  # (condition, spec) -> shape at the last accepted design
        self.whirl_rows = whirl_constraint.ElasticWhirlRows(
            self.problem, self.model, self.sand.base) if whirl_constraint.wanted(
            self.problem) else None

    # ---- frequency placement -------------------------------------------------------------
    def placed_modes(self, iterate: Iterate, remember: bool = False) -> list[dict]:
        """The enforced placement modes at the iterate: [{condition, spec, name, key, mode,
        frequency_per_rev, nearest, distance, side, omega, mac}], each named mode found by
        order at the first call and by eigenvector correlation afterwards (module
        docstring). ``remember``: store the shapes (an accepted design)."""
        from rotornlp.stability import named_mode

        if self.placement is None:
            return []
        out = []
        for cond in self.placement.conditions:
            for spec in self.placement.modes:
                key = (cond, spec[0])
                candidates = [m for m in iterate.systems[key][1]
                              if m["frequency_per_rev"] > 1e-6]
                previous = self._placement_shapes.get((cond, spec))
                mac = None
                if previous is None:
                    k = named_mode(candidates, spec[1], spec[2])
                    mode = None if k is None else candidates[k]
                else:
                    mode = max(candidates, key=lambda m: _mac(previous, m["shape"]))
                    mac = _mac(previous, mode["shape"])
                if mode is None:
                    raise RuntimeError(f"frequency placement: no mode '{spec[1]} {spec[2]}' "
                                       f"in the {spec[0]} system of {cond}")
                f = float(mode["frequency_per_rev"])
                n = int(np.round(f))
                out.append({"condition": cond, "spec": spec, "key": key, "mode": mode,
                            "name": f"{spec[0]} {spec[1]} {spec[2]}", "frequency_per_rev": f,
                            "nearest": n, "distance": abs(f - n),
                            "side": 1 if f >= n else -1,
                            "omega": float(self.model.conditions[cond].operating.omega),
                            "mac": mac, "type": mode["type"]})
                if remember:
                    self._placement_shapes[(cond, spec)] = mode["shape"]
        return out

    def placement_ok(self, iterate: Iterate) -> bool:
        return all(p["distance"] >= self.placement.margin_per_rev
                   for p in self.placed_modes(iterate)) if self.placement else True

    def satisfied(self, iterate: Iterate) -> bool:
        """Stable by the post-check and (if enforced) every named mode placed."""
        return bool(iterate.check["stable"]) and self.placement_ok(iterate)

    def merit(self, iterate: Iterate) -> float:
        """Acceptance measure: the largest real part without placement; with it
        max(max Re - mu_max, 0) + sum Omega max(m - distance, 0) (1/s)."""
        if self.placement is None:
            return iterate.max_real_part
        m = self.placement.margin_per_rev
        return max(iterate.max_real_part - self.limit, 0.0) + sum(
            p["omega"] * max(m - p["distance"], 0.0) for p in self.placed_modes(iterate))

    def placement_rows(self, iterate: Iterate, placed: list[dict] | None = None) -> list[Row]:
        """Linearized placement rows for the named modes within margin + window of an
        integer (module docstring)."""
        if self.placement is None:
            return []
        d_k = free_vector(self.problem, iterate.result.design)
        m = self.placement.margin_per_rev
        rows = []
        for p in placed if placed is not None else self.placed_modes(iterate):
            if p["distance"] >= m + self.options.placement_window:
                continue
            system = iterate.systems[p["key"]][0]
            z = iterate.analysis.conditions[p["condition"]].z
            lam, grad, consistency = self.gradient_function(p["key"]).evaluate(
                system, [complex(p["mode"]["real"], p["mode"]["imag"])], z, d_k)[0]
            if abs(lam - complex(p["mode"]["real"], p["mode"]["imag"])) > 1e-6 * max(abs(lam),
                                                                                    1):
                raise RuntimeError(f"eigenvalue {lam} of {p['key']} not found by QZ")
            s_side = p["side"]
            value = -s_side * (lam.imag / p["omega"] - p["nearest"])
            rows.append(Row(p["key"], p["mode"], float(value),
                            -s_side * np.imag(grad) / p["omega"], consistency, d_k,
                            kind="placement",
                            target=-(m + self.options.placement_tightening), name=p["name"],
                            side=s_side, nearest=p["nearest"]))
        return rows

    def placement_summary(self, iterate: Iterate) -> list[dict]:
        return [{k: p[k] for k in ("condition", "name", "type", "frequency_per_rev", "nearest",
                                   "distance", "mac")} for p in self.placed_modes(iterate)]

    def _say(self, text: str) -> None:
        if self.progress:
            self.progress(text)

    # ---- evaluation ----------------------------------------------------------------------
    def evaluate(self, result, undamped: bool = False) -> Iterate:
        """Post-check of a SAND result: re-analysis from its states (Newton confirms that
        equilibrium), stability_check with the linear systems kept (``undamped``: also the
        verdict without structural damping, an extra eigenanalysis)."""
        self._say("  stability: re-analysis of the optimum (Newton from its states)")
        # Newton on the NLP's own residual rows and Jacobian (no new graph); the analysis
        # path's graphs only if that does not apply or does not converge
        analysis = self.sand.newton_analysis(result.design, result.states)
        if analysis is None or not analysis.converged:
            analysis = solve_analysis(self.problem, result.design, self.model,
                                      initial_states=result.states)
        if not analysis.converged:
            raise RuntimeError("the re-analysis of the SAND optimum did not converge")
        systems, states = {}, {}
        check = stability_check(self.problem, result.design, self.model, analysis,
                                whirl=self.options.whirl, systems=systems,
                                progress=self.progress, undamped=undamped,
                                whirl_elastic=False if self.whirl_rows else None)
        if self.whirl_rows is not None:  # the coupled modes at the rows' airspeeds
            self._say("  stability: elastic blades on the wing up to the requirement airspeed")
            entries, check[whirl_constraint.NAME] = self.whirl_rows.evaluate(result.design,
                                                                             analysis)
            for key, (system, modes, z) in entries.items():
                systems[key], states[key] = (system, modes), z
            check["stable"] = bool(check["stable"] and check[whirl_constraint.NAME]["stable"])
        return Iterate(result, analysis, check, systems, states)

    def verdict(self, iterate: Iterate) -> str | None:
        """With the elastic whirl rows: the full airspeed sweep of a design whose rows are met
        (stored as check["whirl_flutter_elastic"]); the reason it fails, or None."""
        if self.whirl_rows is None:
            return None
        self._say("  stability: elastic whirl flutter sweep of the constrained design")
        sweep = self.whirl_rows.verdict(iterate.result.design, iterate.analysis)
        iterate.check["whirl_flutter_elastic"] = sweep
        if sweep["stable"]:
            return None
        iterate.check["stable"] = False
        speed, limit = sweep["flutter_speed_kt"], sweep["trim_limit_kt"]
        return (f"the elastic whirl rows are met up to {sweep['requirement_kt']:g} kt, but the "
                "sweep finds " + (f"{sweep['critical_mode']} unstable from {speed:.1f} kt"
                                  if speed is not None else f"no trim from {limit:g} kt"))

    def _structure(self, free_values):
        design = design_with_free(self.problem, self.sand.base, free_values)
        return self.model.blade.properties(design).structure

    def gradient_function(self, key) -> EigenvalueGradient:
        """The (cached) eigenvalue gradient of one (condition, system)."""
        if key[0] == whirl_constraint.NAME:
            return self.whirl_rows.gradient(key)
        if key not in self._gradients:
            name, system = key
            cm = self.model.conditions[name]
            form = collective_bilinear if system == "collective" else cyclic_bilinear
            self._gradients[key] = EigenvalueGradient(
                lambda z, p, lam, v, w: form(cm, z, self._structure(p), lam, v, w),
                lambda z, p: cm.residual(z, self._structure(p)),
                cm.layout.n_states, self.problem.design.n_design)
        return self._gradients[key]

    def linearize(self, iterate: Iterate, selected) -> list[Row]:
        """Rows for the selected [(key, mode)] at the iterate."""
        d_k = free_vector(self.problem, iterate.result.design)
        by_key = {}
        for key, mode in selected:
            by_key.setdefault(key, []).append(mode)
        rows = []
        for key, mode_list in by_key.items():
            system = iterate.systems[key][0]
            z = iterate.states[key] if key in iterate.states else \
                iterate.analysis.conditions[key[0]].z
            targets = [complex(m["real"], m["imag"]) for m in mode_list]
            values = self.gradient_function(key).evaluate(system, targets, z, d_k)
            for mode, (lam, grad, consistency) in zip(mode_list, values, strict=True):
                if abs(lam - complex(mode["real"], mode["imag"])) > 1e-6 * max(abs(lam), 1):
                    raise RuntimeError(f"eigenvalue {lam} of {key} not found by QZ")
                rows.append(Row(key, mode, float(lam.real), np.real(grad), consistency, d_k))
        return rows

    def select(self, iterate: Iterate, watched: list) -> tuple[list, list]:
        """Modes to linearize: Re > limit - window, plus the tracked ``watched`` ones
        [(key, shape)], largest real parts first, at most max_modes. Returns (selected,
        watched for the next iteration)."""
        chosen = {}
        for key, shape in watched:
            candidates = iterate.systems.get(key, (None, []))[1]
            if not candidates:
                continue
            best = max(candidates, key=lambda m: _mac(shape, m["shape"]))
            if _mac(shape, best["shape"]) > 0.5:
                chosen[(key, id(best))] = (key, best)
        for key, mode in iterate.all_modes():
            if mode["real"] > self.limit - self.options.window:
                chosen[(key, id(mode))] = (key, mode)
        selected = sorted(chosen.values(), key=lambda km: -km[1]["real"])
        selected = selected[: self.options.max_modes]
        return selected, [(key, mode["shape"]) for key, mode in selected]

    # ---- the NLP subproblem --------------------------------------------------------------
    def level(self, iterate: Iterate, relaxation: float) -> float:
        """Right-hand side of the rows: the target mu_max - delta, or with relaxation theta
        in (0, 1) the level target + theta (max Re - target) (a required decrease of the
        largest real part by the fraction 1 - theta)."""
        target = self.limit - self.options.margin
        return target + relaxation * max(iterate.max_real_part - target, 0.0)

    def set_rows(self, rows: list[Row], target: float, relaxation: float = 0.0) -> None:
        """Stability rows at ``target``; placement rows at their own target, relaxed as
        target + relaxation (value - target) when the value is above it."""
        d_scale = self.sand.d_scale
        matrix, upper, scale = [], [], []
        for row in rows:
            level = target if row.kind == "stability" else \
                row.target + relaxation * max(row.real - row.target, 0.0)
            norm = max(float(np.max(np.abs(row.gradient * d_scale))), 1e-12)
            matrix.append(row.gradient / norm)
            upper.append((level - row.real + row.gradient @ row.design) / norm)
            scale.append(norm)
        self.sand.set_linear_design_rows(
            np.array(matrix).reshape(len(rows), self.sand.n_design), upper=upper, scale=scale,
            description=f"linearized Re(lambda) <= {target:.6g} 1/s: value g.d <= "
                        "level - Re_k + g.d_k (rotornlp.stability.constraint)")
        self._level_now = float(target)

    def solve(self, iterate: Iterate, radius: float):
        lbw, ubw = self.sand.bounds()
        n = self.sand.n_design
        w_d = iterate.result.w[:n]
        lbw[:n] = np.maximum(lbw[:n], w_d - radius)
        ubw[:n] = np.minimum(ubw[:n], w_d + radius)
        return self.sand.solve(iterate.result.w, lbw=lbw, ubw=ubw)

    # ---- the loop ------------------------------------------------------------------------
    def run(self, result, first: Iterate | None = None) -> dict:
        """From a successful SAND result (typically the unconstrained optimum) to a stable
        optimum (with every enforced placement mode placed) or the evidence that none is
        reachable (module docstring). Returns {"status": "optimal" | "not_converged" |
        "unstable", "reason", "iterate": the last accepted Iterate, "best_stable": the best
        stable Iterate or None, "history": [...], "options"}."""
        opt = self.options
        if self.sand.linear_design_rows < opt.max_modes:
            raise ValueError("the SandProblem needs linear_design_rows >= max_modes "
                             f"({opt.max_modes})")
        current = first or self.evaluate(result)
        self.placed_modes(current, remember=True)
        history = [self._record(0, current, accepted=True, radius=None, rows=[])]
        self._say(f"stability iteration 0: max Re {current.max_real_part:+.5f} 1/s, "
                  f"objective {current.result.objective:.6f}")
        if self.satisfied(current):
            return self._finish("optimal", "the optimum is stable" + (
                " and its frequencies are placed" if self.placement else "") + " (no "
                "stability row is needed)", current, history, current)
        if not current.check["stable"] and self._isolated_stable(current):
            return self._finish("unstable", "whirl flutter below the requirement (not "
                                "linearized: the whirl model is only checked)", current, history)
        radius, watched, solves, relax = opt.trust_radius, [], 0, 0
        best = None  # the best stable design reached (largest objective)
        cap = np.inf  # smallest rejected trust radius at the current linearization
        rows, watched = self._rows(current, watched)
        self.set_rows(rows, self.level(current, 0.0))
        while solves < opt.max_iterations:
            solves += 1
            trial = self.solve(current, radius)
            if not trial.success:
                bigger = min(2 * radius, opt.max_trust_radius)
                if trial.status == "infeasible" and (relax < len(RELAXATION) - 1
                                                     or radius < bigger < 0.9 * cap):
                    if relax < len(RELAXATION) - 1:
                        relax += 1
                        note = f"relaxation theta = {RELAXATION[relax]}"
                    else:
                        radius = bigger
                        note = "trust region enlarged"
                    history.append(self._record(solves, None, False, radius, rows,
                                                note=f"Ipopt {trial.return_status}: {note}"))
                    self.set_rows(rows, self.level(current, RELAXATION[relax]),
                                  RELAXATION[relax])
                    continue
                if trial.status != "infeasible" and 0.5 * radius >= opt.min_trust_radius:
                    # an Ipopt failure (iteration limit, restoration failure) on the
                    # linearized problem: retry in a smaller trust region
                    cap = min(cap, radius)
                    radius *= 0.5
                    history.append(self._record(solves, None, False, radius, rows,
                                                note=f"Ipopt {trial.return_status}: trust "
                                                     "region halved"))
                    continue
                reason = self._unsolved_reason(trial, radius, cap)
                history.append(self._record(solves, None, False, radius, rows, note=reason))
                return self._finish("unstable" if best is None and trial.status == "infeasible"
                                    else "not_converged", reason, current, history, best)
            new = self.evaluate(trial)
            predicted = self._predicted(rows, trial, current)
            improved = self.merit(new) < self.merit(current)
            accepted = improved or self.satisfied(new)
            history.append(self._record(solves, new, accepted, radius, rows,
                                        predicted=predicted, previous=current))
            self._say(f"stability iteration {solves}: max Re {new.max_real_part:+.5f} 1/s "
                      f"(linearized prediction {predicted:+.5f}), objective "
                      f"{new.result.objective:.6f}, trust radius {radius:g}, "
                      f"{'accepted' if accepted else 'rejected'}")
            if not accepted:
                step = float(np.max(np.abs(trial.w[: self.sand.n_design]
                                           - current.result.w[: self.sand.n_design])))
                cap = min(cap, radius)
                radius = 0.5 * min(radius, step)
                if radius < opt.min_trust_radius:
                    return self._finish(
                        "not_converged", "trust region shrunk below "
                        f"{opt.min_trust_radius:g} (scaled design) without an acceptable "
                        "step: no decrease of the merit within reach (a local minimum of the "
                        "largest real part above the limit if no stable design was reached)",
                        current, history, best)
                continue
            decrease = self.merit(current) - self.merit(new)
            wanted = self.merit(current) - (predicted if self.placement is None else
                                            self._predicted_merit(rows, trial, current))
            step, active = self._step(trial, current, radius)
            history[-1].update(step=step, trust_region_active=active)
            if (wanted > 0 and decrease >= 0.5 * wanted) or active:
                radius = min(2 * radius, opt.max_trust_radius)
            current, relax, cap = new, 0, np.inf
            self.placed_modes(current, remember=True)
            if self.satisfied(current):
                best = self._better(best, current)
                certified = self._certified(trial)
                history[-1]["kkt_within"] = certified
                if not active and step <= opt.step_tolerance and certified:
                    return self._finish(
                        "optimal", f"stable after {solves} linearized re-solves"
                        + (", frequencies placed" if self.placement else "") + "; a fixed "
                        f"point of the linearization (step {step:.1e} <= "
                        f"{opt.step_tolerance:g}), trust region inactive, KKT certified",
                        current, history, best)
                self._say(f"stable, not yet certified (step {step:.1e}, trust region "
                          f"{'active' if active else 'inactive'}): re-linearized at it")
            if not current.check["stable"] and self._isolated_stable(current):
                return self._finish("unstable", "isolated rotor stable but whirl flutter "
                                    "below the requirement (not linearized)", current, history,
                                    best)
            rows, watched = self._rows(current, watched)
            self.set_rows(rows, self.level(current, 0.0))
        return self._finish("not_converged", f"iteration limit ({opt.max_iterations} "
                            "linearized re-solves) reached " + (
                                "without a stable post-check" if best is None else
                                "before a certified (fixed-point, trust-region-inactive) "
                                "stable optimum"), current, history, best)

    @staticmethod
    def _unsolved_reason(trial, radius: float, cap: float) -> str:
        """Why the loop gives up after a linearized re-solve failed for good."""
        if trial.status != "infeasible":
            return (f"Ipopt {trial.return_status} on the linearized problem in every trust "
                    f"region down to {radius:g}")
        if np.isfinite(cap):  # a larger step was tried and rejected
            return (f"no step within the trust region {radius:g} meets the linearized rows "
                    f"even relaxed to a {100 * (1 - RELAXATION[-1]):.0f}% decrease of the "
                    "largest real part, and the larger step tried increased it: a local "
                    "minimum of the largest real part above the limit, no stable design "
                    f"reachable from here by this local method (Ipopt {trial.return_status})")
        return ("the linearized stability rows cannot be met within the design bounds (trust "
                f"region {radius:g}, Ipopt {trial.return_status})")

    def _step(self, trial, center: Iterate, radius: float) -> tuple[float, bool]:
        """(max |w_d - w_d,k|, trust region active): active if some design variable sits on
        a trust-region bound that is tighter than its own bound (within 1e-6 of Delta)."""
        n = self.sand.n_design
        lbw, ubw = self.sand.bounds()
        w_d, c_d = trial.w[:n], center.result.w[:n]
        delta = w_d - c_d
        tight_up = c_d + radius < ubw[:n] - 1e-12
        tight_low = c_d - radius > lbw[:n] + 1e-12
        on_bound = ((delta >= radius * (1 - 1e-6)) & tight_up) | \
            ((delta <= -radius * (1 - 1e-6)) & tight_low)
        return float(np.max(np.abs(delta))), bool(np.any(on_bound))

    def _certified(self, trial) -> bool:
        from rotornlp.kkt import within

        return bool(trial.success and within(trial.kkt,
                                             stationarity=self.options.kkt_stationarity))

    @staticmethod
    def _better(best, candidate):
        return candidate if best is None or candidate.result.objective > \
            best.result.objective else best

    def _rows(self, iterate: Iterate, watched: list) -> tuple[list[Row], list]:
        """Placement rows (first), then the stability rows of :meth:`select` in the rows
        left (at most max_modes)."""
        placement = self.placement_rows(iterate)
        room = min(self.options.max_modes, self.sand.linear_design_rows - len(placement))
        if room < 1:
            raise ValueError(f"{len(placement)} placement rows leave no room for stability "
                             f"rows in the {self.sand.linear_design_rows} reserved "
                             "(rotornlp.stability.constraint.rows_needed)")
        selected, watched = self.select(iterate, watched)
        return placement + self.linearize(iterate, selected[:room]), watched[:room]

    def _predicted(self, rows, trial, current) -> float:
        """Linearized largest real part of the stability rows at the trial design (the
        current one's when there are none)."""
        d = free_vector(self.problem, trial.design)
        values = [r.real + r.gradient @ (d - r.design) for r in rows if r.kind == "stability"]
        return float(max(values)) if values else current.max_real_part

    def _predicted_merit(self, rows, trial, current) -> float:
        """:meth:`merit` with the linearized values of the rows (placement modes without a
        row keep their current distance)."""
        d = free_vector(self.problem, trial.design)
        m = self.placement.margin_per_rev
        total = max(self._predicted(rows, trial, current) - self.limit, 0.0)
        linearized = {}
        for r in rows:
            if r.kind == "placement":
                linearized[(r.key[0], r.name)] = -(r.real + r.gradient @ (d - r.design))
        for p in self.placed_modes(current):
            distance = linearized.get((p["condition"], p["name"]), p["distance"])
            total += p["omega"] * max(m - distance, 0.0)
        return float(total)

    def _isolated_stable(self, iterate: Iterate) -> bool:
        return all(iterate.check[name]["max_real_part"] <= self.limit
                   for name in {key[0] for key in iterate.systems})  # every linearized one

    def _record(self, k, iterate, accepted, radius, rows, note=None, predicted=None,
                previous=None) -> dict:
        entry = {"iteration": k, "accepted": bool(accepted), "trust_radius": radius,
                 "row_level": self._level_now, "rows": [r.summary() for r in rows]}
        if note:
            entry["note"] = note
        if iterate is not None:
            res = iterate.result
            entry.update({
                "objective": res.objective, "ipopt": res.return_status,
                "ipopt_iterations": res.iterations,
                "free_design": free_vector(self.problem, res.design).tolist(),
                "ply_angle_deg": ply_angle_deg(res.design.ply_angle),
                "max_real_part": iterate.max_real_part,
                "max_real_part_by_system": {f"{k[0]}/{k[1]}": max(m["real"] for m in ms)
                                            for k, (_, ms) in iterate.systems.items()},
                "stable": bool(iterate.check["stable"]),
                "kkt_scaled": res.kkt["scaled"],
            })
            if self.placement is not None:
                entry["frequency_placement"] = self.placement_summary(iterate)
            if predicted is not None:
                entry["predicted_max_real_part"] = float(predicted)
            if previous is not None and rows:
                entry["rows_after"] = self._rows_after(rows, iterate)
        return entry

    def _rows_after(self, rows, iterate) -> list:
        """Each linearized mode found again at the new iterate (largest MAC): its real part
        beside the linearized prediction."""
        d_new = free_vector(self.problem, iterate.result.design)
        out = []
        for row in rows:
            candidates = iterate.systems[row.key][1]
            best = max(candidates, key=lambda m: _mac(row.mode["shape"], m["shape"]))
            entry = {"condition": row.key[0], "system": row.key[1],
                     "type": row.mode["type"], "real_before": row.real,
                     "predicted": float(row.real + row.gradient @ (d_new - row.design)),
                     "real_after": best["real"],
                     "mac": _mac(row.mode["shape"], best["shape"])}
            if row.kind == "placement":  # values -s (f/Omega - n) per rev, not real parts
                entry.update(kind="placement", name=row.name, target=row.target,
                             real_after=float(-row.side * (best["frequency_per_rev"]
                                                           - row.nearest)))
            out.append(entry)
        return out

    def _finish(self, status, reason, iterate, history, best=None) -> dict:
        """status: "optimal" (stable and certified: the iterate), "not_converged" (a stop on
        the iteration limit, a shrunk trust region or an Ipopt failure; ``best`` = the best
        stable design reached, or None) or "unstable" (no stable design reachable: evidence
        in ``reason``)."""
        failed = self.verdict(iterate) if status == "optimal" else None
        if failed:
            status, reason = "unstable", failed
        self._say(f"stability: {status} ({reason})")
        out = {"status": status, "reason": reason, "iterate": iterate, "history": history,
               "best_stable": best, "options": self.options.as_dict(),
               "target_real_part": self.limit - self.options.margin}
        if self.placement is not None:
            out["frequency_placement"] = {
                "margin_per_rev": self.placement.margin_per_rev,
                "satisfied": self.placement_ok(iterate),
                "modes": self.placement_summary(iterate)}
        return out


def enforce_stability(sand, result, first: Iterate | None = None, options: Options | None = None,
                      quiet: bool = True) -> dict:
    """Run :class:`StabilityConstraint` from a SAND result (see the module docstring)."""
    progress = None if quiet else (lambda text: print(text, file=sys.stderr))
    return StabilityConstraint(sand, options or Options(), progress).run(result, first)


def _history_json(history: list) -> list:
    """History entries without the per-row gradient vectors beyond 13 entries (the full
    73-variable gradients would dominate result.json)."""
    out = []
    for entry in history:
        entry = dict(entry)
        entry["rows"] = [{**r, "gradient": r["gradient"] if len(r["gradient"]) <= 13 else
                          {"norm_inf": float(np.max(np.abs(r["gradient"])))}}
                         for r in entry["rows"]]
        if len(entry.get("free_design", [])) > 13:
            entry.pop("free_design")
        out.append(entry)
    return out


def post_check(sand, result, enforce: bool = False, options: Options | None = None,
               quiet: bool = True):
    """The stability post-check of a successful SAND optimum (run.py), and with ``enforce``
    the sequential linearized constraint (needs ``sand.linear_design_rows >= max_modes``).

    Returns (optimum to report, info): the constrained optimum when enforcing made it
    stable (and, with constraints.frequency_placement.enforce, placed), otherwise ``result``
    itself (an unstable or unplaced optimum stays the reported KKT point); info = {"stable"
    (stability only), "stability" (the post-check dict of that optimum, with its
    "frequency_placement" block when the problem has one), "stability_constraint"
    (JSON-ready: status, reason, iterations, history, the unconstrained optimum's objective
    and largest real part, and "frequency_placement" {margin_per_rev, satisfied, modes}
    with the tracked modes when placement is enforced) or None}. The SandProblem needs
    ``linear_design_rows >= rows_needed(problem)`` for all the placement rows (fewer leave
    fewer stability rows); call it with enforce = ``enforced(problem)`` (or a command-line
    flag)."""
    t0 = time.perf_counter()
    options = options or Options()
    progress = None if quiet else (lambda text: print(text, file=sys.stderr))
    method = StabilityConstraint(sand, options, progress)
    first = method.evaluate(result, undamped=True)
    if not enforce or method.satisfied(first):
        method.verdict(first)
        return result, {"stable": bool(first.check["stable"]), "stability": first.check,
                        "stability_constraint": None, "seconds": time.perf_counter() - t0}
    run = method.run(result, first)
    final = run["iterate"] if run["status"] == "optimal" else (
        run["best_stable"] or first)
    solves = max((h["iteration"] for h in run["history"]), default=0)
    block = {
        "method": "sequential linearized eigenvalue constraints "
                  "(rotornlp.stability.constraint)",
        "status": run["status"], "reason": run["reason"], "nlp_solves": solves,
        "target_real_part": run["target_real_part"],
        "unconstrained": {"objective": result.objective,
                          "max_real_part": first.max_real_part,
                          "design": result.design.as_dict()},
        "reported": "the certified stability-constrained optimum" if run["status"] ==
                    "optimal" else "the best stable design reached (not certified)" if
                    run["best_stable"] is not None else
                    "the unconstrained optimum (no stable design reached)",
        "best_reached": {"objective": run["iterate"].result.objective,
                         "max_real_part": run["iterate"].max_real_part,
                         "design": run["iterate"].result.design.as_dict()},
        "options": run["options"], "history": _history_json(run["history"]),
    }
    if "frequency_placement" in run:
        block["frequency_placement"] = run["frequency_placement"]
    return final.result, {"stable": bool(final.check["stable"]), "stability": final.check,
                          "stability_constraint": block, "seconds": time.perf_counter() - t0}
