"""Errors every stage raises, and how the command-line layer reports them.

``ProblemError`` is bad input: a YAML path and a one-line statement of what is wrong. The
CLIs catch it, print ``error: <path>: <message>`` on stderr and exit with status 2, with no
traceback and nothing written. ``SolverError`` is a numerical failure (exit status 3). A
result with status ``not_converged`` (a stop on an iteration/solve limit or with its trust
region active; its best design is reported but is not an optimum) exits with status 4.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_SOLVER_FAILURE = 3
EXIT_NOT_CONVERGED = 4  # status not_converged: stopped on a limit or an active trust region


class ProblemError(ValueError):
    """Bad input. ``path`` is the dotted YAML path (e.g. ``conditions.hover.rpm``)."""

    def __init__(self, path: str, message: str):
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}" if path else message)

    def one_line(self) -> str:
        text = f"error: {self.path}: {self.message}" if self.path else f"error: {self.message}"
        return " ".join(text.split())


class SolverError(RuntimeError):
    """A solve that did not converge; never to be presented as a result."""
