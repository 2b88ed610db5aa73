"""The jobs behind the command line, built on the public API (rotornlp.api).

``python -m rotornlp.solve`` (rotornlp.solve: argument parsing, messages, exit codes) loads
the problem with ``rotornlp.api.load`` and runs one of these on the RotorProblem:

* :func:`run_analysis` -- ``RotorProblem.analyze`` of the baseline, or with ``design_from``
  of the design stored in a result.json started from its stored condition states (or, with
  ``rigid_start``, from the rigid-blade guess);
* :func:`run_optimization` -- ``RotorProblem.optimize`` with the command line's defaults:
  the stability post-check on (``stability=False`` is ``--no-stability``), a progress
  line per Ipopt iteration and per stability phase on stderr unless ``quiet``.

Each returns (exit status, result dict) after ``Result.save(out_dir)`` wrote result.json,
report.md and the plots. Exit status: 0 converged / optimal, 3 solver failure, infeasible,
time limit, aeroelastically unstable or an optimum with a second equilibrium
(``multiple_equilibria``; the result says which). Bad input raises
rotornlp.errors.ProblemError before anything is written. Either function also takes a
validated rotornlp.problem.Problem (``RotorProblem.from_problem``).
"""

from __future__ import annotations

import sys
from pathlib import Path

from rotornlp.api import RotorProblem, load_result
from rotornlp.errors import EXIT_NOT_CONVERGED, EXIT_OK, EXIT_SOLVER_FAILURE, ProblemError


def _rotor(problem) -> RotorProblem:
    return problem if isinstance(problem, RotorProblem) else RotorProblem.from_problem(problem)


def exit_status(result) -> int:
    """0 for a converged analysis or an optimal (and, if checked, stable) optimum, 4 for
    status not_converged (errors.EXIT_NOT_CONVERGED), else 3."""
    if result.success:
        return EXIT_OK
    if result.data.get("status") == "not_converged":
        return EXIT_NOT_CONVERGED
    return EXIT_SOLVER_FAILURE


def stored_design(rotor: RotorProblem, path: str):
    """(BladeDesign, Result) of the result.json at ``path`` (``--design-from``); bad files
    are ProblemError("--design-from", ...)."""
    try:
        stored = load_result(path)
    except ProblemError as exc:
        raise ProblemError("--design-from", exc.message) from None
    if "design" not in stored.data:
        raise ProblemError("--design-from", f"{path} has no 'design' block")
    try:
        design = rotor.design_of(stored.data["design"])
    except ProblemError as exc:
        raise ProblemError("--design-from", exc.message) from None
    return design, stored


def run_analysis(problem, out_dir: Path, design_from: str | None = None,
                 quiet: bool = False, rigid_start: bool = False) -> tuple[int, dict]:
    """``--analysis [--design-from RESULT.json [--rigid-start]]``: see the module docstring;
    ``rigid_start`` ignores the stored states (Newton from the rigid-blade guess: does the
    design have another equilibrium?)."""
    rotor = _rotor(problem)
    progress = None if quiet else sys.stderr
    if design_from:
        design, stored = stored_design(rotor, design_from)
        if not stored.data.get("states") and not rigid_start:
            print(f"warning: --design-from: {design_from} has no condition states; the "
                  "analysis starts from the baseline's and may land on another equilibrium "
                  "than the one stored", file=sys.stderr)
        result = rotor.analyze(design, warm_start=None if rigid_start else stored,
                               progress=progress)
        _compare_stored(stored.data, result.data, design_from)
    else:
        result = rotor.analyze(progress=progress)
    result.save(Path(out_dir))
    return exit_status(result), result.data


def _compare_stored(stored: dict, new: dict, path: str) -> None:
    """Warn on stderr when the re-analysis of a stored design does not reproduce its stored
    figure of merit / efficiency (1e-6 relative: the analysis converges the same residuals to
    1e-10, so a larger difference is another equilibrium or another problem file)."""
    for name, cond in (stored.get("conditions") or {}).items():
        old = (cond or {}).get("metric")
        now = ((new.get("conditions") or {}).get(name) or {}).get("metric")
        if isinstance(old, float) and isinstance(now, float) and abs(now - old) > 1e-6 * max(
                abs(old), 1e-12):
            print(f"warning: --design-from: {name}: metric {now:.6f} differs from the "
                  f"{old:.6f} stored in {path} (another equilibrium or another problem)",
                  file=sys.stderr)


def run_optimization(problem, out_dir: Path, quiet: bool = False, strategy: str = "sand",
                     time_limit: float | None = None, stability: bool = True,
                     enforce_stability: bool | None = None) -> tuple[int, dict]:
    """An optimization (``--strategy``, ``--time-limit``, ``--no-stability``,
    ``--enforce-stability``): see the module docstring."""
    rotor = _rotor(problem)
    result = rotor.optimize(progress=None if quiet else sys.stderr,
                            strategy=strategy, stability=stability,
                            enforce_stability=enforce_stability, time_limit=time_limit)
    result.save(Path(out_dir))
    return exit_status(result), result.data
