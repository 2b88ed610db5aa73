"""Peters–He finite-state inflow for axial flow (zero wake skew), paper eqs. 14-17.

Nondimensional throughout: radius r = r/R, time t* = Omega t, inflow lambda = v/(Omega R)
positive DOWN through the disk (adds to the axial velocity seen by the blade), loads
Lbar = (dT/dr)/(rho Omega^2 R^3) per blade, r in units of R (dT/dr in N/m).

Inflow expansion (eq. 15), psi the azimuth measured in the direction of rotation:

    lambda(r, psi, t*) = sum_m sum_{n=m+1,m+3,...} phi_n^m(r) [a_n^m cos(m psi) + b_n^m sin(m psi)]

Shape functions and coefficients (DESIGN.md, Peters & He, J. Aircraft 32(2) 1995 / JAHS 42(2)
1997):

    phi_n^m(r) = sqrt((2n+1) H_n^m) sum_{q=m,m+2..}^{n-1} r^q (-1)^((q-m)/2) (n+q)!!
                 / ((q-m)!! (q+m)!! (n-q-1)!!)
    H_n^m      = (n+m-1)!! (n-m-1)!! / ((n+m)!! (n-m)!!)
    K_n^m      = (2/pi) H_n^m                               (apparent mass, diagonal)
    Gamma_jn^m = (-1)^((n+j-2m)/2) 2 sqrt((2n+1)(2j+1))
                 / (sqrt(H_n^m H_j^m) (n+j) (n+j+2) ((n-j)^2 - 1))   (influence matrix L)

phi_n^m is the normalized associated Legendre function divided by nu, Pbar_n^m(nu)/nu with
nu = sqrt(1 - r^2) and int_0^1 (Pbar_n^m)^2 dnu = 1; :func:`shape_function` evaluates it with
the (stable) Legendre recurrence written in nu^2 = 1 - r^2, which needs no square root and no
division, instead of the power sum above, whose alternating terms lose 1e-8 of accuracy at
n = 23 and 1e-5 at n = 31. The two agree (tests).

Equations, rotating frame, for each harmonic m (cos states a, sin states b, K = K^m, L = L^m):

    K a* + L^-1 [V] a - m K b = 1/2 tau^mc
    K b* + L^-1 [V] b + m K a = 1/2 tau^ms          (m = 0: only the first, no b)

    tau_n^0  = (1/(2 pi)) sum_q int_0^1 Lbar_q phi_n^0 dr
    tau_n^mc = (1/pi)     sum_q int_0^1 Lbar_q phi_n^m cos(m psi_q) dr   (and sin for tau^ms)

The diagonal mass-flow matrix [V] holds V_T = lambda_f + lambda_m for the (m, n) = (0, 1) state
and V = lambda_f + 2 lambda_m for every other state, lambda_m = sqrt(3) a_1^0 (the mean
induced inflow, phi_1^0 = sqrt(3)), lambda_f = V_axial/(Omega R) the climb/cruise inflow.

Where [V] stands: this module uses L^-1 [V] {a} (the order printed in paper eq. 14,
[B][V] with B = L^-1; equivalently [V]{a} = 1/2 [L]{tau} in the steady state), NOT
[V] L^-1 {a} as DESIGN.md writes it. Reasons, both checked in the tests:

1. Linear actuator-disk theory in axial flow gives the induced velocity pointwise,
   w = Delta p / (2 rho V) (integrate the linearized momentum equation V dw/dz = -(1/rho) dp/dz
   along the axis from far upstream to the disk; the pressure field is antisymmetric about the
   disk). With the pressure expanded in Pbar_n^m(nu) (tau_n are exactly its coefficients) and
   the inflow in the nu-weighted orthonormal phi_j^m, the Galerkin projection of w = p/2 is
   alpha_j = 1/2 sum_n tau_n int_0^1 Pbar_j^m Pbar_n^m nu dnu, and that integral IS Gamma_jn^m
   (e.g. 3/4 for j = n = 1, m = 0; 5/8 for j = n = 2, m = 1). This fixes the normalization:
   the factor 1/2 on tau, 1/(2 pi) for m = 0 and 1/pi for m >= 1; with them uniform loading
   gives uniform inflow as the state count grows.
2. Uniform loading puts only the (0,1) entry of [L]{tau} in the limit, so with [V]{a} =
   1/2 [L]{tau} the mean inflow obeys lambda_m V_T = lambda_m (lambda_f + lambda_m) = C_T/2,
   momentum theory, whatever V the other states carry. With [V] L^-1 {a} the higher pressure
   modes of the uniform loading are divided by V = lambda_f + 2 lambda_m, and in hover the
   limit misses momentum theory by 3.1 % (tests/test_inflow_peters_he.py shows it). Moreover
   the exact linearization of L^-1 [V(a)] a is L^-1 (V I + sqrt(3) c_n a_n e_1^T - sqrt(3)
   a_1 e_1 e_1^T) with c_1 = 1, c_n = 2 (n >= 3), i.e. V L^-1 on every state (the classical
   Peters–He perturbation mass flow, since d(V_T a_1)/d a_1 = lambda_f + 2 lambda_m = V) up
   to the higher steady states a_n, n >= 3 (0.7 % in norm for uniform hover loading with 8
   states).

With one state (uniform inflow, Pitt–Peters-like) the steady equation is
lambda_m (lambda_f + lambda_m) = (9/8) C_T/2 (9/8 = sqrt(3) Gamma_11 tau_1 / C_T): in hover
lambda = (3/4) sqrt(C_T), 6.07 % above momentum theory; the error falls roughly as N^-3 with
the number N of radial states (tests).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from math import factorial, pi, sqrt

import casadi as ca
import numpy as np

from rotornlp.errors import ProblemError
from rotornlp.symbolic import is_symbolic as _is_symbolic
from rotornlp.symbolic import plain as _plain

DEFAULT_RADIAL_STATES = {0: 8, 1: 6}
"""Default radial state counts per harmonic m.

