"""Ipopt's intermediate callback for the SAND solve: a progress line per iteration, Ctrl-C.

CasADi calls the nlpsol option ``iteration_callback`` (a Function of the nlpsol outputs x, f,
g, lam_x, lam_g, lam_p) from Ipopt's intermediate callback at every iteration; a nonzero
return stops Ipopt (return status User_Requested_Stop). :class:`IpoptMonitor` is that
Function, one per SAND NLP and attached to every solver built for it:

* with a ``say`` function it prints one line per iteration: the iteration number, the
  objective K1 F_M + K2 eta (the NLP minimizes its negative), the constraint violation
  max(lbg - g, g - ubg, 0) of the scaled rows, and the step |w_k - w_{k-1}|_inf in scaled
  unknowns (Ipopt's own alpha is not passed to the callback);
* :meth:`interruptible` runs a solve with a SIGINT handler that only sets a flag (Python's
  default handler raises inside CasADi's signal check, which Ipopt reports as
  NonIpopt_Exception_Thrown, a "solver failure"); the callback then stops Ipopt at its next
  iteration and the solve raises KeyboardInterrupt.

Outside Ipopt, CasADi's long operations (graph build, derivatives, the nlpsol set-up) have
the same signal check, and a process that inherited SIGINT ignored (a background job of a
non-interactive shell, as in a CI runner) has no Python handler at all: Ctrl-C in the set-up
then went unnoticed and the run went on into Ipopt. :func:`deferred_interrupt` therefore
wraps a whole optimization with its own handler: Ctrl-C only sets a flag,
:func:`check_interrupt` raises KeyboardInterrupt at the next phase boundary (after the graph
build, the solver set-up, the starting analysis, each post-check phase), an Ipopt solve
started with the flag set stops at once, and leaving the block with it set raises.

Cost: one Python call and copies of the iterate per iteration (see rotornlp.bench); nothing
is evaluated beyond what Ipopt hands over.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable

import casadi as ca
import numpy as np

_PENDING = {"sigint": False}  # a Ctrl-C seen by deferred_interrupt, not yet raised


def _defer(signum, frame) -> None:
    _PENDING["sigint"] = True


def check_interrupt() -> None:
    """KeyboardInterrupt if a Ctrl-C arrived inside :func:`deferred_interrupt` (module
    docstring); nothing otherwise."""
    if _PENDING["sigint"]:
        _PENDING["sigint"] = False
        raise KeyboardInterrupt


@contextlib.contextmanager
def deferred_interrupt():
    """Ctrl-C in the block sets a flag (checked by :func:`check_interrupt` and by
    :meth:`IpoptMonitor.interruptible`) instead of raising inside CasADi; leaving the block
    with the flag set raises KeyboardInterrupt. Only in the main thread (elsewhere a no-op);
    nested blocks keep the outer handler."""
    main = threading.current_thread() is threading.main_thread()
    previous = signal.getsignal(signal.SIGINT) if main else None
    if not main or previous is _defer:
        yield
        return
    _PENDING["sigint"] = False
    signal.signal(signal.SIGINT, _defer)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    check_interrupt()


class IpoptMonitor(ca.Callback):
    """The ``iteration_callback`` Function of one NLP (sizes n_x, n_g, n_p)."""

    def __init__(self, n_x: int, n_g: int, n_p: int):
        ca.Callback.__init__(self)
        self._sizes = {"x": n_x, "lam_x": n_x, "g": n_g, "lam_g": n_g, "lam_p": n_p, "f": 1}
        self.say: Callable[[str], None] | None = None
        self.bounds = (np.zeros(n_g), np.zeros(n_g))
        self.stop = False
        self._iteration = 0
        self._previous = None
        self.construct("ipopt_monitor", {})

    # ---- the casadi Callback interface -------------------------------------------------------
    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = self._sizes.get(ca.nlpsol_out(i), 0)
        return ca.Sparsity.dense(n, 1) if n else ca.Sparsity(0, 0)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(1, 1)

    def eval(self, arg):
        if self.say is not None:
            self._line(arg)
        self._iteration += 1
        return [1.0 if self.stop else 0.0]

    # ---- progress ------------------------------------------------------------------------------
    def _line(self, arg) -> None:
        names = [ca.nlpsol_out(i) for i in range(ca.nlpsol_n_out())]
        x = np.asarray(arg[names.index("x")]).ravel()
        f = float(np.asarray(arg[names.index("f")]).ravel()[0])
        g = np.asarray(arg[names.index("g")]).ravel()
        lbg, ubg = self.bounds
        violation = float(np.max(np.concatenate([lbg - g, g - ubg, [0.0]]))) if g.size else 0.0
        step = ("" if self._previous is None
                else f"  step {float(np.max(np.abs(x - self._previous))):.2e}")
        self._previous = x
        if self._iteration == 0:
            self.say("  Ipopt: iteration, objective K1 F_M + K2 eta, constraint violation "
                     "(scaled rows), step |dw|_inf (scaled unknowns)")
        self.say(f"  Ipopt {self._iteration:4d}  objective {-f:.8f}  violation "
                 f"{violation:.2e}{step}")

    # ---- one solve -------------------------------------------------------------------------------
    def interruptible(self, solve: Callable, say=None, bounds=None):
        """``solve()`` with progress lines to ``say`` and Ctrl-C stopping Ipopt (then
        KeyboardInterrupt); the SIGINT handler only in the main thread (a sweep worker's
        solve runs in another thread and is not interruptible this way)."""
        self.say, self.stop, self._iteration, self._previous = say, False, 0, None
        if bounds is not None:
            self.bounds = tuple(np.asarray(b, dtype=float).ravel() for b in bounds)
        check_interrupt()  # a Ctrl-C of the set-up (deferred_interrupt): no solve at all
        main = threading.current_thread() is threading.main_thread()
        previous = signal.getsignal(signal.SIGINT) if main else None
        if main:
            signal.signal(signal.SIGINT, self._on_sigint)
        try:
            result = solve()
        finally:
            if main:
                signal.signal(signal.SIGINT, previous)
            self.say = None
        if self.stop:
            raise KeyboardInterrupt
        return result

    def _on_sigint(self, signum, frame) -> None:
        self.stop = True
