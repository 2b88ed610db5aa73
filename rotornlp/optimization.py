"""The optimization jobs of a RotorProblem (rotornlp.api): ``optimize`` (SAND, or the nested
strategies of rotornlp.nested on the same NLP), the stability post-check or the sequential
stability constraint (rotornlp.stability.constraint), the one-equilibrium check, and the
result.json fields of an optimum. A mixin of RotorProblem: its methods use the problem's
cached model, NLP and baseline analysis (RotorProblem.sand, _baseline_analysis, _analysis).
"""

from __future__ import annotations

import contextlib
import sys
import time

import numpy as np

from rotornlp.analysis import blade_summary
from rotornlp.blade import DESIGN_ORDER, BladeDesign, baseline_design
from rotornlp.errors import ProblemError
from rotornlp.ipopt_monitor import check_interrupt, deferred_interrupt
from rotornlp.limits import result_warnings
from rotornlp.model import RotorModel
from rotornlp.result import Result, section_geometry

#: optimization strategies of RotorProblem.optimize (rotornlp.nested for the nested ones)
STRATEGIES = ("sand", "nested-fd", "nested-exact")


def printer(progress):
    """progress False/None: None; True: print to stdout; a text stream: print there."""
    if not progress:
        return None
    stream = None if progress is True else progress

    def say(text: str) -> None:
        print(text, file=stream or sys.stdout, flush=stream is not None)

    return say


def _enforcement(problem, strategy: str, stability: bool, enforce_stability, time_limit):
    """(enforce the stability constraint, a note for the result or None) of an optimize call,
    after the checks of its arguments (ProblemError naming the argument). Enforced:
    constraints.stability.enforce (or an enforced frequency placement) unless
    ``enforce_stability`` says otherwise, SAND only, with the rows it needs reserved in the
    NLP (rotornlp.stability.constraint.rows_needed); a free rotor speed turns the file's
    request into a post-check at the optimum rotor speed (the note says so)."""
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

    enforce = bool(stability and strategy == "sand" and (
        stability_constraint.enforced(problem) if enforce_stability is None
        else enforce_stability))
    speed_free = any(c.rotor_speed_free for c in problem.conditions)
    note = None
    if speed_free and strategy == "sand" and enforce and enforce_stability is None:
        # the file asks for the stability constraint, which works at fixed rpm: the
        # optimum is post-checked at its rotor speed instead (status unstable if it fails)
        enforce = False
        note = ("constraints.stability.enforce is not applied with a free rotor "
                "speed (the sequential stability constraint works at fixed rpm): "
                "the optimum is post-checked at its optimum rotor speed")
    if speed_free and (strategy != "sand" or enforce):
        raise ProblemError("design.rotor_speed.free", "a free rotor speed goes with the "
                           "SAND strategy without the stability constraint (the nested "
                           "strategies and the stability stage work at fixed rpm)")
    return enforce, note


class Optimization:
    """The optimization methods of rotornlp.api.RotorProblem (module docstring)."""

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
        # SAND: Ctrl-C at a phase boundary (rotornlp.ipopt_monitor.deferred_interrupt), never
        # lost inside CasADi's set-up; the nested strategies' Python loops take it at once
        guard = deferred_interrupt() if strategy == "sand" else contextlib.nullcontext()
        with guard:
            return self._optimize(warm_start, start, progress, options, strategy=strategy,
                                  stability=stability, enforce_stability=enforce_stability,
                                  time_limit=time_limit)

    def _optimize(self, warm_start: Result | None = None, start=None, progress=False,
                 options: dict | None = None, *, strategy: str = "sand",
                 stability: bool = False, enforce_stability: bool | None = None,
                 time_limit: float | None = None) -> Result:
        """:meth:`optimize` inside its interrupt guard."""
        problem = self._problem
        enforce, stability_note = _enforcement(problem, strategy, stability,
                                               enforce_stability, time_limit)
        from rotornlp.stability import constraint as stability_constraint

        if strategy != "sand":
            if warm_start is not None or start is not None or options:
                raise ProblemError("strategy", "the nested strategies start from the "
                                   "problem's initial design (set_design_value moves it) and "
                                   "take no warm_start, start or options")
            return self._optimize_nested(strategy, progress, stability, time_limit)
        t0 = time.perf_counter()
        counts = self.build_counts
        say = printer(progress)  # and a line per Ipopt iteration (rotornlp.ipopt_monitor)
        if say:
            say(f"  set-up: CasADi graphs and the SAND NLP ({problem.n_design} design "
                "variables)")
        sand = self.sand(stability_constraint.rows_needed(problem) if enforce else 0)
        if sand.linear_design_rows:
            sand.set_linear_design_rows()  # no rows left over from an earlier enforcement
        check_interrupt()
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
            check_interrupt()
        baseline = self._baseline_analysis(sand=sand if prebuilt else None)
        check_interrupt()
        opt, how, t_analysis = self._sand_solve(sand, warm_start, start, opts, say, baseline)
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

    def _sand_solve(self, sand, warm_start, start, opts: dict, say, baseline):
        """One Ipopt solve of ``sand``: a primal-dual restart from ``warm_start`` when its NLP
        has this structure, else from the converged analysis of the warm start's design and
        states, of the ``start`` design, or the baseline. Returns (the OptimizationResult,
        how it started, the clock time at which its analysis was done)."""
        vectors = warm_start._vectors if warm_start is not None else None
        primal_dual = (vectors is not None and warm_start._nlp_key == self._sand_key
                       and vectors[0].shape == (sand.n_w,)
                       and all(np.all(np.isfinite(v)) for v in vectors))
        if primal_dual:
            t_analysis = time.perf_counter()
            opt = sand.solve(vectors[0], options=opts, lam_g0=vectors[1], lam_x0=vectors[2],
                             progress=say)
            return opt, "warm start (primal-dual, previous solution and multipliers)", t_analysis
        if warm_start is not None:
            how = "warm start (design and states of a previous result)"
            design = self._start_design(self._design(warm_start))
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
        return sand.solve(w0, options=opts, progress=say), how, t_analysis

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
        say = printer(progress)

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