m = 0: 8 states. For uniform loading the mean inflow is then within 1.4e-4 (hover) to
2.8e-4 (lambda_f = 0.8) of momentum theory (6 states: 3.3e-4 to 6.6e-4; 4 states: 1.1e-3 to
2.1e-3). For a thin-airfoil loading of the XV-15 blade (twist from xv15.md, a = 5.2, fixed
collective, r/R = 0.1-1), going from 8 to 16 states changes hover C_P by 2e-4 (relative) and
C_T by < 1e-5, and cruise (lambda_f = 0.845) C_T by 5e-4 and C_T/C_P by 1.3e-4; with 6 states
the hover C_P change is 1.3e-3. The cost is 8 dense rows, negligible next to the beam.
m = 1: 6 states, for the cyclic stability modes (the apparent mass of the lowest mode is exact
with any count; the radial resolution matches m = 0)."""


def double_factorial(k: int) -> int:
    """k!! for integers k >= -1 (0!! = (-1)!! = 1)."""
    if k < -1:
        raise ValueError(f"double factorial of {k}")
    result = 1
    while k > 1:
        result *= k
        k -= 2
    return result


def _check_mode(n: int, m: int) -> None:
    if m < 0 or n < m + 1 or (n - m) % 2 != 1:
        raise ValueError(f"Peters–He mode needs n = m+1, m+3, ...; got n={n}, m={m}")


def _h_fraction(n: int, m: int) -> Fraction:
    return Fraction(
        double_factorial(n + m - 1) * double_factorial(n - m - 1),
        double_factorial(n + m) * double_factorial(n - m),
    )


def h_coefficient(n: int, m: int) -> float:
    """H_n^m = (n+m-1)!! (n-m-1)!! / ((n+m)!! (n-m)!!) (dimensionless, exact rational)."""
    _check_mode(n, m)
    return float(_h_fraction(n, m))


def apparent_mass_coefficient(n: int, m: int) -> float:
    """K_n^m = (2/pi) H_n^m, the diagonal apparent-mass entry of state (m, n)."""
    return 2.0 / pi * h_coefficient(n, m)


def influence_coefficient(j: int, n: int, m: int) -> float:
    """Gamma_jn^mm at zero skew (row j, column n, harmonic m), dimensionless:
    (-1)^((n+j-2m)/2) 2 sqrt((2n+1)(2j+1)) / (sqrt(H_n^m H_j^m)(n+j)(n+j+2)((n-j)^2-1))."""
    _check_mode(n, m)
    _check_mode(j, m)
    sign = -1.0 if ((n + j - 2 * m) // 2) % 2 else 1.0
    h_product = float(_h_fraction(n, m) * _h_fraction(j, m))
    return (
        sign
        * 2.0
        * sqrt((2 * n + 1) * (2 * j + 1))
        / (sqrt(h_product) * (n + j) * (n + j + 2) * ((n - j) ** 2 - 1))
    )


def _column(values):
    """Numeric sequences/arrays -> DM column; SX/MX -> column expression."""
    if isinstance(values, (ca.SX, ca.MX, ca.DM)):
        return ca.vec(values)
    if isinstance(values, (list, tuple)) and _is_symbolic(*values):
        return ca.vertcat(*values)
    return ca.DM(np.asarray(values, dtype=float).ravel())


def _finish_vector(value, symbolic: bool):
    if symbolic:
        return value
    return np.asarray(ca.DM(value).full(), dtype=float).ravel()


def shape_function(n: int, m: int, r):
    """Radial shape function phi_n^m(r) (dimensionless), r = radius / R in [0, 1].

    Evaluated as sqrt((2n+1)(n-m)!/(n+m)!) P_n^m(nu)/nu with nu^2 = 1 - r^2 (associated
    Legendre function without the Condon–Shortley phase, so phi > 0 near the centre) by the
    recurrence (k-m+1) P_{k+1}^m = (2k+1) nu P_k^m - (k+m) P_{k-1}^m, carried separately for
    the even (P) and odd (P/nu) members so that only nu^2 appears: a polynomial in r, exact
    derivatives, no square root. Accepts floats, numpy arrays and CasADi SX/MX.
    """
    _check_mode(n, m)
    symbolic = _is_symbolic(r)
    if not symbolic:
        r = _plain(r)
        shape = np.shape(r)
        rr = float(r) if shape == () else ca.DM(np.asarray(r, dtype=float).ravel())
    else:
        rr = r
    x = 1.0 - rr**2  # nu^2
    even = float(double_factorial(2 * m - 1)) * (rr**m if m > 0 else 1.0)  # P_m^m
    odd = (2 * m + 1) * even  # P_{m+1}^m / nu
    k = m + 1  # index of `odd`
    while k < n:
        # k - m is odd here: P_k = nu*odd, P_{k-1} = even  -> P_{k+1} even
        even = ((2 * k + 1) * x * odd - (k + m) * even) / (k - m + 1)
        k += 1
        # now k - m even: P_k = even, P_{k-1} = nu*odd -> P_{k+1}/nu
        odd = ((2 * k + 1) * even - (k + m) * odd) / (k - m + 1)
        k += 1
    scale = sqrt((2 * n + 1) * factorial(n - m) / factorial(n + m))
    value = scale * odd
    if symbolic:
        return value
    if isinstance(value, ca.DM):
        array = np.asarray(value.full(), dtype=float).ravel()
        return float(array[0]) if shape == () else array.reshape(shape)
    return float(value) if shape == () else np.full(shape, float(value))


@dataclass(frozen=True)
class InflowState:
    """One inflow state: ``kind`` 'cos' (a_n^m) or 'sin' (b_n^m), harmonic m, radial index n."""

    kind: str
    m: int
    n: int


class PetersHe:
    """Peters–He inflow model in axial flow with the given harmonics and radial state counts.

    State vector order (paper eq. 16): all cosine states first, harmonic by harmonic
    (a_1^0, a_3^0, ..., a_2^1, a_4^1, ...), then the sine states of the harmonics m >= 1
    (b_2^1, b_4^1, ...). ``radial_states`` is an int (the same count for every harmonic), a
    mapping {m: count}, or None for :data:`DEFAULT_RADIAL_STATES`.
    """

    def __init__(self, radial_states=None, harmonics: Sequence[int] = (0,)):
        harmonics = tuple(sorted({int(m) for m in harmonics}))
        if not harmonics or harmonics[0] < 0 or harmonics[0] != 0:
            raise ProblemError(
                "inflow.harmonics", f"harmonics must include 0 and be >= 0, got {harmonics}"
            )
        counts = {}
        for m in harmonics:
            if radial_states is None:
                count = DEFAULT_RADIAL_STATES.get(m, DEFAULT_RADIAL_STATES[1])
            elif isinstance(radial_states, Mapping):
                if m not in radial_states:
                    raise ProblemError(
                        "inflow.radial_states", f"no radial state count given for m={m}"
                    )
                count = radial_states[m]
            else:
                count = radial_states
            if int(count) != count or count < 1:
                raise ProblemError(
                    "inflow.radial_states",
                    f"radial state count must be a positive integer, got {count} for m={m}",
                )
            counts[m] = int(count)
        self.harmonics = harmonics
        self.radial_counts = counts
        states = []
        for m in harmonics:
            states += [InflowState("cos", m, m + 1 + 2 * k) for k in range(counts[m])]
        for m in harmonics:
            if m >= 1:
                states += [InflowState("sin", m, m + 1 + 2 * k) for k in range(counts[m])]
        self.states = tuple(states)
        self._index = {(s.kind, s.m, s.n): i for i, s in enumerate(states)}
        self._influence = {m: self._influence_block(m) for m in harmonics}
        self._influence_inverse = {m: np.linalg.inv(L) for m, L in self._influence.items()}

    # ------------------------------------------------------------------ indexing
    @property
    def n_states(self) -> int:
        return len(self.states)

    def radial_indices(self, m: int) -> list[int]:
        """The n of harmonic m: m+1, m+3, ... (``radial_counts[m]`` of them)."""
        return [m + 1 + 2 * k for k in range(self.radial_counts[m])]

    def index(self, kind: str, m: int, n: int) -> int:
        """Position of state (kind, m, n) in the state vector."""
        return self._index[(kind, m, n)]

    def indices(self, kind: str, m: int) -> list[int]:
        """Positions of the cosine ('cos') or sine ('sin') states of harmonic m."""
        return [self._index[(kind, m, n)] for n in self.radial_indices(m)]

    # ------------------------------------------------------------------ coefficients
    @staticmethod
    def shape(n: int, m: int, r):
        """phi_n^m(r), see :func:`shape_function`."""
        return shape_function(n, m, r)

    def _influence_block(self, m: int) -> np.ndarray:
        ns = self.radial_indices(m)
        return np.array([[influence_coefficient(j, n, m) for n in ns] for j in ns])

    def influence(self, m: int | None = None) -> np.ndarray:
        """Influence matrix L (Gamma) of harmonic m (count_m x count_m), or with m=None the
        block-diagonal L over the whole state vector (the cos and sin states of a harmonic
        share the same block)."""
        if m is not None:
            return self._influence[m].copy()
        return self._block_diagonal(self._influence)

    def influence_inverse(self, m: int | None = None) -> np.ndarray:
        """L^-1 of harmonic m, or block diagonal over the state vector with m=None."""
        if m is not None:
            return self._influence_inverse[m].copy()
        return self._block_diagonal(self._influence_inverse)

    def _block_diagonal(self, blocks) -> np.ndarray:
        full = np.zeros((self.n_states, self.n_states))
        for kind in ("cos", "sin"):
            for m in self.harmonics:
                if kind == "sin" and m == 0:
                    continue
                idx = self.indices(kind, m)
                full[np.ix_(idx, idx)] = blocks[m]
        return full

    def apparent_mass(self) -> np.ndarray:
        """Diagonal apparent-mass matrix K (K_n^m = (2/pi) H_n^m) over the state vector."""
        return np.diag([apparent_mass_coefficient(s.n, s.m) for s in self.states])

    # ------------------------------------------------------------------ mass flow
    def mass_flow(self, a, lambda_f):
        """(lambda_m, V_T, V): mean induced inflow sqrt(3) a_1^0, V_T = lambda_f + lambda_m,
        V = lambda_f + 2 lambda_m (all nondimensional by Omega R)."""
        column = _column(a)
        lambda_m = sqrt(3.0) * column[self.index("cos", 0, 1)]
        values = (lambda_m, lambda_f + lambda_m, lambda_f + 2.0 * lambda_m)
        if _is_symbolic(column, lambda_f):
            return values
        return tuple(float(v) for v in values)

    def mass_flow_parameters(self, a, lambda_f):
        """Diagonal of [V]: V_T for the (0, 1) state, V for all others (column)."""
        lambda_m, total, perturbation = self.mass_flow(a, lambda_f)
        first = self.index("cos", 0, 1)
        entries = [total if i == first else perturbation for i in range(self.n_states)]
        return ca.vertcat(*entries)

    # ------------------------------------------------------------------ residuals
    def _state_term(self, column, lambda_f):
        """L^-1 [V(a)] a + (rotating-frame coupling -mK b, +mK a)."""
        v_diag = self.mass_flow_parameters(column, lambda_f)
        term = ca.mtimes(ca.DM(self.influence_inverse()), v_diag * column)
        coupling = np.zeros((self.n_states, self.n_states))
        for m in self.harmonics:
            if m == 0:
                continue
            cos_idx, sin_idx = self.indices("cos", m), self.indices("sin", m)
            k_m = np.diag([apparent_mass_coefficient(n, m) for n in self.radial_indices(m)])
            coupling[np.ix_(cos_idx, sin_idx)] = -m * k_m
            coupling[np.ix_(sin_idx, cos_idx)] = m * k_m
        if self.harmonics != (0,):
            term = term + ca.mtimes(ca.DM(coupling), column)
        return term

    def residual(self, a, a_rate, tau, lambda_f):
        """Dynamic inflow residual (eq. 14, rotating frame), one row per state:
        K a* + L^-1 [V(a)] a + C a - tau/2 = 0, with a* = da/d(Omega t) and C the -mK/+mK
        cos/sin coupling of each harmonic m >= 1. All arguments nondimensional; ``tau`` is the
        generalized force over the whole state vector (:meth:`generalized_force` and
        friends). Floats/numpy in -> numpy out; SX/MX in -> expression."""
        column, rate, forcing = _column(a), _column(a_rate), _column(tau)
        symbolic = _is_symbolic(column, rate, forcing, lambda_f)
        self._check_length(column, "a")
        self._check_length(rate, "a_rate")
        self._check_length(forcing, "tau")
        value = (
            ca.mtimes(ca.DM(self.apparent_mass()), rate)
            + self._state_term(column, lambda_f)
            - 0.5 * forcing
        )
        return _finish_vector(value, symbolic)

    def steady_residual(self, a, tau, lambda_f):
        """Steady axial-flow residual L^-1 [V(a)] a + C a - tau/2 (``residual`` with a* = 0).
        For harmonics=(0,) these are the m = 0 rows; in the steady state the
        equivalent form is [V] a = 1/2 L tau."""
        return self.residual(a, np.zeros(self.n_states), tau, lambda_f)

    def _check_length(self, column, name):
        if column.numel() != self.n_states:
            raise ValueError(f"{name} has {column.numel()} entries, model has {self.n_states}")

    # ------------------------------------------------------------------ linearization
    def damping_matrix(self, a_steady, lambda_f):
        """Exact Jacobian d/da [L^-1 [V(a)] a + C a] at ``a_steady`` (the state matrix
        multiplying the perturbation of a in the linearized eq. 14; the apparent mass is
        :meth:`apparent_mass`). It is V L^-1 (V = lambda_f + 2 lambda_m) on every state up to
        the higher steady m = 0 states (module docstring), plus the -mK/+mK couplings.
        Numeric in -> numpy; symbolic a_steady or lambda_f -> CasADi expression."""
        column = _column(a_steady)
        symbolic = _is_symbolic(column, lambda_f)
        a_sym = ca.SX.sym("a", self.n_states)
        lf_sym = ca.SX.sym("lambda_f")
        jacobian = ca.Function(
            "inflow_damping",
            [a_sym, lf_sym],
            [ca.jacobian(self._state_term(a_sym, lf_sym), a_sym)],
        )
        value = jacobian(column, lambda_f)
        if symbolic:
            return value
        return np.asarray(ca.DM(value).full(), dtype=float)

    # ------------------------------------------------------------------ forcing
    def _quadrature(self, values, r, weights):
        r_col, w_col, v_col = _column(r), _column(weights), _column(values)
        if not (r_col.numel() == w_col.numel() == v_col.numel()):
            raise ValueError("lift_bar, r and weights must have the same length")
        return r_col, w_col, v_col

    def generalized_force(self, lift_bar, r, weights, blades):
        """tau for identical, equally loaded blades (steady axial flow), over the whole state
        vector: tau_n^0 = (blades/(2 pi)) sum_k w_k Lbar(r_k) phi_n^0(r_k), cyclic entries 0.

        lift_bar: Lbar = (dT/dr)/(rho Omega^2 R^3) of ONE blade at the radial quadrature points
        r (r/R) with weights (so that sum_k w_k f(r_k) ~ int f dr over the loaded span; a
        root cut-out simply has no points). Thrust coefficient check: sum_k w_k Lbar_k
        * blades = pi C_T.
        """
        r_col, w_col, v_col = self._quadrature(lift_bar, r, weights)
        symbolic = _is_symbolic(r_col, w_col, v_col, blades)
        entries = []
        for state in self.states:
            if state.m == 0:
                phi = shape_function(state.n, 0, r_col)
                entries.append(blades / (2.0 * pi) * ca.dot(w_col * v_col, phi))
            else:
                entries.append(0.0 * ca.sum1(v_col))
        return _finish_vector(ca.vertcat(*entries), symbolic)

    def blade_generalized_force(self, lift_bar_per_blade, azimuths, r, weights):
        """tau from each blade's own loading (the general form of eq. 14's forcing):

            tau_n^0  = (1/(2 pi)) sum_q sum_k w_k Lbar_q(r_k) phi_n^0(r_k)
            tau_n^mc = (1/pi) sum_q cos(m psi_q) sum_k w_k Lbar_q(r_k) phi_n^m(r_k)
            tau_n^ms = (1/pi) sum_q sin(m psi_q) sum_k w_k Lbar_q(r_k) phi_n^m(r_k)

        lift_bar_per_blade: one sequence of Lbar values at r per blade; azimuths psi_q (rad) of
        the blades in the rotating frame, measured in the direction of rotation (blade q at
        psi_q = 2 pi q / Q for an evenly spaced rotor).
        """
        if len(lift_bar_per_blade) != len(azimuths):
            raise ValueError("one azimuth per blade is needed")
        entries = [0.0] * self.n_states
        for loads, psi in zip(lift_bar_per_blade, azimuths, strict=True):
            r_col, w_col, v_col = self._quadrature(loads, r, weights)
            for i, state in enumerate(self.states):
                integral = ca.dot(w_col * v_col, shape_function(state.n, state.m, r_col))
                if state.m == 0:
                    entries[i] = entries[i] + integral / (2.0 * pi)
                elif state.kind == "cos":
                    entries[i] = entries[i] + integral * ca.cos(state.m * psi) / pi
                else:
                    entries[i] = entries[i] + integral * ca.sin(state.m * psi) / pi
        column = ca.vertcat(*entries)
        return _finish_vector(column, _is_symbolic(column))

    def multiblade_generalized_force(
        self, lift_bar_collective, lift_bar_cos, lift_bar_sin, r, weights, blades
    ):
        """tau in multiblade coordinates, for the stability problem: with the loading of blade
        q written Lbar_q = L0 + Lc cos(psi_q) + Ls sin(psi_q) (paper eq. 21 applied to the
        loads; Q = ``blades`` >= 3 evenly spaced blades, so sum_q cos^2 = Q/2),

            tau_n^0 = (Q/(2 pi)) int L0 phi_n^0,  tau_n^1c = (Q/(2 pi)) int Lc phi_n^1,
            tau_n^1s = (Q/(2 pi)) int Ls phi_n^1,  and 0 for harmonics m >= 2.

        (The differential mode of an even-bladed rotor drives m = Q/2 and is not handled.)
        """
        if blades < 3:
            raise ProblemError("rotor.blades", "multiblade cyclic forcing needs >= 3 blades")
        loads = {"collective": lift_bar_collective, "cos": lift_bar_cos, "sin": lift_bar_sin}
        columns = {}
        for key, value in loads.items():
            r_col, w_col, columns[key] = self._quadrature(value, r, weights)
        entries = []
        for state in self.states:
            if state.m == 0:
                source = columns["collective"]
            elif state.m == 1:
                source = columns[state.kind]
            else:
                entries.append(0.0 * ca.sum1(columns["collective"]))
                continue
            phi = shape_function(state.n, state.m, r_col)
            entries.append(blades / (2.0 * pi) * ca.dot(w_col * source, phi))
        column = ca.vertcat(*entries)
        return _finish_vector(column, _is_symbolic(column, r_col, w_col))

    # ------------------------------------------------------------------ inflow
    def induced_inflow(self, a, r):
        """Axisymmetric induced inflow sum_n phi_n^0(r) a_n^0 at r (r/R), nondimensional by
        Omega R, positive down. Floats/numpy in -> float/numpy out."""
        return self.inflow(a, r, None)

    def inflow(self, a, r, psi=None):
        """Induced inflow of eq. 15 at radius r and azimuth psi (rad, rotating frame,
        direction of rotation); psi=None keeps only the m = 0 part."""
        column = _column(a)
        symbolic = _is_symbolic(column, r, psi)
        if not symbolic:
            r, psi = _plain(r), _plain(psi)
            shape = np.broadcast_shapes(np.shape(r), np.shape(psi) if psi is not None else ())
            rr = ca.DM(np.broadcast_to(np.asarray(r, dtype=float), shape).ravel())
            pp = (
                None
                if psi is None
                else ca.DM(np.broadcast_to(np.asarray(psi, dtype=float), shape).ravel())
            )
        else:
            rr, pp = r, psi
        value = 0.0
        for i, state in enumerate(self.states):
            if state.m != 0 and pp is None:
                continue
            term = shape_function(state.n, state.m, rr) * column[i]
            if state.m != 0:
                trig = ca.cos if state.kind == "cos" else ca.sin
                term = term * trig(state.m * pp)
            value = value + term
        if symbolic:
            return value
        array = np.asarray(ca.DM(value).full(), dtype=float).ravel()
        if array.size == 1 and shape != ():
            array = np.full(int(np.prod(shape)), array[0])
        return float(array[0]) if shape == () else array.reshape(shape)
